#include <dem/core/error.h>
#include <dem/walls/mesh_wall.h>

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <numeric>
#include <stdexcept>
#include <string>
#include <unordered_map>

namespace dem
{
  namespace
  {
    /// Squared distance from x to the axis-aligned box {lo x, lo y, lo z, hi x, hi y, hi z}
    /// (0 inside).
    double box_distance2(const std::array<double, 6> &box, const Vec3 &x)
    {
      double d2 = 0.0;
      for (unsigned int k = 0; k < 3; ++k)
        {
          const double below = box[k] - x[k], above = x[k] - box[3 + k];
          if (below > 0.0)
            d2 += below * below;
          else if (above > 0.0)
            d2 += above * above;
        }
      return d2;
    }

    /// Local coordinates of the corners: triangle {(0,0), (1,0), (0,1)}, quad cyclic on [0,1]².
    constexpr double corner_xi[2][4] = {{0.0, 1.0, 0.0, 0.0}, {0.0, 1.0, 1.0, 0.0}};
    constexpr double corner_eta[2][4] = {{0.0, 0.0, 1.0, 0.0}, {0.0, 0.0, 1.0, 1.0}};

    /// Bilinear shape functions on [0,1]² (nodes in cyclic order).
    std::array<double, 4> quad_shape(const double s, const double t)
    {
      return {(1.0 - s) * (1.0 - t), s * (1.0 - t), s * t, (1.0 - s) * t};
    }

    Vec3 quad_point(const std::array<Vec3, 4> &x, const double s, const double t)
    {
      const std::array<double, 4> n = quad_shape(s, t);
      return n[0] * x[0] + n[1] * x[1] + n[2] * x[2] + n[3] * x[3];
    }

    /// Parameter in [0, 1] of the point of segment a → a + e closest to p.
    double segment_parameter(const Vec3 &p, const Vec3 &a, const Vec3 &e)
    {
      const double ee = e.squaredNorm();
      if (!(ee > 0.0))
        return 0.0;
      return std::clamp((p - a).dot(e) / ee, 0.0, 1.0);
    }

    /// Rotation by angular velocity w over dt (identity for w = 0).
    Eigen::Matrix3d rotation(const Vec3 &w, const double dt)
    {
      const double angle = w.norm() * dt;
      if (angle == 0.0)
        return Eigen::Matrix3d::Identity();
      return Eigen::AngleAxisd(angle, w.normalized()).toRotationMatrix();
    }

    /// Relative area below which a face counts as degenerate (only exactly collinear nodes, up
    /// to round-off, get there: slivers from real meshes stay well above).
    constexpr double degenerate_area = 1e-14;

    /// One term of the Euler sum: the closest point of a face, an edge or a vertex.
    struct Term
    {
      Vec3 point;
      double distance_squared;
      int coefficient;
      int rank; ///< 3 face interior, 2 face boundary, 1 edge, 0 vertex: the critical point's own cell ranks first
      unsigned int face;
      double xi, eta;
      std::array<double, 4> shape;
    };

    /// Per-thread work space of MeshWall::contacts(): no allocation once warmed up.
    struct Scratch
    {
      std::vector<std::uint32_t> faces, near, edges, nodes, order, parent;
      std::vector<int> weight;
      std::vector<double> key;
      std::vector<std::uint32_t> best;
      std::vector<Term> terms;
    };

    std::uint32_t find_root(std::vector<std::uint32_t> &parent, std::uint32_t i)
    {
      while (parent[i] != i)
        {
          parent[i] = parent[parent[i]];
          i = parent[i];
        }
      return i;
    }

    /// Term a is the better representative of a cluster than b: its own cell first (the
    /// interior of a face over its boundary), then the closer point, then the lower face.
    bool better(const Term &a, const Term &b)
    {
      if (a.rank != b.rank)
        return a.rank > b.rank;
      if (a.distance_squared != b.distance_squared)
        return a.distance_squared < b.distance_squared;
      return a.face < b.face;
    }
  } // namespace

  FacePoint closest_point_on_triangle(const Vec3 &p, const Vec3 &a, const Vec3 &b, const Vec3 &c)
  {
    // Ericson, Real-Time Collision Detection, 5.1.5: classify p against the Voronoi regions of
    // the vertices, edges and interior; every branch is exact, zeros in the barycentric
    // coordinates are exact zeros.
    FacePoint r;
    auto finish = [&](const double v, const double w, const bool boundary) {
      r.xi = v;
      r.eta = w;
      r.shape = {1.0 - v - w, v, w, 0.0};
      r.point = a + v * (b - a) + w * (c - a);
      r.distance_squared = (p - r.point).squaredNorm();
      r.on_boundary = boundary;
      return r;
    };
    const Vec3 ab = b - a, ac = c - a, ap = p - a;
    const double d1 = ab.dot(ap), d2 = ac.dot(ap);
    if (d1 <= 0.0 && d2 <= 0.0)
      return finish(0.0, 0.0, true);
    const Vec3 bp = p - b;
    const double d3 = ab.dot(bp), d4 = ac.dot(bp);
    if (d3 >= 0.0 && d4 <= d3)
      return finish(1.0, 0.0, true);
    const double vc = d1 * d4 - d3 * d2;
    if (vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0)
      return finish(d1 / (d1 - d3), 0.0, true);
    const Vec3 cp = p - c;
    const double d5 = ab.dot(cp), d6 = ac.dot(cp);
    if (d6 >= 0.0 && d5 <= d6)
      return finish(0.0, 1.0, true);
    const double vb = d5 * d2 - d1 * d6;
    if (vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0)
      return finish(0.0, d2 / (d2 - d6), true);
    const double va = d3 * d6 - d5 * d4;
    if (va <= 0.0 && d4 - d3 >= 0.0 && d5 - d6 >= 0.0)
      {
        const double w = (d4 - d3) / ((d4 - d3) + (d5 - d6));
        finish(1.0 - w, w, true);
        r.shape[0] = 0.0; // on edge bc exactly
        return r;
      }
    const double sum = va + vb + vc; // = |ab × ac|², > 0 unless the triangle is degenerate
    if (sum > 0.0)
      return finish(vb / sum, vc / sum, false);
    // a degenerate (collinear) triangle: the best of its three edges
    const double t_ab = segment_parameter(p, a, ab), t_ac = segment_parameter(p, a, ac);
    const double t_bc = segment_parameter(p, b, c - b);
    const double e_ab = (p - a - t_ab * ab).squaredNorm(), e_ac = (p - a - t_ac * ac).squaredNorm();
    const double e_bc = (p - b - t_bc * (c - b)).squaredNorm();
    if (e_ab <= e_ac && e_ab <= e_bc)
      return finish(t_ab, 0.0, true);
    if (e_ac <= e_bc)
      return finish(0.0, t_ac, true);
    return finish(1.0 - t_bc, t_bc, true);
  }

  namespace
  {
    /// The point of the bilinear quad x at local coordinates (s, t), with its shape functions
    /// and squared distance to p.
    FacePoint quad_face_point(const Vec3 &p, const std::array<Vec3, 4> &x, const double s,
                              const double t, const bool boundary)
    {
      FacePoint c;
      c.xi = s;
      c.eta = t;
      c.shape = quad_shape(s, t);
      c.point = c.shape[0] * x[0] + c.shape[1] * x[1] + c.shape[2] * x[2] + c.shape[3] * x[3];
      c.distance_squared = (p - c.point).squaredNorm();
      c.on_boundary = boundary;
      return c;
    }

