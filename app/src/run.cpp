#include <app/input_error.h>
#include <app/output.h>
#include <app/run.h>
#include <app/scene_builder.h>

#include "structure.h"

#include <fem_plugin/mpi_world.h>
#include <parallel/domain.h>

#include <dem/core/error.h>
#include <dem/system/checkpoint.h>
#include <dem/system/energy.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <limits>
#include <map>
#include <memory>
#include <numeric>
#include <optional>
#include <ostream>
#include <sstream>
#include <unordered_map>
#include <unistd.h>

#include <mpi.h>

namespace app
{
  namespace
  {
    using dem::Vec3;
    namespace io = dem::checkpoint_io;

    // ------------------------------------------------------------ signals

    volatile std::sig_atomic_t received_signal = 0;

    extern "C" void remember_signal(const int signal_number)
    {
      received_signal = signal_number;
    }

    /// Installs the SIGINT/SIGTERM handlers for the lifetime of a run and restores the old ones.
    class SignalGuard
    {
    public:
      SignalGuard()
      {
        received_signal = 0;
        struct sigaction action = {};
        action.sa_handler = remember_signal;
        sigemptyset(&action.sa_mask);
        sigaction(SIGINT, &action, &old_int_);
        sigaction(SIGTERM, &action, &old_term_);
      }
      ~SignalGuard()
      {
        sigaction(SIGINT, &old_int_, nullptr);
        sigaction(SIGTERM, &old_term_, nullptr);
      }
      SignalGuard(const SignalGuard &) = delete;
      SignalGuard &operator=(const SignalGuard &) = delete;

    private:
      struct sigaction old_int_ = {}, old_term_ = {};
    };

    // ------------------------------------------------------------ formatting

    std::string number(const double v)
    {
      char b[32];
      std::snprintf(b, sizeof b, "%.17g", v);
      return b;
    }
    std::string short_number(const double v)
    {
      char b[32];
      std::snprintf(b, sizeof b, "%.4g", v);
      return b;
    }
    std::string column_name(const std::string &wall)
    {
      std::string s = wall;
      for (char &c : s)
        if (c == ',' || c == ' ' || c == '"' || c == '\t')
          c = '_';
      return s;
    }

    /// The step before which an event at time t happens: ⌈t/Δt⌉ with a relative slack of 1e-9,
    /// so that t = 1000 Δt computed with round-off is step 1000, not 1001. An event beyond 2^64
    /// steps never happens: the conversion saturates (an Output interval of 1e30 s converted to
    /// 0, made every chunk of steps empty and hung the run).
    std::uint64_t step_of(const double t, const double dt)
    {
      const double n = std::ceil(t / dt * (1.0 - 1e-9));
      return n < 0x1p64 ? static_cast<std::uint64_t>(std::max(n, 0.0))
                        : std::numeric_limits<std::uint64_t>::max();
    }

    // ------------------------------------------------------------ the app's checkpoint blob

    /// A particle a pour added, as a restart must re-create it before the checkpoint restores
    /// its state (the checkpoint's scene fingerprint covers every particle).
    struct AddedParticle
    {
      std::uint64_t id = 0;
      double radius = 0.0;
      std::uint32_t material = 0;
      std::uint32_t convention = 0;
      double position[3] = {0, 0, 0}; ///< at the checkpoint, so the new stepper's grid is sane
    };

    /// Everything of a run that is not in the System or the Stepper.
    struct RunState
    {
      std::uint64_t step = 0;
      std::array<std::uint64_t, 6> random{};
      std::vector<Pour::State> pours;
      dem::EnergyTally carried;     ///< tallies of the steppers replaced after pour batches
      double inserted_energy = 0.0; ///< kinetic + potential energy the inserted particles brought
      double removed_energy = 0.0;  ///< kinetic + potential energy the outlets took away
      std::uint64_t n_removed = 0;  ///< particles the outlets took away
      /// Deformable structures: their staggered scheme's state and each solid's own, in the
      /// scene's order of the deformable structures.
      std::string scheme_state;
      std::vector<std::string> solid_states;
      std::vector<AddedParticle> added;
      std::uint64_t vtu_index = 0, diagnostics_index = 0, checkpoint_index = 0;
      std::vector<std::pair<double, std::string>> particle_snapshots, wall_snapshots;
      std::string diagnostics_csv;
      std::vector<std::string> probe_csv;
    };

    constexpr char state_magic[] = "demfem-run-state";
    // 2: outlets (removed energy and count); 3: the state of a deformable structure;
    // 4: several structures
    constexpr std::uint32_t state_version = 4;

    /// The blob is the serialised state followed by its own length. A restart reads it with
    /// dem::read_checkpoint_info() before it has a System to restore into: it needs the
    /// pour-added particles to rebuild that System. (It used to find it at the end of the file;
    /// the scene entries of checkpoint format 5 follow it now.)
    std::string encode(const RunState &s)
    {
      std::ostringstream out;
      io::write_string(out, state_magic);
      io::write(out, state_version);
      io::write(out, s.step);
      io::write(out, s.random);
      io::write_array(out, s.pours);
      io::write(out, s.carried);
      io::write(out, s.inserted_energy);
      io::write(out, s.removed_energy);
      io::write(out, s.n_removed);
      io::write_string(out, s.scheme_state);
      io::write<std::uint64_t>(out, s.solid_states.size());
      for (const std::string &solid : s.solid_states)
        io::write_string(out, solid);
      io::write_array(out, s.added);
      io::write(out, s.vtu_index);
      io::write(out, s.diagnostics_index);
      io::write(out, s.checkpoint_index);
      for (const auto *list : {&s.particle_snapshots, &s.wall_snapshots})
        {
          io::write<std::uint64_t>(out, list->size());
          for (const auto &[t, f] : *list)
            {
              io::write(out, t);
              io::write_string(out, f);
            }
        }
      io::write_string(out, s.diagnostics_csv);
      io::write<std::uint64_t>(out, s.probe_csv.size());
      for (const std::string &p : s.probe_csv)
        io::write_string(out, p);
      std::string blob = out.str();
      const std::uint64_t size = blob.size();
      blob.append(reinterpret_cast<const char *>(&size), sizeof size);
      return blob;
    }

    RunState decode(const std::string &blob, const std::string &file)
    {
      auto refuse = [&](const std::string &why) {
        return dem::CheckpointError(dem::CheckpointError::Reason::corrupt, file,
                                    "the run state stored by demfem is unusable: " + why);
      };
      if (blob.size() < sizeof(std::uint64_t))
        throw refuse("it is missing (the file was not written by `demfem run`)");
      std::istringstream in(blob.substr(0, blob.size() - sizeof(std::uint64_t)));
      RunState s;
      try
        {
          if (io::read_string(in, "magic") != state_magic)
            throw refuse("it was not written by `demfem run`");
          if (const auto v = io::read<std::uint32_t>(in, "version"); v != state_version)
            throw refuse("version " + std::to_string(v) + ", this build reads " +
                         std::to_string(state_version));
          s.step = io::read<std::uint64_t>(in, "step");
          s.random = io::read<std::array<std::uint64_t, 6>>(in, "random state");
          io::read_array(in, s.pours, "pours");
          s.carried = io::read<dem::EnergyTally>(in, "energy tally");
          s.inserted_energy = io::read<double>(in, "inserted energy");
          s.removed_energy = io::read<double>(in, "removed energy");
          s.n_removed = io::read<std::uint64_t>(in, "removed count");
          s.scheme_state = io::read_string(in, "scheme state");
          const auto n_solids = io::read<std::uint64_t>(in, "structure count");
          if (n_solids > 1024)
            throw refuse("implausible structure count");
          for (std::uint64_t k = 0; k < n_solids; ++k)
            s.solid_states.push_back(io::read_string(in, "structure state"));
          io::read_array(in, s.added, "added particles");
          s.vtu_index = io::read<std::uint64_t>(in, "vtu index");
          s.diagnostics_index = io::read<std::uint64_t>(in, "diagnostics index");
          s.checkpoint_index = io::read<std::uint64_t>(in, "checkpoint index");
          for (auto *list : {&s.particle_snapshots, &s.wall_snapshots})
            {
              const auto n = io::read<std::uint64_t>(in, "snapshots");
              if (n > (1u << 30))
                throw refuse("implausible snapshot count");
              for (std::uint64_t k = 0; k < n; ++k)
                {
                  const double t = io::read<double>(in, "snapshot time");
                  list->emplace_back(t, io::read_string(in, "snapshot file"));
                }
            }
          s.diagnostics_csv = io::read_string(in, "diagnostics");
          const auto n_probes = io::read<std::uint64_t>(in, "probes");
          if (n_probes > (1u << 20))
            throw refuse("implausible probe count");
          for (std::uint64_t k = 0; k < n_probes; ++k)
            s.probe_csv.push_back(io::read_string(in, "probe"));
        }
      catch (const io::FormatError &e)
        {
          throw refuse(e.what());
        }
      return s;
    }

