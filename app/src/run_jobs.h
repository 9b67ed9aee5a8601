#pragma once
/// @file
/// What `demfem calibrate`, `sweep`, `hopper`, `biaxial` and `shear` share (internal to app/): a scene
/// turned into a run in a cache folder named by a hash of its text, the runs started as `demfem
/// run` processes of their own, several at once, timed by their CPU time, and what their reports
/// and templates read and print.

#include <app/scene.h>

#include <filesystem>
#include <iosfwd>
#include <initializer_list>
#include <map>
#include <set>
#include <span>
#include <string>
#include <vector>

namespace app
{
  class PrmConfig;
}

namespace app::runs
{
  /// One scene to run, in its cache folder.
  struct Job
  {
    std::string label;               ///< for the progress lines
    std::filesystem::path directory; ///< scene.prm, run.log, the run's outputs, `finished`
    std::string scene_text;          ///< the scene, writing into `directory`
    bool cached = false;             ///< `finished` was there: not run again
    bool failed = false;
    std::string failure;             ///< why, for the report
    double cpu_seconds = 0.0;        ///< user + system time of the run's process [s]
    /// The scene leaves its thread count automatic (Time/Threads = 0): run_jobs then gives the
    /// run its share of the cores (`--threads`), so that parallel runs do not oversubscribe them.
    bool automatic_threads = false;
  };

  /// Makes the scene's file names (STL, CSV, structure meshes) absolute from the folder of
  /// `scene_file`: a run's copy of the scene lives in another folder.
  void absolutize_files(Scene &scene, const std::filesystem::path &scene_file);

  /**
   * The job for `scene`: its cache folder is `runs_dir/<prefix>-<FNV-1a hash of the scene text
   * with an empty Output/Directory>`, so the same scene is the same folder in every sweep; a
   * scene without VTU output gets one at its end time (a measurement reads the last snapshot).
   * The text is read back (read_scene_text()) so that a scene the run would refuse is refused
   * here, before any run starts.
   */
  Job make_job(Scene scene, const std::filesystem::path &runs_dir, const std::string &prefix,
               std::string label);

  /**
   * Runs the jobs that are not cached, `jobs` at once (`exe run scene.prm --quiet`, resumed with
   * --restart from the folder's checkpoint after an interruption), printing a line per run to
   * `log` under the name `tool`. A run that exits 0 writes `finished` (with its CPU time); one
   * that fails is marked failed with its exit status and the sweep goes on. Returns 130 when a
   * run was interrupted (the others are waited for), 0 otherwise.
   */
  int run_jobs(std::vector<Job> &list, const std::filesystem::path &exe, unsigned int jobs,
               const std::string &tool, std::ostream &log);

  /// The columns of a probe CSV by header name. Throws std::runtime_error naming the file (and
  /// line) when it is missing, empty, or has a malformed row.
  std::map<std::string, std::vector<double>> read_columns(const std::filesystem::path &file);

  /// The column `name` of `columns` (read from `file`); throws std::runtime_error naming the file
  /// when there is none.
  const std::vector<double> &column(const std::map<std::string, std::vector<double>> &columns,
                                    const std::string &name, const std::filesystem::path &file);

  /// `x` printed with the printf format `f` (the reports' numbers).
  std::string format(double x, const char *f = "%.6g");

  /**
   * The "## Failures and warnings" section of a virtual experiment's report (`demfem biaxial`,
   * `shear`): a line "- failed: <failure>" per entry of `failures` (the runs that failed or
   * could not be measured), then "- <labels[k]>: <warning>" per entry of `warnings[k]`, the
   * warnings of measured run k (`labels` and `warnings` have one entry per measured run, e.g.
   * "seed 5"). Writes nothing when there are neither failures nor warnings.
   */
  void write_failures_and_warnings(std::ostream &md, const std::vector<std::string> &failures,
                                   const std::vector<std::string> &labels,
                                   const std::vector<std::vector<std::string>> &warnings);

  /// The material scene of a virtual experiment's template (its cards, and the material and
  /// size distribution of its first insertion), its file names made absolute; throws
  /// InputError when it has no insertion.
  Scene read_material_scene(const std::filesystem::path &file);

  /// The density of the material of the material scene's first insertion [kg/m³]; 0 when it
  /// names no material of the scene (or there is no insertion).
  double insertion_density(const Scene &material);

  /// The walls' card of a virtual experiment's template: that of the material scene's first
  /// wall (plane, cylinder or mesh), else its particle card; with no motion of its own.
  WallCommonSpec template_wall_card(const Scene &material);

  /// The head of a virtual experiment's scene made from its material scene: the title, the
  /// material scene's materials, contact card, gravity, time-step settings (one thread unless
  /// it sets a count: the runs go side by side as processes of their own, and the results do not
  /// depend on it), seed and coarse graining, whose reference length is the experiment's
  /// `length`, named `length_name`.
  Scene experiment_scene(const Scene &material, const std::string &title,
                         const std::string &length_name, double length);

  /// `count` spheres of the material scene's first insertion (its material and size
  /// distribution) filled at random into the box [lo, hi]: the insertion "specimen".
  InsertionSpec specimen_fill(const Scene &material, const Vector3 &lo, const Vector3 &hi,
                              unsigned long count);

  /// Adds the probes every `interval` steps: one of Kind = wall per name of `walls`, then
  /// "specimen", a region probe of the particles in [lo, hi] (count and mass).
  void add_specimen_probes(Scene &scene, std::span<const char *const> walls,
                           const Vector3 &lo, const Vector3 &hi, unsigned long interval);

  /// The entries a virtual experiment's configuration section opens with (`demfem hopper`,
  /// `biaxial`, `shear`): where its reports go, how many runs at once, replicates, and the
  /// material scene.
  struct ExperimentHead
  {
    std::filesystem::path output;   ///< `Output directory`, relative to the working directory
    unsigned int jobs = 2;          ///< `Jobs`: runs at once, 1–64
    unsigned int seeds = 1;         ///< `Seeds`: replicates per point, seeds Random seed, +1, …
    std::filesystem::path scene;    ///< `Scene`: the material scene, from the config's folder
  };

  /// `Section/Smoothing`, the rows of a record's running mean: odd, 1–1001 (InputError naming
  /// the file, line and entry otherwise); `fallback` when not set.
  unsigned int read_smoothing(const PrmConfig &config, const std::string &section,
                              unsigned int fallback);

  /// "Section/Entry" of the head's entries and of `own`: the known entries of a PrmConfig.
  std::set<std::string> experiment_entries(const std::string &section,
                                           std::initializer_list<const char *> own);

  /// Reads and checks the head of `section` (InputError naming file, line, entry and range: an
  /// empty `Output directory`, `Jobs` or `Seeds` out of range, no `Scene`).
  ExperimentHead read_experiment_head(const PrmConfig &config, const std::string &section,
                                      const std::string &default_output);
} // namespace app::runs
