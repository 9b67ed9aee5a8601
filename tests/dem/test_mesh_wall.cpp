// Mesh walls: closest points on triangles and bilinear quads against hand computations and a
// brute-force sampling; seam resolution on flat, thin, concave and convex surfaces (one physical
// contact counts once, the force has no jump and derives from a potential); the broad phase
// against all faces; rigid motion; validation; the STL reader.
#include <dem/core/error.h>
#include <dem/walls/mesh_wall.h>
#include <dem/walls/stl_reader.h>

#include <gtest/gtest.h>

#include "common/unique_dir.h"

#include <Eigen/Geometry>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <random>
#include <string>
#include <vector>

namespace
{
  using dem::Vec3;

  void expect_vec_near(const Vec3 &a, const Vec3 &b, const double tol)
  {
    EXPECT_NEAR(a.x(), b.x(), tol);
    EXPECT_NEAR(a.y(), b.y(), tol);
    EXPECT_NEAR(a.z(), b.z(), tol);
  }

  /// Σ N_i x_i over the nodes of the contact's face.
  Vec3 interpolate(const dem::MeshWall &w, const dem::MeshContact &c)
  {
    Vec3 x = Vec3::Zero();
    const dem::MeshFace &f = w.faces[c.face];
    for (unsigned int k = 0; k < f.n_nodes; ++k)
      x += c.shape[k] * w.node_position[f.nodes[k]];
    return x;
  }

  double shape_sum(const dem::MeshContact &c)
  {
    return c.shape[0] + c.shape[1] + c.shape[2] + c.shape[3];
  }

  dem::MeshFace tri(const std::uint32_t a, const std::uint32_t b, const std::uint32_t c)
  {
    dem::MeshFace f;
    f.nodes = {a, b, c, 0};
    f.n_nodes = 3;
    return f;
  }

  dem::MeshFace quad(const std::uint32_t a, const std::uint32_t b, const std::uint32_t c,
                     const std::uint32_t d)
  {
    dem::MeshFace f;
    f.nodes = {a, b, c, d};
    f.n_nodes = 4;
    return f;
  }

  enum class Pattern
  {
    diagonal,    ///< every square split along the same diagonal: interior vertices of 6 triangles
    union_jack,  ///< alternating diagonals: vertices of 4 and of 8 triangles
    quads        ///< bilinear quads
  };

  /// A flat n × n mesh of the unit square in the (u, v) plane; interior nodes moved in the
  /// plane by up to `jitter` of a cell (irregular, non-affine quads).
  struct FlatMesh
  {
    std::vector<Eigen::Vector2d> uv;
    std::vector<dem::MeshFace> faces;
  };

  FlatMesh flat_mesh(const unsigned int n, const Pattern pattern, const double jitter,
                     std::mt19937 &rng)
  {
    FlatMesh m;
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    const double h = 1.0 / n;
    for (unsigned int j = 0; j <= n; ++j)
      for (unsigned int i = 0; i <= n; ++i)
        {
          Eigen::Vector2d p(i * h, j * h);
          if (i > 0 && i < n && j > 0 && j < n)
            p += jitter * h * Eigen::Vector2d(u(rng), u(rng));
          m.uv.push_back(p);
        }
    auto id = [n](const unsigned int i, const unsigned int j) { return j * (n + 1) + i; };
    for (unsigned int j = 0; j < n; ++j)
      for (unsigned int i = 0; i < n; ++i)
        {
          const std::uint32_t a = id(i, j), b = id(i + 1, j), c = id(i + 1, j + 1),
                              d = id(i, j + 1);
          if (pattern == Pattern::quads)
            m.faces.push_back(quad(a, b, c, d));
          else if (pattern == Pattern::diagonal || (i + j) % 2 == 0)
            {
              m.faces.push_back(tri(a, b, c));
              m.faces.push_back(tri(a, c, d));
            }
          else
            {
              m.faces.push_back(tri(a, b, d));
              m.faces.push_back(tri(b, c, d));
            }
        }
    return m;
  }

  /// The plane of the tests: tilted and shifted, so that nothing is axis-aligned.
  struct Frame
  {
    Eigen::Matrix3d q = Eigen::AngleAxisd(0.3, Vec3(1, 2, 3).normalized()).toRotationMatrix();
    Vec3 origin = Vec3(0.3, -0.2, 0.5);
    Vec3 map(const Eigen::Vector2d &p, const double h) const
    {
      return origin + q * Vec3(p.x(), p.y(), h);
    }
    Vec3 normal() const { return q.col(2); }
  };

  dem::MeshWall wall_of(const FlatMesh &m, const Frame &frame)
  {
    dem::MeshWall w;
    w.name = "flat";
    for (const Eigen::Vector2d &p : m.uv)
      w.node_position.push_back(frame.map(p, 0.0));
    w.faces = m.faces;
    return w;
  }
} // namespace

// Triangle a = 0, b = (2, 0, 0), c = (0, 1, 0); local (ξ, η) with x = a + ξ(b − a) + η(c − a).
// Interior: the foot. Beyond ab: the foot on ab. Beyond bc (direction (−2, 1)/√5): from b,
// t = ((p − b)·(c − b))/5. Beyond a vertex: the vertex.
TEST(MeshClosestPoint, TriangleInteriorEdgesVertices)
{
  const Vec3 a(0, 0, 0), b(2, 0, 0), c(0, 1, 0);
  const double tol = 1e-15;
  dem::FacePoint fp = dem::closest_point_on_triangle(Vec3(0.5, 0.25, 0.7), a, b, c);
  expect_vec_near(fp.point, Vec3(0.5, 0.25, 0), tol);
  EXPECT_NEAR(fp.xi, 0.25, tol);
  EXPECT_NEAR(fp.eta, 0.25, tol);
  EXPECT_NEAR(fp.distance_squared, 0.49, tol);
  EXPECT_FALSE(fp.on_boundary);
  EXPECT_NEAR(fp.shape[0], 0.5, tol);

  fp = dem::closest_point_on_triangle(Vec3(1, -0.5, 0.3), a, b, c); // beyond ab
  expect_vec_near(fp.point, Vec3(1, 0, 0), tol);
  EXPECT_EQ(fp.eta, 0.0);
  EXPECT_NEAR(fp.xi, 0.5, tol);
  EXPECT_NEAR(fp.distance_squared, 0.25 + 0.09, tol);
  EXPECT_TRUE(fp.on_boundary);

  fp = dem::closest_point_on_triangle(Vec3(1.5, 1.0, 0.0), a, b, c); // beyond bc: t = 0.4
  expect_vec_near(fp.point, Vec3(1.2, 0.4, 0), tol);
  EXPECT_NEAR(fp.xi, 0.6, tol);
  EXPECT_NEAR(fp.eta, 0.4, tol);
  EXPECT_EQ(fp.shape[0], 0.0);
  EXPECT_NEAR(fp.distance_squared, 0.45, tol);

  fp = dem::closest_point_on_triangle(Vec3(-0.3, 0.5, -0.2), a, b, c); // beyond ac
  expect_vec_near(fp.point, Vec3(0, 0.5, 0), tol);
  EXPECT_EQ(fp.xi, 0.0);
  EXPECT_NEAR(fp.eta, 0.5, tol);

  fp = dem::closest_point_on_triangle(Vec3(-1, -1, 0.2), a, b, c);
  expect_vec_near(fp.point, a, tol);
  fp = dem::closest_point_on_triangle(Vec3(3, -0.1, 1), a, b, c);
  expect_vec_near(fp.point, b, tol);
  EXPECT_EQ(fp.shape[1], 1.0);
  fp = dem::closest_point_on_triangle(Vec3(-0.5, 2, 1), a, b, c);
  expect_vec_near(fp.point, c, tol);
  EXPECT_EQ(fp.shape[2], 1.0);
  // on the face itself: distance 0, no NaN
  fp = dem::closest_point_on_triangle(Vec3(0.4, 0.3, 0.0), a, b, c);
  EXPECT_LT(fp.distance_squared, 1e-30);
  EXPECT_TRUE(fp.point.allFinite());
}