    /// The general search of closest_point_on_quad(): the four edges exactly, and a projected,
    /// line-searched Newton iteration from two starts. Used where the fast path cannot show the
    /// distance to be convex on the face (strongly warped or distorted patches).
    FacePoint closest_point_on_quad_search(const Vec3 &p, const std::array<Vec3, 4> &x)
  {
    FacePoint best;
    best.distance_squared = std::numeric_limits<double>::infinity();
    auto consider = [&](const double s, const double t, const bool boundary) {
      const FacePoint c = quad_face_point(p, x, s, t, boundary);
      if (c.distance_squared < best.distance_squared)
        best = c;
    };

    // 1. The four edges are straight segments: exact. Local coordinates along edge k run from
    //    corner k to corner k + 1; the fixed coordinate is set exactly to 0 or 1, so the shape
    //    functions of the two other nodes vanish exactly.
    for (unsigned int k = 0; k < 4; ++k)
      {
        const Vec3 &a = x[k];
        const double t = segment_parameter(p, a, x[(k + 1) % 4] - a);
        switch (k)
          {
            case 0:
              consider(t, 0.0, true);
              break;
            case 1:
              consider(1.0, t, true);
              break;
            case 2:
              consider(1.0 - t, 1.0, true);
              break;
            default:
              consider(0.0, 1.0 - t, true);
              break;
          }
      }

    // 2. Interior minimum: x(s, t) = x0 + s b + t c + s t d, f = ½|x − p|²,
    //    ∇f = (r·x_s, r·x_t), ∇²f = [x_s·x_s, x_s·x_t + r·d; ., x_t·x_t] with r = x − p.
    //    The r·d term (the warp) can make ∇²f indefinite far from a strongly warped patch; the
    //    Gauss–Newton matrix (without it) is positive definite for any non-degenerate patch.
    const Vec3 b = x[1] - x[0], c = x[3] - x[0], d = x[0] - x[1] + x[2] - x[3];
    auto value = [&](const double s, const double t) {
      return 0.5 * (quad_point(x, s, t) - p).squaredNorm();
    };
    auto newton = [&](double s, double t) {
      double f = value(s, t);
      for (unsigned int it = 0; it < 60; ++it)
        {
          const Vec3 xs = b + t * d, xt = c + s * d;
          const Vec3 r = quad_point(x, s, t) - p;
          const double g0 = r.dot(xs), g1 = r.dot(xt);
          const double h00 = xs.squaredNorm(), h11 = xt.squaredNorm(), g01 = xs.dot(xt);
          double h01 = g01 + r.dot(d);
          // projected Newton: a coordinate at its bound whose gradient points outwards stays
          const bool free0 = !((s <= 0.0 && g0 > 0.0) || (s >= 1.0 && g0 < 0.0));
          const bool free1 = !((t <= 0.0 && g1 > 0.0) || (t >= 1.0 && g1 < 0.0));
          if (!free0 && !free1)
            break;
          double ds = 0.0, dt = 0.0;
          if (free0 && free1)
            {
              double det = h00 * h11 - h01 * h01;
              if (!(det > 1e-12 * h00 * h11))
                {
                  h01 = g01;
                  det = h00 * h11 - h01 * h01;
                }
              if (!(det > 0.0))
                break; // degenerate patch: the edges have answered
              ds = -(h11 * g0 - h01 * g1) / det;
              dt = -(h00 * g1 - h01 * g0) / det;
            }
          else if (free0 && h00 > 0.0)
            ds = -g0 / h00;
          else if (free1 && h11 > 0.0)
            dt = -g1 / h11;
          else
            break;
          // Close to the solution (a step below 1e-4 of the patch) the full step is taken: the
          // iteration then converges quadratically to round-off in (s, t), below what f itself
          // resolves (f carries the round-off of the coordinates, the in-plane error enters it
          // squared). Further away, backtracking on the box.
          double s1 = std::clamp(s + ds, 0.0, 1.0), t1 = std::clamp(t + dt, 0.0, 1.0);
          double f1 = value(s1, t1);
          if (std::max(std::abs(ds), std::abs(dt)) >= 1e-4)
            {
              double lambda = 1.0;
              bool accepted = false;
              for (unsigned int ls = 0; ls < 40; ++ls)
                {
                  const double slope = g0 * (s1 - s) + g1 * (t1 - t);
                  if (f1 <= f + 1e-4 * slope)
                    {
                      accepted = true;
                      break;
                    }
                  lambda *= 0.5;
                  s1 = std::clamp(s + lambda * ds, 0.0, 1.0);
                  t1 = std::clamp(t + lambda * dt, 0.0, 1.0);
                  f1 = value(s1, t1);
                }
              if (!accepted)
                break;
            }
          const double step = std::max(std::abs(s1 - s), std::abs(t1 - t));
          s = s1;
          t = t1;
          f = f1;
          if (step < 1e-15)
            break;
        }
      consider(s, t, s <= 0.0 || s >= 1.0 || t <= 0.0 || t >= 1.0);
    };
    // two starts: the centre, and halfway from the best edge point to the centre (a strongly
    // warped patch may have a second interior minimum near its boundary)
    // (a planar convex quad is a convex set that the bilinear map covers once: one minimum)
    const double s_edge = best.xi, t_edge = best.eta;
    newton(0.5, 0.5);
    const Vec3 mean_normal = (x[2] - x[0]).cross(x[3] - x[1]);
    const double warp = std::abs(d.dot(mean_normal)), size = mean_normal.norm();
    if (warp > 1e-6 * size * std::sqrt(size))
      newton(0.5 * (s_edge + 0.5), 0.5 * (t_edge + 0.5));
    return best;
  }
  } // namespace

  FacePoint closest_point_on_quad(const Vec3 &p, const std::array<Vec3, 4> &x)
  {
    // x(s, t) = x0 + s b + t c + s t d; f = ½|x − p|², ∇f = Jᵀr with J = [x_s, x_t], r = x − p,
    // ∇²f = JᵀJ + (r·d) [0 1; 1 0] (x_st = d, x_ss = x_tt = 0).
    const Vec3 b = x[1] - x[0], c = x[3] - x[0], d = x[0] - x[1] + x[2] - x[3];

    // 1. Convexity certificate. J = J0 + d ⊗ (t − ½, s − ½) with J0 the centre's Jacobian; the
    //    correction has rank one and norm |d| |(t − ½, s − ½)| ≤ |d|/√2, so (Weyl)
    //    σ_min(J) ≥ σ0 − |d|/√2 =: σ on the whole square. r·d is bilinear in (s, t): its largest
    //    magnitude on the square is at a corner, ρ = max_i |(x_i − p)·d|. With μ = σ² − ρ > 0,
    //    ∇²f ≥ μ I on the square: f is strictly convex there, a stationary point inside is the
    //    unique minimum, and a boundary point that satisfies the KKT conditions is the minimum.
    const Vec3 xs0 = b + 0.5 * d, xt0 = c + 0.5 * d;
    const double a00 = xs0.squaredNorm(), a11 = xt0.squaredNorm(), a01 = xs0.dot(xt0);
    const double half_gap = 0.5 * (a00 - a11);
    const double lambda0 = 0.5 * (a00 + a11) - std::sqrt(half_gap * half_gap + a01 * a01);
    const double dd = d.norm();
    const double sigma = std::sqrt(std::max(lambda0, 0.0)) - dd * std::numbers::sqrt2 * 0.5;
    double rho = 0.0;
    for (unsigned int k = 0; k < 4; ++k)
      rho = std::max(rho, std::abs((x[k] - p).dot(d)));
    // 1e-8 of σ² for the round-off of the bounds themselves
    const double mu = sigma > 0.0 ? sigma * sigma * (1.0 - 1e-8) - rho : -1.0;
    if (!(mu > 0.0))
      return closest_point_on_quad_search(p, x);

    auto finish = [&](const double s, const double t, const bool boundary) {
      return quad_face_point(p, x, s, t, boundary);
    };

    // 2. Newton from the centre, unconstrained. For a parallelogram (d = 0) f is quadratic and
    //    the first step is exact. Otherwise the error contracts as e' ≤ (L / 2μ) e², with L a
    //    Lipschitz constant of ∇²f on the square (its entries are affine in s and t with slopes
    //    2 x_s·d, 2 x_t·d, so L ≤ 4 |d| (|x_s| + |x_t|) ≤ 4 |d| (|x_s0| + |x_t0| + |d|)): the
    //    iterate after a step δ is within (L / 2μ) δ² of the minimum, and the iteration stops
    //    once that is below round-off of the unit square (1e-16).
    const double contraction = 2.0 * dd * (std::sqrt(a00) + std::sqrt(a11) + dd) / mu;
    double s = 0.5, t = 0.5;
    bool converged = false, inside = true;
    for (unsigned int it = 0; it < 8; ++it)
      {
        const Vec3 xs = b + t * d, xt = c + s * d;
        const Vec3 r = x[0] + s * b + t * c + (s * t) * d - p;
        const double g0 = r.dot(xs), g1 = r.dot(xt);
        const double h00 = xs.squaredNorm(), h11 = xt.squaredNorm(), h01 = xs.dot(xt) + r.dot(d);
        const double det = h00 * h11 - h01 * h01; // ≥ μ² > 0 inside the square
        const double ds = -(h11 * g0 - h01 * g1) / det, dt = -(h00 * g1 - h01 * g0) / det;
        s += ds;
        t += dt;
        const double step = std::max(std::abs(ds), std::abs(dt));
        if (!(s >= 0.0 && s <= 1.0 && t >= 0.0 && t <= 1.0))
          {
            inside = false;
            break;
          }
        if (contraction * step * step <= 1e-16 || step == 0.0)
          {
            converged = true;
            break;
          }
      }
    if (converged)
      return finish(s, t, s <= 0.0 || s >= 1.0 || t <= 0.0 || t >= 1.0);
    if (inside)
      return closest_point_on_quad_search(p, x); // not converged in 8 steps: never seen

    // 3. The Newton iterate left the square: the best point of the four (straight) edges, exact.
    //    It is the minimum on the square if no direction into the square descends from it (KKT;
    //    along its edge it is a minimum already, so at a corner this holds by construction).
    double best_d2 = std::numeric_limits<double>::infinity(), bs = 0.0, bt = 0.0;
    for (unsigned int k = 0; k < 4; ++k)
      {
        const Vec3 &a = x[k];
        const Vec3 e = x[(k + 1) % 4] - a;
        const double u = segment_parameter(p, a, e);
        const double d2 = (p - (a + u * e)).squaredNorm();
        if (d2 < best_d2)
          {
            best_d2 = d2;
            switch (k)
              {
                case 0:
                  bs = u, bt = 0.0;
                  break;
                case 1:
                  bs = 1.0, bt = u;
                  break;
                case 2:
                  bs = 1.0 - u, bt = 1.0;
                  break;
                default:
                  bs = 0.0, bt = 1.0 - u;
                  break;
              }
          }
      }
    FacePoint edge = finish(bs, bt, true);
    const Vec3 r = edge.point - p;
    const double g0 = r.dot(b + bt * d), g1 = r.dot(c + bs * d);
    const bool kkt_s = (bs <= 0.0 && g0 >= 0.0) || (bs >= 1.0 && g0 <= 0.0) || (bs > 0.0 && bs < 1.0);
    const bool kkt_t = (bt <= 0.0 && g1 >= 0.0) || (bt >= 1.0 && g1 <= 0.0) || (bt > 0.0 && bt < 1.0);
    if (kkt_s && kkt_t)
      return edge;
    // a descent into the square: the minimum is inside, near this edge
    return closest_point_on_quad_search(p, x);
  }

