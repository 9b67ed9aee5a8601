#pragma once
/// @file
/// The stepper for one compile-time contact law. Included by the factory (and by benchmarks that
/// time a fixed composition); users go through make_stepper().

#include <dem/contact/contact_law.h>
#include <dem/contact/interaction_coefficients.h>
#include <dem/core/error.h>
#include <dem/neighbor/neighbor_list.h>
#include <dem/system/decomposition.h>
#include <dem/system/checkpoint.h>
#include <dem/system/stepper.h>
#include <dem/system/system.h>

#include <algorithm>
#include <array>
#include <bit>
#include <chrono>
#include <cstdint>
#include <cmath>
#include <cstring>
#include <limits>
#include <numeric>
#include <optional>
#include <unordered_map>
#include <omp.h>
#include <sstream>
#include <type_traits>

namespace dem
{
  template <class Law>
  class StepperImpl final : public Stepper
  {
  public:
    StepperImpl(System &system, const CriticalTimeStep &critical, const double dt,
                const double skin, const unsigned int n_threads, const double max_overlap_fraction,
                const EnergyTracking energy = EnergyTracking::off,
                DomainDecomposition *decomposition = nullptr)
      : system_(system), p_(system.particles), domain_(decomposition), critical_(critical),
        dt_(dt), skin_(skin),
        n_threads_(n_threads), max_overlap_fraction_(max_overlap_fraction),
        parallel_(n_threads > 1), energy_(energy),
        lever_overlap_share_(system.contact.lever_arm == LeverArm::contact_point ? 1.0 : 0.0),
        rolling_effective_(system.contact.rolling_radius == RollingRadius::effective)
    {
      const std::size_t n_mat = system.materials.size();
      pair_table_ = make_pair_table(system.contact, system.materials);
      const unsigned int n_walls = system.walls.n_walls();
      wall_table_.resize(std::size_t(n_walls) * n_mat);
      for (unsigned int w = 0; w < n_walls; ++w)
        {
          const WallCommon &wall = system.walls.common(w);
          const Material *wm = wall.material >= 0 ? &system.materials[wall.material] : nullptr;
          for (std::size_t m = 0; m < n_mat; ++m)
            wall_table_[w * n_mat + m] =
              make_coefficients(system.contact, wall.coupling, system.materials[m], wm);
        }
      auto pulls = [](const InteractionCoefficients &c) { return c.normal_force_floor < 0.0; };
      tensile_ = std::any_of(pair_table_.begin(), pair_table_.end(), pulls) ||
                 std::any_of(wall_table_.begin(), wall_table_.end(), pulls);
      if constexpr (Law::has_tangential)
        wall_history_.assign(std::size_t(n_walls) * p_.n_particles(), Vec3::Zero());
      wall_normal_force_.assign(std::size_t(n_walls) * p_.n_particles(), 0.0);
      if constexpr (Law::has_rolling_history)
        wall_roll_.assign(std::size_t(n_walls) * p_.n_particles(), Vec3::Zero());
      const std::size_t n_mesh_slots =
        std::size_t(p_.n_particles()) * system.walls.meshes.size() * mesh_history_slots;
      mesh_history_point_.assign(n_mesh_slots, Vec3::Zero());
      mesh_history_xi_.assign(Law::has_tangential ? n_mesh_slots : 0, Vec3::Zero());
      mesh_history_roll_.assign(Law::has_rolling_history ? n_mesh_slots : 0, Vec3::Zero());
      mesh_history_weight_.assign(n_mesh_slots, 0);
      mesh_history_normal_force_.assign(n_mesh_slots, 0.0);
      mesh_history_count_.assign(std::size_t(p_.n_particles()) * system.walls.meshes.size(), 0);
      for (unsigned int k = 0; k < system.walls.planes.size(); ++k)
        if (system.walls.planes[k].servo.scheduled())
          servo_planes_.push_back(k);
      servo_half_.assign(servo_planes_.size(), 0.0);
      servo_accel_.assign(servo_planes_.size(), 0.0);
      servo_on_.assign(servo_planes_.size(), 0);
      max_radius_ = *std::max_element(p_.radius.begin(), p_.radius.end());
      min_radius_ = *std::min_element(p_.radius.begin(), p_.radius.end());
      n_owned_ = p_.n_particles();
      if (domain_)
        refuse_on_a_decomposition();
      if constexpr (Law::has_cohesion) // --- liquid bridges (cohesion::Capillary) ---
        {
          if (!system.walls.meshes.empty())
            throw InvalidParameter("CAP = 1 (liquid bridges)",
                                   "not implemented for mesh walls; a scene with mesh walls "
                                   "must be dry (CAP = 0)");
          wall_bridge_.assign(std::size_t(n_walls) * p_.n_particles(), 0);
          update_bridge_reach();
        }
    }

    /// A particle, or a node of a two-sided wall, that moves more than this fraction of the
    /// (smallest) particle radius in one step stops the run (BlowUpReport::Kind::
    /// excessive_displacement). Such a step cannot resolve a contact — the overlap of a sphere
    /// meeting a wall grows by that much between two force evaluations — and it is how spheres
    /// pass through two-sided walls and each other: a centre that crosses a face between two
    /// evaluations sees the face's other side. With this limit, two particles (each at most
    /// half a radius per step) can never cross each other unseen by the overlap check (that
    /// needs a relative step of (2 − f) (r_i + r_j) for an overlap fraction f < 1); a crossing of
    /// a two-sided wall, possible unseen once the relative step exceeds 2 (1 − f) r, is caught
    /// by a swept test of the centres against the wall's faces, run in the steps where a
    /// particle's step relative to the wall's reaches that bound.
    static constexpr double max_step_fraction = 0.5;

    void step(const unsigned long n_steps) override
    {
      using clock = std::chrono::steady_clock;
      if (!initialized_)
        {
          const auto t0 = clock::now();
          v_pred_ = p_.velocity;
          w_pred_ = p_.angular_velocity;
          for (MeshWall &m : system_.walls.meshes)
            {
              m.advance(0.0); // sets the rigid node velocities of a prescribed motion
              m.update_broad_phase(max_radius_);
            }
          if (domain_)
            rebuild_decomposed(true);
          else
            rebuild();
          const auto t1 = clock::now();
          if (!resumed_) // a resumed run integrates from the restored forces (resume_from())
            collectively([&] { compute_forces_tracked(); });
          resumed_ = false;
          unevaluated_from_ = p_.n_particles();
          times_.neighbor += seconds(t1 - t0);
          times_.force += seconds(clock::now() - t1);
          initialized_ = true;
        }
      const double half = 0.5 * dt_;
      for (unsigned long s = 0; s < n_steps; ++s)
        {
          const Index n = n_owned_; // the particles this stepper integrates (until a rebuild)
          const auto t0 = clock::now();
          double max_disp2 = 0.0;
          double max_step = 0.0; // largest displacement in this step / radius
          bool finite = true;
#pragma omp parallel for schedule(static) num_threads(n_threads_) if (parallel_) reduction(max : max_disp2, max_step) reduction(&& : finite)
          for (Index i = 0; i < n; ++i)
            {
              p_.velocity[i] += (half * p_.inverse_mass[i]) * p_.force[i];
              if constexpr (Law::rotational)
                p_.angular_velocity[i] += (half * p_.inverse_inertia[i]) * p_.torque[i];
              const Vec3 step = dt_ * p_.velocity[i];
              p_.position[i] += step;
              max_step = std::max(max_step, step.norm() / p_.radius[i]);
              predict(i); // v^{n+1}, ω^{n+1} for the dashpots
              const double d2 = (p_.position[i] - x_at_build_[i]).squaredNorm();
              max_disp2 = std::max(max_disp2, d2);
              finite = finite && std::isfinite(d2);
            }
          if (!finite)
            collectively([&] { report_non_finite(); });
          if (!servo_planes_.empty())
            servo_kick_drift();
          for (PlaneWall &w : system_.walls.planes)
            w.advance(dt_);
          for (CylinderWall &w : system_.walls.cylinders)
            w.advance(dt_);
          for (std::size_t k = 0; k < system_.walls.meshes.size(); ++k)
            {
              MeshWall &m = system_.walls.meshes[k];
              m.advance(dt_); // no-op for a surface an outside code moves
              if (m.broad_phase_needs_update(max_radius_)) // a static wall: nothing to do
                {
                  m.update_broad_phase(max_radius_);
                  meshes_always_ |= k < 64 ? std::uint64_t(1) << k : 0; // until the next rebuild
                }
            }
          system_.time += dt_;
          if (!servo_planes_.empty())
            servo_predict();
          collectively([&] { check_displacements(max_step); });
          const auto t1 = clock::now();
          if (domain_)
            {
              // every process rebuilds at the same steps: the largest displacement of all; and
              // every process stops at the same point when one found a blow-up
              double agreed[2] = {pending_blow_up_ ? 0.0 : max_disp2, failure_bid()};
              domain_->max_over_ranks(agreed);
              if (agreed[1] > no_failure)
                throw_agreed_blow_up(-agreed[1]);
              max_disp2 = agreed[0];
              if (4.0 * max_disp2 > skin_ * skin_)
                rebuild_decomposed(false);
              else
                {
                  domain_->update_ghosts(p_, n_owned_);
                  for (Index i = n_owned_; i < p_.n_particles(); ++i)
                    predict(i);
                }
            }
          else if (4.0 * max_disp2 > skin_ * skin_)
            rebuild();
          const auto t2 = clock::now();
          collectively([&] { compute_forces_tracked(); });
          unevaluated_from_ = p_.n_particles();
          const auto t3 = clock::now();
          const Index n_kicked = n_owned_; // a rebuild of a decomposition changes the owned set
#pragma omp parallel for schedule(static) num_threads(n_threads_) if (parallel_)
          for (Index i = 0; i < n_kicked; ++i)
            {
              p_.velocity[i] += (half * p_.inverse_mass[i]) * p_.force[i];
              if constexpr (Law::rotational)
                p_.angular_velocity[i] += (half * p_.inverse_inertia[i]) * p_.torque[i];
            }
          if (!servo_planes_.empty())
            servo_kick();
          if (dissipative_valid_)
            rebook_dissipation();
          const auto t4 = clock::now();
          times_.integrate += seconds(t1 - t0) + seconds(t4 - t3);
          times_.neighbor += seconds(t2 - t1);
          times_.force += seconds(t3 - t2);
          ++n_steps_;
        }
      if (domain_) // a failure in the last evaluation stops every process before it returns
        {
          double bid = failure_bid();
          domain_->max_over_ranks(std::span<double>(&bid, 1));
          if (bid > no_failure)
            throw_agreed_blow_up(-bid);
        }
    }

    std::vector<ParticleId> insert(std::span<const NewParticle> batch) override
    {
      for (std::size_t k = 0; k < batch.size(); ++k)
        if (batch[k].material >= system_.materials.size())
          throw InvalidParameter("material of inserted particle " + std::to_string(k),
                                 double(batch[k].material),
                                 "0 <= material < " + std::to_string(system_.materials.size()));
      if (domain_)
        {
          // every process checks the same step against the same size ranges (collective)
          const CriticalTimeStep now = critical_time_step_with(batch);
          if (dt_ > now.limit)
            throw InvalidParameter("inserted particles", dt_, too_large_step(now));
          if (initialized_) // every process inserts the batch; the first keeps it until it moves
            {
              const auto t0 = std::chrono::steady_clock::now();
              std::vector<ParticleId> ids;
              rebuild_decomposed(false, batch, &ids);
              times_.neighbor += seconds(std::chrono::steady_clock::now() - t0);
              return ids;
            }
          // before the first step every process holds the whole System: as one process
        }
      const Index n0 = p_.n_particles();
      std::vector<ParticleId> ids;
      ids.reserve(batch.size());
      try
        {
          for (const NewParticle &q : batch)
            {
              if (q.material >= system_.materials.size())
                throw InvalidParameter("material of inserted particle " +
                                         std::to_string(ids.size()),
                                       double(q.material),
                                       "0 <= material < " +
                                         std::to_string(system_.materials.size()));
              const Index k = system_.add_particle(q.position, q.radius, q.material, q.velocity,
                                                   q.convention);
              p_.angular_velocity[k] = q.angular_velocity;
              p_.force[k] = p_.mass[k] * system_.gravity; // free flight until the next evaluation
              ids.push_back(p_.id[k]);
            }
          if (!domain_) // checked above on a decomposition
            if (const CriticalTimeStep now = dem::critical_time_step(system_); dt_ > now.limit)
              throw InvalidParameter("inserted particles", dt_, too_large_step(now));
        }
      catch (...)
        {
          std::vector<Index> keep(n0);
          std::iota(keep.begin(), keep.end(), Index(0));
          p_.select(keep);
          throw;
        }
      const Index n = p_.n_particles();
      n_owned_ = n; // one process holds every particle
      for (Index i = n0; i < n; ++i)
        {
          max_radius_ = std::max(max_radius_, p_.radius[i]);
          min_radius_ = std::min(min_radius_, p_.radius[i]);
        }
      unevaluated_from_ = std::min(unevaluated_from_, n0); // placed, not yet evaluated
      // per-particle state, laid out by slot: the new slots come last, with empty histories
      if constexpr (Law::has_tangential)
        wall_history_.resize(std::size_t(n) * system_.walls.n_walls(), Vec3::Zero());
      wall_normal_force_.resize(std::size_t(n) * system_.walls.n_walls(), 0.0);
      if constexpr (Law::has_rolling_history)
        wall_roll_.resize(std::size_t(n) * system_.walls.n_walls(), Vec3::Zero());
      if constexpr (Law::has_cohesion)
        {
          wall_bridge_.resize(std::size_t(n) * system_.walls.n_walls(), 0);
          update_bridge_reach(); // larger particles may reach further
        }
      const std::size_t n_meshes = system_.walls.meshes.size();
      mesh_history_point_.resize(std::size_t(n) * n_meshes * mesh_history_slots, Vec3::Zero());
      if constexpr (Law::has_tangential)
        mesh_history_xi_.resize(mesh_history_point_.size(), Vec3::Zero());
      if constexpr (Law::has_rolling_history)
        mesh_history_roll_.resize(mesh_history_point_.size(), Vec3::Zero());
      mesh_history_weight_.resize(mesh_history_point_.size(), 0);
      mesh_history_normal_force_.resize(mesh_history_point_.size(), 0.0);
      mesh_history_count_.resize(std::size_t(n) * n_meshes, 0);
      if (initialized_)
        {
          const auto t0 = std::chrono::steady_clock::now();
          v_pred_.insert(v_pred_.end(), p_.velocity.begin() + n0, p_.velocity.end());
          if constexpr (Law::rotational)
            w_pred_.insert(w_pred_.end(), p_.angular_velocity.begin() + n0,
                           p_.angular_velocity.end());
          x_at_build_.insert(x_at_build_.end(), p_.position.begin() + n0, p_.position.end());
          // the list's slots are the current ones; the new particles have none
          std::vector<Index> list_slot(n);
          std::iota(list_slot.begin(), list_slot.begin() + n0, Index(0));
          std::fill(list_slot.begin() + n0, list_slot.end(), list_.n_rows());
          rebuild(&list_slot);
          times_.neighbor += seconds(std::chrono::steady_clock::now() - t0);
        }
      return ids;
    }

    std::size_t remove_if(const std::function<bool(Index)> &remove) override
    {
      if (domain_ && initialized_) // collective: each process its own particles
        {
          const auto t0 = std::chrono::steady_clock::now();
          double removed = double(rebuild_decomposed(false, {}, nullptr, &remove));
          domain_->sum_over_ranks(std::span<double>(&removed, 1));
          if (removed > 0)
            power_valid_ = false; // the last powers included the removed particles' contacts
          times_.neighbor += seconds(std::chrono::steady_clock::now() - t0);
          return static_cast<std::size_t>(removed);
        }
      // before the first step every process holds the whole System: as one process
      const Index n0 = p_.n_particles();
      std::vector<Index> keep;
      keep.reserve(n0);
      for (Index i = 0; i < n0; ++i)
        if (!remove(i))
          keep.push_back(i);
      if (keep.size() == n0)
        return 0;
      const auto t0 = std::chrono::steady_clock::now();
      p_.select(keep);
      n_owned_ = p_.n_particles();
      // slots below unevaluated_from_ that are kept stay below it, in order
      unevaluated_from_ = static_cast<Index>(
        std::lower_bound(keep.begin(), keep.end(), unevaluated_from_) - keep.begin());
      if (p_.n_particles() > 0)
        min_radius_ = *std::min_element(p_.radius.begin(), p_.radius.end());
      auto select_blocks = [&](auto &a, const std::size_t width) {
        auto b = a;
        b.resize(keep.size() * width);
        for (std::size_t k = 0; k < keep.size(); ++k)
          std::copy_n(a.begin() + std::size_t(keep[k]) * width, width, b.begin() + k * width);
        a.swap(b);
      };
      if constexpr (Law::has_tangential)
        select_blocks(wall_history_, system_.walls.n_walls());
      select_blocks(wall_normal_force_, system_.walls.n_walls());
      if constexpr (Law::has_rolling_history)
        select_blocks(wall_roll_, system_.walls.n_walls());
      if constexpr (Law::has_cohesion)
        select_blocks(wall_bridge_, system_.walls.n_walls());
      const std::size_t n_meshes = system_.walls.meshes.size();
      select_blocks(mesh_history_point_, n_meshes * mesh_history_slots);
      if constexpr (Law::has_tangential)
        select_blocks(mesh_history_xi_, n_meshes * mesh_history_slots);
      if constexpr (Law::has_rolling_history)
        select_blocks(mesh_history_roll_, n_meshes * mesh_history_slots);
      select_blocks(mesh_history_weight_, n_meshes * mesh_history_slots);
      select_blocks(mesh_history_normal_force_, n_meshes * mesh_history_slots);
      select_blocks(mesh_history_count_, n_meshes);
      if (initialized_)
        {
          select_blocks(v_pred_, 1);
          if constexpr (Law::rotational)
            select_blocks(w_pred_, 1);
          select_blocks(x_at_build_, 1);
          rebuild(&keep); // keep[k]: the slot the list knows particle k by
          power_valid_ = false; // the last powers included the removed particles' contacts
        }
      times_.neighbor += seconds(std::chrono::steady_clock::now() - t0);
      return n0 - keep.size();
    }

    double time_step() const override { return dt_; }
    Index n_owned_particles() const override { return n_owned_; }
    const CriticalTimeStep &critical_time_step() const override { return critical_; }
    std::string composition() const override { return Law::composition(); }
    bool rotational() const override { return Law::rotational; }
    std::size_t n_neighbor_entries() const override { return list_.n_entries(); }
    const PhaseTimes &phase_times() const override { return times_; }
    std::uint64_t n_steps() const override { return n_steps_; }
    const EnergyTally &energy_tally() const override { return tally_; }
    EnergyTracking energy_tracking() const override { return energy_; }
    void set_energy_tracking(const EnergyTracking tracking) override
    {
      if (tracking != energy_)
        power_valid_ = false; // the powers of the last evaluation are unknown or stale
      energy_ = tracking;
    }

