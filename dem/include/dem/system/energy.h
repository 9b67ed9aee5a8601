#pragma once
/// @file
/// Energy bookkeeping: what the contacts dissipate and what moving walls put in, so that the
/// energy balance of a run can be checked.
///
/// <h3>The balance</h3>
/// With KE the kinetic energy (translation and rotation), PE = −Σ m g·x, E_c the elastic energy
/// held by the contacts (Stepper::contact_elastic_energy()), D the cumulative dissipation and W
/// the cumulative work done on the particles by walls, the quantity
///
///     KE + PE + E_c + D − W
///
/// stays constant up to the time-integration error (energy_balance()).
///
/// <h3>How the dissipation is defined, and why this way</h3>
/// A contact force f^{n+1}, evaluated at the positions x^{n+1}, enters the velocities through two
/// half kicks, at the end of step n+1 and at the start of step n+2. The kinetic energy it changes
/// over that window is exactly Δt f^{n+1}·v^{n+1}, since v^{n+1} is the mean of v^{n+1/2} and
/// v^{n+3/2}. The dissipated power of a contact is therefore taken as the power of the damping
/// force *actually applied* against the relative velocity at t^{n+1}:
///   - normal dashpot: P = −(F_n − F_el)·v_n, with F_n the total normal force after the repulsive
///     floor and the onset weight (contact_law.h), F_el the spring part, v_n = v_rel·n;
///   - tangential dashpot: P = D_t w |v_t|² (w the onset weight) while the contact sticks;
///   - rolling resistance: P = −M_r·ω_roll;
/// each first with the *predicted* relative velocities v^{n+1} the dashpot itself reads
/// (stepper_impl.h), v_pred = v^{n+1/2} + ½Δt Fⁿ/m. That differs from the true v^{n+1} by
/// ½Δt(F^{n+1} − Fⁿ)/m, and a power booked with it is off by O(Δt²) per unit time where the
/// force changes fast: about 2.8e-3 of the energy of a damped impact at t_c/50 (NDAMP 0.3), all
/// of one sign (more dissipation booked than done), the drift of a settling fill's balance. So
/// once the kick has given v^{n+1}, the stepper books each contact's dissipative force again with
/// it (StepperImpl::rebook_dissipation(): per particle, the sum of the dissipative forces and
/// torques of its contacts times v^{n+1} − v_pred, for each category), which makes the booked
/// power the exact power of the applied dashpot and Coulomb forces; a damped impact then closes
/// to 2e-5 of its energy at t_c/50 once the contact has opened (the rest is the spring of the
/// first and last steps). Because
/// each force acts half in the step it is computed and half in the next, the powers are
/// integrated with the trapezoidal rule, D^{n+1} = D^n + Δt (P^n + P^{n+1}) / 2, which puts D at
/// the same time level as the kinetic energy of the velocities a user reads after step().
///
/// Coulomb sliding: while a contact slides, its tangential force is the Coulomb force μ|F_n| and
/// the spring is set to carry it less the dashpot, ξ = −(F_t + D_t v_t)/k_t, or emptied when the
/// dashpot alone exceeds the cap (coulomb.h). The whole tangential force is
/// then the Coulomb force, so friction is booked as the power it takes from the motion, −F_t·v_t
/// (trapezoidal, as above), less what the spring gains in that step at the current stiffness,
/// ½ k_t (|ξ^{n+1}|² − |ξ^n|²) (the spring's energy is part of E_c). A sticking contact's spring is
/// elastic and its dashpot is tangential damping. When a contact opens with a loaded spring, its
/// energy ½ k_t |ξ|² is booked as friction.
///
/// EPSD rolling resistance (contact/rolling/epsd.h) is booked like the Coulomb slider: its rolling
/// spring q holds ½ k_t |q|² = ½ |M_k|²/k_r, part of E_c; while it is below the cap it is elastic
/// (its torque's work is not booked, the spring energy carries it) and its dashpot dissipates
/// C_r |ω_r|² (rolling_friction, trapezoidal); while fully mobilised its whole torque is the cap,
/// booked as −M·ω_r less the change of the spring's energy in that step; a spring released when its
/// contact opens is booked as rolling friction, and the change of its energy with the Hertz–Mindlin
/// stiffness, ½ |q|² Δk_t, as tangential_stiffness_work. ω_r is the rate conjugate to the torques
/// applied, so the balance closes for either RollingRadius.
///
/// Liquid bridges (CAP = 1): the capillary force is conservative while a bridge exists; its
/// potential U(s) = ∫₀ˢ F ds' (zero at the touch where it formed) is part of E_c, and at rupture
/// U(s_rupt) is booked as dissipated (EnergyTally::capillary). The step in which the rupture
/// distance is crossed is integrated with the force of its start, an O(F v Δt) error per rupture.
///
/// Walls do work W = Σ Δt (f·v_wall + M_r·Ω_wall) (trapezoidal as above), f the force on the
/// particle, v_wall the velocity of the wall material at the contact point (prescribed motion,
/// rigid rotation and conveyor surface velocity; for mesh walls the interpolated node velocity),
/// Ω_wall the wall's angular velocity.
///
/// The Hertz–Mindlin tangential spring has a stiffness that changes with the overlap
/// (k_t = 8 G* √(R* d)); its energy ½ k_t |ξ|² then changes by ½ |ξ|² Δk_t without any work of
/// the motion. That term is booked each step as EnergyTally::tangential_stiffness_work, with the
/// stiffness at the overlap of the last evaluation (the positions moved by Δt v^{n+1/2}); a spring
/// released when its contact opens is booked with the stiffness it had at its last evaluation.
///
/// <h3>Limits</h3>
/// The constant-torque rolling model
/// chatters with amplitude M_r Δt/I once rolling has stopped (the EPSD model does not); the energy of that chatter is
/// booked with the predicted angular velocity, an O(Δt) error per unit time while it lasts; the
/// transitions between sticking and sliding are first order too. Measured
/// (tests/dem/test_energy_balance.cpp): a damped impact closes to 2e-5 of the impact energy at
/// Δt = t_c/50 after it (about 2.8e-3 with the predicted velocities); sliding to rolling to 8e-8; a settling
/// frictional bed with rolling friction to 2e-3 of the energy dissipated; the settling fill of
/// tests/app/test_energy_diagnostics.cpp to 6.8e-4 of its energy at the default step, first order
/// (7.3e-3 with the predicted velocities).