  Vec3 MeshWall::face_normal(const unsigned int f, const double xi, const double eta) const
  {
    const MeshFace &face = faces[f];
    const Vec3 &x0 = node_position[face.nodes[0]], &x1 = node_position[face.nodes[1]],
               &x2 = node_position[face.nodes[2]];
    Vec3 n;
    if (face.n_nodes == 3)
      n = (x1 - x0).cross(x2 - x0);
    else
      {
        const Vec3 &x3 = node_position[face.nodes[3]];
        const Vec3 d = x0 - x1 + x2 - x3;
        n = (x1 - x0 + eta * d).cross(x3 - x0 + xi * d);
        if (!(n.squaredNorm() > 0.0))
          n = (x2 - x0).cross(x3 - x1); // the diagonals: the patch's mean normal
      }
    const double len = n.norm();
    return len > 0.0 ? Vec3(n / len) : Vec3::UnitZ();
  }

  void MeshWall::face_aabb(const unsigned int f, Vec3 &lo, Vec3 &hi) const
  {
    // a bilinear patch lies in the convex hull of its nodes, so the nodes' box bounds it
    const MeshFace &face = faces[f];
    lo = hi = node_position[face.nodes[0]];
    for (unsigned int k = 1; k < face.n_nodes; ++k)
      {
        lo = lo.cwiseMin(node_position[face.nodes[k]]);
        hi = hi.cwiseMax(node_position[face.nodes[k]]);
      }
  }

  std::uint64_t MeshWall::topology_checksum() const
  {
    // FNV-1a over the face connectivity: detects replaced faces at O(n_faces) per step. Four
    // independent lanes (node k of every face in lane k): a single FNV chain is a serial
    // multiply per word, and a deforming surface is checked every step.
    constexpr std::uint64_t prime = 1099511628211ull;
    std::uint64_t h[4] = {1469598103934665603ull, 1469598103934665603ull ^ 1,
                          1469598103934665603ull ^ 2, 1469598103934665603ull ^ 3};
    for (const MeshFace &f : faces)
      {
        const unsigned int m = f.n_nodes;
        h[0] = (h[0] ^ (std::uint64_t(f.nodes[0]) | std::uint64_t(m) << 32)) * prime;
        h[1] = (h[1] ^ (m > 1 ? f.nodes[1] : 0xffffffffull)) * prime;
        h[2] = (h[2] ^ (m > 2 ? f.nodes[2] : 0xffffffffull)) * prime;
        h[3] = (h[3] ^ (m > 3 ? f.nodes[3] : 0xffffffffull)) * prime;
      }
    std::uint64_t r = (1469598103934665603ull ^ faces.size()) * prime;
    for (const std::uint64_t lane : h)
      r = (r ^ lane) * prime;
    return r;
  }

  void MeshWall::build_topology()
  {
    validate();
    const std::size_t n_faces = faces.size(), n_nodes = node_position.size();

    // edges: sort the (low node, high node, face, local edge) of every face edge
    struct Half
    {
      std::uint32_t lo, hi, face;
      std::uint8_t local;
    };
    std::vector<Half> half;
    half.reserve(4 * n_faces);
    for (std::uint32_t f = 0; f < n_faces; ++f)
      for (unsigned int k = 0; k < faces[f].n_nodes; ++k)
        {
          const std::uint32_t a = faces[f].nodes[k], b = faces[f].nodes[(k + 1) % faces[f].n_nodes];
          half.push_back({std::min(a, b), std::max(a, b), f, static_cast<std::uint8_t>(k)});
        }
    std::sort(half.begin(), half.end(), [](const Half &u, const Half &v) {
      return u.lo != v.lo ? u.lo < v.lo : u.hi != v.hi ? u.hi < v.hi : u.face < v.face;
    });

    edges_.clear();
    face_edges_.assign(n_faces, {0, 0, 0, 0});
    std::vector<std::int32_t> faces_on_node(n_nodes, 0), excess_on_node(n_nodes, 0);
    for (std::size_t i = 0; i < half.size();)
      {
        std::size_t j = i;
        while (j < half.size() && half[j].lo == half[i].lo && half[j].hi == half[i].hi)
          ++j;
        const std::int32_t k = static_cast<std::int32_t>(j - i); // faces on this edge
        const Half &first = half[i];                              // the lowest face
        const MeshFace &face = faces[first.face];
        Edge e;
        e.a = face.nodes[first.local];
        e.b = face.nodes[(first.local + 1) % face.n_nodes];
        e.face = first.face;
        e.local = first.local;
        e.coefficient = 1 - k;
        const std::uint32_t index = static_cast<std::uint32_t>(edges_.size());
        for (std::size_t q = i; q < j; ++q)
          face_edges_[half[q].face][half[q].local] = index;
        edges_.push_back(e);
        excess_on_node[first.lo] += k - 1;
        excess_on_node[first.hi] += k - 1;
        i = j;
      }

    node_face_.assign(n_nodes, 0);
    node_local_.assign(n_nodes, 0);
    for (std::uint32_t f = n_faces; f-- > 0;) // backwards: the lowest face is assigned last
      for (unsigned int k = 0; k < faces[f].n_nodes; ++k)
        {
          ++faces_on_node[faces[f].nodes[k]];
          node_face_[faces[f].nodes[k]] = f;
          node_local_[faces[f].nodes[k]] = static_cast<std::uint8_t>(k);
        }
    // vertex coefficient 1 − m + Σ_e (k_e − 1): +1 inside a manifold surface, 0 on its boundary
    node_coefficient_.assign(n_nodes, 0);
    for (std::size_t v = 0; v < n_nodes; ++v)
      if (faces_on_node[v] > 0)
        node_coefficient_[v] = 1 - faces_on_node[v] + excess_on_node[v];

    // which edges and nodes of each face carry a non-zero coefficient: spares contacts() the
    // scattered reads of edges_ and node_coefficient_
    face_mask_.assign(n_faces, 0);
    for (std::size_t f = 0; f < n_faces; ++f)
      for (unsigned int k = 0; k < faces[f].n_nodes; ++k)
        {
          if (edges_[face_edges_[f][k]].coefficient != 0)
            face_mask_[f] |= static_cast<std::uint8_t>(1u << k);
          if (node_coefficient_[faces[f].nodes[k]] != 0)
            face_mask_[f] |= static_cast<std::uint8_t>(16u << k);
        }

    topology_checksum_ = topology_checksum();
    topology_n_nodes_ = n_nodes;
    topology_valid_ = true;
  }

  bool MeshWall::broad_phase_needs_update(const double reach) const
  {
    return !broad_phase_valid_ || !prescribed_motion || nodes_moved_ || !(reach <= built_reach_) ||
           node_position.size() != topology_n_nodes_ || faces.size() != face_box_.size();
  }

  void MeshWall::update_broad_phase(const double reach)
  {
    if (!(reach >= 0.0 && reach <= 1e300)) // the message only when it is needed (every step)
      require_in_range("mesh wall '" + name + "': broad-phase reach", reach, 0.0, 1e300,
                       "0 <= reach [m] (the largest sphere radius)");
    bool rebuild = !broad_phase_valid_ || !(reach <= built_reach_);
    if (!topology_valid_ || node_position.size() != topology_n_nodes_ ||
        topology_checksum() != topology_checksum_)
      {
        build_topology();
        rebuild = true;
      }
    if (!prescribed_motion)
      {
        double v2 = 0.0;
        for (const Vec3 &v : node_velocity)
          v2 = std::max(v2, v.squaredNorm());
        max_node_speed_ = std::sqrt(v2);
      }
    nodes_moved_ = false;
    if (!rebuild && faces.size() == face_box_.size())
      {
        if (skin_ > 0.0 && x_at_build_.size() == node_position.size())
          {
            // refit: the grid holds while every node stays within the skin of its position
            // at the build (NaN fails the test and goes to the rebuild, which reports it)
            double d2 = 0.0;
            for (std::size_t i = 0; i < node_position.size(); ++i)
              {
                const double e = (node_position[i] - x_at_build_[i]).squaredNorm();
                if (!(e <= d2)) // NaN propagates
                  d2 = e;
              }
            const double d = std::sqrt(d2);
            if (d <= skin_)
              {
                drift_ = d;
                return;
              }
          }
      }
    // a static wall updated explicitly (no skin, nothing stored to compare with), nodes beyond
    // the skin, a larger reach or new faces: a new grid
    build_broad_phase(reach);
  }

