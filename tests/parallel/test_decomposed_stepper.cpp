// The stepper on a decomposition over MPI ranks (dem::StepperOptions::decomposition with
// parallel::RcbDomain) gives bitwise the results of one process holding every particle, on 1, 2,
// 3 and 4 ranks: each pair force is computed from the same bits whichever rank computes it (ghosts
// carry their owner's position, velocity and loads bit for bit), each particle sums its partners
// in ascending stable id, and contact histories travel with their particles keyed by the partner's
// id. A spinning drum with polydisperse spheres of two materials, friction, rolling resistance and
// walls moves particles (and their contacts) across the cuts; after 3000 steps every particle's
// position, velocity, angular velocity, force and torque must equal the one-process run's bits,
// the number of contacts must be the same, and the energy tally, the contacts' elastic energy and
// the wall loads (sums over the ranks in rank order) must agree to round-off.
#include "particles.h"

#include <parallel/domain.h>

#include <dem/core/error.h>
#include <dem/system/stepper.h>
#include <dem/system/system.h>

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <random>

namespace
{
  enum class Physics
  {
    linear_frictionless,    ///< LS-DYNA linear law alone: 3 DOF, no history but the normal force
    linear_constant_torque, ///< LS-DYNA linear law, Coulomb, constant-torque rolling
    hertz_epsd,             ///< Hertz–Mindlin, Coulomb, EPSD rolling springs (one more history)
    /// hertz_epsd with the front end wall a mesh of quads turning with the drum (several mesh
    /// contacts per particle, their histories, moving nodes)
    hertz_epsd_mesh
  };

  /// The drum of dem_test_threads, longer, so that the particles fill several sub-domains.
  void make_drum(dem::System &s, const Physics physics)
  {
    const unsigned glass = s.add_material({"glass", 1e7, 0.3, 2500.0});
    const unsigned steel = s.add_material({"steel", 2e8, 0.28, 7800.0});
    const bool mesh = physics == Physics::hertz_epsd_mesh;
    if (physics == Physics::hertz_epsd || mesh)
      {
        s.contact.normal = dem::NormalModel::hertz;
        s.contact.rolling_model = dem::RollingModel::epsd;
      }
    else
      s.contact.particle.normk = 1.0; // K_n from κ and r, eq. (5): differs per pair
    s.contact.particle.ndamp = 0.3;
    s.contact.particle.tdamp = 0.2;
    s.contact.particle.fric = physics == Physics::linear_frictionless ? 0.0 : 0.4;
    s.contact.particle.fricr = physics == Physics::linear_frictionless ? 0.0 : 0.05;
    s.gravity = dem::Vec3(0, -40.0, 0); // with the bed thrown down at 1 m/s: packed in fewer steps

    const double R = 0.05, L = 0.06; // drum radius and length (axis along z)
    dem::CylinderWall drum;
    drum.name = "drum";
    drum.axis = dem::Vec3::UnitZ();
    drum.radius = R;
    drum.side = dem::CylinderWall::Side::inside;
    drum.angular_velocity = dem::Vec3(0, 0, 3.0);
    drum.coupling = s.contact.particle;
    drum.coupling.fric = physics == Physics::linear_frictionless ? 0.0 : 0.6;
    s.walls.cylinders.push_back(drum);
    if (mesh)
      {
        dem::MeshWall front;
        front.name = "front";
        front.coupling = s.contact.particle;
        front.angular_velocity = drum.angular_velocity;
        const int n = 8;
        for (int j = 0; j <= n; ++j)
          for (int i = 0; i <= n; ++i)
            front.node_position.emplace_back(-R + 2.0 * R * i / n, -R + 2.0 * R * j / n, 0.0);
        for (std::uint32_t j = 0; j < std::uint32_t(n); ++j)
          for (std::uint32_t i = 0; i < std::uint32_t(n); ++i)
            {
              const std::uint32_t a = j * (n + 1) + i;
              front.faces.push_back({{a, a + 1, a + n + 2, a + n + 1}, 4, -1});
            }
        s.walls.meshes.push_back(front);
      }
    for (const double z : {0.0, L})
      {
        if (mesh && z == 0.0)
          continue;
        dem::PlaneWall cap =
          dem::PlaneWall::infinite(dem::Vec3(0, 0, z), dem::Vec3(0, 0, z == 0.0 ? 1.0 : -1.0));
        cap.name = z == 0.0 ? "front" : "back";
        cap.coupling = s.contact.particle;
        s.walls.planes.push_back(cap);
      }
    std::mt19937_64 rng(7);
    auto u = [&](const double a, const double b) { return a + (b - a) * parallel_test::uniform(rng); };
    const double r0 = 0.0025, h = 2.04 * r0 * 1.2;
    for (double x = -R + h; x < R - h; x += h)
      for (double y = -R + h; y < 0.3 * R; y += h)
        for (double z = 0.6 * h; z < L - 0.5 * h; z += h)
          {
            if (std::hypot(x, y) > R - 0.6 * h)
              continue;
            const unsigned m = rng() % 3 == 0 ? steel : glass;
            const dem::Vec3 v(u(-1, 1), u(-1, 1), u(-1, 1));
            const dem::Index i = s.add_particle(dem::Vec3(x, y, z), u(0.8, 1.2) * r0, m,
                                                dem::Vec3(0, -1.0, 0) + 0.3 * v);
            s.particles.angular_velocity[i] = 50.0 * dem::Vec3(u(-1, 1), u(-1, 1), u(-1, 1));
          }
  }

