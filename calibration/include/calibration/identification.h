#pragma once
/// @file
/// The paper's identification step: the iso-line of each experiment's target on its response
/// surface, their intersection (the identified pair), the valley of pairs that meet every target
/// within its tolerance, and a warning when the iso-lines cross at a shallow angle.

#include <calibration/response_surface.h>

#include <span>
#include <string>
#include <vector>

namespace calibration
{
  /// A measured target of one experiment: the surface of `quantity` should equal `value`, and
  /// pairs within ±tolerance of it count as equally good.
  struct Target
  {
    std::string quantity;
    double value = 0.0;
    double tolerance = 0.0; ///< > 0
  };

  /// A piece of an iso-line, from a to b.
  struct Segment
  {
    Point a, b;
  };

  /**
   * The iso-line f = level of a surface over its box: marching squares on a resolution ×
   * resolution grid of cells (corners evaluated, the crossing on each edge interpolated
   * linearly; a saddle cell is resolved by its centre value). Empty if the level is not
   * reached in the box.
   */
  std::vector<Segment> iso_line(const ResponseSurface &surface, double level,
                                unsigned int resolution = 100);

  /// What identify() found.
  struct Identification
  {
    /// The pair minimising Σ_k ((f_k − t_k)/tol_k)² over the box (Levenberg–Marquardt from
    /// the best grid point, kept inside the box).
    Point pair = {0.0, 0.0};
    /// (f_k(pair) − t_k)/tol_k per target: all within ±1 when the targets are met.
    std::vector<double> misfit;
    bool targets_met = false;
    /// The angle between the first two targets' iso-lines at the pair, in degrees (90:
    /// orthogonal), measured with each parameter scaled by its box width; 0 with one target.
    double crossing_angle_deg = 0.0;
    /// The shallow-crossing warning: below min_crossing_angle_deg the pair is ill-determined
    /// along the iso-lines (the paper's valley), or with a single target there is no pair.
    bool ill_conditioned = true;
    /// Grid points (resolution² over the box) meeting every target within its tolerance, and
    /// per target alone (the one-experiment valleys the paper warns about).
    std::vector<Point> valley;
    std::vector<std::vector<Point>> single_valleys;
    /// The valley's extent per parameter (min, max); the pair's ranges of indifference.
    std::array<std::array<double, 2>, 2> valley_range = {};
    /// The tolerance each target was judged with: √(tol² + loo²) with the surface's error.
    std::vector<double> effective_tolerance;
    std::vector<std::string> warnings;
  };

  /// Settings of identify().
  struct IdentificationSettings
  {
    unsigned int resolution = 101;      ///< grid points per parameter for the valley and start
    double min_crossing_angle_deg = 15.0; ///< below it: ill-conditioned
    /// Judge each target with √(tol² + loo²), its tolerance and its surface's leave-one-out
    /// error: pairs whose surfaces differ by less than what the runs can resolve are equally
    /// good (the valley), and a misfit counts in those units.
    bool include_surface_error = true;
  };

  /**
   * Identifies the pair of parameters that meets every target on its surface: surfaces[k]
   * goes with targets[k]; all surfaces share one box. Throws dem::InvalidParameter for empty or
   * mismatched lists, different boxes, or a tolerance that is not positive.
   */
  Identification identify(std::span<const ResponseSurface> surfaces,
                          std::span<const Target> targets,
                          const IdentificationSettings &settings = {});

  /// How far an identified pair lies from a reference identification: the coarse-graining
  /// comparison of the paper (the same calibration at another scale factor moves the pair
  /// unless the scaling laws hold).
  struct PairShift
  {
    Point shift = {0.0, 0.0}; ///< pair − reference pair, per parameter, in its own units
    /// shift / the reference valley's extent (max − min of Identification::valley_range) per
    /// parameter; NaN where the reference valley is empty or has no extent in that parameter
    Point relative = {0.0, 0.0};
    /// The pair meets every reference target on the reference surfaces within the tolerance
    /// the reference identification judged it with, |f_k(pair) − t_k| ≤ effective_tolerance_k:
    /// the valley's own criterion, evaluated at the pair rather than on the valley's grid.
    bool inside_valley = false;
  };

  /**
   * The shift of `pair` from `reference.pair` (identify() of `surfaces` and `targets`), per
   * parameter and relative to the reference valley's extent, and whether `pair` lies in that
   * valley. Throws dem::InvalidParameter when the surfaces, targets and the reference's
   * tolerances are not one per target, or the pair is not finite.
   */
  PairShift pair_shift(std::span<const ResponseSurface> surfaces, std::span<const Target> targets,
                       const Identification &reference, const Point &pair);
} // namespace calibration
