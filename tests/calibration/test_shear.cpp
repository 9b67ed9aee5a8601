// The direct shear measurement (calibration/shear.h) against a synthetic record of known answers:
// σ = p; a stress ratio τ/σ that rises linearly to its peak R_p at x_p, falls linearly to R_r at
// x_s and stays there; a height that contracts at slope −c up to x_c and then dilates at slope d.
// Closed forms: the peak R_p at x_p with φ = atan(R_p); the residual R_r with φ = atan(R_r); the
// largest contraction c x_c; the dilatancy angle atan(d). The Mohr–Coulomb fit recovers a line
// exactly, and with residuals (e, −2e, e) at σ = (1, 2, 3) s (orthogonal to the line's basis)
// the same line with the standard error √3 e/s of the slope.
#include <calibration/shear.h>

#include <dem/core/error.h>

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <numbers>
#include <vector>

namespace
{
  constexpr double p = 2e3, R_p = 0.8, R_r = 0.55, x_p = 2e-3, x_s = 4e-3, h0 = 0.03, c = 0.1,
                   x_c = 1e-3, d = 0.2, dx = 1e-6;

  double ratio(const double x)
  {
    if (x <= x_p)
      return R_p * x / x_p;
    if (x <= x_s)
      return R_p + (x - x_p) / (x_s - x_p) * (R_r - R_p);
    return R_r;
  }

  double height(const double x)
  {
    return x <= x_c ? h0 - c * x : h0 - c * x_c + d * (x - x_c);
  }

  std::vector<calibration::ShearSample> record(const double x_end = 8e-3)
  {
    std::vector<calibration::ShearSample> r;
    for (int i = 0; i * dx <= x_end * (1 + 1e-12); ++i)
      {
        const double x = i * dx;
        r.push_back({x, ratio(x) * p, p, height(x)});
      }
    return r;
  }

  double deg(const double rad)
  {
    return rad * 180.0 / std::numbers::pi;
  }
} // namespace

TEST(ShearMeasurement, RecoversPeakResidualAndDilationOfASyntheticRecord)
{
  const auto m = calibration::measure_shear(record());
  // the record resolves the peak to one row: exact to round-off
  EXPECT_NEAR(m.peak_stress_ratio, R_p, 1e-12);
  EXPECT_NEAR(m.peak_displacement, x_p, 1e-12);
  EXPECT_NEAR(m.peak_shear_stress, R_p * p, 1e-9);
  EXPECT_NEAR(m.peak_friction_angle, deg(std::atan(R_p)), 1e-9);
  // the residual window (the last 20 %: x in [6.4, 8] mm) lies on the plateau
  EXPECT_NEAR(m.residual_stress_ratio, R_r, 1e-12);
  EXPECT_NEAR(m.residual_stress_ratio_error, 0.0, 1e-12);
  EXPECT_NEAR(m.residual_friction_angle, deg(std::atan(R_r)), 1e-9);
  EXPECT_NEAR(m.residual_shear_stress, R_r * p, 1e-9);
  EXPECT_NEAR(m.max_contraction, c * x_c, 1e-12);
  EXPECT_NEAR(m.final_dilation, height(8e-3) - h0, 1e-12);
  EXPECT_NEAR(m.dilatancy_angle, deg(std::atan(d)), 1e-6);
  EXPECT_NEAR(m.mean_normal_stress, p, 1e-9);
  EXPECT_NEAR(m.normal_stress_spread, 0.0, 1e-12);
  EXPECT_TRUE(m.warnings.empty());
}

TEST(ShearMeasurement, SmoothingKeepsALinearPeakAndWarnsWithoutAPeak)
{
  // a running mean of 5 rows over a peak of two straight lines, rising by `up` per row and
  // falling by `down`: centred at the kink the window's deficit below R_p is 3 up + 3 down, one
  // row later up + 6 down, two rows later 10 down. With 3 down < 2 up and up < 4 down the middle
  // one is the least: the peak is R_p − (up + 6 down)/5 at x_p + dx
  calibration::ShearSettings s;
  s.smoothing = 5;
  const auto m = calibration::measure_shear(record(), s);
  const double up = R_p / x_p * dx, down = (R_p - R_r) / (x_s - x_p) * dx;
  ASSERT_LT(3 * down, 2 * up);
  ASSERT_LT(up, 4 * down);
  EXPECT_NEAR(m.peak_stress_ratio, R_p - (up + 6 * down) / 5, 1e-12);
  EXPECT_NEAR(m.peak_displacement, x_p + dx, 1e-12);
  // stopped before the peak: the last row is the largest, and the measurement says so
  const auto early = calibration::measure_shear(record(1.5e-3));
  ASSERT_EQ(early.warnings.size(), 1u);
  EXPECT_NE(early.warnings[0].find("lower bound"), std::string::npos);
}

