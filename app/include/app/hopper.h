#pragma once
/// @file
/// `demfem hopper CONFIG.prm`: the hopper-discharge virtual experiment (issue 15, item 6). A
/// flat-bottomed cylindrical silo with a circular orifice of diameter D in its floor is filled
/// with the material of a scene file (its material card, contact card, the size distribution of
/// its first insertion and its coarse-graining factor) and discharges through the orifice; a
/// mass-flow probe on a plane below the orifice records W(t), calibration::measure_discharge()
/// takes its steady rate with block averages, and calibration::fit_beverloo() fits
/// W = C ρ_b √g (D − k d)^{5/2} over the orifices. Every orifice is a `demfem run` process of
/// its own (several at once), cached by a hash of its scene like `demfem calibrate`'s runs.
///
/// <h3>The configuration</h3>
/// ```
/// subsection Hopper
///   set Output directory  = output/hopper   # relative to the working directory
///   set Jobs              = 2               # runs at once
///   set Scene             = material.prm    # relative to this file: the material to discharge
///   set Orifice diameters = 0.02, 0.025, 0.03, 0.035   # D [m], at least 2 for the fit
///   set Silo diameter     = 0.1             # [m], > the largest D + 4 particle diameters
///   set Particles         = 4000            # spheres of the fill, >= 100
///   set Fill height       = 0.2             # [m]: the random fill's cylinder, above the floor
///   set End time          = 3               # [s] of each run
///   set Probe interval    = 20              # steps between mass-flow samples, >= 1
///   set VTU interval      = 0               # [s] snapshots for viewing; 0: the last only
///   set Seeds             = 1               # replicates per orifice (seeds Random seed, +1, ...)
///   set Start time        = 0               # [s]: the window opens after this time ...
///   set Start fraction    = 0.2             # ... and this share of the inventory passed
///   set End fraction      = 0.7             # ... and closes
///   set Blocks            = 5               # block averages over the window, >= 2
/// end
/// ```
///
/// <h3>The scene template (hopper_scene())</h3>
/// The floor is the plane z = 0: a square plate (an STL mesh wall, written by
/// write_orifice_plate_stl()) with a regular 48-gon hole of the orifice's area, inside an
/// infinite cylinder wall (the silo) of the silo diameter along z. The fill is a random
/// `fill_cylinder` insertion of `Particles` spheres in the silo between z = 0 and the fill
/// height, at t = 0, with the orifice open: the bed collapses onto the floor while the first
/// particles leave, and the window's start time and fraction leave that transient out (the rate
/// of a flat-bottomed silo depends little on the head while the bed is deeper than the orifice
/// is wide: Beverloo's law has no height in it, so no gate is needed). Probes: `flow` (mass flow through
/// z = −(D/2 + 4 r_max), slab 4 r_max), `hopper` (the mass of the centres above the floor) and
/// `bulk` (the mass in the silo's cross-section between a quarter and half of the expected bed
/// height: the bulk density). An outlet removes the particles below z = −(D + 20 r_max).
/// Gravity must point along −z. Unless the scene sets them, each run has one thread (the
/// orifices run in parallel processes) and a Verlet skin of 0.6 r_max (the falling fill). The
/// walls take the coupling card (and material) of the scene file's first wall, or its particle
/// card when it has no wall.

#include <app/scene.h>

#include <calibration/measurements.h>

#include <cstddef>
#include <filesystem>
#include <iosfwd>
#include <string>
#include <vector>

namespace app
{
  /// The hopper template's settings (the configuration's geometry and run entries).
  struct HopperSpec
  {
    std::vector<double> orifice_diameters; ///< D [m], each > 0
    double silo_diameter = 0.1;            ///< [m], > the largest D
    unsigned long particles = 4000;        ///< spheres of the fill
    double fill_height = 0.2;              ///< [m], > 0
    double end_time = 3.0;                 ///< [s] per run
    unsigned long probe_interval = 20;     ///< steps between probe rows, >= 1
    double vtu_interval = 0.0;             ///< [s]; 0: the run's last snapshot only
    calibration::DischargeSettings discharge; ///< the steady window
    std::string source = "hopper"; ///< the configuration file, for messages
  };