    // ------------------------------------------------------------ diagnostics

    struct Loads
    {
      std::size_t wall_contacts = 0;
      double max_overlap_ratio = 0.0;
    };

    /// Wall contact count and the largest overlap / radius over pairs and walls: the pairs the
    /// stepper reports (on a decomposition, this rank's share) and the wall contacts of the
    /// first `n` particles of the store (this rank's own).
    Loads contact_survey(const dem::System &s, const dem::Stepper *stepper, const std::size_t n)
    {
      Loads l;
      const dem::ParticleStore &p = s.particles;
      if (stepper)
        {
          std::map<dem::ParticleId, double> radius_of;
          const auto pairs = stepper->pair_contacts();
          if (!pairs.empty())
            for (std::size_t i = 0; i < p.n_particles(); ++i)
              radius_of[p.id[i]] = p.radius[i];
          for (const dem::PairContactRecord &c : pairs)
            l.max_overlap_ratio = std::max(
                l.max_overlap_ratio, c.overlap / std::min(radius_of[c.id_i], radius_of[c.id_j]));
        }
      dem::WallContact c;
      std::vector<dem::MeshContact> mesh;
      for (std::size_t i = 0; i < n; ++i)
        {
          const Vec3 &x = p.position[i];
          const double r = p.radius[i];
          auto count = [&](const double overlap) {
            ++l.wall_contacts;
            l.max_overlap_ratio = std::max(l.max_overlap_ratio, overlap / r);
          };
          for (const auto &w : s.walls.planes)
            if (w.contact(x, r, c) && c.overlap > 0)
              count(c.overlap);
          for (const auto &w : s.walls.cylinders)
            if (w.contact(x, r, c) && c.overlap > 0)
              count(c.overlap);
          for (const auto &w : s.walls.meshes)
            {
              mesh.clear();
              w.contacts(x, r, mesh);
              for (const auto &m : mesh)
                if (m.overlap > 0 && m.weight > 0)
                  count(m.overlap);
            }
        }
      return l;
    }

    std::string diagnostics_header(const dem::System &s)
    {
      std::string h = "time,step,n_particles,kinetic_translational,kinetic_rotational,potential,"
                      "contact_elastic,dissipated_normal_damping,dissipated_tangential_damping,"
                      "dissipated_friction,dissipated_rolling_friction,dissipated_capillary,wall_work,"
                      "inserted_energy,removed_energy,"
                      "energy_balance,n_pair_contacts,n_wall_contacts,max_overlap_over_radius";
      for (unsigned w = 0; w < s.walls.n_walls(); ++w)
        {
          const std::string n = column_name(s.walls.common(w).name);
          for (const char *q : {"fx", "fy", "fz", "tx", "ty", "tz"})
            h += "," + n + "_" + q;
        }
      return h + "\n";
    }

    // ------------------------------------------------------------ the run

    class Runner
    {
    public:
      Runner(const Scene &scene, const std::filesystem::path &scene_file, const SourceMap *source,
             const RunOptions &options, std::ostream &log)
          : scene_(scene), scene_file_(scene_file), options_(options), log_(log),
            source_(source), structures_(make_structures(scene, scene_file, source)),
            built_(build_scene(scene, scene_file, source, surfaces(structures_))),
            s_(built_.system)
      {
        dt_ = built_.options.time_step;
        built_.options.energy = dem::EnergyTracking::on;
        // an automatic thread count takes one thread per rank on several ranks, as the
        // structure's kernel does, where each would otherwise start a team of all the cores
        // (2 ranks x 2 threads on 2 cores)
        if (built_.options.n_threads == 0 && fem_plugin::world::size() > 1)
          built_.options.n_threads = 1;
        for (std::size_t k = 0; k < structures_.size(); ++k)
          if (structures_[k].spec->model == StructureSpec::Model::deformable)
            deformable_.push_back(k);
        // on several ranks the DEM is decomposed in space (a coupled scene's solids are
        // distributed by their own partition; the scheme sums the surface loads over the ranks)
        if (fem_plugin::world::size() > 1)
          {
            refuse_what_is_not_decomposed(scene, scene_file, source);
            domain_ = std::make_unique<parallel::RcbDomain>(MPI_COMM_WORLD);
            built_.options.decomposition = domain_.get();
          }
        n_total_ = s_.particles.n_particles();
        if (!deformable_.empty())
          {
            // the run's step is the structure step, the smallest the structures ask for (see
            // coupling::StaggeredScheme); a restart makes the scheme once the particles of the
            // checkpoint are back (see restart())
            dt_ = std::numeric_limits<double>::infinity();
            for (const std::size_t k : deformable_)
              dt_ = std::min(dt_, structures_[k].options.structure_step);
            if (options.restart.empty())
              couple();
          }
        end_step_ = step_of(scene.time.end_time, dt_);
        directory_ = options.output_directory.empty()
                         ? std::filesystem::path(scene.output.directory)
                         : options.output_directory;
        checkpoint_path_ = directory_ / "checkpoint.bin";
        state_.probe_csv.resize(scene.probes.size());
        for (const std::string &w : built_.warnings)
          log_ << "demfem: warning: " << w << "\n";
        for (const BuiltStructure &b : structures_)
          for (const std::string &w : mass_scaling_warnings(b, built_.critical.limit))
            log_ << "demfem: warning: " << w << "\n";
      }

      RunResult run()
      {
        if (!options_.restart.empty())
          restart();
        else
          {
            stepper_or_null();
            state_.diagnostics_csv = diagnostics_header(s_);
            if (scheme_)
              state_.diagnostics_csv.insert(state_.diagnostics_csv.size() - 1,
                                            structure_header());
            for (std::size_t k = 0; k < scene_.probes.size(); ++k)
              state_.probe_csv[k] = probe_header(scene_.probes[k]);
          }
        // rank 0 makes the folder before any rank writes its piece of a structure's output
        std::error_code ec;
        if (writes_files_)
          std::filesystem::create_directories(directory_, ec);
        if (fem_plugin::world::any(bool(ec)))
          throw std::runtime_error("cannot create the output directory '" + directory_.string() +
                                   "'" + (ec ? ": " + ec.message() : std::string()));
        if (options_.progress != ProgressMode::never)
          log_ << "demfem: " << n_particles_total() << " particles"
               << (domain_ ? " decomposed over " + std::to_string(domain_->size()) + " ranks"
                           : std::string())
               << ", dt = " << short_number(dt_) << " s (critical "
               << short_number(built_.critical.limit) << " s), " << end_step_
               << " steps to t = " << short_number(scene_.time.end_time) << " s; output in "
               << directory_.string() << "\n";

        const SignalGuard guard;
        const auto started = std::chrono::steady_clock::now();
        auto last_progress = started;
        const std::uint64_t first_step = state_.step;
        std::uint64_t particle_steps = 0;
        const bool progress = options_.progress == ProgressMode::always ||
                              (options_.progress == ProgressMode::automatic && isatty(2));
        std::uint64_t chunk = 64;

        RunResult result;
        try
          {
            while (true)
              {
                insert_due_batches();
                apply_due_outlets();
                write_due_outputs();
                if (state_.step >= end_step_)
                  break;
                // on several MPI ranks every rank stops at the same step, and they step in the
                // same chunks (rank 0's, whose wall clock sets them)
                const bool asked_to_stop = fem_plugin::world::any(
                    received_signal != 0 ||
                    (options_.interrupt_after_steps > 0 &&
                     state_.step - first_step >= options_.interrupt_after_steps));
                chunk = fem_plugin::world::from_rank_0(chunk);
                if (asked_to_stop)
                  return interrupted();

                std::uint64_t target = std::min(next_event_step(), state_.step + chunk);
                if (options_.interrupt_after_steps > 0)
                  target = std::min(target, first_step + options_.interrupt_after_steps);
                const auto t0 = std::chrono::steady_clock::now();
                advance_to(target);
                particle_steps += (target - state_.step) * n_particles_total();
                state_.step = target;
                if (const std::string drift = watch_energy(); !drift.empty())
                  {
                    if (progress)
                      log_ << "\n";
                    write_csvs();
                    result.status = RunResult::Status::blew_up;
                    result.message = "energy drift: " + drift + "\n" + last_good();
                    result.time = s_.time;
                    result.steps = state_.step;
                    result.n_particles = n_particles_total();
                    return result;
                  }
                const auto now = std::chrono::steady_clock::now();
                // chunks of about 0.1 s of wall time between checks for signals and progress
                const double seconds = std::chrono::duration<double>(now - t0).count();
                chunk = seconds < 0.05  ? std::min<std::uint64_t>(chunk * 2, 1u << 20)
                        : seconds > 0.2 ? std::max<std::uint64_t>(chunk / 2, 1)
                                        : chunk;
                if (progress && now - last_progress > std::chrono::seconds(1))
                  {
                    last_progress = now;
                    print_progress(started, now, first_step, particle_steps);
                  }
              }
          }
        catch (const dem::BlowUp &e)
          {
            if (progress)
              log_ << "\n";
            write_csvs();
            result.status = RunResult::Status::blew_up;
            result.message = std::string("blow-up: ") + blow_up_message(e) + "\n" + last_good();
            result.time = s_.time;
            result.steps = state_.step;
            result.n_particles = n_particles_total();
            return result;
          }
        if (progress)
          {
            print_progress(started, std::chrono::steady_clock::now(), first_step, particle_steps);
            log_ << "\n";
          }
        write_checkpoint();
        write_csvs();
        result.time = s_.time;
        result.steps = state_.step;
        result.n_particles = n_particles_total();
        for (std::size_t k = 0; k < built_.pours.size(); ++k)
          {
            const Pour &p = built_.pours[k].pour;
            const InsertionSpec *spec = nullptr;
            for (std::size_t i = 0, n = 0; i < scene_.insertions.size(); ++i)
              if (scene_.insertions[i].kind == InsertionSpec::Kind::pour && n++ == k)
                spec = &scene_.insertions[i];
            const bool by_mass = spec->rate_kind == InsertionSpec::RateKind::mass;
            if (!std::isfinite(p.next_time()) && p.backlog_particles() >= 1.0)
              log_ << "demfem: warning: the inlet of '"
                   << (spec->name.empty() ? "pour " + std::to_string(k + 1) : spec->name)
                   << "' could not take its rate: " << short_number(p.backlog())
                   << (by_mass ? " kg were" : " particles were") << " not inserted ("
                   << p.n_inserted() << " were); enlarge the inlet or lower the rate\n";
          }
        if (options_.progress != ProgressMode::never)
          log_ << "demfem: finished at t = " << short_number(s_.time) << " s after " << state_.step
               << " steps; " << result.n_particles << " particles\n";
        return result;
      }

