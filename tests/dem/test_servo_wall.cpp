// Pressure-controlled plane walls (PlaneServo, eq. S1 of walls.h) against closed forms:
// (a) a servo wall pressing one elastic sphere against a fixed floor settles where the linear
//     contact force equals p A (and Hertz: where (4/3) E* sqrt(R*) δ^{3/2} = p A), at two Δt;
// (b) with no particle in reach its motion is the free rigid-body motion under p A: velocity
//     Verlet gives x = v0 t + ½ a t² to round-off; with the area from four planes, one of which
//     moves at a prescribed speed, a(t) is linear in t and the position error is the Verlet
//     error t Δt² ȧ/6 (stated), while the velocity is exact;
// (c) a checkpoint taken while a servo wall compresses a packing restarts bitwise;
// and the bad parameters are refused with the parameter named.
#include <dem/core/error.h>
#include <dem/system/checkpoint.h>
#include <dem/system/stepper.h>
#include <dem/system/system.h>

#include <gtest/gtest.h>

#include "common/unique_dir.h"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <memory>
#include <string>

namespace
{
  constexpr double radius = 5e-3; // [m]

  dem::InteractionParameters card(const double normk)
  {
    dem::InteractionParameters c;
    c.ndamp = 0.5;
    c.tdamp = 0.3;
    c.fric = 0.0;
    c.normk = normk;
    c.restitution = 0.5;
    return c;
  }

  /// A sphere on the floor z = 0 under a servo plane (normal −z) at height z_top, no gravity.
  std::unique_ptr<dem::Stepper> sphere_under_servo(dem::System &s, const dem::NormalModel law,
                                                   const double pressure, const double area,
                                                   const double mass, const double damping,
                                                   const double fraction)
  {
    s.contact.normal = law;
    const unsigned m = s.add_material({"grain", 1e8, 0.3, 2500.0});
    s.contact.particle = card(-1e5);
    auto floor = dem::PlaneWall::infinite(dem::Vec3::Zero(), dem::Vec3::UnitZ());
    floor.name = "floor";
    floor.coupling = card(-1e5);
    floor.material = law == dem::NormalModel::hertz ? int(m) : -1;
    auto top = dem::PlaneWall::infinite(dem::Vec3(0, 0, 2.0 * radius), -dem::Vec3::UnitZ());
    top.name = "top";
    top.coupling = floor.coupling;
    top.material = floor.material;
    top.servo.pressure = pressure;
    top.servo.area = area;
    top.servo.mass = mass;
    top.servo.damping = damping;
    s.walls.planes.push_back(floor);
    s.walls.planes.push_back(top);
    s.add_particle(dem::Vec3(0, 0, radius), radius, m);
    dem::StepperOptions o;
    o.time_step_fraction = fraction;
    return dem::make_stepper(s, o);
  }

  bool same_bits(const double a, const double b)
  {
    return std::bit_cast<std::uint64_t>(a) == std::bit_cast<std::uint64_t>(b);
  }

  bool same_bits(const dem::Vec3 &a, const dem::Vec3 &b)
  {
    return same_bits(a[0], b[0]) && same_bits(a[1], b[1]) && same_bits(a[2], b[2]);
  }
} // namespace

