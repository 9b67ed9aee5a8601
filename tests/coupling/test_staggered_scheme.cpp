// The staggered scheme: sub-step count, the refusal and warning of a structure step beyond the
// coupled stable step (and beyond the structure's own), and the interface energy bookkeeping.
#include <coupling/prescribed_motion_plugin.h>
#include <coupling/staggered_scheme.h>

#include <dem/core/error.h>
#include <dem/system/stepper.h>
#include <dem/system/system.h>
#include <dem/walls/mesh_wall.h>

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <numbers>
#include <string>

namespace
{
  using coupling::PrescribedMotionPlugin;
  using dem::Vec3;

  dem::System resting_sphere()
  {
    dem::System s;
    s.add_material({"glass", 1e8, 0.3, 2500.0});
    s.gravity = Vec3(0, 0, -9.81);
    s.add_particle(Vec3(0.013, 0.004, 0.01), 0.01, 0);
    return s;
  }

  PrescribedMotionPlugin plate()
  {
    return PrescribedMotionPlugin::plane_grid(Vec3(-0.1, -0.1, 0), Vec3(0.2, 0, 0), Vec3(0, 0.2, 0),
                                              10, 10, PrescribedMotionPlugin::Meshing::triangles);
  }
} // namespace

// m = ceil(Δt_s/Δt_d): 3.5 Δt_d gives 4 sub-steps of Δt_s/4; exactly 4 Δt_d gives 4 (a ratio
// within round-off of an integer is that integer); the DEM stepper runs at Δt_s/m. The structure
// time and the DEM time agree after 10 steps (1e-12 relative).
TEST(StaggeredScheme, SubStepCount)
{
  for (const double ratio : {3.5, 4.0, 0.5})
    {
      dem::System s = resting_sphere();
      auto p = plate();
      dem::StepperOptions o;
      o.time_step = 1e-5;
      coupling::StaggeredOptions so;
      so.structure_step = ratio * 1e-5;
      coupling::StaggeredScheme scheme(s, p, o, so);
      const unsigned long m = ratio == 0.5 ? 1 : 4;
      EXPECT_EQ(scheme.n_substeps(), m) << ratio;
      EXPECT_DOUBLE_EQ(scheme.stepper().time_step(), ratio * 1e-5 / double(m));
      scheme.advance(10);
      EXPECT_NEAR(s.time, scheme.time(), 1e-12 * scheme.time());
      EXPECT_NEAR(p.time(), scheme.time(), 1e-12 * scheme.time());
    }
}

// Node masses of 1 g under a contact of K = 8.3e3 N/m: the coupled stable step is about 0.3 ms (the
// hand computation is in test_prescribed_motion); Δt_s = 1 ms is refused with both numbers in the
// message and the system left without the surface; with OverLimit::warn the warning carries the
// same numbers and the scheme runs. A step above the structure's own stable step is refused.
TEST(StaggeredScheme, RefusesOrWarnsBeyondCoupledStableStep)
{
  dem::System s = resting_sphere();
  auto p = plate();
  p.set_node_masses(1e-3);
  const auto limit = coupling::coupled_stable_step(s, p, {}, -1);
  ASSERT_LT(limit.limit, 1e-3);
  coupling::StaggeredOptions so;
  so.structure_step = 1e-3;
  try
    {
      coupling::StaggeredScheme scheme(s, p, {}, so);
      FAIL() << "a structure step beyond the coupled stable step must be refused";
    }
  catch (const dem::InvalidParameter &e)
    {
      const std::string m = e.what();
      std::printf("refused: %s\n", m.c_str());
      EXPECT_NE(m.find("0.001"), std::string::npos) << m;
      char buf[32];
      std::snprintf(buf, sizeof buf, "%.6g", limit.limit);
      EXPECT_NE(m.find(buf), std::string::npos) << m;
    }
  EXPECT_TRUE(s.walls.meshes.empty()) << "a refused coupling leaves the system as it was";

  std::string warning;
  so.over_limit = coupling::OverLimit::warn;
  so.warning = [&](const std::string &w) { warning = w; };
  {
    coupling::StaggeredScheme scheme(s, p, {}, so);
    EXPECT_NE(warning.find("0.001"), std::string::npos) << warning;
    scheme.advance(1);
  }

  dem::System s2 = resting_sphere();
  auto q = plate();
  q.set_stable_time_step(1e-4);
  coupling::StaggeredOptions so2;
  so2.structure_step = 2e-4;
  EXPECT_THROW(coupling::StaggeredScheme(s2, q, {}, so2), dem::InvalidParameter);
  so2.structure_step = 0.0; // the structure's own step
  coupling::StaggeredScheme ok(s2, q, {}, so2);
  EXPECT_DOUBLE_EQ(ok.structure_step(), 1e-4);
}

