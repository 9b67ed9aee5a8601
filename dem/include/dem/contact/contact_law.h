#pragma once
/// @file
/// A contact law composed at compile time from its sub-models.

#include <dem/contact/cohesion/capillary.h>
#include <dem/contact/cohesion/none.h>
#include <dem/contact/damping/critical_fraction.h>
#include <dem/contact/normal/hertz.h>
#include <dem/contact/normal/linear_lsdyna.h>
#include <dem/contact/rolling/constant_torque.h>
#include <dem/contact/rolling/epsd.h>
#include <dem/contact/tangential/coulomb.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <type_traits>

namespace dem::contact
{
  /// What a kernel knows about one contact before the law is applied. Built by the stepper for a
  /// particle pair or a particle–wall contact alike.
  struct ContactInput
  {
    Vec3 normal;        ///< unit normal, pointing from the partner towards particle i
    double overlap;     ///< d_int, eq. (1) [m], > 0
    /// Velocity of i's contact point relative to the partner's at t^{n+1} [m/s], predicted from
    /// the half-step velocity and the last force: read by the dashpots and the rolling model.
    Vec3 v_rel;
    /// The same at t^{n+1/2}, the velocity that moved the positions: increments the tangential
    /// spring, which is a displacement and so lives at the positions' time level. Only read with a
    /// tangential model or a rolling history (Hertz: the overlap of the last evaluation).
    Vec3 v_rel_mid;
    Vec3 omega_rel;     ///< predicted ω_i − ω_partner [rad/s]; only read with a rolling model
    double m_eff;       ///< m* = m₁m₂/(m₁+m₂), a wall: m* = m [kg]
    /// Lever of particle i's rolling torque in eq. (9), M_r = r·FRICR·F_n [m]: its own radius r_i
    /// (RollingRadius::particle, the paper's) or R* = r₁r₂/(r₁+r₂) (RollingRadius::effective);
    /// against a wall the particle's r either way. Only read with a rolling model.
    double rolling_radius;
    double parameter;   ///< the normal model's per-contact parameter (pair_/wall_parameter)
    double dt;          ///< time step [s], for the incremental tangential spring
  };

  /// What a law with a rolling history (rolling::Epsd) knows besides: its own type, so that every
  /// other law's input stays as small as it was (ContactLaw::Input).
  struct RollingSpringInput : ContactInput
  {
    /// Relative rolling rate conjugate to the rolling torques [rad/s], ω_i − (r_j/r_i) ω_j with
    /// RollingRadius::particle, ω_i − ω_j with effective, ω_i − Ω_wall against a wall (rolling/
    /// epsd.h): predicted at t^{n+1} (the dashpot) and at t^{n+1/2} (moves the spring).
    Vec3 omega_roll, omega_roll_mid;
    /// I_r = (1/(I_i + m_i r_i²) + 1/(I_j + m_j r_j²))⁻¹, a wall I + m r² [kg m²]: the inertia of
    /// relative rolling about the contact point, for the rolling dashpot.
    double rolling_inertia;
  };

  /// What a law returns: the force on particle i and the parts the stepper needs for torques.
  struct ContactOutput
  {
    Vec3 force;          ///< total force on i [N]
    Vec3 tangential;     ///< tangential part of force (acts at the contact point) [N]
    Vec3 rolling_torque; ///< rolling-resistance torque on i [N m]; the partner gets the opposite
    double normal_force; ///< total normal force, eqs. (5)+(6) [N]
  };

  /**
   * Energy terms of one contact evaluation, for the stepper's EnergyTally; see
   * dem/system/energy.h for why they are defined this way. Filled by the tallying evaluate().
   */
  struct ContactPower
  {
    /// Power of the normal dashpot force actually applied, −(F_n − F_el)·v_n [W] (F_n after the
    /// onset weight and the repulsive floor).
    double normal_damping = 0.0;
    /// D_t w |v_t|² of a sticking contact [W]; 0 while it slides.
    double tangential_damping = 0.0;
    /// −F_t·v_t of a sliding contact [W]: its whole tangential force is then the Coulomb force.
    double sliding = 0.0;
    /// Change of the tangential spring's energy in a sliding step [J]: what the sliding force
    /// takes from the motion, less this, is what friction dissipates.
    double sliding_spring_change = 0.0;
    /// ½ |ξ|² (k_t^{n+1} − k_t^n) [J]: what the change of a Hertz–Mindlin spring's stiffness with
    /// the overlap put into its energy ½ k_t |ξ|² in this step, without any work of the motion
    /// (0 for the linear law, whose k_t is constant). With an EPSD rolling spring, also its
    /// ½ |q|² (k_t^{n+1} − k_t^n).
    double stiffness_change = 0.0;
    /// Dissipated rolling power [W]: −M_r·ω_roll (constant torque; EPSD while fully mobilised),
    /// C_r |ω_r|² (the EPSD dashpot below the cap); 0 for an elastic EPSD spring.
    double rolling = 0.0;
    /// Change of the EPSD rolling spring's energy in a fully mobilised step [J] (like
    /// sliding_spring_change).
    double rolling_spring_change = 0.0;
  };

