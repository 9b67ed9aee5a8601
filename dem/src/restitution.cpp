#include <dem/contact/restitution.h>
#include <dem/core/error.h>

#include <cmath>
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
} // namespace dem