// Interface energy of a surface lifting a resting sphere at constant acceleration a = 2 m/s²
// (x = x₀ + ½ a t² ẑ, v = a t ẑ, prescribed), NDAMP = 0, no friction, for 0.2 s with Δt_s = 10
// Δt_d:
// - within each step the surface moves as x^n + v^n τ while the structure moves by
//   x^{n+1} − x^n = v^n Δt_s + ½ a Δt_s², so the bookkeeping must give exactly
//   W_particles + W_structure = ½ a Δt_s · I_z, with I_z = Σ_n L̄_z Δt_s the impulse the plugin
//   recorded (1e-9 relative);
// - the error is first order: halving Δt_s halves it (ratio 2 ± 0.05);
// - the particle's energy gain (kinetic + potential + contact elastic) is what the loads took from
//   the structure, −W_structure, to 0.2 % (the sphere rides on an undamped contact oscillation).
TEST(StaggeredScheme, InterfaceEnergyBookkeeping)
{
  const double a = 2.0, t_end = 0.2, dt_d = 1e-5;
  double previous_error = 0.0;
  for (const unsigned long m : {20ul, 10ul})
    {
      dem::System s = resting_sphere();
      const double mass = s.particles.mass[0];
      const double k = 0.01 * s.materials[0].bulk_modulus() * 0.01; // eq. (5), wall, r = 0.01
      s.particles.position[0].z() = 0.01 - mass * 9.81 / k;         // static overlap
      auto p = plate();
      p.set_deformation([=](const Vec3 &x0,
                            const double t) { return Vec3(x0 + 0.5 * a * t * t * Vec3::UnitZ()); },
                        [=](const Vec3 &, const double t) { return Vec3(a * t * Vec3::UnitZ()); });
      dem::StepperOptions o;
      o.time_step = dt_d;
      coupling::StaggeredOptions so;
      so.structure_step = double(m) * dt_d;
      so.surface.ndamp = 0.0;
      coupling::StaggeredScheme scheme(s, p, o, so);
      const double e0 = s.mechanical_energy() + scheme.stepper().contact_elastic_energy();
      scheme.advance(static_cast<unsigned long>(std::llround(t_end / scheme.structure_step())));
      const double e1 = s.mechanical_energy() + scheme.stepper().contact_elastic_energy();
      const auto &e = scheme.energy();
      const double expected = 0.5 * a * scheme.structure_step() * p.impulse().z();
      std::printf("Δt_s = %.0e: W_particles = %.9f J, W_structure = %.9f J, error %.3e J "
                  "(½aΔt_s I_z = %.3e J), particle energy gain %.9f J\n",
                  scheme.structure_step(), e.work_on_particles, e.work_on_structure, e.error(),
                  expected, e1 - e0);
      EXPECT_NEAR(e.error(), expected, 1e-9 * std::abs(expected));
      EXPECT_NEAR(e1 - e0, -e.work_on_structure, 2e-3 * std::abs(e.work_on_structure));
      EXPECT_GT(e.work_on_particles, 0.0);
      if (previous_error != 0.0)
        {
          EXPECT_NEAR(previous_error / e.error(), 2.0, 0.05);
        }
      previous_error = e.error();
    }
}

