#pragma once
/// @file
/// Rolling sub-models: none, and the constant resisting torque of eq. (9) (the elastic–plastic
/// spring–dashpot is in epsd.h).

#include <dem/contact/interaction_coefficients.h>
#include <dem/core/types.h>

namespace dem::contact::rolling
{
  /// No rolling resistance.
  struct None
  {
    static constexpr const char *name = "none";
    static constexpr bool has_history = false;
  };

  /**
   * Eq. (9): a torque of magnitude M_r = μ_r R* F_n on particle i, opposing the relative rolling
   * angular velocity ω_r (the part of ω_i − ω_j in the tangent plane; twisting is not resisted).
   * R* is the effective radius (r against a wall). Below a relative rolling rate of 1e-12 rad/s
   * no torque is applied. Like every constant-torque model it oscillates around ω_r = 0 with an
   * amplitude of M_r Δt / I once rolling has stopped.
   */
  struct ConstantTorque
  {
    static constexpr const char *name = "constant-torque";
    static constexpr bool has_history = false;

    /// Torque on particle i; the partner receives the opposite.
    static Vec3 torque(const InteractionCoefficients &c, const double r_eff, const double f_n,
                       const Vec3 &omega_roll)
    {
      const double w = omega_roll.norm();
      if (w < 1e-12)
        return Vec3::Zero();
      return (-c.fricr * r_eff * std::abs(f_n) / w) * omega_roll; // eq. (9)
    }
  };
} // namespace dem::contact::rolling