    private:
      const Scene &scene_;
      const std::filesystem::path scene_file_;
      const RunOptions &options_;
      std::ostream &log_;
      const SourceMap *source_;
      std::vector<BuiltStructure> structures_; ///< the scene's Structure sections, in order
      BuiltScene built_;
      dem::System &s_;
      std::unique_ptr<dem::Stepper> stepper_; ///< scenes without a deformable structure
      /// The deformable structures' one scheme; scheme structure j is structures_[deformable_[j]].
      std::unique_ptr<coupling::StaggeredScheme> scheme_;
      std::vector<std::size_t> deformable_;
      /// Rank 0 writes the files; on several MPI ranks each rank writes its piece of the
      /// particle snapshots (its own particles) and of each structure's VTU (its part of the
      /// solid).
      const bool writes_files_ = fem_plugin::world::rank() == 0;
      /// The decomposition of the DEM on several ranks (null on one); made before the stepper,
      /// which it must outlive.
      std::unique_ptr<parallel::RcbDomain> domain_;
      dem::Index n_total_ = 0; ///< particles of the run over all ranks (kept on a decomposition)

      // ---------------------------------------------------------- the decomposition

      /// What a decomposed run does not do yet, refused before it starts, naming the entry.
      static void refuse_what_is_not_decomposed(const Scene &scene,
                                                const std::filesystem::path &file,
                                                const SourceMap *source)
      {
        const std::string ranks = std::to_string(fem_plugin::world::size());
        auto refuse = [&](const std::string &entry, const std::string &value,
                          const std::string &what) {
          throw InputError(file.string(), source ? source->line_of(entry) : 0, entry, value,
                           what + " is not available yet on a decomposition over " + ranks +
                               " MPI ranks",
                           "run this scene on one process (without mpirun), or without it");
        };
        for (std::size_t i = 0; i < scene.planes.size(); ++i)
          {
            const std::string wall = "Plane wall " + std::to_string(i + 1) + "/Servo/";
            if (scene.planes[i].servo.mass > 0)
              refuse(wall + "Mass", short_number(scene.planes[i].servo.mass),
                     "a pressure-controlled (servo) wall");
            if (scene.planes[i].servo.release_time > 0)
              refuse(wall + "Release time", short_number(scene.planes[i].servo.release_time),
                     "a wall held still until a release time");
          }
        if (scene.contact.control.cap != 0)
          refuse("Contact/CAP", std::to_string(scene.contact.control.cap),
                 "liquid bridges (CAP = 1)");
      }

      /// Every particle of the run (all ranks).
      dem::Index n_particles_total() const
      {
        return domain_ ? n_total_ : s_.particles.n_particles();
      }

      /// The particles this rank accounts for, slots [0, n): its own on a decomposition (before
      /// the first step every rank holds them all: rank 0 then), all of them otherwise.
      dem::Index n_mine() const
      {
        if (!domain_)
          return s_.particles.n_particles();
        if (domain_->counts().redistributions == 0)
          return domain_->rank() == 0 ? s_.particles.n_particles() : 0;
        return stepper()->n_owned_particles();
      }

      /// Each entry summed over the ranks of a decomposition, in rank order (the same bits on
      /// every rank); nothing on one rank.
      void sum_over_ranks(std::span<double> values) const
      {
        if (domain_)
          domain_->sum_over_ranks(values);
      }
      double max_over_ranks(double value) const
      {
        if (domain_)
          domain_->max_over_ranks(std::span<double>(&value, 1));
        return value;
      }

      /// Every rank's `text`, concatenated in rank order on rank 0 (empty elsewhere).
      std::string gather_text(const std::string &text) const
      {
        if (!domain_)
          return text;
        const int size = domain_->size(), me = domain_->rank();
        const int count = static_cast<int>(text.size());
        std::vector<int> counts(size), offsets(size);
        MPI_Gather(&count, 1, MPI_INT, counts.data(), 1, MPI_INT, 0, MPI_COMM_WORLD);
        std::string all;
        if (me == 0)
          {
            int total = 0;
            for (int q = 0; q < size; ++q)
              {
                offsets[q] = total;
                total += counts[q];
              }
            all.resize(std::size_t(total));
          }
        MPI_Gatherv(text.data(), count, MPI_CHAR, all.data(), counts.data(), offsets.data(),
                    MPI_CHAR, 0, MPI_COMM_WORLD);
        return all;
      }

      /// The message of a blow-up: on a decomposition every rank threw one, and the report with
      /// the particle is on the rank it names (BlowUpReport::process), which sends it to all.
      std::string blow_up_message(const dem::BlowUp &e) const
      {
        if (!domain_)
          return e.what();
        const int root = e.report().process;
        std::string message = e.report().elsewhere ? std::string() : std::string(e.what());
        int length = static_cast<int>(message.size());
        MPI_Bcast(&length, 1, MPI_INT, root, MPI_COMM_WORLD);
        message.resize(std::size_t(length));
        MPI_Bcast(message.data(), length, MPI_CHAR, root, MPI_COMM_WORLD);
        return message + " (found on MPI rank " + std::to_string(root) + ")";
      }

      static std::vector<BuiltStructure> make_structures(const Scene &scene,
                                                         const std::filesystem::path &file,
                                                         const SourceMap *source)
      {
        std::vector<BuiltStructure> built;
        for (std::size_t k = 0; k < scene.structures.size(); ++k)
          built.push_back(build_structure(scene.structures[k],
                                          "Structure " + std::to_string(k + 1), scene, file,
                                          source));
        return built;
      }

      static std::vector<dem::MeshWall> surfaces(const std::vector<BuiltStructure> &structures)
      {
        std::vector<dem::MeshWall> walls;
        for (const BuiltStructure &b : structures)
          walls.push_back(b.surface);
        return walls;
      }

      /// The index in s_.walls.meshes of structure k's surface: build_scene put the surfaces
      /// last, in the structures' order.
      std::size_t surface_wall(const std::size_t k) const
      {
        return s_.walls.meshes.size() - structures_.size() + k;
      }

      /// The stepper of the run: the scheme's when coupled (null until the first particle).
      dem::Stepper *stepper() const
      {
        if (scheme_)
          return scheme_->has_stepper() ? &scheme_->stepper() : nullptr;
        return stepper_.get();
      }

