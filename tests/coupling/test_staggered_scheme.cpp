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