// Unit square quad (cyclic nodes): x = (ξ, η, 0); a trapezoid: interior foot, edges, corners.
TEST(MeshClosestPoint, PlanarQuadInteriorEdgesVertices)
{
  const std::array<Vec3, 4> sq = {Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(1, 1, 0), Vec3(0, 1, 0)};
  const double tol = 1e-14;
  dem::FacePoint fp = dem::closest_point_on_quad(Vec3(0.3, 0.6, 0.5), sq);
  EXPECT_NEAR(fp.xi, 0.3, tol);
  EXPECT_NEAR(fp.eta, 0.6, tol);
  EXPECT_NEAR(fp.distance_squared, 0.25, tol);
  EXPECT_NEAR(fp.shape[0], 0.7 * 0.4, tol);
  EXPECT_NEAR(fp.shape[2], 0.3 * 0.6, tol);
  EXPECT_FALSE(fp.on_boundary);
  fp = dem::closest_point_on_quad(Vec3(1.4, 0.25, -0.3), sq); // beyond edge 1 (ξ = 1)
  EXPECT_EQ(fp.xi, 1.0);
  EXPECT_NEAR(fp.eta, 0.25, tol);
  EXPECT_EQ(fp.shape[0], 0.0);
  EXPECT_EQ(fp.shape[3], 0.0);
  EXPECT_NEAR(fp.distance_squared, 0.16 + 0.09, tol);
  EXPECT_TRUE(fp.on_boundary);
  fp = dem::closest_point_on_quad(Vec3(-1, 2, 0.1), sq); // corner 3
  expect_vec_near(fp.point, sq[3], tol);
  EXPECT_EQ(fp.shape[3], 1.0);

  // trapezoid (0,0) (4,0) (3,2) (1,2) in z = 1: the foot of (2.5, 1.5, 3) is inside; bilinear
  // coordinates from x = 2.5: ξ(4 − 2η) + η = 2.5 with η = 0.75 (y = 2η)
  const std::array<Vec3, 4> tr = {Vec3(0, 0, 1), Vec3(4, 0, 1), Vec3(3, 2, 1), Vec3(1, 2, 1)};
  fp = dem::closest_point_on_quad(Vec3(2.5, 1.5, 3), tr);
  expect_vec_near(fp.point, Vec3(2.5, 1.5, 1), tol);
  EXPECT_NEAR(fp.eta, 0.75, tol);
  EXPECT_NEAR(fp.xi, (2.5 - 0.75) / (4 - 1.5), tol);
  EXPECT_NEAR(fp.distance_squared, 4.0, tol);
}

// A warped quad: the closest point equals the minimum of a brute-force sampling (a 201² grid,
// then five zooms by 10 around the best sample) to 1e-8, and is a point of the patch.
TEST(MeshClosestPoint, NonPlanarQuadMatchesBruteForceSampling)
{
  const std::array<Vec3, 4> x = {Vec3(0, 0, 0), Vec3(1, 0, 0.3), Vec3(1.2, 1, -0.2),
                                 Vec3(0, 0.9, 0.25)};
  auto at = [&x](const double s, const double t) {
    return (1 - s) * (1 - t) * x[0] + s * (1 - t) * x[1] + s * t * x[2] + (1 - s) * t * x[3];
  };
  auto brute = [&](const Vec3 &p) {
    double best = 1e300, bs = 0, bt = 0;
    double lo_s = 0, hi_s = 1, lo_t = 0, hi_t = 1;
    for (unsigned int level = 0; level < 6; ++level)
      {
        const unsigned int n = level == 0 ? 200 : 20;
        const double cs = bs, ct = bt;
        if (level > 0)
          {
            const double w = std::pow(0.1, level) * 0.5;
            lo_s = std::max(0.0, cs - w), hi_s = std::min(1.0, cs + w);
            lo_t = std::max(0.0, ct - w), hi_t = std::min(1.0, ct + w);
          }
        for (unsigned int i = 0; i <= n; ++i)
          for (unsigned int j = 0; j <= n; ++j)
            {
              const double s = lo_s + (hi_s - lo_s) * i / n, t = lo_t + (hi_t - lo_t) * j / n;
              const double d = (at(s, t) - p).norm();
              if (d < best)
                best = d, bs = s, bt = t;
            }
      }
    return best;
  };
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-0.4, 1.5), z(-1.0, 1.0);
  for (unsigned int k = 0; k < 200; ++k)
    {
      const Vec3 p(u(rng), u(rng), k < 100 ? 0.3 * z(rng) : 2.0 * z(rng));
      const dem::FacePoint fp = dem::closest_point_on_quad(p, x);
      const double d = std::sqrt(fp.distance_squared);
      EXPECT_NEAR(d, brute(p), 1e-8) << "point " << p.transpose();
      EXPECT_LE(d, brute(p) + 1e-12);
      EXPECT_NEAR(fp.shape[0] + fp.shape[1] + fp.shape[2] + fp.shape[3], 1.0, 1e-15);
      expect_vec_near(fp.point, at(fp.xi, fp.eta), 1e-14);
      EXPECT_GE(fp.xi, 0.0);
      EXPECT_LE(fp.xi, 1.0);
      EXPECT_GE(fp.eta, 0.0);
      EXPECT_LE(fp.eta, 1.0);
    }
}

namespace
{
  /// A reference closest point on a bilinear patch that shares nothing with the library's
  /// search: the exact minimum on each straight edge, and every local minimum of a 101² sampling
  /// of the square polished by a plain (unconstrained, undamped) Newton iteration; the smallest
  /// distance of these. A polished point is kept only inside the square with a zero gradient.
  double reference_quad_distance(const Vec3 &p, const std::array<Vec3, 4> &x)
  {
    auto at = [&x](const double s, const double t) {
      return (1 - s) * (1 - t) * x[0] + s * (1 - t) * x[1] + s * t * x[2] + (1 - s) * t * x[3];
    };
    double best = 1e300;
    for (unsigned int k = 0; k < 4; ++k)
      {
        const Vec3 a = x[k], e = x[(k + 1) % 4] - x[k];
        const double u = std::clamp((p - a).dot(e) / e.squaredNorm(), 0.0, 1.0);
        best = std::min(best, (p - a - u * e).norm());
      }
    const Vec3 b = x[1] - x[0], c = x[3] - x[0], d = x[0] - x[1] + x[2] - x[3];
    constexpr unsigned int n = 100;
    std::vector<double> f((n + 1) * (n + 1));
    for (unsigned int j = 0; j <= n; ++j)
      for (unsigned int i = 0; i <= n; ++i)
        f[j * (n + 1) + i] = (at(double(i) / n, double(j) / n) - p).squaredNorm();
    for (unsigned int j = 0; j <= n; ++j)
      for (unsigned int i = 0; i <= n; ++i)
        {
          bool local_min = true;
          for (int dj = -1; dj <= 1; ++dj)
            for (int di = -1; di <= 1; ++di)
              {
                const int ii = int(i) + di, jj = int(j) + dj;
                if (ii >= 0 && jj >= 0 && ii <= int(n) && jj <= int(n) &&
                    f[jj * (n + 1) + ii] < f[j * (n + 1) + i])
                  local_min = false;
              }
          if (!local_min)
            continue;
          double s = double(i) / n, t = double(j) / n;
          for (unsigned int it = 0; it < 50; ++it)
            {
              const Vec3 xs = b + t * d, xt = c + s * d, r = at(s, t) - p;
              const double g0 = r.dot(xs), g1 = r.dot(xt), h00 = xs.dot(xs), h11 = xt.dot(xt),
                           h01 = xs.dot(xt) + r.dot(d), det = h00 * h11 - h01 * h01;
              s -= (h11 * g0 - h01 * g1) / det;
              t -= (h00 * g1 - h01 * g0) / det;
            }
          const Vec3 r = at(s, t) - p;
          const double g = std::hypot(r.dot(b + t * d), r.dot(c + s * d));
          if (s >= 0 && s <= 1 && t >= 0 && t <= 1 && std::isfinite(g) &&
              g <= 1e-12 * (1.0 + r.norm()) * (b.norm() + c.norm()))
            best = std::min(best, r.norm());
        }
    return best;
  }

  /// A random quad: a unit square sheared, stretched and tapered in its plane by up to
  /// `distortion`, its corners moved out of the plane by up to ±`warp` (rejected while a corner
  /// normal flips: the library refuses such faces).
  std::array<Vec3, 4> random_quad(std::mt19937 &rng, const double distortion, const double warp)
  {
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    for (;;)
      {
        std::array<Vec3, 4> x = {Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(1, 1, 0), Vec3(0, 1, 0)};
        for (Vec3 &e : x)
          e += Vec3(distortion * u(rng), distortion * u(rng), warp * u(rng));
        const Vec3 n0 = (x[1] - x[0]).cross(x[3] - x[0]);
        bool ok = n0.norm() > 1e-3;
        for (unsigned int k = 1; k < 4; ++k)
          ok = ok && (x[(k + 1) % 4] - x[k]).cross(x[(k + 3) % 4] - x[k]).dot(n0) > 1e-3;
        if (ok)
          return x;
      }
  }
} // namespace

// Random warped quads (warps up to 0.5 of the size, in-plane distortion up to 0.25), points over,
// beside and far from them: the distance equals the reference minimum (edges exactly, every
// sampled local minimum polished by Newton) to 1e-12 relative, never below it (it is a point of
// the patch), and the point interpolates its shape functions.
TEST(MeshClosestPoint, WarpedQuadsMatchPolishedSampling)
{
  std::mt19937 rng(2026);
  std::uniform_real_distribution<double> u(-0.5, 1.5), z(-1.0, 1.0), u01(0.0, 1.0);
  unsigned int n = 0;
  for (unsigned int q = 0; q < 120; ++q)
    {
      const double warp = q < 40 ? 1e-3 * u01(rng) : q < 80 ? 0.05 * u01(rng) : 0.5 * u01(rng);
      const std::array<Vec3, 4> x = random_quad(rng, 0.25 * u01(rng), warp);
      for (unsigned int k = 0; k < 25; ++k)
        {
          const Vec3 p(u(rng), u(rng), (k < 15 ? 0.2 : 2.0) * z(rng));
          const dem::FacePoint fp = dem::closest_point_on_quad(p, x);
          const double d = std::sqrt(fp.distance_squared), ref = reference_quad_distance(p, x);
          EXPECT_NEAR(d, ref, 1e-12 * std::max(ref, 1e-3))
            << "quad " << q << " warp " << warp << " point " << p.transpose();
          const Vec3 at = fp.shape[0] * x[0] + fp.shape[1] * x[1] + fp.shape[2] * x[2] +
                          fp.shape[3] * x[3];
          EXPECT_NEAR((at - fp.point).norm(), 0.0, 1e-14);
          EXPECT_NEAR(std::sqrt((p - at).squaredNorm()), d, 1e-14);
          EXPECT_TRUE(fp.xi >= 0.0 && fp.xi <= 1.0 && fp.eta >= 0.0 && fp.eta <= 1.0);
          ++n;
        }
    }
  EXPECT_EQ(n, 3000u);
}

