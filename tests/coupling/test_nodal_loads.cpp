// The nodal loads the DEM reports sum to the total contact force.
//
// 30 spheres (r = 8 … 12 mm, apart from each other) are dropped with random horizontal
// velocities onto a conforming mixed surface — bilinear quads on x < 0, triangles on x > 0, one
// slightly warped — and some land on face interiors, edges and the vertices of the seam between
// the two halves. At every DEM step:
// - Σ_i L_i = F_wall, the surface's total force (1e-12 relative; a sum of N_i·f with Σ N_i = 1);
// - F_wall = −Σ_p (F_p − m_p g): Newton's third law against the force on the particles, which
//   touch nothing else (1e-12 relative of the total weight);
// and per structure step of 3 sub-steps the averaged load the plugin receives is the average of the
// three sub-steps' surface forces (1e-12 relative).
#include <coupling/load_mapping.h>
#include <coupling/prescribed_motion_plugin.h>
#include <coupling/staggered_scheme.h>

#include <dem/system/stepper.h>
#include <dem/system/system.h>
#include <dem/walls/mesh_wall.h>

#include <gtest/gtest.h>

#include <cstdio>
#include <random>
#include <vector>

namespace
{
  using coupling::SurfaceFace;
  using dem::Vec3;

  /// 12 × 12 cells over [−0.12, 0.12]²: quads for x < 0, two triangles per cell for x > 0,
  /// nodes shared along x = 0; the node at (0.06, 0.06) is lifted by 2 mm (a warped quad would
  /// be on the other side; this warps the triangles around it).
  coupling::PrescribedMotionPlugin mixed_surface()
  {
    const int n = 12;
    const double h = 0.02, x0 = -0.12;
    std::vector<Vec3> x;
    for (int j = 0; j <= n; ++j)
      for (int i = 0; i <= n; ++i)
        x.emplace_back(x0 + i * h, x0 + j * h, 0.0);
    auto node = [&](const int i, const int j) { return std::uint32_t(j * (n + 1) + i); };
    x[node(9, 9)].z() = 0.002;
    x[node(3, 3)].z() = -0.002; // warps four quads
    std::vector<SurfaceFace> faces;
    std::int64_t id = 0;
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i)
        {
          const auto a = node(i, j), b = node(i + 1, j), c = node(i + 1, j + 1), d = node(i, j + 1);
          if (i < n / 2)
            faces.push_back({{a, b, c, d}, 4, id++});
          else
            {
              faces.push_back({{a, b, c, 0}, 3, id++});
              faces.push_back({{a, c, d, 0}, 3, id++});
            }
        }
    return coupling::PrescribedMotionPlugin(std::move(x), std::move(faces));
  }
} // namespace

TEST(NodalLoads, SumEqualsTotalContactForce)
{
  dem::System s;
  s.add_material({"glass", 1e8, 0.3, 2500.0});
  s.gravity = Vec3(0, 0, -9.81);
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  // a 6 × 5 lattice of drop points 40 mm apart, some exactly over seam nodes and edges
  for (int j = 0; j < 5; ++j)
    for (int i = 0; i < 6; ++i)
      {
        const double r = 0.01 + 0.002 * u(rng);
        const Vec3 x(-0.1 + 0.04 * i, -0.08 + 0.04 * j, r + 0.002 + 0.002 * (i % 3));
        s.add_particle(j == 2 ? Vec3(x.x(), 0.0, x.z()) : x, r, 0,
                       Vec3(0.2 * u(rng), 0.2 * u(rng), -0.5));
      }
  s.particles.position[0].x() = 0.0; // over the seam node (0, −0.08)
  double weight = 0.0;
  for (const double m : s.particles.mass)
    weight += m * 9.81;

  auto surface = mixed_surface();
  dem::StepperOptions o;
  o.time_step = 2e-5;
  coupling::StaggeredOptions so;
  so.surface.ndamp = 0.2;
  so.surface.fric = 0.4;
  so.structure_step = 6e-5;
  coupling::StaggeredScheme scheme(s, surface, o, so);
  ASSERT_EQ(scheme.n_substeps(), 3u);
  // the scheme's own sub-steps, driven by hand to see every one: one structure step at a time
  double worst_sum = 0.0, worst_newton = 0.0, worst_average = 0.0, largest = 0.0;
  std::size_t max_touching = 0;
  for (int n = 0; n < 1000; ++n) // 60 ms: impacts, bounces, sliding
    {
      const dem::MeshWall &wall = scheme.surface();
      scheme.advance(1);
      // the last sub-step's state
      const Vec3 sum = coupling::total_load(wall.node_load);
      worst_sum =
          std::max(worst_sum, (sum - wall.force).norm() / std::max(wall.force.norm(), 1e-300));
      Vec3 on_particles = Vec3::Zero();
      std::size_t touching = 0;
      std::vector<dem::MeshContact> c;
      for (dem::Index p = 0; p < s.particles.n_particles(); ++p)
        {
          on_particles += s.particles.force[p] - s.particles.mass[p] * s.gravity;
          wall.contacts(s.particles.position[p], s.particles.radius[p], c);
          touching += !c.empty();
        }
      max_touching = std::max(max_touching, touching);
      worst_newton = std::max(worst_newton, (wall.force + on_particles).norm() / weight);
      largest = std::max(largest, wall.force.norm());
      // the plugin got the average of the three sub-steps (the last one is wall.force)
      worst_average =
          std::max(worst_average,
                   (coupling::total_load(surface.loads()) - scheme.total_average_load()).norm() /
                       std::max(scheme.total_average_load().norm(), 1e-300));
    }
  std::printf("largest surface force %.3f N (weight %.3f N), up to %zu spheres touching: "
              "|ΣL − F|/|F| ≤ %.1e, |F + Σf_p|/W ≤ %.1e\n",
              largest, weight, max_touching, worst_sum, worst_newton);
  EXPECT_GE(max_touching, 15u);
  EXPECT_LE(worst_sum, 1e-12);
  EXPECT_LE(worst_newton, 1e-12);
  EXPECT_LE(worst_average, 1e-12);
}

// The average itself: with m = 3, L̄ = (L¹ + L² + L³)/3, checked against the surface forces of
// each sub-step collected by running the same scene with Δt_s = Δt_d (1e-12 relative).
TEST(NodalLoads, AverageOverSubSteps)
{
  auto make = [] {
    dem::System s;
    s.add_material({"glass", 1e8, 0.3, 2500.0});
    s.gravity = Vec3(0, 0, -9.81);
    s.add_particle(Vec3(0.013, 0.004, 0.0099), 0.01, 0, Vec3(0.1, 0, -0.3));
    return s;
  };
  dem::StepperOptions o;
  o.time_step = 2e-5;
  dem::System a = make(), b = make();
  auto plate_a = mixed_surface(), plate_b = mixed_surface();
  coupling::StaggeredOptions so;
  so.structure_step = 6e-5;
  coupling::StaggeredScheme three(a, plate_a, o, so);
  so.structure_step = 2e-5;
  coupling::StaggeredScheme one(b, plate_b, o, so);
  double worst = 0.0;
  for (int n = 0; n < 200; ++n)
    {
      three.advance(1);
      Vec3 sum = Vec3::Zero();
      for (int k = 0; k < 3; ++k)
        {
          one.advance(1);
          sum += one.total_average_load();
        }
      worst = std::max(worst, (three.total_average_load() - sum / 3.0).norm() /
                                  std::max(sum.norm() / 3.0, 1e-300));
    }
  EXPECT_LE(worst, 1e-12);
}
