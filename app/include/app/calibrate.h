#pragma once
/// @file
/// `demfem calibrate CONFIG.prm`: the paper's parameter identification end to end. Each
/// experiment is a scene file (a pile, a drum, ...) whose contact card the sweep varies over two
/// parameters; every run is a `demfem run` process of its own (several in parallel), cached by a
/// hash of its scene, so an interrupted or extended sweep runs only what is missing; each run is
/// measured (the pile's flank angle, the drum's camera-method angle); a response surface per
/// experiment, its target's iso-line, the intersection of two experiments and the valley of
/// equally good pairs go into a report (markdown and PNG plots) in the output directory.
///
/// <h3>The configuration</h3>
/// ```
/// subsection Calibration
///   set Output directory = output/calibration   # relative to the working directory
///   set Jobs             = 2                    # runs at once
///   set Design           = grid                 # grid | latin hypercube
///   set Grid points      = 4                    # per parameter (grid)
///   set Runs             = 16                   # latin hypercube
///   set Seed             = 1                    # latin hypercube
///   set Max degree       = 2                    # of the response surfaces, 1..3
///   set Twin pair        = 0.41, 0.3            # optional: targets = the runs at this pair
///   subsection Parameter 1
///     set Entry = Contact/FRIC                  # Contact/FRIC|FRICR|NDAMP|TDAMP|NORMK|SHEARK
///     set Lower = 0.2
///     set Upper = 0.8
///   end
///   subsection Parameter 2
///     ...
///   end
///   subsection Experiment 1                     # up to 4 experiments
///     set Name         = pile
///     set Scene        = pile.prm               # relative to this file
///     set Measure      = pile angle             # pile angle | drum angle
///     set Target       = 33.9                   # [deg]
///     set Tolerance    = 1.0                    # [deg], > 0
///     set Measure from = 0                      # [s]: snapshots from this time (drum)
///     set Bin width    = 0                      # [m] pile angle: radial bin; 0: 2 mean diameters
///   end
/// end
/// ```
/// The drum's geometry (axis, radius, speed) is that of the scene's first cylinder wall.

#include <filesystem>
#include <iosfwd>

namespace app
{
  /**
   * Runs the calibration of `config`, starting each run as `demfem_executable run ...`; `log`
   * gets the progress and warnings. Returns the exit status: 0 with the report written (its
   * warnings printed too), 1 when fewer than 5 runs of an experiment succeeded. Throws
   * InputError for a bad configuration or scene (before any run starts).
   */
  int calibrate(const std::filesystem::path &config, const std::filesystem::path &demfem_executable,
                std::ostream &log);
} // namespace app