// Random flat convex quads in a tilted plane: the closest point is the orthogonal projection on
// the plane where that falls inside the quad, else the nearest point of its edges, to 1e-13
// (point and distance); the inside/outside flag follows.
TEST(MeshClosestPoint, FlatQuadsMatchThePlanarProjection)
{
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-0.5, 1.5), z(-1.0, 1.0), u01(0.0, 1.0);
  const Frame frame;
  for (unsigned int q = 0; q < 200; ++q)
    {
      const std::array<Vec3, 4> local = random_quad(rng, 0.25 * u01(rng), 0.0);
      std::array<Vec3, 4> x;
      for (unsigned int k = 0; k < 4; ++k)
        x[k] = frame.map(local[k].head<2>(), 0.0);
      const Vec3 n = frame.normal();
      for (unsigned int k = 0; k < 20; ++k)
        {
          const Vec3 p = frame.map(Eigen::Vector2d(u(rng), u(rng)), z(rng));
          const Vec3 foot = p - (p - x[0]).dot(n) * n;
          bool inside = true;
          for (unsigned int e = 0; e < 4; ++e)
            inside = inside && (x[(e + 1) % 4] - x[e]).cross(foot - x[e]).dot(n) > 0.0;
          Vec3 expected = foot;
          if (!inside)
            {
              double best = 1e300;
              for (unsigned int e = 0; e < 4; ++e)
                {
                  const Vec3 a = x[e], v = x[(e + 1) % 4] - x[e];
                  const Vec3 q_e = a + std::clamp((p - a).dot(v) / v.squaredNorm(), 0.0, 1.0) * v;
                  if ((p - q_e).norm() < best)
                    best = (p - q_e).norm(), expected = q_e;
                }
            }
          const dem::FacePoint fp = dem::closest_point_on_quad(p, x);
          expect_vec_near(fp.point, expected, 1e-13);
          EXPECT_NEAR(std::sqrt(fp.distance_squared), (p - expected).norm(), 1e-13);
          EXPECT_EQ(fp.on_boundary, !inside) << "quad " << q << " point " << p.transpose();
        }
    }
}

// A flat tilted square meshed three ways, with irregular nodes: a sphere at any position over it
// — random, exactly over an edge, exactly over a vertex (of 6 triangles, of 4 and 8, of 4
// quads) — has exactly one contact, with the analytic plane's overlap, normal and point. The
// shape values sum to 1 and interpolate the point.
TEST(MeshWall, FlatSurfaceOneContactAnywhere)
{
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  const Frame frame;
  const Vec3 n = frame.normal();
  for (const Pattern pattern : {Pattern::diagonal, Pattern::union_jack, Pattern::quads})
    for (const double r : {0.07, 0.3})
      {
        const FlatMesh m = flat_mesh(8, pattern, 0.2, rng);
        dem::MeshWall w = wall_of(m, frame);
        w.update_broad_phase(0.3);
        std::vector<dem::MeshContact> out;
        unsigned int checked = 0;
        auto check = [&](const Eigen::Vector2d &p, const double h) {
          const Vec3 x = frame.map(p, h);
          SCOPED_TRACE("pattern " + std::to_string(int(pattern)) + " r " + std::to_string(r) +
                       " h " + std::to_string(h));
          w.contacts(x, r, out);
          ASSERT_EQ(out.size(), 1u) << "pattern " << int(pattern) << " r " << r << " at "
                                    << p.transpose() << " h " << h;
          const dem::MeshContact &c = out[0];
          EXPECT_EQ(c.weight, 1);
          EXPECT_NEAR(c.overlap, r - std::abs(h), 1e-12);
          if (h != 0.0)
            expect_vec_near(c.normal, h > 0 ? n : Vec3(-n), 1e-12);
          else
            EXPECT_NEAR(std::abs(c.normal.dot(n)), 1.0, 1e-12);
          expect_vec_near(c.point, frame.map(p, 0.0), 1e-12);
          EXPECT_NEAR(shape_sum(c), 1.0, 1e-14);
          expect_vec_near(interpolate(w, c), c.point, 1e-12);
          EXPECT_EQ(c.effective_radius, r);
          ++checked;
        };
        auto height = [&]() { return (2.0 * u01(rng) - 1.0) * 0.98 * r; };
        // random positions, over the whole square
        for (unsigned int k = 0; k < 400; ++k)
          check(Eigen::Vector2d(u01(rng), u01(rng)), height());
        // exactly over a point of an edge of a random face, and over each interior node
        for (unsigned int k = 0; k < 400; ++k)
          {
            const dem::MeshFace &f = m.faces[rng() % m.faces.size()];
            const unsigned int e = rng() % f.n_nodes;
            const double s = u01(rng);
            check((1 - s) * m.uv[f.nodes[e]] + s * m.uv[f.nodes[(e + 1) % f.n_nodes]], height());
          }
        for (unsigned int j = 1; j < 8; ++j)
          for (unsigned int i = 1; i < 8; ++i)
            check(m.uv[j * 9 + i], height());
        // the centre on the surface: overlap r, a unit normal, no NaN
        check(Eigen::Vector2d(0.41, 0.37), 0.0);
        check(m.uv[4 * 9 + 4], 0.0);
        check(0.5 * (m.uv[4 * 9 + 4] + m.uv[4 * 9 + 5]), 0.0);
        // out of reach: nothing
        w.contacts(frame.map(Eigen::Vector2d(0.5, 0.5), 1.0001 * r), r, out);
        EXPECT_TRUE(out.empty());
        EXPECT_EQ(checked, 400u + 400u + 49u + 3u);
      }
}

// A thin sheet is two-sided: from below the normal points down (towards the centre).
TEST(MeshWall, ThinSheetTouchedFromBothSides)
{
  std::mt19937 rng(2);
  const Frame frame;
  const FlatMesh m = flat_mesh(4, Pattern::diagonal, 0.0, rng);
  dem::MeshWall w = wall_of(m, frame);
  w.update_broad_phase(0.1);
  std::vector<dem::MeshContact> out;
  const double r = 0.1;
  for (const double h : {-0.06, 0.06})
    {
      w.contacts(frame.map(Eigen::Vector2d(0.5, 0.5), h), r, out); // over a vertex of 6
      ASSERT_EQ(out.size(), 1u);
      EXPECT_NEAR(out[0].overlap, 0.04, 1e-14);
      expect_vec_near(out[0].normal, h > 0 ? frame.normal() : Vec3(-frame.normal()), 1e-14);
      w.contacts(frame.map(Eigen::Vector2d(0.3, 0.6), h), r, out); // inside a face
      ASSERT_EQ(out.size(), 1u);
      expect_vec_near(out[0].normal, h > 0 ? frame.normal() : Vec3(-frame.normal()), 1e-14);
    }
  // beyond the sheet's free edge, level with it: the edge pushes sideways
  w.contacts(frame.map(Eigen::Vector2d(1.05, 0.4), 0.0), r, out);
  ASSERT_EQ(out.size(), 1u);
  EXPECT_NEAR(out[0].overlap, 0.05, 1e-14);
  expect_vec_near(out[0].normal, frame.q.col(0), 1e-14);
  // beyond a corner (a boundary vertex shared by two triangles): one contact, from the corner
  w.contacts(frame.map(Eigen::Vector2d(1.03, 1.04), 0.0), r, out);
  ASSERT_EQ(out.size(), 1u);
  EXPECT_NEAR(out[0].overlap, 0.05, 1e-14);
}

namespace
{
  /// Two flat strips meeting along the x axis: face A in direction (0, cos a, sin a), face B in
  /// direction (0, cos b, sin b), each n × n cells of size 1/n, sharing the nodes of the line.
  dem::MeshWall fold(const double a, const double b, const unsigned int n, const bool quads)
  {
    dem::MeshWall w;
    w.name = "fold";
    const Vec3 da(0, std::cos(a), std::sin(a)), db(0, std::cos(b), std::sin(b));
    for (unsigned int j = 0; j <= n; ++j) // j = 0: the shared line
      for (unsigned int i = 0; i <= n; ++i)
        w.node_position.push_back(Vec3(double(i) / n, 0, 0) + double(j) / n * da);
    for (unsigned int j = 1; j <= n; ++j)
      for (unsigned int i = 0; i <= n; ++i)
        w.node_position.push_back(Vec3(double(i) / n, 0, 0) + double(j) / n * db);
    auto na = [n](const unsigned int i, const unsigned int j) { return j * (n + 1) + i; };
    auto nb = [n](const unsigned int i, const unsigned int j) {
      return j == 0 ? i : (n + 1) * (n + 1) + (j - 1) * (n + 1) + i;
    };
    for (unsigned int j = 0; j < n; ++j)
      for (unsigned int i = 0; i < n; ++i)
        for (unsigned int side = 0; side < 2; ++side)
          {
            auto id = [&](unsigned int ii, unsigned int jj) { return side == 0 ? na(ii, jj) : nb(ii, jj); };
            const std::uint32_t p = id(i, j), q = id(i + 1, j), r = id(i + 1, j + 1),
                                s = id(i, j + 1);
            if (quads)
              w.faces.push_back(quad(p, q, r, s));
            else
              {
                w.faces.push_back(tri(p, q, r));
                w.faces.push_back(tri(p, r, s));
              }
          }
    return w;
  }

