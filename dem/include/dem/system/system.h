#pragma once
/// @file
/// A DEM scene: particles, materials, contact model, walls and body force.

#include <dem/contact/interaction_parameters.h>
#include <dem/materials/material.h>
#include <dem/particles/particle_store.h>
#include <dem/walls/wall_set.h>

#include <vector>

namespace dem
{
  /// Everything that defines the physical state of a DEM scene. Owned by the user; a Stepper
  /// advances it in time. Rank-local by design: an MPI decomposition holds one per rank.
  struct System
  {
    ParticleStore particles;
    std::vector<Material> materials;
    ContactModel contact;
    WallSet walls;
    Vec3 gravity = Vec3::Zero(); ///< body acceleration [m/s²] acting on every movable particle
    double time = 0.0;           ///< current time [s]

    /// Adds a material (validated later, when a stepper is made); returns its index.
    unsigned int add_material(const Material &m);

    /// Adds a particle of material `material_index` (see ParticleStore::add).
    Index add_particle(const Vec3 &position, const double radius,
                       const unsigned int material_index, const Vec3 &velocity = Vec3::Zero(),
                       const MassConvention convention = MassConvention::density);

    /// Kinetic energy plus gravitational potential energy −m g·x of the particles [J]
    /// (excludes contact elastic energy, which the stepper knows).
    double mechanical_energy() const;

    /// Checks materials, parameters, particles and walls; throws InvalidParameter.
    void validate() const;
  };
} // namespace dem