      /// Makes the staggered scheme of a deformable structure: the run's step becomes the
      /// structure step Δt_s, each with m DEM sub-steps of at most the scene's DEM step.
      void couple()
      {
        // the coupled stable step must cover every size the run will hold
        dem::System sizes = s_;
        for (const BuiltScene::PourRadius &r : built_.pour_radii)
          sizes.add_particle(Vec3(1e9 + 10.0 * double(sizes.particles.n_particles()), 1e9, 1e9),
                             r.radius, r.material, Vec3::Zero(), r.convention);
        std::vector<coupling::StructurePlugin *> plugins;
        std::vector<coupling::StaggeredOptions> options;
        for (const std::size_t k : deformable_)
          {
            coupling::StaggeredOptions o = structures_[k].options;
            o.existing_wall = static_cast<long>(surface_wall(k));
            o.size_probe = &sizes;
            o.over_limit = coupling::OverLimit::refuse;
            // a restart restores the first forces (restart())
            o.evaluate_first_forces = options_.restart.empty();
            plugins.push_back(structures_[k].solid.get());
            options.push_back(o);
          }
        try
          {
            scheme_ = std::make_unique<coupling::StaggeredScheme>(s_, plugins, built_.options,
                                                                  options);
          }
        catch (const dem::InvalidParameter &e)
          {
            // the structure to blame: the first whose coupled stable step the common step
            // exceeds, else the one that asked for the common step
            std::size_t blamed = deformable_.front();
            for (const std::size_t k : deformable_)
              if (structures_[k].options.structure_step == dt_)
                {
                  blamed = k;
                  break;
                }
            for (const std::size_t k : deformable_)
              if (coupling::coupled_stable_step(sizes, *structures_[k].solid,
                                                structures_[k].options.surface,
                                                structures_[k].options.surface_material)
                      .limit < dt_)
                {
                  blamed = k;
                  break;
                }
            const BuiltStructure &b = structures_[blamed];
            const std::string entry = b.spec->time_step > 0 ? "Time step" : "Time step fraction";
            const std::string path = b.section + "/" + entry;
            throw InputError(scene_file_.string(), source_ ? source_->line_of(path) : 0, path,
                             short_number(b.spec->time_step > 0 ? b.spec->time_step
                                                                : b.spec->time_step_fraction),
                             e.what(), "a structure step below the coupled stable step");
          }
        for (std::size_t j = 0; j < deformable_.size(); ++j)
          scheme_->surface(j).surface_velocity = structures_[deformable_[j]].surface.surface_velocity;
      }
      RunState state_;
      double dt_ = 0.0;
      std::uint64_t end_step_ = 0;
      std::filesystem::path directory_, checkpoint_path_;
      double last_checkpoint_time_ = -1.0;

      // ---------------------------------------------------------- the energy watchdog
      bool watch_started_ = false, watch_fired_ = false;
      double watch_reference_ = 0.0;  ///< the balance when the watch began [J]
      double watch_peak_energy_ = 0.0; ///< largest KE + E_c seen since [J]
      double watch_dissipated0_ = 0.0, watch_work0_ = 0.0;

      /**
       * Checks the energy balance (as in diagnostics.csv) against its value when the run (or the
       * restart) began. When it has drifted by more than `Energy drift tolerance` of the energy
       * put in — the largest kinetic + elastic energy seen, plus what has been dissipated and
       * the magnitude of the wall work since — it warns once with the time, the drift and the
       * likely cause. Returns the message when `Stop on energy drift = true` ends the run, else
       * empty. A non-finite balance is left to the blow-up detection.
       */
      std::string watch_energy()
      {
        if (watch_fired_ || !stepper())
          return {};
        const auto [kt, kr, pe] = particle_energies();
        const double kinetic = kt + kr, potential = pe;
        const double elastic = stepper()->contact_elastic_energy();
        const dem::EnergyTally t = tally();
        const double balance = kinetic + potential + elastic + t.dissipated() - t.work() -
                               state_.inserted_energy + state_.removed_energy;
        if (!std::isfinite(balance))
          return {};
        if (!watch_started_)
          {
            watch_started_ = true;
            watch_reference_ = balance;
            watch_dissipated0_ = t.dissipated();
            watch_work0_ = t.work();
          }
        watch_peak_energy_ = std::max(watch_peak_energy_, kinetic + elastic);
        const double put_in = watch_peak_energy_ + (t.dissipated() - watch_dissipated0_) +
                              std::abs(t.work() - watch_work0_);
        const double drift = balance - watch_reference_;
        if (!(put_in > 0.0) || std::abs(drift) <= scene_.time.energy_drift_tolerance * put_in)
          return {};
        watch_fired_ = true;
        std::ostringstream m;
        m << "at t = " << short_number(s_.time) << " s the energy balance has drifted by "
          << short_number(drift) << " J, " << short_number(100.0 * drift / put_in)
          << " % of the " << short_number(put_in) << " J put in (tolerance "
          << short_number(100.0 * scene_.time.energy_drift_tolerance) << " %, Energy drift "
          << "tolerance); likely cause: ";
        const double f = dt_ / built_.critical.limit;
        const dem::FractionAccuracy &a = built_.accuracy;
        bool hertz_friction = s_.contact.normal == dem::NormalModel::hertz &&
                              s_.contact.particle.fric > 0.0;
        for (unsigned w = 0; w < s_.walls.n_walls(); ++w)
          hertz_friction = hertz_friction || (s_.contact.normal == dem::NormalModel::hertz &&
                                              s_.walls.common(w).coupling.fric > 0.0);
        if (a.creates_energy || a.restitution_error > dem::accurate_restitution_error)
          m << "the time step, " << short_number(f) << " x the critical step, where the "
            << "measured error map gives rebounds up to " << short_number(100.0 * a.restitution_error)
            << " % off (README, Time step): lower Critical fraction to "
            << short_number(a.largest_accurate_fraction) << " or below";
        else if (hertz_friction)
          m << "the Hertz-Mindlin friction energy, which the tally books only approximately "
               "(dem/system/energy.h, Limits), so the books may be off rather than the motion; "
               "if it also drifts at half the Critical fraction, the motion is off too";
        else
          m << "the time step (" << short_number(f) << " x the critical step) against a stiffer "
            << "mode than the critical step's single contact (a light particle pressed by several "
            << "heavy ones), or energy put in that the balance does not know of: rerun with half "
            << "the Critical fraction and see whether the drift halves";
        if (scene_.time.stop_on_energy_drift)
          return m.str() + " (Stop on energy drift = true)";
        log_ << "demfem: warning: energy drift: " << m.str() << "\n";
        return {};
      }

      /// Makes the stepper if there are particles to step (a pour may start from none).
      void stepper_or_null()
      {
        if (scheme_)
          return; // the scheme makes its stepper with its first particles
        if (stepper_)
          state_.carried = add(state_.carried, stepper_->energy_tally());
        stepper_.reset();
        if (s_.particles.n_particles() > 0)
          try
            {
              stepper_ = dem::make_stepper(s_, built_.options);
            }
          catch (const dem::InvalidParameter &e)
            {
              throw InputError(scene_file_.string(), 0, e.parameter(), "", e.what());
            }
      }

      static dem::EnergyTally add(dem::EnergyTally a, const dem::EnergyTally &b)
      {
        a.normal_damping += b.normal_damping;
        a.tangential_damping += b.tangential_damping;
        a.friction += b.friction;
        a.rolling_friction += b.rolling_friction;
        a.capillary += b.capillary;
        a.wall_work += b.wall_work;
        a.mesh_wall_work += b.mesh_wall_work;
        a.tangential_stiffness_work += b.tangential_stiffness_work;
        return a;
      }

      dem::EnergyTally tally() const
      {
        return stepper() ? add(state_.carried, stepper()->energy_tally()) : state_.carried;
      }

      std::uint64_t next_event_step() const
      {
        std::uint64_t next = end_step_;
        for (const ScheduledPour &p : built_.pours)
          if (std::isfinite(p.pour.next_time()))
            next = std::min(next, step_of(p.pour.next_time(), dt_));
        auto interval = [&](const double T, const std::uint64_t j) {
          if (T > 0)
            next = std::min(next, step_of(double(j) * T, dt_));
        };
        interval(scene_.output.vtu_interval, state_.vtu_index);
        interval(scene_.output.diagnostics_interval, state_.diagnostics_index);
        interval(scene_.output.checkpoint_interval, state_.checkpoint_index + 1);
        for (const ProbeSpec &p : scene_.probes)
          next = std::min(next, (state_.step / p.every_n_steps + 1) * p.every_n_steps);
        for (const OutletSpec &o : scene_.outlets)
          next = std::min(next, (state_.step / o.every_n_steps + 1) * o.every_n_steps);
        return std::max(next, state_.step + 1);
      }

      /// Steps to `target`; without particles (a pour yet to start) time and walls just move on.
      void advance_to(const std::uint64_t target)
      {
        const std::uint64_t n = target - state_.step;
        if (scheme_)
          scheme_->advance(n);
        else if (stepper_)
          stepper_->step(n);
        else
          {
            const double elapsed = double(n) * dt_;
            for (auto &w : s_.walls.planes)
              w.advance(elapsed);
            for (auto &w : s_.walls.cylinders)
              w.advance(elapsed);
            for (auto &w : s_.walls.meshes)
              w.advance(elapsed);
            s_.time = double(target) * dt_;
          }
      }