    std::size_t n_contacts() const override
    {
      std::size_t count = 0;
      for_each_pair_contact([&](std::size_t, Index, Index, const contact::ContactInput &) { ++count; });
      if (domain_) // every pair once, over the processes (exact: a count below 2^53)
        {
          double total = double(count);
          domain_->sum_over_ranks(std::span<double>(&total, 1));
          count = static_cast<std::size_t>(total);
        }
      return count;
    }

    double contact_elastic_energy() const override
    {
      double e = 0.0;
      const std::size_t n_mat = system_.materials.size();
      for_each_pair_contact([&](const std::size_t k, const Index i, const Index j,
                                const contact::ContactInput &in) {
        const auto &c = pair_table_[p_.material[i] * n_mat + p_.material[j]];
        e += Law::elastic_energy(c, in, history_entry(k), roll_entry(k));
      });
      const unsigned int n_analytic =
        static_cast<unsigned int>(system_.walls.planes.size() + system_.walls.cylinders.size());
      const std::size_t n_meshes = system_.walls.meshes.size();
      for (Index i = 0; i < n_owned_; ++i)
        for_each_wall(i, [&](const unsigned int w, const WallCommon &, const WallContact &wc,
                             const int weight, const std::size_t q) {
          const auto &c = wall_table_[w * n_mat + p_.material[i]];
          contact::ContactInput in;
          in.overlap = wc.overlap;
          in.parameter = Law::Normal::wall_parameter(c, p_.radius[i], wc.effective_radius);
          Vec3 xi = Vec3::Zero(), roll = Vec3::Zero();
          if (w < n_analytic)
            {
              if constexpr (Law::has_tangential)
                xi = wall_history_[wall_slot(w, i)];
              if constexpr (Law::has_rolling_history)
                roll = wall_roll_[wall_slot(w, i)];
            }
          else
            {
              // the contacts come in the order of the last force evaluation, which stored the
              // history of the q-th one in slot q
              const std::size_t pm = std::size_t(i) * n_meshes + (w - n_analytic);
              if (q < mesh_history_count_[pm])
                {
                  if constexpr (Law::has_tangential)
                    xi = mesh_history_xi_[pm * mesh_history_slots + q];
                  if constexpr (Law::has_rolling_history)
                    roll = mesh_history_roll_[pm * mesh_history_slots + q];
                }
            }
          // a mesh term carries its Euler weight
          e += weight * Law::elastic_energy(c, in, xi, roll);
        });
      if constexpr (Law::has_cohesion)
        e += bridge_energy();
      if (domain_) // each process's pairs and wall contacts, in rank order
        domain_->sum_over_ranks(std::span<double>(&e, 1));
      return e;
    }

    std::vector<PairContactRecord> pair_contacts() const override
    {
      std::vector<PairContactRecord> out;
      for_each_pair_contact([&](const std::size_t k, const Index i, const Index j,
                                const contact::ContactInput &in) {
        out.push_back({p_.id[i], p_.id[j], in.overlap, pair_force_[column_pos_[k]],
                       history_entry(k), roll_entry(k)});
      });
      return out;
    }

    void write_state(std::ostream &out) const override
    {
      if (domain_)
        throw InvalidParameter("write_state() of a decomposed stepper", 0.0,
                               "a decomposed run is checkpointed through resume_state()");
      using namespace checkpoint_io;
      write_string(out, Law::composition());
      write<double>(out, dt_);
      write<double>(out, skin_);
      write<double>(out, max_overlap_fraction_);
      write<std::uint64_t>(out, p_.n_particles());
      write<std::uint64_t>(out, system_.walls.n_walls());
      write<std::uint64_t>(out, system_.walls.meshes.size());
      write<std::uint8_t>(out, initialized_);
      write<std::uint64_t>(out, n_steps_);
      write<std::uint64_t>(out, times_.n_rebuilds);
      write<EnergyTally>(out, tally_);
      write<PowerSums>(out, last_power_);
      write<std::uint8_t>(out, power_valid_);
      if (!initialized_)
        return;
      // the neighbour list is rebuilt from its reference positions on reading; its hash checks
      // that the rebuild gave the same list
      write_array(out, x_at_build_);
      write<std::uint64_t>(out, list_.n_entries());
      write<std::uint64_t>(out, neighbor_list_hash(list_));
      write_array(out, history_);
      write_array(out, wall_history_);
      write_array(out, mesh_history_point_);
      write_array(out, mesh_history_xi_);
      write_array(out, mesh_history_weight_);
      write_array(out, mesh_history_count_);
      if constexpr (Law::has_rolling_history) // EPSD rolling springs (format version 4)
        {
          write_array(out, roll_);
          write_array(out, wall_roll_);
          write_array(out, mesh_history_roll_);
        }
      write_array(out, v_pred_);
      write_array(out, w_pred_);
      write_array(out, pair_force_);
      write_array(out, normal_force_); // format version 6
      write_array(out, wall_normal_force_);
      write_array(out, mesh_history_normal_force_);
      write_array(out, plane_reach_);
      if constexpr (Law::has_cohesion)
        {
          write<double>(out, bridge_reach_); // the list's reach: particles may have been removed
          write_array(out, bridge_);
          write_array(out, wall_bridge_);
        }
      write<std::uint64_t>(out, planes_always_);
      write<std::uint64_t>(out, plane_pose_.size());
      for (const PlaneWall &w : plane_pose_)
        {
          write_vec3(out, w.origin);
          write_vec3(out, w.normal);
          write_vec3(out, w.u);
          write_vec3(out, w.v);
        }
    }

    void read_state(std::istream &in) override
    {
      if (domain_)
        throw InvalidParameter("read_state() of a decomposed stepper", 0.0,
                               "a decomposed run restarts through resume_from()");
      using namespace checkpoint_io;
      // everything that must match is checked before anything is changed
      expect_equal(read_string(in, "the law composition"), Law::composition(),
                   "contact law composition");
      expect_equal(read<double>(in, "dt"), dt_, "time step [s]");
      expect_equal(read<double>(in, "skin"), skin_, "neighbour skin [m]");
      expect_equal(read<double>(in, "max overlap fraction"), max_overlap_fraction_,
                   "max overlap fraction");
      expect_equal<std::uint64_t>(read<std::uint64_t>(in, "particle count"), p_.n_particles(),
                                  "number of particles");
      expect_equal<std::uint64_t>(read<std::uint64_t>(in, "wall count"), system_.walls.n_walls(),
                                  "number of walls");
      expect_equal<std::uint64_t>(read<std::uint64_t>(in, "mesh count"),
                                  system_.walls.meshes.size(), "number of mesh walls");
      const bool initialized = read<std::uint8_t>(in, "stepper state") != 0;
      n_steps_ = read<std::uint64_t>(in, "step counter");
      times_.n_rebuilds = read<std::uint64_t>(in, "rebuild counter");
      tally_ = read<EnergyTally>(in, "energy tally");
      last_power_ = read<PowerSums>(in, "energy tally");
      power_valid_ = read<std::uint8_t>(in, "energy tally") != 0;
      initialized_ = initialized;
      if (!initialized)
        {
          // the first step() initialises from the restored System, as it would have; what this
          // stepper may have accumulated is dropped, as if it were new
          list_ = NeighborList{};
          history_.clear();
          std::fill(wall_history_.begin(), wall_history_.end(), Vec3::Zero());
          normal_force_.clear();
          std::fill(wall_normal_force_.begin(), wall_normal_force_.end(), 0.0);
          std::fill(mesh_history_point_.begin(), mesh_history_point_.end(), Vec3::Zero());
          std::fill(mesh_history_xi_.begin(), mesh_history_xi_.end(), Vec3::Zero());
          std::fill(mesh_history_weight_.begin(), mesh_history_weight_.end(), 0);
          std::fill(mesh_history_normal_force_.begin(), mesh_history_normal_force_.end(), 0.0);
          std::fill(mesh_history_count_.begin(), mesh_history_count_.end(), 0);
          roll_.clear();
          std::fill(wall_roll_.begin(), wall_roll_.end(), Vec3::Zero());
          std::fill(mesh_history_roll_.begin(), mesh_history_roll_.end(), Vec3::Zero());
          bridge_.clear();
          std::fill(wall_bridge_.begin(), wall_bridge_.end(), 0);
          return;
        }
      const std::int64_t n = p_.n_particles();
      const std::int64_t n_walls = system_.walls.n_walls();
      const std::int64_t n_mesh_slots =
        n * std::int64_t(system_.walls.meshes.size() * mesh_history_slots);
      read_array(in, x_at_build_, "neighbour-list reference positions", n);
      const auto n_entries = read<std::uint64_t>(in, "neighbour list");
      const auto list_hash = read<std::uint64_t>(in, "neighbour list");
      read_array(in, history_, "pair contact history",
                 Law::has_tangential ? std::int64_t(n_entries) : 0);
      read_array(in, wall_history_, "wall contact history",
                 Law::has_tangential ? n * n_walls : 0);
      read_array(in, mesh_history_point_, "mesh contact points", n_mesh_slots);
      read_array(in, mesh_history_xi_, "mesh contact history",
                 Law::has_tangential ? n_mesh_slots : 0);
      read_array(in, mesh_history_weight_, "mesh contact weights", n_mesh_slots);
      read_array(in, mesh_history_count_, "mesh contact counts",
                 n * std::int64_t(system_.walls.meshes.size()));
      if constexpr (Law::has_rolling_history)
        {
          read_array(in, roll_, "pair rolling springs", std::int64_t(n_entries));
          read_array(in, wall_roll_, "wall rolling springs", n * n_walls);
          read_array(in, mesh_history_roll_, "mesh rolling springs", n_mesh_slots);
        }
      read_array(in, v_pred_, "predicted velocities", n);
      read_array(in, w_pred_, "predicted angular velocities", n);
      read_array(in, pair_force_, "pair forces", std::int64_t(n_entries));
      read_array(in, normal_force_, "pair normal forces", std::int64_t(n_entries));
      read_array(in, wall_normal_force_, "wall normal forces", n * n_walls);
      read_array(in, mesh_history_normal_force_, "mesh contact normal forces", n_mesh_slots);
      read_array(in, plane_reach_, "plane reach", n);
      if constexpr (Law::has_cohesion)
        {
          bridge_reach_ = read<double>(in, "liquid bridge reach");
          if (!(bridge_reach_ >= 0.0 && std::isfinite(bridge_reach_)))
            throw FormatError("the liquid bridge reach in the checkpoint is " +
                              std::to_string(bridge_reach_) + " m");
          read_array(in, bridge_, "liquid bridges of pairs", std::int64_t(n_entries));
          read_array(in, wall_bridge_, "liquid bridges of walls", n * n_walls);
        }
      planes_always_ = read<std::uint64_t>(in, "plane culling state");
      const auto n_poses = read<std::uint64_t>(in, "plane culling state");
      if (n_poses > system_.walls.planes.size())
        throw FormatError("the plane culling state names " + std::to_string(n_poses) +
                          " planes; the scene has " +
                          std::to_string(system_.walls.planes.size()));
      plane_pose_.assign(system_.walls.planes.begin(), system_.walls.planes.begin() + n_poses);
      for (PlaneWall &w : plane_pose_)
        {
          w.origin = read_vec3(in, "plane culling state");
          w.normal = read_vec3(in, "plane culling state");
          w.u = read_vec3(in, "plane culling state");
          w.v = read_vec3(in, "plane culling state");
        }

      // the list as it was built: the same particles (slot order, radii, fixed state) at the
      // positions of that build give the same list, entry for entry
      ParticleStore at_build = p_;
      at_build.position = x_at_build_;
      NeighborList rebuilt;
      rebuilt.build(at_build, list_skin(), n_threads_);
      if (rebuilt.n_entries() != n_entries || neighbor_list_hash(rebuilt) != list_hash)
        throw FormatError("the neighbour list rebuilt from the stored reference positions differs "
                          "from the one stored (" +
                          std::to_string(rebuilt.n_entries()) + " entries against " +
                          std::to_string(n_entries) + ")");
      adopt_list(std::move(rebuilt)); // pair_force_ as read (its size is the list's)
      for (MeshWall &m : system_.walls.meshes)
        m.update_broad_phase(max_radius_); // as after the step that was checkpointed
      update_mesh_reach(); // from the restored reference positions; culling changes no contact
      unevaluated_from_ = initialized_ ? p_.n_particles() : 0;
      // the nodal loads were restored with the System: which nodes this stepper loaded before
      // says nothing about them, so the next evaluation clears them in full (a stepper that had
      // stepped before the restore kept stale loads on the other nodes)
      mesh_loads_cleared_ = false;
      mesh_loaded_nodes_.clear();
    }

    ResumeState resume_state() const override
    {
      refuse_resume("resume_state()");
      ResumeState r;
      r.tally = tally_;
      r.last_power = power_values(last_power_);
      r.power_valid = power_valid_;
      r.n_steps = n_steps_;
      r.n_rebuilds = times_.n_rebuilds;
      if (resumed_rows_) // resumed, not stepped yet: the rows it was given (every particle)
        {
          r.initialized = true;
          r.rows = *resumed_rows_;
        }
      else if (initialized_)
        {
          r.initialized = true;
          r.rows = export_particle_state(n_owned_);
        }
      return r;
    }

    void resume_from(ResumeState state) override
    {
      refuse_resume("resume_from()");
      if (initialized_ || resumed_)
        throw InvalidParameter("resume_from() after the first step", double(n_steps_),
                               "call it on a new stepper, before it steps");
      tally_ = state.tally;
      last_power_ = power_sums(state.last_power);
      power_valid_ = state.power_valid;
      n_steps_ = state.n_steps;
      times_.n_rebuilds = state.n_rebuilds;
      if (!state.initialized)
        return; // the first step starts as a new stepper's would
      const Index n = p_.n_particles();
      if (state.rows.n_rows() != std::size_t(n))
        throw InvalidParameter("resume_from(): rows of contact state", double(state.rows.n_rows()),
                               "one per particle of the System: " + std::to_string(n));
      resumed_ = true;
      if (domain_) // each process keeps its share with its rows at the first step
        {
          resumed_rows_ = std::move(state.rows);
          return;
        }
      // one process: the first step's build now (rebuild() re-sorts the slots), then each
      // particle's state from its row, found by stable id
      std::unordered_map<ParticleId, std::size_t> row_of_id;
      row_of_id.reserve(n);
      for (Index i = 0; i < n; ++i)
        row_of_id.emplace(p_.id[i], i);
      v_pred_ = p_.velocity;
      w_pred_ = p_.angular_velocity;
      for (MeshWall &m : system_.walls.meshes)
        m.update_broad_phase(max_radius_); // as after the step the state was taken at
      // the list as the stopped run last built it: at the reference positions of its rows (so
      // that write_state()'s list hash is that of those positions, and the rebuild schedule
      // goes on as it would have)
      std::vector<Vec3> now = p_.position;
      for (Index i = 0; i < n; ++i)
        std::memcpy(p_.position[i].data(), state.rows.row(i).data(), sizeof(Vec3));
      rebuild();
      std::vector<std::size_t> row_of_slot(n);
      for (Index k = 0; k < n; ++k)
        {
          row_of_slot[k] = row_of_id.at(p_.id[k]);
          p_.position[k] = now[row_of_slot[k]];
        }
      times_.n_rebuilds = state.n_rebuilds; // that build was the stopped run's
      import_particle_state(state.rows, row_of_slot);
      update_mesh_reach(); // with the contacts the rows brought
      // the nodal loads were restored with the System: the next evaluation clears them in full
      mesh_loads_cleared_ = false;
      mesh_loaded_nodes_.clear();
      initialized_ = true;
      unevaluated_from_ = n;
    }

  private:
    /// ResumeState holds no liquid bridges.
    void refuse_resume(const std::string &call) const
    {
      if constexpr (Law::has_cohesion)
        throw InvalidParameter(call + " with liquid bridges (CAP = 1)", 1.0,
                               "not available: the bridges are not in its rows");
    }

    /**
     * Runs `detect` (a check that may throw BlowUp). Without a decomposition the BlowUp goes
     * on; with one it is kept, the process goes on with the step's collectives, and every
     * process throws at the next agreement (the displacement reduction of the next step, or the
     * end of step()): a process that threw alone would leave the others waiting.
     */
    template <class Detect> void collectively(const Detect &detect)
    {
      if (!domain_)
        return detect();
      try
        {
          detect();
        }
      catch (const BlowUp &e)
        {
          if (!pending_blow_up_) // the first failure is the one to report
            pending_blow_up_.emplace(e);
        }
    }

    /// The bid of a process without a failure in the blow-up agreement.
    static constexpr double no_failure = -std::numeric_limits<double>::infinity();

    /// This process's bid in the blow-up agreement: −(time of its failure), else no_failure; the
    /// largest bid is the earliest failure.
    double failure_bid() const
    {
      return pending_blow_up_ ? -pending_blow_up_->report().time : no_failure;
    }

    /**
     * Throws the agreed BlowUp, the earliest failure (at `time`) and of the processes that
     * found one then the lowest rank (a second reduction, made only on a failure): that process
     * throws its own report, the others one naming it.
     */
    [[noreturn]] void throw_agreed_blow_up(const double time)
    {
      const bool mine = pending_blow_up_ && pending_blow_up_->report().time == time;
      double rank_bid = mine ? double(domain_->size() - domain_->rank()) : 0.0;
      domain_->max_over_ranks(std::span<double>(&rank_bid, 1));
      const int process = domain_->size() - static_cast<int>(rank_bid);
      if (mine && process == domain_->rank())
        {
          BlowUpReport r = pending_blow_up_->report();
          r.process = process;
          pending_blow_up_.reset();
          throw BlowUp(std::move(r));
        }
      BlowUpReport r;
      r.time = time;
      r.process = process;
      r.elsewhere = true;
      r.time_step = dt_;
      r.critical_time_step = critical_.limit;
      pending_blow_up_.reset();
      throw BlowUp(std::move(r));
    }

