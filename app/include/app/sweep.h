#pragma once
/// @file
/// `demfem sweep CONFIG.prm`: speed against error for any scene. One numerical setting of a
/// scene file (the DEM critical fraction, the NORMK scaling, the structure's step fraction, the
/// coarse-graining factor) takes a list of values and a finer reference value; every run is a
/// `demfem run` process of its own (cached like calibrate's runs), timed by its CPU time; a
/// chosen column of one of its CSV outputs is compared with the reference run's; the table,
/// the error-against-time PNG and the cheapest setting under the stated error go into a report.
///
/// <h3>The configuration</h3>
/// ```
/// subsection Sweep
///   set Output directory = output/sweep       # relative to the working directory
///   set Scene            = pile.prm           # relative to this file
///   set Entry            = Time/Critical fraction
///                          # | Contact/NORMK | Structure 1/Time step fraction
///                          # | Coarse graining/Scale factor
///   set Values           = 0.4, 0.2, 0.1      # the settings measured
///   set Reference        = 0.025              # the finest setting, the errors are against it
///   set Measure          = diagnostics.csv:kinetic_translational   # <CSV of the run>:<column>
///   set Error            = history            # history (relative L2 over the run) | final
///   set Error target     = 0.01               # the cheapest setting below it is named
///   set Jobs             = 1                  # runs at once (1: CPU times undisturbed)
/// end
/// ```

#include <filesystem>
#include <iosfwd>

namespace app
{
  /**
   * Runs the sweep of `config` with `demfem_executable run ...` per setting; `log` gets the
   * progress. Returns 0 with the report written, 1 when the reference run or every run failed.
   * Throws InputError for a bad configuration or scene (before any run starts).
   */
  int sweep(const std::filesystem::path &config, const std::filesystem::path &demfem_executable,
            std::ostream &log);
} // namespace app
