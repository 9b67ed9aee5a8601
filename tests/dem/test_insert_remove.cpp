// Particles added and removed while a stepper runs (Stepper::insert, Stepper::remove_if), as an
// inlet feeding a conveyor and an outlet emptying it do:
// - particles inserted and removed far from the others leave the others' motion unchanged: their
//   tangential springs against particles, planes and the mesh wall survive the re-sort (a
//   stepper made afresh, which loses them, moves the same particles measurably differently);
// - an inserted particle falls freely, exactly as velocity Verlet integrates a constant force;
// - inserted particles take part in contacts: a column poured one sphere at a time comes to rest
//   on the floor, which then carries the column's weight;
// - bad particles are refused with the System left as it was, including particles small enough
//   to lower the critical step below the step in use;
// - removing every particle, stepping an empty scene and inserting again all work.
#include <dem/core/error.h>
#include <dem/system/stepper.h>
#include <dem/system/system.h>

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <map>
#include <memory>
#include <random>
#include <string>

namespace
{
  constexpr double radius = 2e-3, box = 0.03; // [m]

  /// 27 spheres thrown into a corner with friction and rolling friction: a floor with a conveyor
  /// surface velocity, a back plane and a 2 × 2-quad mesh wall, all with tangential springs.
  void make_scene(dem::System &s)
  {
    const unsigned m = s.add_material({"grain", 1e7, 0.3, 2500.0});
    s.gravity = dem::Vec3(0, 0, -9.81);
    dem::InteractionParameters card;
    card.ndamp = 0.3;
    card.tdamp = 0.3;
    card.fric = 0.4;
    card.fricr = 0.05;
    s.contact.particle = card;
    auto floor = dem::PlaneWall::infinite(dem::Vec3::Zero(), dem::Vec3::UnitZ());
    floor.surface_velocity = dem::Vec3(0.05, 0.0, 0.0);
    floor.coupling = card;
    s.walls.planes.push_back(floor);
    auto back = dem::PlaneWall::infinite(dem::Vec3::Zero(), dem::Vec3::UnitX());
    back.coupling = card;
    s.walls.planes.push_back(back);
    dem::MeshWall mesh; // the side y = 0
    mesh.coupling = card;
    for (std::uint32_t k = 0; k < 3; ++k)
      for (std::uint32_t i = 0; i < 3; ++i)
        mesh.node_position.emplace_back(0.5 * box * i, 0.0, 0.5 * box * k);
    for (std::uint32_t k = 0; k < 2; ++k)
      for (std::uint32_t i = 0; i < 2; ++i)
        {
          const std::uint32_t a = 3 * k + i;
          mesh.faces.push_back({{a, a + 3, a + 4, a + 1}, 4, -1});
        }
    s.walls.meshes.push_back(mesh);
    std::mt19937_64 rng(3);
    std::uniform_real_distribution<double> u(-0.2, 0.2);
    for (int k = 0; k < 3; ++k)
      for (int j = 0; j < 3; ++j)
        for (int i = 0; i < 3; ++i)
          s.add_particle(dem::Vec3(0.004 + 0.0045 * i, 0.003 + 0.0045 * j, 0.003 + 0.0045 * k),
                         radius, m, dem::Vec3(-0.3 + u(rng), -0.3 + u(rng), u(rng)));
  }

  dem::StepperOptions options()
  {
    dem::StepperOptions o;
    o.time_step_fraction = 0.1;
    o.n_threads = 1;
    return o;
  }

  /// Position of every particle by stable id.
  std::map<dem::ParticleId, dem::Vec3> positions(const dem::System &s)
  {
    std::map<dem::ParticleId, dem::Vec3> x;
    for (dem::Index i = 0; i < s.particles.n_particles(); ++i)
      x[s.particles.id[i]] = s.particles.position[i];
    return x;
  }

  double largest_difference(const std::map<dem::ParticleId, dem::Vec3> &a,
                            const std::map<dem::ParticleId, dem::Vec3> &b)
  {
    double d = 0.0;
    for (const auto &[id, x] : a)
      d = std::max(d, (x - b.at(id)).norm());
    return d;
  }
} // namespace