    /**
     * Sets the contact state from rows (export_particle_state()'s form): the walls of owned slot
     * k from row row_of_slot[k], and each entry of the list from the records of an owned
     * particle of its pair, keyed by the partner's stable id (ξ and q turned to the row
     * particle's side). Entries without a record start with no state.
     */
    void import_particle_state(const ParticleRows &rows, const std::vector<std::size_t> &row_of_slot,
                               std::vector<Vec3> *reference = nullptr)
    {
      const Index n = p_.n_particles();
      const Index n_own = static_cast<Index>(row_of_slot.size());
      const unsigned int nw = system_.walls.n_walls();
      wall_normal_force_.assign(std::size_t(n) * nw, 0.0);
      if constexpr (Law::has_tangential)
        wall_history_.assign(std::size_t(n) * nw, Vec3::Zero());
      if constexpr (Law::has_rolling_history)
        wall_roll_.assign(std::size_t(n) * nw, Vec3::Zero());
      const std::size_t n_meshes = system_.walls.meshes.size();
      const std::size_t n_mesh_slots = std::size_t(n) * n_meshes * mesh_history_slots;
      mesh_history_point_.assign(n_mesh_slots, Vec3::Zero());
      if constexpr (Law::has_tangential)
        mesh_history_xi_.assign(n_mesh_slots, Vec3::Zero());
      if constexpr (Law::has_rolling_history)
        mesh_history_roll_.assign(n_mesh_slots, Vec3::Zero());
      mesh_history_weight_.assign(n_mesh_slots, 0);
      mesh_history_normal_force_.assign(n_mesh_slots, 0.0);
      mesh_history_count_.assign(std::size_t(n) * n_meshes, 0);
      std::vector<std::size_t> record_start(std::size_t(n_own) + 1, 0);
      std::vector<PairRecord> records;
      for (Index k = 0; k < n_own; ++k)
        {
          const std::span<const std::byte> row = rows.row(row_of_slot[k]);
          std::size_t at = 0;
          auto get = [&](void *data, const std::size_t bytes) {
            if (at + bytes > row.size())
              throw std::logic_error("a particle's row of contact state is truncated");
            std::memcpy(data, row.data() + at, bytes);
            at += bytes;
          };
          Vec3 x_build;
          get(x_build.data(), sizeof(Vec3));
          if (reference)
            (*reference)[k] = x_build;
          for (unsigned int w = 0; w < nw; ++w)
            {
              const std::size_t s = wall_slot(w, k);
              get(&wall_normal_force_[s], sizeof(double));
              if constexpr (Law::has_tangential)
                get(wall_history_[s].data(), sizeof(Vec3));
              if constexpr (Law::has_rolling_history)
                get(wall_roll_[s].data(), sizeof(Vec3));
            }
          for (std::size_t m = 0; m < n_meshes; ++m)
            {
              const std::size_t pm = std::size_t(k) * n_meshes + m;
              unsigned char contacts = 0;
              get(&contacts, 1);
              if (contacts > mesh_history_slots)
                throw std::logic_error("a particle's row holds more mesh contacts than slots");
              mesh_history_count_[pm] = contacts;
              for (std::size_t q = 0; q < contacts; ++q)
                {
                  const std::size_t h = pm * mesh_history_slots + q;
                  get(mesh_history_point_[h].data(), sizeof(Vec3));
                  if constexpr (Law::has_tangential)
                    get(mesh_history_xi_[h].data(), sizeof(Vec3));
                  if constexpr (Law::has_rolling_history)
                    get(mesh_history_roll_[h].data(), sizeof(Vec3));
                  get(&mesh_history_weight_[h], sizeof(signed char));
                  get(&mesh_history_normal_force_[h], sizeof(double));
                }
            }
          std::uint32_t count = 0;
          get(&count, sizeof(count));
          const std::size_t first = records.size();
          for (std::uint32_t q = 0; q < count; ++q)
            {
              PairRecord r{0, 0.0, Vec3::Zero(), Vec3::Zero()};
              get(&r.partner, sizeof(r.partner));
              get(&r.normal_force, sizeof(double));
              if constexpr (Law::has_tangential)
                get(r.xi.data(), sizeof(Vec3));
              if constexpr (Law::has_rolling_history)
                get(r.roll.data(), sizeof(Vec3));
              records.push_back(r);
            }
          std::sort(records.begin() + first, records.end(),
                    [](const PairRecord &a, const PairRecord &b) { return a.partner < b.partner; });
          record_start[k + 1] = records.size();
        }
      auto find = [&](const Index owner, const ParticleId partner) -> const PairRecord * {
        const auto begin = records.begin() + record_start[owner];
        const auto end = records.begin() + record_start[owner + 1];
        const auto it = std::lower_bound(
          begin, end, partner, [](const PairRecord &r, const ParticleId id) { return r.partner < id; });
        return it != end && it->partner == partner ? &*it : nullptr;
      };
      normal_force_.assign(list_.n_entries(), 0.0);
      if constexpr (Law::has_tangential)
        history_.assign(list_.n_entries(), Vec3::Zero());
      if constexpr (Law::has_rolling_history)
        roll_.assign(list_.n_entries(), Vec3::Zero());
      for (Index a = 0; a < list_.n_rows(); ++a)
        for (std::size_t k = list_.row_start[a]; k < list_.row_start[a + 1]; ++k)
          {
            const Index b = list_.neighbor[k];
            // from a's records as they are, or from b's with ξ and q turned to a's side
            const PairRecord *r = a < n_own ? find(a, p_.id[b]) : find(b, p_.id[a]);
            if (!r)
              continue;
            const double sign = a < n_own ? 1.0 : -1.0;
            normal_force_[k] = r->normal_force;
            if constexpr (Law::has_tangential)
              history_[k] = sign * r->xi;
            if constexpr (Law::has_rolling_history)
              roll_[k] = sign * r->roll;
          }
    }

  private:
    /**
     * Pressure-controlled planes (PlaneServo), integrated with the particles' velocity Verlet:
     *
     *     v^{n+½} = v^n + (Δt/2M) (p A^n + F^n·n − c v^n)              (first half kick)
     *     x^{n+1} = x^n + Δt v^{n+½} n                                  (drift, PlaneWall::advance)
     *     v^{n+1} = [v^{n+½} + (Δt/2M) (p A^{n+1} + F^{n+1}·n)] / (1 + cΔt/2M)   (second)
     *
     * (the dashpot −c v taken at v^n and v^{n+1}: the trapezoidal rule; without damping exactly
     * velocity Verlet, x = ½ a t² for a constant load). During the force evaluation the wall's
     * velocity is the predictor v^{n+½} + (Δt/2M)(…)^n, as the particles' dashpots use
     * (v_pred_). The step's state lives in the wall (origin, velocity, force), which the
     * checkpoint stores; servo_half_ and servo_accel_ hold values within one step only. A step
     * that starts at t ≥ release_time moves the wall at its release velocity (servo_on_ false);
     * a wall held until its release (PlaneServo::held_until_release) rests before it.
     */
    void servo_kick_drift()
    {
      const double half = 0.5 * dt_;
      for (std::size_t k = 0; k < servo_planes_.size(); ++k)
        {
          const unsigned int pl = servo_planes_[k];
          PlaneWall &w = system_.walls.planes[pl];
          servo_on_[k] = w.servo.active() && system_.time < w.servo.release_time;
          if (!servo_on_[k] && system_.time < w.servo.release_time) // held still
            {
              w.velocity.setZero();
              continue;
            }
          if (!servo_on_[k])
            {
              const double ramp = w.servo.release_ramp;
              const double since = system_.time - w.servo.release_time;
              w.velocity = ramp > since ? (since / ramp) * w.servo.release_velocity
                                        : w.servo.release_velocity;
              continue;
            }
          servo_accel_[k] = system_.walls.servo_force(pl) / w.servo.mass;
          servo_half_[k] = w.velocity.dot(w.normal) + half * servo_accel_[k];
          w.velocity = servo_half_[k] * w.normal; // PlaneWall::advance drifts with it
        }
    }

    /// The predicted v^{n+1} of each servo plane for the coming force evaluation.
    void servo_predict()
    {
      for (std::size_t k = 0; k < servo_planes_.size(); ++k)
        {
          PlaneWall &w = system_.walls.planes[servo_planes_[k]];
          if (servo_on_[k])
            w.velocity = (servo_half_[k] + 0.5 * dt_ * servo_accel_[k]) * w.normal;
        }
    }

    /// The second half kick of the servo planes, with the new load and area.
    void servo_kick()
    {
      const double half = 0.5 * dt_;
      for (std::size_t k = 0; k < servo_planes_.size(); ++k)
        {
          if (!servo_on_[k])
            continue;
          const unsigned int pl = servo_planes_[k];
          PlaneWall &w = system_.walls.planes[pl];
          const double load =
            w.servo.pressure * system_.walls.servo_area(pl) + w.force.dot(w.normal);
          const double v = (servo_half_[k] + half * load / w.servo.mass) /
                           (1.0 + half * w.servo.damping / w.servo.mass);
          w.velocity = v * w.normal;
        }
    }

    /// FNV-1a-64 of a neighbour list's rows and entries.
    static std::uint64_t neighbor_list_hash(const NeighborList &list)
    {
      std::uint64_t h = fnv1a_offset;
      h = fnv1a_64(list.row_start.data(), list.row_start.size() * sizeof(std::size_t), h);
      return fnv1a_64(list.neighbor.data(), list.neighbor.size() * sizeof(Index), h);
    }

    static void permute_array(std::vector<Vec3> &a, const std::vector<Index> &order)
    {
      std::vector<Vec3> b(a.size());
      for (std::size_t k = 0; k < order.size(); ++k)
        b[k] = a[order[k]];
      a.swap(b);
    }

    static double seconds(const std::chrono::steady_clock::duration d)
    {
      return std::chrono::duration<double>(d).count();
    }

    Vec3 history_entry(const std::size_t k) const
    {
      if constexpr (Law::has_tangential)
        return history_[k];
      else
        return Vec3::Zero();
    }

    /// The EPSD rolling spring q of entry k (zero without a rolling history).
    Vec3 roll_entry(const std::size_t k) const
    {
      if constexpr (Law::has_rolling_history)
        return roll_[k];
      else
        return Vec3::Zero();
    }

    /// Calls f(k, i, j, geometry-only input) for every overlapping entry of the rows this
    /// process owns (diagnostics, not hot): on a decomposition each pair is in the row of one
    /// owned particle of one process, so the processes' calls together visit every pair once.
    template <class F>
    void for_each_pair_contact(F &&f) const
    {
      const std::size_t n_mat = system_.materials.size();
      for (Index i = 0; i < std::min(list_.n_rows(), n_owned_); ++i)
        for (std::size_t k = list_.row_start[i]; k < list_.row_start[i + 1]; ++k)
          {
            const Index j = list_.neighbor[k];
            const double rsum = p_.radius[i] + p_.radius[j];
            const double dist = (p_.position[i] - p_.position[j]).norm();
            if (dist >= rsum)
              continue;
            contact::ContactInput in;
            in.overlap = rsum - dist;
            in.parameter = Law::Normal::pair_parameter(
              pair_table_[p_.material[i] * n_mat + p_.material[j]], p_.radius[i], p_.radius[j]);
            f(k, i, j, in);
          }
    }

    /// Calls f(w, wall, contact, weight, q) for every wall contact of particle i: weight is the
    /// Euler weight of a mesh contact (1 for analytic walls), q its index among the mesh's
    /// contacts of i (0 for analytic walls).
    template <class F>
    void for_each_wall(const Index i, F &&f) const
    {
      WallContact wc;
      unsigned int w = 0;
      for (const PlaneWall &wall : system_.walls.planes)
        {
          if (wall.contact(p_.position[i], p_.radius[i], wc))
            f(w, wall, wc, 1, std::size_t(0));
          ++w;
        }
      for (const CylinderWall &wall : system_.walls.cylinders)
        {
          if (wall.contact(p_.position[i], p_.radius[i], wc))
            f(w, wall, wc, 1, std::size_t(0));
          ++w;
        }
      std::vector<MeshContact> found;
      for (const MeshWall &wall : system_.walls.meshes)
        {
          wall.contacts(p_.position[i], p_.radius[i], found);
          for (std::size_t q = 0; q < found.size(); ++q)
            {
              const MeshContact &c = found[q];
              f(w, wall, WallContact{c.normal, c.point, c.overlap, c.effective_radius}, c.weight,
                q);
            }
          ++w;
        }
    }

    /// The predicted v^{n+1}, ω^{n+1} of slot i for the dashpots: the half-step velocity plus the
    /// last force. One function for owned particles and ghosts, so that both get the same bits.
    void predict(const Index i)
    {
      const double half = 0.5 * dt_;
      v_pred_[i] = p_.velocity[i] + (half * p_.inverse_mass[i]) * p_.force[i];
      if constexpr (Law::rotational)
        w_pred_[i] = p_.angular_velocity[i] + (half * p_.inverse_inertia[i]) * p_.torque[i];
    }

    /// The valid range of InvalidParameter("inserted particles").
    std::string too_large_step(const CriticalTimeStep &now) const
    {
      std::ostringstream range;
      range.precision(6);
      range << "dt <= " << now.limit << " s, the critical step with the inserted particles ("
            << now.governing << "); the step in use is " << dt_
            << " s, chosen for the particles present when the stepper was made";
      return range.str();
    }

    /**
     * Collective on a decomposition: the critical step of every process's particles with
     * `batch` added. It depends only on each material's radius ranges (movable and fixed,
     * time_step.cpp), so the ranges are reduced over the processes and the step is that of a
     * System holding one particle per range end: the same on every process, and the step of
     * the whole set.
     */
    CriticalTimeStep critical_time_step_with(std::span<const NewParticle> batch) const
    {
      const std::size_t n_mat = system_.materials.size();
      // per material: −movable min, movable max, −fixed min, fixed max (max-reduced)
      const double none = -std::numeric_limits<double>::infinity();
      std::vector<double> range(4 * n_mat, none);
      auto add = [&](const unsigned int m, const double r, const bool fixed) {
        double *g = &range[4 * m + (fixed ? 2 : 0)];
        g[0] = std::max(g[0], -r);
        g[1] = std::max(g[1], r);
      };
      // before the first step every process holds them all: the first counts them
      if (initialized_ || domain_->rank() == 0)
        for (Index i = 0; i < n_owned_; ++i)
          add(p_.material[i], p_.radius[i], p_.inverse_mass[i] == 0.0);
      for (const NewParticle &q : batch)
        add(q.material, q.radius, false);
      domain_->max_over_ranks(range);
      System ends;
      ends.materials = system_.materials;
      ends.contact = system_.contact;
      ends.walls = system_.walls;
      ends.gravity = system_.gravity;
      double far = 0.0;
      for (unsigned int m = 0; m < n_mat; ++m)
        for (int fixed = 0; fixed < 2; ++fixed)
          for (const double r : {-range[4 * m + 2 * fixed], range[4 * m + 2 * fixed + 1]})
            if (std::isfinite(r) && r > 0.0)
              {
                const Index k = ends.add_particle(Vec3(far += 1e3, 0, 0), r, m);
                if (fixed)
                  ends.particles.inverse_mass[k] = ends.particles.inverse_inertia[k] = 0.0;
              }
      return dem::critical_time_step(ends);
    }

    /// Throws InvalidParameter for what a decomposed stepper cannot do yet (StepperOptions::
    /// decomposition), naming it.
    void refuse_on_a_decomposition() const
    {
      auto refuse = [](const std::string &what, const double value) {
        throw InvalidParameter(what + " on a decomposition over processes", value,
                               "not available yet: run it on one process");
      };
      if (!servo_planes_.empty())
        refuse("pressure-controlled or held plane walls", double(servo_planes_.size()));
      if constexpr (Law::has_cohesion)
        refuse("liquid bridges (CAP = 1)", 1.0);
    }

    /// What travels with an owned particle besides its ParticleStore record: its analytic-wall
    /// contact state, then its pair contacts (partner id, normal force, ξ, q from its side).
    struct PairRecord
    {
      ParticleId partner;
      double normal_force;
      Vec3 xi, roll;
    };

    std::size_t wall_state_bytes() const
    {
      const std::size_t nw = system_.walls.n_walls();
      return nw * (sizeof(double) + (Law::has_tangential ? sizeof(Vec3) : 0) +
                   (Law::has_rolling_history ? sizeof(Vec3) : 0));
    }

    /// Bytes of one mesh contact record in a particle's row: contact point, ξ, q, Euler weight,
    /// last normal force.
    static constexpr std::size_t mesh_record_bytes =
      sizeof(Vec3) + (Law::has_tangential ? sizeof(Vec3) : 0) +
      (Law::has_rolling_history ? sizeof(Vec3) : 0) + sizeof(signed char) + sizeof(double);

    /// Bytes of particle i's mesh block: per mesh its contact count and records.
    std::size_t mesh_state_bytes(const Index i) const
    {
      const std::size_t n_meshes = system_.walls.meshes.size();
      std::size_t bytes = 0;
      for (std::size_t m = 0; m < n_meshes; ++m)
        bytes += 1 + mesh_history_count_[std::size_t(i) * n_meshes + m] * mesh_record_bytes;
      return bytes;
    }

    /// Bytes of one pair record in a particle's row.
    static constexpr std::size_t pair_record_bytes =
      sizeof(ParticleId) + sizeof(double) + (Law::has_tangential ? sizeof(Vec3) : 0) +
      (Law::has_rolling_history ? sizeof(Vec3) : 0);

