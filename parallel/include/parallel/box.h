#pragma once
/// @file
/// Axis-aligned boxes: a rank's sub-domain and the distance rule of the ghost layer.

#include <dem/core/types.h>

#include <algorithm>
#include <limits>

namespace parallel
{
  /**
   * An axis-aligned box [lo, hi] [m]. A side of a sub-domain that lies on the outside of the
   * decomposition is unbounded: its bound is ∓infinity.
   */
  struct Box
  {
    /// Lower corner [m].
    dem::Vec3 lo = dem::Vec3::Constant(-std::numeric_limits<double>::infinity());
    /// Upper corner [m].
    dem::Vec3 hi = dem::Vec3::Constant(std::numeric_limits<double>::infinity());

    /// Whether x lies in the closed box lo ≤ x ≤ hi.
    bool contains_closed(const dem::Vec3 &x) const
    {
      return (x.array() >= lo.array()).all() && (x.array() <= hi.array()).all();
    }
  };

  /**
   * Squared Euclidean distance [m²] from a point to the closed box:
   * d² = Σ_k e_k², e_k = max(lo_k − x_k, 0, x_k − hi_k); 0 inside. Unbounded sides contribute 0.
   * Each e_k is one subtraction, so a point at distance e along one axis only gives d² = fl(e·e).
   */
  inline double squared_distance(const dem::Vec3 &x, const Box &b)
  {
    double d2 = 0.0;
    for (int k = 0; k < 3; ++k)
      {
        const double e = std::max({b.lo[k] - x[k], 0.0, x[k] - b.hi[k]});
        d2 += e * e;
      }
    return d2;
  }

  /**
   * The ghost rule: a particle of centre x and radius r is sent as a ghost to a rank whose box is b
   * if the particle reaches within h of the box, d²(x, b) ≤ (r + h)², `h` being the cut-off
   * (largest radius of a possible partner + skin + any interaction range beyond touching).
   * Why it is enough: a partner j of centre x_j in b touches (within skin s) when
   * |x − x_j| ≤ r + r_j + s, and d(x, b) ≤ |x − x_j|; so h = r_max + s catches every such pair.
   */
  inline bool within_reach(const dem::Vec3 &x, const double r, const Box &b, const double h)
  {
    const double reach = r + h;
    return squared_distance(x, b) <= reach * reach;
  }
} // namespace parallel