  dem::StepperOptions options(dem::DomainDecomposition *domain, const unsigned int threads = 1)
  {
    dem::StepperOptions o;
    o.time_step_fraction = 0.2;
    o.n_threads = threads;
    o.decomposition = domain;
    o.energy = dem::EnergyTracking::on;
    return o;
  }

  /// Bitwise equality of every particle's state: `all` in id order against `r` (any slots).
  void expect_bitwise(const dem::ParticleStore &all, const dem::ParticleStore &r,
                      const char *what)
  {
    ASSERT_EQ(all.n_particles(), r.n_particles()) << what;
    int mismatches = 0;
    for (dem::Index i = 0; i < all.n_particles() && mismatches < 10; ++i)
      {
        const dem::Index k = r.slot_of(all.id[i]);
        for (int d = 0; d < 3; ++d)
          {
            const bool same = all.position[i][d] == r.position[k][d] &&
                              all.velocity[i][d] == r.velocity[k][d] &&
                              all.angular_velocity[i][d] == r.angular_velocity[k][d] &&
                              all.force[i][d] == r.force[k][d] && all.torque[i][d] == r.torque[k][d];
            EXPECT_TRUE(same) << what << ": id " << all.id[i] << " component " << d << ": x "
                              << all.position[i][d] << " vs " << r.position[k][d] << ", v "
                              << all.velocity[i][d] << " vs " << r.velocity[k][d] << ", w "
                              << all.angular_velocity[i][d] << " vs " << r.angular_velocity[k][d];
            mismatches += !same;
          }
      }
  }