    /// One row per slot [0, n_own): the analytic-wall block, the mesh block (per mesh wall the
    /// contact count and its records), the number of pair records (uint32) and the records of
    /// the pairs with any state, from the particle's side. Written in place: two passes over
    /// the list (count, then fill), no allocation per particle.
    ParticleRows export_particle_state(const Index n_own) const
    {
      const unsigned int nw = system_.walls.n_walls();
      auto has_state = [&](const std::size_t k) {
        bool any = normal_force_.size() > k && normal_force_[k] != 0.0;
        if constexpr (Law::has_tangential)
          any = any || !is_zero_bits(history_[k]);
        if constexpr (Law::has_rolling_history)
          any = any || !is_zero_bits(roll_[k]);
        return any;
      };
      std::vector<std::uint32_t> count(n_own, 0);
      for (Index a = 0; a < list_.n_rows(); ++a)
        for (std::size_t k = list_.row_start[a]; k < list_.row_start[a + 1]; ++k)
          if (has_state(k))
            {
              if (a < n_own)
                ++count[a];
              if (const Index b = list_.neighbor[k]; b < n_own)
                ++count[b];
            }
      ParticleRows rows;
      rows.start.assign(std::size_t(n_own) + 1, 0);
      const std::size_t head = sizeof(Vec3) + wall_state_bytes() + sizeof(std::uint32_t);
      for (Index i = 0; i < n_own; ++i)
        rows.start[i + 1] =
          rows.start[i] + head + mesh_state_bytes(i) + count[i] * pair_record_bytes;
      rows.data.resize(rows.start.back());
      std::vector<std::size_t> cursor(n_own);
      auto put = [&](std::size_t &at, const void *data, const std::size_t bytes) {
        std::memcpy(rows.data.data() + at, data, bytes);
        at += bytes;
      };
      for (Index i = 0; i < n_own; ++i)
        {
          std::size_t at = rows.start[i];
          // where the particle was at the last build: the rebuild schedule resumes from it
          const Vec3 &reference = std::size_t(i) < x_at_build_.size() ? x_at_build_[i] : p_.position[i];
          put(at, reference.data(), sizeof(Vec3));
          for (unsigned int w = 0; w < nw; ++w)
            {
              const std::size_t s = wall_slot(w, i);
              put(at, &wall_normal_force_[s], sizeof(double));
              if constexpr (Law::has_tangential)
                put(at, wall_history_[s].data(), sizeof(Vec3));
              if constexpr (Law::has_rolling_history)
                put(at, wall_roll_[s].data(), sizeof(Vec3));
            }
          const std::size_t n_meshes = system_.walls.meshes.size();
          for (std::size_t m = 0; m < n_meshes; ++m)
            {
              const std::size_t pm = std::size_t(i) * n_meshes + m;
              const unsigned char contacts = mesh_history_count_[pm];
              put(at, &contacts, 1);
              for (std::size_t q = 0; q < contacts; ++q)
                {
                  const std::size_t k = pm * mesh_history_slots + q;
                  put(at, mesh_history_point_[k].data(), sizeof(Vec3));
                  if constexpr (Law::has_tangential)
                    put(at, mesh_history_xi_[k].data(), sizeof(Vec3));
                  if constexpr (Law::has_rolling_history)
                    put(at, mesh_history_roll_[k].data(), sizeof(Vec3));
                  put(at, &mesh_history_weight_[k], sizeof(signed char));
                  put(at, &mesh_history_normal_force_[k], sizeof(double));
                }
            }
          put(at, &count[i], sizeof(std::uint32_t));
          cursor[i] = at;
        }
      auto record = [&](const Index owner, const ParticleId partner, const double f_n,
                        const Vec3 &xi, const Vec3 &roll) {
        std::size_t &at = cursor[owner];
        put(at, &partner, sizeof(partner));
        put(at, &f_n, sizeof(double));
        if constexpr (Law::has_tangential)
          put(at, xi.data(), sizeof(Vec3));
        if constexpr (Law::has_rolling_history)
          put(at, roll.data(), sizeof(Vec3));
      };
      for (Index a = 0; a < list_.n_rows(); ++a)
        for (std::size_t k = list_.row_start[a]; k < list_.row_start[a + 1]; ++k)
          if (has_state(k))
            {
              const Index b = list_.neighbor[k];
              const Vec3 xi = history_entry(k), roll = roll_entry(k);
              if (a < n_own)
                record(a, p_.id[b], normal_force_[k], xi, roll);
              if (b < n_own) // b's side: ξ and q change sign
                record(b, p_.id[a], normal_force_[k], -xi, -roll);
            }
      return rows;
    }

    /**
     * The rebuild of a decomposed stepper: the owned particles go, with their contact state, to
     * the processes that own their positions (DomainDecomposition::redistribute), ghosts come
     * back, the owned particles are re-sorted along the Z-curve (ghosts after them, in id
     * order), the list is rebuilt without ghost–ghost pairs, and every entry takes its history
     * from the records of an owned particle of the pair, keyed by the partner's stable id.
     * `whole_copy`: the first call, where every process holds the whole System.
     */
    Index rebuild_decomposed(const bool whole_copy, std::span<const NewParticle> batch = {},
                             std::vector<ParticleId> *batch_ids = nullptr,
                             const std::function<bool(Index)> *remove = nullptr)
    {
      const Index n_own = whole_copy ? p_.n_particles() : n_owned_;
      ParticleRows rows;
      const bool resuming = whole_copy && resumed_rows_.has_value();
      if (resuming) // a resumed run: the rows it was given (resume_from())
        {
          rows = std::move(*resumed_rows_);
          resumed_rows_.reset();
        }
      else
        rows = export_particle_state(n_own);
      std::vector<double> work(n_own, 1.0); // measured cost: the entries a particle is part of
      for (Index a = 0; a < list_.n_rows(); ++a)
        for (std::size_t k = list_.row_start[a]; k < list_.row_start[a + 1]; ++k)
          {
            if (a < n_own)
              work[a] += 1.0;
            if (const Index b = list_.neighbor[k]; b < n_own)
              work[b] += 1.0;
          }
      // the ghosts are rebuilt; remove_if(): the owned particles it removes go
      std::vector<Index> keep;
      keep.reserve(n_own);
      for (Index i = 0; i < n_own; ++i)
        if (!remove || !(*remove)(i))
          keep.push_back(i);
      const Index n_removed = n_own - static_cast<Index>(keep.size());
      if (p_.n_particles() > Index(keep.size()))
        {
          p_.select(keep);
          if (n_removed > 0)
            {
              ParticleRows kept;
              std::vector<double> kept_work;
              for (const Index i : keep)
                {
                  kept.append(rows.row(i));
                  kept_work.push_back(work[i]);
                }
              rows = std::move(kept);
              work = std::move(kept_work);
            }
        }
      if (!batch.empty()) // insert(): every process adds the batch (the same ids everywhere),
        {                 // the first keeps it with empty contact state, redistribute() moves it
          const Index n_kept = p_.n_particles();
          for (const NewParticle &q : batch)
            {
              const Index k = system_.add_particle(q.position, q.radius, q.material, q.velocity,
                                                   q.convention);
              p_.angular_velocity[k] = q.angular_velocity;
              p_.force[k] = p_.mass[k] * system_.gravity; // free flight until the next evaluation
              batch_ids->push_back(p_.id[k]);
              max_radius_ = std::max(max_radius_, q.radius);
              min_radius_ = std::min(min_radius_, q.radius);
            }
          if (domain_->rank() == 0)
            {
              // its position as its reference, then no wall or pair state
              std::vector<std::byte> empty(sizeof(Vec3) + wall_state_bytes() +
                                           system_.walls.meshes.size() + sizeof(std::uint32_t));
              for (Index k = n_kept; k < p_.n_particles(); ++k)
                {
                  std::memcpy(empty.data(), p_.position[k].data(), sizeof(Vec3));
                  rows.append(empty);
                  work.push_back(1.0);
                }
            }
          else
            {
              std::vector<Index> first(n_kept);
              std::iota(first.begin(), first.end(), Index(0));
              p_.select(first);
            }
        }
      n_owned_ = domain_->redistribute(p_, rows, work, max_radius_ + list_skin(), whole_copy);
      const Index n = p_.n_particles();
      if (rows.n_rows() != std::size_t(n_owned_) || n_owned_ > n)
        throw std::logic_error("DomainDecomposition::redistribute: " +
                               std::to_string(rows.n_rows()) + " state rows for " +
                               std::to_string(n_owned_) + " owned particles");

      // owned particles along the Z-curve, ghosts after them in their (id) order (a process
      // may hold no particle at all)
      std::vector<Index> order =
        n == 0 ? std::vector<Index>{}
               : NeighborList::space_filling_order(p_, grid_cell_size(p_, skin_));
      const auto ghosts = std::stable_partition(order.begin(), order.end(),
                                                [&](const Index k) { return k < n_owned_; });
      std::sort(ghosts, order.end());
      domain_->renumber(order);
      p_.permute(order);

      NeighborList fresh;
      if (n > 0)
        fresh.build(p_, list_skin(), n_threads_, n_owned_);
      else
        fresh.row_start = fresh.column_start = {0};
      adopt_list(std::move(fresh));
      // the contact state from the rows (the owned particles'; ghosts hold none)
      std::vector<std::size_t> row_of_slot(order.begin(), order.begin() + n_owned_);
      std::vector<Vec3> reference(n_owned_);
      import_particle_state(rows, row_of_slot, &reference);
      v_pred_.resize(n);
      w_pred_.resize(n);
      for (Index i = 0; i < n; ++i)
        if (whole_copy) // as the first step of one process: the velocities themselves
          {
            v_pred_[i] = p_.velocity[i];
            w_pred_[i] = p_.angular_velocity[i];
          }
        else
          predict(i);
      x_at_build_ = p_.position;
      if (resuming) // the schedule of the run that was stopped: its last build's positions
        std::copy(reference.begin(), reference.end(), x_at_build_.begin());
      // the planes in reach of the build positions (the reach holds within skin/2 of them)
      p_.position.swap(x_at_build_);
      update_plane_reach();
      p_.position.swap(x_at_build_);
      update_mesh_reach();
      if (!resuming) // a resumed run's first redistribution is not a build the stopped run made
        ++times_.n_rebuilds;
      unevaluated_from_ = n; // (a batch is among the slots now: not told apart in blow-up causes)
      return n_removed;
    }

    /// Takes a freshly built list (its histories already carried over) and sizes the arrays of
    /// the pair loop and the gather to it.
    void adopt_list(NeighborList &&fresh)
    {
      list_ = std::move(fresh);
      // entry k's results are stored at its position in the transpose, column_pos_[k], so that
      // the gather reads each particle's column contiguously (the pair loop's stores scatter
      // instead, which costs less than scattered loads)
      column_pos_.resize(list_.n_entries());
      for (std::size_t s = 0; s < list_.column_entry.size(); ++s)
        column_pos_[list_.column_entry[s]] = s;
      pair_force_.resize(list_.n_entries());
      row_force_.resize(list_.n_rows());
      if constexpr (Law::rotational)
        {
          row_torque_.resize(list_.n_rows());
          pair_torque_j_.resize(list_.n_entries());
        }
    }

    /**
     * Re-sorts the particles along the Z-curve, rebuilds the list and carries the history over.
     * `list_slot`, when given, maps each current slot to the slot the current list knows the
     * particle by (list_.n_rows() for a particle it does not know): the slots changed since the
     * list was built, by remove_if() or insert().
     */
    void rebuild(const std::vector<Index> *list_slot = nullptr)
    {
      const Index n = p_.n_particles();
      if (n == 0)
        {
          list_ = NeighborList{};
          list_.row_start = {0};
          list_.column_start = {0};
          history_.clear();
          roll_.clear();
          normal_force_.clear();
          bridge_.clear();
          column_pos_.clear();
          pair_force_.clear();
          pair_torque_j_.clear();
          row_force_.clear();
          row_torque_.clear();
          x_at_build_.clear();
          update_plane_reach();
          update_mesh_reach();
          ++times_.n_rebuilds;
          return;
        }
      const std::vector<Index> order =
        NeighborList::space_filling_order(p_, grid_cell_size(p_, skin_));
      p_.permute(order);
      permute_array(v_pred_, order);
      if constexpr (Law::rotational)
        permute_array(w_pred_, order);
      if constexpr (Law::has_cohesion)
        {
          const unsigned int n_walls = system_.walls.n_walls();
          std::vector<unsigned char> h(wall_bridge_.size());
          for (Index k = 0; k < n; ++k)
            for (unsigned int w = 0; w < n_walls; ++w)
              h[std::size_t(k) * n_walls + w] = wall_bridge_[std::size_t(order[k]) * n_walls + w];
          wall_bridge_.swap(h);
        }
      auto permute_walls = [&](auto &a) {
        const unsigned int n_walls = system_.walls.n_walls();
        std::remove_reference_t<decltype(a)> h(a.size());
        for (Index k = 0; k < n; ++k)
          for (unsigned int w = 0; w < n_walls; ++w)
            h[std::size_t(k) * n_walls + w] = a[std::size_t(order[k]) * n_walls + w];
        a.swap(h);
      };
      if constexpr (Law::has_tangential)
        permute_walls(wall_history_);
      permute_walls(wall_normal_force_);
      if constexpr (Law::has_rolling_history)
        permute_walls(wall_roll_);
      if (const std::size_t n_meshes = system_.walls.meshes.size(); n_meshes > 0)
        {
          const std::size_t k_slots = n_meshes * mesh_history_slots;
          auto permute_blocks = [&](auto &a, const std::size_t width) {
            auto b = a;
            for (Index k = 0; k < n; ++k)
              std::copy_n(a.begin() + std::size_t(order[k]) * width, width,
                          b.begin() + std::size_t(k) * width);
            a.swap(b);
          };
          permute_blocks(mesh_history_point_, k_slots);
          permute_blocks(mesh_history_weight_, k_slots);
          permute_blocks(mesh_history_normal_force_, k_slots);
          if constexpr (Law::has_tangential)
            permute_blocks(mesh_history_xi_, k_slots);
          if constexpr (Law::has_rolling_history)
            permute_blocks(mesh_history_roll_, k_slots);
          permute_blocks(mesh_history_count_, n_meshes);
        }
      NeighborList fresh;
      fresh.build(p_, list_skin(), n_threads_);
      std::vector<Index> to_list = order;
      if (list_slot)
        for (Index &k : to_list)
          k = (*list_slot)[k];
      const std::vector<std::int64_t> match = fresh.match_entries(list_, to_list, n_threads_);
      // what is symmetric in (i, j) goes with its pair in either orientation: the last normal
      // force, a liquid bridge
      auto carry_symmetric = [&](auto &a) {
        std::remove_reference_t<decltype(a)> h(fresh.n_entries()); // zeros
        for (std::size_t k = 0; k < h.size(); ++k)
          if (match[k] != NeighborList::no_match)
            h[k] = a[match[k] >= 0 ? match[k] : -match[k] - 1];
        a.swap(h);
      };
      carry_symmetric(normal_force_);
      if constexpr (Law::has_cohesion)
        carry_symmetric(bridge_);
      // a spring goes with its pair; both ξ and q are antisymmetric in (i, j)
      auto carry = [&](std::vector<Vec3> &a) {
        std::vector<Vec3> h(fresh.n_entries(), Vec3::Zero());
        for (std::size_t k = 0; k < h.size(); ++k)
          if (match[k] >= 0)
            h[k] = a[match[k]];
          else if (match[k] != NeighborList::no_match)
            h[k] = -a[-match[k] - 1]; // the orientation flipped (not with the (radius, id) rule)
        a.swap(h);
      };
      if constexpr (Law::has_tangential)
        carry(history_);
      if constexpr (Law::has_rolling_history)
        carry(roll_);
      adopt_list(std::move(fresh));
      x_at_build_ = p_.position;
      update_plane_reach();
      update_mesh_reach();
      ++times_.n_rebuilds;
    }

    /// Energy terms of one force evaluation, summed over contacts (see energy.h).
    struct PowerSums
    {
      double normal_damping = 0.0, tangential_damping = 0.0, rolling = 0.0; ///< [W]
      double sliding = 0.0; ///< −F_t·v_t of sliding contacts [W]
      double wall = 0.0, mesh_wall = 0.0; ///< power of analytic and mesh walls [W]
      /// springs released by opening contacts, less the spring energy gained while sliding, this
      /// step [J]
      double friction = 0.0;
      /// energy the Hertz–Mindlin springs gained from the change of their stiffness, this step [J]
      double stiffness = 0.0;
      double capillary = 0.0; ///< potentials of the liquid bridges that ruptured this step [J]
      /// EPSD rolling springs released by opening contacts, less the spring energy gained while
      /// fully mobilised, this step [J]
      double rolling_friction = 0.0;

      void add(const PowerSums &o)
      {
        rolling_friction += o.rolling_friction;
        stiffness += o.stiffness;
        capillary += o.capillary;
        normal_damping += o.normal_damping;
        tangential_damping += o.tangential_damping;
        sliding += o.sliding;
        rolling += o.rolling;
        wall += o.wall;
        mesh_wall += o.mesh_wall;
        friction += o.friction;
      }
      /// Adds a contact's dissipation, multiplied by its (Euler) weight.
      void add(const contact::ContactPower &c, const double weight)
      {
        normal_damping += weight * c.normal_damping;
        tangential_damping += weight * c.tangential_damping;
        sliding += weight * c.sliding;
        rolling += weight * c.rolling;
        friction -= weight * c.sliding_spring_change;
        rolling_friction -= weight * c.rolling_spring_change;
        stiffness += weight * c.stiffness_change;
      }
    };

    /// The terms of PowerSums in one order (reductions, ResumeState::last_power).
    static std::array<double *, 10> power_terms(PowerSums &p)
    {
      static_assert(sizeof(PowerSums) == 10 * sizeof(double),
                    "a term of PowerSums is missing from power_terms()");
      return {&p.normal_damping, &p.tangential_damping, &p.rolling, &p.sliding, &p.wall,
              &p.mesh_wall, &p.friction, &p.stiffness, &p.capillary, &p.rolling_friction};
    }
    static std::array<double, 10> power_values(PowerSums p)
    {
      std::array<double, 10> v;
      const std::array<double *, 10> t = power_terms(p);
      for (std::size_t k = 0; k < v.size(); ++k)
        v[k] = *t[k];
      return v;
    }
    static PowerSums power_sums(const std::array<double, 10> &v)
    {
      PowerSums p;
      const std::array<double *, 10> t = power_terms(p);
      for (std::size_t k = 0; k < v.size(); ++k)
        *t[k] = v[k];
      return p;
    }


    /// Generalised dissipative forces on one particle from the last evaluation, by tally
    /// category: what the booked powers of that evaluation are the power of. They are booked with
    /// the predicted velocities the dashpots read, v_pred = v^{n+1/2} + ½Δt Fⁿ/m; once the kick
    /// has given the velocity of t^{n+1}, rebook_dissipation() books them with that instead
    /// (energy.h).
    struct DissipativeLoads
    {
      Vec3 normal = Vec3::Zero();                                         ///< normal dashpots [N]
      Vec3 damping_force = Vec3::Zero(), damping_torque = Vec3::Zero();   ///< sticking dashpots
      Vec3 friction_force = Vec3::Zero(), friction_torque = Vec3::Zero(); ///< sliding contacts
      Vec3 rolling = Vec3::Zero(); ///< rolling-resistance torques [N m]

      /// Adds one contact's tangential dissipative force `f_t` acting with torque `torque` on
      /// the particle, in its category.
      void add_tangential(const contact::ContactPower &power, const Vec3 &f_t, const Vec3 &torque)
      {
        if (power.sliding_force)
          {
            friction_force += f_t;
            friction_torque += torque;
          }
        else
          {
            damping_force += f_t;
            damping_torque += torque;
          }
      }
    };

    /// A vector member only where the law has the physics (else an empty placeholder).
    struct NoVector
    {
    };
    template <bool present> using VectorIf = std::conditional_t<present, Vec3, NoVector>;
    template <bool present> static VectorIf<present> zero_if()
    {
      if constexpr (present)
        return Vec3::Zero();
      else
        return NoVector{};
    }

    /// The partner's side of one pair contact's DissipativeLoads, stored per neighbour entry:
    /// the vectors a contact sets (DissipativeLoads holds six, of which a contact's tangential
    /// force and torque go to one pair, sliding or sticking: the entry's touching_ code says
    /// which), only those of the law's physics: 96 bytes per entry with friction and rolling
    /// (against 144), 24 (plus padding) for a frictionless law.
    struct PartnerLoads
    {
      Vec3 normal = Vec3::Zero(); ///< dashpot force
      [[no_unique_address]] VectorIf<Law::has_tangential> tangential_force =
        zero_if<Law::has_tangential>(); ///< the tangential dissipative force
      [[no_unique_address]] VectorIf<Law::has_tangential> tangential_torque =
        zero_if<Law::has_tangential>(); ///< and its torque
      [[no_unique_address]] VectorIf<Law::has_rolling> rolling =
        zero_if<Law::has_rolling>(); ///< rolling-resistance torque

