#pragma once
/// @file
/// The critical (largest stable) time step of a scene.

#include <dem/contact/interaction_parameters.h>

#include <string>

namespace dem
{
  struct System;

  /// The stability limit of a scene and where it comes from.
  struct CriticalTimeStep
  {
    /// Largest stable Δt [s]. Linear law: for the stiffest contact (over every material pair, the
    /// smallest and largest radius of each material, and every wall) the stability limit of the
    /// stepper's scheme for a damped oscillator in permanent contact, critical_omega_dt(ζ)/ω,
    /// ω = √(K/m*). Hertz: the Rayleigh time π r √(ρ/G) / (0.1631 ν + 0.8766) of the smallest
    /// particle of each material. Impacts need a fraction of it for accuracy: README, "Time step".
    double limit = 0.0;
    /// Contact duration of the governing contact [s] (linear law; 0 for Hertz, which depends on
    /// the impact speed).
    double contact_duration = 0.0;
    /// Human-readable description of the governing contact, for `demfem check` and errors.
    std::string governing;
  };

  /**
   * Largest stable ωΔt of the stepper's scheme for a linear oscillator of damping ratio ζ in
   * permanent contact, where the dashpot reads the predicted velocity vⁿ⁺¹ ≈ vⁿ⁺¹ᐟ² + ½Δt Fⁿ/m:
   * 2(√(1+4ζ²) − 2ζ), where the in-contact map gets the eigenvalue −1. It is the
   * central-difference limit (2/ω)(√(1+ζ²) − ζ) with ζ replaced by 2ζ: the predicted velocity
   * lags a whole step, not half of one (0.761× that limit at ζ = 0.3, 0.670× at ζ = 0.5).
   * The stepper's contacts now solve their dashpot's velocity with their own force
   * (ContactInput::self_kick), a map stable up to ωΔt = 2 for every ζ; the critical step keeps
   * this smaller limit, the one of the predicted velocity (ContactInput::self_kick = 0), as a
   * margin: the measured error map, and every scene's step, are stated against it.
   */
  double critical_omega_dt(double ndamp);

  /**
   * What the measured error map (bench/time_step_map.cpp, README "Time step") says of a time-step
   * fraction f = Δt / critical_time_step(): a sphere dropped on a plane at 2 m/s with the touch
   * swept over 16 phases of a step, and a 216-sphere gas in a box. Interpolated linearly in f
   * between the measured fractions, and the worse of the two measured damping levels around the
   * given one. Measured with the default repulsive-only normal force.
   */
  struct FractionAccuracy
  {
    /// Worst relative error of the rebound restitution against its closed form.
    double restitution_error = 0.0;
    /// Largest e / e_closed_form − 1 measured (> 0: a rebound leaves faster than it should).
    double restitution_excess = 0.0;
    /// Drift of the gas's energy balance per 1e5 steps over its initial kinetic energy
    /// (infinite where it blew up).
    double gas_drift = 0.0;
    /// Largest restitution measured, e_closed_form·(1 + restitution_excess) (> 1: the rebound
    /// leaves faster than it came).
    double largest_restitution = 0.0;
    /// The fraction can create energy: a rebound leaves faster than it came by more than
    /// energy_creation_threshold, or the gas gains more than gas_energy_creation_threshold of its
    /// energy per 1e5 steps (or blew up). Refused by `demfem` unless
    /// `Allow unstable fraction = true`.
    bool creates_energy = false;
    /// Largest fraction whose worst restitution error is at most accurate_restitution_error and
    /// which does not create energy.
    double largest_accurate_fraction = 0.0;
  };

  /// Restitution error above which a fraction warns (1 %).
  inline constexpr double accurate_restitution_error = 0.01;
  /// e − 1 above which a rebound is said to create energy (1e-3).
  inline constexpr double energy_creation_threshold = 1e-3;
  /// Gain of the gas's energy balance per 1e5 steps, over its initial kinetic energy, above which
  /// a fraction is said to create energy (1e-2): with the rebound exact, the undamped gas is what
  /// gains (+7.8e-2 at f = 0.3, +1.0 at f = 0.4, a blow-up at 0.5: README "Time step").
  inline constexpr double gas_energy_creation_threshold = 1e-2;

  /**
   * The error map at `fraction` for the normal law and its damping: NDAMP for the linear law;
   * for Hertz the restitution e, mapped onto the NDAMP of the same linear restitution
   * (ndamp_for_restitution()). Damping above the measured 0.7 uses the 0.7 row.
   */
  FractionAccuracy fraction_accuracy(NormalModel normal, double damping, double fraction);

  /// Critical time step of the scene in its current state. Throws InvalidParameter for an empty or
  /// invalid scene.
  CriticalTimeStep critical_time_step(const System &system);
} // namespace dem