  void MeshWall::build_broad_phase(const double reach)
  {
    const std::size_t n_faces = faces.size();
    broad_phase_valid_ = true;
    ++n_builds_;
    built_reach_ = reach;
    drift_ = 0.0;
    const bool moves = !prescribed_motion || !velocity.isZero(0.0) || !angular_velocity.isZero(0.0);
    skin_ = moves ? 0.5 * reach : 0.0;
    if (moves)
      x_at_build_ = node_position;
    else
      x_at_build_.clear();
    // the flat regions hold for the nodes of this build: a static wall only (its nodes stay)
    if (moves)
      {
        face_plane_.clear();
        face_flat_.clear();
        edge_other_face_.clear();
      }
    else
      build_flat_regions();
    if (n_faces == 0)
      {
        n_cells_ = {0, 0, 0};
        cell_start_.assign(1, 0);
        cell_faces_.clear();
        return;
      }

    Vec3 lo = Vec3::Constant(std::numeric_limits<double>::infinity()), hi = -lo;
    double mean_extent = 0.0;
    face_box_.resize(n_faces);
    for (unsigned int f = 0; f < n_faces; ++f)
      {
        Vec3 flo, fhi;
        face_aabb(f, flo, fhi);
        face_box_[f] = {flo.x(), flo.y(), flo.z(), fhi.x(), fhi.y(), fhi.z()};
        lo = lo.cwiseMin(flo);
        hi = hi.cwiseMax(fhi);
        mean_extent += (fhi - flo).maxCoeff();
      }
    mean_extent /= double(n_faces);
    if (!lo.allFinite() || !hi.allFinite())
      throw InvalidParameter("mesh wall '" + name + "': node positions",
                             "not finite; the nodes must have finite coordinates");
    // grow the boxes by the reach plus a margin above the contact tolerance of contacts(), so
    // that a sphere of radius `reach` finds every face within r + tolerance in its own cell
    const double scale = std::max(lo.cwiseAbs().maxCoeff(), hi.cwiseAbs().maxCoeff());
    reach_ = reach * (1.0 + 1e-6) + 1e-11 * scale + std::numeric_limits<double>::min();
    const double grow = reach_ + skin_;
    lo.array() -= grow;
    hi.array() += grow;
    grid_lo_ = lo;
    grid_hi_ = hi;
    const Vec3 extent = hi - lo;

    // cells about one grown face box wide, so that a face lands in ~8 cells; at most ~4 cells per
    // face, so that an open surface in a large box (a drum) keeps the grid O(n_faces)
    double h = 0.5 * (mean_extent + 2.0 * grow);
    if (!(h > 0.0))
      h = std::max(extent.maxCoeff(), 1e-300);
    const double max_cells = std::max(64.0, 16.0 * double(n_faces));
    for (unsigned int it = 0; it < 100; ++it)
      {
        double product = 1.0;
        for (unsigned int k = 0; k < 3; ++k)
          product *= std::max(1.0, std::ceil(extent[k] / h));
        if (product <= max_cells)
          break;
        h *= std::cbrt(product / max_cells) * 1.001;
      }
    cell_size_ = h;
    for (unsigned int k = 0; k < 3; ++k)
      n_cells_[k] = static_cast<std::int32_t>(std::max(1.0, std::ceil(extent[k] / h)));
    const std::size_t n_total = std::size_t(n_cells_[0]) * n_cells_[1] * n_cells_[2];

    // counting sort of (cell, face) into CSR
    cell_start_.assign(n_total + 1, 0);
    face_cells_.resize(n_faces);
    auto cell_index = [&](const double u, const unsigned int k) {
      const double c = std::floor(u / h);
      return static_cast<std::int32_t>(std::clamp(c, 0.0, double(n_cells_[k] - 1)));
    };
    for (unsigned int f = 0; f < n_faces; ++f)
      {
        const std::array<double, 6> &box = face_box_[f];
        const Vec3 flo(box[0], box[1], box[2]), fhi(box[3], box[4], box[5]);
        std::array<std::int32_t, 6> &range = face_cells_[f];
        for (unsigned int k = 0; k < 3; ++k)
          {
            range[k] = cell_index(flo[k] - grow - lo[k], k);
            range[3 + k] = cell_index(fhi[k] + grow - lo[k], k);
          }
        for (std::int32_t iz = range[2]; iz <= range[5]; ++iz)
          for (std::int32_t iy = range[1]; iy <= range[4]; ++iy)
            for (std::int32_t ix = range[0]; ix <= range[3]; ++ix)
              ++cell_start_[(std::size_t(iz) * n_cells_[1] + iy) * n_cells_[0] + ix + 1];
      }
    std::partial_sum(cell_start_.begin(), cell_start_.end(), cell_start_.begin());
    cell_faces_.resize(cell_start_.back());
    cell_cursor_.assign(cell_start_.begin(), cell_start_.end() - 1);
    for (unsigned int f = 0; f < n_faces; ++f)
      {
        const std::array<std::int32_t, 6> &range = face_cells_[f];
        for (std::int32_t iz = range[2]; iz <= range[5]; ++iz)
          for (std::int32_t iy = range[1]; iy <= range[4]; ++iy)
            for (std::int32_t ix = range[0]; ix <= range[3]; ++ix)
              cell_faces_[cell_cursor_[(std::size_t(iz) * n_cells_[1] + iy) * n_cells_[0] + ix]++] =
                f;
      }
  }

  void MeshWall::build_flat_regions()
  {
    const std::size_t n_faces = faces.size(), n_nodes = node_position.size();
    face_plane_.resize(n_faces);
    face_flat_.assign(n_faces, 0);
    std::vector<Vec3> centroid(n_faces);
    for (std::size_t f = 0; f < n_faces; ++f)
      {
        const MeshFace &face = faces[f];
        const unsigned int m = face.n_nodes;
        const Vec3 &x0 = node_position[face.nodes[0]], &x1 = node_position[face.nodes[1]],
                   &x2 = node_position[face.nodes[2]];
        Vec3 c = x0 + x1 + x2;
        if (m == 4)
          c += node_position[face.nodes[3]];
        centroid[f] = c / double(m);
        // a quad's mean normal is along its diagonals' cross product
        Vec3 n = m == 3 ? Vec3((x1 - x0).cross(x2 - x0)) :
                          Vec3((x2 - x0).cross(node_position[face.nodes[3]] - x1));
        const double len = n.norm();
        if (!(len > 0.0))
          continue;
        n /= len;
        face_plane_[f] = {n.x(), n.y(), n.z(), n.dot(centroid[f])};
        double longest = 0.0, off_plane = 0.0;
        for (unsigned int k = 0; k < m; ++k)
          {
            const Vec3 &xk = node_position[face.nodes[k]];
            longest = std::max(longest, (node_position[face.nodes[(k + 1) % m]] - xk).norm());
            off_plane = std::max(off_plane, std::abs(n.dot(xk - centroid[f])));
          }
        face_flat_[f] = off_plane <= 1e-12 * longest; // planar (a triangle always)
      }

    // interior edges (two faces) whose faces are coplanar, on either side of the edge
    std::vector<std::uint32_t> &other = edge_other_face_;
    other.assign(edges_.size(), std::numeric_limits<std::uint32_t>::max());
    for (std::uint32_t f = 0; f < n_faces; ++f)
      for (unsigned int k = 0; k < faces[f].n_nodes; ++k)
        if (edges_[face_edges_[f][k]].face != f)
          other[face_edges_[f][k]] = f;
    std::vector<std::uint8_t> edge_flat(edges_.size(), 0);
    for (std::size_t e = 0; e < edges_.size(); ++e)
      {
        const Edge &edge = edges_[e];
        const std::uint32_t f = edge.face, g = other[e];
        if (edge.coefficient != -1 || g == std::numeric_limits<std::uint32_t>::max() ||
            !face_flat_[f] || !face_flat_[g])
          continue;
        const Vec3 nf(face_plane_[f][0], face_plane_[f][1], face_plane_[f][2]);
        const Vec3 ng(face_plane_[g][0], face_plane_[g][1], face_plane_[g][2]);
        const Vec3 &a = node_position[edge.a];
        const Vec3 ab = node_position[edge.b] - a;
        const double side_f = ab.cross(centroid[f] - a).dot(nf);
        const double side_g = ab.cross(centroid[g] - a).dot(nf);
        edge_flat[e] = nf.cross(ng).norm() <= 1e-12 && side_f * side_g < 0.0;
      }

    // interior vertices whose edges are all flat and whose corner angles close to 2π (one sheet)
    std::vector<std::uint8_t> node_flat(n_nodes, 0);
    std::vector<double> angle(n_nodes, 0.0);
    for (std::size_t v = 0; v < n_nodes; ++v)
      node_flat[v] = node_coefficient_[v] == 1;
    for (std::size_t f = 0; f < n_faces; ++f)
      {
        const MeshFace &face = faces[f];
        const unsigned int m = face.n_nodes;
        for (unsigned int k = 0; k < m; ++k)
          {
            const std::uint32_t v = face.nodes[k];
            if (!edge_flat[face_edges_[f][k]])
              node_flat[v] = node_flat[face.nodes[(k + 1) % m]] = 0;
            const Vec3 u = node_position[face.nodes[(k + 1) % m]] - node_position[v];
            const Vec3 w = node_position[face.nodes[(k + m - 1) % m]] - node_position[v];
            angle[v] += std::atan2(u.cross(w).norm(), u.dot(w));
          }
      }
    for (std::size_t v = 0; v < n_nodes; ++v)
      if (std::abs(angle[v] - 2.0 * std::numbers::pi) > 1e-9)
        node_flat[v] = 0;
    for (std::size_t f = 0; f < n_faces; ++f)
      for (unsigned int k = 0; k < faces[f].n_nodes && face_flat_[f]; ++k)
        face_flat_[f] = edge_flat[face_edges_[f][k]] && node_flat[faces[f].nodes[k]];
  }