      static constexpr unsigned char sticking = 1, sliding = 2; ///< touching_ codes (0: apart)

      /// Sets the partner's side of one pair contact, only the members the law uses; returns
      /// the touching_ code.
      unsigned char set(const Vec3 &f_n, const contact::ContactPower &power, const Vec3 &f_t,
                        const Vec3 &torque, const Vec3 &roll)
      {
        normal = f_n;
        if constexpr (Law::has_tangential)
          {
            tangential_force = f_t;
            tangential_torque = torque;
          }
        if constexpr (Law::has_rolling)
          rolling = roll;
        return Law::has_tangential && power.sliding_force ? sliding : sticking;
      }

      /// Adds these loads to `d` in the categories of DissipativeLoads (`code` from set()).
      void add_to(DissipativeLoads &d, const unsigned char code) const
      {
        d.normal += normal;
        if constexpr (Law::has_tangential)
          {
            if (code == sliding)
              {
                d.friction_force += tangential_force;
                d.friction_torque += tangential_torque;
              }
            else
              {
                d.damping_force += tangential_force;
                d.damping_torque += tangential_torque;
              }
          }
        if constexpr (Law::has_rolling)
          d.rolling += rolling;
      }
    };

    /// Books the dissipation of the last evaluation with the velocities of t^{n+1} that the kick
    /// has just given, instead of the predicted ones (energy.h): a contact's booked power is
    /// −F_d·v_pred, the kinetic energy its force removes is −F_d·v^{n+1}·Δt over its window, so
    /// each particle adds −F_d·(v^{n+1} − v_pred) (and the torques with ω), to this step's half
    /// of the trapezoid and to P^{n+1} for the next one. Serial: the same sum for any number of
    /// threads.
    void rebook_dissipation()
    {
      PowerSums c;
      for (Index i = 0; i < n_owned_; ++i)
        {
          const DissipativeLoads &d = dissipative_[i];
          const Vec3 dv = p_.velocity[i] - v_pred_[i];
          c.normal_damping -= d.normal.dot(dv);
          c.tangential_damping -= d.damping_force.dot(dv);
          c.sliding -= d.friction_force.dot(dv);
          if constexpr (Law::rotational)
            {
              const Vec3 dw = p_.angular_velocity[i] - w_pred_[i];
              c.tangential_damping -= d.damping_torque.dot(dw);
              c.sliding -= d.friction_torque.dot(dw);
              c.rolling -= d.rolling.dot(dw);
            }
        }
      if (domain_)
        sum_over_ranks(c);
      if (half_booked_)
        {
          const double h = 0.5 * dt_;
          tally_.normal_damping += h * c.normal_damping;
          tally_.tangential_damping += h * c.tangential_damping;
          tally_.friction += h * c.sliding;
          tally_.rolling_friction += h * c.rolling;
        }
      last_power_.normal_damping += c.normal_damping;
      last_power_.tangential_damping += c.tangential_damping;
      last_power_.sliding += c.sliding;
      last_power_.rolling += c.rolling;
    }

    /// Each term summed over the processes of the decomposition, in rank order.
    void sum_over_ranks(PowerSums &p) const
    {
      std::array<double, 10> values = power_values(p);
      domain_->sum_over_ranks(values);
      p = power_sums(values);
    }

    /// The force evaluation compiled with or without the energy tally, as set.
    void compute_forces_tracked()
    {
      if (energy_ == EnergyTracking::on)
        compute_forces<true>();
      else
        compute_forces<false>();
    }

    /// Adds the evaluation's powers to the tally: trapezoidal in time, since a force acts half in
    /// the step it is computed in and half in the next (energy.h); the first evaluation after
    /// tracking began only provides P^n.
    void update_tally(const PowerSums &now)
    {
      tally_.friction += now.friction;
      tally_.rolling_friction += now.rolling_friction;
      tally_.tangential_stiffness_work += now.stiffness;
      tally_.capillary += now.capillary;
      half_booked_ = power_valid_; // P^{n+1}'s first half is booked now (rebook_dissipation)
      if (power_valid_)
        {
          const double h = 0.5 * dt_;
          tally_.normal_damping += h * (last_power_.normal_damping + now.normal_damping);
          tally_.tangential_damping +=
            h * (last_power_.tangential_damping + now.tangential_damping);
          tally_.friction += h * (last_power_.sliding + now.sliding);
          tally_.rolling_friction += h * (last_power_.rolling + now.rolling);
          tally_.wall_work += h * (last_power_.wall + now.wall);
          tally_.mesh_wall_work += h * (last_power_.mesh_wall + now.mesh_wall);
        }
      last_power_ = now;
      power_valid_ = true;
    }

    /// ½ k_t |ξ|² of a tangential spring released when its contact opens, with the stiffness at
    /// the overlap it had at the last evaluation (Hertz–Mindlin: k_t ∝ √d), which is the energy the
    /// balance counted in E_c then.
    double released_spring_energy(const InteractionCoefficients &c, const double parameter,
                                  const Vec3 &xi, const double overlap_before) const
    {
      const double d = Law::Normal::constant_stiffness ? 0.0 : std::max(overlap_before, 0.0);
      return 0.5 * Law::Normal::response(c, parameter, d).tangential_stiffness * xi.squaredNorm();
    }

    /**
     * Tensile convention: pair entry k (i with j, centre difference d, |d|² = dist2) does not touch
     * now; if it did at the last evaluation (x^n = x^{n+1} − Δt v^{n+1/2}), the part of its normal
     * dashpot after t^{n+1/2} acts now (ContactLaw::separation_tail_force()), as a central force
     * added to the entry and to i's row sums, with its dissipation booked like the dashpot's.
     */
    template <bool tally>
    void separation_tail(const Index i, const std::size_t k, const InteractionCoefficients &c,
                         const Vec3 &d,
                         const double dist2, const double ri, const double rj,
                         const double inv_mi, const Vec3 &vi, Vec3 &f_row,
                         [[maybe_unused]] PowerSums &p_row,
                         [[maybe_unused]] DissipativeLoads &d_row)
    {
      const Index j = list_.neighbor[k];
      const double rsum = ri + rj;
      const double before = rsum - (d - dt_ * (p_.velocity[i] - p_.velocity[j])).norm();
      if (!(before > 0.0))
        return;
      const double dist = std::sqrt(dist2);
      const Vec3 normal = d / dist;
      const double v_n = (vi - v_pred_[j]).dot(normal); // spin has no normal part
      const double inv_m_sum = inv_mi + p_.inverse_mass[j];
      const double f_n = Law::separation_tail_force(c, 1.0 / inv_m_sum,
                                                    Law::Normal::pair_parameter(c, ri, rj),
                                                    rsum - dist, before, v_n, normal_force_[k],
                                                    0.5 * dt_ * inv_m_sum);
      if (f_n == 0.0)
        return;
      const Vec3 force = f_n * normal;
      const std::size_t s = column_pos_[k];
      pair_force_[s] += force;
      f_row += force;
      if constexpr (tally)
        {
          contact::ContactPower power;
          power.normal_damping = -f_n * v_n;
          power.normal_damping_force = f_n;
          p_row.add(power, 1.0);
          d_row.normal += force;
          touching_[s] =
            partner_loads_[s].set(-force, power, Vec3::Zero(), Vec3::Zero(), Vec3::Zero());
        }
    }

    /// The contact of particle position x (radius r) with analytic wall w (plane or cylinder),
    /// overlap ≤ 0 when they do not touch (diagnostics of the tally, not hot).
    WallContact analytic_contact(const unsigned int w, const Vec3 &x, const double r) const
    {
      WallContact wc;
      wc.overlap = 0.0;
      wc.effective_radius = r;
      const std::size_t n_planes = system_.walls.planes.size();
      const bool touch = w < n_planes ? system_.walls.planes[w].contact(x, r, wc)
                                      : system_.walls.cylinders[w - n_planes].contact(x, r, wc);
      if (!touch)
        wc.overlap = 0.0;
      return wc;
    }

    static bool is_zero_bits(const Vec3 &v)
    {
      return (std::bit_cast<std::uint64_t>(v[0]) | std::bit_cast<std::uint64_t>(v[1]) |
              std::bit_cast<std::uint64_t>(v[2])) == 0;
    }

    // --- liquid bridges (cohesion::Capillary), used only when Law::has_cohesion ---

    /// Neighbour-list margin beyond r_i + r_j: the skin, and with liquid bridges their reach.
    double list_skin() const
    {
      if constexpr (Law::has_cohesion)
        return skin_ + bridge_reach_;
      else
        return skin_;
    }

    /// bridge_reach_: the largest rupture distance of any pair or particle–wall bridge.
    void update_bridge_reach()
    {
      double per_radius = 0.0;
      for (const InteractionCoefficients &c : pair_table_)
        per_radius = std::max(per_radius, c.capillary_rupture);
      for (const InteractionCoefficients &c : wall_table_)
        per_radius = std::max(per_radius, c.capillary_rupture);
      bridge_reach_ = per_radius * max_radius_;
    }

    /// Force on i of the bridge of entry k, whose spheres no longer touch (d = x_i − x_j); at or
    /// beyond the rupture distance the bridge breaks, and with the tally its potential is booked.
    template <bool tally>
    Vec3 stretched_bridge(const std::size_t k, const InteractionCoefficients &c, const Vec3 &d,
                          const double dist2, const double ri, const double rj, PowerSums &power)
    {
      const double rsum = ri + rj;
      const auto b = Law::Cohesion::bridge(c, ri * rj / rsum, std::min(ri, rj));
      const double dist = std::sqrt(dist2);
      const double gap = dist - rsum;
      if (gap < b.rupture)
        return (-Law::Cohesion::force(b, gap) / dist) * d; // towards j
      bridge_[k] = 0; // ruptured (Lian et al.): the liquid stays with the spheres
      if constexpr (tally)
        power.capillary += Law::Cohesion::potential(b, b.rupture);
      return Vec3::Zero();
    }

    /// Potential energy of every existing bridge, pairs and walls (contact_elastic_energy()).
    double bridge_energy() const
    {
      double e = 0.0;
      const std::size_t n_mat = system_.materials.size();
      for (Index i = 0; i < list_.n_rows(); ++i)
        for (std::size_t k = list_.row_start[i]; k < list_.row_start[i + 1]; ++k)
          if (bridge_[k])
            {
              const Index j = list_.neighbor[k];
              const double ri = p_.radius[i], rj = p_.radius[j];
              const auto b = Law::Cohesion::bridge(
                pair_table_[p_.material[i] * n_mat + p_.material[j]], ri * rj / (ri + rj),
                std::min(ri, rj));
              const double gap = (p_.position[i] - p_.position[j]).norm() - ri - rj;
              e += Law::Cohesion::potential(b, gap);
            }
      const unsigned int n_walls = system_.walls.n_walls();
      for (Index i = 0; i < p_.n_particles(); ++i)
        for (unsigned int w = 0; w < n_walls; ++w)
          if (wall_bridge_[wall_slot(w, i)])
            {
              const double r = p_.radius[i];
              const auto b =
                Law::Cohesion::bridge(wall_table_[w * n_mat + p_.material[i]], r, r);
              WallContact wc;
              const bool near =
                w < system_.walls.planes.size()
                  ? system_.walls.planes[w].contact(p_.position[i], r + b.rupture, wc)
                  : system_.walls.cylinders[w - system_.walls.planes.size()].contact(
                      p_.position[i], r + b.rupture, wc);
              e += Law::Cohesion::potential(b, near ? b.rupture - wc.overlap : b.rupture);
            }
      return e;
    }

    /// Rows [begin, end) of thread `t` of `n_threads`: contiguous, each about an equal share of
    /// the neighbour entries (plus one per row, for the rows' own work).
    std::pair<Index, Index> balanced_rows(const int t, const int n_threads) const
    {
      const Index n = p_.n_particles();
      auto boundary = [&](const int q) -> Index {
        if (q <= 0)
          return 0;
        if (q >= n_threads)
          return n;
        if (list_.row_start.size() != std::size_t(n) + 1) // no list (no particles): by rows
          return static_cast<Index>(std::size_t(n) * std::size_t(q) / std::size_t(n_threads));
        // the first row whose cumulative work reaches q/n_threads of the total
        const double total = double(list_.row_start[n]) + double(n);
        const double target = total * double(q) / double(n_threads);
        Index lo = 0, hi = n;
        while (lo < hi)
          {
            const Index mid = lo + (hi - lo) / 2;
            if (double(list_.row_start[mid]) + double(mid) < target)
              lo = mid + 1;
            else
              hi = mid;
          }
        return lo;
      };
      return {boundary(t), boundary(t + 1)};
    }