  /**
   * `ContactLaw<Normal, Damping, Tangential, Rolling, Cohesion>`: one type per physics choice.
   * Absent physics is the sub-model `None`; the compiler removes it entirely, including the
   * rotational degrees of freedom when both tangential and rolling are `None`.
   */
  template <class NormalT, class DampingT, class TangentialT, class RollingT,
            class CohesionT = cohesion::None>
  struct ContactLaw
  {
    using Normal = NormalT;
    using Damping = DampingT;
    using Tangential = TangentialT;
    using Rolling = RollingT;
    using Cohesion = CohesionT;

    static constexpr bool has_tangential = !std::is_same_v<Tangential, tangential::None>;
    static constexpr bool has_rolling = !std::is_same_v<Rolling, rolling::None>;
    /// A rolling model with per-contact history (rolling::Epsd): the stepper then stores, carries
    /// over and checkpoints a rolling spring q per contact; without one it holds none.
    static constexpr bool has_rolling_history = Rolling::has_history;
    /// The input the stepper builds for this law: ContactInput, or RollingSpringInput with a
    /// rolling history.
    using Input = std::conditional_t<has_rolling_history, RollingSpringInput, ContactInput>;
    /// 6 DOF when a contact can exert a torque, 3 otherwise.
    static constexpr bool rotational = has_tangential || has_rolling;

    /// A liquid bridge (cohesion::Capillary): applied by the stepper, which also keeps the
    /// per-contact "bridge exists" state it needs, beside the law's repulsive force.
    static constexpr bool has_cohesion = !std::is_same_v<Cohesion, cohesion::None>;
    static_assert(!has_cohesion || std::is_same_v<Cohesion, cohesion::Capillary>,
                  "the stepper knows the capillary bridge as the only cohesion model");

    /// e.g. "linear-lsdyna / critical-fraction / coulomb / constant-torque / none, 6 DOF"
    static std::string composition()
    {
      return std::string(Normal::name) + " / " + Damping::name + " / " + Tangential::name + " / " +
             Rolling::name + " / " + Cohesion::name + (rotational ? ", 6 DOF" : ", 3 DOF");
    }

    /// Evaluates the law; `xi` is the tangential history (untouched without a tangential model).
    /// For laws without a rolling history.
    static void evaluate(const InteractionCoefficients &c, const ContactInput &in, Vec3 &xi,
                         ContactOutput &out)
    {
      static_assert(!has_rolling_history, "pass the rolling history too");
      Vec3 none = Vec3::Zero();
      evaluate<false>(c, in, xi, none, out, nullptr);
    }

    /// The same with `roll` the rolling history q (untouched without a rolling model that has
    /// one, rolling/epsd.h).
    static void evaluate(const InteractionCoefficients &c, const Input &in, Vec3 &xi,
                         Vec3 &roll, ContactOutput &out)
    {
      evaluate<false>(c, in, xi, roll, out, nullptr);
    }

