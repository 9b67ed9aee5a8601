#pragma once
/// @file
/// Closed forms of a single normal impact, used to set up scenes and to verify the kernels.

#include <dem/contact/interaction_parameters.h>

namespace dem
{
  /**
   * Coefficient of restitution of the linear spring–dashpot with damping ratio ζ = NDAMP (eq. 7
   * makes NDAMP exactly the damping ratio of the contact oscillator):
   * - tensile_allowed: the contact lasts until d_int = 0, e = exp(−πζ/√(1−ζ²)); e(1) = 0.
   * - repulsive_only: the contact ends when K d + D ḋ = 0, at phase φ = atan2(2ζ√(1−ζ²), 2ζ²−1)
   *   of the damped oscillation, and e = exp(−ζφ/√(1−ζ²)); e(1) = e⁻².
   * Valid for 0 ≤ ζ ≤ 1.
   */
  double restitution_linear(const double ndamp, const NormalForceSign sign);

  /// Inverse of restitution_linear(): the NDAMP that gives restitution e (bisection to 1e-14).
  /// Throws InvalidParameter when e is not reachable (e < e⁻² for repulsive_only, e ∉ [0, 1]).
  double ndamp_for_restitution(const double restitution, const NormalForceSign sign);

  /// Duration of the linear contact [s] for stiffness K and effective mass m* (ζ < 1):
  /// φ/ω_d with ω_d = √(K/m*)·√(1−ζ²), φ = π (tensile) or as in restitution_linear().
  double contact_duration_linear(const double stiffness, const double m_eff, const double ndamp,
                                 const NormalForceSign sign);

  /// Largest overlap of a linear contact hit at normal speed v₀ [m]:
  /// (v₀/ω)·exp(−ζ/√(1−ζ²)·atan(√(1−ζ²)/ζ)).
  double max_overlap_linear(const double stiffness, const double m_eff, const double ndamp,
                            const double impact_speed);

  /// Largest overlap of an undamped Hertz contact, (15 m* v₀² / (16 E* √R*))^{2/5} [m].
  double max_overlap_hertz(const double e_star, const double r_eff, const double m_eff,
                           const double impact_speed);

  /// Duration of an undamped Hertz contact [s]: 2·I·d_max/v₀ with
  /// I = ∫₀¹ dx/√(1−x^{5/2}) = 1.4716...
  double contact_duration_hertz(const double e_star, const double r_eff, const double m_eff,
                                const double impact_speed);

  /// β of the Tsuji form, ln e / √(ln² e + π²) (negative for e < 1).
  double tsuji_beta(const double restitution);

  /**
   * Restitution of a Hertz contact with Tsuji-form damping D = γ·sqrt(m* S_n), S_n = 2E*√(R*d).
   * The impact is self-similar: in units of d₀ = (m* v₀²/K)^{2/5}, K = 4/3 E*√R*, it reads
   * x'' = −x^{3/2} − γ√(3/2)·x^{1/4}x', x(0) = 0, x'(0) = 1, so e depends on γ alone. Solved with
   * RK4 (error about 1e-6, limited by the x^{1/4} kinks at impact and separation); with
   * repulsive_only the force is clipped at zero.
   */
  double restitution_hertz_tsuji(const double gamma, const NormalForceSign sign);

  /**
   * The γ that makes restitution_hertz_tsuji() equal e, 0 < e ≤ 1. With tensile_allowed this is
   * the closed form 2√(5/6)·|β(e)|, which is exact for this model; with repulsive_only, where that
   * closed form would give a larger e (0.550 instead of 0.5), γ is found by bisection.
   */
  double tsuji_damping_coefficient(const double restitution, const NormalForceSign sign);
} // namespace dem
