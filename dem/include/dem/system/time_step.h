#pragma once
/// @file
/// The critical (largest stable) time step of a scene.

#include <string>

namespace dem
{
  struct System;

  /// The stability limit of a scene and where it comes from.
  struct CriticalTimeStep
  {
    /// Largest stable Δt [s]. Linear law: for the stiffest contact (over every material pair, the
    /// smallest and largest radius of each material, and every wall) the central-difference limit
    /// of a damped oscillator, (2/ω)(√(1+ζ²) − ζ), ω = √(K/m*). Hertz: the Rayleigh time
    /// π r √(ρ/G) / (0.1631 ν + 0.8766) of the smallest particle of each material.
    double limit = 0.0;
    /// Contact duration of the governing contact [s] (linear law; 0 for Hertz, which depends on
    /// the impact speed).
    double contact_duration = 0.0;
    /// Human-readable description of the governing contact, for `demfem check` and errors.
    std::string governing;
  };

  /// Critical time step of the scene in its current state. Throws InvalidParameter for an empty or
  /// invalid scene.
  CriticalTimeStep critical_time_step(const System &system);
} // namespace dem
