#include <dem/contact/restitution.h>
#include <dem/core/error.h>

#include <cmath>
#include <map>
#include <mutex>
#include <numbers>

namespace dem
{
  namespace
  {
    /// Phase ω_d t at which the contact ends.
    double end_phase(const double z, const NormalForceSign sign)
    {
      if (sign == NormalForceSign::tensile_allowed)
        return std::numbers::pi;
      const double s = std::sqrt(1.0 - z * z);
      return std::atan2(2.0 * z * s, 2.0 * z * z - 1.0);
    }
  } // namespace

  double restitution_linear(const double z, const NormalForceSign sign)
  {
    require_in_range("NDAMP", z, 0.0, 1.0, "0 <= NDAMP <= 1");
    if (z == 1.0)
      return sign == NormalForceSign::tensile_allowed ? 0.0 : std::exp(-2.0);
    const double s = std::sqrt(1.0 - z * z);
    return std::exp(-z * end_phase(z, sign) / s);
  }

  double ndamp_for_restitution(const double e, const NormalForceSign sign)
  {
    const double e_min = restitution_linear(1.0, sign);
    if (!(e >= e_min && e <= 1.0))
      throw InvalidParameter("restitution", e,
                             sign == NormalForceSign::tensile_allowed
                               ? "0 <= e <= 1"
                               : "exp(-2) = 0.1353 <= e <= 1 (repulsive-only linear law)");
    if (e == e_min)
      return 1.0; // tensile e(ζ) underflows to 0 from ζ ≈ 0.99999 on; bisection would stop there
    double lo = 0.0, hi = 1.0; // e decreases monotonically with NDAMP
    for (int k = 0; k < 200 && hi - lo > 1e-15; ++k)
      {
        const double mid = 0.5 * (lo + hi);
        (restitution_linear(mid, sign) > e ? lo : hi) = mid;
      }
    return 0.5 * (lo + hi);
  }

  double contact_duration_linear(const double k, const double m, const double z,
                                 const NormalForceSign sign)
  {
    require_in_range("NDAMP", z, 0.0, 1.0 - 1e-15, "0 <= NDAMP < 1 (a finite contact duration)");
    const double omega_d = std::sqrt(k / m) * std::sqrt(1.0 - z * z);
    return end_phase(z, sign) / omega_d;
  }

  double max_overlap_linear(const double k, const double m, const double z, const double v0)
  {
    const double omega = std::sqrt(k / m);
    if (z == 0.0)
      return v0 / omega;
    if (z >= 1.0)
      return v0 / omega * std::exp(-1.0); // critically damped: v0 t e^{-ωt} at ωt = 1
    const double s = std::sqrt(1.0 - z * z);
    return v0 / omega * std::exp(-z / s * std::atan(s / z));
  }

  double max_overlap_hertz(const double e_star, const double r_eff, const double m_eff,
                           const double v0)
  {
    return std::pow(15.0 * m_eff * v0 * v0 / (16.0 * e_star * std::sqrt(r_eff)), 0.4);
  }

  double contact_duration_hertz(const double e_star, const double r_eff, const double m_eff,
                                const double v0)
  {
    // ∫₀¹ dx/√(1−x^{5/2}) = √π Γ(7/5)/Γ(9/10)
    const double integral =
      std::sqrt(std::numbers::pi) * std::tgamma(1.4) / std::tgamma(0.9);
    return 2.0 * integral * max_overlap_hertz(e_star, r_eff, m_eff, v0) / v0;
  }

  double tsuji_beta(const double e)
  {
    require_in_range("restitution", e, 1e-300, 1.0, "0 < e <= 1");
    const double l = std::log(e);
    return l / std::sqrt(l * l + std::numbers::pi * std::numbers::pi);
  }

  double restitution_hertz_tsuji(const double gamma, const NormalForceSign sign)
  {
    const double c = gamma * std::sqrt(1.5);
    const bool clip = sign == NormalForceSign::repulsive_only;
    auto acc = [&](const double x, const double v) {
      const double xp = std::max(x, 0.0);
      const double f = -xp * std::sqrt(xp) - c * std::sqrt(std::sqrt(xp)) * v;
      return clip ? std::min(f, 0.0) : f;
    };
    // x^{1/4} is not smooth at t = 0: start one step in from the series
    // x = t − (16/45) c t^{9/4}, x' = 1 − (4/5) c t^{5/4}
    const double h = 2e-4;
    double x = h - 16.0 / 45.0 * c * std::pow(h, 2.25), v = 1.0 - 0.8 * c * std::pow(h, 1.25);
    for (long step = 0; step < 10000000; ++step)
      {
        const double k1x = v, k1v = acc(x, v);
        const double k2x = v + 0.5 * h * k1v, k2v = acc(x + 0.5 * h * k1x, v + 0.5 * h * k1v);
        const double k3x = v + 0.5 * h * k2v, k3v = acc(x + 0.5 * h * k2x, v + 0.5 * h * k2v);
        const double k4x = v + h * k3v, k4v = acc(x + h * k3x, v + h * k3v);
        const double x_new = x + h / 6.0 * (k1x + 2.0 * k2x + 2.0 * k3x + k4x);
        const double v_new = v + h / 6.0 * (k1v + 2.0 * k2v + 2.0 * k3v + k4v);
        if (x_new <= 0.0 && step > 0)
          {
            // separation within this step: the force near x = 0 is tiny, v is nearly constant
            return -v_new;
          }
        x = x_new;
        v = v_new;
        if (v > 0.0 && x < 1e-300)
          return 0.0; // never separates (not reached for γ of physical restitution)
      }
    return 0.0;
  }

  double tsuji_damping_coefficient(const double e, const NormalForceSign sign)
  {
    const double closed_form = 2.0 * std::sqrt(5.0 / 6.0) * std::abs(tsuji_beta(e));
    if (sign == NormalForceSign::tensile_allowed || e == 1.0)
      return closed_form;
    static std::mutex mutex;
    static std::map<double, double> cache;
    const std::lock_guard<std::mutex> lock(mutex);
    if (const auto it = cache.find(e); it != cache.end())
      return it->second;
    // e(γ) decreases monotonically; clipping only raises e, so γ ≥ the closed form
    double lo = closed_form, hi = std::max(2.0 * closed_form, 1.0);
    while (restitution_hertz_tsuji(hi, sign) > e)
      {
        lo = hi;
        hi *= 2.0;
        if (hi > 1e6)
          throw InvalidParameter("restitution", e,
                                 "a restitution reachable by the repulsive-only Hertz law");
      }
    for (int k = 0; k < 48 && hi - lo > 1e-12 * hi; ++k)
      {
        const double mid = 0.5 * (lo + hi);
        (restitution_hertz_tsuji(mid, sign) > e ? lo : hi) = mid;
      }
    return cache[e] = 0.5 * (lo + hi);
  }
} // namespace dem