  /// The decomposed run (with `threads` threads per rank) against one process on one thread.
  void expect_same_as_one_process(const Physics physics, const unsigned long n_steps,
                                  const unsigned int threads = 1)
  {
    const int me = parallel_test::rank(), size = parallel_test::size();
    dem::System s;
    make_drum(s, physics);
    const dem::Index n_total = s.particles.n_particles();
    parallel::RcbDomain domain(MPI_COMM_WORLD);
    std::unique_ptr<dem::Stepper> stepper = dem::make_stepper(s, options(&domain, threads));
    std::size_t ghosts_seen = 0;
    for (unsigned long done = 0; done < n_steps; done += n_steps / 10)
      {
        stepper->step(n_steps / 10);
        ghosts_seen += s.particles.n_particles() - stepper->n_owned_particles();
      }
    const dem::ParticleStore all =
      parallel::gather_owned(MPI_COMM_WORLD, s.particles, stepper->n_owned_particles());
    const std::uint64_t sent = domain.counts().sent;
    std::uint64_t sent_total = 0, ghosts_total = 0;
    MPI_Allreduce(&sent, &sent_total, 1, MPI_UINT64_T, MPI_SUM, MPI_COMM_WORLD);
    const std::uint64_t g = ghosts_seen;
    MPI_Allreduce(&g, &ghosts_total, 1, MPI_UINT64_T, MPI_SUM, MPI_COMM_WORLD);
    if (size > 1)
      {
        EXPECT_GT(sent_total, 20u) << "particles must cross the cuts for the test to test";
        EXPECT_GT(ghosts_total, 100u) << "pairs must straddle the cuts";
      }
    // the wall loads, the tally and the elastic energy: sums of each rank's share in rank order,
    // so equal to round-off; the contact count exactly
    const dem::Vec3 drum_force = s.walls.cylinders[0].force;
    const dem::Vec3 mesh_force = s.walls.meshes.empty() ? dem::Vec3::Zero() : s.walls.meshes[0].force;
    const dem::EnergyTally tally = stepper->energy_tally();
    const double elastic = stepper->contact_elastic_energy();
    const std::size_t contacts = stepper->n_contacts();
    if (me != 0)
      return;

    dem::System one;
    make_drum(one, physics);
    std::unique_ptr<dem::Stepper> reference = dem::make_stepper(one, options(nullptr));
    reference->step(n_steps);
    ASSERT_EQ(all.n_particles(), n_total) << "no particle lost or doubled";
    EXPECT_GT(reference->n_contacts(), std::size_t(n_total) / 2) << "a busy bed";
    std::printf("%u particles on %d ranks, %lu steps, %lu rebuilds, %lu particles migrated, %lu "
                "ghosts (sum over 10 samples and the ranks), %zu contacts at t = %.4g s; drum force (%.6g %.6g %.6g) N\n",
                n_total, size, n_steps, reference->phase_times().n_rebuilds,
                static_cast<unsigned long>(sent_total), static_cast<unsigned long>(ghosts_total),
                reference->n_contacts(), one.time,
                drum_force.x(), drum_force.y(), drum_force.z());
    for (dem::Index i = 0; i < n_total; ++i)
      ASSERT_EQ(all.id[i], dem::ParticleId(i)) << "gathered in id order";
    expect_bitwise(all, one.particles, "decomposed against one process");
    for (int d = 0; d < 3; ++d)
      EXPECT_NEAR(drum_force[d], one.walls.cylinders[0].force[d],
                  1e-12 * one.walls.cylinders[0].force.norm())
        << "the drum's load, summed over the ranks";
    if (!one.walls.meshes.empty())
      {
        const dem::Vec3 f = one.walls.meshes[0].force;
        EXPECT_GT(std::abs(f.z()), 0.0) << "the bed presses on the mesh end wall";
        for (int d = 0; d < 3; ++d)
          EXPECT_NEAR(mesh_force[d], f[d], 1e-12 * f.norm()) << "the mesh wall's load";
      }
    EXPECT_EQ(contacts, reference->n_contacts());
    EXPECT_NEAR(elastic, reference->contact_elastic_energy(),
                1e-12 * reference->contact_elastic_energy());
    // 4000 steps of per-step sums that differ in the last bit: 1e-11 of the largest term
    const dem::EnergyTally &t = reference->energy_tally();
    const double scale = std::max({t.normal_damping, t.tangential_damping, t.friction,
                                   t.rolling_friction, std::abs(t.wall_work)});
    EXPECT_GT(t.normal_damping, 0.0);
    if (physics != Physics::linear_frictionless)
      {
        EXPECT_GT(t.friction, 0.0);
        EXPECT_GT(t.wall_work, 0.0) << "the spinning drum drags the bed along";
      }
    else // normal forces of a cylinder spinning about its own axis do no work
      {
        EXPECT_LT(std::abs(t.wall_work), 1e-12 * t.normal_damping);
      }
    EXPECT_NEAR(tally.normal_damping, t.normal_damping, 1e-11 * scale);
    EXPECT_NEAR(tally.tangential_damping, t.tangential_damping, 1e-11 * scale);
    EXPECT_NEAR(tally.friction, t.friction, 1e-11 * scale);
    EXPECT_NEAR(tally.rolling_friction, t.rolling_friction, 1e-11 * scale);
    EXPECT_NEAR(tally.wall_work, t.wall_work, 1e-11 * scale);
    EXPECT_NEAR(tally.tangential_stiffness_work, t.tangential_stiffness_work, 1e-11 * scale);
    std::printf("tally: normal damping %.6g J (decomposed %.17g, one process %.17g), friction "
                "%.6g J, wall work %.6g J\n",
                t.normal_damping, tally.normal_damping, t.normal_damping, t.friction, t.wall_work);
  }
} // namespace

TEST(DecomposedStepper, FrictionlessLinearLawIsBitwiseTheOneProcessRun)
{
  expect_same_as_one_process(Physics::linear_frictionless, 4000);
}

TEST(DecomposedStepper, LinearLawWithFrictionAndRollingIsBitwiseTheOneProcessRun)
{
  expect_same_as_one_process(Physics::linear_constant_torque, 4000);
}