  /// Σ weight · overlap · normal: the force of a linear spring of unit stiffness.
  Vec3 linear_force(const std::vector<dem::MeshContact> &cs)
  {
    Vec3 f = Vec3::Zero();
    for (const dem::MeshContact &c : cs)
      f += c.weight * c.overlap * c.normal;
    return f;
  }

  /// Σ weight · overlap² / 2: its potential.
  double linear_energy(const std::vector<dem::MeshContact> &cs)
  {
    double e = 0.0;
    for (const dem::MeshContact &c : cs)
      e += 0.5 * c.weight * c.overlap * c.overlap;
    return e;
  }
} // namespace

// A concave 90° valley (floor A along +y, wall B along +z): a sphere in the corner touching both
// with separate patches has two contacts, one per face, each the analytic plane's. Deeper, the
// patches join across the valley line and the line enters with weight −1 (the Euler term that
// keeps the force continuous).
TEST(MeshWall, ConcaveValleyTwoContacts)
{
  for (const bool quads : {false, true})
    {
      dem::MeshWall w = fold(0.0, M_PI / 2, 4, quads);
      w.update_broad_phase(0.2);
      std::vector<dem::MeshContact> out;
      const double r = 0.1;
      for (const double xs : {0.5, 0.25, 0.4, 0.61803})
        {
          w.contacts(Vec3(xs, 0.08, 0.08), r, out);
          ASSERT_EQ(out.size(), 2u) << "quads " << quads << " x " << xs;
          for (const dem::MeshContact &c : out)
            {
              EXPECT_EQ(c.weight, 1);
              EXPECT_NEAR(c.overlap, 0.02, 1e-14);
              EXPECT_TRUE((c.normal - Vec3::UnitY()).norm() < 1e-14 ||
                          (c.normal - Vec3::UnitZ()).norm() < 1e-14);
              expect_vec_near(interpolate(w, c), c.point, 1e-14);
            }
        }
      // joined patches: dist to the line 0.06√2 < r
      w.contacts(Vec3(0.3, 0.06, 0.06), r, out);
      ASSERT_EQ(out.size(), 3u);
      int sum = 0;
      for (const dem::MeshContact &c : out)
        {
          sum += c.weight;
          if (c.weight == -1)
            {
              EXPECT_NEAR(c.overlap, r - 0.06 * std::sqrt(2.0), 1e-14);
              expect_vec_near(c.normal, Vec3(0, 1, 1) / std::sqrt(2.0), 1e-14);
            }
          else
            EXPECT_NEAR(c.overlap, 0.04, 1e-14);
        }
      EXPECT_EQ(sum, 1);
    }
}

// A convex ridge (a roof at ±30°): one contact wherever the sphere is, equal to the analytic
// distance to the two half-planes (face interior, or the ridge line in between).
TEST(MeshWall, ConvexRidgeOneContact)
{
  const double slope = M_PI / 6;
  for (const bool quads : {false, true})
    {
      dem::MeshWall w = fold(-slope, M_PI + slope, 5, quads);
      w.update_broad_phase(0.15);
      std::vector<dem::MeshContact> out;
      const double r = 0.15;
      const Vec3 ta(0, std::cos(slope), -std::sin(slope)), tb(0, -std::cos(slope), -std::sin(slope));
      for (unsigned int k = 0; k <= 400; ++k)
        {
          const double y = -0.15 + 0.3 * k / 400.0;
          const Vec3 x(0.2 + 0.5 * k / 400.0, y, 0.06);
          // analytic: the closest of the two half-planes {s t, s ≥ 0} (s clamped at the ridge)
          const Vec3 qa = std::max(0.0, x.dot(ta)) * ta, qb = std::max(0.0, x.dot(tb)) * tb;
          Vec3 qa_full = qa, qb_full = qb;
          qa_full.x() = qb_full.x() = x.x();
          const Vec3 q = (x - qa_full).norm() < (x - qb_full).norm() ? qa_full : qb_full;
          w.contacts(x, r, out);
          ASSERT_EQ(out.size(), 1u) << "quads " << quads << " y " << y;
          EXPECT_EQ(out[0].weight, 1);
          EXPECT_NEAR(out[0].overlap, r - (x - q).norm(), 1e-13);
          expect_vec_near(out[0].normal, (x - q).normalized(), 1e-12);
          expect_vec_near(interpolate(w, out[0]), out[0].point, 1e-13);
        }
    }
}

// Shallow concave seams — a fold of 6° and a dimple (one node pushed down) — where taking the
// local minima of the distance would count two or six contacts. Rolling the sphere across in
// small steps: the force of a linear spring Σ w δ n has no jump, stays close to the single-face
// force, and is the gradient of its potential (energy change = −force · step, to second order).
TEST(MeshWall, ForceContinuousAcrossConcaveSeams)
{
  std::mt19937 rng(3);
  for (unsigned int variant = 0; variant < 3; ++variant)
    {
      dem::MeshWall w;
      if (variant < 2)
        w = fold(M_PI / 60, M_PI - M_PI / 60, 6, variant == 1); // 6° concave, y < 0 and y > 0
      else
        {
          const FlatMesh m = flat_mesh(6, Pattern::diagonal, 0.0, rng);
          for (const Eigen::Vector2d &p : m.uv)
            w.node_position.push_back(Vec3(p.x(), p.y(), 0.0));
          w.faces = m.faces;
          w.node_position[3 * 7 + 3].z() = -0.003; // the node at (0.5, 0.5)
        }
      w.update_broad_phase(0.1);
      const double r = 0.1, depth = 0.005;
      std::vector<dem::MeshContact> out;
      const unsigned int n_steps = 4000;
      const Vec3 start = variant < 2 ? Vec3(0.43, -0.1, r - depth) : Vec3(0.3, 0.35, r - depth);
      const Vec3 end = variant < 2 ? Vec3(0.57, 0.1, r - depth) : Vec3(0.7, 0.65, r - depth);
      const Vec3 step = (end - start) / n_steps;
      Vec3 f_prev = Vec3::Zero();
      double e_prev = 0.0, max_jump = 0.0, max_energy_error = 0.0;
      unsigned int max_count = 0;
      for (unsigned int k = 0; k <= n_steps; ++k)
        {
          const Vec3 x = start + k * step;
          w.contacts(x, r, out);
          ASSERT_FALSE(out.empty());
          max_count = std::max<unsigned int>(max_count, out.size());
          int sum = 0;
          for (const dem::MeshContact &c : out)
            sum += c.weight;
          EXPECT_EQ(sum, 1) << "variant " << variant << " step " << k;
          const Vec3 f = linear_force(out);
          const double e = linear_energy(out);
          // close to one face's force: δ within 10 % of the depth below the sphere
          EXPECT_GT(f.z(), 0.2 * depth);
          EXPECT_LT(f.norm(), 3.0 * depth);
          if (k > 0)
            {
              max_jump = std::max(max_jump, (f - f_prev).norm());
              // trapezoidal rule: e(k) − e(k−1) = −½(f(k) + f(k−1))·step + O(|step|³ f'')
              max_energy_error =
                std::max(max_energy_error, std::abs(e - e_prev + 0.5 * (f + f_prev).dot(step)));
            }
          f_prev = f;
          e_prev = e;
        }
      std::printf("[ mesh     ] seam %u: up to %u contacts, force step %.2e (path step %.2e), "
                  "energy error %.2e\n",
                  variant, max_count, max_jump, step.norm(), max_energy_error);
      // a jump of one contact would be ~depth = 5e-3; smooth motion changes f by ~|step| = 1e-4
      EXPECT_LT(max_jump, 5.0 * step.norm()) << "variant " << variant;
      EXPECT_LT(max_energy_error, 1e-9) << "variant " << variant;
      EXPECT_GE(max_count, 2u) << "the path crosses the seam";
    }
}