#include <string>

namespace dem
{
  struct System;
  class Stepper;

  /// Whether a stepper keeps an EnergyTally. Off, the force loop compiled for it has no energy
  /// code at all (the same instruction count as before the tally existed, ±0.8 %); on, every
  /// contact also computes its dissipated power, which cost 6–10 % of a step of a 4096-sphere
  /// bed (instructions; wall time +1 to +9 %), and since the rebooking with v^{n+1} also stores
  /// its dissipative forces per contact: the force phase of a frictional 4096-sphere gas takes
  /// +50 % with the tally on (0.64 → 1.0 s per 3000 steps, wall time on a shared machine), hence a
  /// compile-time choice made once per step.
  enum class EnergyTracking
  {
    off,
    on
  };

  /**
   * Cumulative energies since the stepper was made (or restored from a checkpoint) [J]. All
   * dissipation terms are ≥ 0 up to round-off; the work terms have either sign. Over mesh contacts
   * every term carries the contact's Euler weight, like the force does.
   */
  struct EnergyTally
  {
    double normal_damping = 0.0;     ///< dissipated by the normal dashpots, pairs and walls
    double tangential_damping = 0.0; ///< dissipated by the tangential dashpots of sticking contacts
    double friction = 0.0;           ///< dissipated by Coulomb sliding (slip and sliding dashpots)
    /// dissipated by the rolling-resistance torques (EPSD: its dashpot, its capped spring and the
    /// springs released at separation)
    double rolling_friction = 0.0;
    /// Lost by ruptured liquid bridges (CAP = 1): at each rupture the bridge's potential
    /// U(s_rupt) = ∫₀^{s_rupt} F ds, the work of the bridge since it formed at touch
    /// (contact/cohesion/capillary.h). Booked in the evaluation that finds the bridge broken.
    double capillary = 0.0;
    /// Work done on the particles by analytic walls (planes, cylinders): prescribed motion,
    /// rotation and conveyor surface velocity.
    double wall_work = 0.0;
    /// Work done on the particles by mesh walls (prescribed motion or nodes moved by a structure).
    double mesh_wall_work = 0.0;
    /// Energy put into the Hertz–Mindlin tangential springs by the change of their stiffness with
    /// the overlap, Σ ½ |ξ|² Δk_t (k_t = 8G*√(R*d)), including the spring that unloads as k_t → 0
    /// at separation, and the same for EPSD rolling springs, Σ ½ |q|² Δk_t; 0 for the linear law. The spring's energy ½ k_t |ξ|² is part of E_c, and this
    /// is what changes it without any work of the motion.
    double tangential_stiffness_work = 0.0;

    /// Sum of the five dissipation terms [J].
    double dissipated() const
    {
      return normal_damping + tangential_damping + friction + rolling_friction + capillary;
    }
    /// Sum of the work terms [J]: walls, mesh walls and the Hertz–Mindlin stiffness change.
    double work() const { return wall_work + mesh_wall_work + tangential_stiffness_work; }
  };

  /// The terms of the energy balance at the current state [J].
  struct EnergyBalance
  {
    double kinetic = 0.0;    ///< translational + rotational kinetic energy of the particles
    double potential = 0.0;  ///< −Σ m g·x over the movable particles
    double elastic = 0.0;    ///< held by the contacts (Stepper::contact_elastic_energy())
    double dissipated = 0.0; ///< EnergyTally::dissipated()
    double work = 0.0;       ///< EnergyTally::work()

    /// kinetic + potential + elastic + dissipated − work: constant up to integration error.
    double total() const { return kinetic + potential + elastic + dissipated - work; }
  };

  /// The balance of `system` as advanced by `stepper` (which must track energy, see
  /// StepperOptions::energy; throws InvalidParameter otherwise).
  EnergyBalance energy_balance(const System &system, const Stepper &stepper);

  /// "normal damping 1.2e-3 J, tangential damping ..." for logs.
  std::string to_string(const EnergyTally &tally);
} // namespace dem