      void insert_due_batches()
      {
        for (ScheduledPour &p : built_.pours)
          while (std::isfinite(p.pour.next_time()) &&
                 step_of(p.pour.next_time(), dt_) <= state_.step)
            {
              const auto [centres, radii] = positions_and_radii();
              const auto batch = p.pour.batch(centres, radii, built_.random);
              std::vector<dem::NewParticle> fresh;
              for (const ParticleRecord &r : batch)
                {
                  dem::NewParticle q;
                  q.position = Vec3(r.position.x, r.position.y, r.position.z);
                  q.velocity = Vec3(r.velocity.x, r.velocity.y, r.velocity.z);
                  q.radius = r.radius;
                  q.material = p.material;
                  q.convention = p.convention;
                  fresh.push_back(q);
                }
              // a running stepper takes the batch and keeps the contact history of the others;
              // before the first particle there is no stepper yet
              std::vector<dem::ParticleId> ids;
              if (stepper() || scheme_)
                try
                  {
                    ids = scheme_ ? scheme_->insert(fresh) : stepper_->insert(fresh);
                  }
                catch (const dem::InvalidParameter &e)
                  {
                    throw InputError(scene_file_.string(), 0, e.parameter(), "", e.what());
                  }
              else
                for (const dem::NewParticle &q : fresh)
                  ids.push_back(s_.particles.id[s_.add_particle(q.position, q.radius, q.material,
                                                                q.velocity, q.convention)]);
              n_total_ += static_cast<dem::Index>(ids.size());
              std::unordered_map<dem::ParticleId, std::size_t> batch_index;
              for (std::size_t k = 0; k < ids.size(); ++k)
                batch_index[ids[k]] = k;
              // each particle's mass from the rank that owns it (exact: the others add 0)
              std::vector<double> mass(ids.size(), 0.0);
              for (dem::Index i = 0; i < n_mine(); ++i)
                if (const auto it = batch_index.find(s_.particles.id[i]); it != batch_index.end())
                  mass[it->second] = s_.particles.mass[i];
              sum_over_ranks(mass);
              for (std::size_t k = 0; k < fresh.size(); ++k)
                {
                  const dem::NewParticle &q = fresh[k];
                  const double m = mass[k];
                  state_.inserted_energy +=
                    0.5 * m * q.velocity.squaredNorm() - m * s_.gravity.dot(q.position);
                  AddedParticle a;
                  a.id = ids[k];
                  a.radius = q.radius;
                  a.material = q.material;
                  a.convention = q.convention == dem::MassConvention::volume ? 1 : 0;
                  state_.added.push_back(a);
                }
            }
        if (!stepper() && s_.particles.n_particles() > 0)
          stepper_or_null();
      }

      /// The centres and radii of every particle of the run, for a pour's overlap check: on a
      /// decomposition every rank's own, gathered on every rank in id order (the same batch
      /// everywhere: the pour draws from the same random state).
      std::pair<std::vector<Vector3>, std::vector<double>> positions_and_radii() const
      {
        std::vector<Vector3> x;
        std::vector<double> r;
        const dem::ParticleStore &p = s_.particles;
        if (!domain_)
          {
            x.reserve(p.n_particles());
            for (const Vec3 &c : p.position)
              x.push_back({c.x(), c.y(), c.z()});
            return {x, p.radius};
          }
        // (id, x, y, z, r) per particle, as doubles (ids below 2^53)
        std::vector<double> mine;
        for (dem::Index i = 0; i < n_mine(); ++i)
          mine.insert(mine.end(), {double(p.id[i]), p.position[i].x(), p.position[i].y(),
                                   p.position[i].z(), p.radius[i]});
        const int count = static_cast<int>(mine.size());
        std::vector<int> counts(domain_->size()), offsets(domain_->size());
        MPI_Allgather(&count, 1, MPI_INT, counts.data(), 1, MPI_INT, MPI_COMM_WORLD);
        int total = 0;
        for (int q = 0; q < domain_->size(); ++q)
          {
            offsets[q] = total;
            total += counts[q];
          }
        std::vector<double> all(static_cast<std::size_t>(total));
        MPI_Allgatherv(mine.data(), count, MPI_DOUBLE, all.data(), counts.data(), offsets.data(),
                       MPI_DOUBLE, MPI_COMM_WORLD);
        std::vector<std::size_t> order(all.size() / 5);
        std::iota(order.begin(), order.end(), std::size_t(0));
        std::sort(order.begin(), order.end(),
                  [&](const std::size_t a, const std::size_t b) { return all[5 * a] < all[5 * b]; });
        for (const std::size_t k : order)
          {
            x.push_back({all[5 * k + 1], all[5 * k + 2], all[5 * k + 3]});
            r.push_back(all[5 * k + 4]);
          }
        return {x, r};
      }

      void write_due_outputs()
      {
        const bool at_end = state_.step >= end_step_;
        auto due = [&](const double T, const std::uint64_t j) {
          return T > 0 && step_of(double(j) * T, dt_) <= state_.step;
        };
        bool csv_changed = false;
        // snapshot at every interval, and a last one at the end unless one was just written
        const bool vtu_due = due(scene_.output.vtu_interval, state_.vtu_index);
        const bool vtu_final = at_end && (state_.particle_snapshots.empty() ||
                                          state_.particle_snapshots.back().first != s_.time);
        if (vtu_due || vtu_final)
          {
            write_snapshot();
            while (due(scene_.output.vtu_interval, state_.vtu_index))
              ++state_.vtu_index;
          }
        const bool diagnostics_due =
            due(scene_.output.diagnostics_interval, state_.diagnostics_index);
        if (diagnostics_due || (at_end && scene_.output.diagnostics_interval > 0 &&
                                last_diagnostics_step_ != state_.step))
          {
            append_diagnostics();
            while (due(scene_.output.diagnostics_interval, state_.diagnostics_index))
              ++state_.diagnostics_index;
            csv_changed = true;
          }
        for (std::size_t k = 0; k < scene_.probes.size(); ++k)
          if ((state_.step % scene_.probes[k].every_n_steps == 0 || at_end) &&
              last_probe_step_ != state_.step)
            append_probe(k);
        last_probe_step_ = state_.step;
        if (due(scene_.output.checkpoint_interval, state_.checkpoint_index + 1) && !at_end)
          {
            while (due(scene_.output.checkpoint_interval, state_.checkpoint_index + 1))
              ++state_.checkpoint_index;
            write_checkpoint();
            csv_changed = true;
          }
        if (csv_changed || vtu_due)
          write_csvs();
      }
      std::uint64_t last_diagnostics_step_ = std::numeric_limits<std::uint64_t>::max();
      std::uint64_t last_probe_step_ = std::numeric_limits<std::uint64_t>::max();

      void write_snapshot()
      {
        char name[64];
        const std::size_t k = state_.particle_snapshots.size();
        if (domain_)
          write_particle_pieces(k);
        else
          {
            std::snprintf(name, sizeof name, "particles_%06zu.vtu", k);
            state_.particle_snapshots.emplace_back(s_.time, name);
            if (writes_files_)
              write_file_atomically(directory_ / name,
                                    [this](std::ostream &out) { write_particles_vtu(out, s_); });
          }
        if (writes_files_)
          write_file_atomically(directory_ / "particles.pvd", pvd(state_.particle_snapshots));

        // the walls are drawn over the particles' bounding box (all ranks')
        std::array<double, 6> box; // max of x and of −x
        box.fill(-std::numeric_limits<double>::infinity());
        for (dem::Index i = 0; i < n_mine(); ++i)
          for (int d = 0; d < 3; ++d)
            {
              box[d] = std::max(box[d], s_.particles.position[i][d]);
              box[3 + d] = std::max(box[3 + d], -s_.particles.position[i][d]);
            }
        if (domain_)
          domain_->max_over_ranks(box);
        Vec3 lo = Vec3::Constant(-0.5), hi = Vec3::Constant(0.5);
        if (n_particles_total() > 0)
          {
            lo = -Vec3(box[3], box[4], box[5]);
            hi = Vec3(box[0], box[1], box[2]);
            const Vec3 margin = Vec3::Constant(0.25 * (hi - lo).maxCoeff() + 1e-3);
            lo -= margin;
            hi += margin;
          }
        for (const std::size_t j : deformable_)
          structures_[j].solid->write_output(directory_, structures_[j].spec->name,
                                             static_cast<unsigned int>(k));
        std::snprintf(name, sizeof name, "walls_%06zu.vtu", k);
        state_.wall_snapshots.emplace_back(s_.time, name);
        if (writes_files_)
          {
            write_file_atomically(directory_ / name, walls_vtu(s_, lo, hi));
            write_file_atomically(directory_ / "walls.pvd", pvd(state_.wall_snapshots));
          }
      }