// A closed convex polyhedron (an icosahedron subdivided twice, 320 triangles, vertices of 5 and
// 6): from outside, one contact wherever the sphere is, at the closest point over all faces.
TEST(MeshWall, ConvexPolyhedronOneContactAtTheClosestPoint)
{
  dem::MeshWall w;
  w.name = "icosphere";
  const double g = (1.0 + std::sqrt(5.0)) / 2.0;
  w.node_position = {Vec3(-1, g, 0), Vec3(1, g, 0), Vec3(-1, -g, 0), Vec3(1, -g, 0),
                     Vec3(0, -1, g), Vec3(0, 1, g), Vec3(0, -1, -g), Vec3(0, 1, -g),
                     Vec3(g, 0, -1), Vec3(g, 0, 1), Vec3(-g, 0, -1), Vec3(-g, 0, 1)};
  const int ico[20][3] = {{0, 11, 5}, {0, 5, 1},  {0, 1, 7},   {0, 7, 10}, {0, 10, 11},
                          {1, 5, 9},  {5, 11, 4}, {11, 10, 2}, {10, 7, 6}, {7, 1, 8},
                          {3, 9, 4},  {3, 4, 2},  {3, 2, 6},   {3, 6, 8},  {3, 8, 9},
                          {4, 9, 5},  {2, 4, 11}, {6, 2, 10},  {8, 6, 7},  {9, 8, 1}};
  for (const auto &t : ico)
    w.faces.push_back(tri(t[0], t[1], t[2]));
  for (Vec3 &x : w.node_position)
    x.normalize();
  for (unsigned int level = 0; level < 2; ++level)
    {
      std::vector<dem::MeshFace> refined;
      std::map<std::pair<std::uint32_t, std::uint32_t>, std::uint32_t> mid;
      auto midpoint = [&](std::uint32_t a, std::uint32_t b) {
        const auto key = std::minmax(a, b);
        const auto it = mid.find(key);
        if (it != mid.end())
          return it->second;
        w.node_position.push_back((w.node_position[a] + w.node_position[b]).normalized());
        return mid[key] = static_cast<std::uint32_t>(w.node_position.size() - 1);
      };
      for (const dem::MeshFace &f : w.faces)
        {
          const std::uint32_t a = f.nodes[0], b = f.nodes[1], c = f.nodes[2];
          const std::uint32_t ab = midpoint(a, b), bc = midpoint(b, c), ca = midpoint(c, a);
          refined.push_back(tri(a, ab, ca));
          refined.push_back(tri(b, bc, ab));
          refined.push_back(tri(c, ca, bc));
          refined.push_back(tri(ab, bc, ca));
        }
      w.faces = refined;
    }
  ASSERT_EQ(w.faces.size(), 320u);
  const double r = 0.2;
  w.update_broad_phase(r);
  std::mt19937 rng(6);
  std::normal_distribution<double> gauss;
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  std::vector<dem::MeshContact> out;
  unsigned int touching = 0;
  for (unsigned int k = 0; k < 3000; ++k)
    {
      // outside (the polyhedron is inscribed in the unit sphere); a fifth exactly over nodes
      Vec3 dir(gauss(rng), gauss(rng), gauss(rng));
      if (k % 5 == 0)
        dir = w.node_position[rng() % w.node_position.size()];
      const Vec3 x = (1.0 + 0.999 * r * u01(rng)) * dir.normalized();
      double best = 1e300;
      Vec3 q = Vec3::Zero();
      for (const dem::MeshFace &f : w.faces)
        {
          const dem::FacePoint fp =
            dem::closest_point_on_triangle(x, w.node_position[f.nodes[0]],
                                           w.node_position[f.nodes[1]], w.node_position[f.nodes[2]]);
          if (fp.distance_squared < best)
            best = fp.distance_squared, q = fp.point;
        }
      best = std::sqrt(best);
      w.contacts(x, r, out);
      if (best >= r)
        {
          EXPECT_TRUE(out.empty());
          continue;
        }
      ++touching;
      ASSERT_EQ(out.size(), 1u) << x.transpose();
      EXPECT_EQ(out[0].weight, 1);
      EXPECT_NEAR(out[0].overlap, r - best, 1e-13);
      expect_vec_near(out[0].point, q, 1e-12);
      expect_vec_near(out[0].normal, (x - q).normalized(), 1e-10);
    }
  EXPECT_GT(touching, 2000u);
}

// 10^4 triangles of a wavy surface, then warped quads: the broad phase returns what the same
// narrow phase over all faces returns (a reach larger than the mesh: one cell holds every face),
// for random spheres up to the reach and beyond it.
namespace
{
  /// The mesh variants the flat-region tests run on, built from `m` (variant 1 removes two of its
  /// cells): 0 as it is (a quad mesh with one warped quad), 1 with two holes, 2 bent by 1e-7 along
  /// the node line u = 0.45, 3 with a second coplanar sheet of its own nodes at `sheet(uv)`.
  template <typename Sheet>
  dem::MeshWall flat_variant(FlatMesh &m, const Pattern pattern, const unsigned int variant,
                             const Frame &frame, Sheet sheet)
  {
    if (variant == 1) // holes: two cells removed
      {
        m.faces.erase(m.faces.begin() + 44);
        m.faces.erase(m.faces.begin() + 61);
      }
    dem::MeshWall w = wall_of(m, frame);
    if (variant == 2) // a bend of 1e-7 along the node line u = 0.45 (and beyond it)
      for (std::size_t v = 0; v < m.uv.size(); ++v)
        if (m.uv[v].x() > 0.45)
          w.node_position[v] += 1e-7 * (m.uv[v].x() - 0.45) * frame.normal();
    if (variant == 3) // a second sheet: the same mesh, own nodes, moved in its plane
      {
        const std::uint32_t n0 = static_cast<std::uint32_t>(w.node_position.size());
        for (const Eigen::Vector2d &p : m.uv)
          w.node_position.push_back(frame.map(sheet(p), 0.0));
        for (dem::MeshFace f : m.faces)
          {
            for (unsigned int k = 0; k < f.n_nodes; ++k)
              f.nodes[k] += n0;
            w.faces.push_back(f);
          }
      }
    if (pattern == Pattern::quads && variant == 0) // one warped quad
      w.node_position[5 * 11 + 5] += 0.01 * frame.normal();
    return w;
  }

  /// The contacts of ContactSearch::shortcuts and ContactSearch::full_euler_sum, field for
  /// field (the shortcut is documented to give the full sum's result, not an approximation).
  void expect_same_as_full_sum(const dem::MeshWall &w, const Vec3 &x, const double r)
  {
    std::vector<dem::MeshContact> fast, full;
    w.contacts(x, r, fast, dem::ContactSearch::shortcuts);
    w.contacts(x, r, full, dem::ContactSearch::full_euler_sum);
    ASSERT_EQ(fast.size(), full.size()) << "sphere " << x.transpose() << " r " << r;
    for (std::size_t i = 0; i < fast.size(); ++i)
      {
        EXPECT_EQ(fast[i].face, full[i].face);
        EXPECT_EQ(fast[i].weight, full[i].weight);
        EXPECT_EQ(fast[i].xi, full[i].xi);
        EXPECT_EQ(fast[i].eta, full[i].eta);
        EXPECT_EQ(fast[i].overlap, full[i].overlap);
        EXPECT_EQ(fast[i].effective_radius, full[i].effective_radius);
        for (unsigned int k = 0; k < 4; ++k)
          EXPECT_EQ(fast[i].shape[k], full[i].shape[k]);
        for (unsigned int k = 0; k < 3; ++k)
          {
            EXPECT_EQ(fast[i].point[k], full[i].point[k]);
            EXPECT_EQ(fast[i].normal[k], full[i].normal[k]);
          }
      }
  }
} // namespace

// The flat-region shortcut of a static wall gives the full Euler sum's contacts bit for bit:
// on flat tilted meshes (both triangle patterns, irregular quads) anywhere, over edges and
// vertices, near the boundary and at holes; on two coplanar sheets that overlap (the full sum
// counts both: two contacts); on a mesh bent by 1e-7 along a node line (not flat: the full sum
// near the bend, the shortcut elsewhere); and on a quad mesh with one warped quad.
TEST(MeshWall, FlatShortcutEqualsFullEulerSum)
{
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  const Frame frame;
  unsigned int n_checked = 0, n_two = 0;
  for (const Pattern pattern : {Pattern::diagonal, Pattern::union_jack, Pattern::quads})
    for (unsigned int variant = 0; variant < 4; ++variant)
      {
        FlatMesh m = flat_mesh(10, pattern, 0.2, rng);
        dem::MeshWall w = flat_variant(m, pattern, variant, frame, [](const Eigen::Vector2d &p) {
          return Eigen::Vector2d(p + Eigen::Vector2d(0.013, 0.007)); // shifted whole
        });
        w.update_broad_phase(0.12);
        for (unsigned int k = 0; k < 600; ++k)
          {
            const double r = 0.02 + 0.1 * u01(rng);
            Eigen::Vector2d p(-0.05 + 1.1 * u01(rng), -0.05 + 1.1 * u01(rng));
            if (k % 3 == 1) // over a node or an edge
              {
                const dem::MeshFace &f = m.faces[rng() % m.faces.size()];
                const unsigned int e = rng() % f.n_nodes;
                const double s = k % 2 ? 0.0 : u01(rng);
                p = (1 - s) * m.uv[f.nodes[e]] + s * m.uv[f.nodes[(e + 1) % f.n_nodes]];
              }
            const double h = (2.0 * u01(rng) - 1.0) * 1.05 * r;
            const Vec3 x = frame.map(p, h);
            expect_same_as_full_sum(w, x, r);
            std::vector<dem::MeshContact> out;
            w.contacts(x, r, out);
            if (variant == 3 && out.size() == 2)
              ++n_two;
            ++n_checked;
          }
      }
  EXPECT_EQ(n_checked, 3u * 4u * 600u);
  EXPECT_GT(n_two, 100u); // the overlapping sheets do count twice (225 of 1800 queries there)
}