    template <bool tally>
    void compute_forces()
    {
      const Index n = p_.n_particles();
      const std::size_t n_mat = system_.materials.size();
      double worst = 0.0; // largest overlap / smaller radius, where it is near the limit
      const double overlap_guard = max_overlap_fraction_ * (1.0 - 1e-9);
      if constexpr (tally)
        {
          row_power_.resize(n);
          dissipative_row_.resize(n);
          partner_loads_.resize(list_.n_entries());
          touching_.resize(list_.n_entries());
          dissipative_.resize(n);
        }
      dissipative_valid_ = tally;

      // 1. every neighbour entry: the force on i (and torques), stored per entry. Each thread
      //    takes one contiguous range of rows holding an equal share of the entries: rows near
      //    in index are near in space (the list's space-filling order), so the transposed slots
      //    a thread writes (pair_force_[column_pos_[k]]) are mostly its own cache lines; rows
      //    dealt out in small dynamic chunks made the two threads of a dense bed write the same
      //    lines and ran no faster than one.
#pragma omp parallel num_threads(n_threads_) if (parallel_) reduction(max : worst)
      {
      const auto [row_begin, row_end] = balanced_rows(omp_get_thread_num(), omp_get_num_threads());
      for (Index i = row_begin; i < row_end; ++i)
        {
          const Vec3 xi = p_.position[i];
          const Vec3 vi = v_pred_[i];
          const double ri = p_.radius[i];
          const double inv_mi = p_.inverse_mass[i];
          const InteractionCoefficients *row = &pair_table_[p_.material[i] * n_mat];
          // row sums in entry order: the gather starts from them (same terms, same order)
          Vec3 f_row = Vec3::Zero(), t_row = Vec3::Zero();
          [[maybe_unused]] PowerSums p_row;
          [[maybe_unused]] DissipativeLoads d_row;
          for (std::size_t k = list_.row_start[i]; k < list_.row_start[i + 1]; ++k)
            {
              const Index j = list_.neighbor[k];
              const Vec3 d = xi - p_.position[j];
              const double rj = p_.radius[j];
              const double rsum = ri + rj;
              const double dist2 = d.squaredNorm();
              if (dist2 >= rsum * rsum)
                {
                  if constexpr (Law::has_cohesion) // a bridge stretched beyond touch, or none
                    {
                      const Vec3 f_bridge = bridge_[k] ? stretched_bridge<tally>(
                                                           k, row[p_.material[j]], d, dist2, ri,
                                                           rj, p_row)
                                                       : Vec3::Zero();
                      pair_force_[column_pos_[k]] = f_bridge;
                      f_row += f_bridge;
                    }
                  else
                    pair_force_[column_pos_[k]].setZero();
                  if constexpr (Law::has_tangential)
                    {
                      if constexpr (tally)
                        if (!is_zero_bits(history_[k])) // the contact just opened
                          {
                            const InteractionCoefficients &c = row[p_.material[j]];
                            // the overlap it had at the last evaluation, x^n = x^{n+1} − Δt v^{n+1/2}
                            const Vec3 d_before = d - dt_ * (p_.velocity[i] - p_.velocity[j]);
                            p_row.friction += released_spring_energy(
                              c, Law::Normal::pair_parameter(c, ri, rj), history_[k],
                              rsum - d_before.norm());
                          }
                      history_[k].setZero();
                    }
                  if constexpr (Law::has_rolling_history) // EPSD: the rolling spring is released
                    {
                      if constexpr (tally)
                        if (!is_zero_bits(roll_[k]))
                          {
                            const InteractionCoefficients &c = row[p_.material[j]];
                            const Vec3 d_before = d - dt_ * (p_.velocity[i] - p_.velocity[j]);
                            p_row.rolling_friction += released_spring_energy(
                              c, Law::Normal::pair_parameter(c, ri, rj), roll_[k],
                              rsum - d_before.norm());
                          }
                      clear(roll_[k]);
                    }
                  if constexpr (Law::rotational)
                    pair_torque_j_[column_pos_[k]].setZero();
                  if constexpr (tally)
                    touching_[column_pos_[k]] = 0;
                  if constexpr (Law::Normal::constant_stiffness) // tensile: the dashpot's tail
                    if (tensile_)
                      if (const InteractionCoefficients &c = row[p_.material[j]];
                          c.normal_force_floor < 0.0)
                        separation_tail<tally>(i, k, c, d, dist2, ri, rj, inv_mi, vi, f_row,
                                               p_row, d_row);
                  normal_force_[k] = 0.0;
                  continue;
                }
              const double dist = std::sqrt(dist2);
              const InteractionCoefficients &c = row[p_.material[j]];
              typename Law::Input in;
              in.normal = d / dist;
              in.overlap = rsum - dist; // eq. (1)
              if (in.overlap > overlap_guard * std::min(ri, rj)) // divide only near the limit
                worst = std::max(worst, in.overlap / std::min(ri, rj));
              const double inv_m_sum = inv_mi + p_.inverse_mass[j];
              in.m_eff = 1.0 / inv_m_sum; // m* = m₁m₂/(m₁+m₂)
              in.parameter = Law::Normal::pair_parameter(c, ri, rj);
              in.dt = dt_;
              in.normal_force_before = normal_force_[k];
              in.self_kick = 0.5 * dt_ * inv_m_sum; // ½Δt/m*
              in.v_rel = vi - v_pred_[j];
              double a_i = 0.0, a_j = 0.0;
              if constexpr (Law::rotational)
                {
                  // lever arm: the radius, or the centre of the overlap (LeverArm)
                  a_i = ri - lever_overlap_share_ * 0.5 * in.overlap;
                  a_j = rj - lever_overlap_share_ * 0.5 * in.overlap;
                  const Vec3 &wi = w_pred_[i], &wj = w_pred_[j];
                  in.v_rel -= (a_i * wi + a_j * wj).cross(in.normal);
                  in.omega_rel = wi - wj;
                }
              if constexpr (Law::reads_mid_velocity)
                {
                  in.v_rel_mid = p_.velocity[i] - p_.velocity[j];
                  if constexpr (Law::rotational)
                    in.v_rel_mid -=
                      (a_i * p_.angular_velocity[i] + a_j * p_.angular_velocity[j])
                        .cross(in.normal);
                }
              [[maybe_unused]] double roll_j = 1.0; // rolling lever of j over that of i
              if constexpr (Law::has_rolling)
                {
                  // eq. (9): M_r = r FRICR F_n, r each sphere's own radius or R* for both
                  if (rolling_effective_)
                    in.rolling_radius = ri * rj / rsum;
                  else
                    {
                      in.rolling_radius = ri;
                      roll_j = rj / ri;
                    }
                }
              if constexpr (Law::has_rolling_history)
                {
                  // EPSD: the rate conjugate to the torques M on i and −roll_j M on j, and the
                  // inertia of relative rolling about the contact point (rolling/epsd.h)
                  in.omega_roll = w_pred_[i] - roll_j * w_pred_[j];
                  in.omega_roll_mid = p_.angular_velocity[i] - roll_j * p_.angular_velocity[j];
                  const double j_sum = rolling_mobility(i) + rolling_mobility(j);
                  in.rolling_inertia = j_sum > 0.0 ? 1.0 / j_sum : 0.0;
                }
              contact::ContactOutput out;
              [[maybe_unused]] contact::ContactPower power;
              if constexpr (tally)
                {
                  Law::template evaluate<true>(c, in, history_slot(k), roll_slot(k), out, &power);
                  if constexpr (Law::has_rolling && !Law::has_rolling_history)
                    // the torques −(M_i·ω_i + M_j·ω_j) with M_j = −roll_j M_i, whatever the radii
                    // (EPSD books them itself, with the conjugate rate)
                    power.rolling =
                      -out.rolling_torque.dot(w_pred_[i] - roll_j * w_pred_[j]);
                  p_row.add(power, 1.0);
                }
              else
                Law::evaluate(c, in, history_slot(k), roll_slot(k), out);
              normal_force_[k] = out.normal_force;
              if constexpr (Law::has_cohesion) // the bridge forms at touch and pulls with F₀
                {
                  bridge_[k] = 1;
                  out.force -= Law::Cohesion::force_at_touch(c, ri * rj / rsum) * in.normal;
                }
              const std::size_t s = column_pos_[k];
              pair_force_[s] = out.force;
              f_row += out.force;
              if constexpr (Law::rotational)
                {
                  Vec3 t = Vec3::Zero();
                  if constexpr (Law::has_tangential)
                    t = -in.normal.cross(out.tangential);
                  Vec3 roll = Vec3::Zero();
                  if constexpr (Law::has_rolling)
                    roll = out.rolling_torque;
                  t_row += a_i * t + roll;
                  pair_torque_j_[s] = a_j * t - roll_j * roll;
                }
              if constexpr (tally)
                {
                  // the same forces and torques as above, their dissipative parts
                  const Vec3 f_d = power.normal_damping_force * in.normal;
                  d_row.normal += f_d;
                  Vec3 f_t = Vec3::Zero(), t = Vec3::Zero(), roll = Vec3::Zero();
                  if constexpr (Law::has_tangential)
                    {
                      f_t = power.tangential_dissipative_force;
                      t = -in.normal.cross(f_t);
                      d_row.add_tangential(power, f_t, a_i * t);
                    }
                  if constexpr (Law::has_rolling)
                    {
                      d_row.rolling += out.rolling_torque;
                      roll = -roll_j * out.rolling_torque;
                    }
                  touching_[s] = partner_loads_[s].set(-f_d, power, -f_t, a_j * t, roll);
                }
            }
          row_force_[i] = f_row;
          if constexpr (Law::rotational)
            row_torque_[i] = t_row;
          if constexpr (tally)
            {
              row_power_[i] = p_row;
              dissipative_row_[i] = d_row;
            }
        }
      }

      // 2. per particle, in a fixed order: gather entries, walls, body force (owned particles:
      //    a ghost's force is its owner's business)
      const unsigned int n_walls = system_.walls.n_walls();
      const Index n_owned = n_owned_;
      const std::size_t n_blocks = (std::size_t(n_owned) + block_size - 1) / block_size;
      block_wall_force_.assign(n_blocks * n_walls, Vec3::Zero());
      for (std::size_t w = 0; w < plane_pose_.size(); ++w)
        {
          const PlaneWall &now = system_.walls.planes[w];
          if (!now.velocity.isZero(0.0) || !now.angular_velocity.isZero(0.0) ||
              !same_geometry(now, plane_pose_[w]))
            planes_always_ |= std::uint64_t(1) << w; // until the next rebuild
        }
      block_wall_torque_.assign(n_blocks * n_walls, Vec3::Zero());
      block_mesh_loads_.resize(n_blocks);
      for (auto &records : block_mesh_loads_)
        records.clear();
      if constexpr (tally)
        block_power_.assign(n_blocks, PowerSums{});
      const Vec3 g = system_.gravity;
#pragma omp parallel for schedule(static) num_threads(n_threads_) if (parallel_) reduction(max : worst)
      for (std::size_t b = 0; b < n_blocks; ++b)
        {
          const Index end =
            static_cast<Index>(std::min<std::size_t>(n_owned, (b + 1) * block_size));
          for (Index i = static_cast<Index>(b * block_size); i < end; ++i)
            {
              if constexpr (tally)
                block_power_[b].add(row_power_[i]);
              Vec3 f = row_force_[i], t = Vec3::Zero();
              if constexpr (Law::rotational)
                t = row_torque_[i];
              [[maybe_unused]] DissipativeLoads *dl = nullptr;
              if constexpr (tally)
                {
                  dl = &dissipative_[i];
                  *dl = dissipative_row_[i];
                }
              for (std::size_t s = list_.column_start[i]; s < list_.column_start[i + 1]; ++s)
                {
                  f -= pair_force_[s];
                  if constexpr (Law::rotational)
                    t += pair_torque_j_[s];
                  if constexpr (tally)
                    if (touching_[s])
                      partner_loads_[s].add_to(*dl, touching_[s]);
                }
              if (p_.inverse_mass[i] != 0.0)
                {
                  f += p_.mass[i] * g;
                  if (n_walls > 0)
                    wall_forces<tally>(i, b, n_mat, f, t, worst, dl);
                }
              p_.force[i] = f;
              if constexpr (Law::rotational)
                p_.torque[i] = t;
            }
        }
      if constexpr (tally)
        {
          PowerSums total; // blocks in order: the same sum for any number of threads
          for (const PowerSums &p : block_power_)
            total.add(p);
          if (domain_) // each pair in one owned row of one process: together every pair once
            sum_over_ranks(total);
          update_tally(total);
        }
      for (unsigned int w = 0; w < n_walls; ++w)
        {
          WallCommon &wall = system_.walls.common(w);
          wall.force.setZero();
          wall.torque.setZero();
          for (std::size_t b = 0; b < n_blocks; ++b)
            {
              wall.force += block_wall_force_[b * n_walls + w];
              wall.torque += block_wall_torque_[b * n_walls + w];
            }
        }
      if (domain_ && n_walls > 0) // each process has the loads of its own particles
        {
          std::vector<double> loads(6 * std::size_t(n_walls));
          for (unsigned int w = 0; w < n_walls; ++w)
            for (int d = 0; d < 3; ++d)
              {
                loads[6 * w + d] = system_.walls.common(w).force[d];
                loads[6 * w + 3 + d] = system_.walls.common(w).torque[d];
              }
          domain_->sum_over_ranks(loads);
          for (unsigned int w = 0; w < n_walls; ++w)
            for (int d = 0; d < 3; ++d)
              {
                system_.walls.common(w).force[d] = loads[6 * w + d];
                system_.walls.common(w).torque[d] = loads[6 * w + 3 + d];
              }
        }
      // nodal loads of mesh walls, N_i·f, in a fixed order (blocks, then contacts)
      //  (only the nodes loaded last time are cleared: a large static wall costs nothing)
      const std::size_t n_meshes = system_.walls.meshes.size();
      if (mesh_loaded_nodes_.size() != n_meshes)
        mesh_loaded_nodes_.assign(n_meshes, {});
      for (std::size_t m = 0; m < n_meshes; ++m)
        {
          MeshWall &mesh = system_.walls.meshes[m];
          std::vector<std::uint32_t> &loaded = mesh_loaded_nodes_[m];
          if (!mesh_loads_cleared_ || mesh.node_load.size() != mesh.node_position.size())
            mesh.node_load.assign(mesh.node_position.size(), Vec3::Zero());
          else
            for (const std::uint32_t node : loaded)
              mesh.node_load[node].setZero();
          loaded.clear();
        }
      mesh_loads_cleared_ = true;
      for (const auto &records : block_mesh_loads_)
        for (const MeshLoad &l : records)
          {
            MeshWall &mesh = system_.walls.meshes[l.mesh];
            const MeshFace &face = mesh.faces[l.face];
            for (unsigned int q = 0; q < face.n_nodes; ++q)
              {
                mesh.node_load[face.nodes[q]] += l.shape[q] * l.force_on_wall;
                mesh_loaded_nodes_[l.mesh].push_back(face.nodes[q]);
              }
          }
      if (worst > max_overlap_fraction_)
        report_overlap(worst);
    }

    /**
     * Which mesh walls each particle can touch before the next rebuild, as update_plane_reach()
     * for planes: a static mesh that no sphere of radius r + skin/2 about the reference position
     * reaches stays out of reach of the sphere of radius r until then. A mesh whose nodes move
     * (or are changed) is checked for every particle until the next rebuild (meshes_always_);
     * so are meshes beyond the 64th. wall_forces() skips only particles without contacts on the
     * mesh at the last evaluation, so contacts, histories and energy books are those without
     * culling.
     */
    void update_mesh_reach()
    {
      const std::vector<MeshWall> &meshes = system_.walls.meshes;
      const Index n = p_.n_particles();
      const std::size_t n_culled = std::min<std::size_t>(meshes.size(), 64);
      mesh_reach_.assign(meshes.empty() ? 0 : n, 0);
      mesh_flat_.assign(meshes.empty() ? 0 : n, 0);
      mesh_flat_region_.resize(std::size_t(n) * n_culled);
      meshes_always_ = 0;
      const std::vector<Vec3> &x = x_at_build_.size() == std::size_t(n) ? x_at_build_ : p_.position;
      for (std::size_t m = 0; m < n_culled; ++m)
        {
          const std::uint64_t bit = std::uint64_t(1) << m;
          if (meshes[m].broad_phase_needs_update(max_radius_))
            {
              meshes_always_ |= bit;
              continue;
            }
          for (Index i = 0; i < n; ++i)
            {
              // the contact tolerance of MeshWall::contacts() (1e-9 r + 1e-13 |x|), with room
              const double margin =
                0.5 * skin_ + 1e-6 * p_.radius[i] + 1e-11 * x[i].cwiseAbs().maxCoeff();
              if (!meshes[m].may_reach(x[i], p_.radius[i] + margin))
                {
                  // a contact of the last evaluation (now out of reach) is evaluated once
                  // more, which ends it and books its spring
                  if (mesh_history_count_[std::size_t(i) * meshes.size() + m] != 0)
                    mesh_reach_[i] |= bit;
                  continue;
                }
              mesh_reach_[i] |= bit;
              // a sphere that stays within skin/2 of x[i] reaches no further than this: over a
              // flat region its contact is the plane's until the next rebuild
              if (meshes[m].certify_flat_region(x[i], p_.radius[i] + margin,
                                                mesh_flat_region_[std::size_t(i) * n_culled + m]))
                mesh_flat_[i] |= bit;
            }
        }
    }

    /**
     * Which planes each particle can touch before the next rebuild. Between rebuilds a particle
     * moves less than skin/2, and the distance to a plane (infinite or bounded) changes by at most
     * as much, so a plane that a sphere of radius r + skin/2 does not touch now stays out of reach
     * of the sphere of radius r while the plane does not move. Planes that move, or whose geometry
     * changes, are checked for every particle until the next rebuild (planes_always_). Histories
     * of planes out of reach are cleared here, as the per-step check would have cleared them.
     * Only the first 64 planes are culled; cylinders are always checked.
     */
    void update_plane_reach()
    {
      const std::vector<PlaneWall> &planes = system_.walls.planes;
      const std::size_t n_culled = std::min<std::size_t>(planes.size(), 64);
      plane_pose_.assign(planes.begin(), planes.begin() + n_culled);
      planes_always_ = 0;
      const Index n = p_.n_particles();
      plane_reach_.assign(n, 0);
      double margin = 0.5 * skin_;
      if constexpr (Law::has_cohesion)
        margin += bridge_reach_; // a bridge acts up to its rupture distance
      WallContact wc;
      for (Index i = 0; i < n; ++i)
        for (std::size_t w = 0; w < n_culled; ++w)
          {
            if (planes[w].contact(p_.position[i], p_.radius[i] + margin, wc))
              plane_reach_[i] |= std::uint64_t(1) << w;
            else
              {
                if constexpr (Law::has_tangential)
                  clear(wall_history_[wall_slot(static_cast<unsigned int>(w), i)]);
                wall_normal_force_[wall_slot(static_cast<unsigned int>(w), i)] = 0.0;
                if constexpr (Law::has_rolling_history)
                  clear(wall_roll_[wall_slot(static_cast<unsigned int>(w), i)]);
                if constexpr (Law::has_cohesion) // beyond reach: ruptured already
                  wall_bridge_[wall_slot(static_cast<unsigned int>(w), i)] = 0;
              }
          }
    }

    static bool same_geometry(const PlaneWall &a, const PlaneWall &b)
    {
      return a.origin == b.origin && a.normal == b.normal && a.bounded == b.bounded &&
             a.u == b.u && a.v == b.v && a.half_extent[0] == b.half_extent[0] &&
             a.half_extent[1] == b.half_extent[1];
    }

    /// Index of particle i's history against wall w in wall_history_.
    std::size_t wall_slot(const unsigned int w, const Index i) const
    {
      return std::size_t(i) * system_.walls.n_walls() + w;
    }

    /// setZero(), without dirtying the cache line when v is already +0 (all bits 0).
    static void clear(Vec3 &v)
    {
      if ((std::bit_cast<std::uint64_t>(v[0]) | std::bit_cast<std::uint64_t>(v[1]) |
           std::bit_cast<std::uint64_t>(v[2])) != 0)
        v.setZero();
    }

    Vec3 &history_slot(const std::size_t k)
    {
      if constexpr (Law::has_tangential)
        return history_[k];
      else
        return scratch_;
    }

    Vec3 &roll_slot(const std::size_t k)
    {
      if constexpr (Law::has_rolling_history)
        return roll_[k];
      else
        return scratch_roll_;
    }

    /// 1/(I + m r²) of particle i, 0 when it is fixed: its share of the EPSD rolling inertia.
    double rolling_mobility(const Index i) const
    {
      const double inv_m = p_.inverse_mass[i], inv_i = p_.inverse_inertia[i];
      const double r = p_.radius[i];
      return inv_m > 0.0 ? inv_m * inv_i / (inv_m + r * r * inv_i) : 0.0;
    }