  bool MeshWall::flat_region_contact(const Vec3 &x, const double r, const double tol,
                                     const std::span<const std::uint32_t> near,
                                     std::vector<MeshContact> &out) const
  {
    // one plane: every face flat and interior, its plane within 1e-3 tol of the first's over the
    // reach (so that the full sum's clusters, 1e-9 r wide, would merge what the shortcut merges)
    const std::array<double, 4> &p0 = face_plane_[near[0]];
    const Vec3 n0(p0[0], p0[1], p0[2]);
    const double reach = r + tol, plane_tol = 1e-3 * tol;
    for (const std::uint32_t g : near)
      {
        if (!face_flat_[g])
          return false;
        const std::array<double, 4> &pg = face_plane_[g];
        const double sign = Vec3(pg[0], pg[1], pg[2]).dot(n0) >= 0.0 ? 1.0 : -1.0;
        if (!(std::abs(pg[0] - sign * p0[0]) * reach <= plane_tol &&
              std::abs(pg[1] - sign * p0[1]) * reach <= plane_tol &&
              std::abs(pg[2] - sign * p0[2]) * reach <= plane_tol &&
              std::abs(pg[3] - sign * p0[3]) <= plane_tol))
          return false;
      }
    const double h = n0.dot(x) - p0[3]; // signed distance to the plane
    out.clear();
    if (std::abs(h) > r * (1.0 + 1e-12))
      return true; // every face at least |h| away: no contact (the full sum drops all at > r)

    // the foot P inside exactly one face by more than 2 tol, and no other face within 2 tol of
    // it (their boxes first). A face is convex (validate()), so P is within 2 tol of it only if
    // it is at most 2 tol outside each edge's line. With c_k = (e_k × (P − x_k))·n, the distance
    // to edge k's line is c_k / |e_k|, and |e_k| ≤ |e_k|_1: c_k > 2 tol |e_k|_1 proves P inside
    // by more than 2 tol, c_k < −2 tol |e_k|_1 proves it further than that outside.
    const Vec3 foot = x - h * n0;
    const double margin = 2.0 * tol;
    long inside = -1;
    for (const std::uint32_t g : near)
      {
        const std::array<double, 6> &box = face_box_[g];
        if (foot.x() < box[0] - margin || foot.x() > box[3] + margin ||
            foot.y() < box[1] - margin || foot.y() > box[4] + margin ||
            foot.z() < box[2] - margin || foot.z() > box[5] + margin)
          continue;
        const MeshFace &face = faces[g];
        const Vec3 ng(face_plane_[g][0], face_plane_[g][1], face_plane_[g][2]);
        bool deep = true, away = false;
        for (unsigned int k = 0; k < face.n_nodes; ++k)
          {
            const Vec3 &a = node_position[face.nodes[k]];
            const Vec3 e = node_position[face.nodes[k + 1 < face.n_nodes ? k + 1 : 0]] - a;
            const double c = e.cross(foot - a).dot(ng);
            const double m = margin * e.lpNorm<1>();
            if (c < -m)
              {
                away = true;
                break;
              }
            deep = deep && c > m;
          }
        if (away)
          continue;
        if (!deep || inside >= 0)
          return false; // P near an edge, or near a second face: the full sum
        inside = g;
      }
    if (inside < 0)
      return false;

    // the contact, as the full sum builds it from this face's interior term
    const MeshFace &face = faces[inside];
    const FacePoint fp =
      face.n_nodes == 3 ?
        closest_point_on_triangle(x, node_position[face.nodes[0]], node_position[face.nodes[1]],
                                  node_position[face.nodes[2]]) :
        closest_point_on_quad(x, {node_position[face.nodes[0]], node_position[face.nodes[1]],
                                  node_position[face.nodes[2]], node_position[face.nodes[3]]});
    if (fp.on_boundary)
      return false;
    if (!(fp.distance_squared < reach * reach))
      return true;
    const double distance = std::sqrt(fp.distance_squared);
    if (!(distance < r))
      return true;
    MeshContact c;
    c.face = static_cast<unsigned int>(inside);
    c.xi = fp.xi;
    c.eta = fp.eta;
    c.shape = fp.shape;
    c.point = fp.point;
    c.overlap = r - distance;
    c.effective_radius = r;
    c.weight = 1;
    // face_normal(), which for a triangle is face_plane_'s normal, computed the same way
    const Vec3 nf = face.n_nodes == 3 ? Vec3(face_plane_[inside][0], face_plane_[inside][1],
                                             face_plane_[inside][2]) :
                                        face_normal(c.face, c.xi, c.eta);
    c.normal = (x - fp.point).dot(nf) >= 0.0 ? nf : Vec3(-nf);
    out.push_back(c);
    return true;
  }

  namespace
  {
    /// c_k = (e_k × (p − x_k))·n for the edges e_k = x_{k+1} − x_k of a planar face with unit
    /// normal n: twice the signed area of (x_k, x_{k+1}, p), positive when p is on the inner
    /// side of edge k; c_k / |e_k| is p's distance to the edge's line.
    std::array<double, 4> edge_sides(const MeshFace &face, const std::vector<Vec3> &x,
                                     const Vec3 &n, const Vec3 &p)
    {
      std::array<double, 4> c = {0.0, 0.0, 0.0, 0.0};
      for (unsigned int k = 0; k < face.n_nodes; ++k)
        {
          const Vec3 &a = x[face.nodes[k]];
          c[k] = (x[face.nodes[k + 1 < face.n_nodes ? k + 1 : 0]] - a).cross(p - a).dot(n);
        }
      return c;
    }
  } // namespace

  bool MeshWall::certify_flat_region(const Vec3 &x, const double reach, FlatRegion &out) const
  {
    if (!broad_phase_valid_ || face_flat_.empty() || !x.allFinite() || !(reach > 0.0))
      return false;
    thread_local std::vector<std::uint32_t> candidates, near;
    const double box_reach = reach + drift_;
    near.clear();
    for (const std::uint32_t f : candidate_faces(x, box_reach, candidates))
      if (box_distance2(face_box_[f], x) < box_reach * box_reach)
        near.push_back(f);
    if (near.empty())
      return false;

    // one plane: every face flat and interior, its plane within 1e-12 reach of the first's
    const std::array<double, 4> &p0 = face_plane_[near[0]];
    const Vec3 n0(p0[0], p0[1], p0[2]);
    const double plane_tol = 1e-12 * reach;
    for (const std::uint32_t g : near)
      {
        if (!face_flat_[g])
          return false;
        const std::array<double, 4> &pg = face_plane_[g];
        const double sign = Vec3(pg[0], pg[1], pg[2]).dot(n0) >= 0.0 ? 1.0 : -1.0;
        for (unsigned int k = 0; k < 3; ++k)
          if (!(std::abs(pg[k] - sign * p0[k]) * reach <= plane_tol))
            return false;
        if (!(std::abs(pg[3] - sign * p0[3]) <= plane_tol))
          return false;
      }
    const double h = n0.dot(x) - p0[3];
    if (!(std::abs(h) < reach))
      return false;

    // the foot on a face (to 1e-12 reach); no face that shares no node with that one covers
    // it (a second sheet in the same plane: the full sum would count both)
    const Vec3 foot = x - h * n0;
    auto covers = [&](const std::uint32_t g) {
      const MeshFace &face = faces[g];
      const Vec3 ng(face_plane_[g][0], face_plane_[g][1], face_plane_[g][2]);
      const std::array<double, 4> c = edge_sides(face, node_position, ng, foot);
      for (unsigned int k = 0; k < face.n_nodes; ++k)
        {
          const Vec3 e = node_position[face.nodes[k + 1 < face.n_nodes ? k + 1 : 0]] -
                         node_position[face.nodes[k]];
          if (!(c[k] >= -plane_tol * e.lpNorm<1>()))
            return false;
        }
      return true;
    };
    long home = -1;
    for (const std::uint32_t g : near)
      if (covers(g))
        {
          home = g;
          break;
        }
    if (home < 0)
      return false;
    const MeshFace &f0 = faces[home];
    for (const std::uint32_t g : near)
      {
        if (g == std::uint32_t(home))
          continue;
        bool shares = false;
        for (unsigned int a = 0; a < faces[g].n_nodes && !shares; ++a)
          for (unsigned int b = 0; b < f0.n_nodes; ++b)
            shares = shares || faces[g].nodes[a] == f0.nodes[b];
        if (!shares && covers(g))
          return false;
      }
    out.normal = n0;
    out.offset = p0[3];
    out.face = static_cast<std::uint32_t>(home);
    return true;
  }