// Several structures on one scheme: two plates with prescribed accelerations a_A = 2 and
// a_B = −1 m/s², each under a resting sphere. The common structure step is the smaller of the two
// asked for (1e-4 s against 2e-4 s), and each plate keeps its own books: its interface error is
// exactly ½ a_k Δt_s I_z,k of its own impulse (1e-9 relative, as for one plate), its load impulse
// is the impulse its plugin received (1e-12) and closes its sphere's momentum balance
// (to the half sub-step of velocity Verlet), and the sphere above plate A moves exactly as it
// does when plate A is coupled alone (1e-15 m: the other plate's faces are out of its reach).
// A state of two structures does not load into a scheme of one.
TEST(StaggeredScheme, SeveralStructuresShareOneStepAndKeepTheirBooksApart)
{
  const double dt_d = 1e-5, t_end = 0.1;
  const double a[2] = {2.0, -1.0};
  auto accelerated = [](PrescribedMotionPlugin p, const double acc) {
    p.set_deformation([=](const Vec3 &x0, const double t) {
      return Vec3(x0 + 0.5 * acc * t * t * Vec3::UnitZ());
    },
                      [=](const Vec3 &, const double t) { return Vec3(acc * t * Vec3::UnitZ()); });
    return p;
  };
  auto plate_at = [&](const double x, const double acc) {
    return accelerated(PrescribedMotionPlugin::plane_grid(Vec3(x - 0.1, -0.1, 0), Vec3(0.2, 0, 0),
                                                          Vec3(0, 0.2, 0), 10, 10,
                                                          PrescribedMotionPlugin::Meshing::triangles),
                       acc);
  };
  auto spheres = [](const std::vector<double> &xs) {
    dem::System s;
    s.add_material({"glass", 1e8, 0.3, 2500.0});
    s.gravity = Vec3(0, 0, -9.81);
    for (const double x : xs)
      s.add_particle(Vec3(x + 0.013, 0.004, 0.01), 0.01, 0);
    const double k = 0.01 * s.materials[0].bulk_modulus() * 0.01; // eq. (5), wall, r = 0.01
    for (std::size_t i = 0; i < s.particles.n_particles(); ++i)
      s.particles.position[i].z() = 0.01 - s.particles.mass[i] * 9.81 / k; // static overlap
    return s;
  };
  dem::StepperOptions o;
  o.time_step = dt_d;
  std::vector<coupling::StaggeredOptions> so(2);
  so[0].structure_step = 2e-4;
  so[1].structure_step = 1e-4;
  for (auto &x : so)
    x.surface.ndamp = 0.0;
  so[0].surface_name = "A";
  so[1].surface_name = "B";

  dem::System s = spheres({0.0, 1.0});
  PrescribedMotionPlugin pa = plate_at(0.0, a[0]), pb = plate_at(1.0, a[1]);
  std::vector<coupling::StructurePlugin *> plugins = {&pa, &pb};
  coupling::StaggeredScheme scheme(s, plugins, o, so);
  ASSERT_EQ(scheme.n_structures(), 2u);
  EXPECT_EQ(scheme.structure_step(), 1e-4);
  EXPECT_EQ(scheme.n_substeps(), 10u);
  EXPECT_EQ(s.walls.meshes.size(), 2u);
  EXPECT_EQ(scheme.surface(1).name, "B");
  const auto n = static_cast<unsigned long>(std::llround(t_end / scheme.structure_step()));
  scheme.advance(n);
  const PrescribedMotionPlugin *p[2] = {&pa, &pb};
  for (std::size_t k = 0; k < 2; ++k)
    {
      const double expected = 0.5 * a[k] * scheme.structure_step() * p[k]->impulse().z();
      std::printf("plate %zu: a = %+.1f m/s², I_z = %.9f N s, interface error %.6e J "
                  "(½aΔt_s I_z = %.6e J)\n",
                  k, a[k], p[k]->impulse().z(), scheme.energy(k).error(), expected);
      EXPECT_NEAR(scheme.energy(k).error(), expected, 1e-9 * std::abs(expected));
      EXPECT_NEAR((scheme.load_impulse(k) - p[k]->impulse()).norm(), 0.0,
                  1e-12 * p[k]->impulse().norm());
      // the sphere's momentum balance: what it received from its plate is its momentum plus
      // what gravity took, m v_z + m g t, and the plate received the opposite; the velocity of
      // velocity Verlet is (F_end − F_0) Δt_d / 2 away from the sum of the sub-steps' forces,
      // and the contact force swings between m g and m (g + 2 a_k) after the sudden start
      const double m = s.particles.mass[k];
      EXPECT_NEAR(p[k]->impulse().z(), -(m * s.particles.velocity[k].z() + m * 9.81 * s.time),
                  m * (9.81 + 2.0 * std::abs(a[k])) * dt_d);
      // riding its plate, the sphere needs m (g + a_k) t (1 %: its oscillation about that)
      EXPECT_NEAR(p[k]->impulse().z(), -m * (9.81 + a[k]) * t_end, 1e-2 * m * 9.81 * t_end);
    }

  // plate A coupled alone, at the same common step
  dem::System alone = spheres({0.0});
  PrescribedMotionPlugin qa = plate_at(0.0, a[0]);
  coupling::StaggeredOptions one = so[0];
  one.structure_step = 1e-4;
  coupling::StaggeredScheme single(alone, qa, o, one);
  single.advance(n);
  EXPECT_NEAR((alone.particles.position[0] - s.particles.position[0]).norm(), 0.0, 1e-15);
  EXPECT_NEAR(single.energy().error(), scheme.energy(0).error(),
              1e-12 * std::abs(single.energy().error()));

  // checkpoints: the two-structure state restores into a fresh two-structure scheme, not a
  // single one
  const std::string state = scheme.save_state();
  try
    {
      single.load_state(state);
      ADD_FAILURE() << "a state of two structures was loaded into a scheme of one";
    }
  catch (const dem::InvalidParameter &e)
    {
      EXPECT_NE(std::string(e.what()).find("it holds 2 structures, this scheme couples 1"),
                std::string::npos)
          << e.what();
    }
  dem::System s2 = spheres({0.0, 1.0});
  PrescribedMotionPlugin ra = plate_at(0.0, a[0]), rb = plate_at(1.0, a[1]);
  std::vector<coupling::StructurePlugin *> again = {&ra, &rb};
  coupling::StaggeredScheme restored(s2, again, o, so);
  restored.load_state(state);
  for (std::size_t k = 0; k < 2; ++k)
    {
      EXPECT_EQ(restored.energy(k).error(), scheme.energy(k).error());
      EXPECT_EQ(restored.load_impulse(k), scheme.load_impulse(k));
    }
  EXPECT_EQ(restored.n_steps(), scheme.n_steps());

  // one options entry per plugin
  dem::System s3 = spheres({0.0});
  EXPECT_THROW(coupling::StaggeredScheme(s3, plugins, o, std::span(so).first(1)),
               dem::InvalidParameter);
  EXPECT_TRUE(s3.walls.meshes.empty()); // a refused scheme leaves the System as it was
}
