#pragma once
/// @file
/// Running a scene: the time loop with its pours, outputs, probes, progress line, checkpoints,
/// restarts and blow-up reports. This is what `demfem run` calls.
///
/// <h3>What a run writes (in the output directory)</h3>
/// - `particles.pvd` + `particles_NNNNNN.vtu`, `walls.pvd` + `walls_NNNNNN.vtu` every
///   VTU interval (and at t = 0 and at the end);
/// - `diagnostics.csv`, one row every Diagnostics interval (and at t = 0 and at the end), columns
///   in its header: energies (kinetic split into translation and rotation, potential, contact
///   elastic, the cumulative dissipation by normal damping, tangential damping, friction and
///   rolling friction, the work of walls, the energy brought in by inserted particles, and the
///   balance that stays constant up to the integration error), contact counts, the largest
///   overlap / radius, and force and torque on each wall;
/// - `<probe>.csv` per probe, a row every N steps and at the end: the full state of its
///   particles, or a structure's displacement or sag, a mass flow, a region's particles
///   (app::ProbeSpec);
/// - with a deformable structure: `<name>.pvd` + `<name>_NNNN.pvtu` (displacement, velocity,
///   von Mises stress, interface traction) with every particle snapshot, and in
///   `diagnostics.csv` its energies, the interface energy error, the coupled energy balance,
///   the load impulse and the reaction of every support;
/// - `checkpoint.bin` every Checkpoint interval, at the end, and on SIGINT/SIGTERM.
/// Every file is written to a temporary name and renamed, so a killed run never leaves a torn
/// file. The CSVs are kept in memory and rewritten at every output and checkpoint (their rows up
/// to the checkpoint are in it, so a restart continues them exactly).
///
/// <h3>Events in steps, not in time</h3>
/// Output j of an interval T happens before step ⌈jT/Δt⌉ (with a relative slack of 1e-9 against
/// round-off), a pour batch at ⌈t_b/Δt⌉, the end at ⌈t_end/Δt⌉: every event is a function of
/// integers and the fixed Δt, so an interrupted and restarted run meets them at the same steps.

#include <app/scene.h>
#include <app/scene_file.h>

#include <cstdint>
#include <filesystem>
#include <iosfwd>
#include <string>

namespace app
{
  /// Whether the progress line (and the informational lines around it) are shown; warnings
  /// are always written.
  enum class ProgressMode
  {
    automatic, ///< when stderr is a terminal
    always,    ///< --progress
    never      ///< --quiet: warnings and errors only
  };

  /// How `demfem run` was called.
  struct RunOptions
  {
    std::filesystem::path output_directory; ///< empty: the scene's Output/Directory
    std::filesystem::path restart;          ///< empty: start at t = 0
    ProgressMode progress = ProgressMode::automatic;
    /// Stop (as if interrupted: checkpoint, outputs, exit status 130) after this many steps of
    /// this run; 0: no limit. For tests of the interruption path.
    std::uint64_t interrupt_after_steps = 0;
  };

  /// How a run ended.
  struct RunResult
  {
    enum class Status
    {
      finished,    ///< reached End time
      interrupted, ///< SIGINT/SIGTERM (or interrupt_after_steps): checkpoint written
      blew_up      ///< stopped by a BlowUp; the last good checkpoint and outputs are left
    };
    Status status = Status::finished;
    double time = 0.0;       ///< simulated time reached [s]
    std::uint64_t steps = 0; ///< global step count reached
    std::size_t n_particles = 0;
    std::string message; ///< for interrupted / blew_up: what to tell the user
  };

  /**
   * Runs `scene` (read from `scene_file`, used for relative paths and messages; `source` gives
   * lines for messages). Writes the outputs listed in the file comment; `log` gets the notes a
   * user should see (warnings, where outputs go, the progress line).
   *
   * Throws InputError for a bad scene (before anything is written), dem::CheckpointError for a
   * refused restart file, std::runtime_error for an output that cannot be written.
   */
  RunResult run_scene(const Scene &scene, const std::filesystem::path &scene_file,
                      const SourceMap *source, const RunOptions &options, std::ostream &log);

  /// Prints what `demfem check` shows for a scene: particle count, K_n, K_t and damping for
  /// every material pair and radius range, walls, critical and chosen Δt, memory estimate, the
  /// law composition. Throws InputError like run_scene().
  void check_scene(const Scene &scene, const std::filesystem::path &scene_file,
                   const SourceMap *source, std::ostream &out);
} // namespace app
