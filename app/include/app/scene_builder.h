#pragma once
/// @file
/// Turning a Scene into what the DEM core runs: a dem::System with its initial particles, the
/// stepper options (Δt fixed once for the whole run), and the pours that add particles later.

#include <app/insertion.h>
#include <app/scene.h>
#include <app/scene_file.h>

#include <dem/system/stepper.h>
#include <dem/system/system.h>
#include <dem/system/time_step.h>

#include <filesystem>
#include <string>
#include <vector>

namespace app
{
  /// A pour and the material of its particles.
  struct ScheduledPour
  {
    Pour pour;
    unsigned int material = 0;
    dem::MassConvention convention = dem::MassConvention::density;
  };

  /// The most time steps a run may take: 2^53, the last whole number a double holds exactly (the
  /// step counters and t = n Δt stay exact below it). build_scene refuses a longer End time.
  inline constexpr double max_step_count = 9007199254740992.0;

  /// A scene made runnable.
  struct BuiltScene
  {
    dem::System system; ///< walls, materials, contact model, particles at t = 0
    /// Δt and skin are fixed here for the whole run, from the initial particles and every
    /// radius a pour can add, so that the stepper made after each pour batch runs the same step.
    dem::StepperOptions options;
    dem::CriticalTimeStep critical; ///< of all radii the run can hold
    /// The error map's verdict on the chosen Δt / Δt_crit (worst damping present)
    dem::FractionAccuracy accuracy;
    std::vector<ScheduledPour> pours;
    Random random; ///< after the initial insertions; pours draw from it
    std::vector<dem::MassConvention> conventions; ///< per material
    double scale_number = 0.0; ///< S_n = D / r_max, eq. (4); 0 when no length is named
    std::vector<std::string> warnings;
    /// The smallest and largest radius of every pour, with its material and convention: the
    /// sizes a run's estimates (the coupled stable step) must cover before they arrive.
    struct PourRadius
    {
      double radius = 0.0;
      unsigned int material = 0;
      dem::MassConvention convention = dem::MassConvention::density;
    };
    std::vector<PourRadius> pour_radii;
  };

  /**
   * Builds the System of `scene`: materials, contact model, walls (STL files read relative to
   * `scene_file`'s folder), the initial insertions, the pours; fixes Δt (refusing one above the
   * critical step) and the Verlet skin.
   *
   * `structure_surfaces` (the coupled surfaces of the scene's structures, see app/src/structure.h)
   * join the walls before the time step is fixed, after the scene's own mesh walls.
   *
   * Throws InputError naming the scene file, the line (from `source` when given), the entry, the
   * value and the valid range: CAP ≠ 0 (no capillary model yet), overlapping or non-positive
   * inserted particles, an inlet outside the walls, Δt above the critical step, an unreadable
   * STL or CSV file, a scene without particles, and anything dem::System::validate() refuses.
   */
  BuiltScene build_scene(const Scene &scene, const std::filesystem::path &scene_file,
                         const SourceMap *source = nullptr,
                         std::vector<dem::MeshWall> structure_surfaces = {});

  /// The particle–particle contact model of a scene, as the core takes it.
  dem::ContactModel contact_model(const Scene &scene);
} // namespace app