      /// Snapshot k of a decomposed run: each rank writes its own particles as a piece,
      /// particles_<k>_<rank>.vtu, and rank 0 the .pvtu that collects them, once every piece is
      /// complete (a rank that failed to write stops every rank: the failure is collective).
      void write_particle_pieces(const std::size_t k)
      {
        char name[64];
        std::vector<std::string> pieces;
        for (int r = 0; r < domain_->size(); ++r)
          {
            std::snprintf(name, sizeof name, "particles_%06zu_%04d.vtu", k, r);
            pieces.push_back(name);
          }
        std::string failure;
        try
          {
            write_file_atomically(directory_ / pieces[std::size_t(domain_->rank())],
                                  [this](std::ostream &out) { write_particles_vtu(out, s_, n_mine()); });
          }
        catch (const std::runtime_error &e)
          {
            failure = e.what();
          }
        const std::string failures = gather_text(failure.empty() ? failure : failure + "\n");
        if (fem_plugin::world::any(!failure.empty()))
          throw std::runtime_error(writes_files_ ? failures : "a piece of the snapshot failed");
        std::snprintf(name, sizeof name, "particles_%06zu.pvtu", k);
        state_.particle_snapshots.emplace_back(s_.time, name);
        if (writes_files_)
          write_file_atomically(directory_ / name, particles_pvtu(pieces));
      }

      /// Translational and rotational kinetic and potential energy of the movable particles
      /// (summed over the ranks of a decomposition).
      std::array<double, 3> particle_energies() const
      {
        const dem::ParticleStore &p = s_.particles;
        std::array<double, 3> e = {0.0, 0.0, 0.0};
        for (dem::Index i = 0; i < n_mine(); ++i)
          {
            if (p.inverse_mass[i] == 0)
              continue;
            e[0] += 0.5 * p.mass[i] * p.velocity[i].squaredNorm();
            e[1] += 0.5 * p.angular_velocity[i].squaredNorm() / p.inverse_inertia[i];
            e[2] -= p.mass[i] * s_.gravity.dot(p.position[i]);
          }
        sum_over_ranks(e);
        return e;
      }

      void append_diagnostics()
      {
        last_diagnostics_step_ = state_.step;
        const auto [kt, kr, pe] = particle_energies();
        const double elastic = stepper() ? stepper()->contact_elastic_energy() : 0.0;
        const dem::EnergyTally t = tally();
        Loads l = contact_survey(s_, stepper(), n_mine());
        if (domain_)
          {
            double count = double(l.wall_contacts);
            sum_over_ranks(std::span<double>(&count, 1));
            l.wall_contacts = static_cast<std::size_t>(count);
            l.max_overlap_ratio = max_over_ranks(l.max_overlap_ratio);
          }
        const double balance = kt + kr + pe + elastic + t.dissipated() - t.work() -
                               state_.inserted_energy + state_.removed_energy;
        std::string row = number(s_.time) + "," + std::to_string(state_.step) + "," +
                          std::to_string(n_particles_total());
        for (const double v :
             {kt, kr, pe, elastic, t.normal_damping, t.tangential_damping, t.friction,
              t.rolling_friction, t.capillary, t.work(), state_.inserted_energy,
              state_.removed_energy, balance})
          row += "," + number(v);
        row += "," + std::to_string(stepper() ? stepper()->n_contacts() : 0) + "," +
               std::to_string(l.wall_contacts) + "," + number(l.max_overlap_ratio);
        for (unsigned w = 0; w < s_.walls.n_walls(); ++w)
          {
            const dem::WallCommon &c = s_.walls.common(w);
            for (const double v :
                 {c.force.x(), c.force.y(), c.force.z(), c.torque.x(), c.torque.y(), c.torque.z()})
              row += "," + number(v);
          }
        if (scheme_)
          row += structure_row(kt + kr + pe + elastic + t.dissipated() - t.work() -
                               state_.inserted_energy + state_.removed_energy);
        state_.diagnostics_csv += row + "\n";
      }

      // ---------------------------------------------------------- structures

      /// Per deformable structure its energies, interface error, load impulse and reactions;
      /// then the interface error of all of them and the coupled balance.
      std::string structure_header() const
      {
        std::string h;
        for (const std::size_t k : deformable_)
          {
            const std::string n = column_name(structures_[k].spec->name);
            for (const char *q : {"kinetic", "strain", "prestress_work", "body_force_work",
                                  "load_work", "damping_dissipated", "support_work", "balance",
                                  "interface_energy_error"})
              h += "," + n + "_" + q;
            for (const char *q : {"x", "y", "z"})
              h += "," + n + "_load_impulse_" + q;
            for (const unsigned int id : structures_[k].support_ids)
              for (const char *q : {"x", "y", "z"})
                h += "," + n + "_reaction_" + std::to_string(id) + "_" + q;
          }
        return h + ",interface_energy_error,coupled_energy_balance";
      }

      /// The columns of structure_header(). The coupled balance is the particles'
      /// (`dem_balance`, which books the faces' work on them) plus each structure's (which
      /// books the particles' loads on it), with both interface works taken out: constant up
      /// to the integration and staggering error.
      std::string structure_row(const double dem_balance) const
      {
        std::string row;
        double coupled = dem_balance, interface_error = 0.0;
        for (std::size_t j = 0; j < deformable_.size(); ++j)
          {
            const BuiltStructure &b = structures_[deformable_[j]];
            const fem_plugin::SolidEnergies e = b.solid->energies();
            const coupling::InterfaceEnergy &i = scheme_->energy(j);
            coupled += i.work_on_particles + e.balance() + e.external_work;
            interface_error += i.error();
            for (const double v : {e.kinetic, e.strain, e.initial_stress_work, e.body_force_work,
                                   e.external_work, e.damping_dissipation, e.prescribed_work,
                                   e.balance(), i.error()})
              row += "," + number(v);
            const Vec3 &J = scheme_->load_impulse(j);
            row += "," + number(J.x()) + "," + number(J.y()) + "," + number(J.z());
            for (const unsigned int id : b.support_ids)
              {
                const Vec3 r = b.solid->reaction(id);
                row += "," + number(r.x()) + "," + number(r.y()) + "," + number(r.z());
              }
          }
        return row + "," + number(interface_error) + "," + number(coupled);
      }

      /// The displacement of structure `name` at X [m]: a deformable one's at its support point
      /// nearest to X; a rigid one's at its surface node nearest to X (its surface as built
      /// against its mesh wall now).
      Vec3 structure_displacement(const std::string &name, const Vector3 &X) const
      {
        const Vec3 x(X.x, X.y, X.z);
        for (std::size_t k = 0; k < structures_.size(); ++k)
          {
            const BuiltStructure &b = structures_[k];
            if (b.spec->name != name)
              continue;
            if (b.spec->model == StructureSpec::Model::deformable)
              return b.solid->displacement_at(x);
            const std::vector<Vec3> &x0 = b.surface.node_position;
            std::size_t nearest = 0;
            for (std::size_t i = 1; i < x0.size(); ++i)
              if ((x0[i] - x).squaredNorm() < (x0[nearest] - x).squaredNorm())
                nearest = i;
            return s_.walls.meshes[surface_wall(k)].node_position[nearest] - x0[nearest];
          }
        throw std::logic_error("probe of an unknown structure '" + name + "'");
      }

      // ---------------------------------------------------------- outlets

      void apply_due_outlets()
      {
        for (const OutletSpec &o : scene_.outlets)
          {
            if (state_.step % o.every_n_steps != 0 || n_particles_total() == 0)
              continue;
            const Vec3 x0(o.point.x, o.point.y, o.point.z);
            const Vec3 n = Vec3(o.normal.x, o.normal.y, o.normal.z).normalized();
            const dem::ParticleStore &p = s_.particles;
            auto gone = [&](const dem::Index i) { return (p.position[i] - x0).dot(n) < 0.0; };
            // the count and energy over the ranks (each its own particles), so that every rank
            // takes the same decision
            std::array<double, 2> energy_count = {0.0, 0.0};
            for (dem::Index i = 0; i < n_mine(); ++i)
              if (gone(i) && p.inverse_mass[i] != 0)
                {
                  energy_count[1] += 1.0;
                  energy_count[0] += 0.5 * p.mass[i] * p.velocity[i].squaredNorm() +
                                     0.5 * p.angular_velocity[i].squaredNorm() / p.inverse_inertia[i] -
                                     p.mass[i] * s_.gravity.dot(p.position[i]);
                }
            sum_over_ranks(energy_count);
            double energy = energy_count[0];
            const std::size_t count = static_cast<std::size_t>(energy_count[1]);
            if (count == 0)
              continue;
            if (dem::Stepper *st = stepper())
              {
                // the contact springs of the removed particles leave with them
                const double elastic_before = st->contact_elastic_energy();
                // (collective on a decomposition: the number removed over all ranks)
                n_total_ -= static_cast<dem::Index>(st->remove_if(gone));
                energy += elastic_before - st->contact_elastic_energy();
              }
            state_.removed_energy += energy;
            state_.n_removed += count;
          }
      }

      // ---------------------------------------------------------- probes