  FlatContact MeshWall::contact_on_flat_region(const FlatRegion &region, const Vec3 &x,
                                               const double r, MeshContact &out) const
  {
    if (face_flat_.empty() || !(region.face < faces.size()))
      return FlatContact::unresolved; // the wall moves now (no flat regions), or other faces
    const double h = region.normal.dot(x) - region.offset;
    if (!(std::abs(h) < r))
      return FlatContact::none; // the closest point is at least |h| away
    const Vec3 foot = x - h * region.normal;
    // walk across the edge whose line the foot is furthest outside of, to the face holding it
    std::uint32_t f = region.face;
    constexpr unsigned int max_walk = 64;
    for (unsigned int walked = 0; walked < max_walk; ++walked)
      {
        const MeshFace &face = faces[f];
        const Vec3 nf(face_plane_[f][0], face_plane_[f][1], face_plane_[f][2]);
        const std::array<double, 4> c = edge_sides(face, node_position, nf, foot);
        int exit = -1;
        double furthest = 0.0;
        for (unsigned int k = 0; k < face.n_nodes; ++k)
          if (c[k] < 0.0)
            {
              const Vec3 e = node_position[face.nodes[k + 1 < face.n_nodes ? k + 1 : 0]] -
                             node_position[face.nodes[k]];
              // a foot within 1e-12 |e| of the edge's line is on the edge, in both faces
              const double e2 = e.squaredNorm();
              if (!(c[k] < -1e-12 * e2))
                continue;
              const double outside = c[k] / std::sqrt(e2); // −(distance beyond the edge's line)
              if (outside < furthest)
                {
                  furthest = outside;
                  exit = static_cast<int>(k);
                }
            }
        if (exit >= 0)
          {
            const std::uint32_t e = face_edges_[f][exit];
            const std::uint32_t next = edges_[e].face != f ? edges_[e].face : edge_other_face_[e];
            if (next == std::numeric_limits<std::uint32_t>::max())
              return FlatContact::unresolved; // not in the certified region after all
            f = next;
            continue;
          }
        // the foot is in face f: its local coordinates and shape functions
        out.face = f;
        if (face.n_nodes == 3)
          {
            // c_k is the weight of the node opposite edge k, times their sum
            const double sum = c[0] + c[1] + c[2];
            out.xi = c[2] / sum;
            out.eta = c[0] / sum;
            out.shape = {c[1] / sum, out.xi, out.eta, 0.0};
          }
        else
          {
            const FacePoint fp =
              closest_point_on_quad(foot, {node_position[face.nodes[0]], node_position[face.nodes[1]],
                                           node_position[face.nodes[2]], node_position[face.nodes[3]]});
            out.xi = fp.xi;
            out.eta = fp.eta;
            out.shape = fp.shape;
          }
        out.point = foot;
        out.normal = h >= 0.0 ? region.normal : Vec3(-region.normal);
        out.overlap = r - std::abs(h);
        out.effective_radius = r;
        out.weight = 1;
        return FlatContact::touching;
      }
    return FlatContact::unresolved;
  }

  std::span<const std::uint32_t> MeshWall::candidate_faces(const Vec3 &x, const double box_reach,
                                                           std::vector<std::uint32_t> &out) const
  {
    out.clear();
    const double h = cell_size_;
    const double grow = reach_ + skin_;
    const double m = std::max(box_reach - grow, 0.0);
    for (unsigned int k = 0; k < 3; ++k)
      if (!(x[k] + m >= grid_lo_[k] && x[k] - m <= grid_hi_[k]))
        return {}; // outside every grown box: nothing within reach
    if (box_reach <= grow)
      {
        std::size_t cell = 0, stride = 1;
        for (unsigned int k = 0; k < 3; ++k)
          {
            const double u = std::floor((x[k] - grid_lo_[k]) / h);
            if (!(u >= 0.0 && u < double(n_cells_[k])))
              return {};
            cell += stride * std::size_t(u);
            stride *= std::size_t(n_cells_[k]);
          }
        return {cell_faces_.data() + cell_start_[cell], cell_faces_.data() + cell_start_[cell + 1]};
      }
    // a sphere larger than the reach: every cell its extra margin touches, deduplicated
    std::array<std::int32_t, 3> i0, i1;
    for (unsigned int k = 0; k < 3; ++k)
      {
        const double a = std::floor((x[k] - m - grid_lo_[k]) / h);
        const double b = std::floor((x[k] + m - grid_lo_[k]) / h);
        if (b < 0.0 || a >= double(n_cells_[k]))
          return {};
        i0[k] = static_cast<std::int32_t>(std::max(a, 0.0));
        i1[k] = static_cast<std::int32_t>(std::min(b, double(n_cells_[k] - 1)));
      }
    for (std::int32_t iz = i0[2]; iz <= i1[2]; ++iz)
      for (std::int32_t iy = i0[1]; iy <= i1[1]; ++iy)
        for (std::int32_t ix = i0[0]; ix <= i1[0]; ++ix)
          {
            const std::size_t c = (std::size_t(iz) * n_cells_[1] + iy) * n_cells_[0] + ix;
            out.insert(out.end(), cell_faces_.begin() + cell_start_[c],
                       cell_faces_.begin() + cell_start_[c + 1]);
          }
    std::sort(out.begin(), out.end());
    out.erase(std::unique(out.begin(), out.end()), out.end());
    return out;
  }

  bool MeshWall::may_reach(const Vec3 &x, const double distance) const
  {
    if (!broad_phase_valid_)
      return true;
    if (faces.empty())
      return false;
    if (!x.allFinite() || !(distance >= 0.0))
      return true; // let contacts() see it
    thread_local std::vector<std::uint32_t> candidates;
    const double box_reach = distance + drift_;
    for (const std::uint32_t f : candidate_faces(x, box_reach, candidates))
      if (box_distance2(face_box_[f], x) < box_reach * box_reach)
        return true;
    return false;
  }

  long MeshWall::crossed_face(const Vec3 &x, const Vec3 &v, const double dt,
                              const double reach) const
  {
    if (!broad_phase_valid_ || faces.empty() || !x.allFinite() || !v.allFinite())
      return -1;
    thread_local std::vector<std::uint32_t> candidates;
    const std::span<const std::uint32_t> faces_near = candidate_faces(x, reach + drift_, candidates);
    const Vec3 x0 = x - dt * v;
    const bool moving = !node_velocity.empty();
    auto start = [&](const std::uint32_t n) -> Vec3 {
      return moving ? Vec3(node_position[n] - dt * node_velocity[n]) : node_position[n];
    };
    for (const std::uint32_t f : faces_near)
      {
        const MeshFace &face = faces[f];
        const unsigned int n_triangles = face.n_nodes == 4 ? 2 : 1;
        for (unsigned int t = 0; t < n_triangles; ++t)
          {
            const std::uint32_t ia = face.nodes[0], ib = face.nodes[t + 1], ic = face.nodes[t + 2];
            const Vec3 a1 = node_position[ia], b1 = node_position[ib], c1 = node_position[ic];
            const Vec3 a0 = start(ia), b0 = start(ib), c0 = start(ic);
            const double s0 = (b0 - a0).cross(c0 - a0).dot(x0 - a0);
            const double s1 = (b1 - a1).cross(c1 - a1).dot(x - a1);
            if (!((s0 < 0.0 && s1 > 0.0) || (s0 > 0.0 && s1 < 0.0)))
              continue;
            // the crossing, with the signed distance taken as linear in time between its ends
            const double tau = s0 / (s0 - s1);
            const Vec3 p = x0 + tau * (x - x0);
            const Vec3 a = a0 + tau * (a1 - a0), b = b0 + tau * (b1 - b0), c = c0 + tau * (c1 - c0);
            // barycentric coordinates of p projected on the triangle (a, b, c)
            const Vec3 n = (b - a).cross(c - a);
            const double nn = n.squaredNorm();
            if (!(nn > 0.0))
              continue;
            const double u = (c - b).cross(p - b).dot(n) / nn; // weight of a
            const double w = (a - c).cross(p - c).dot(n) / nn; // weight of b
            const double z = 1.0 - u - w;                      // weight of c
            constexpr double slack = -1e-9; // a crossing on a shared edge counts for both faces
            if (u >= slack && w >= slack && z >= slack)
              return static_cast<long>(f);
          }
      }
    return -1;
  }