    /// Forces of every wall on movable particle i; block partial sums of the wall loads; with
    /// `tally`, the contacts' powers added to the block's block_power_[b].
    template <bool tally>
    void wall_forces(const Index i, const std::size_t b, const std::size_t n_mat, Vec3 &f, Vec3 &t,
                     double &worst, [[maybe_unused]] DissipativeLoads *dl)
    {
      const unsigned int n_walls = system_.walls.n_walls();
      const Vec3 x = p_.position[i];
      const double r = p_.radius[i];
      // one contact with wall w moving at v_wall at the contact point; `weight` is the mesh
      // contact's Euler weight (1 for analytic walls). Returns the force on the particle.
      // (always inlined: as a call it costs ~3 % of a frictionless step)
      // `normal_force` is the contact's normal force of the last evaluation, which the dashpot
      // reads and which is overwritten with this one's
      auto one = [&](const unsigned int w, const WallCommon &wall, const WallContact &wc,
                     const Vec3 &v_wall, Vec3 &xi, Vec3 &roll, const double weight,
                     double &normal_force) __attribute__((always_inline)) -> Vec3 {
        const InteractionCoefficients &c = wall_table_[w * n_mat + p_.material[i]];
        typename Law::Input in;
        in.normal = wc.normal;
        in.overlap = wc.overlap;
        if (wc.overlap > max_overlap_fraction_ * (1.0 - 1e-9) * r) // divide only near the limit
          worst = std::max(worst, wc.overlap / r);
        in.m_eff = p_.mass[i]; // a wall: m* = m
        in.parameter = Law::Normal::wall_parameter(c, r, wc.effective_radius);
        in.dt = dt_;
        // analytic walls continue a tensile dashpot after separation, mesh walls do not
        const bool analytic = w < system_.walls.planes.size() + system_.walls.cylinders.size();
        in.separation_tail = analytic;
        // ½Δt/m whatever the Euler weight: the terms of one contact over an edge or a vertex
        // coincide, and each then solves the dashpot of the one physical contact
        in.normal_force_before = normal_force;
        in.self_kick = 0.5 * dt_ * p_.inverse_mass[i];
        in.v_rel = v_pred_[i] - v_wall;
        const double a = r - lever_overlap_share_ * wc.overlap; // lever arm (LeverArm)
        if constexpr (Law::rotational)
          {
            in.v_rel -= a * w_pred_[i].cross(wc.normal);
            in.omega_rel = w_pred_[i] - wall.angular_velocity;
          }
        if constexpr (Law::reads_mid_velocity)
          {
            in.v_rel_mid = p_.velocity[i] - v_wall;
            if constexpr (Law::rotational)
              in.v_rel_mid -= a * p_.angular_velocity[i].cross(wc.normal);
          }
        if constexpr (Law::has_rolling)
          in.rolling_radius = r; // eq. (9) against a wall: the particle's radius
        if constexpr (Law::has_rolling_history)
          {
            in.omega_roll = in.omega_rel; // the wall takes −M
            in.omega_roll_mid = p_.angular_velocity[i] - wall.angular_velocity;
            in.rolling_inertia = 1.0 / rolling_mobility(i); // I + m r², a movable particle
          }
        contact::ContactOutput out;
        if constexpr (tally)
          {
            contact::ContactPower cp;
            Law::template evaluate<true>(c, in, xi, roll, out, &cp);
            block_power_[b].add(cp, weight);
            // the dissipative parts of the force and torques below (carrying the weight too)
            dl->normal += (weight * cp.normal_damping_force) * wc.normal;
            if constexpr (Law::has_tangential)
              {
                const Vec3 f_t = weight * cp.tangential_dissipative_force;
                dl->add_tangential(cp, f_t, -a * wc.normal.cross(f_t));
              }
            if constexpr (Law::has_rolling)
              dl->rolling += weight * out.rolling_torque;
          }
        else
          Law::evaluate(c, in, xi, roll, out);
        normal_force = out.normal_force;
        if (weight != 1.0)
          {
            out.force *= weight;
            if constexpr (Law::has_tangential)
              out.tangential *= weight;
            if constexpr (Law::has_rolling)
              out.rolling_torque *= weight;
          }
        if constexpr (tally)
          {
            // work of the wall on the particle: the force on it times the velocity of the wall
            // material at the contact point, and the rolling torque times the wall's spin
            double p_wall = out.force.dot(v_wall);
            if constexpr (Law::has_rolling)
              p_wall += out.rolling_torque.dot(wall.angular_velocity);
            (analytic ? block_power_[b].wall : block_power_[b].mesh_wall) += p_wall;
          }
        f += out.force;
        Vec3 reaction_torque = (wc.point - wall.pivot).cross(-out.force);
        if constexpr (Law::rotational)
          {
            Vec3 tq = Vec3::Zero();
            if constexpr (Law::has_tangential)
              tq = -a * wc.normal.cross(out.tangential);
            if constexpr (Law::has_rolling)
              {
                tq += out.rolling_torque;
                reaction_torque -= out.rolling_torque;
              }
            t += tq;
          }
        block_wall_force_[b * n_walls + w] -= out.force;
        block_wall_torque_[b * n_walls + w] += reaction_torque;
        return out.force;
      };
      auto history = [&](const unsigned int w) -> Vec3 & {
        if constexpr (Law::has_tangential)
          return wall_history_[wall_slot(w, i)];
        else
          return scratch_wall_;
      };
      auto roll_history = [&](const unsigned int w) -> Vec3 & {
        if constexpr (Law::has_rolling_history)
          return wall_roll_[wall_slot(w, i)];
        else
          return scratch_wall_roll_;
      };
      // an analytic wall contact that is not (or no longer) touching drops its spring; with the
      // tally, what the spring held when the contact just opened is booked
      auto release = [&](const unsigned int w, Vec3 &spring, double &booked) {
        if (!is_zero_bits(spring))
          {
            const InteractionCoefficients &c = wall_table_[w * n_mat + p_.material[i]];
            // the overlap at the last evaluation, where the sphere was Δt v^{n+1/2} ago (the
            // wall's own motion over the step is neglected: a second-order term)
            const WallContact before = analytic_contact(w, Vec3(x - dt_ * p_.velocity[i]), r);
            booked += released_spring_energy(
              c, Law::Normal::wall_parameter(c, r, before.effective_radius), spring,
              before.overlap);
          }
        clear(spring);
      };
      // both springs (tangential ξ, EPSD rolling q) of an analytic wall contact not touching
      auto drop = [&](const unsigned int w) {
        if constexpr (Law::has_tangential)
          {
            if constexpr (tally)
              release(w, wall_history_[wall_slot(w, i)], block_power_[b].friction);
            else
              clear(wall_history_[wall_slot(w, i)]);
          }
        if constexpr (Law::has_rolling_history)
          {
            if constexpr (tally)
              release(w, wall_roll_[wall_slot(w, i)], block_power_[b].rolling_friction);
            else
              clear(wall_roll_[wall_slot(w, i)]);
          }
      };
      // liquid bridge with analytic wall w (cohesion only): pulls the particle towards the wall
      // with `pull` at `point`; the wall gets the reaction and, with the tally, does work
      [[maybe_unused]] auto apply_bridge = [&](const unsigned int w, const WallCommon &wall,
                                               const Vec3 &normal, const Vec3 &point,
                                               const double pull) {
        const Vec3 force = -pull * normal; // on the particle; central, so no torque on it
        f += force;
        block_wall_force_[b * n_walls + w] -= force;
        block_wall_torque_[b * n_walls + w] += (point - wall.pivot).cross(-force);
        if constexpr (tally)
          block_power_[b].wall += force.dot(wall.velocity_at(point));
      };
      // touching: the bridge forms (or exists) and pulls with F₀ = 4π r γ cos θ
      [[maybe_unused]] auto touch_bridge = [&](const unsigned int w, const WallCommon &wall,
                                               const WallContact &wc) {
        if constexpr (Law::has_cohesion)
          {
            wall_bridge_[wall_slot(w, i)] = 1;
            apply_bridge(
              w, wall, wc.normal, wc.point,
              Law::Cohesion::force_at_touch(wall_table_[w * n_mat + p_.material[i]], r));
          }
      };
      // not touching: a bridge that exists acts until the rupture distance, then breaks
      [[maybe_unused]] auto stretched_wall_bridge = [&](const unsigned int w,
                                                        const auto &wall) {
        if constexpr (Law::has_cohesion)
          {
            unsigned char &exists = wall_bridge_[wall_slot(w, i)];
            if (!exists)
              return;
            const auto bridge =
              Law::Cohesion::bridge(wall_table_[w * n_mat + p_.material[i]], r, r);
            WallContact wb;
            if (wall.contact(x, r + bridge.rupture, wb)) // gap = s_rupt − overlap' < s_rupt
              apply_bridge(w, wall, wb.normal, wb.point,
                           Law::Cohesion::force(bridge, bridge.rupture - wb.overlap));
            else
              {
                exists = 0;
                if constexpr (tally)
                  block_power_[b].capillary += Law::Cohesion::potential(bridge, bridge.rupture);
              }
          }
      };
      auto surface = [](const WallCommon &wall, const WallContact &wc) {
        const Vec3 &s = wall.surface_velocity; // conveyor: only its tangential part acts
        return Vec3(wall.velocity_at(wc.point) + s - s.dot(wc.normal) * wc.normal);
      };
      // tensile convention, an analytic wall contact that touched at the last evaluation and no
      // longer does: the normal dashpot's tail (ContactLaw::separation_tail_force()). The sphere
      // is found again with its radius grown by the step's relative motion, Δt(|v^{n+1/2}| +
      // |v_wall|), which covers the gap opened since.
      [[maybe_unused]] auto separation_tail = [&](const unsigned int w, const auto &wall,
                                                  auto &&wall_velocity) {
        const InteractionCoefficients &c = wall_table_[w * n_mat + p_.material[i]];
        if (!(c.normal_force_floor < 0.0))
          return;
        const WallContact before = analytic_contact(w, Vec3(x - dt_ * p_.velocity[i]), r);
        if (!(before.overlap > 0.0))
          return;
        const double grow =
          dt_ * (p_.velocity[i].norm() + wall.velocity_at(x).norm()) + before.overlap;
        WallContact now;
        if (!wall.contact(x, r + grow, now))
          return;
        now.overlap -= grow; // the overlap of the sphere itself, ≤ 0
        const Vec3 v_wall = wall_velocity(now);
        const double v_n = (v_pred_[i] - v_wall).dot(now.normal);
        const double f_n = Law::separation_tail_force(
          c, p_.mass[i], Law::Normal::wall_parameter(c, r, now.effective_radius), now.overlap,
          before.overlap, v_n, wall_normal_force_[wall_slot(w, i)],
          0.5 * dt_ * p_.inverse_mass[i]);
        if (f_n == 0.0)
          return;
        const Vec3 force = f_n * now.normal; // central: no torque on the sphere
        f += force;
        block_wall_force_[b * n_walls + w] -= force;
        block_wall_torque_[b * n_walls + w] += (now.point - wall.pivot).cross(-force);
        if constexpr (tally)
          {
            contact::ContactPower cp;
            cp.normal_damping = -f_n * v_n;
            cp.normal_damping_force = f_n;
            block_power_[b].add(cp, 1.0);
            dl->normal += force;
            block_power_[b].wall += force.dot(v_wall);
          }
      };
      WallContact wc;
      unsigned int w = 0;
      const std::uint64_t reach = plane_reach_[i] | planes_always_;
      if (reach == 0 && plane_pose_.size() == system_.walls.planes.size())
        w = static_cast<unsigned int>(plane_pose_.size()); // the common case: no plane in reach
      else
        for (const PlaneWall &wall : system_.walls.planes)
          {
            if (w < plane_pose_.size() && !((reach >> w) & 1))
              {
                ++w; // out of reach until the next rebuild, and its history was cleared then
                continue;
              }
            // an infinite plane out of reach: PlaneWall::contact's own first test, inlined
            const bool out_of_reach = !wall.bounded && (x - wall.origin).dot(wall.normal) >= r;
            if (!out_of_reach && wall.contact(x, r, wc))
              {
                one(w, wall, wc, surface(wall, wc), history(w), roll_history(w), 1.0,
                    wall_normal_force_[wall_slot(w, i)]);
                if constexpr (Law::has_cohesion)
                  touch_bridge(w, wall, wc);
              }
            else
              {
                if constexpr (Law::has_cohesion)
                  stretched_wall_bridge(w, wall);
                drop(w);
                if constexpr (Law::Normal::constant_stiffness)
                  if (tensile_)
                    separation_tail(w, wall,
                                    [&](const WallContact &c) { return surface(wall, c); });
                wall_normal_force_[wall_slot(w, i)] = 0.0;
              }
            ++w;
          }
      for (const CylinderWall &wall : system_.walls.cylinders)
        {
          if (wall.contact(x, r, wc))
            {
              one(w, wall, wc, wall.velocity_at(wc.point), history(w), roll_history(w), 1.0,
                  wall_normal_force_[wall_slot(w, i)]);
              if constexpr (Law::has_cohesion)
                touch_bridge(w, wall, wc);
            }
          else
            {
              if constexpr (Law::has_cohesion)
                stretched_wall_bridge(w, wall);
              drop(w);
              if constexpr (Law::Normal::constant_stiffness)
                if (tensile_)
                  separation_tail(w, wall,
                                  [&](const WallContact &c) { return wall.velocity_at(c.point); });
              wall_normal_force_[wall_slot(w, i)] = 0.0;
            }
          ++w;
        }
      if (system_.walls.meshes.empty())
        return;
      // no mesh in reach until the next rebuild, and (update_mesh_reach()) no mesh contact
      // left from the last evaluation: nothing to do
      if (system_.walls.meshes.size() <= 64 && std::size_t(i) < mesh_reach_.size() &&
          (mesh_reach_[i] | meshes_always_) == 0)
        return;
      // Mesh walls: several contacts per particle. The history of a contact (tangential and EPSD
      // springs, last normal force) is found again next step as the previous contact of the same
      // particle nearest to it (within r/2), with the same Euler weight, so it goes with the
      // contact when the closest point moves on to the next face (the face index switches, the
      // point moves continuously).
      thread_local std::vector<MeshContact> found;
      const std::size_t n_meshes = system_.walls.meshes.size();
      for (std::size_t m = 0; m < n_meshes; ++m, ++w)
        {
          const MeshWall &mesh = system_.walls.meshes[m];
          unsigned char &count = mesh_history_count_[std::size_t(i) * n_meshes + m];
          if (count == 0 && m < 64 && std::size_t(i) < mesh_reach_.size() &&
              !(((mesh_reach_[i] | meshes_always_) >> m) & 1))
            continue; // out of reach until the next rebuild (update_mesh_reach())
          if (m < 64 && std::size_t(i) < mesh_flat_.size() &&
              ((mesh_flat_[i] & ~meshes_always_) >> m) & 1)
            {
              // over a flat region of a static mesh (update_mesh_reach()): the plane's contact
              MeshContact mc;
              const std::size_t slot = std::size_t(i) * std::min<std::size_t>(n_meshes, 64) + m;
              switch (mesh.contact_on_flat_region(mesh_flat_region_[slot], x, r, mc))
                {
                  case FlatContact::none:
                    found.clear();
                    break;
                  case FlatContact::touching:
                    found.assign(1, mc);
                    break;
                  case FlatContact::unresolved:
                    mesh.contacts(x, r, found);
                    break;
                }
            }
          else
            mesh.contacts(x, r, found);
          const std::size_t base = (std::size_t(i) * n_meshes + m) * mesh_history_slots;
          std::array<Vec3, mesh_history_slots> new_point, new_xi, new_roll;
          std::array<double, mesh_history_slots> new_normal_force;
          std::array<signed char, mesh_history_slots> new_weight;
          unsigned int taken = 0; // bit q: old slot q already inherited
          std::size_t n_new = 0;
          for (const MeshContact &mc : found)
            {
              Vec3 xi = Vec3::Zero(), roll = Vec3::Zero();
              double normal_force = 0.0;
              // the previous contact nearest to it, with the same Euler weight, if any
              double best = 0.25 * r * r;
              int from = -1;
              for (unsigned int q = 0; q < count; ++q)
                {
                  const double d2 = (mesh_history_point_[base + q] - mc.point).squaredNorm();
                  if (!((taken >> q) & 1) && d2 < best &&
                      mesh_history_weight_[base + q] == mc.weight)
                    {
                      best = d2;
                      from = static_cast<int>(q);
                    }
                }
              if (from >= 0)
                {
                  if constexpr (Law::has_tangential)
                    xi = mesh_history_xi_[base + from];
                  if constexpr (Law::has_rolling_history)
                    roll = mesh_history_roll_[base + from];
                  normal_force = mesh_history_normal_force_[base + from];
                  taken |= 1u << from;
                }
              const WallContact wc{mc.normal, mc.point, mc.overlap, mc.effective_radius};
              const Vec3 f_on_particle =
                one(w, mesh, wc, mesh.velocity_at(mc), xi, roll, static_cast<double>(mc.weight),
                    normal_force);
              block_mesh_loads_[b].push_back({static_cast<unsigned int>(m), mc.face, mc.shape,
                                              Vec3(-f_on_particle)});
              if (n_new < mesh_history_slots)
                {
                  new_point[n_new] = mc.point;
                  new_xi[n_new] = xi;
                  new_roll[n_new] = roll;
                  new_normal_force[n_new] = normal_force;
                  new_weight[n_new] = static_cast<signed char>(mc.weight);
                  ++n_new;
                }
            }
          // springs of contacts that ended, with the overlap at the last evaluation (from the
          // closest point found then)
          auto release_mesh = [&](const std::vector<Vec3> &springs, double &booked) {
            for (unsigned int q = 0; q < count; ++q)
              if (!((taken >> q) & 1) && !is_zero_bits(springs[base + q]))
                {
                  const InteractionCoefficients &c = wall_table_[w * n_mat + p_.material[i]];
                  const double before =
                    r - (x - dt_ * p_.velocity[i] - mesh_history_point_[base + q]).norm();
                  booked += mesh_history_weight_[base + q] *
                            released_spring_energy(c, Law::Normal::wall_parameter(c, r, r),
                                                   springs[base + q], before);
                }
          };
          if constexpr (tally && Law::has_tangential)
            release_mesh(mesh_history_xi_, block_power_[b].friction);
          if constexpr (tally && Law::has_rolling_history)
            release_mesh(mesh_history_roll_, block_power_[b].rolling_friction);
          for (std::size_t q = 0; q < n_new; ++q)
            {
              mesh_history_point_[base + q] = new_point[q];
              mesh_history_normal_force_[base + q] = new_normal_force[q];
              mesh_history_weight_[base + q] = new_weight[q];
              if constexpr (Law::has_tangential)
                mesh_history_xi_[base + q] = new_xi[q];
              if constexpr (Law::has_rolling_history)
                mesh_history_roll_[base + q] = new_roll[q];
            }
          count = static_cast<unsigned char>(n_new);
        }
    }

    /// A report with the fields every blow-up shares.
    BlowUpReport blow_up_report(const BlowUpReport::Kind kind, const Index i) const
    {
      BlowUpReport r;
      r.kind = kind;
      r.time = system_.time;
      r.particle = p_.id[i];
      r.position = p_.position[i];
      r.velocity = p_.velocity[i];
      r.time_step = dt_;
      r.critical_time_step = critical_.limit;
      r.governing_contact = critical_.governing;
      r.overlap_limit = max_overlap_fraction_;
      return r;
    }

    /// The likely cause of an excessive overlap, in words: particles placed overlapping (`fresh`:
    /// a particle of the contact has not been through a force evaluation yet), an overlap that
    /// grew while the contact opens (a centre that crossed its partner or a face within a step),
    /// Δt near the stability limit, a closing speed that crosses a large part of the radius per
    /// step, or one too high for the contact stiffness.
    std::string overlap_cause(const double approach_speed, const double radius,
                              const bool fresh) const
    {
      std::ostringstream s;
      s.precision(3);
      const double ratio = dt_ / critical_.limit;
      const double per_step = approach_speed * dt_ / radius;
      if (!(approach_speed > 0.0) && fresh)
        s << "the particles overlap without approaching each other: they were placed (or "
             "inserted) overlapping; check the initial positions and radii";
      else if (!(approach_speed > 0.0))
        s << "the overlap exceeds the limit while the contact opens (separating at "
          << -approach_speed << " m/s): it grew past the limit within one step, so the centre "
             "has likely crossed the partner's surface (tunnelling) and is pushed through; "
             "reduce dt (now " << ratio << " of the critical step) or the speed";
      else if (ratio > 0.5)
        s << "dt is " << ratio << " of the critical step (" << critical_.governing
          << "): too close to the stability limit; reduce the time step";
      else if (per_step > 0.05)
        s << "the contact closes by " << per_step << " of the radius per step (approach speed "
          << approach_speed << " m/s): the impact speed is too high for dt = " << ratio
          << " of the critical step; reduce dt or the speed";
      else
        s << "the approach speed " << approach_speed
          << " m/s is too high for the contact stiffness (dt is " << ratio
          << " of the critical step): stiffen the contact (NORMK) or lower the speed";
      return s.str();
    }

    /// Largest displacement in one step of a two-sided wall (a mesh wall's fastest node, a
    /// moving rectangle's fastest corner) [m], and which wall it is.
    double two_sided_wall_step(std::string &name) const
    {
      double worst = 0.0;
      for (const MeshWall &m : system_.walls.meshes)
        if (m.max_node_speed() * dt_ > worst)
          {
            worst = m.max_node_speed() * dt_;
            name = m.name;
          }
      for (const PlaneWall &w : system_.walls.planes)
        {
          if (!w.bounded || (w.velocity.isZero(0.0) && w.angular_velocity.isZero(0.0)))
            continue;
          for (const double su : {-1.0, 1.0})
            for (const double sv : {-1.0, 1.0})
              {
                const Vec3 corner =
                  w.origin + su * w.half_extent[0] * w.u + sv * w.half_extent[1] * w.v;
                const double d = w.velocity_at(corner).norm() * dt_;
                if (d > worst)
                  {
                    worst = d;
                    name = w.name;
                  }
              }
        }
      return worst;
    }

    /**
     * The tunnelling guards after the drift (see max_step_fraction): `max_step` is the largest
     * |Δx_i| / r_i of the step. Throws BlowUp for a particle or a two-sided wall that moved
     * more than max_step_fraction of a radius, and, when a particle's step relative to a
     * two-sided wall can have carried its centre through the wall unseen by the overlap check
     * (2 (1 − f) r for the overlap fraction f), for a centre that crossed a face.
     */
    void check_displacements(const double max_step)
    {
      if (max_step > max_step_fraction)
        report_displacement();
      std::string wall_name;
      const double wall_step = two_sided_wall_step(wall_name);
      if (wall_step > max_step_fraction * min_radius_)
        report_wall_displacement(wall_name, wall_step);
      const double unseen = 2.0 * (1.0 - max_overlap_fraction_); // relative step, in radii
      if (max_step + wall_step / min_radius_ >= unseen)
        check_crossings();
    }