// (a) linear law, K = |NORMK| = 1e5 N/m against each wall: at rest both contacts carry p A, so
// each overlap is δ = p A / K and the top wall sits at z = 2r − 2δ. p A = 10 N: δ = 1e-4 m
// (2 % of r). The wall mass equals the sphere's; servo damping critical for the wall on the
// two springs in series, c = 2 sqrt(M K/2). Settled after 40 periods: δ and the load to 1e-6
// relative, at Δt = 0.1 and 0.025 of the critical step (the equilibrium does not depend on Δt).
TEST(ServoWall, PressesSphereToLinearEquilibriumOverlap)
{
  const double p = 1e4, A = 1e-3, K = 1e5;
  for (const double fraction : {0.1, 0.025})
    {
      dem::System s;
      const double M = 2500.0 * 4.0 / 3.0 * M_PI * radius * radius * radius;
      auto stepper = sphere_under_servo(s, dem::NormalModel::linear_lsdyna, p, A, M,
                                        2.0 * std::sqrt(M * K / 2.0), fraction);
      const double period = 2.0 * M_PI * std::sqrt(M / (K / 2.0));
      while (s.time < 40.0 * period)
        stepper->step(100);
      const double delta = p * A / K;
      const double z_top = s.walls.planes[1].origin.z();
      const double load = -s.walls.planes[1].force.dot(s.walls.planes[1].normal);
      std::printf("dt = %.3g t_crit: top wall at %.9g m (closed form %.9g), overlap %.9g m "
                  "(p A / K = %.9g), load %.9g N (p A = %.9g), wall speed %.3g m/s\n",
                  fraction, z_top, 2.0 * radius - 2.0 * delta, radius - s.particles.position[0].z(),
                  delta, load, p * A, s.walls.planes[1].velocity.z());
      EXPECT_NEAR(2.0 * radius - z_top, 2.0 * delta, 1e-6 * 2.0 * delta);
      EXPECT_NEAR(radius - s.particles.position[0].z(), delta, 1e-6 * delta);
      EXPECT_NEAR(load, p * A, 1e-6 * p * A);
      EXPECT_NEAR(s.walls.planes[0].force.z(), -p * A, 1e-6 * p * A); // the floor carries it too
    }
}

// (a) Hertz: F = (4/3) E* sqrt(R*) δ^{3/2} against each rigid-material wall, E* of the sphere and
// wall of the same material (E = 1e8, ν = 0.3): E* = E / (2 (1 − ν²)), R* = r. At rest
// δ = (3 p A / (4 E* sqrt r))^{2/3}; to 1e-6 at two Δt.
TEST(ServoWall, PressesSphereToHertzEquilibriumOverlap)
{
  const double p = 1e4, A = 1e-3, E = 1e8, nu = 0.3;
  const double e_star = E / (2.0 * (1.0 - nu * nu));
  const double delta = std::pow(3.0 * p * A / (4.0 * e_star * std::sqrt(radius)), 2.0 / 3.0);
  const double k_eq = 2.0 * e_star * std::sqrt(radius * delta); // dF/dδ at δ
  for (const double fraction : {0.1, 0.025})
    {
      dem::System s;
      const double M = 2500.0 * 4.0 / 3.0 * M_PI * radius * radius * radius;
      auto stepper = sphere_under_servo(s, dem::NormalModel::hertz, p, A, M,
                                        2.0 * std::sqrt(M * k_eq / 2.0), fraction);
      const double period = 2.0 * M_PI * std::sqrt(M / (k_eq / 2.0));
      while (s.time < 60.0 * period)
        stepper->step(100);
      const double overlap = radius - s.particles.position[0].z();
      const double load = -s.walls.planes[1].force.dot(s.walls.planes[1].normal);
      std::printf("dt = %.3g t_crit: Hertz overlap %.9g m (closed form %.9g), top wall %.9g m "
                  "(%.9g), load %.9g N (p A = %.9g)\n",
                  fraction, overlap, delta, s.walls.planes[1].origin.z(), 2.0 * (radius - delta),
                  load, p * A);
      EXPECT_NEAR(overlap, delta, 1e-6 * delta);
      EXPECT_NEAR(2.0 * radius - s.walls.planes[1].origin.z(), 2.0 * delta, 1e-6 * 2.0 * delta);
      EXPECT_NEAR(load, p * A, 1e-6 * p * A);
    }
}