  void MeshWall::contacts(const Vec3 &x, const double r, std::vector<MeshContact> &out,
                          const ContactSearch search) const
  {
    out.clear();
    if (!broad_phase_valid_)
      throw std::logic_error("mesh wall '" + name +
                             "': contacts() called before update_broad_phase()");
    if (!(r > 0.0) || faces.empty() || !x.allFinite())
      return;

    // Points closer than `tol` are one point: the same closest point reached through different
    // cells (a face's point on its edge and that edge's point) differs by round-off only, a few
    // ulps of the coordinates; distinct critical points closer than 1e-9 r have overlaps and
    // normals equal to ~1e-9, so merging them changes the force by that much and keeps it
    // continuous.
    const double tol = 1e-9 * r + 1e-13 * x.cwiseAbs().maxCoeff();
    // cells up to r + tol are taken, so that the terms of one point, whose distances differ by
    // round-off, are in or out together; clusters beyond r are dropped at the end
    const double reach2 = (r + tol) * (r + tol);

    thread_local Scratch scratch;
    Scratch &s = scratch;
    s.faces.clear();
    s.edges.clear();
    s.nodes.clear();
    s.terms.clear();

    // 1. broad phase: the cell of x holds every face whose box at the build, grown by
    //    reach_ + skin_, contains x; a face within r + tol now is within r + tol + drift_ of
    //    its box at the build
    const double box_reach = r + tol + drift_;
    const std::span<const std::uint32_t> faces_near = candidate_faces(x, box_reach, s.faces);

    // 2. the faces whose box at the build is within reach: most candidates of a cell are out of
    //    reach of this sphere
    s.near.clear();
    for (const std::uint32_t f : faces_near)
      if (box_distance2(face_box_[f], x) < box_reach * box_reach)
        s.near.push_back(f);
    if (s.near.empty())
      return;

    // 3. a flat region (see ContactSearch): one face's closest point is the contact
    if (search == ContactSearch::shortcuts && !face_flat_.empty() &&
        flat_region_contact(x, r, tol, s.near, out))
      return;

    // 4. faces: closest point on each; an edge or vertex is no closer than its faces, so only
    //    the edges and vertices of faces within reach are candidates
    for (const std::uint32_t f : s.near)
      {
        const MeshFace &face = faces[f];
        const FacePoint fp =
          face.n_nodes == 3 ?
            closest_point_on_triangle(x, node_position[face.nodes[0]],
                                      node_position[face.nodes[1]], node_position[face.nodes[2]]) :
            closest_point_on_quad(x, {node_position[face.nodes[0]], node_position[face.nodes[1]],
                                      node_position[face.nodes[2]], node_position[face.nodes[3]]});
        if (!(fp.distance_squared < reach2))
          continue;
        s.terms.push_back(
          {fp.point, fp.distance_squared, 1, fp.on_boundary ? 2 : 3, f, fp.xi, fp.eta, fp.shape});
        const std::uint8_t mask = face_mask_[f];
        for (unsigned int k = 0; k < face.n_nodes; ++k)
          {
            if (mask & (1u << k))
              s.edges.push_back(face_edges_[f][k]);
            if (mask & (16u << k))
              s.nodes.push_back(face.nodes[k]);
          }
      }
    if (s.terms.empty())
      return;
    // an interior edge or vertex within reach has all its faces (two or more) within reach: a
    // single face within reach is the contact, and steps 5 to 7 would find nothing to add
    const bool single_face = s.terms.size() == 1;
    if (single_face)
      s.edges.clear(), s.nodes.clear();

    // 5. interior edges (boundary edges have coefficient 0)
    std::sort(s.edges.begin(), s.edges.end());
    s.edges.erase(std::unique(s.edges.begin(), s.edges.end()), s.edges.end());
    for (const std::uint32_t e : s.edges)
      {
        const Edge &edge = edges_[e];
        const Vec3 &a = node_position[edge.a];
        const Vec3 ab = node_position[edge.b] - a;
        const double t = segment_parameter(x, a, ab);
        const Vec3 q = a + t * ab;
        const double d2 = (x - q).squaredNorm();
        if (!(d2 < reach2))
          continue;
        const MeshFace &face = faces[edge.face];
        const unsigned int type = face.n_nodes == 3 ? 0 : 1;
        const unsigned int k0 = edge.local, k1 = (edge.local + 1) % face.n_nodes;
        Term term{q, d2, edge.coefficient, 1, edge.face,
                  (1.0 - t) * corner_xi[type][k0] + t * corner_xi[type][k1],
                  (1.0 - t) * corner_eta[type][k0] + t * corner_eta[type][k1],
                  {0.0, 0.0, 0.0, 0.0}};
        term.shape[k0] = 1.0 - t;
        term.shape[k1] = t;
        s.terms.push_back(term);
      }

    // 6. interior vertices
    std::sort(s.nodes.begin(), s.nodes.end());
    s.nodes.erase(std::unique(s.nodes.begin(), s.nodes.end()), s.nodes.end());
    for (const std::uint32_t v : s.nodes)
      {
        const double d2 = (x - node_position[v]).squaredNorm();
        if (!(d2 < reach2))
          continue;
        const unsigned int f = node_face_[v], k = node_local_[v];
        const unsigned int type = faces[f].n_nodes == 3 ? 0 : 1;
        Term term{node_position[v], d2, node_coefficient_[v], 0, f, corner_xi[type][k],
                  corner_eta[type][k], {0.0, 0.0, 0.0, 0.0}};
        term.shape[k] = 1.0;
        s.terms.push_back(term);
      }

    // 7. one cluster per point: union of terms closer than tol, by a sweep along a direction
    //    that no mesh is aligned with (along x, the nodes of a structured mesh share their x)
    const std::uint32_t n = static_cast<std::uint32_t>(s.terms.size());
    s.order.resize(n);
    s.parent.resize(n);
    s.key.resize(n);
    const Vec3 sweep(0.8173204782211260, 0.4786119917736827, 0.3208080379460874); // unit, no rational slope
    for (std::uint32_t i = 0; i < n; ++i)
      s.key[i] = s.terms[i].point.dot(sweep);
    std::iota(s.order.begin(), s.order.end(), 0u);
    std::iota(s.parent.begin(), s.parent.end(), 0u);
    std::sort(s.order.begin(), s.order.end(),
              [&s](const std::uint32_t i, const std::uint32_t j) { return s.key[i] < s.key[j]; });
    const double tol2 = tol * tol;
    for (std::uint32_t a = 0; a < n; ++a)
      for (std::uint32_t b = a + 1; b < n; ++b)
        {
          const Term &ta = s.terms[s.order[a]], &tb = s.terms[s.order[b]];
          if (s.key[s.order[b]] - s.key[s.order[a]] > 1.001 * tol)
            break;
          if ((ta.point - tb.point).squaredNorm() <= tol2)
            {
              const std::uint32_t ra = find_root(s.parent, s.order[a]);
              const std::uint32_t rb = find_root(s.parent, s.order[b]);
              if (ra != rb)
                s.parent[std::max(ra, rb)] = std::min(ra, rb);
            }
        }
    s.weight.assign(n, 0);
    s.best.assign(n, n);
    for (std::uint32_t i = 0; i < n; ++i)
      {
        const std::uint32_t root = find_root(s.parent, i);
        s.weight[root] += s.terms[i].coefficient;
        if (s.best[root] == n || better(s.terms[i], s.terms[s.best[root]]))
          s.best[root] = i;
      }

    // 8. a contact per cluster with a non-zero Euler weight
    for (std::uint32_t i = 0; i < n; ++i)
      {
        if (s.parent[i] != i || s.weight[i] == 0)
          continue;
        const Term &t = s.terms[s.best[i]];
        const double distance = std::sqrt(t.distance_squared);
        if (!(distance < r))
          continue;
        MeshContact c;
        c.face = t.face;
        c.xi = t.xi;
        c.eta = t.eta;
        c.shape = t.shape;
        c.point = t.point;
        c.overlap = r - distance;
        c.effective_radius = r;
        c.weight = s.weight[i];
        // the normal is x − point normalised, unless that is (within the point tolerance)
        // along the face normal — always so inside a face, and over an edge or vertex of a flat
        // surface: then the face normal itself, exact to round-off even when the centre is
        // (nearly) on the surface; its side is the centre's (+ on the surface itself)
        const Vec3 d = x - t.point;
        const Vec3 nf = face_normal(t.face, t.xi, t.eta);
        const double dn = d.dot(nf);
        if (t.rank == 3 || (d - dn * nf).squaredNorm() <= tol2)
          c.normal = dn >= 0.0 ? nf : Vec3(-nf);
        else
          c.normal = d / distance;
        out.push_back(c);
      }
    std::sort(out.begin(), out.end(), [](const MeshContact &a, const MeshContact &b) {
      if (a.face != b.face)
        return a.face < b.face;
      if (a.xi != b.xi)
        return a.xi < b.xi;
      return a.eta < b.eta;
    });
  }

  Vec3 MeshWall::velocity_at(const MeshContact &c) const
  {
    Vec3 v = surface_velocity - surface_velocity.dot(c.normal) * c.normal;
    if (!node_velocity.empty())
      {
        const MeshFace &face = faces[c.face];
        for (unsigned int k = 0; k < face.n_nodes; ++k)
          v += c.shape[k] * node_velocity[face.nodes[k]];
      }
    return v;
  }

