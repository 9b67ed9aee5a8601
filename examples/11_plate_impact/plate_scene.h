#pragma once
/// @file
/// The scene of example 11, shared by plate_impact (the example) and plate_sweep (its speed
/// against error study): a clamped aluminium plate (the deal.II solid) and a column of steel
/// spheres falling on it (the DEM), coupled by the staggered scheme.

#include <coupling/staggered_scheme.h>
#include <dem/contact/interaction_parameters.h>
#include <dem/system/system.h>
#include <fem_plugin/explicit_solid.h>

#include <cmath>

namespace plate_scene
{
  // The plate: 300 × 300 × 5 mm aluminium.
  inline constexpr double side = 0.3, thickness = 0.005;                        // [m]
  inline constexpr double youngs_modulus = 70e9, poisson_ratio = 0.33, density = 2700.0;
  inline constexpr double damping_ratio = 0.02; ///< of critical, at the first mode
  inline constexpr unsigned int n_supports = 4;  ///< box ids 0–3: the clamped edges

  // The stream: steel spheres of r = 5 mm falling at 5 m/s in a column, 12.5 mm apart, so that
  // one arrives every 2.5 ms near the plate centre (scattered by up to 10 mm).
  inline constexpr double radius = 0.005, speed = 5.0, period = 2.5e-3; // [m], [m/s], [s]
  inline constexpr double ndamp = 0.2; ///< NDAMP of sphere–sphere and sphere–plate contacts

  /// NORMK of the scene at `normk_scale` × the default (dem::InteractionParameters::normk).
  inline double normk(const double normk_scale = 1.0)
  {
    return dem::InteractionParameters{}.normk * normk_scale;
  }

  /// ω₁ of a clamped square plate: 35.99/a² √(D/ρh), D = E h³/12(1 − ν²) [rad/s].
  inline double first_mode()
  {
    const double D =
      youngs_modulus * std::pow(thickness, 3) / (12 * (1 - poisson_ratio * poisson_ratio));
    return 35.99 / (side * side) * std::sqrt(D / (density * thickness));
  }

  /// The plate's centre on its top face, where the deflection is read.
  inline dem::Vec3 centre()
  {
    return dem::Vec3(0.5 * side, 0.5 * side, thickness);
  }

  /**
   * The plate: clamped on its four edges (box ids 0–3), top face (id 5) coupled, 10 × 10 × 1 Q2
   * cells, 2 % of critical damping at its first mode. Mass-proportional (α = 2ζω₁):
   * stiffness-proportional damping βK would give the highest FE mode ζ = βω_max/2 ≫ 1 and cut
   * the explicit step by that factor.
   */
  inline fem_plugin::SolidParameters plate_parameters()
  {
    fem_plugin::SolidParameters plate;
    plate.mesh.upper = dem::Vec3(side, side, thickness);
    plate.mesh.subdivisions = {10, 10, 1};
    plate.degree = 2;
    plate.materials = {
      {youngs_modulus, poisson_ratio, density, fem_plugin::ElasticLaw::linear, {}}};
    for (unsigned int b = 0; b < n_supports; ++b)
      plate.dirichlet.push_back({b, fem_plugin::DirichletKind::fixed, {true, true, true}, {}});
    plate.coupled_boundaries = {5};
    plate.rayleigh_mass = 2 * damping_ratio * first_mode();
    return plate;
  }

  /// Adds the steel material and `n_spheres` spheres of the column to `system`, with NDAMP and
  /// `normk_scale` × the default NORMK for sphere–sphere contacts.
  inline void add_stream(dem::System &system, const unsigned int n_spheres,
                         const double normk_scale = 1.0)
  {
    system.add_material({"steel", 200e9, 0.3, 7850.0});
    system.contact.particle.ndamp = ndamp;
    system.contact.particle.normk = normk(normk_scale);
    for (unsigned int k = 0; k < n_spheres; ++k)
      {
        const double offset = 0.01 * std::sin(2.3 * k);
        system.add_particle(dem::Vec3(0.5 * side + offset, 0.5 * side - offset,
                                      thickness + 1.01 * radius + speed * period * k),
                            radius, 0, dem::Vec3(0, 0, -speed));
      }
  }

  /// The coupling: the plate's surface with NDAMP and `normk_scale` × the default NORMK, run at
  /// 0.9 of the plate's stable step.
  inline coupling::StaggeredOptions coupling_options(const double normk_scale = 1.0)
  {
    coupling::StaggeredOptions options;
    options.surface.ndamp = ndamp;
    options.surface.normk = normk(normk_scale);
    options.surface_name = "aluminium plate";
    options.structure_step_fraction = 0.9;
    return options;
  }

  /// The sum of the four clamped edges' reactions on the plate [N].
  inline dem::Vec3 support_reaction(const fem_plugin::ExplicitSolid &solid)
  {
    dem::Vec3 reaction = dem::Vec3::Zero();
    for (unsigned int b = 0; b < n_supports; ++b)
      reaction += solid.reaction(b);
    return reaction;
  }
} // namespace plate_scene