// (b) A servo plane far from the only particle: M dv/dt = p A, constant. Velocity Verlet is
// exact for a constant acceleration: after N steps x − x0 = v0 t + ½ a t², v = v0 + a t, to
// round-off (1e-12 relative). With damping c and no load, v(t) follows the trapezoidal rule
// of dv/dt = (pA − c v)/M: checked against its closed-form recursion value, and the continuous
// v∞ = pA/c after many relaxation times.
TEST(ServoWall, FreeMotionUnderPressureIsUniformlyAccelerated)
{
  dem::System s;
  const unsigned m = s.add_material({"grain", 1e8, 0.3, 2500.0});
  s.contact.particle = card(-1e5);
  s.add_particle(dem::Vec3(0, 0, 1.0), radius, m);
  auto wall = dem::PlaneWall::infinite(dem::Vec3(0, 0, -0.5), dem::Vec3::UnitZ());
  wall.name = "piston";
  wall.coupling = card(-1e5);
  wall.velocity = dem::Vec3(0, 0, -0.2); // v0 along the normal: away first, then back
  wall.servo = {2e3, 4.0, 0.0, 1e-3};    // p = 2 kPa on A = 1e-3 m² of a 4 kg wall: a = 0.5 m/s²
  s.walls.planes.push_back(wall);
  dem::StepperOptions o;
  o.time_step = 5e-5;
  auto stepper = dem::make_stepper(s, o);
  const unsigned long n = 8000;
  stepper->step(n);
  const double t = n * 5e-5, a = 2e3 * 1e-3 / 4.0, v0 = -0.2;
  const double x = -0.5 + v0 * t + 0.5 * a * t * t;
  std::printf("after %.3g s: wall at %.15g m (closed form %.15g), v %.15g m/s (%.15g)\n", t,
              s.walls.planes[0].origin.z(), x, s.walls.planes[0].velocity.z(), v0 + a * t);
  EXPECT_NEAR(s.walls.planes[0].origin.z(), x, 1e-12);
  EXPECT_NEAR(s.walls.planes[0].velocity.z(), v0 + a * t, 1e-12);
  EXPECT_EQ(s.walls.planes[0].velocity.x(), 0.0);
  EXPECT_EQ(s.walls.planes[0].origin.x(), 0.0);
  EXPECT_EQ(s.walls.planes[0].force.norm(), 0.0);

  // with damping c: per step v' = [v (1 − h c/M) + Δt pA/M] / (1 + h c/M), h = Δt/2
  dem::System d = s;
  d.time = 0.0;
  d.walls.planes[0].origin = dem::Vec3(0, 0, -0.5);
  d.walls.planes[0].velocity = dem::Vec3::Zero();
  d.walls.planes[0].servo.damping = 20.0; // relaxation time M/c = 0.2 s
  auto damped = dem::make_stepper(d, o);
  double v = 0.0;
  const double h = 2.5e-5, cm = 20.0 / 4.0;
  for (int k = 0; k < 40000; ++k)
    v = (v * (1.0 - h * cm) + 5e-5 * a) / (1.0 + h * cm);
  damped->step(40000); // 2 s = 10 relaxation times
  std::printf("damped: v %.15g m/s (recursion %.15g, v_inf = pA/c = %.15g)\n",
              d.walls.planes[0].velocity.z(), v, 2e3 * 1e-3 / 20.0);
  EXPECT_NEAR(d.walls.planes[0].velocity.z(), v, 1e-12);
  EXPECT_NEAR(d.walls.planes[0].velocity.z(), 2e3 * 1e-3 / 20.0, 1e-4 * 0.1); // e^-10 = 4.5e-5
}