    /// Throws for the particle that moved the most radii in the step.
    [[noreturn]] void report_displacement() const
    {
      Index worst = 0;
      double worst_ratio = -1.0;
      for (Index i = 0; i < n_owned_; ++i)
        {
          const double ratio = dt_ * p_.velocity[i].norm() / p_.radius[i];
          if (ratio > worst_ratio)
            {
              worst_ratio = ratio;
              worst = i;
            }
        }
      BlowUpReport r = blow_up_report(BlowUpReport::Kind::excessive_displacement, worst);
      r.overlap = r.overlap_fraction = r.approach_speed = std::numeric_limits<double>::quiet_NaN();
      const double speed = p_.velocity[worst].norm();
      r.radii_per_step = worst_ratio;
      r.time_step_needed = max_step_fraction * p_.radius[worst] / speed;
      std::ostringstream s;
      s.precision(3);
      s << "at " << speed << " m/s a sphere of radius " << p_.radius[worst] << " m moves "
        << worst_ratio << " radii per step (limit " << max_step_fraction
        << "): between two force evaluations it can pass through a wall or another sphere, and "
           "no contact is resolved; reduce dt below "
        << r.time_step_needed << " s or the speed";
      r.cause = s.str();
      throw BlowUp(std::move(r));
    }

    /// Throws for a two-sided wall whose fastest point moves `step` [m] per step.
    [[noreturn]] void report_wall_displacement(const std::string &name, const double step) const
    {
      const Index smallest = static_cast<Index>(
        std::min_element(p_.radius.begin(), p_.radius.end()) - p_.radius.begin());
      BlowUpReport r = blow_up_report(BlowUpReport::Kind::excessive_displacement, smallest);
      r.overlap = r.overlap_fraction = r.approach_speed = std::numeric_limits<double>::quiet_NaN();
      r.partner_wall = name.empty() ? std::string("(unnamed)") : name;
      const double speed = step / dt_;
      r.radii_per_step = step / min_radius_;
      r.time_step_needed = max_step_fraction * min_radius_ / speed;
      std::ostringstream s;
      s.precision(3);
      s << "the wall's fastest point moves at " << speed << " m/s, " << r.radii_per_step
        << " radii of the smallest particle (" << min_radius_ << " m) per step (limit "
        << max_step_fraction << "): a two-sided wall moving that far per step can pass "
           "through a particle; reduce dt below "
        << r.time_step_needed << " s or the wall's speed";
      r.cause = s.str();
      throw BlowUp(std::move(r));
    }

    /// The swept test of every particle whose step relative to a two-sided wall reaches
    /// 2 (1 − f) r against that wall's faces (mesh walls) or rectangle; throws for the first
    /// centre that crossed one.
    void check_crossings() const
    {
      const double unseen = 2.0 * (1.0 - max_overlap_fraction_);
      for (Index i = 0; i < n_owned_; ++i) // a ghost is checked by its owner
        {
          const Vec3 &x = p_.position[i], &v = p_.velocity[i];
          const double r = p_.radius[i];
          const double own = dt_ * v.norm();
          for (const MeshWall &m : system_.walls.meshes)
            {
              const double relative = own + dt_ * m.max_node_speed(); // bounds the relative step
              if (relative < unseen * r)
                continue;
              const long face = m.crossed_face(x, v, dt_, relative * (1.0 + 1e-9) + 1e-12 * r);
              if (face >= 0)
                report_tunnelling(i, m.name, "face " + std::to_string(face), relative / r);
            }
          for (const PlaneWall &w : system_.walls.planes)
            {
              if (!w.bounded)
                continue; // a half-space: a centre behind it has an overlap above r
              const double relative = own + dt_ * w.velocity.norm();
              if (relative < unseen * r)
                continue;
              // centre relative to the rectangle at the start and the end of the step
              // (translation only over the step; a rotation per step this large is refused
              // by the wall-displacement guard at the corners)
              const Vec3 x0 = x - dt_ * v, o0 = w.origin - dt_ * w.velocity;
              const double s0 = (x0 - o0).dot(w.normal), s1 = (x - w.origin).dot(w.normal);
              if (!((s0 < 0.0 && s1 > 0.0) || (s0 > 0.0 && s1 < 0.0)))
                continue;
              const double tau = s0 / (s0 - s1);
              const Vec3 p = x0 + tau * (x - x0) - (o0 + tau * (w.origin - o0));
              if (std::abs(p.dot(w.u)) <= w.half_extent[0] && std::abs(p.dot(w.v)) <= w.half_extent[1])
                report_tunnelling(i, w.name, "the rectangle", relative / r);
            }
        }
    }

    [[noreturn]] void report_tunnelling(const Index i, const std::string &wall,
                                        const std::string &where, const double radii) const
    {
      BlowUpReport r = blow_up_report(BlowUpReport::Kind::tunnelling, i);
      r.overlap = r.overlap_fraction = r.approach_speed = std::numeric_limits<double>::quiet_NaN();
      r.partner_wall = wall.empty() ? std::string("(unnamed)") : wall;
      r.radii_per_step = radii;
      const double unseen = 2.0 * (1.0 - max_overlap_fraction_);
      r.time_step_needed = dt_ * unseen / radii;
      std::ostringstream s;
      s.precision(3);
      s << "its centre crossed " << where << " of the wall within one step, moving " << radii
        << " radii relative to the wall: on the far side the contact pushes it on through. A "
           "two-sided wall is only safe while the relative step stays below 2 (1 - "
        << max_overlap_fraction_ << ") = " << unseen
        << " radii (the blow-up overlap fraction " << max_overlap_fraction_
        << "); reduce dt below " << r.time_step_needed << " s, or the overlap fraction";
      r.cause = s.str();
      throw BlowUp(std::move(r));
    }

    /// The cause of a pair overlap when the static load on the contact (the heavier partner's
    /// weight over its pair contacts) exceeds what the contact holds at the blow-up overlap
    /// f·r_min, with the NORMK (or, for Hertz, the factor on E) that would carry it; else "".
    std::string static_load_cause(const Index i, const Index j, const contact::ContactInput &in,
                                  const double r_min) const
    {
      const double g = system_.gravity.norm();
      const Index h = p_.inverse_mass[i] < p_.inverse_mass[j] ? i : j; // the heavier partner
      if (!(g > 0.0) || !(p_.inverse_mass[h] > 0.0))
        return {};
      std::size_t n_contacts = 0;
      for_each_pair_contact([&](std::size_t, const Index a, const Index b,
                                const contact::ContactInput &) { n_contacts += a == h || b == h; });
      const double load = g / p_.inverse_mass[h] / double(std::max<std::size_t>(n_contacts, 1));
      const std::size_t n_mat = system_.materials.size();
      const InteractionCoefficients &c = pair_table_[p_.material[i] * n_mat + p_.material[j]];
      const double held =
        Law::Normal::response(c, in.parameter, max_overlap_fraction_ * r_min).elastic_force;
      if (!(load > held))
        return {};
      std::ostringstream s;
      s.precision(3);
      s << "the static load on the contact, about " << load << " N (the weight of particle "
        << p_.id[h] << " over its " << n_contacts << " contact(s)), exceeds the " << held
        << " N it holds at the blow-up overlap " << max_overlap_fraction_
        << " r: crushed, not struck; ";
      if (system_.contact.normal == NormalModel::hertz)
        s << "a Young modulus " << load / held << " x larger would carry it";
      else if (c.normk < 0.0)
        s << "NORMK <= " << c.normk * load / held << " N/m would carry it";
      else
        s << "NORMK >= " << c.normk * load / held << " would carry it";
      return s.str();
    }

    [[noreturn]] void report_non_finite() const
    {
      for (Index i = 0; i < p_.n_particles(); ++i)
        if (!p_.position[i].allFinite() || !p_.velocity[i].allFinite())
          {
            BlowUpReport r = blow_up_report(BlowUpReport::Kind::non_finite, i);
            r.overlap = r.overlap_fraction = r.approach_speed =
              std::numeric_limits<double>::quiet_NaN();
            std::ostringstream s;
            s.precision(3);
            s << "a non-finite position or velocity; dt is " << dt_ / critical_.limit
              << " of the critical step";
            if (dt_ > 0.5 * critical_.limit)
              s << ", close to the stability limit: reduce the time step";
            else
              s << ", so more likely a non-finite input (position, velocity, force, wall motion) "
                   "or an earlier contact that blew up";
            r.cause = s.str();
            throw BlowUp(std::move(r));
          }
      // finite position and velocity, but |x − x_build|² overflows: a particle (or its position
      // at the last neighbour build) beyond ~1e154 m; report that particle, not a placeholder
      Index culprit = 0;
      for (Index i = 0; i < p_.n_particles(); ++i)
        if (!std::isfinite((p_.position[i] - x_at_build_[i]).squaredNorm()))
          {
            culprit = i;
            break;
          }
      BlowUpReport r = blow_up_report(BlowUpReport::Kind::non_finite, culprit);
      r.overlap = r.overlap_fraction = r.approach_speed = std::numeric_limits<double>::quiet_NaN();
      std::ostringstream s;
      s.precision(3);
      s << "its displacement since the last neighbour-list build (from "
        << x_at_build_[culprit].transpose() << ") overflows although position and velocity are finite: a coordinate beyond ~1e154 m; "
           "keep the scene within a sane domain";
      r.cause = s.str();
      throw BlowUp(std::move(r));
    }

    /// Finds the contact with the overlap `worst` (relative to the smaller radius) and throws.
    [[noreturn]] void report_overlap(const double worst) const
    {
      BlowUpReport r;
      bool found = false;
      for_each_pair_contact([&](std::size_t, const Index i, const Index j,
                                const contact::ContactInput &in) {
        const double r_min = std::min(p_.radius[i], p_.radius[j]);
        if (found || in.overlap / r_min < worst * (1 - 1e-12))
          return;
        found = true;
        r = blow_up_report(BlowUpReport::Kind::excessive_overlap, i);
        r.partner_particle = p_.id[j];
        r.overlap = in.overlap;
        r.overlap_fraction = in.overlap / r_min;
        const Vec3 normal = (p_.position[i] - p_.position[j]).normalized();
        r.approach_speed = -(p_.velocity[i] - p_.velocity[j]).dot(normal);
        r.cause = overlap_cause(r.approach_speed, r_min,
                                i >= unevaluated_from_ || j >= unevaluated_from_);
        if (std::string s = static_load_cause(i, j, in, r_min);
            !s.empty() && !(r.approach_speed * dt_ > 0.05 * r_min))
          r.cause = std::move(s); // crushed under a weight, not struck
      });
      for (Index i = 0; i < p_.n_particles() && !found; ++i)
        for_each_wall(i, [&](const unsigned int, const WallCommon &wall, const WallContact &wc,
                             const int, const std::size_t) {
          if (found || wc.overlap / p_.radius[i] < worst * (1 - 1e-12))
            return;
          found = true;
          r = blow_up_report(BlowUpReport::Kind::excessive_overlap, i);
          r.partner_wall = wall.name.empty() ? std::string("(unnamed)") : wall.name;
          r.overlap = wc.overlap;
          r.overlap_fraction = wc.overlap / p_.radius[i];
          r.approach_speed = -(p_.velocity[i] - wall.velocity_at(wc.point)).dot(wc.normal);
          r.cause = overlap_cause(r.approach_speed, p_.radius[i], i >= unevaluated_from_);
        });
      if (!found) // cannot happen: `worst` was measured on one of these contacts
        {
          r.kind = BlowUpReport::Kind::excessive_overlap;
          r.time = system_.time;
          r.time_step = dt_;
          r.critical_time_step = critical_.limit;
          r.overlap_fraction = worst;
          r.cause = "an overlap beyond the limit on a contact that could not be located again";
        }
      throw BlowUp(std::move(r));
    }

    static constexpr std::size_t block_size = 512;

    System &system_;
    ParticleStore &p_;
    /// The decomposition over processes, or nullptr (not owned).
    DomainDecomposition *domain_ = nullptr;
    /// Slots [0, n_owned_) are this process's particles, the rest ghosts (all without domain_).
    Index n_owned_ = 0;
    CriticalTimeStep critical_;
    double dt_, skin_;
    unsigned int n_threads_;
    double max_overlap_fraction_;
    bool parallel_;
    bool initialized_ = false;
    /// resume_from() gave the state: the first step evaluates no forces before its kick
    bool resumed_ = false;
    /// A decomposed stepper's rows from resume_from(), for its first redistribution.
    std::optional<ParticleRows> resumed_rows_;
    /// A decomposed stepper's BlowUp, held until every process agrees to stop (collectively()).
    std::optional<BlowUp> pending_blow_up_;
    EnergyTracking energy_;
    /// LeverArm: 0 for the radius, 1 for the contact point (a = r − share·d/2, walls r − share·d)
    double lever_overlap_share_;
    bool rolling_effective_; ///< RollingRadius::effective: R* for both spheres of a pair
    std::uint64_t n_steps_ = 0;
    EnergyTally tally_;
    PowerSums last_power_;     ///< powers of the last evaluation, P^n (trapezoidal rule)
    bool power_valid_ = false; ///< last_power_ belongs to the previous evaluation
    std::vector<PowerSums> row_power_, block_power_; ///< per particle row, per block (tally)
    bool half_booked_ = false; ///< the last update_tally() booked the first half of its powers
    /// DissipativeLoads of the last evaluation: per row (i's side), per particle, and j's side
    /// per entry at column_pos_[k]; valid when that evaluation kept the tally
    std::vector<DissipativeLoads> dissipative_row_, dissipative_;
    std::vector<PartnerLoads> partner_loads_;
    /// per entry at column_pos_[k]: 0 apart, else partner_loads_ is set (PartnerLoads codes)
    std::vector<unsigned char> touching_;
    bool dissipative_valid_ = false;

    std::vector<InteractionCoefficients> pair_table_; ///< [m_i · n_mat + m_j]
    /// Some contact may pull (NormalForceSign::tensile_allowed): only then are just-opened
    /// contacts looked at for the dashpot's tail (ContactLaw::separation_tail_force()).
    bool tensile_ = false;
    std::vector<InteractionCoefficients> wall_table_; ///< [wall · n_mat + m]
    NeighborList list_;
    std::vector<Vec3> history_;      ///< tangential spring ξ per entry
    std::vector<Vec3> wall_history_; ///< tangential spring ξ per [slot · n_walls + wall]
    /// EPSD rolling spring q (rolling/epsd.h) per entry and per [slot · n_walls + wall]; empty
    /// for every other rolling model
    std::vector<Vec3> roll_, wall_roll_;
    /// Normal force f_n of the last evaluation, per entry and per [slot · n_walls + wall] of
    /// analytic walls (0: not touching then), that the normal dashpot's implicit velocity reads
    /// (ContactInput::normal_force_before); mesh contacts keep theirs per history slot.
    std::vector<double> normal_force_, wall_normal_force_;
    std::vector<unsigned char> bridge_;      ///< liquid bridge exists, per entry (cohesion)
    std::vector<unsigned char> wall_bridge_; ///< the same per [slot · n_walls + wall]
    double bridge_reach_ = 0.0;              ///< largest rupture distance [m] (cohesion)
    std::vector<std::size_t> column_pos_; ///< entry k → its position in the transpose
    std::vector<Vec3> pair_force_;   ///< force on i per entry, stored at column_pos_[k]
    std::vector<Vec3> pair_torque_j_; ///< torque on j per entry, stored at column_pos_[k]
    std::vector<Vec3> row_force_, row_torque_; ///< per particle: sum over its own row
    std::vector<std::uint64_t> plane_reach_; ///< per particle: bit w = plane w in reach
    std::vector<PlaneWall> plane_pose_;      ///< the culled planes as they were at the rebuild
    std::uint64_t planes_always_ = 0;        ///< planes moved or changed since: always checked
    std::vector<std::uint64_t> mesh_reach_;  ///< per particle: bit m = mesh m in reach
    std::uint64_t meshes_always_ = 0;        ///< meshes moved or changed since: always checked
    /// per particle: bit m = static mesh m is one plane within reach (mesh_flat_region_)
    std::vector<std::uint64_t> mesh_flat_;
    /// per [particle · min(n_meshes, 64) + m]: the plane certified at the rebuild
    std::vector<FlatRegion> mesh_flat_region_;
    std::vector<Vec3> x_at_build_;
    std::vector<Vec3> v_pred_, w_pred_; ///< predicted v^{n+1}, ω^{n+1} (dashpots, rolling)
    std::vector<Vec3> block_wall_force_, block_wall_torque_;
    /// A mesh-wall contact's force, for the nodal loads.
    struct MeshLoad
    {
      unsigned int mesh, face;
      std::array<double, 4> shape;
      Vec3 force_on_wall;
    };
    std::vector<std::vector<MeshLoad>> block_mesh_loads_; ///< per block of particles
    /// Tangential history of mesh contacts: per (particle, mesh) up to this many contacts.
    static constexpr std::size_t mesh_history_slots = 6;
    std::vector<Vec3> mesh_history_point_, mesh_history_xi_; ///< [(slot·n_meshes + m)·K + q]
    std::vector<Vec3> mesh_history_roll_;                    ///< EPSD q, the same layout
    std::vector<signed char> mesh_history_weight_;           ///< Euler weight of each slot
    std::vector<double> mesh_history_normal_force_;          ///< its last normal force [N]
    std::vector<unsigned char> mesh_history_count_;          ///< [slot·n_meshes + m]
    std::vector<unsigned int> servo_planes_; ///< indices of the pressure-controlled planes
    std::vector<double> servo_half_, servo_accel_; ///< per servo plane: v^{n+½}, a^n (one step)
    std::vector<unsigned char> servo_on_; ///< per servo plane: pressure-controlled in this step
    double max_radius_ = 0.0;
    double min_radius_ = 0.0;
    /// Slots from here on have not been through a force evaluation yet (placed or inserted):
    /// an overlap found on them was there from the start.
    Index unevaluated_from_ = 0;
    /// Per mesh wall: the nodes that received a load in the last evaluation (cleared next time).
    std::vector<std::vector<std::uint32_t>> mesh_loaded_nodes_;
    bool mesh_loads_cleared_ = false; ///< node_load was zeroed in full once by this stepper
    Vec3 scratch_ = Vec3::Zero(), scratch_wall_ = Vec3::Zero();
    Vec3 scratch_roll_ = Vec3::Zero(), scratch_wall_roll_ = Vec3::Zero();
    PhaseTimes times_;
  };
} // namespace dem