  /// The largest radius the scene's first insertion can generate, times its coarse-graining
  /// factor [m] (the template's length scale: probe slab, fill clearance, outlet depth).
  double largest_radius(const Scene &material);

  /**
   * Writes an ASCII STL of the square plate z = 0, |x|, |y| ≤ half_width, with a regular
   * `segments`-gon hole centred on the axis whose area is that of the circle of
   * `orifice_diameter` (its circumradius D/2 · √(2π / (n sin(2π/n)))); `segments` a multiple of
   * 8, so that the rays to the polygon's corners meet the plate's corners and the plate is
   * 2n triangles between the hole and the edge. Throws InputError naming the entry for a hole
   * that does not fit (D ≥ 2 half_width) or a bad segment count.
   */
  void write_orifice_plate_stl(const std::filesystem::path &file, double half_width,
                               double orifice_diameter, unsigned int segments = 48);

  /**
   * The hopper scene for one orifice diameter (see the file comment): the material scene's
   * materials, contact card, gravity, time-step settings, seed and coarse graining (with the
   * orifice as the S_n length), its first insertion's material and size distribution, and the
   * template's walls, fill, probes and outlet. `plate_stl` is the floor's STL (written by the
   * caller). Throws InputError (file `spec.source`, naming the entry) for a material scene without an
   * insertion, gravity not along −z, or a silo that cannot hold the orifice.
   */
  Scene hopper_scene(const Scene &material, const HopperSpec &spec, double orifice_diameter,
                     const std::filesystem::path &plate_stl);

  /// What one orifice's run measured.
  struct HopperRun
  {
    double orifice_diameter = 0.0;         ///< D [m]
    calibration::DischargeMeasurement discharge; ///< W and its window
    double inventory = 0.0;        ///< mass in the silo at t = 0 [kg]
    double remaining = 0.0;        ///< mass in the silo at the run's end [kg]
    /// The silo's own loss rate over the steady window, −ΔM/Δt of the `hopper` probe's mass
    /// between the rows nearest to the window's ends [kg/s]: an independent check of W (the
    /// two differ by the change of the mass in flight between the floor and the probe plane).
    double silo_rate = 0.0;
    double particle_diameter = 0.0; ///< mass-equivalent mean diameter of the fill [m]
    double bulk_density = 0.0;      ///< ρ_b over the first quarter of the window [kg/m³]
    double bulk_density_error = 0.0; ///< its standard deviation over those samples [kg/m³]
    double fill_height = 0.0;       ///< the template's fill height H [m]
  };

  /**
   * Measures a finished run of `scene` (made by hopper_scene()) from its `flow`, `hopper` and
   * `bulk` probe CSVs in `directory`: the inventory and the mean particle mass (so the
   * mass-equivalent diameter (6 m̄/(π ρ))^{1/3}, ρ of the fill's material) from the first
   * `hopper` row, W from `flow` by
   * measure_discharge(), the silo's loss rate over the same window from `hopper`, ρ_b as the `bulk` box's mass over its volume π (D_s/2)² Δz. Throws
   * std::runtime_error naming the file for a missing or malformed CSV, dem::InvalidParameter
   * from measure_discharge() (a jammed orifice, too short a run).
   */
  HopperRun measure_hopper_run(const std::filesystem::path &directory, const Scene &scene,
                               const HopperSpec &spec, double orifice_diameter);

  /**
   * Runs the experiment of `config`, starting each orifice's run as `demfem_executable run ...`;
   * `log` gets the progress, each run's measurement and the fit. With several seeds an
   * orifice's W is the mean of its replicates, ± their standard error s/√n. Writes report.md,
   * discharge.csv (one row per run), beverloo.png (W^{2/5} against D with the fitted line,
   * by gnuplot) into the output directory. Returns 0 with the fit reported, 1 when fewer than 2
   * orifices gave a rate. Throws InputError for a bad configuration or scene (before any run).
   */
  int hopper(const std::filesystem::path &config, const std::filesystem::path &demfem_executable,
             std::ostream &log);
} // namespace app