// (b) The area as the current cross-section of four planes: a side wall (normal +x) of a box
// whose y walls are 0.1 m apart and whose top (z) wall moves down at u from height h0. Then
// A(t) = 0.1 (h0 − u t) and the side wall's acceleration a(t) = p A(t)/M is linear in t:
// x(t) = p 0.1/M (h0 t²/2 − u t³/6), v(t) = p 0.1/M (h0 t − u t²/2). Velocity Verlet's velocity
// (trapezoidal in a) is exact for linear a; its position lags by t Δt² |ȧ|/6 (checked to 1e-9
// beyond that bound).
TEST(ServoWall, AreaFromFourPlanesFollowsTheShrinkingBox)
{
  dem::System s;
  const unsigned m = s.add_material({"grain", 1e8, 0.3, 2500.0});
  s.contact.particle = card(-1e5);
  s.add_particle(dem::Vec3(1.0, 0.05, 0.05), radius, m); // in the box, out of every wall's reach
  const double h0 = 0.2, u = 0.05, p = 10.0, M = 2.0;
  auto plane = [&](const dem::Vec3 &o, const dem::Vec3 &n, const char *name) {
    auto w = dem::PlaneWall::infinite(o, n);
    w.name = name;
    w.coupling = card(-1e5);
    return w;
  };
  s.walls.planes.push_back(plane(dem::Vec3(0, 0, 0), dem::Vec3::UnitZ(), "bottom"));  // 0
  s.walls.planes.push_back(plane(dem::Vec3(0, 0, h0), -dem::Vec3::UnitZ(), "top"));   // 1
  s.walls.planes.push_back(plane(dem::Vec3(0, 0, 0), dem::Vec3::UnitY(), "front"));   // 2
  s.walls.planes.push_back(plane(dem::Vec3(0, 0.1, 0), -dem::Vec3::UnitY(), "back")); // 3
  s.walls.planes.push_back(plane(dem::Vec3(-0.3, 0, 0), dem::Vec3::UnitX(), "side")); // 4
  s.walls.planes[1].velocity = dem::Vec3(0, 0, -u);
  s.walls.planes[4].servo.pressure = p;
  s.walls.planes[4].servo.mass = M;
  s.walls.planes[4].servo.area_planes[0] = 2;
  s.walls.planes[4].servo.area_planes[1] = 3;
  s.walls.planes[4].servo.area_planes[2] = 0;
  s.walls.planes[4].servo.area_planes[3] = 1;
  EXPECT_DOUBLE_EQ(s.walls.servo_area(4), 0.1 * h0);
  const double dt = 5e-5;
  dem::StepperOptions o;
  o.time_step = dt;
  auto stepper = dem::make_stepper(s, o);
  stepper->step(20000);
  const double t = 20000 * dt, k = p * 0.1 / M;
  const double x = -0.3 + k * (h0 * t * t / 2.0 - u * t * t * t / 6.0);
  const double v = k * (h0 * t - u * t * t / 2.0);
  const double bound = t * dt * dt * k * u / 6.0;
  const dem::PlaneWall &side = s.walls.planes[4];
  std::printf("side wall at %.12g m (closed form %.12g, |diff| %.3g, Verlet bound %.3g), v %.12g "
              "(%.12g), area %.9g m^2 (%.9g)\n",
              side.origin.x(), x, std::abs(side.origin.x() - x), bound, side.velocity.x(), v,
              s.walls.servo_area(4), 0.1 * (h0 - u * t));
  EXPECT_NEAR(side.origin.x(), x, bound + 1e-9);
  EXPECT_NEAR(side.velocity.x(), v, 1e-11);
  // the top's origin sums 20000 drifts of u Δt: round-off of about N ε h0
  EXPECT_NEAR(s.walls.servo_area(4), 0.1 * (h0 - u * t), 1e-12);
}

