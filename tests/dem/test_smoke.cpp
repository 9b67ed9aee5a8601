// A sphere resting on a plane under gravity settles at overlap m g / K_n (static equilibrium of
// eq. 5), within 1e-6 relative, once the damped oscillation has died out.
#include <dem/system/stepper.h>
#include <dem/system/system.h>

#include <gtest/gtest.h>

TEST(Smoke, SphereRestsOnPlaneAtStaticOverlap)
{
  dem::System s;
  const unsigned m = s.add_material({"glass", 1e7, 0.3, 2500.0});
  s.contact.particle.normk = -1000.0; // K_n = 1000 N/m
  s.contact.particle.ndamp = 0.5;
  s.gravity = dem::Vec3(0, 0, -9.81);
  dem::PlaneWall floor = dem::PlaneWall::infinite(dem::Vec3::Zero(), dem::Vec3::UnitZ());
  floor.coupling = s.contact.particle;
  s.walls.planes.push_back(floor);
  const double r = 0.01;
  s.add_particle(dem::Vec3(0, 0, r), r, m);
  auto stepper = dem::make_stepper(s, {});
  stepper->step(20000);
  const double mass = s.particles.mass[0];
  const double overlap = r - s.particles.position[0].z();
  EXPECT_NEAR(overlap, mass * 9.81 / 1000.0, 1e-6 * mass * 9.81 / 1000.0);
  EXPECT_NEAR(s.walls.planes[0].force.z(), -mass * 9.81, 1e-6 * mass * 9.81);
  EXPECT_EQ(stepper->composition(),
            "linear-lsdyna / critical-fraction / none / none / none, 3 DOF");
}