// The reference runs 3000 steps (the spheres pile into the corner, with sticking contacts). The
// run under test inserts three spheres 1 m away at step 1000 and removes them at step 2000: two
// extra rebuilds, each re-sorting every particle over a grid stretched to the far spheres. The
// control instead makes a new stepper at step 1000, which starts every spring from zero. The
// three are compared in lockstep. Measured: a step after the insertion the run under test agrees
// bitwise while the control is off by 4.9e-8 m; a step before and after the removal it is off by
// the same 9.5e-18 m (round-off of a re-sorted sum); at the end, that round-off amplified by 2000
// steps of a dense pile gives 1.1e-9 m against the control's 1.3e-3 m (tolerance 1e-7 m).
TEST(InsertRemove, FarAwayParticlesLeaveTheOthersMotionUnchanged)
{
  dem::System reference, fed, control;
  make_scene(reference);
  make_scene(fed);
  make_scene(control);
  auto ref_stepper = dem::make_stepper(reference, options());
  auto fed_stepper = dem::make_stepper(fed, options());
  auto control_stepper = dem::make_stepper(control, options());
  auto both = [&](const unsigned long n) {
    ref_stepper->step(n);
    fed_stepper->step(n);
    control_stepper->step(n);
  };
  auto differences = [&](const char *when) {
    const double d_fed = largest_difference(positions(reference), positions(fed));
    const double d_control = largest_difference(positions(reference), positions(control));
    std::printf("%s: largest position difference from the uninterrupted run: insert/remove "
                "%.3e m, new stepper %.3e m\n",
                when, d_fed, d_control);
    return std::pair(d_fed, d_control);
  };
  both(1000);
  std::vector<dem::NewParticle> far;
  for (int k = 0; k < 3; ++k)
    far.push_back({dem::Vec3(1.0 + 0.01 * k, 1.0, 1.0), 0.9 * radius, 0, dem::Vec3(0, 0, 0.1)});
  const std::vector<dem::ParticleId> ids = fed_stepper->insert(far);
  ASSERT_EQ(ids.size(), 3u);
  EXPECT_EQ(fed.particles.n_particles(), 30u);
  control_stepper = dem::make_stepper(control, options()); // history lost
  both(1);
  const auto [after_insert, control_after_insert] = differences("a step after the insertion");
  EXPECT_LE(after_insert, 1e-15);
  EXPECT_GT(control_after_insert, 1e-13); // the test can see lost history
  both(999);
  const std::size_t removed = fed_stepper->remove_if([&](const dem::Index slot) {
    return fed.particles.id[slot] >= ids.front();
  });
  EXPECT_EQ(removed, 3u);
  EXPECT_EQ(fed.particles.n_particles(), 27u);
  const double before_removal = largest_difference(positions(reference), positions(fed));
  both(1);
  const double after_removal = largest_difference(positions(reference), positions(fed));
  std::printf("a step before and after the removal: %.3e m, %.3e m\n", before_removal,
              after_removal);
  EXPECT_LE(after_removal, std::max(1e-15, 2.0 * before_removal));
  both(999);
  const auto [at_end, control_at_end] = differences("at the end");
  EXPECT_LE(at_end, 1e-7);
  EXPECT_GT(control_at_end, 1e3 * at_end);
  EXPECT_EQ(ref_stepper->n_contacts(), fed_stepper->n_contacts());
}

// A sphere inserted into a running scene, away from everything, moves as velocity Verlet moves a
// body under constant force: x0 + v0 t + ½ g t², exact up to round-off (tolerance 1e-12 m).
TEST(InsertRemove, InsertedParticleFallsFreely)
{
  dem::System s;
  make_scene(s);
  auto stepper = dem::make_stepper(s, options());
  stepper->step(100);
  const dem::Vec3 x0(0.5, 0.5, 0.5), v0(0.2, -0.1, 0.3);
  const dem::ParticleId id = stepper->insert(std::vector<dem::NewParticle>{{x0, radius, 0, v0}})[0];
  const unsigned long n = 500;
  stepper->step(n);
  const double t = n * stepper->time_step();
  const dem::Index k = s.particles.slot_of(id);
  const dem::Vec3 expected = x0 + v0 * t + 0.5 * s.gravity * t * t;
  std::printf("free fall after insertion: error %.3e m over %.3e m\n",
              (s.particles.position[k] - expected).norm(), (expected - x0).norm());
  EXPECT_LE((s.particles.position[k] - expected).norm(), 1e-12);
  EXPECT_LE((s.particles.velocity[k] - (v0 + s.gravity * t)).norm(), 1e-12);
}