// The release: a servo wall at p = 0 (at rest, touching nothing) released at t_r = 9.5 Δt with a
// ramp of 100 Δt moves in step k (starting at k Δt) at v (k − 9.5)/100 while that is below 1, and
// at v after: after 300 steps it has moved Δt v (Σ_{k=10}^{109} (k − 9.5)/100 + 190) = 240 Δt v,
// to round-off.
TEST(ServoWall, ReleaseRampsTheVelocityLinearly)
{
  dem::System s;
  const unsigned m = s.add_material({"grain", 1e8, 0.3, 2500.0});
  s.contact.particle = card(-1e5);
  s.add_particle(dem::Vec3(0, 0, 1.0), radius, m);
  auto wall = dem::PlaneWall::infinite(dem::Vec3::Zero(), dem::Vec3::UnitZ());
  wall.name = "platen";
  wall.coupling = card(-1e5);
  wall.servo.mass = 1.0;
  wall.servo.area = 1.0;
  const double dt = 1e-5, v = 0.2;
  wall.servo.release_time = 9.5 * dt; // the step starting at t = 10 Δt is the first released
  wall.servo.release_ramp = 100 * dt;
  wall.servo.release_velocity = dem::Vec3(0, 0, v);
  s.walls.planes.push_back(wall);
  dem::StepperOptions o;
  o.time_step = dt;
  auto stepper = dem::make_stepper(s, o);
  stepper->step(10);
  EXPECT_EQ(s.walls.planes[0].origin.z(), 0.0);
  stepper->step(290);
  // step k starts at (k)Δt: since = (k − 9.5)Δt, v_k = v (k − 9.5)/100 for k = 10 .. 109
  double expected = 0.0;
  for (int k = 10; k < 300; ++k)
    expected += dt * v * std::min(1.0, (k - 9.5) / 100.0);
  std::printf("after the ramp: wall at %.15g m (closed form %.15g)\n", s.walls.planes[0].origin.z(),
              expected);
  EXPECT_NEAR(s.walls.planes[0].origin.z(), expected, 1e-15);
  EXPECT_EQ(s.walls.planes[0].velocity, dem::Vec3(0, 0, v));
  EXPECT_NEAR(expected, 240.0 * dt * v, 1e-15);
}

// A wall held until its release (mass 0, PlaneServo::held_until_release): a rectangle side wall
// (normal +x) struck by a sphere stays where it is, to the bit, while it carries the impact; from
// the release at 9.5 Δt it moves along its own plane (y, which a servo wall cannot) with the ramp
// of the test above: 240 Δt v after 300 steps.
TEST(ServoWall, HeldWallRestsUntilItsReleaseAndThenMovesInAnyDirection)
{
  dem::System s;
  const unsigned m = s.add_material({"grain", 1e8, 0.3, 2500.0});
  s.contact.particle = card(-1e5);
  const double dt = 1e-5, v = 0.2;
  s.add_particle(dem::Vec3(radius + 1e-6, 0, 0), radius, m, dem::Vec3(-0.5, 0, 0));
  auto wall = dem::PlaneWall::rectangle(dem::Vec3::Zero(), dem::Vec3::UnitY(), dem::Vec3::UnitZ(),
                                        0.05, 0.05);
  wall.name = "lower half";
  wall.coupling = card(-1e5);
  wall.servo.release_time = 9.5 * dt;
  wall.servo.release_ramp = 100 * dt;
  wall.servo.release_velocity = dem::Vec3(0, v, 0);
  ASSERT_TRUE(wall.servo.held_until_release());
  s.walls.planes.push_back(wall);
  dem::StepperOptions o;
  o.time_step = dt;
  auto stepper = dem::make_stepper(s, o);
  double load = 0.0;
  for (int i = 0; i < 10; ++i)
    {
      stepper->step(1);
      load = std::max(load, std::abs(s.walls.planes[0].force.x()));
      EXPECT_EQ(s.walls.planes[0].origin, dem::Vec3::Zero());
      EXPECT_EQ(s.walls.planes[0].velocity, dem::Vec3::Zero());
    }
  EXPECT_GT(load, 0.0); // the sphere pushed it
  stepper->step(290);
  double expected = 0.0;
  for (int k = 10; k < 300; ++k)
    expected += dt * v * std::min(1.0, (k - 9.5) / 100.0);
  EXPECT_NEAR(s.walls.planes[0].origin.y(), expected, 1e-15);
  EXPECT_EQ(s.walls.planes[0].origin.x(), 0.0);
  EXPECT_EQ(s.walls.planes[0].velocity, dem::Vec3(0, v, 0));
  EXPECT_NEAR(expected, 240.0 * dt * v, 1e-15);
}