      static std::string probe_header(const ProbeSpec &p)
      {
        switch (p.kind)
          {
            case ProbeSpec::Kind::particles:
              return "time,step,id,x,y,z,vx,vy,vz,wx,wy,wz,fx,fy,fz,tx,ty,tz,radius\n";
            case ProbeSpec::Kind::displacement:
              return "time,step,ux,uy,uz\n";
            case ProbeSpec::Kind::sag:
              return "time,step,mean_sag,max_sag,min_sag\n";
            case ProbeSpec::Kind::mass_flow:
              return "time,step,mass_flow_kg_per_s,n_in_slab\n";
            case ProbeSpec::Kind::region:
              return "time,step,n_particles,mass_kg,momentum_x,momentum_y,momentum_z\n";
            case ProbeSpec::Kind::surface:
              return "time,step,n_particles,mass_kg,force_x,force_y,force_z\n";
            case ProbeSpec::Kind::wall:
              return "time,step,x,y,z,vx,vy,vz,force_x,force_y,force_z\n";
          }
        return "\n";
      }

      void append_probe(const std::size_t k)
      {
        const ProbeSpec &q = scene_.probes[k];
        if (q.kind != ProbeSpec::Kind::particles)
          {
            state_.probe_csv[k] += number(s_.time) + "," + std::to_string(state_.step) +
                                   field_probe_row(q) + "\n";
            return;
          }
        const dem::ParticleStore &p = s_.particles;
        const std::vector<std::uint64_t> &ids = scene_.probes[k].ids;
        // on a decomposition each rank writes the rows of its own particles, tagged with the
        // id's place in the probe's list, and rank 0 puts them in that order
        std::string rows;
        for (std::size_t q = 0; q < ids.size(); ++q)
          for (dem::Index i = 0; i < n_mine(); ++i)
            if (p.id[i] == ids[q])
              {
                std::string row = (domain_ ? std::to_string(q) + " " : std::string()) +
                                  number(s_.time) + "," + std::to_string(state_.step) + "," +
                                  std::to_string(ids[q]);
                for (const Vec3 *v : {&p.position[i], &p.velocity[i], &p.angular_velocity[i],
                                      &p.force[i], &p.torque[i]})
                  row += "," + number(v->x()) + "," + number(v->y()) + "," + number(v->z());
                rows += row + "," + number(p.radius[i]) + "\n";
                break;
              }
        if (!domain_)
          {
            state_.probe_csv[k] += rows;
            return;
          }
        std::vector<std::pair<std::size_t, std::string>> tagged;
        std::istringstream lines(gather_text(rows));
        for (std::string line; std::getline(lines, line);)
          {
            const std::size_t space = line.find(' ');
            tagged.emplace_back(std::stoul(line.substr(0, space)), line.substr(space + 1));
          }
        std::sort(tagged.begin(), tagged.end());
        for (const auto &[q, row] : tagged)
          state_.probe_csv[k] += row + "\n";
      }

      /// The columns of a probe that is not of particles (see ProbeSpec).
      std::string field_probe_row(const ProbeSpec &q) const
      {
        const dem::ParticleStore &p = s_.particles;
        switch (q.kind)
          {
            case ProbeSpec::Kind::displacement:
              {
                const Vec3 u = structure_displacement(q.structure, q.point);
                return "," + number(u.x()) + "," + number(u.y()) + "," + number(u.z());
              }
            case ProbeSpec::Kind::sag:
              {
                // deflection along gravity (or −z without gravity), trapezoidal mean
                const Vec3 g = s_.gravity.norm() > 0 ? Vec3(s_.gravity.normalized())
                                                     : Vec3(-Vec3::UnitZ());
                const Vec3 a(q.point.x, q.point.y, q.point.z),
                    b(q.end_point.x, q.end_point.y, q.end_point.z);
                double mean = 0.0, lo = std::numeric_limits<double>::infinity(), hi = -lo;
                for (unsigned int j = 0; j < q.n_points; ++j)
                  {
                    const Vec3 x = a + (b - a) * (double(j) / double(q.n_points - 1));
                    const double d = structure_displacement(q.structure, {x.x(), x.y(), x.z()}).dot(g);
                    const double w = (j == 0 || j + 1 == q.n_points) ? 0.5 : 1.0;
                    mean += w * d / double(q.n_points - 1);
                    lo = std::min(lo, d);
                    hi = std::max(hi, d);
                  }
                return "," + number(mean) + "," + number(hi) + "," + number(lo);
              }
            case ProbeSpec::Kind::mass_flow:
              {
                // (1/h) Σ m v·n over the centres within h/2 of the plane: the mass flux
                const Vec3 x0(q.point.x, q.point.y, q.point.z);
                const Vec3 n = Vec3(q.normal.x, q.normal.y, q.normal.z).normalized();
                std::array<double, 2> flux_count = {0.0, 0.0};
                for (dem::Index i = 0; i < n_mine(); ++i)
                  if (std::abs((p.position[i] - x0).dot(n)) < 0.5 * q.thickness &&
                      p.inverse_mass[i] != 0)
                    {
                      flux_count[0] += p.mass[i] * p.velocity[i].dot(n);
                      flux_count[1] += 1.0;
                    }
                sum_over_ranks(flux_count);
                return "," + number(flux_count[0] / q.thickness) + "," +
                       std::to_string(static_cast<std::size_t>(flux_count[1]));
              }
            case ProbeSpec::Kind::region:
              {
                std::array<double, 5> sums = {0.0, 0.0, 0.0, 0.0, 0.0}; // n, m, momentum
                for (dem::Index i = 0; i < n_mine(); ++i)
                  {
                    const Vec3 &x = p.position[i];
                    if (x.x() >= q.point.x && x.x() <= q.end_point.x && x.y() >= q.point.y &&
                        x.y() <= q.end_point.y && x.z() >= q.point.z && x.z() <= q.end_point.z)
                      {
                        sums[0] += 1.0;
                        sums[1] += p.mass[i];
                        for (int d = 0; d < 3; ++d)
                          sums[2 + d] += p.mass[i] * p.velocity[i][d];
                      }
                  }
                sum_over_ranks(sums);
                return "," + std::to_string(static_cast<std::size_t>(sums[0])) + "," +
                       number(sums[1]) + "," + number(sums[2]) + "," + number(sums[3]) + "," +
                       number(sums[4]);
              }
            case ProbeSpec::Kind::surface:
              {
                // the particles overlapping the wall (a mesh: any face), and the force of the
                // last step's contacts on it (the wall's reported force, as in diagnostics.csv)
                unsigned wall = 0;
                while (s_.walls.common(wall).name != q.wall)
                  ++wall;
                const dem::WallCommon &c = s_.walls.common(wall);
                std::array<double, 2> count_mass = {0.0, 0.0};
                dem::WallContact contact;
                std::vector<dem::MeshContact> faces;
                const std::size_t n_planes = s_.walls.planes.size(),
                                  n_cylinders = s_.walls.cylinders.size();
                for (dem::Index i = 0; i < n_mine(); ++i)
                  {
                    const Vec3 &x = p.position[i];
                    const double r = p.radius[i];
                    bool touches = false;
                    if (wall < n_planes)
                      touches = s_.walls.planes[wall].contact(x, r, contact) && contact.overlap > 0;
                    else if (wall < n_planes + n_cylinders)
                      touches = s_.walls.cylinders[wall - n_planes].contact(x, r, contact) &&
                                contact.overlap > 0;
                    else
                      {
                        faces.clear();
                        s_.walls.meshes[wall - n_planes - n_cylinders].contacts(x, r, faces);
                        for (const dem::MeshContact &m : faces)
                          touches = touches || (m.overlap > 0 && m.weight > 0);
                      }
                    if (touches)
                      {
                        count_mass[0] += 1.0;
                        count_mass[1] += p.mass[i];
                      }
                  }
                sum_over_ranks(count_mass);
                return "," + std::to_string(static_cast<std::size_t>(count_mass[0])) + "," +
                       number(count_mass[1]) + "," +
                       number(c.force.x()) + "," + number(c.force.y()) + "," +
                       number(c.force.z());
              }
            case ProbeSpec::Kind::wall:
              {
                // a plane wall's origin and velocity and the last step's load on it (the
                // scene builder checked that the name is a plane's)
                unsigned wall = 0;
                while (s_.walls.planes[wall].name != q.wall)
                  ++wall;
                const dem::PlaneWall &w = s_.walls.planes[wall];
                std::string row;
                for (const double v :
                     {w.origin.x(), w.origin.y(), w.origin.z(), w.velocity.x(), w.velocity.y(),
                      w.velocity.z(), w.force.x(), w.force.y(), w.force.z()})
                  row += "," + number(v);
                return row;
              }
            case ProbeSpec::Kind::particles:
              break;
          }
        return {};
      }

      void write_csvs()
      {
        if (!writes_files_)
          return;
        if (scene_.output.diagnostics_interval > 0)
          write_file_atomically(directory_ / "diagnostics.csv", state_.diagnostics_csv);
        for (std::size_t k = 0; k < scene_.probes.size(); ++k)
          write_file_atomically(directory_ / (scene_.probes[k].name + ".csv"), state_.probe_csv[k]);
      }

