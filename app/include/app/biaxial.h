#pragma once
/// @file
/// `demfem biaxial CONFIG.prm`: the biaxial compression test of the reference paper (Fig. 5; issue
/// 15, item 4). A rectangular specimen of the spheres of a scene file (its material card,
/// contact card, the size distribution of its first insertion, its coarse-graining factor) in a
/// box of six plane walls: the bottom (z = 0), front (y = 0) and back (y = Depth) walls are
/// fixed; the two side walls (±x) are pressure-controlled servo walls (dem::PlaneServo) holding
/// the pressure p on the specimen's current side area; the top wall is a servo wall at p too
/// during the consolidation, and from the consolidation time on moves down at a constant speed
/// (strain-controlled). calibration::measure_biaxial() reads the stress–strain record: the
/// elastic slope, the onset of yield, the peak and residual stress ratio σ1/σ3 and friction
/// angles, and the volumetric strain.
///
/// <h3>The configuration</h3>
/// ```
/// subsection Biaxial
///   set Output directory   = output/biaxial # relative to the working directory
///   set Jobs               = 2              # runs at once (one per seed)
///   set Scene              = material.prm   # relative to this file: the material
///   set Pressure           = 1000           # p [Pa] on the sides (and the top, consolidating)
///   set Width              = 0.085          # [m], x: the loose box the fill starts in
///   set Depth              = 0.028          # [m], y: fixed (plane strain along y)
///   set Height             = 0.19           # [m], z
///   set Particles          = 4000           # spheres of the fill, >= 50
///   set Consolidation time = 0.8            # [s]: the top wall is released then
///   set Axial strain rate  = 0.1            # [1/s], of the consolidated height (estimated)
///   set Axial strain       = 0.15           # the strain the test runs to
///   set Ramp time          = 0.1            # [s]: the top's speed rises linearly to its value
///   set Servo mass factor  = 0.1            # M = factor x the specimen's mass
///   set Servo speed        = 0              # [m/s]: c = p A0 / speed; 0: 20 x rate x Height
///   set Probe interval     = 50             # steps between rows of the record, >= 1
///   set VTU interval       = 0              # [s] snapshots; 0: the last only
///   set Seeds              = 1              # replicates (seeds Random seed, +1, ...)
///   set Elastic strain     = 0.002          # the window of the initial slope
///   set Yield fraction     = 0.9            # yield: secant slope below this x the initial
///   set Residual share     = 0.2            # the last share of the strain range
///   set Smoothing          = 5              # rows of the running mean of sigma1/sigma3
/// end
/// ```
///
/// <h3>The scene template (biaxial_scene())</h3>
/// Plane walls 1..6: bottom (z = 0, normal +z), top (z = Height, −z), front (y = 0, +y), back
/// (y = Depth, −y), left (x = 0, +x), right (x = Width, −x), all with the coupling card (and
/// material) of the scene file's first wall, or its particle card without one. The left and
/// right walls are servo walls at p whose area is the current D × H (Area walls 3, 4, 1, 2); the
/// top is one at p whose area is the current W × D (Area walls 5, 6, 3, 4), released at the
/// consolidation time to move at −rate × H_c along z, H_c = Height (φ0/0.6)^{1/3} the height the
/// loose fill of solid fraction φ0 consolidates to if it shrinks evenly to φ = 0.6 (the actual
/// rate is measured and reported), reached linearly over the ramp time (a jump to full speed
/// sends a stress wave of about ρ c v through the specimen: 20 % of p in examples/22_biaxial).
/// The run ends when the top has moved Axial strain × H_c. Servo mass M = factor × N ρ 4/3 π
/// r_max³; damping c = p A0 / speed (the servo moves at most at `speed` under a full imbalance p
/// A0, and a wall that must follow the specimen at speed v lags by the stress p v / speed). Gravity
/// is off: an element test (ρ g H would be of the order of p). The fill is a random `fill_box` of
/// `Particles` spheres in the loose box. Probes: `top`, `left`, `right` (Kind = wall: the walls'
/// origins and loads) and `specimen` (a region probe of all particles: count and mass).
/// Unless the scene sets them, each run has one thread.

