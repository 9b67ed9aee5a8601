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
///   set Scale factors    = 1, 2                 # optional: the calibration per factor (below)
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
///
/// <h3>Coarse graining: the same calibration at several scale factors</h3>
/// `Scale factors` (positive, finite, each once; not set: one calibration with the scenes' own
/// factors, the report as it always was) runs the whole calibration once per factor, with every
/// experiment scene's `Coarse graining/Scale factor` replaced by it (the radii of its particles
/// scaled; a scene that cannot be built at a factor, e.g. a fill by count the region cannot hold,
/// is refused before any run). The runs stay cached by their scene's hash, so each factor has
/// its own. With a twin pair, its runs are the first factor's, and every factor is calibrated
/// against those targets (the "real" material does not change with the model's scale). Each
/// factor's report is written to `<Output directory>/scale_<factor>/`; `<Output
/// directory>/report.md` is then the coarse-graining comparison: per factor the scale number
/// S_n = D/r_max of each experiment (eq. 4, from the scene builder; undefined when the scene
/// names no `Coarse graining/Length`), its particle count, the identified pair and its shift
/// from the first factor's pair (calibration::pair_shift: in the parameters' units, relative to
/// the first factor's valley extent, and whether it lies in that valley, with a warning when
/// not), with `coarse_graining.png` overlaying the factors' iso-lines. A scene that fills by
/// count keeps its count at every factor (a larger bulk, warned); fill by solid fraction or pour
/// by mass to compare the same bulk.

#include <filesystem>
#include <iosfwd>

namespace app
{
  /**
   * Runs the calibration of `config`, starting each run as `demfem_executable run ...`; `log`
   * gets the progress and warnings. Returns the exit status: 0 with the report written (its
   * warnings printed too), 1 when fewer than 5 runs of an experiment succeeded (with scale
   * factors: at some factor; the reports of the others and the comparison are written). Throws
   * InputError for a bad configuration or scene (before any run starts).
   */
  int calibrate(const std::filesystem::path &config, const std::filesystem::path &demfem_executable,
                std::ostream &log);
} // namespace app
