#pragma once
/// @file
/// The measurement of a biaxial (or triaxial) compression test (the reference paper's Fig. 5):
/// from the specimen's stress–strain record, the elastic slope of the initial part, the onset of
/// yield, the peak and residual stress ratio σ1/σ3 with their friction angles, and the
/// volumetric strain. Compression is positive throughout.

#include <span>
#include <string>
#include <vector>

namespace calibration
{
  /// One row of a biaxial test's record.
  struct BiaxialSample
  {
    double axial_strain = 0.0;      ///< ε_a = (H0 − H)/H0 [-]
    double volumetric_strain = 0.0; ///< ε_v = 1 − V/V0 [-] (contraction positive)
    double sigma1 = 0.0;            ///< axial stress σ1 = F_top / A_top [Pa]
    double sigma3 = 0.0;            ///< lateral (confining) stress σ3 [Pa], > 0
  };

  /// How the record is read.
  struct BiaxialSettings
  {
    /// The elastic slope is the least-squares slope of q = σ1 − σ3 against ε_a over
    /// 0 ≤ ε_a ≤ elastic_strain [-] (the initial tangent; at least 3 rows must lie there).
    double elastic_strain = 1e-3;
    /// Yield starts where the secant slope (q − q0)/ε_a first drops below this fraction of the
    /// elastic slope (after the elastic window), 0 < fraction < 1.
    double yield_fraction = 0.9;
    /// The residual state: the mean over the last `residual_share` of the axial strain range.
    double residual_share = 0.2;
    /// Rows of the running mean that smooths σ1/σ3 before its peak is taken (odd, ≥ 1).
    unsigned int smoothing = 1;
  };

  /// What the record says.
  struct BiaxialMeasurement
  {
    double elastic_slope = 0.0;         ///< E = dq/dε_a at the start [Pa]
    double elastic_intercept = 0.0;     ///< q of the elastic line at ε_a = 0 [Pa]
    double yield_strain = 0.0;          ///< ε_a at the onset of yield [-] (NaN: not reached)
    double yield_stress_ratio = 0.0;    ///< σ1/σ3 there
    double peak_stress_ratio = 0.0;     ///< max of the (smoothed) σ1/σ3
    double peak_strain = 0.0;           ///< ε_a at the peak
    double peak_friction_angle = 0.0;   ///< φ = asin((σ1 − σ3)/(σ1 + σ3)) at the peak [deg]
    double residual_stress_ratio = 0.0; ///< mean σ1/σ3 over the residual window
    double residual_stress_ratio_error = 0.0; ///< standard deviation over that window
    double residual_friction_angle = 0.0;     ///< φ of the residual ratio [deg]
    double max_contraction = 0.0;             ///< largest ε_v [-]
    double final_volumetric_strain = 0.0;     ///< ε_v of the last row [-]
    /// The dilatancy angle ψ = asin(−dε_v/dε_a / (2 − dε_v/dε_a)) (plane strain: ε_v = ε_1 + ε_3)
    /// from the slope of ε_v over the residual window [deg]; > 0 dilates.
    double dilatancy_angle = 0.0;
    double mean_sigma3 = 0.0;          ///< mean confining stress over the record [Pa]
    double sigma3_spread = 0.0;        ///< its largest relative deviation from the mean [-]
    std::vector<std::string> warnings; ///< e.g. the peak at the record's end, no yield found
  };

  /// The friction angle [deg] of a stress ratio R = σ1/σ3: asin((R − 1)/(R + 1)).
  double friction_angle(double stress_ratio);

  /**
   * Measures a biaxial record whose rows are in increasing axial strain. Throws
   * dem::InvalidParameter (naming the setting or the row) for fewer than 3 rows in the elastic
   * window, a non-positive σ3, strains that decrease, or settings out of range.
   */
  BiaxialMeasurement measure_biaxial(std::span<const BiaxialSample> record,
                                     const BiaxialSettings &settings = {});
} // namespace calibration