TEST(ShearMeasurement, WarnsWhenTheNormalStressIsNotHeld)
{
  auto r = record();
  for (std::size_t i = 0; i < r.size(); ++i)
    r[i].normal_stress = p * (1.0 + (i % 2 ? 0.15 : -0.15));
  const auto m = calibration::measure_shear(r);
  EXPECT_NEAR(m.normal_stress_spread, 0.15, 1e-3);
  EXPECT_FALSE(m.warnings.empty());
}

TEST(ShearMeasurement, RefusesBadRecordsAndSettings)
{
  auto r = record();
  r[10].normal_stress = 0.0;
  EXPECT_THROW(calibration::measure_shear(r), dem::InvalidParameter);
  r = record();
  r[10].displacement = -1.0;
  EXPECT_THROW(calibration::measure_shear(r), dem::InvalidParameter);
  EXPECT_THROW(calibration::measure_shear(std::vector<calibration::ShearSample>(2)),
               dem::InvalidParameter);
  calibration::ShearSettings s;
  s.smoothing = 4;
  EXPECT_THROW(calibration::measure_shear(record(), s), dem::InvalidParameter);
  s = {};
  s.residual_share = 0.0;
  EXPECT_THROW(calibration::measure_shear(record(), s), dem::InvalidParameter);
}

TEST(MohrCoulombFit, RecoversALineAndItsStandardErrors)
{
  const double cohesion = 150.0, slope = 0.6;
  const std::vector<double> sigma = {1e3, 2e3, 3e3};
  std::vector<double> tau;
  for (const double s : sigma)
    tau.push_back(cohesion + slope * s);
  auto f = calibration::fit_mohr_coulomb(sigma, tau);
  EXPECT_NEAR(f.slope, slope, 1e-12);
  EXPECT_NEAR(f.cohesion, cohesion, 1e-9);
  EXPECT_NEAR(f.friction_angle, deg(std::atan(slope)), 1e-9);
  EXPECT_NEAR(f.friction_angle_error, 0.0, 1e-9);
  // residuals (e, −2e, e): the same line; s² = 6e²/(n − 2), S_xx = 2 (1e3)², σ_b = √3 e/1e3
  const double e = 20.0;
  tau[0] += e;
  tau[1] -= 2 * e;
  tau[2] += e;
  f = calibration::fit_mohr_coulomb(sigma, tau);
  EXPECT_NEAR(f.slope, slope, 1e-12);
  EXPECT_NEAR(f.cohesion, cohesion, 1e-9);
  const double sb = std::sqrt(3.0) * e / 1e3;
  EXPECT_NEAR(f.friction_angle_error, deg(sb / (1 + slope * slope)), 1e-9);
  // σ_c² = s² (1/n + σ̄²/S_xx) = 6e² (1/3 + 4/2)
  EXPECT_NEAR(f.cohesion_error, std::sqrt(6 * e * e * (1.0 / 3 + 2.0)), 1e-9);
  EXPECT_NEAR(f.rms_residual, std::sqrt(6 * e * e / 3), 1e-9);
  // two points: the line, no error estimate
  f = calibration::fit_mohr_coulomb(
      std::vector<double>{1e3, 3e3},
      std::vector<double>{cohesion + slope * 1e3, cohesion + slope * 3e3});
  EXPECT_NEAR(f.slope, slope, 1e-12);
  EXPECT_TRUE(std::isnan(f.friction_angle_error));
}

TEST(MohrCoulombFit, RefusesTooFewOrEqualNormalStresses)
{
  EXPECT_THROW(calibration::fit_mohr_coulomb(std::vector<double>{1e3}, std::vector<double>{500}),
               dem::InvalidParameter);
  EXPECT_THROW(
      calibration::fit_mohr_coulomb(std::vector<double>{1e3, 1e3}, std::vector<double>{500, 600}),
      dem::InvalidParameter);
  EXPECT_THROW(
      calibration::fit_mohr_coulomb(std::vector<double>{1e3, 2e3}, std::vector<double>{500}),
      dem::InvalidParameter);
  EXPECT_THROW(calibration::fit_mohr_coulomb(std::vector<double>{1e3, 2e3},
                                             std::vector<double>{500, std::nan("")}),
               dem::InvalidParameter);
}