// A flat region certified about a point stands for the wall within its reach: for spheres
// anywhere in the certified ball (over faces, edges and vertices, touching or not), the plane's
// contact located by the walk is the full Euler sum's one, to 1e-12 (point, normal, overlap; its
// shape functions interpolate the point). The certificate is refused wherever the sum is not one
// plane: near holes and the mesh boundary, at a bend of 1e-7, where a second coplanar sheet
// overlaps, at a warped quad, and for a wall that moves.
TEST(MeshWall, FlatRegionCertificateGivesTheFullSumsContact)
{
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  const Frame frame;
  unsigned int n_certified = 0, n_refused = 0, n_touching = 0, n_compared = 0;
  for (const Pattern pattern : {Pattern::diagonal, Pattern::union_jack, Pattern::quads})
    for (unsigned int variant = 0; variant < 4; ++variant)
      {
        FlatMesh m = flat_mesh(10, pattern, 0.2, rng);
        dem::MeshWall w = flat_variant(m, pattern, variant, frame, [](const Eigen::Vector2d &p) {
          return Eigen::Vector2d(0.5 + 0.5 * p.x() + 0.013, p.y() + 0.007); // over u > 0.5
        });
        w.update_broad_phase(0.12);
        for (unsigned int k = 0; k < 400; ++k)
          {
            const double r = 0.02 + 0.08 * u01(rng), room = 0.03 * u01(rng);
            const double reach = r + room;
            const Eigen::Vector2d p(-0.05 + 1.1 * u01(rng), -0.05 + 1.1 * u01(rng));
            const Vec3 x0 = frame.map(p, (2.0 * u01(rng) - 1.0) * 1.2 * reach);
            dem::FlatRegion region;
            if (!w.certify_flat_region(x0, reach, region))
              {
                ++n_refused;
                continue;
              }
            ++n_certified;
            for (unsigned int q = 0; q < 8; ++q)
              {
                // a point of the ball |y − x0| <= room (q = 0: its centre; q = 1: its rim)
                Vec3 d(u01(rng) - 0.5, u01(rng) - 0.5, u01(rng) - 0.5);
                d *= (q == 0 ? 0.0 : q == 1 ? room : room * u01(rng)) / d.norm();
                const Vec3 y = x0 + d;
                std::vector<dem::MeshContact> full;
                w.contacts(y, r, full, dem::ContactSearch::full_euler_sum);
                dem::MeshContact c;
                const dem::FlatContact found = w.contact_on_flat_region(region, y, r, c);
                ASSERT_NE(found, dem::FlatContact::unresolved) << "y " << y.transpose();
                ++n_compared;
                if (found == dem::FlatContact::none)
                  {
                    EXPECT_TRUE(full.empty()) << "y " << y.transpose() << " r " << r;
                    continue;
                  }
                ++n_touching;
                ASSERT_EQ(full.size(), 1u) << "y " << y.transpose() << " r " << r;
                EXPECT_EQ(full[0].weight, 1);
                EXPECT_EQ(c.weight, 1);
                expect_vec_near(c.point, full[0].point, 1e-12);
                expect_vec_near(c.normal, full[0].normal, 1e-12);
                EXPECT_NEAR(c.overlap, full[0].overlap, 1e-12 * r);
                EXPECT_EQ(c.effective_radius, r);
                expect_vec_near(interpolate(w, c), c.point, 1e-12);
                EXPECT_NEAR(shape_sum(c), 1.0, 1e-12);
              }
          }
        // the certificate holds nowhere near the second sheet, the bend or the warped quad
        std::vector<Eigen::Vector2d> refused_at;
        if (variant == 3)
          refused_at.emplace_back(0.75, 0.5);
        if (variant == 2)
          refused_at.emplace_back(0.46, 0.5);
        if (pattern == Pattern::quads && variant == 0)
          refused_at.emplace_back(0.5, 0.5);
        for (const Eigen::Vector2d &p : refused_at)
          {
            dem::FlatRegion region;
            EXPECT_FALSE(w.certify_flat_region(frame.map(p, 0.01), 0.05, region))
              << "variant " << variant << " at " << p.transpose();
          }
      }
  EXPECT_GT(n_certified, 400u); // 683 of 4800 (heights up to 1.2 reach, the boundary)
  EXPECT_GT(n_refused, 1000u);
  EXPECT_GT(n_touching, 2000u); // 4014 of 5464 compared
  EXPECT_EQ(n_compared, 8u * n_certified);

  // a wall that moves has no flat regions; a region certified before it moved is unresolved
  FlatMesh m = flat_mesh(4, Pattern::diagonal, 0.0, rng);
  dem::MeshWall moving = wall_of(m, frame);
  moving.update_broad_phase(0.12);
  dem::FlatRegion region;
  const Vec3 x = frame.map(Eigen::Vector2d(0.5, 0.5), 0.01);
  ASSERT_TRUE(moving.certify_flat_region(x, 0.05, region));
  moving.velocity = Vec3(0.0, 0.0, 1e-3);
  moving.update_broad_phase(0.12);
  EXPECT_FALSE(moving.certify_flat_region(x, 0.05, region));
  dem::MeshContact c;
  EXPECT_EQ(moving.contact_on_flat_region(region, x, 0.02, c), dem::FlatContact::unresolved);
}

TEST(MeshWall, BroadPhaseMatchesAllFaces)
{
  for (const bool quads : {false, true})
    {
      const unsigned int n = quads ? 60 : 71; // 10082 triangles, 3600 quads
      dem::MeshWall w;
      w.name = "wavy";
      auto height = [](const double x, const double y) {
        return 0.05 * std::sin(9 * x) * std::cos(7 * y);
      };
      std::mt19937 rng(4);
      std::uniform_real_distribution<double> u01(0.0, 1.0);
      for (unsigned int j = 0; j <= n; ++j)
        for (unsigned int i = 0; i <= n; ++i)
          {
            const double x = double(i) / n, y = double(j) / n;
            // quads: random heights make every quad non-planar
            w.node_position.push_back(Vec3(x, y, height(x, y) + (quads ? 0.004 * u01(rng) : 0)));
          }
      for (unsigned int j = 0; j < n; ++j)
        for (unsigned int i = 0; i < n; ++i)
          {
            const std::uint32_t a = j * (n + 1) + i, b = a + 1, c = a + n + 2, d = a + n + 1;
            if (quads)
              w.faces.push_back(quad(a, b, c, d));
            else
              {
                w.faces.push_back(tri(a, b, c));
                w.faces.push_back(tri(a, c, d));
              }
          }
      dem::MeshWall all = w;
      const double reach = 0.03;
      const auto t0 = std::chrono::steady_clock::now();
      const unsigned int n_rebuild = 20;
      for (unsigned int k = 0; k < n_rebuild; ++k)
        w.update_broad_phase(reach);
      const auto t1 = std::chrono::steady_clock::now();
      all.update_broad_phase(10.0);

      std::vector<dem::MeshContact> a, b;
      unsigned int n_contacts = 0, n_queries = 0;
      double query_time = 0.0;
      for (unsigned int k = 0; k < 3000; ++k)
        {
          const double r = k < 2500 ? reach * (0.05 + 0.95 * u01(rng)) : 0.08 * u01(rng) + 1e-3;
          const double x = -0.05 + 1.1 * u01(rng), y = -0.05 + 1.1 * u01(rng);
          const Vec3 p(x, y, height(x, y) + (2 * u01(rng) - 1) * 1.2 * r);
          const auto q0 = std::chrono::steady_clock::now();
          w.contacts(p, r, a);
          query_time += std::chrono::duration<double>(std::chrono::steady_clock::now() - q0).count();
          ++n_queries;
          all.contacts(p, r, b);
          ASSERT_EQ(a.size(), b.size()) << "sphere " << p.transpose() << " r " << r;
          for (std::size_t i = 0; i < a.size(); ++i)
            {
              EXPECT_EQ(a[i].face, b[i].face);
              EXPECT_EQ(a[i].weight, b[i].weight);
              EXPECT_NEAR(a[i].overlap, b[i].overlap, 1e-15);
              expect_vec_near(a[i].point, b[i].point, 1e-15);
              expect_vec_near(a[i].normal, b[i].normal, 1e-15);
            }
          n_contacts += a.size();
          // the sphere cuts a disk out of the surface: the weights add up to its Euler
          // characteristic, 1
          if (!a.empty())
            {
              int sum = 0;
              for (const dem::MeshContact &c : a)
                sum += c.weight;
              EXPECT_EQ(sum, 1) << "sphere " << p.transpose() << " r " << r;
            }
        }
      EXPECT_GT(n_contacts, 1000u);
      std::printf("[ mesh     ] %zu %s: broad phase %.3f ms per rebuild, %.2f us per query "
                  "(%u contacts in %u queries)\n",
                  w.faces.size(), quads ? "quads" : "triangles",
                  1e3 * std::chrono::duration<double>(t1 - t0).count() / n_rebuild,
                  1e6 * query_time / n_queries, n_contacts, n_queries);
    }
}