      void write_checkpoint()
      {
        if (!stepper())
          return; // nothing to restore yet: the pour has not started
        state_.random = built_.random.state();
        state_.pours.clear();
        for (const ScheduledPour &p : built_.pours)
          state_.pours.push_back(p.pour.state());
        // where the added particles are now, so that a restart's first grid is the right size
        // (on a decomposition they stay where they were inserted: most are on other ranks)
        std::map<dem::ParticleId, std::size_t> slot;
        if (!state_.added.empty() && !domain_)
          for (std::size_t i = 0; i < s_.particles.n_particles(); ++i)
            slot[s_.particles.id[i]] = i;
        for (AddedParticle &a : state_.added)
          {
            if (domain_)
              break;
            const Vec3 &x = s_.particles.position[slot[a.id]];
            a.position[0] = x.x(), a.position[1] = x.y(), a.position[2] = x.z();
          }
        if (scheme_)
          {
            state_.scheme_state = scheme_->save_state();
            state_.solid_states.clear();
            for (const std::size_t k : deformable_)
              state_.solid_states.push_back(structures_[k].solid->save_state());
          }
        if (domain_)
          write_decomposed_checkpoint();
        else if (writes_files_) // every rank made its state: the solids' are collective
          dem::write_checkpoint(checkpoint_path_.string(), s_, *stepper(), encode(state_));
        last_checkpoint_time_ = s_.time;
      }

      /// The stepper options of one process: a decomposed run's checkpoints are those of one
      /// process, written and read through a stepper of one process on the whole System.
      dem::StepperOptions one_process_options() const
      {
        dem::StepperOptions o = built_.options;
        o.decomposition = nullptr;
        o.n_threads = 1;
        return o;
      }

      /**
       * A decomposed run's checkpoint, the file one process would write: every rank's particles
       * and their contact state (dem::ResumeState rows) are gathered on rank 0 in id order, which
       * resumes a stepper of one process from them on the whole System and writes its
       * checkpoint. Any number of ranks (or one process) restarts from it (restart()). Memory and
       * time O(N) on rank 0.
       */
      void write_decomposed_checkpoint()
      {
        dem::ResumeState state = stepper()->resume_state();
        const bool split = domain_->counts().redistributions > 0;
        dem::System whole;
        if (split)
          {
            parallel::GatheredParticles g =
                parallel::gather_owned(MPI_COMM_WORLD, s_.particles, n_mine(), state.rows);
            if (!writes_files_)
              return;
            whole = s_;
            whole.particles = std::move(g.particles);
            state.rows = std::move(g.rows);
          }
        else if (!writes_files_)
          return;
        else
          whole = s_; // not stepped yet: every rank holds the whole System
        std::unique_ptr<dem::Stepper> one = dem::make_stepper(whole, one_process_options());
        one->resume_from(std::move(state));
        dem::write_checkpoint(checkpoint_path_.string(), whole, *one, encode(state_));
      }

      void restart()
      {
        const std::string file = options_.restart.string();
        // header, size and checksum first (refuses garbage early), then the run state
        RunState state = decode(dem::read_checkpoint_info(file).user_data, file);
        for (const AddedParticle &a : state.added)
          {
            const auto slot = s_.add_particle(Vec3(a.position[0], a.position[1], a.position[2]),
                                              a.radius, a.material, Vec3::Zero(),
                                              a.convention == 1 ? dem::MassConvention::volume
                                                                : dem::MassConvention::density);
            if (s_.particles.id[slot] != a.id)
              throw dem::CheckpointError(dem::CheckpointError::Reason::scene_mismatch, file,
                                         "the particles it holds do not follow this scene's "
                                         "insertions");
          }
        if (!deformable_.empty())
          couple(); // with the checkpoint's particles, so that the scheme makes its stepper
        else
          stepper_or_null();
        if (!stepper())
          throw dem::CheckpointError(dem::CheckpointError::Reason::scene_mismatch, file,
                                     "this scene has no particles to restore");
        if (domain_)
          {
            // every rank reads the whole file through a stepper of one process, whatever
            // number of ranks (or one process) wrote it, and the decomposed stepper resumes
            // from its state: each rank keeps its share at the first step
            dem::ResumeState resumed;
            {
              std::unique_ptr<dem::Stepper> one = dem::make_stepper(s_, one_process_options());
              dem::read_checkpoint(file, s_, *one);
              resumed = one->resume_state();
            }
            stepper()->resume_from(std::move(resumed));
          }
        else
          dem::read_checkpoint(file, s_, *stepper());
        if (scheme_)
          {
            if (state.scheme_state.empty() || state.solid_states.empty())
              throw dem::CheckpointError(dem::CheckpointError::Reason::scene_mismatch, file,
                                         "it holds no structure state: it was written by a run "
                                         "without this scene's deformable structure");
            if (state.solid_states.size() != deformable_.size())
              throw dem::CheckpointError(
                  dem::CheckpointError::Reason::scene_mismatch, file,
                  "it holds the state of " + std::to_string(state.solid_states.size()) +
                      " deformable structures, this scene has " +
                      std::to_string(deformable_.size()));
            try
              {
                scheme_->load_state(state.scheme_state);
                for (std::size_t j = 0; j < deformable_.size(); ++j)
                  structures_[deformable_[j]].solid->load_state(state.solid_states[j]);
              }
            catch (const dem::InvalidParameter &e)
              {
                throw dem::CheckpointError(dem::CheckpointError::Reason::scene_mismatch, file,
                                           e.what());
              }
          }
        if (state.pours.size() != built_.pours.size())
          throw dem::CheckpointError(dem::CheckpointError::Reason::scene_mismatch, file,
                                     "written for a scene with another number of pours");
        for (std::size_t k = 0; k < built_.pours.size(); ++k)
          built_.pours[k].pour.set_state(state.pours[k]);
        built_.random.set_state(state.random);
        state.probe_csv.resize(scene_.probes.size());
        state_ = std::move(state);
        last_checkpoint_time_ = s_.time;
        // what was written at the checkpoint's step is not written again
        last_diagnostics_step_ = last_probe_step_ = state_.step;
        if (options_.progress != ProgressMode::never)
          log_ << "demfem: restarting from " << file << " at t = " << short_number(s_.time)
               << " s (step " << state_.step << ")\n";
      }

      RunResult interrupted()
      {
        write_checkpoint();
        write_csvs();
        RunResult r;
        r.status = RunResult::Status::interrupted;
        r.time = s_.time;
        r.steps = state_.step;
        r.n_particles = n_particles_total();
        r.message = "interrupted at t = " + short_number(s_.time) + " s (step " +
                    std::to_string(state_.step) + "); " +
                    (stepper() ? "checkpoint written to " + checkpoint_path_.string() +
                                    "; continue with --restart " + checkpoint_path_.string()
                              : std::string("no particles yet, so no checkpoint"));
        return r;
      }

      std::string last_good() const
      {
        std::string s = last_checkpoint_time_ >= 0
                            ? "the last good checkpoint is " + checkpoint_path_.string() +
                                  " (t = " + short_number(last_checkpoint_time_) + " s)"
                            : std::string("no checkpoint was written before it");
        if (!state_.particle_snapshots.empty())
          s += "; the last snapshot is " +
               (directory_ / state_.particle_snapshots.back().second).string() +
               " (t = " + short_number(state_.particle_snapshots.back().first) + " s)";
        return s;
      }

      void print_progress(const std::chrono::steady_clock::time_point started,
                          const std::chrono::steady_clock::time_point now,
                          const std::uint64_t first_step, const std::uint64_t particle_steps)
      {
        const double wall = std::chrono::duration<double>(now - started).count();
        const double rate = wall > 0 ? double(particle_steps) / wall : 0.0;
        const double steps_per_second = wall > 0 ? double(state_.step - first_step) / wall : 0.0;
        const double eta =
            steps_per_second > 0 ? double(end_step_ - state_.step) / steps_per_second : 0.0;
        char line[200];
        std::snprintf(
            line, sizeof line,
            "\rt = %-10.4g of %.4g s  %5.1f %%  %7.3g M particle-steps/s  ETA %02d:%02d:%02d ",
            s_.time, scene_.time.end_time, 100.0 * double(state_.step) / double(end_step_),
            rate * 1e-6, int(eta / 3600), int(eta / 60) % 60, int(eta) % 60);
        log_ << line << std::flush;
      }
    };
  } // namespace

  RunResult run_scene(const Scene &scene, const std::filesystem::path &scene_file,
                      const SourceMap *source, const RunOptions &options, std::ostream &log)
  {
    std::ostream silent(nullptr); // on several MPI ranks, rank 0 speaks for all
    Runner runner(scene, scene_file, source, options, fem_plugin::world::rank() == 0 ? log : silent);
    const RunResult result = runner.run();
    fem_plugin::world::barrier(); // rank 0's files are complete before any rank goes on
    return result;
  }
} // namespace app
