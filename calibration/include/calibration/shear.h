#pragma once
/// @file
/// The measurement of a direct shear test (issue 15, item 5): from the record of shear stress
/// against shear displacement under a normal stress, the peak and residual stress ratio τ/σ
/// with their friction angles and the dilation; and from tests at several normal stresses the
/// Mohr–Coulomb line τ = c + σ tan φ of the bulk material.

#include <span>
#include <string>
#include <vector>

namespace calibration
{
  /// One row of a direct shear test's record.
  struct ShearSample
  {
    double displacement = 0.0;  ///< relative displacement of the box halves [m]
    double shear_stress = 0.0;  ///< τ = T / A [Pa]
    double normal_stress = 0.0; ///< σ = N / A [Pa], > 0
    double height = 0.0;        ///< the specimen's height [m] (dilation: it grows)
  };

  /// How the record is read.
  struct ShearSettings
  {
    /// The residual state: the mean over the last `residual_share` of the displacement range.
    double residual_share = 0.2;
    /// Rows of the running mean that smooths τ/σ before its peak is taken (odd, ≥ 1).
    unsigned int smoothing = 1;
  };

  /// What the record says.
  struct ShearMeasurement
  {
    double peak_stress_ratio = 0.0;           ///< max of the (smoothed) τ/σ
    double peak_displacement = 0.0;           ///< the displacement there [m]
    double peak_shear_stress = 0.0;           ///< τ of the (smoothed) peak row, (τ/σ)·σ [Pa]
    double peak_friction_angle = 0.0;         ///< atan(τ/σ) at the peak [deg]
    double residual_stress_ratio = 0.0;       ///< mean τ/σ over the residual window
    double residual_stress_ratio_error = 0.0; ///< its standard deviation over the window
    double residual_shear_stress = 0.0;       ///< mean τ over the window [Pa]
    double residual_friction_angle = 0.0;     ///< atan of the residual ratio [deg]
    double mean_normal_stress = 0.0;          ///< mean σ over the record [Pa]
    double normal_stress_spread = 0.0;        ///< largest relative deviation of σ from its mean
    double max_contraction = 0.0;             ///< largest drop of the height below its start [m]
    double final_dilation = 0.0;              ///< height at the end minus at the start [m]
    /// The dilatancy angle ψ = atan(dh/dx) from the slope of the height over the residual
    /// window [deg]; > 0 dilates.
    double dilatancy_angle = 0.0;
    std::vector<std::string> warnings; ///< e.g. the peak at the record's end
  };

  /**
   * Measures a direct shear record whose rows are in non-decreasing displacement. Throws
   * dem::InvalidParameter (naming the setting or the row) for fewer than 3 rows, a
   * non-positive σ, a decreasing displacement, or settings out of range.
   */
  ShearMeasurement measure_shear(std::span<const ShearSample> record,
                                 const ShearSettings &settings = {});

  /// The Mohr–Coulomb line through (σ_k, τ_k) by least squares.
  struct MohrCoulombFit
  {
    double friction_angle = 0.0;       ///< φ = atan(slope) [deg]
    double friction_angle_error = 0.0; ///< its standard error [deg] (NaN for two points)
    double cohesion = 0.0;             ///< c, τ at σ = 0 [Pa]
    double cohesion_error = 0.0;       ///< its standard error [Pa] (NaN for two points)
    double slope = 0.0;                ///< tan φ
    double rms_residual = 0.0;         ///< RMS of τ − (c + σ tan φ) [Pa]
  };

  /**
   * Fits τ = c + σ tan φ to the points (σ_k, τ_k); the standard errors follow from the residual
   * variance with n − 2 degrees of freedom. Throws dem::InvalidParameter for fewer than two
   * points, sizes that differ, fewer than two distinct σ, or a non-finite value.
   */
  MohrCoulombFit fit_mohr_coulomb(std::span<const double> normal_stress,
                                  std::span<const double> shear_stress);
} // namespace calibration