// Spheres dropped one at a time onto a floor through insert() settle into a column; the floor
// then carries the column's weight (tolerance 1e-3 of it: NDAMP = 0.5 has taken the bouncing out
// after 0.5 s). The spheres in the column touch: the inserted particles are in the neighbour list.
TEST(InsertRemove, PouredColumnRestsOnTheFloor)
{
  dem::System s;
  s.add_material({"grain", 1e7, 0.3, 2500.0});
  s.gravity = dem::Vec3(0, 0, -9.81);
  s.contact.particle.ndamp = 0.5;
  auto floor = dem::PlaneWall::infinite(dem::Vec3::Zero(), dem::Vec3::UnitZ());
  floor.coupling.ndamp = 0.5;
  s.walls.planes.push_back(floor);
  s.add_particle(dem::Vec3(0, 0, radius), radius, 0);
  auto stepper = dem::make_stepper(s, options());
  EXPECT_FALSE(stepper->rotational());
  const unsigned long per_drop = static_cast<unsigned long>(0.05 / stepper->time_step());
  for (int k = 1; k < 5; ++k)
    {
      stepper->step(per_drop);
      stepper->insert(std::vector<dem::NewParticle>{{dem::Vec3(0, 0, 2.2 * radius * (k + 1)), radius, 0}});
    }
  stepper->step(static_cast<unsigned long>(0.5 / stepper->time_step()));
  double weight = 0.0;
  for (dem::Index i = 0; i < s.particles.n_particles(); ++i)
    weight += 9.81 * s.particles.mass[i];
  std::printf("column of %u: floor force %.6e N, weight %.6e N, %zu contacts\n",
              s.particles.n_particles(), s.walls.planes[0].force.z(), weight,
              stepper->n_contacts());
  EXPECT_EQ(s.particles.n_particles(), 5u);
  EXPECT_NEAR(-s.walls.planes[0].force.z(), weight, 1e-3 * weight);
  EXPECT_EQ(stepper->n_contacts(), 4u);
}

// Refusals leave the System as it was: a material out of range, a zero radius, and a sphere so
// small that its critical step is below the step in use.
TEST(InsertRemove, BadParticlesAreRefused)
{
  dem::System s;
  make_scene(s);
  auto stepper = dem::make_stepper(s, options());
  stepper->step(10);
  const auto before = positions(s);
  auto expect_refused = [&](const dem::NewParticle &q, const std::string &message) {
    try
      {
        stepper->insert(std::vector<dem::NewParticle>{{dem::Vec3(0.5, 0.5, 0.5), radius, 0}, q});
        ADD_FAILURE() << "not refused: " << message;
      }
    catch (const dem::InvalidParameter &e)
      {
        EXPECT_NE(std::string(e.what()).find(message), std::string::npos) << e.what();
      }
    EXPECT_EQ(s.particles.n_particles(), 27u);
    EXPECT_EQ(largest_difference(before, positions(s)), 0.0);
  };
  expect_refused({dem::Vec3(0.6, 0.5, 0.5), radius, 7}, "0 <= material < 1");
  expect_refused({dem::Vec3(0.6, 0.5, 0.5), 0.0, 0}, "r > 0");
  expect_refused({dem::Vec3(0.6, 0.5, 0.5), 0.01 * radius, 0},
                 "the critical step with the inserted particles");
  stepper->step(10); // still runs
  EXPECT_EQ(s.particles.n_particles(), 27u);
}

// An outlet that empties the scene, an empty scene stepping, and an inlet refilling it.
TEST(InsertRemove, EmptyingAndRefilling)
{
  dem::System s;
  make_scene(s);
  auto stepper = dem::make_stepper(s, options());
  stepper->step(50);
  EXPECT_EQ(stepper->remove_if([](dem::Index) { return false; }), 0u);
  EXPECT_EQ(stepper->remove_if([](dem::Index) { return true; }), 27u);
  EXPECT_EQ(s.particles.n_particles(), 0u);
  stepper->step(20);
  EXPECT_EQ(stepper->n_contacts(), 0u);
  stepper->insert(std::vector<dem::NewParticle>{{dem::Vec3(0.01, 0.01, 0.0019), radius, 0},
                                                {dem::Vec3(0.02, 0.01, 0.0019), radius, 0}});
  stepper->step(1);
  EXPECT_EQ(s.particles.n_particles(), 2u);
  EXPECT_LT(s.walls.planes[0].force.z(), 0.0); // the floor is pushed down: both rest on it
  for (dem::Index i = 0; i < 2; ++i)
    EXPECT_TRUE(s.particles.position[i].allFinite());
}