// The broad phase is refitted, not rebuilt, while the nodes stay within its skin: a deforming
// surface (no prescribed motion, nodes set from outside as the coupling does) and a rigid
// rotating one find bitwise the same contacts as a wall built from scratch at every step (the
// brute-force reference: a fresh grid for the current nodes), rebuild when the nodes leave the
// skin, and a static wall is built once.
TEST(MeshWall, RefitFindsTheSameContactsAsAFreshBuild)
{
  for (const int mode : {0, 1, 2}) // deforming triangles, deforming quads, rigid rotation
    {
      const bool quads = mode == 1;
      const unsigned int n = 24;
      dem::MeshWall w;
      w.name = "sheet";
      for (unsigned int j = 0; j <= n; ++j)
        for (unsigned int i = 0; i <= n; ++i)
          w.node_position.push_back(Vec3(double(i) / n, double(j) / n, 0.0));
      for (unsigned int j = 0; j < n; ++j)
        for (unsigned int i = 0; i < n; ++i)
          {
            const std::uint32_t a = j * (n + 1) + i, b = a + 1, c = a + n + 2, d = a + n + 1;
            if (quads)
              w.faces.push_back(quad(a, b, c, d));
            else
              {
                w.faces.push_back(tri(a, b, c));
                w.faces.push_back(tri(a, c, d));
              }
          }
      const std::vector<Vec3> x0 = w.node_position;
      const double reach = 0.03, dt = 1e-3;
      if (mode == 2)
        {
          w.pivot = Vec3(0.5, 0.5, 0.0);
          w.angular_velocity = Vec3(0.0, 0.0, 2.0); // 2 mm per step at the corners
          w.advance(0.0);
        }
      else
        w.prescribed_motion = false;
      w.update_broad_phase(reach);
      std::mt19937 rng(11 + mode);
      std::uniform_real_distribution<double> u01(0.0, 1.0);
      std::vector<dem::MeshContact> a, b;
      const unsigned int n_steps = 60;
      unsigned int n_contacts = 0;
      for (unsigned int step = 1; step <= n_steps; ++step)
        {
          const double t = step * dt;
          if (mode == 2)
            w.advance(dt);
          else
            // a dimple that deepens to 72 mm, several skins (15 mm) over the run
            for (std::size_t k = 0; k < x0.size(); ++k)
              {
                const Vec3 &p = x0[k];
                const double bump = std::exp(-20.0 * ((p - Vec3(0.5, 0.5, 0)).squaredNorm()));
                w.node_position[k] = p + Vec3(0.02 * t * p.y(), 0.0, -20.0 * t * t * bump);
                w.node_velocity.resize(x0.size());
                w.node_velocity[k] = Vec3(0.02 * p.y(), 0.0, -40.0 * t * bump);
              }
          ASSERT_TRUE(w.broad_phase_needs_update(reach));
          w.update_broad_phase(reach);
          dem::MeshWall fresh;
          fresh.node_position = w.node_position;
          fresh.faces = w.faces;
          fresh.update_broad_phase(reach);
          for (unsigned int q = 0; q < 60; ++q)
            {
              const double r = reach * (0.2 + 0.8 * u01(rng));
              const Vec3 p(u01(rng), u01(rng), -0.03 + 0.05 * u01(rng));
              w.contacts(p, r, a);
              fresh.contacts(p, r, b);
              ASSERT_EQ(a.size(), b.size()) << "step " << step << " sphere " << p.transpose();
              for (std::size_t i = 0; i < a.size(); ++i)
                {
                  EXPECT_EQ(a[i].face, b[i].face);
                  EXPECT_EQ(a[i].weight, b[i].weight);
                  EXPECT_EQ(a[i].overlap, b[i].overlap);
                  EXPECT_EQ(a[i].point, b[i].point);
                  EXPECT_EQ(a[i].normal, b[i].normal);
                }
              n_contacts += a.size();
            }
          // the swept test against the same grid: a point that went from 1 mm above the
          // (rotating, flat) sheet to 1 mm below crossed it; one that stays above did not
          if (mode == 2)
            {
              const Vec3 v(0.0, 0.0, -2.0); // 2 mm in the step
              EXPECT_GE(w.crossed_face(Vec3(0.31, 0.47, -1e-3), v, dt, reach), 0) << step;
              EXPECT_EQ(w.crossed_face(Vec3(0.31, 0.47, 1e-4), v, dt, reach), -1) << step;
            }
        }
      EXPECT_GT(n_contacts, 200u) << mode;
      // refitted most steps, rebuilt when the nodes left the skin (half the reach)
      EXPECT_GT(w.n_broad_phase_builds(), 2u) << mode;
      EXPECT_LT(w.n_broad_phase_builds(), n_steps / 3) << mode;
      std::printf("[ mesh     ] mode %d: %llu builds in %u updates\n", mode,
                  static_cast<unsigned long long>(w.n_broad_phase_builds()), n_steps + 1);
    }

  // a static wall: nothing to update once built
  dem::MeshWall still;
  still.node_position = {Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(0, 1, 0)};
  still.faces = {tri(0, 1, 2)};
  still.advance(0.0);
  EXPECT_TRUE(still.broad_phase_needs_update(0.1));
  still.update_broad_phase(0.1);
  for (unsigned int k = 0; k < 100; ++k)
    {
      still.advance(1e-3);
      EXPECT_FALSE(still.broad_phase_needs_update(0.1));
    }
  EXPECT_TRUE(still.broad_phase_needs_update(0.2)); // a larger reach needs a new grid
  still.mark_nodes_moved();
  EXPECT_TRUE(still.broad_phase_needs_update(0.1));
  EXPECT_EQ(still.n_broad_phase_builds(), 1u);
}

// Rigid motion: advance() rotates about the pivot and translates; node velocities are the rigid
// field, which the shape functions reproduce exactly at a contact; the conveyor velocity adds
// its tangential part only.
TEST(MeshWall, AdvanceAndVelocityAt)
{
  std::mt19937 rng(5);
  const Frame frame;
  dem::MeshWall w = wall_of(flat_mesh(3, Pattern::quads, 0.2, rng), frame);
  w.velocity = Vec3(0.1, -0.2, 0.3);
  w.angular_velocity = Vec3(0.5, 1.0, -2.0);
  w.pivot = Vec3(1, 0, 0);
  const std::vector<Vec3> x0 = w.node_position;
  const double dt = 1e-2;
  w.advance(dt);
  const Eigen::Matrix3d q =
    Eigen::AngleAxisd(w.angular_velocity.norm() * dt, w.angular_velocity.normalized())
      .toRotationMatrix();
  for (std::size_t i = 0; i < x0.size(); ++i)
    {
      expect_vec_near(w.node_position[i], Vec3(1, 0, 0) + q * (x0[i] - Vec3(1, 0, 0)) + dt * w.velocity,
                      1e-15);
      expect_vec_near(w.node_velocity[i],
                      w.velocity + w.angular_velocity.cross(w.node_position[i] - w.pivot), 1e-15);
    }
  expect_vec_near(w.pivot, Vec3(1, 0, 0) + dt * w.velocity, 1e-15);
  w.update_broad_phase(0.2);
  std::vector<dem::MeshContact> out;
  const Vec3 n = q * frame.normal();
  const Vec3 foot = w.node_position[5] * 0.5 + w.node_position[6] * 0.3 + w.node_position[9] * 0.2;
  w.contacts(foot + 0.1 * n, 0.15, out);
  ASSERT_EQ(out.size(), 1u);
  // the rigid field is linear in x, the bilinear interpolation of a linear field on a planar
  // patch is exact
  expect_vec_near(w.velocity_at(out[0]), w.velocity_at(out[0].point), 1e-14);
  w.surface_velocity = Vec3(0.3, 0.4, 0.5);
  const Vec3 vs = w.surface_velocity - w.surface_velocity.dot(n) * n;
  expect_vec_near(w.velocity_at(out[0]), w.WallCommon::velocity_at(out[0].point) + vs, 1e-14);
  // driven from outside: advance() leaves nodes and velocities alone
  w.prescribed_motion = false;
  const std::vector<Vec3> x1 = w.node_position;
  w.advance(dt);
  EXPECT_EQ(w.node_position, x1);
}

TEST(MeshWall, ValidateRejectsBadFaces)
{
  auto base = []() {
    dem::MeshWall w;
    w.name = "bad";
    w.node_position = {Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(1, 1, 0), Vec3(0, 1, 0), Vec3(2, 0, 0)};
    return w;
  };
  auto expect_throw = [](const dem::MeshWall &w, const std::string &part) {
    try
      {
        w.validate();
        ADD_FAILURE() << "no exception, expected '" << part << "'";
      }
    catch (const dem::InvalidParameter &e)
      {
        EXPECT_NE(std::string(e.what()).find(part), std::string::npos) << e.what();
        EXPECT_NE(std::string(e.what()).find("mesh wall 'bad'"), std::string::npos) << e.what();
      }
  };
  dem::MeshWall w = base();
  w.faces = {tri(0, 1, 7)};
  expect_throw(w, "node index 7 is out of range");
  w.faces = {tri(0, 1, 1)};
  expect_throw(w, "appears twice");
  w.faces = {tri(0, 1, 4)}; // collinear
  expect_throw(w, "zero area");
  w.faces = {quad(0, 1, 3, 2)}; // lexicographic order: a bow tie
  expect_throw(w, "cyclic order");
  w.faces = {tri(0, 1, 2)};
  w.faces[0].n_nodes = 5;
  expect_throw(w, "n_nodes = 5");
  w.faces = {quad(0, 1, 2, 3)};
  w.node_velocity.resize(2);
  expect_throw(w, "node_velocity");
  w.node_velocity.clear();
  EXPECT_NO_THROW(w.validate());
  // update_broad_phase validates new faces; contacts() needs it first
  dem::MeshWall fresh = base();
  fresh.faces = {tri(0, 1, 9)};
  std::vector<dem::MeshContact> out;
  EXPECT_THROW(fresh.contacts(Vec3::Zero(), 0.1, out), std::logic_error);
  EXPECT_THROW(fresh.update_broad_phase(0.1), dem::InvalidParameter);
}