// Threads inside each rank: on 1 and 2 ranks. More ranks of two threads each oversubscribe this
// 2-core machine so far (3 ranks: 40–190 s, OpenMP teams and MPI's polling competing for the
// cores) that the test would be a timing hazard, not a check.
TEST(DecomposedStepper, TwoThreadsPerRankAreBitwiseTheOneProcessRunOnOneThread)
{
  if (parallel_test::size() > 2)
    GTEST_SKIP() << "two threads per rank are checked on 1 and 2 ranks";
  expect_same_as_one_process(Physics::linear_constant_torque, 2000, 2);
}

TEST(DecomposedStepper, HertzMindlinWithEpsdRollingSpringsIsBitwiseTheOneProcessRun)
{
  expect_same_as_one_process(Physics::hertz_epsd, 4000);
}

TEST(DecomposedStepper, HertzMindlinOnAMeshWallIsBitwiseTheOneProcessRun)
{
  expect_same_as_one_process(Physics::hertz_epsd_mesh, 3000);
}

TEST(DecomposedStepper, WhatIsNotDecomposedYetIsRefusedByName)
{
  parallel::RcbDomain domain(MPI_COMM_WORLD);
  {
    dem::System s;
    make_drum(s, Physics::linear_constant_torque);
    s.walls.planes[1].servo.mass = 1.0;
    s.walls.planes[1].servo.pressure = 100.0;
    s.walls.planes[1].servo.area = 0.01;
    try
      {
        dem::make_stepper(s, options(&domain));
        ADD_FAILURE() << "a servo wall on a decomposition was accepted";
      }
    catch (const dem::InvalidParameter &e)
      {
        EXPECT_NE(std::string(e.what()).find("pressure-controlled"), std::string::npos)
          << e.what();
      }
  }
}


namespace
{
  /// A whole System at the state of `store` (every particle, any slot order): the drum's scene
  /// with its particles, walls and time replaced.
  dem::System drum_at(const Physics physics, const dem::ParticleStore &store,
                      const dem::System &state)
  {
    dem::System s;
    make_drum(s, physics);
    s.particles = store;
    s.walls = state.walls;
    s.time = state.time;
    return s;
  }
} // namespace

// A run stopped after n steps and resumed from its ResumeState (the form a decomposed run
// checkpoints) continues bit for bit, across any change of process count: decomposed to one
// process and one process to decomposed, against one process throughout. Hertz–Mindlin with EPSD
// springs and a mesh end wall: the most history per contact (ξ, q, the last normal force), per
// analytic wall and per mesh contact (point, ξ, q, weight, normal force).
TEST(DecomposedStepper, ResumesBitwiseFromItsResumeStateOnAnotherNumberOfProcesses)
{
  const Physics physics = Physics::hertz_epsd_mesh;
  const unsigned long first = 1500, second = 1000;
  const int me = parallel_test::rank();

  // one process throughout (every rank: the reference and the start of the third run)
  dem::System reference;
  make_drum(reference, physics);
  std::unique_ptr<dem::Stepper> one = dem::make_stepper(reference, options(nullptr));
  one->step(first);
  dem::ResumeState at_first = one->resume_state();
  ASSERT_TRUE(at_first.initialized);
  ASSERT_EQ(at_first.rows.n_rows(), std::size_t(reference.particles.n_particles()));
  const dem::System reference_at_first = reference;
  one->step(second);
  const double reference_elastic = one->contact_elastic_energy();
  const dem::EnergyTally reference_tally = one->energy_tally();

  // decomposed for `first` steps, gathered, resumed on one process (rank 0)
  {
    dem::System s;
    make_drum(s, physics);
    parallel::RcbDomain domain(MPI_COMM_WORLD);
    std::unique_ptr<dem::Stepper> stepper = dem::make_stepper(s, options(&domain));
    stepper->step(first);
    const dem::ResumeState state = stepper->resume_state();
    ASSERT_EQ(state.rows.n_rows(), std::size_t(stepper->n_owned_particles()));
    parallel::GatheredParticles g = parallel::gather_owned(
      MPI_COMM_WORLD, s.particles, stepper->n_owned_particles(), state.rows);
    if (me == 0)
      {
        dem::System whole = drum_at(physics, g.particles, s);
        std::unique_ptr<dem::Stepper> resumed = dem::make_stepper(whole, options(nullptr));
        dem::ResumeState r = state;
        r.rows = std::move(g.rows);
        resumed->resume_from(std::move(r));
        EXPECT_THROW(resumed->resume_from(dem::ResumeState{}), dem::InvalidParameter)
          << "a second resume is refused";
        resumed->step(second);
        expect_bitwise(whole.particles, reference.particles, "decomposed, then one process");
        EXPECT_EQ(resumed->n_contacts(), one->n_contacts());
        EXPECT_NEAR(resumed->contact_elastic_energy(), reference_elastic,
                    1e-12 * reference_elastic);
        EXPECT_NEAR(resumed->energy_tally().normal_damping, reference_tally.normal_damping,
                    1e-11 * reference_tally.normal_damping);
        EXPECT_NEAR(resumed->energy_tally().friction, reference_tally.friction,
                    1e-11 * reference_tally.friction);
      }
  }

  // one process for `first` steps (above), resumed on the decomposition
  {
    dem::System s = reference_at_first;
    parallel::RcbDomain domain(MPI_COMM_WORLD);
    std::unique_ptr<dem::Stepper> stepper = dem::make_stepper(s, options(&domain));
    dem::ResumeState wrong = at_first;
    wrong.rows.start.pop_back();
    EXPECT_THROW(stepper->resume_from(wrong), dem::InvalidParameter) << "a row per particle";
    stepper->resume_from(at_first);
    stepper->step(second);
    const dem::ParticleStore all =
      parallel::gather_owned(MPI_COMM_WORLD, s.particles, stepper->n_owned_particles());
    const double elastic = stepper->contact_elastic_energy();
    const std::size_t contacts = stepper->n_contacts();
    const dem::EnergyTally tally = stepper->energy_tally();
    if (me == 0)
      {
        expect_bitwise(all, reference.particles, "one process, then decomposed");
        EXPECT_EQ(contacts, one->n_contacts());
        EXPECT_NEAR(elastic, reference_elastic, 1e-12 * reference_elastic);
        EXPECT_NEAR(tally.normal_damping, reference_tally.normal_damping,
                    1e-11 * reference_tally.normal_damping);
      }
  }
}

