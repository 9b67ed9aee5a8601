#pragma once
/// @file
/// Tangential sub-models: none, and the incremental spring–dashpot capped by Coulomb, eq. (8).

#include <dem/contact/interaction_coefficients.h>
#include <dem/core/types.h>

#include <cmath>

namespace dem::contact::tangential
{
  /// No tangential force: a central force system (with no rolling model, 3 DOF per particle).
  struct None
  {
    static constexpr const char *name = "none";
    static constexpr bool has_history = false;
  };

  /// What the Coulomb slider did in one evaluation (for the energy tally).
  struct CoulombSlip
  {
    bool sliding = false; ///< the force was capped at μ|F_n|
    /// ½ k_t (|ξ|² − |ξ_rotated|²) when sliding: the change of the spring's energy in the step,
    /// ξ_rotated being the history before this step's increment [J].
    double spring_energy_change = 0.0;
  };

  /**
   * Incremental tangential spring with history ξ (the elastic tangential displacement):
   * each step ξ is rotated into the current contact plane (projected and rescaled to its length),
   * then ξ += v_t^{n+1/2} Δt and F_t = −k_t ξ − D_t v_t^{n+1}. If |F_t| > μ|F_n| (eq. 8, F_n the total normal
   * force of eqs. 5 and 6) the force is capped to μ|F_n| and ξ is reset so that the spring alone
   * carries the capped force minus the dashpot: ξ = −(F_t + D_t v_t)/k_t.
   */
  struct Coulomb
  {
    static constexpr const char *name = "coulomb";
    static constexpr bool has_history = true;

    /// Returns the tangential force on particle i; updates the history `xi` in place.
    /// `v_t_mid`: tangential slip velocity at t^{n+1/2} (moves the spring); `v_t`: at t^{n+1}
    /// (the dashpot). With `slip`, reports whether the force was capped and how the spring's
    /// energy changed (for the energy tally, see dem/system/energy.h).
    static Vec3 force(const InteractionCoefficients &c, const double k_t, const double d_t,
                      const Vec3 &normal, const Vec3 &v_t_mid, const Vec3 &v_t, const double f_n,
                      const double dt, Vec3 &xi, CoulombSlip *slip = nullptr)
    {
      // rotate the spring into the current tangent plane, keeping its length
      const double old_norm2 = xi.squaredNorm();
      xi -= xi.dot(normal) * normal;
      const double new_norm2 = xi.squaredNorm();
      if (new_norm2 > 0.0)
        xi *= std::sqrt(old_norm2 / new_norm2);
      const double rotated_norm2 = new_norm2 > 0.0 ? old_norm2 : 0.0;
      xi += dt * v_t_mid;

      Vec3 f_t = -k_t * xi - d_t * v_t;
      const double f_max = c.fric * std::abs(f_n); // eq. (8)
      const double f_t2 = f_t.squaredNorm();
      if (f_t2 > f_max * f_max)
        {
          f_t *= f_max / std::sqrt(f_t2);
          xi = -(f_t + d_t * v_t) / k_t;
          if (slip)
            *slip = {true, 0.5 * k_t * (xi.squaredNorm() - rotated_norm2)};
        }
      return f_t;
    }
  };
} // namespace dem::contact::tangential