// (c) 27 spheres in a box of planes, the top a servo wall at 300 Pa pressing them down, released
// after 4000 steps to move at 1 cm/s (exactly that speed afterwards): a run of N steps equals k
// steps, a checkpoint before the release, a fresh scene restored, and N − k steps, to the last
// bit of the particles and of the servo wall's pose, velocity and load.
TEST(ServoWall, CheckpointRestartsBitwise)
{
  auto make = [](dem::System &s) {
    const unsigned m = s.add_material({"grain", 1e7, 0.3, 2500.0});
    dem::InteractionParameters c = card(-2000.0);
    c.fric = 0.4;
    c.fricr = 0.05;
    s.contact.particle = c;
    const double L = 0.03;
    auto plane = [&](const dem::Vec3 &o, const dem::Vec3 &n) {
      auto w = dem::PlaneWall::infinite(o, n);
      w.coupling = c;
      w.name = "wall " + std::to_string(s.walls.planes.size());
      s.walls.planes.push_back(w);
    };
    plane(dem::Vec3::Zero(), dem::Vec3::UnitX());
    plane(dem::Vec3(L, 0, 0), -dem::Vec3::UnitX());
    plane(dem::Vec3::Zero(), dem::Vec3::UnitY());
    plane(dem::Vec3(0, L, 0), -dem::Vec3::UnitY());
    plane(dem::Vec3::Zero(), dem::Vec3::UnitZ());
    plane(dem::Vec3(0, 0, 0.028), -dem::Vec3::UnitZ()); // 0.6 mm above the top spheres
    s.walls.planes[5].servo.pressure = 300.0;
    s.walls.planes[5].servo.mass = 1e-2;
    s.walls.planes[5].servo.damping = 2.0;
    for (int i : {0, 1, 2, 3})
      s.walls.planes[5].servo.area_planes[i] = i;
    for (int k = 0; k < 3; ++k)
      for (int j = 0; j < 3; ++j)
        for (int i = 0; i < 3; ++i)
          s.add_particle(
              dem::Vec3(0.006 + 0.009 * i + 0.0005 * k, 0.006 + 0.009 * j, 0.005 + 0.009 * k),
              4e-3 * (0.9 + 0.05 * ((i + j + k) % 3)), m);
    dem::StepperOptions o;
    o.time_step_fraction = 0.1;
    o.energy = dem::EnergyTracking::on;
    auto st = dem::make_stepper(s, o);
    // released after 4000 steps: from then on strain-controlled at 1 cm/s downwards
    s.walls.planes[5].servo.release_time = 4000.5 * st->time_step();
    s.walls.planes[5].servo.release_velocity = dem::Vec3(0, 0, -0.01);
    return st;
  };
  const unsigned long n_total = 6000, n_first = 2500;
  dem::System ref;
  auto ref_stepper = make(ref);
  ref_stepper->step(5000);
  const double z_5000 = ref.walls.planes[5].origin.z();
  ref_stepper->step(n_total - 5000);
  // after the release the wall moves at the release velocity: Δz = −0.01 m/s × 1000 Δt
  EXPECT_EQ(ref.walls.planes[5].velocity, dem::Vec3(0, 0, -0.01));
  EXPECT_NEAR(ref.walls.planes[5].origin.z() - z_5000, -0.01 * 1000 * ref_stepper->time_step(),
              1e-15);
  ASSERT_GT(ref_stepper->n_contacts(), 0u);
  ASSERT_GT(ref.walls.planes[5].force.z(), 0.0) << "the servo wall must touch the particles";

  const demfem_test::UniqueDir dir;
  const std::string path = (dir / "servo.cp").string();
  dem::System first;
  auto first_stepper = make(first);
  first_stepper->step(n_first);
  ASSERT_NE(first.walls.planes[5].velocity.z(), 0.0) << "the wall must be moving at the checkpoint";
  dem::write_checkpoint(path, first, *first_stepper);
  dem::System restored;
  auto restored_stepper = make(restored);
  dem::read_checkpoint(path, restored, *restored_stepper);
  restored_stepper->step(n_total - n_first);
  for (dem::Index i = 0; i < ref.particles.n_particles(); ++i)
    {
      EXPECT_TRUE(same_bits(ref.particles.position[i], restored.particles.position[i])) << i;
      EXPECT_TRUE(same_bits(ref.particles.velocity[i], restored.particles.velocity[i])) << i;
    }
  const dem::PlaneWall &a = ref.walls.planes[5], &b = restored.walls.planes[5];
  EXPECT_TRUE(same_bits(a.origin, b.origin));
  EXPECT_TRUE(same_bits(a.velocity, b.velocity));
  EXPECT_TRUE(same_bits(a.force, b.force));
  std::printf("servo wall after %lu steps: z = %.9g m, load %.6g N (p A = %.6g N)\n", n_total,
              a.origin.z(), a.force.z(), 300.0 * ref.walls.servo_area(5));

  // another servo pressure is another scene: refused by the fingerprint, naming the entry
  dem::System other;
  auto other_stepper = make(other);
  other.walls.planes[5].servo.pressure = 400.0;
  try
    {
      dem::read_checkpoint(path, other, *other_stepper);
      ADD_FAILURE() << "a checkpoint of another servo pressure was accepted";
    }
  catch (const dem::CheckpointError &e)
    {
      EXPECT_NE(std::string(e.what()).find("Servo/Pressure"), std::string::npos) << e.what();
    }
}