#include <app/scene.h>

#include <calibration/biaxial.h>

#include <filesystem>
#include <iosfwd>
#include <string>
#include <vector>

namespace app
{
  /// The biaxial template's settings.
  struct BiaxialSpec
  {
    double pressure = 1e3;                ///< p [Pa], > 0
    double width = 0.085;                 ///< loose box x [m]
    double depth = 0.028;                 ///< y [m], fixed
    double height = 0.19;                 ///< loose box z [m]
    unsigned long particles = 4000;       ///< spheres of the fill
    double consolidation_time = 0.8;      ///< [s]: the top wall's release
    double strain_rate = 0.1;             ///< [1/s]
    double axial_strain = 0.15;           ///< the strain to run to [-]
    double ramp_time = 0.1;               ///< [s] over which the top reaches its speed
    double servo_mass_factor = 0.1;       ///< M over the specimen's mass
    double servo_speed = 0.0;             ///< [m/s]; 0: 20 × strain_rate × height
    unsigned long probe_interval = 50;    ///< steps between rows
    double vtu_interval = 0.0;            ///< [s]; 0: the run's last snapshot only
    calibration::BiaxialSettings measure; ///< how the record is read
    std::string source = "biaxial";       ///< the configuration file, for messages
  };

  /// The consolidated height the template expects, H (φ0/0.6)^{1/3} with φ0 the fill's solid
  /// fraction from the largest sphere (an upper bound on its volume) [m].
  double expected_consolidated_height(const Scene &material, const BiaxialSpec &spec);

  /**
   * The biaxial scene (see the file comment): the material scene's materials, contact card,
   * time-step settings, seed and coarse graining, its first insertion's material and size
   * distribution, and the template's walls, fill and probes. Throws InputError (file
   * `spec.source`, naming the entry) for a material scene without an insertion, or a box smaller
   * than four particle diameters in any direction.
   */
  Scene biaxial_scene(const Scene &material, const BiaxialSpec &spec);

  /// The record of one run and what it measured.
  struct BiaxialRun
  {
    std::vector<calibration::BiaxialSample> record; ///< from the release on
    std::vector<double> time;                       ///< of each row [s]
    calibration::BiaxialMeasurement measurement;
    double sigma1_at_release = 0.0, sigma3_at_release = 0.0; ///< consolidated state [Pa]
    double solid_fraction = 0.0;    ///< particle volume over the box volume at the release
    double height_at_release = 0.0; ///< H_c [m]
    double width_at_release = 0.0;  ///< W_c [m]
    double strain_rate = 0.0;       ///< the top's speed over H_c [1/s]
    double particle_diameter = 0.0; ///< mass-equivalent mean diameter [m]
    double inertial_number = 0.0;   ///< I = rate d sqrt(ρ/p)
  };

  /**
   * Reads a finished run of `scene` (made by biaxial_scene()) from its `top`, `left`, `right` and
   * `specimen` probe CSVs in `directory` and measures it: σ1 = F_top / (W D), σ3 the mean of the
   * side walls' loads over D H, ε_a = (H_c − H)/H_c and ε_v = 1 − W H/(W_c H_c) from the last
   * row before the release (the consolidated state, whose σ1 and σ3 are reported). Throws
   * std::runtime_error naming the file for a missing or malformed CSV or a run that ended before
   * the release, dem::InvalidParameter from measure_biaxial().
   */
  BiaxialRun measure_biaxial_run(const std::filesystem::path &directory, const Scene &scene,
                                 const BiaxialSpec &spec);

  /**
   * Runs the experiment of `config`, each seed as `demfem_executable run ...`; `log` gets the
   * progress and what was measured. Writes report.md, biaxial.csv (the curves: one block of rows
   * per seed) and biaxial.png (σ1/σ3 and ε_v against ε_a, by gnuplot) to the output directory.
   * Returns 0 when at least one run was measured, 1 otherwise. Throws InputError for a bad
   * configuration or scene (before any run).
   */
  int biaxial(const std::filesystem::path &config, const std::filesystem::path &demfem_executable,
              std::ostream &log);
} // namespace app
