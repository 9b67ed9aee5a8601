// Google Benchmark of the sphere–mesh-face geometry (issue #14, particle–face contact; issue #12,
// §4): the closest point on one face, and MeshWall::contacts() for a sphere near a surface.
//
// 1. BM_ClosestPointQuad/<warp>: closest_point_on_quad over 4096 precomputed (point, quad)
//    queries shaped like the conveyor's belt: a 25 mm × 83 mm sub-face of a Q2 cell (a
//    parallelogram sheared by a few per cent), its four nodes moved out of plane by ±warp × the
//    face's size (0: flat; 1e-3: a sagging belt; 0.2: a strongly warped patch), the points
//    within a 12 mm sphere radius of the face (above and below it, over the interior, edges and
//    corners), as contacts() asks. Items = calls.
// 2. BM_ClosestPointTriangle: closest_point_on_triangle, the same queries on triangles.
// 3. BM_Contacts<Quads|Triangles>: MeshWall::contacts() for spheres resting on (overlap 0 to
//    r/20) a flat static surface of 25 mm quads (r = 12 mm, the belt) or of 2.8 mm triangles
//    (r = 1 mm, bench/mesh_floor): the broad phase and the flat-region shortcut. The
//    ...FullSum variants ask for ContactSearch::full_euler_sum, the path of a surface that
//    moves (the belt): every face's closest point and the Euler seam terms. Items = spheres.
#include <dem/walls/mesh_wall.h>

#include <benchmark/benchmark.h>

#include <array>
#include <random>
#include <vector>

namespace
{
  using dem::Vec3;

  constexpr std::size_t n_queries = 4096;

  struct QuadQuery
  {
    Vec3 p;
    std::array<Vec3, 4> x;
  };

  std::vector<QuadQuery> make_quad_queries(const double warp)
  {
    std::mt19937_64 rng(2026);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    constexpr double a = 0.025, b = 0.083, r = 0.012;
    std::vector<QuadQuery> q(n_queries);
    for (QuadQuery &e : q)
      {
        const double shear = 0.03 * u(rng), size = b;
        e.x = {Vec3(0, 0, 0), Vec3(a, shear * b, 0), Vec3(a + shear * a, b + shear * b, 0),
               Vec3(shear * a, b, 0)};
        for (Vec3 &x : e.x)
          x.z() += warp * size * u(rng);
        // a point over the face grown by r in the plane, at |z| < r
        const double s = 0.5 + 0.5 * (1.0 + 2.0 * r / a) * u(rng);
        const double t = 0.5 + 0.5 * (1.0 + 2.0 * r / b) * u(rng);
        e.p = (1 - s) * (1 - t) * e.x[0] + s * (1 - t) * e.x[1] + s * t * e.x[2] +
              (1 - s) * t * e.x[3] + Vec3(0, 0, r * u(rng));
      }
    return q;
  }

  void BM_ClosestPointQuad(benchmark::State &state)
  {
    const double warp = state.range(0) == 0 ? 0.0 : state.range(0) == 1 ? 1e-3 : 0.2;
    const std::vector<QuadQuery> q = make_quad_queries(warp);
    std::size_t k = 0;
    for (auto _ : state)
      {
        const QuadQuery &e = q[k++ & (n_queries - 1)];
        benchmark::DoNotOptimize(dem::closest_point_on_quad(e.p, e.x));
      }
    state.SetItemsProcessed(state.iterations());
    state.SetLabel(state.range(0) == 0 ? "flat" : state.range(0) == 1 ? "warp 1e-3" : "warp 0.2");
  }
  BENCHMARK(BM_ClosestPointQuad)->Arg(0)->Arg(1)->Arg(2);

  void BM_ClosestPointTriangle(benchmark::State &state)
  {
    const std::vector<QuadQuery> q = make_quad_queries(0.0);
    std::size_t k = 0;
    for (auto _ : state)
      {
        const QuadQuery &e = q[k++ & (n_queries - 1)];
        benchmark::DoNotOptimize(dem::closest_point_on_triangle(e.p, e.x[0], e.x[1], e.x[2]));
      }
    state.SetItemsProcessed(state.iterations());
  }
  BENCHMARK(BM_ClosestPointTriangle);

  /// A flat n × n grid of cells of side h in z = 0: quads, or each cell as two triangles.
  dem::MeshWall flat_grid(const unsigned int n, const double h, const bool triangles)
  {
    dem::MeshWall w;
    w.name = "grid";
    for (unsigned int j = 0; j <= n; ++j)
      for (unsigned int i = 0; i <= n; ++i)
        w.node_position.emplace_back(i * h, j * h, 0.0);
    auto node = [n](const unsigned int i, const unsigned int j) { return j * (n + 1) + i; };
    for (unsigned int j = 0; j < n; ++j)
      for (unsigned int i = 0; i < n; ++i)
        {
          const std::uint32_t a = node(i, j), b = node(i + 1, j), c = node(i + 1, j + 1),
                              d = node(i, j + 1);
          if (triangles)
            {
              w.faces.push_back({{a, b, c, 0}, 3, -1});
              w.faces.push_back({{a, c, d, 0}, 3, -1});
            }
          else
            w.faces.push_back({{a, b, c, d}, 4, -1});
        }
    return w;
  }

  template <bool triangles, dem::ContactSearch search = dem::ContactSearch::shortcuts>
  void BM_Contacts(benchmark::State &state)
  {
    const double h = triangles ? 2.8e-3 : 0.025, r = triangles ? 1e-3 : 0.012;
    const unsigned int n = 40;
    dem::MeshWall w = flat_grid(n, h, triangles);
    w.prescribed_motion = true;
    w.update_broad_phase(r);
    std::mt19937_64 rng(7);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    std::vector<Vec3> x(n_queries);
    for (Vec3 &e : x)
      e = Vec3((2 + (n - 4) * u(rng)) * h, (2 + (n - 4) * u(rng)) * h, r * (1.0 - 0.05 * u(rng)));
    std::vector<dem::MeshContact> out;
    std::size_t k = 0, n_found = 0;
    for (auto _ : state)
      {
        w.contacts(x[k++ & (n_queries - 1)], r, out, search);
        n_found += out.size();
        benchmark::DoNotOptimize(out.data());
      }
    state.SetItemsProcessed(state.iterations());
    state.counters["contacts/sphere"] = double(n_found) / double(state.iterations());
  }
  BENCHMARK(BM_Contacts<false>)->Name("BM_Contacts<Quads>");
  BENCHMARK(BM_Contacts<true>)->Name("BM_Contacts<Triangles>");
  BENCHMARK(BM_Contacts<false, dem::ContactSearch::full_euler_sum>)
      ->Name("BM_ContactsFullSum<Quads>");
  BENCHMARK(BM_Contacts<true, dem::ContactSearch::full_euler_sum>)
      ->Name("BM_ContactsFullSum<Triangles>");
} // namespace

BENCHMARK_MAIN();
