#pragma once
/// @file
/// Structure-of-arrays store of spherical particles.

#include <dem/core/types.h>

#include <vector>

namespace dem
{
  struct Material;

  /// How mass and inertia are obtained from the material, as LS-DYNA's two sphere elements do it.
  enum class MassConvention
  {
    /// `*ELEMENT_DISCRETE_SPHERE`: eq. (2) with the material density, M = 4/3 π r³ ρ.
    density,
    /// `*ELEMENT_DISCRETE_SPHERE_VOLUME`: mass and inertia prescribed with normalised density ρ = 1
    /// (i.e. the volume 4/3 π r³ and 8/15 π r⁵) and scaled by the material density internally.
    volume
  };

  /**
   * All particle data, one flat array per quantity, indexed by the particle's current slot.
   *
   * Slots change when the neighbour search re-sorts particles along a space-filling curve;
   * `id[i]` is the stable id that survives sorting. Kernels loop over slots; users who track a
   * particle look it up with slot_of().
   *
   * Angular velocity and torque arrays exist for every scene but are only touched by steppers whose
   * contact law has rotational physics (friction or rolling resistance): a frictionless scene
   * integrates 3 DOF per particle.
   */
  class ParticleStore
  {
  public:
    /// Adds a sphere at rest. Mass and inertia follow eq. (2); `volume` scales prescribed unit-density
    /// values by the material density, which gives the same numbers for a homogeneous sphere.
    /// Throws InvalidParameter for a non-positive or non-finite radius.
    Index add(const Vec3 &position, const double radius, const unsigned int material_index,
              const Material &material, const MassConvention convention = MassConvention::density,
              const Vec3 &velocity = Vec3::Zero(), const Vec3 &angular_velocity = Vec3::Zero());

    /// Number of particles.
    Index n_particles() const { return static_cast<Index>(position.size()); }

    /// Fixes a particle in space (infinite mass): it takes part in contacts but never moves.
    void fix(const Index slot);

    /// Reorders every array so that new slot k holds what was in slot permutation[k].
    void permute(const std::vector<Index> &permutation);

    /// Keeps the particles of the listed slots, in that order (new slot k ← old slot keep[k]);
    /// the others are removed. permute() is select() with every slot listed.
    void select(const std::vector<Index> &keep);

    /// Current slot of a stable id (linear search; for tests and probes, not for kernels).
    Index slot_of(const ParticleId stable_id) const;

    /// Total translational + rotational kinetic energy [J].
    double kinetic_energy() const;

    /// Total linear momentum [kg m/s] of the movable particles.
    Vec3 linear_momentum() const;

    // --- the arrays, public for kernels; all have n_particles() entries ---
    std::vector<Vec3> position;          ///< centre [m]
    std::vector<Vec3> velocity;          ///< [m/s]
    std::vector<Vec3> angular_velocity;  ///< [rad/s]
    std::vector<Vec3> force;             ///< total force of the last evaluation [N]
    std::vector<Vec3> torque;            ///< total torque of the last evaluation [N m]
    std::vector<double> radius;          ///< [m]
    std::vector<double> mass;            ///< [kg]
    std::vector<double> inverse_mass;    ///< 1/m [1/kg]; 0 for a fixed particle
    std::vector<double> inverse_inertia; ///< 1/I = 1/(2/5 m r²) [1/(kg m²)]; 0 for a fixed particle
    std::vector<unsigned int> material;  ///< index into the system's material table
    std::vector<ParticleId> id;          ///< stable id

  private:
    ParticleId next_id_ = 0;
  };
} // namespace dem
