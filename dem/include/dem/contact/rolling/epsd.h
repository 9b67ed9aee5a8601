#pragma once
/// @file
/// Rolling sub-model: the elastic–plastic spring–dashpot (EPSD) of Ai, Chen, Rotter & Ooi (2011),
/// "Assessment of rolling resistance models in discrete element simulations", Powder Technol.
/// 206, 269–282, their model type C.

#include <dem/contact/interaction_coefficients.h>
#include <dem/core/types.h>

#include <cmath>

namespace dem::contact::rolling
{
  /// What the EPSD slider did in one evaluation (for the energy tally).
  struct EpsdSlip
  {
    bool plastic = false; ///< the spring was capped at M_r (full mobilisation)
    /// |q|² after the rotation into the current tangent plane, before this step's increment: the
    /// spring as it was at the last evaluation [m²].
    double rotated_norm2 = 0.0;
    /// ½ k_t (|q|² − |q_rotated|²) when plastic: the change of the spring's energy [J].
    double spring_energy_change = 0.0;
    /// C_r |ω_r|² of the viscous part (0 when plastic) [W].
    double damping_power = 0.0;
  };

  /**
   * Elastic–plastic spring–dashpot rolling resistance (Ai et al. 2011, model C): a rolling spring
   * whose torque M_k grows by −k_r ω_r Δt per step and is capped at the torque of eq. (9),
   * M_r = FRICR · r_roll · |F_n| (r_roll the rolling radius of the scene, RollingRadius), plus a
   * viscous torque M_d = −C_r ω_r while the spring is below the cap. Once rolling stops the
   * spring holds the sphere elastically instead of reversing a constant torque every step, so
   * there is no chatter of amplitude M_r Δt / I (ConstantTorque).
   *
   * <h4>The stored variable</h4>
   * The history is the rolling displacement q [m] (a vector in the tangent plane, along the
   * relative rolling rotation), with M_k = −k_t r_roll q; it is incremented by
   * q += r_roll ω_r^{n+1/2} Δt, so that M_k changes by −k_r ω_r Δt with
   *
   *     k_r = k_t · r_roll²,
   *
   * k_t the tangential stiffness of the normal law (SHEARK·K_n, or Mindlin's 8G*√(R*d)). This is
   * Iwashita & Oda's (1998) rolling stiffness, LIGGGHTS' `epsd2`, chosen over Ai et al.'s
   * k_r = 2.25 k_n μ_r² R_r² because (a) it needs no parameter beyond those of eq. (9): the cap is
   * then k_t |q| ≤ FRICR |F_n|, a Coulomb slider with FRICR in place of FRIC on the displacement
   * of the contact point due to rolling, independent of the radius convention; (b) storing a
   * displacement scaled by the current stiffness (like the tangential ξ, coulomb.h) unloads the
   * spring with the overlap by itself for Hertz–Mindlin and gives it the state energy ½ k_t |q|²,
   * which the energy tally books exactly. The cost: a stiffer rotation. With the tangential spring
   * and the rolling spring on a sphere against a wall (SHEARK = 2/7) the fastest rocking mode is
   * 1.26 √(K_n/m), 26 % above the normal mode that sets the critical step, so time-step fractions
   * above about 1/1.26 ≈ 0.8 of the critical step can be unstable with this model (an estimate
   * from that mode; critical_time_step() does not include it).
   *
   * <h4>Which ω_r</h4>
   * ω_r is the rate conjugate to the torques the stepper applies (M on i, −(r_j/r_i) M on j with
   * RollingRadius::particle, −M on j with effective, −M on a wall): ω_i − (r_j/r_i) ω_j,
   * ω_i − ω_j, or ω_i − Ω_wall, projected on the tangent plane (twisting is not resisted). Then
   * the torques' power is exactly the rate of the spring's energy, and the elastic spring
   * conserves energy. With the effective radius (and for equal spheres) this is Ai et al.'s
   * relative rotation ω_i − ω_j; for unequal spheres with the particle radius it is not objective
   * (a rigidly co-rotating pair loads the spring), the same convention that does not balance the
   * pair's torques (interaction_parameters.h, RollingRadius).
   *
   * <h4>Each evaluation</h4>
   * q is rotated into the current tangent plane (projected, length kept), q += r ω_r^{n+1/2} Δt
   * (the half-step rates, which also moved the orientations), M_k = −k_t r q. If |M_k| > M_r the
   * spring is fully mobilised: M_k is scaled to M_r and q reset to carry it (plastic; no damping,
   * Ai et al.'s f = 0). Otherwise M = M_k − C_r ω_r^{n+1} with C_r = η_r · 2√(I_r k_r), η_r the
   * rolling damping ratio and I_r = (1/(I_i + m_i r_i²) + 1/(I_j + m_j r_j²))⁻¹ (I_i + m_i r_i²
   * against a wall), the inertia of relative rolling about the contact point (Ai et al.).
   */
  struct Epsd
  {
    static constexpr const char *name = "epsd";
    static constexpr bool has_history = true;

    /// Torque on particle i; updates the rolling displacement `q` in place.
    /// `omega_mid`, `omega`: the relative rolling rates at t^{n+1/2} (moves the spring) and the
    /// predicted one at t^{n+1} (the dashpot), not yet projected; `r_roll` the rolling radius;
    /// `inertia` I_r; `dt` the part of the step in contact.
    static Vec3 torque(const InteractionCoefficients &c, const double k_t, const double r_roll,
                       const double f_n, const double inertia, const Vec3 &normal,
                       const Vec3 &omega_mid, const Vec3 &omega, const double dt, Vec3 &q,
                       EpsdSlip *slip = nullptr)
    {
      // rotate the spring into the current tangent plane, keeping its length
      const double old_norm2 = q.squaredNorm();
      q -= q.dot(normal) * normal;
      const double new_norm2 = q.squaredNorm();
      if (new_norm2 > 0.0)
        q *= std::sqrt(old_norm2 / new_norm2);
      const double rotated_norm2 = new_norm2 > 0.0 ? old_norm2 : 0.0;
      q += (dt * r_roll) * (omega_mid - omega_mid.dot(normal) * normal);

      const double k_lever = k_t * r_roll; // M_k = −k_t r q, so k_r = k_t r²
      Vec3 m = -k_lever * q;
      const double m_max = c.fricr * r_roll * std::abs(f_n); // eq. (9)
      const double m2 = m.squaredNorm();
      if (slip)
        *slip = {false, rotated_norm2, 0.0, 0.0};
      if (m2 > m_max * m_max)
        {
          // full mobilisation: the spring carries the cap (a Hertz contact at zero overlap,
          // k_t = 0, holds none)
          m *= m_max / std::sqrt(m2);
          if (k_lever > 0.0)
            q = -m / k_lever;
          else
            q.setZero();
          if (slip)
            *slip = {true, rotated_norm2, 0.5 * k_t * (q.squaredNorm() - rotated_norm2), 0.0};
          return m;
        }
      if (c.rolling_damping > 0.0)
        {
          const Vec3 w_t = omega - omega.dot(normal) * normal;
          const double c_r = c.rolling_damping * std::sqrt(inertia * k_lever * r_roll);
          m -= c_r * w_t; // C_r = η_r · 2√(I_r k_r), applied below the cap only
          if (slip)
            slip->damping_power = c_r * w_t.squaredNorm();
        }
      return m;
    }
  };
} // namespace dem::contact::rolling