// A blow-up that one rank finds stops every rank at the same point (none is left waiting in a
// collective): the rank that holds the particle throws its report, every other one a report that
// names that rank. Two cases: a sphere fired through the bed (found in the drift, before the
// step's reduction) and a pair placed at 80 % overlap (found in the first force evaluation).
TEST(DecomposedStepper, ABlowUpOnOneRankStopsEveryRankWithOneReport)
{
  const int me = parallel_test::rank(), size = parallel_test::size();
  for (const bool overlap : {false, true})
    {
      dem::System s;
      make_drum(s, Physics::linear_constant_torque);
      const dem::ParticleId culprit = 137;
      dem::ParticleStore &p = s.particles;
      if (overlap)
        {
          const dem::Index a = p.slot_of(culprit), b = p.slot_of(culprit + 1);
          p.position[b] = p.position[a] + dem::Vec3(0.2 * (p.radius[a] + p.radius[b]), 0, 0);
        }
      else
        p.velocity[p.slot_of(culprit)] = dem::Vec3(0, 2e3, 0);
      parallel::RcbDomain domain(MPI_COMM_WORLD);
      std::unique_ptr<dem::Stepper> stepper = dem::make_stepper(s, options(&domain));
      double own = 0.0, elsewhere = 0.0, time = -1.0, process = -1.0;
      dem::ParticleId reported = 0;
      try
        {
          stepper->step(50);
          ADD_FAILURE() << "no blow-up on rank " << me;
        }
      catch (const dem::BlowUp &e)
        {
          const dem::BlowUpReport &r = e.report();
          (r.elsewhere ? elsewhere : own) += 1.0;
          reported = r.elsewhere ? 0 : r.particle;
          time = r.time;
          process = r.process;
        }
      double counts[2] = {own, elsewhere};
      MPI_Allreduce(MPI_IN_PLACE, counts, 2, MPI_DOUBLE, MPI_SUM, MPI_COMM_WORLD);
      double extremes[4] = {time, -time, process, -process};
      MPI_Allreduce(MPI_IN_PLACE, extremes, 4, MPI_DOUBLE, MPI_MAX, MPI_COMM_WORLD);
      EXPECT_EQ(counts[0], 1.0) << "one report with the particle (overlap case: " << overlap << ")";
      EXPECT_EQ(counts[1], double(size - 1)) << "the others name its rank";
      EXPECT_EQ(extremes[0], -extremes[1]) << "every rank at the same time";
      EXPECT_EQ(extremes[2], -extremes[3]) << "every rank names the same process";
      if (own > 0)
        {
          EXPECT_EQ(process, double(me));
          EXPECT_TRUE(reported == culprit || (overlap && reported == culprit + 1)) << reported;
        }
    }
}

