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
    /// spring, which is a displacement and so lives at the positions' time level, and its normal
    /// part is the overlap rate of the last step, which the linear law's boundary spring weight
    /// reads. Only read with a tangential model, a rolling history or the linear law
    /// (ContactLaw::reads_mid_velocity; Hertz: the overlap of the last evaluation).
    Vec3 v_rel_mid;
    Vec3 omega_rel;     ///< predicted ω_i − ω_partner [rad/s]; only read with a rolling model
    double m_eff;       ///< m* = m₁m₂/(m₁+m₂), a wall: m* = m [kg]
    /// Lever of particle i's rolling torque in eq. (9), M_r = r·FRICR·F_n [m]: its own radius r_i
    /// (RollingRadius::particle, the paper's) or R* = r₁r₂/(r₁+r₂) (RollingRadius::effective);
    /// against a wall the particle's r either way. Only read with a rolling model.
    double rolling_radius;
    double parameter;   ///< the normal model's per-contact parameter (pair_/wall_parameter)
    double dt;          ///< time step [s], for the incremental tangential spring
    /// The caller applies ContactLaw::separation_tail_force() in the first step after a
    /// tensile contact opens (pairs, analytic walls), so the separation weight stops at 1;
    /// false where it does not (mesh walls): the weight then reaches up to 3/2.
    bool separation_tail = true;
    /// This contact's normal force f_n at the last evaluation [N] (0 when it did not touch then),
    /// for the dashpot's implicit velocity (`self_kick`).
    double normal_force_before = 0.0;
    /// s = ½Δt/m* [s/kg]: how much this contact's own force changes the normal velocity it will
    /// have after the kick, v_n^{n+1} = v_pred + s (f_n^{n+1} − f_n^n) (+ the other forces'
    /// change). With s > 0 the normal dashpot reads that velocity, solved with its own force
    /// (evaluate()); with 0 (a caller that keeps no `normal_force_before`) it reads the predicted
    /// v_rel, a map stable only up to critical_omega_dt() (time_step.h).
    double self_kick = 0.0;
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
    /// The dissipative forces behind these powers, so that the stepper can book them with the
    /// velocity of t^{n+1} once it is known (energy.h): the normal dashpot force as applied,
    /// F_n − F_el, along the normal [N]; and the tangential force that `tangential_damping` or
    /// `sliding` is the power of on i [N]: the dashpot −D_t w v_t of a sticking contact, the
    /// whole Coulomb force of a sliding one (`sliding_force` true).
    double normal_damping_force = 0.0;
    Vec3 tangential_dissipative_force = Vec3::Zero();
    bool sliding_force = false;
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
    /// The law reads ContactInput::v_rel_mid: the tangential spring, and the linear law's
    /// boundary spring weight (the normal part, the overlap rate of the last step).
    static constexpr bool reads_mid_velocity =
      has_tangential || has_rolling_history || std::is_same_v<Normal, normal::LinearLsDyna>;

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
      double w_n = w;                      // the normal dashpot's
      if (c.normal_force_floor < 0.0) // tensile allowed: the dashpot acts until d = 0
        if (const double g = onset_fraction(in.overlap, v_n, in.dt); g < 1.0)
          {
            // and at separation, symmetrically (separation weight); the normal dashpot's part
            // after t^{n+3/2} is left to separation_tail_force(), the tangential one has no tail
            w = 0.5 + g;
            w_n = Normal::constant_stiffness && in.separation_tail ? std::min(w, 1.0) : w;
          }
      const double d_n = w_n * Damping::normal(c, in.m_eff, r.normal_stiffness);
      double f_el = r.elastic_force;
      if constexpr (std::is_same_v<Normal, normal::LinearLsDyna>)
        {
          // the overlap rate of the last step, (d^{n+1} − d^n)/Δt (> 0 closing), and the
          // predicted one of t^{n+1}, which carries the last force
          const double rate = -in.v_rel_mid.dot(in.normal), rate_pred = -v_n;
          // only a contact's first or last step passes (no division in the common case): the
          // last overlap d − Δt·rate < 0 closing, the next one (weight 1) < 0 opening
          // (boundary_spring_weight, `next`·m*)
          const double dt = in.dt;
          if (rate > 0.0 ? in.overlap < dt * rate
                         : in.m_eff * (in.overlap + dt * (2.0 * rate_pred - rate)) -
                               r.normal_stiffness * dt * dt * dt * rate <
                             0.0)
            f_el *= boundary_spring_weight(in.overlap, rate, rate_pred, dt,
                                           r.normal_stiffness / in.m_eff);
        }
      // The dashpot's velocity. v_n is predicted from the last force, which holds this contact's
      // own last force f_n^n; the kick will give v_n + s (f_n^{n+1} − f_n^n) (velocity Verlet,
      // the other forces taken as they were), and f_n^{n+1} = f_el − d_n v_d itself depends on
      // it: solved, v_d = (v_n + s (f_el − f_n^n)) / (1 + s d_n). The dashpot then no longer
      // lags its own force by half a step, the lag that cost 0.34 % of e at t_c/50 for NDAMP 0.5
      // under the tensile convention (tests/dem/test_normal_impact_linear.cpp).
      const double s = in.self_kick;
      const double f_lag = onset_lag_force(c, in, r.normal_stiffness, f, -v_n);
      const double v_d =
        (v_n + s * (f_el + f_lag - in.normal_force_before)) / (1.0 + s * d_n);
      // eqs. (5) + (6): spring plus dashpot; the floor is 0 (repulsive only) or −∞
      const double f_n = std::max(f_el + f_lag - d_n * v_d, c.normal_force_floor);
      out.normal_force = f_n;
      out.force = f_n * in.normal;
      if constexpr (tally)
        {
          *power = ContactPower{};
          power->normal_damping = -(f_n - f_el) * v_n; // dashpot part as applied
          power->normal_damping_force = f_n - f_el;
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
                  power->tangential_dissipative_force = out.tangential;
                  power->sliding_force = true;
                }
              else
                {
                  power->tangential_damping = d_t * v_t.squaredNorm();
                  power->tangential_dissipative_force = -d_t * v_t;
                }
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
     * zero, at t_end ≈ t^{n+1} + g Δt, g = d/(Δt |ḋ|), and then drops from D ḋ to 0: the same
     * jump as at onset, mirrored. When t_end falls before t^{n+3/2} (g < 1/2) the last dashpot
     * force is weighted by 1/2 + g, the length of [t^{n+1/2}, t_end] over Δt; a later end is
     * covered by the step after, which no longer touches: separation_tail_force() applies the
     * part [t^{n+3/2}, t_end] from the overlaps actually reached. (The weight 1/2 + g up to 3/2
     * in one step, the earlier form, relied on the predicted g: where it said "ends before
     * t^{n+2}" and the contact did not, a band of phases of touch got up to half a window too
     * much, a first-order error, 4.3e-2 in e at t_c/50 for NDAMP 0.5.) Where no tail follows
     * (ContactInput::separation_tail false: mesh walls), and for the tangential dashpot, which
     * has no tail, the weight is the predicted 1/2 + g for g < 1. Both
     * conventions then converge at second order. (With the repulsive-only default the force
     * reaches zero while d > 0, continuously, so no weight is needed there.)
     */
    static double onset_fraction(const double overlap, const double overlap_rate, const double dt)
    {
      // (also the separation fraction g = d/(Δt |ḋ|) when called with the opening rate −ḋ)
      const double reach = dt * overlap_rate;
      return overlap < reach ? overlap / reach : 1.0;
    }

    /**
     * The onset's position lag [N], a repulsive force added in a contact's first step (f < 1) of
     * the linear law. The contact began at t* = t^{n+1} − fΔt, but no force acted on the motion
     * before t^{n+1}: the onset weight gives the dashpot's momentum of the window its due, not
     * the displacement, so the overlap x^{n+1} is deeper than the contact's own by
     * δx = ½ (D/m*) v (fΔt)² (v the closing rate; D = eq. (6)'s coefficient), and the state stays
     * that much ahead on its trajectory without the matching loss of speed: the rebound then
     * carries ≈ (D/m*) δx too much speed, an O(Δt²) error of e that grows with f (at t_c/50,
     * NDAMP 0.5: +0.06 % for f → 0 to +0.31 % for f → 1, the spread over the phases of touch).
     * The impulse D δx in this step puts the state back on the trajectory (shifted by δx/v in
     * time, which e does not see). Hertz's Tsuji dashpot, D ∝ d^{1/4}, vanishes at touch and is
     * left as it was.
     */
    static double onset_lag_force(const InteractionCoefficients &c, const ContactInput &in,
                                  const double stiffness, const double f, const double closing)
    {
      if constexpr (!Normal::constant_stiffness)
        return 0.0;
      else
        {
          if (!(f < 1.0) || !(closing > 0.0))
            return 0.0;
          const double d = Damping::normal(c, in.m_eff, stiffness);
          return 0.5 * d * d * closing * f * f * in.dt / in.m_eff; // D δx / Δt
        }
    }

    /**
     * Tensile convention (floor −∞), the first evaluation after separation: the normal force [N]
     * (≤ 0, pulling together) of the dashpot's last part, or 0. The overlap went from
     * `overlap_before` = dⁿ > 0 at the last evaluation to `overlap` = dⁿ⁺¹ ≤ 0 now, so the contact
     * ended at t_end = t^{n+1} − hΔt, h = −dⁿ⁺¹/(dⁿ − dⁿ⁺¹) (linear in between: the end time to
     * O(Δt²)). The last evaluation weighted its dashpot up to t^{n+1/2} at most (evaluate(), the
     * separation weight); the part [t^{n+1/2}, t_end], (1/2 − h)Δt when positive, acts now with
     * the eq. (6) dashpot at the opening rate the kick will give (`v_n` = −ḋ > 0 predicted, then
     * solved with its own force and the contact's last one, `normal_force_before`, as in
     * evaluate(); `self_kick` = ½Δt/m*). Laws whose damping vanishes at zero overlap (Hertz,
     * Tsuji: D ∝ d^{1/4}) have no jump at separation and return 0. Only the normal dashpot is
     * continued; the tangential one keeps the predicted separation weight (TDAMP with the
     * tensile convention keeps the band there).
     */
    static double separation_tail_force(const InteractionCoefficients &c, const double m_eff,
                                        const double parameter, const double overlap,
                                        const double overlap_before, const double v_n,
                                        const double normal_force_before = 0.0,
                                        const double self_kick = 0.0)
    {
      if constexpr (!Normal::constant_stiffness)
        return 0.0;
      else
        {
          const double w = 0.5 + overlap / (overlap_before - overlap); // 1/2 − h
          if (!(w > 0.0) || !(c.normal_force_floor < 0.0))
            return 0.0;
          const double k = Normal::response(c, parameter, 0.0).normal_stiffness;
          const double d = w * Damping::normal(c, m_eff, k);
          // the dashpot's velocity solved with its own force, as in evaluate()
          const double v_d = (v_n - self_kick * normal_force_before) / (1.0 + self_kick * d);
          return -d * v_d; // eq. (6) over (1/2 − h)Δt
        }
    }

    /**
     * Weight of the linear spring in a step where the contact begins or ends, so that an undamped
     * impact rebounds with e = 1 whatever the phase of touch (README, "Time step").
     *
     * Velocity Verlet keeps E = Σ ½m|v^{n+1/2}|² + Σ_contacts ½K xⁿ xⁿ⁺¹ (+ the potential of the
     * other forces), not the kinetic plus ½Kx²: a contact's force −K xⁿ changes the kinetic energy
     * by −½K xⁿ (xⁿ⁺¹ − xⁿ⁻¹), which telescopes, whatever else acts on the particles (x = overlap,
     * linear in the positions against a plane, to O(Δt²) for a pair). What does not telescope is
     * a contact's first and last step. Weighting the spring of the first step (x^{n−1} < 0 < xⁿ)
     * by w closes it exactly when
     *     w = xⁿ⁺¹ / (xⁿ⁺¹ − xⁿ⁻¹),
     * and that of the last step (xⁿ > 0 > xⁿ⁺¹) when
     *     w = xⁿ⁻¹ / (xⁿ⁻¹ − xⁿ⁺¹):
     * the share of the two steps around it that the contact covers. xⁿ⁻¹ = xⁿ − Δt·rate is known
     * (`rate`, the normal part of ContactInput::v_rel_mid: (xⁿ − xⁿ⁻¹)/Δt against a plane);
     * xⁿ⁺¹ = xⁿ + Δt·rate + Δt² (g − w ω² xⁿ) depends on w itself (ω² = K/m*) and on g, the
     * overlap acceleration of every other force, taken from the last evaluation:
     * g = 2(rate_pred − rate)/Δt (the predicted rate carries the last force) less this contact's
     * own spring of then, −ω² xⁿ⁻¹, at exit. The two conditions are quadratics in w, solved below;
     * with g = 0 they are a²s w² − (2 + a²s) w + (1+s) = 0 at entry (s = x/(Δt·rate), a = ωΔt)
     * and w = (1+σ)/(1 + √(1 + a²σ(1+σ))) at exit (σ = x/(Δt|rate|)), both (1+s)/2 + O(a²).
     * The step is the last when xⁿ⁺¹ < 0 with w = 1.
     *
     * An isolated undamped contact, or one under a constant force (gravity), then conserves its
     * energy from approach to exit to round-off for any phase and any ωΔt < 2
     * (tests/dem/test_conservation.cpp); with other contacts the estimate of g is one step old.
     * (An earlier form used the entry root with the predicted |ḋ| of t^{n+1} at exit, which
     * exceeds the rate that carries the contact out by ½a²(1+σ)|rate|: every rebound lost
     * a⁴σ²(1 − σ²)/2 of its normal energy, a⁴/15 on average over the phase of separation,
     * −9.9e-5 per collision at f = 0.1, the −2.3e-2 per 1e5 steps of the undamped gas.)
     * Stateless, like onset_fraction().
     */
    static double boundary_spring_weight(const double overlap, const double rate,
                                         const double rate_pred, const double dt,
                                         const double omega2)
    {
      const double x_before = overlap - dt * rate;      // x^{n−1}
      const double q = omega2 * dt * dt * overlap;      // Δt²ω²xⁿ: x^{n+1} = p − w q
      double g = 2.0 * (rate_pred - rate) / dt;         // the other forces' overlap acceleration
      if (rate < 0.0)
        g += omega2 * x_before;                         // less this spring's own at exit
      const double p = overlap + dt * rate + dt * dt * g; // x^{n+1} without this spring
      double w;
      if (rate > 0.0)
        {
          if (!(x_before < 0.0))
            return 1.0;
          // q w² − b w + p = 0, b = p − x^{n−1} + q; the root near (1+s)/2, without cancellation
          const double b = p - x_before + q;
          w = p > 0.0 ? 2.0 * p / (b + std::sqrt(std::max(b * b - 4.0 * q * p, 0.0))) : 0.0;
        }
      else
        {
          if (!(p - q < 0.0))
            return 1.0;
          // q w² + l w − x^{n−1} = 0, l = x^{n−1} − p
          const double l = x_before - p;
          w = 2.0 * x_before / (l + std::sqrt(l * l + 4.0 * q * x_before));
        }
      return std::clamp(w, 0.0, 2.0);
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