    /// The same, and with `tally` true also the dissipated powers in `power` (overwritten). The
    /// untallied instantiation compiles to the plain law.
    template <bool tally>
    static void evaluate(const InteractionCoefficients &c, const Input &in, Vec3 &xi,
                         Vec3 &roll, ContactOutput &out, ContactPower *power)
    {
      const normal::NormalResponse r = Normal::response(c, in.parameter, in.overlap);
      const double v_n = in.v_rel.dot(in.normal); // = −ḋ_int
      const double f = onset_fraction(in.overlap, -v_n, in.dt);
      double w = f < 1.0 ? 0.5 + f : 1.0; // dashpot impulse weight at onset
      if (c.normal_force_floor < 0.0) // tensile allowed: the dashpot acts until d = 0
        if (const double g = onset_fraction(in.overlap, v_n, in.dt); g < 1.0)
          w = 0.5 + g; // and at separation, symmetrically (separation_weight)
      const double d_n = w * Damping::normal(c, in.m_eff, r.normal_stiffness);
      double f_el = r.elastic_force;
      if constexpr (std::is_same_v<Normal, normal::LinearLsDyna>)
        if (in.overlap < in.dt * std::abs(v_n)) // only a contact's first or last step
          f_el *= boundary_spring_weight(in.overlap, std::abs(v_n), in.dt,
                                         r.normal_stiffness / in.m_eff);
      // eqs. (5) + (6): spring plus dashpot; the floor is 0 (repulsive only) or −∞
      const double f_n = std::max(f_el - d_n * v_n, c.normal_force_floor);
      out.normal_force = f_n;
      out.force = f_n * in.normal;
      if constexpr (tally)
        {
          *power = ContactPower{};
          power->normal_damping = -(f_n - f_el) * v_n; // dashpot part as applied
        }
      if constexpr (has_tangential)
        {
          const Vec3 v_t = in.v_rel - v_n * in.normal;
          const Vec3 v_t_mid = in.v_rel_mid - in.v_rel_mid.dot(in.normal) * in.normal;
          const double d_t = w * Damping::tangential(c, in.m_eff, r.tangential_stiffness);
          // the spring only slides over the part f of the first step that is in contact
          if constexpr (tally)
            {
              tangential::CoulombSlip slip;
              // ξ as rotated is the spring at the last evaluation
              out.tangential = Tangential::force(c, r.tangential_stiffness, d_t, in.normal,
                                                 v_t_mid, v_t, f_n, f * in.dt, xi, &slip);
              if (slip.sliding)
                {
                  power->sliding = -out.tangential.dot(v_t);
                  power->sliding_spring_change = slip.spring_energy_change;
                }
              else
                power->tangential_damping = d_t * v_t.squaredNorm();
              if constexpr (!Normal::constant_stiffness)
                power->stiffness_change = 0.5 * slip.rotated_norm2 *
                                          (r.tangential_stiffness - stiffness_before(c, in));
            }
          else
            out.tangential = Tangential::force(c, r.tangential_stiffness, d_t, in.normal,
                                               v_t_mid, v_t, f_n, f * in.dt, xi);
          out.force += out.tangential;
        }
      if constexpr (has_rolling_history)
        {
          // EPSD: a spring capped at eq. (9)'s torque, moved over the part f of the first step
          // that is in contact, like the tangential spring
          if constexpr (tally)
            {
              rolling::EpsdSlip slip;
              out.rolling_torque = Rolling::torque(
                c, r.tangential_stiffness, in.rolling_radius, f_n, in.rolling_inertia, in.normal,
                in.omega_roll_mid, in.omega_roll, f * in.dt, roll, &slip);
              const Vec3 w_t = in.omega_roll - in.omega_roll.dot(in.normal) * in.normal;
              if (slip.plastic)
                {
                  power->rolling = -out.rolling_torque.dot(w_t);
                  power->rolling_spring_change = slip.spring_energy_change;
                }
              else
                power->rolling = slip.damping_power;
              if constexpr (!Normal::constant_stiffness)
                power->stiffness_change += 0.5 * slip.rotated_norm2 *
                                           (r.tangential_stiffness - stiffness_before(c, in));
            }
          else
            out.rolling_torque =
              Rolling::torque(c, r.tangential_stiffness, in.rolling_radius, f_n,
                              in.rolling_inertia, in.normal, in.omega_roll_mid, in.omega_roll,
                              f * in.dt, roll);
        }
      else if constexpr (has_rolling)
        {
          const Vec3 w_roll = in.omega_rel - in.omega_rel.dot(in.normal) * in.normal;
          out.rolling_torque = Rolling::torque(c, in.rolling_radius, f_n, w_roll); // eq. (9)
          if constexpr (tally)
            power->rolling = -out.rolling_torque.dot(w_roll);
        }
    }

    /**
     * The tangential stiffness at the overlap of the last evaluation (Hertz–Mindlin, for the
     * energy its springs gain when it changes): the positions moved by Δt v^{n+1/2}, and
     * d(overlap)/dt = −v_n (second order in Δt for a turning normal).
     */
    static double stiffness_before(const InteractionCoefficients &c, const ContactInput &in)
    {
      const double overlap_before = in.overlap + in.dt * in.v_rel_mid.dot(in.normal);
      return overlap_before > 0.0
               ? Normal::response(c, in.parameter, overlap_before).tangential_stiffness
               : 0.0;
    }