// Insertion and removal on a decomposition (collective: every rank inserts the same batch, each
// removes its own particles) continue bit for bit as on one process: 30 spheres poured into the
// spinning drum after 1000 steps, the spheres with x > 0.03 m removed after 1500 more, 1000 more
// steps. Also: a batch that would need a smaller step is refused on every rank.
TEST(DecomposedStepper, InsertionAndRemovalAreBitwiseTheOneProcessRun)
{
  const Physics physics = Physics::hertz_epsd_mesh;
  std::vector<dem::NewParticle> batch;
  for (int k = 0; k < 30; ++k)
    {
      dem::NewParticle q;
      q.position = dem::Vec3(-0.015 + 0.006 * (k % 6), 0.03, 0.008 + 0.009 * (k / 6));
      q.radius = 0.0022 + 0.0001 * (k % 3);
      q.material = k % 2;
      q.velocity = dem::Vec3(0.1, -0.5, 0.0);
      batch.push_back(q);
    }
  auto far_right = [](const dem::ParticleStore &p) {
    return [&p](const dem::Index i) { return p.position[i].x() > 0.03; };
  };
  // one process
  dem::System one;
  make_drum(one, physics);
  std::unique_ptr<dem::Stepper> reference = dem::make_stepper(one, options(nullptr));
  reference->step(1000);
  const std::vector<dem::ParticleId> reference_ids = reference->insert(batch);
  reference->step(1500);
  const std::size_t reference_removed = reference->remove_if(far_right(one.particles));
  reference->step(1000);

  dem::System s;
  make_drum(s, physics);
  parallel::RcbDomain domain(MPI_COMM_WORLD);
  std::unique_ptr<dem::Stepper> stepper = dem::make_stepper(s, options(&domain));
  stepper->step(1000);
  std::vector<dem::NewParticle> too_small = batch;
  too_small[7].radius = 1e-5; // a Rayleigh time far below the step in use
  EXPECT_THROW(stepper->insert(too_small), dem::InvalidParameter);
  EXPECT_EQ(stepper->insert(batch), reference_ids) << "the same ids on every rank";
  stepper->step(1500);
  EXPECT_EQ(stepper->remove_if(far_right(s.particles)), reference_removed)
    << "the number removed over all ranks";
  EXPECT_GT(reference_removed, 20u);
  stepper->step(1000);
  const dem::ParticleStore all =
    parallel::gather_owned(MPI_COMM_WORLD, s.particles, stepper->n_owned_particles());
  const std::size_t contacts = stepper->n_contacts();
  if (parallel_test::rank() == 0)
    {
      expect_bitwise(all, one.particles, "inserted and removed, decomposed");
      EXPECT_EQ(contacts, reference->n_contacts());
    }
}

// Ranks that hold no particle (one sphere bouncing on a floor, on up to 4 ranks) step, take part
// in every collective and give the one-process bits.
TEST(DecomposedStepper, RanksWithoutParticlesStepWithTheOthers)
{
  auto make = [](dem::System &s) {
    const unsigned glass = s.add_material({"glass", 1e7, 0.3, 2500.0});
    s.contact.particle.ndamp = 0.3;
    s.contact.particle.fric = 0.4;
    s.gravity = dem::Vec3(0, 0, -9.81);
    dem::PlaneWall floor = dem::PlaneWall::infinite(dem::Vec3::Zero(), dem::Vec3::UnitZ());
    floor.name = "floor";
    floor.coupling = s.contact.particle;
    s.walls.planes.push_back(floor);
    s.add_particle(dem::Vec3(0.001, 0, 0.004), 0.002, glass, dem::Vec3(0.3, 0, -0.5));
  };
  dem::System one;
  make(one);
  std::unique_ptr<dem::Stepper> reference = dem::make_stepper(one, options(nullptr));
  reference->step(3000);
  dem::System s;
  make(s);
  parallel::RcbDomain domain(MPI_COMM_WORLD);
  std::unique_ptr<dem::Stepper> stepper = dem::make_stepper(s, options(&domain));
  stepper->step(3000);
  const dem::ParticleStore all =
    parallel::gather_owned(MPI_COMM_WORLD, s.particles, stepper->n_owned_particles());
  const double elastic = stepper->contact_elastic_energy();
  if (parallel_test::rank() == 0)
    {
      expect_bitwise(all, one.particles, "one sphere");
      EXPECT_EQ(elastic, reference->contact_elastic_energy());
      EXPECT_LT(one.particles.position[0].z(), 0.0021) << "it has come to rest on the floor";
    }
}