  void MeshWall::advance(const double dt)
  {
    if (!prescribed_motion)
      return;
    const bool moving = !angular_velocity.isZero(0.0) || !velocity.isZero(0.0);
    if (moving)
      {
        const Eigen::Matrix3d q = rotation(angular_velocity, dt);
        for (Vec3 &x : node_position)
          x = pivot + q * (x - pivot) + dt * velocity;
        pivot += dt * velocity;
        nodes_moved_ = true;
      }
    else if (rigid_velocity_set_ && !nodes_moved_ && node_velocity.size() == node_position.size() &&
             rigid_velocity_ == velocity && rigid_omega_ == angular_velocity && rigid_pivot_ == pivot)
      return; // at rest, and node_velocity already holds the (zero) rigid velocity
    node_velocity.resize(node_position.size());
    double v2 = 0.0;
    for (std::size_t i = 0; i < node_position.size(); ++i)
      {
        node_velocity[i] = velocity + angular_velocity.cross(node_position[i] - pivot);
        v2 = std::max(v2, node_velocity[i].squaredNorm());
      }
    max_node_speed_ = std::sqrt(v2);
    rigid_velocity_set_ = true;
    rigid_velocity_ = velocity;
    rigid_omega_ = angular_velocity;
    rigid_pivot_ = pivot;
  }

  void MeshWall::validate() const
  {
    const std::string who = "mesh wall '" + name + "'";
    const std::size_t n = node_position.size();
    for (std::size_t i = 0; i < n; ++i)
      if (!node_position[i].allFinite())
        throw InvalidParameter(who + ": node " + std::to_string(i),
                               "non-finite position; node coordinates must be finite");
    if (!node_velocity.empty() && node_velocity.size() != n)
      throw InvalidParameter(who + ": node_velocity",
                             std::to_string(node_velocity.size()) +
                               " velocities for " + std::to_string(n) +
                               " nodes; give one per node, or none (all at rest)");
    for (std::size_t f = 0; f < faces.size(); ++f)
      {
        const MeshFace &face = faces[f];
        const std::string what = who + ": face " + std::to_string(f) + " (id " +
                                 std::to_string(face.id) + ")";
        if (face.n_nodes != 3 && face.n_nodes != 4)
          throw InvalidParameter(what, "n_nodes = " + std::to_string(face.n_nodes) +
                                         "; a face is a triangle (3) or a bilinear quad (4)");
        for (unsigned int k = 0; k < face.n_nodes; ++k)
          {
            if (face.nodes[k] >= n)
              throw InvalidParameter(what, "node index " + std::to_string(face.nodes[k]) +
                                             " is out of range: the wall has " +
                                             std::to_string(n) + " nodes");
            for (unsigned int j = 0; j < k; ++j)
              if (face.nodes[j] == face.nodes[k])
                throw InvalidParameter(what, "degenerate: node " +
                                               std::to_string(face.nodes[k]) +
                                               " appears twice");
          }
        const unsigned int m = face.n_nodes;
        double longest2 = 0.0;
        for (unsigned int k = 0; k < m; ++k)
          longest2 = std::max(longest2, (node_position[face.nodes[(k + 1) % m]] -
                                         node_position[face.nodes[k]])
                                          .squaredNorm());
        // corner normals (x_{k+1} − x_k) × (x_{k−1} − x_k): non-zero, and for a quad all on one
        // side — a quad given in lexicographic (deal.II) order instead of cyclic order is a
        // self-intersecting bow tie, whose corner normals alternate
        Vec3 first = Vec3::Zero();
        for (unsigned int k = 0; k < m; ++k)
          {
            const Vec3 &xk = node_position[face.nodes[k]];
            const Vec3 nk = (node_position[face.nodes[(k + 1) % m]] - xk)
                              .cross(node_position[face.nodes[(k + m - 1) % m]] - xk);
            if (!(nk.norm() > degenerate_area * longest2))
              throw InvalidParameter(what, "degenerate: zero area at node " +
                                             std::to_string(face.nodes[k]) +
                                             " (collinear or coincident nodes)");
            if (k == 0)
              first = nk;
            else if (!(nk.dot(first) > 0.0))
              throw InvalidParameter(what,
                                     "the quad folds over itself: its nodes must be in cyclic "
                                     "order around the face (0, 1, 2, 3), not lexicographic");
            if (m == 3)
              break; // a triangle has one normal
          }
      }
  }

  NodeMergeReport merge_coincident_nodes(MeshWall &wall, const double tolerance)
  {
    require_in_range("mesh wall '" + wall.name + "': node merge tolerance", tolerance, 0.0, 1e300,
                     "0 <= tolerance [m]");
    const std::size_t n = wall.node_position.size();
    const std::vector<Vec3> &x = wall.node_position;
    std::vector<std::uint32_t> rep(n);
    std::iota(rep.begin(), rep.end(), 0u);
    if (tolerance == 0.0)
      {
        // exact: equal coordinates are neighbours in lexicographic order; the lowest index of
        // each run represents it
        std::vector<std::uint32_t> order(n);
        std::iota(order.begin(), order.end(), 0u);
        auto less = [&x](const std::uint32_t i, const std::uint32_t j) {
          if (x[i].x() != x[j].x())
            return x[i].x() < x[j].x();
          if (x[i].y() != x[j].y())
            return x[i].y() < x[j].y();
          if (x[i].z() != x[j].z())
            return x[i].z() < x[j].z();
          return i < j;
        };
        std::sort(order.begin(), order.end(), less);
        for (std::size_t k = 1; k < n; ++k)
          if (x[order[k]] == x[order[k - 1]])
            rep[order[k]] = rep[order[k - 1]];
      }
    else
      {
        // within a tolerance: a hash grid of cell `tolerance`; each node joins the first earlier
        // representative within tolerance in its 27 neighbouring cells
        struct Key
        {
          std::int64_t i, j, k;
          bool operator==(const Key &o) const { return i == o.i && j == o.j && k == o.k; }
        };
        struct Hash
        {
          std::size_t operator()(const Key &q) const
          {
            return std::size_t(std::uint64_t(q.i) * 73856093u ^ std::uint64_t(q.j) * 19349663u ^
                               std::uint64_t(q.k) * 83492791u);
          }
        };
        std::unordered_map<Key, std::vector<std::uint32_t>, Hash> grid;
        grid.reserve(n);
        const double tol2 = tolerance * tolerance;
        for (std::uint32_t v = 0; v < n; ++v)
          {
            const Key key{static_cast<std::int64_t>(std::floor(x[v].x() / tolerance)),
                          static_cast<std::int64_t>(std::floor(x[v].y() / tolerance)),
                          static_cast<std::int64_t>(std::floor(x[v].z() / tolerance))};
            bool found = false;
            for (std::int64_t di = -1; di <= 1 && !found; ++di)
              for (std::int64_t dj = -1; dj <= 1 && !found; ++dj)
                for (std::int64_t dk = -1; dk <= 1 && !found; ++dk)
                  {
                    const auto it = grid.find({key.i + di, key.j + dj, key.k + dk});
                    if (it == grid.end())
                      continue;
                    for (const std::uint32_t u : it->second)
                      if ((x[u] - x[v]).squaredNorm() <= tol2)
                        {
                          rep[v] = u;
                          found = true;
                          break;
                        }
                  }
            if (!found)
              grid[key].push_back(v);
          }
      }

    NodeMergeReport report;
    std::vector<MeshFace> kept;
    kept.reserve(wall.faces.size());
    std::vector<char> used(n, 0);
    for (MeshFace face : wall.faces)
      {
        bool repeated = false;
        for (unsigned int k = 0; k < face.n_nodes && k < 4; ++k)
          {
            if (face.nodes[k] < n)
              face.nodes[k] = rep[face.nodes[k]];
            for (unsigned int j = 0; j < k; ++j)
              repeated = repeated || face.nodes[j] == face.nodes[k];
          }
        if (repeated)
          {
            ++report.faces_removed;
            continue;
          }
        for (unsigned int k = 0; k < face.n_nodes && k < 4; ++k)
          if (face.nodes[k] < n)
            used[face.nodes[k]] = 1;
        kept.push_back(face);
      }
    // compact: the used nodes keep their order
    std::vector<std::uint32_t> new_index(n, 0);
    std::vector<Vec3> position, velocity;
    const bool has_velocity = wall.node_velocity.size() == n && n > 0;
    for (std::size_t v = 0; v < n; ++v)
      if (used[v])
        {
          new_index[v] = static_cast<std::uint32_t>(position.size());
          position.push_back(x[v]);
          if (has_velocity)
            velocity.push_back(wall.node_velocity[v]);
        }
    for (MeshFace &face : kept)
      for (unsigned int k = 0; k < face.n_nodes && k < 4; ++k)
        if (face.nodes[k] < n)
          face.nodes[k] = new_index[face.nodes[k]];
    report.nodes_removed = n - position.size();
    wall.node_position = std::move(position);
    if (has_velocity)
      wall.node_velocity = std::move(velocity);
    wall.faces = std::move(kept);
    return report;
  }
} // namespace dem