    /**
     * Part f = d/(Δt ḋ) of the last step that a contact has been in touch, when it began during
     * that step (d < Δt ḋ), else 1. Stateless: only the first step of a contact has d < Δt ḋ.
     *
     * Two O(Δt) errors at onset use it. The dashpot force jumps from 0 to D·ḋ at first touch,
     * t* = t^{n+1} − d/ḋ; sampling it at t^{n+1} as if it had acted over the whole impulse window
     * [t^{n+1/2}, t^{n+3/2}] (and not in the one before) misses D ḋ·(t^{n+1/2} − t*), so the
     * dashpots are weighted by 1/2 + f ∈ (1/2, 3/2], which gives the window D ḋ·(t^{n+3/2} − t*).
     * And the tangential spring is incremented by v_t·fΔt, the slip since touch, not v_t·Δt.
     *
     * Separation weight. With the tensile convention the dashpot acts until the overlap returns to
     * zero, at t_end = t^{n+1} + d/|ḋ|, and then drops from D ḋ to 0: the same jump as at onset,
     * mirrored. When the opening contact will have d < 0 at the next evaluation (g = d/(Δt |ḋ|)
     * < 1), its last dashpot force is weighted by 1/2 + g, the length of [t^{n+1/2}, t_end] over
     * Δt, instead of acting over the whole window [t^{n+1/2}, t^{n+3/2}]. Both conventions then
     * converge at second order. (With the repulsive-only default the force reaches zero while
     * d > 0, continuously, so no weight is needed there.)
     */
    static double onset_fraction(const double overlap, const double overlap_rate, const double dt)
    {
      // (also the separation fraction g = d/(Δt |ḋ|) when called with the opening rate −ḋ)
      const double reach = dt * overlap_rate;
      return overlap < reach ? overlap / reach : 1.0;
    }

    /**
     * Weight of the linear spring in a step where the contact begins or ends, so that an undamped
     * impact rebounds with e = 1 whatever the phase of touch (README, "Time step").
     *
     * Velocity Verlet conserves J = v^{n+1/2}² + ω² xⁿ xⁿ⁺¹ while both overlaps are in contact
     * (x = overlap, ω² = K/m*), not v² + ω²x². A free approach at v₀ with x^{n−1} < 0 < xⁿ enters
     * with J = v₀² − ω²|x^{n−1}|xⁿ, and a rebound leaves with v² = J + ω² xᵐ|x^{m+1}|: errors up
     * to (ωΔt)²/4 of the impact energy either way, unbounded at separation as ωΔt → 2 (e = 2.2 at
     * ωΔt = 2, measured). Weighting the spring of that step by w, with s = d/(Δt|ḋ|) < 1 the part
     * of a step it reaches across, gives J = v₀² exactly when
     *   (ωΔt)² s w² − (2 + (ωΔt)² s) w + (1 + s) = 0,   w = (1+s)/2 + O((ωΔt)²),
     * and, Verlet being time-reversible, the same weight at the last step in contact (the
     * predicted |ḋ| is then the one that carries it out) makes the exit exact too. w(1) = 1, so
     * the weight is continuous; a contact whose overlap changes by less than itself in a step
     * (every one but an arriving or leaving one) has s ≥ 1 and w = 1. Stateless, like
     * onset_fraction().
     */
    static double boundary_spring_weight(const double overlap, const double speed, const double dt,
                                         const double omega2)
    {
      const double reach = dt * speed;
      if (!(overlap < reach))
        return 1.0;
      const double s = overlap / reach;
      const double q = omega2 * dt * dt * s;
      // the root near (1+s)/2, in the form without cancellation; the discriminant is
      // 4 − s²(ωΔt)²(4 − (ωΔt)²) ≥ (2 − (ωΔt)²)² ≥ 0 for 0 ≤ s ≤ 1
      return 2.0 * (1.0 + s) / ((2.0 + q) + std::sqrt(4.0 - 4.0 * q * s + q * q));
    }

    /// Elastic energy held by the contact (normal spring and, if any, the tangential spring ξ
    /// and the EPSD rolling spring q, ½ k_t |q|² = ½ |M_k|²/k_r) [J].
    static double elastic_energy(const InteractionCoefficients &c, const ContactInput &in,
                                 const Vec3 &xi, const Vec3 &roll = Vec3::Zero())
    {
      double e = Normal::energy(c, in.parameter, in.overlap);
      if constexpr (has_tangential || has_rolling_history)
        {
          const double k_t = Normal::response(c, in.parameter, in.overlap).tangential_stiffness;
          if constexpr (has_tangential)
            e += 0.5 * k_t * xi.squaredNorm();
          if constexpr (has_rolling_history)
            e += 0.5 * k_t * roll.squaredNorm();
        }
      return e;
    }
  };
} // namespace dem::contact