// Bad servo parameters are refused when the stepper is made, naming the parameter and range.
TEST(ServoWall, BadParametersAreRefused)
{
  auto refused = [](auto modify, const std::string &expected) {
    dem::System s;
    auto st = sphere_under_servo(s, dem::NormalModel::linear_lsdyna, 1e4, 1e-3, 1.0, 0.0, 0.1);
    modify(s.walls.planes[1]);
    try
      {
        dem::make_stepper(s);
        ADD_FAILURE() << "accepted; expected a refusal naming " << expected;
      }
    catch (const dem::InvalidParameter &e)
      {
        EXPECT_NE(std::string(e.what()).find(expected), std::string::npos) << e.what();
      }
  };
  refused([](dem::PlaneWall &w) { w.servo.mass = -1.0; }, "servo mass");
  refused([](dem::PlaneWall &w) { w.servo.pressure = -5.0; }, "servo pressure");
  refused([](dem::PlaneWall &w) { w.servo.damping = -1.0; }, "servo damping");
  refused([](dem::PlaneWall &w) { w.servo.area = 0.0; }, "servo area");
  refused([](dem::PlaneWall &w) { w.servo.area_planes[0] = 7; }, "servo area plane");
  refused([](dem::PlaneWall &w) { w.angular_velocity = dem::Vec3(0, 1, 0); }, "angular velocity");
  refused([](dem::PlaneWall &w) { w.velocity = dem::Vec3(1, 0, 0); }, "servo velocity");
  refused([](dem::PlaneWall &w) { w.servo.release_time = -1.0; }, "servo release time");
  refused([](dem::PlaneWall &w) { w.servo.release_ramp = -1.0; }, "servo release ramp");
  // held until its release (mass 0): no velocity of its own, a sound ramp
  auto held = [](dem::PlaneWall &w) {
    w.servo = dem::PlaneServo{};
    w.servo.release_time = 1.0;
  };
  refused([&](dem::PlaneWall &w) { held(w); w.velocity = dem::Vec3(0, 0, -1); },
          "held until its release, with a velocity of its own");
  refused([&](dem::PlaneWall &w) { held(w); w.servo.release_ramp = -1.0; },
          "held until its release, release ramp");
  refused([&](dem::PlaneWall &w) { held(w); w.servo.pressure = 5.0; }, "servo mass");
}
