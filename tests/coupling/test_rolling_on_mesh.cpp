// A sphere rolling across a triangle mesh: the normal force stays m g, one contact at a time.
//
// A sphere of r = 10 mm rests on a 0.2 m × 0.2 m plane grid of 10 × 10 cells, each split along its
// diagonal (every interior vertex is shared by 6 triangles), coupled through the StaggeredScheme
// and a static PrescribedMotionPlugin. It starts at its static overlap m g / K, rolling without
// slip (ω = ẑ × v / r, FRIC = 0.5 against the surface) at 0.2 m/s along (5, −2)/√29 from
// (−0.075, 0.03) for 0.75 s: the path crosses a horizontal, a vertical or a diagonal edge every
// 8 mm on average (18 crossings) and passes exactly over the interior vertex (0, 0).
// On a flat mesh the seam resolution leaves one contact wherever the sphere is, with the plane's
// overlap, so the normal force must not jump at an edge or a vertex. Checked at every DEM step:
// |F_n − m g| ≤ 1 % m g (the force the particle exerts on the surface, the sum of the nodal loads),
// exactly one contact, and the nodal loads sum to the surface force (1e-12 relative). The sphere
// must have kept rolling (speed within 1 % of 0.2 m/s), changed face at least 15 times, and its
// contact point must have passed within 2 µm of the vertex.
#include <coupling/load_mapping.h>
#include <coupling/prescribed_motion_plugin.h>
#include <coupling/staggered_scheme.h>

#include <dem/system/stepper.h>
#include <dem/system/system.h>
#include <dem/walls/mesh_wall.h>

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <numbers>

TEST(RollingOnMesh, NormalForceStaysMgAcrossEdgesAndVertices)
{
  using coupling::PrescribedMotionPlugin;
  using dem::Vec3;
  const double r = 0.01, g = 9.81, speed = 0.2;
  dem::System s;
  const dem::Material glass{"glass", 1e8, 0.3, 2500.0};
  s.add_material(glass);
  s.gravity = Vec3(0, 0, -g);
  dem::InteractionParameters surface;
  surface.ndamp = 0.3;
  surface.tdamp = 0.3;
  surface.fric = 0.5;
  const double mass = 4.0 / 3.0 * std::numbers::pi * r * r * r * glass.density;
  const double k = surface.normk * glass.bulk_modulus() * r; // eq. (5) against a wall
  const Vec3 dir = Vec3(5, -2, 0).normalized();
  const Vec3 v0 = speed * dir;
  const dem::Index slot =
      s.add_particle(Vec3(-0.075, 0.03, r - mass * g / k), r, 0, v0); // at its static overlap
  s.particles.angular_velocity[slot] = Vec3::UnitZ().cross(v0) / r;   // rolling without slip

  auto plate =
      PrescribedMotionPlugin::plane_grid(Vec3(-0.1, -0.1, 0), Vec3(0.2, 0, 0), Vec3(0, 0.2, 0), 10,
                                         10, PrescribedMotionPlugin::Meshing::triangles);
  dem::StepperOptions o;
  o.time_step = 1e-5;
  coupling::StaggeredOptions so;
  so.surface = surface;
  coupling::StaggeredScheme scheme(s, plate, o, so);

  const unsigned long n_steps = 75000; // 0.75 s: 0.15 m of path, to (0.064, −0.026)
  std::vector<dem::MeshContact> contacts;
  unsigned int face = ~0u, face_changes = 0;
  double closest_to_vertex = 1.0;
  double worst = 0.0;
  std::size_t min_contacts = 99, max_contacts = 0;
  double worst_sum = 0.0;
  for (unsigned long n = 0; n < n_steps; ++n)
    {
      scheme.advance(1);
      const dem::MeshWall &wall = scheme.surface();
      worst = std::max(worst, std::abs(-wall.force.z() - mass * g) / (mass * g));
      worst_sum = std::max(worst_sum, (coupling::total_load(wall.node_load) - wall.force).norm() /
                                          wall.force.norm());
      wall.contacts(s.particles.position[0], r, contacts);
      min_contacts = std::min(min_contacts, contacts.size());
      max_contacts = std::max(max_contacts, contacts.size());
      if (!contacts.empty())
        {
          face_changes += contacts[0].face != face;
          face = contacts[0].face;
          closest_to_vertex = std::min(closest_to_vertex, contacts[0].point.norm());
        }
    }
  const Vec3 x = s.particles.position[0], v = s.particles.velocity[0];
  std::printf(
      "rolled to (%.4f, %.4f): largest |F_n − m g| / m g = %.2e, contacts per step %zu..%zu, "
      "%u face changes, closest to the vertex %.1e m, speed %.6f m/s, "
      "largest |ΣL − F|/|F| = %.1e\n",
      x.x(), x.y(), worst, min_contacts, max_contacts, face_changes - 1, closest_to_vertex,
      v.norm(), worst_sum);
  EXPECT_LE(worst, 0.01);
  EXPECT_EQ(min_contacts, 1u);
  EXPECT_EQ(max_contacts, 1u);
  EXPECT_GE(face_changes - 1, 15u);
  EXPECT_LE(closest_to_vertex, 2e-6);
  EXPECT_NEAR(v.norm(), speed, 0.01 * speed);
  EXPECT_GT(x.x(), 0.06) << "the sphere must have rolled the whole path";
  EXPECT_LE(worst_sum, 1e-12);
}