namespace
{
  /// A unit cube [0, 1]³ as 12 triangles (36 vertex copies), outward normals.
  std::vector<std::array<Vec3, 3>> cube_triangles()
  {
    std::vector<std::array<Vec3, 3>> t;
    auto face = [&t](const Vec3 &o, const Vec3 &u, const Vec3 &v) {
      t.push_back({o, o + u, o + u + v});
      t.push_back({o, o + u + v, o + v});
    };
    face(Vec3(0, 0, 0), Vec3(0, 1, 0), Vec3(1, 0, 0)); // z = 0
    face(Vec3(0, 0, 1), Vec3(1, 0, 0), Vec3(0, 1, 0)); // z = 1
    face(Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(0, 0, 1)); // y = 0
    face(Vec3(0, 1, 0), Vec3(0, 0, 1), Vec3(1, 0, 0)); // y = 1
    face(Vec3(0, 0, 0), Vec3(0, 0, 1), Vec3(0, 1, 0)); // x = 0
    face(Vec3(1, 0, 0), Vec3(0, 1, 0), Vec3(0, 0, 1)); // x = 1
    return t;
  }

  std::string write_ascii(const std::filesystem::path &file,
                          const std::vector<std::array<Vec3, 3>> &tris, const bool crlf = false)
  {
    std::ofstream out(file, std::ios::binary);
    const char *eol = crlf ? "\r\n" : "\n";
    out << "solid unit cube" << eol;
    char buf[200];
    for (const auto &t : tris)
      {
        const Vec3 n = (t[1] - t[0]).cross(t[2] - t[0]).normalized();
        std::snprintf(buf, sizeof buf, "  facet normal %.17g %.17g %.17g%s    outer loop%s", n.x(),
                      n.y(), n.z(), eol, eol);
        out << buf;
        for (const Vec3 &v : t)
          {
            std::snprintf(buf, sizeof buf, "      vertex %.17g %.17g %.17g%s", v.x(), v.y(), v.z(),
                          eol);
            out << buf;
          }
        out << "    endloop" << eol << "  endfacet" << eol;
      }
    out << "endsolid unit cube" << eol;
    return file.string();
  }

  std::string write_binary(const std::filesystem::path &file,
                           const std::vector<std::array<Vec3, 3>> &tris, const std::size_t cut = 0)
  {
    std::string data(80, ' ');
    std::memcpy(data.data(), "solid but binary", 16); // a binary header may start with "solid"
    const std::uint32_t n = static_cast<std::uint32_t>(tris.size());
    data.append(reinterpret_cast<const char *>(&n), 4);
    for (const auto &t : tris)
      {
        const Vec3 nn = (t[1] - t[0]).cross(t[2] - t[0]).normalized();
        for (int c = 0; c < 3; ++c)
          {
            const float f = static_cast<float>(nn[c]);
            data.append(reinterpret_cast<const char *>(&f), 4);
          }
        for (const Vec3 &v : t)
          for (int c = 0; c < 3; ++c)
            {
              const float f = static_cast<float>(v[c]);
              data.append(reinterpret_cast<const char *>(&f), 4);
            }
        data.append(2, '\0');
      }
    data.resize(data.size() - cut);
    std::ofstream(file, std::ios::binary) << data;
    return file.string();
  }

  std::string error_of(const std::string &path, const double tol = 0.0)
  {
    try
      {
        dem::read_stl(path, tol);
      }
    catch (const dem::InvalidParameter &e)
      {
        return e.what();
      }
    return "no exception";
  }
} // namespace

// A cube in ASCII (LF and CRLF) and in binary with a "solid" header: 8 shared nodes, 12 faces;
// a closed convex surface: one contact outside a corner, an edge and a face; inside (a box
// container) three separate contacts in a corner.
TEST(MeshStl, CubeAsciiAndBinaryShareNodes)
{
  const demfem_test::UniqueDir dir;
  const auto tris = cube_triangles();
  for (const std::string &path :
       {write_ascii(dir / "cube.stl", tris), write_ascii(dir / "cube_crlf.stl", tris, true),
        write_binary(dir / "cube_bin.stl", tris)})
    {
      dem::MeshWall w = dem::read_stl(path);
      EXPECT_EQ(w.node_position.size(), 8u) << path;
      ASSERT_EQ(w.faces.size(), 12u) << path;
      EXPECT_EQ(w.faces[7].id, 7);
      w.update_broad_phase(0.2);
      std::vector<dem::MeshContact> out;
      const double r = 0.2;
      for (const Vec3 &x : {Vec3(1.1, 1.1, 1.1), Vec3(0.5, -0.1, -0.1), Vec3(0.3, 0.6, 1.15),
                            Vec3(0.5, 0.5, -0.05)})
        {
          w.contacts(x, r, out);
          ASSERT_EQ(out.size(), 1u) << x.transpose();
          const Vec3 q = x.cwiseMax(Vec3::Zero()).cwiseMin(Vec3::Ones()); // closest point
          EXPECT_NEAR(out[0].overlap, r - (x - q).norm(), 1e-12);
          expect_vec_near(out[0].point, q, 1e-12);
        }
      w.contacts(Vec3(0.15, 0.15, 0.15), r, out); // inside, in a corner
      ASSERT_EQ(out.size(), 3u);
      for (const dem::MeshContact &c : out)
        {
          EXPECT_EQ(c.weight, 1);
          EXPECT_NEAR(c.overlap, 0.05, 1e-12);
        }
    }
  EXPECT_EQ(dem::read_stl(dir / "cube.stl").name, "unit cube");
  // trailing bytes after the announced triangles of a binary file are ignored
  {
    const std::string path = write_binary(dir / "padded.stl", tris);
    std::ofstream(path, std::ios::binary | std::ios::app) << std::string(7, '\0');
    EXPECT_EQ(dem::read_stl(path).faces.size(), 12u);
  }
  EXPECT_EQ(dem::read_stl(dir / "cube_bin.stl").name, "cube_bin");

  // vertices off by 1e-9: exact merging keeps them apart, a tolerance merges them
  auto noisy = tris;
  noisy[3][1] += Vec3(1e-9, 0, 0);
  noisy[8][0] += Vec3(0, -1e-9, 0);
  const std::string path = write_ascii(dir / "noisy.stl", noisy);
  EXPECT_EQ(dem::read_stl(path).node_position.size(), 10u);
  EXPECT_EQ(dem::read_stl(path, 1e-6).node_position.size(), 8u);
}

TEST(MeshStl, ErrorsNameFileAndLine)
{
  const demfem_test::UniqueDir dir;
  const auto tris = cube_triangles();
  const std::string missing = (dir / "missing.stl").string();
  std::string e = error_of(missing);
  EXPECT_NE(e.find(missing), std::string::npos) << e;
  EXPECT_NE(e.find("cannot open"), std::string::npos) << e;

  const std::string truncated = write_binary(dir / "truncated.stl", tris, 10);
  e = error_of(truncated);
  EXPECT_NE(e.find(truncated), std::string::npos) << e;
  EXPECT_NE(e.find("truncated"), std::string::npos) << e;
  EXPECT_NE(e.find("12 triangles"), std::string::npos) << e;

  // line 5 of the ASCII file: "vertex" misspelt
  const std::string bad = (dir / "bad.stl").string();
  std::ofstream(bad) << "solid x\nfacet normal 0 0 1\n outer loop\n  vertex 0 0 0\n  vertx 1 0 0\n"
                        "  vertex 0 1 0\n endloop\nendfacet\nendsolid x\n";
  e = error_of(bad);
  EXPECT_NE(e.find(bad + ":5"), std::string::npos) << e;
  EXPECT_NE(e.find("'vertx'"), std::string::npos) << e;

  const std::string number = (dir / "number.stl").string();
  std::ofstream(number) << "solid x\nfacet normal 0 0 1\n outer loop\n  vertex 0 0 0\n"
                           "  vertex 1 0 0\n  vertex 0 1 zero\n endloop\nendfacet\nendsolid x\n";
  e = error_of(number);
  EXPECT_NE(e.find(number + ":6"), std::string::npos) << e;

  const std::string cut = (dir / "cut.stl").string();
  std::ofstream(cut) << "solid x\nfacet normal 0 0 1\n outer loop\n  vertex 0 0 0\n";
  e = error_of(cut);
  EXPECT_NE(e.find("end of file"), std::string::npos) << e;

  e = error_of(dir.path().string()); // a directory
  EXPECT_NE(e.find("directory"), std::string::npos) << e;

  const std::string junk = (dir / "junk.stl").string();
  std::ofstream(junk) << "hello";
  e = error_of(junk);
  EXPECT_NE(e.find("not an STL file"), std::string::npos) << e;
}
