// Load mapping: a force f at local coordinates (ξ, η) of a face becomes nodal loads N_i·f whose sum
// is f to round-off (partition of unity), for triangles and bilinear quads, planar and warped; the
// shape values interpolate the face point; the traction field per face carries the total nodal
// load exactly; a uniform pressure p on a flat plate comes back as p on every face.
#include <coupling/load_mapping.h>
#include <coupling/prescribed_motion_plugin.h>

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

namespace
{
  using coupling::SurfaceFace;
  using dem::Vec3;

  /// A warped quad and a triangle sharing nodes 1 and 2.
  struct Patch
  {
    std::vector<Vec3> x{Vec3(0, 0, 0), Vec3(1.2, 0.1, 0.05), Vec3(1.0, 0.9, -0.1),
                        Vec3(-0.1, 1.0, 0.2), Vec3(2.0, 0.5, 0.1)};
    std::vector<SurfaceFace> faces{{{0, 1, 2, 3}, 4, 10}, {{1, 4, 2, 0}, 3, 11}};
  };
} // namespace

// Σ_i N_i f = f: checked for 1000 random forces of magnitude up to 1e3 N at random points of both
// faces; tolerance 1e-12 relative (a handful of additions of O(1) shape values).
TEST(LoadMapping, NodalLoadsSumToTheForce)
{
  const Patch p;
  std::mt19937_64 rng(42);
  std::uniform_real_distribution<double> u(0.0, 1.0), f(-1e3, 1e3);
  std::vector<Vec3> loads(p.x.size(), Vec3::Zero());
  Vec3 total = Vec3::Zero();
  for (int k = 0; k < 1000; ++k)
    {
      const SurfaceFace &face = p.faces[k % 2];
      double xi = u(rng), eta = u(rng);
      if (face.n_nodes == 3 && xi + eta > 1.0)
        {
          xi = 1.0 - xi;
          eta = 1.0 - eta;
        }
      const Vec3 force(f(rng), f(rng), f(rng));
      std::vector<Vec3> one(p.x.size(), Vec3::Zero());
      coupling::distribute_load(face, coupling::shape_values(face.n_nodes, xi, eta), force, one);
      EXPECT_LE((coupling::total_load(one) - force).norm(), 1e-12 * force.norm());
      coupling::distribute_load(face, coupling::shape_values(face.n_nodes, xi, eta), force, loads);
      total += force;
    }
  EXPECT_LE((coupling::total_load(loads) - total).norm(), 1e-12 * 1e3 * 1000);
}

// The shape values reproduce the nodes at the corners and interpolate linearly along edges; they
// sum to 1 (1e-15).
TEST(LoadMapping, ShapeValuesInterpolate)
{
  const Patch p;
  const SurfaceFace &q = p.faces[0];
  EXPECT_LE((coupling::face_point(q, p.x, 0, 0) - p.x[0]).norm(), 1e-15);
  EXPECT_LE((coupling::face_point(q, p.x, 1, 0) - p.x[1]).norm(), 1e-15);
  EXPECT_LE((coupling::face_point(q, p.x, 1, 1) - p.x[2]).norm(), 1e-15);
  EXPECT_LE((coupling::face_point(q, p.x, 0, 1) - p.x[3]).norm(), 1e-15);
  EXPECT_LE((coupling::face_point(q, p.x, 0.25, 0) - (0.75 * p.x[0] + 0.25 * p.x[1])).norm(),
            1e-15);
  const SurfaceFace &t = p.faces[1];
  EXPECT_LE((coupling::face_point(t, p.x, 1, 0) - p.x[4]).norm(), 1e-15);
  EXPECT_LE((coupling::face_point(t, p.x, 0, 1) - p.x[2]).norm(), 1e-15);
  for (const unsigned int n : {3u, 4u})
    {
      const auto s = coupling::shape_values(n, 0.3, 0.6);
      EXPECT_NEAR(s[0] + s[1] + s[2] + s[3], 1.0, 1e-15);
    }
}

// Areas: a unit square quad and a right triangle exactly; a planar parallelogram quad exactly
// (|x_ξ × x_η| is then constant); ∫ N_i dA sums to the area (1e-14).
TEST(LoadMapping, FaceAreas)
{
  const std::vector<Vec3> x{Vec3(0, 0, 0), Vec3(2, 0, 0), Vec3(3, 1, 0), Vec3(1, 1, 0)};
  const SurfaceFace par{{0, 1, 2, 3}, 4, 0}, tri{{0, 1, 3, 0}, 3, 1};
  EXPECT_NEAR(coupling::face_area(par, x), 2.0, 1e-14);
  EXPECT_NEAR(coupling::face_area(tri, x), 1.0, 1e-14);
  const Patch p;
  for (const SurfaceFace &f : p.faces)
    {
      const auto a = coupling::face_node_areas(f, p.x);
      EXPECT_NEAR(a[0] + a[1] + a[2] + a[3], coupling::face_area(f, p.x), 1e-14);
    }
}

// Traction field: for arbitrary nodal loads on a warped patch Σ_f t_f A_f = Σ_i f_i (1e-12
// relative); a uniform pressure p = 250 Pa on a flat 2 m × 1 m plate (triangles and quads), put on
// the nodes consistently (f_i = p A_i n), comes back as t_f = p n on every face (1e-12 relative).
TEST(LoadMapping, TractionsCarryTheTotalLoad)
{
  const Patch p;
  const std::vector<Vec3> f{Vec3(1, 2, 3), Vec3(-4, 0.5, 2), Vec3(0, 0, -7), Vec3(3, 3, 3),
                            Vec3(0.1, -0.2, 9)};
  std::vector<Vec3> t(p.faces.size());
  coupling::face_tractions(p.faces, p.x, f, t);
  Vec3 sum = Vec3::Zero();
  for (std::size_t k = 0; k < p.faces.size(); ++k)
    sum += coupling::face_area(p.faces[k], p.x) * t[k];
  EXPECT_LE((sum - coupling::total_load(f)).norm(), 1e-12 * coupling::total_load(f).norm());

  using Meshing = coupling::PrescribedMotionPlugin::Meshing;
  for (const Meshing m : {Meshing::triangles, Meshing::quads})
    {
      const auto plate = coupling::PrescribedMotionPlugin::plane_grid(Vec3(0, 0, 0), Vec3(2, 0, 0),
                                                                      Vec3(0, 1, 0), 8, 5, m);
      const auto &x = plate.positions();
      const auto &faces = plate.face_list();
      std::vector<double> area(x.size());
      coupling::nodal_areas(faces, x, area);
      const double pressure = 250.0;
      std::vector<Vec3> loads(x.size());
      for (std::size_t i = 0; i < x.size(); ++i)
        loads[i] = -pressure * area[i] * Vec3::UnitZ();
      std::vector<Vec3> tr(faces.size());
      coupling::face_tractions(faces, x, loads, tr);
      for (const Vec3 &tf : tr)
        EXPECT_LE((tf + pressure * Vec3::UnitZ()).norm(), 1e-12 * pressure);
    }
}
