// The biaxial measurement (calibration/biaxial.h) against a synthetic record of known answers:
// σ3 = p, a stress ratio R(ε) = σ1/σ3 that is linear elastic (slope E/p) up to ε_y, hardens
// linearly (deviator slope H) to its peak R_p at ε_p, softens linearly to R_r at ε_s and stays
// there; the volumetric strain contracts at slope c up to ε_y, then dilates at slope −d.
// Closed forms: the elastic slope E; the secant q/ε falls below f E at
// ε = ε_y (E − H)/(f E − H) (on the hardening branch); the peak R_p at ε_p with
// φ = asin((R_p − 1)/(R_p + 1)); the residual R_r; max contraction c ε_y; the dilatancy angle
// ψ = asin(d/(2 + d)) (plane strain, ε_v = ε_1 + ε_3).
#include <calibration/biaxial.h>

#include <dem/core/error.h>

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <numbers>
#include <vector>

namespace
{
  constexpr double p = 1e5, E = 5e7, H = 5e6, eps_y = 2e-3, eps_p = 0.03, eps_s = 0.06, R_r = 2.5,
                   c = 0.5, d = 0.4, step = 1e-5;

  double deviator(const double e, const double R_p)
  {
    const double qy = E * eps_y;
    const double q_peak = (R_p - 1.0) * p;
    if (e <= eps_y)
      return E * e;
    if (e <= eps_p)
      return qy + H * (e - eps_y);
    if (e <= eps_s)
      return q_peak + (e - eps_p) / (eps_s - eps_p) * ((R_r - 1.0) * p - q_peak);
    return (R_r - 1.0) * p;
  }

  std::vector<calibration::BiaxialSample> record(const double eps_end = 0.1)
  {
    const double R_p = 1.0 + (E * eps_y + H * (eps_p - eps_y)) / p;
    std::vector<calibration::BiaxialSample> r;
    for (long i = 0; i * step <= eps_end + 1e-12; ++i)
      {
        const double e = i * step;
        calibration::BiaxialSample s;
        s.axial_strain = e;
        s.sigma3 = p;
        s.sigma1 = p + deviator(e, R_p);
        s.volumetric_strain = e <= eps_y ? c * e : c * eps_y - d * (e - eps_y);
        r.push_back(s);
      }
    return r;
  }
} // namespace

TEST(Biaxial, SyntheticRecordGivesItsSlopeYieldPeakResidualAndDilatancy)
{
  const auto r = record();
  calibration::BiaxialSettings s;
  s.elastic_strain = 1e-3;
  s.yield_fraction = 0.9;
  s.residual_share = 0.3; // ε from 0.07 to 0.1: the constant residual branch
  const calibration::BiaxialMeasurement m = calibration::measure_biaxial(r, s);
  const double R_p = 1.0 + (E * eps_y + H * (eps_p - eps_y)) / p;
  const double eps_yield = eps_y * (E - H) / (0.9 * E - H);
  std::printf("E %.6g Pa (%.6g); yield at %.6g (closed form %.6g); peak %.6g at %.6g (%.6g at "
              "%.6g), phi %.4f deg; residual %.6g (%.6g); psi %.4f deg (%.4f)\n",
              m.elastic_slope, E, m.yield_strain, eps_yield, m.peak_stress_ratio, m.peak_strain,
              R_p, eps_p, m.peak_friction_angle, m.residual_stress_ratio, R_r, m.dilatancy_angle,
              std::asin(d / (2 + d)) * 180 / std::numbers::pi);
  // the elastic branch is a straight line through the origin: exact to round-off
  EXPECT_NEAR(m.elastic_slope, E, 1e-9 * E);
  EXPECT_NEAR(m.elastic_intercept, 0.0, 1e-9 * E * eps_y);
  // the first row past the crossing: within one row spacing
  EXPECT_GE(m.yield_strain, eps_yield - 1e-12);
  EXPECT_LE(m.yield_strain, eps_yield + step + 1e-12);
  EXPECT_NEAR(m.yield_stress_ratio, 1.0 + deviator(m.yield_strain, R_p) / p, 1e-12);
  // the peak is a row of the record
  EXPECT_NEAR(m.peak_stress_ratio, R_p, 1e-12 * R_p);
  EXPECT_NEAR(m.peak_strain, eps_p, 1e-12);
  EXPECT_NEAR(m.peak_friction_angle, std::asin((R_p - 1) / (R_p + 1)) * 180 / std::numbers::pi,
              1e-10);
  EXPECT_NEAR(m.residual_stress_ratio, R_r, 1e-12);
  EXPECT_NEAR(m.residual_stress_ratio_error, 0.0, 1e-12);
  EXPECT_NEAR(m.residual_friction_angle, std::asin(1.5 / 3.5) * 180 / std::numbers::pi, 1e-10);
  EXPECT_NEAR(m.max_contraction, c * eps_y, 1e-15);
  EXPECT_NEAR(m.final_volumetric_strain, c * eps_y - d * (0.1 - eps_y), 1e-12);
  EXPECT_NEAR(m.dilatancy_angle, std::asin(d / (2 + d)) * 180 / std::numbers::pi, 1e-8);
  EXPECT_NEAR(m.mean_sigma3, p, 1e-9 * p);
  EXPECT_TRUE(m.warnings.empty()) << m.warnings.front();
}

// φ = asin((R − 1)/(R + 1)): R = 3 is 30°, R = 1 is 0°.
TEST(Biaxial, FrictionAngleOfStressRatio)
{
  EXPECT_NEAR(calibration::friction_angle(3.0), 30.0, 1e-12);
  EXPECT_NEAR(calibration::friction_angle(1.0), 0.0, 1e-12);
}

// A record that ends before the peak and before yield says so. Noise is smoothed by the running
// mean: σ1 alternately +5 % and −2.5 % gives a raw peak 5 % high, smoothed over 3 rows 2.5 %.
TEST(Biaxial, ShortRecordWarnsAndSmoothingTamesNoise)
{
  const auto r = record(1.5e-3); // elastic only
  const calibration::BiaxialMeasurement m = calibration::measure_biaxial(r);
  EXPECT_TRUE(std::isnan(m.yield_strain));
  ASSERT_EQ(m.warnings.size(), 2u);
  EXPECT_NE(m.warnings[0].find("no onset of yield"), std::string::npos);
  EXPECT_NE(m.warnings[1].find("peaks at the end"), std::string::npos);

  auto noisy = record();
  for (std::size_t i = 0; i < noisy.size(); ++i)
    noisy[i].sigma1 *= 1.0 + (i % 2 == 0 ? 0.05 : -0.025);
  calibration::BiaxialSettings s;
  s.smoothing = 1;
  const double R_p = 1.0 + (E * eps_y + H * (eps_p - eps_y)) / p;
  const double raw = calibration::measure_biaxial(noisy, s).peak_stress_ratio;
  s.smoothing = 3;
  const double smooth = calibration::measure_biaxial(noisy, s).peak_stress_ratio;
  std::printf("noisy peak %.5f, smoothed %.5f, true %.5f\n", raw, smooth, R_p);
  EXPECT_GT(raw, R_p * 1.04); // the +5 % spike
  // a window centred on a −2.5 % row holds two +5 % rows: (5 + 5 − 2.5)/3 = +2.5 %, half the
  // raw spike (the rows' own slope near the peak moves it by less than 0.1 %)
  EXPECT_NEAR(smooth, R_p * 1.025, 0.002 * R_p);
}

// Bad records and settings are refused, naming what is wrong.
TEST(Biaxial, BadInputIsRefused)
{
  auto refused = [](std::vector<calibration::BiaxialSample> r, calibration::BiaxialSettings s,
                    const std::string &expected) {
    try
      {
        calibration::measure_biaxial(r, s);
        ADD_FAILURE() << "accepted; expected " << expected;
      }
    catch (const dem::InvalidParameter &e)
      {
        EXPECT_NE(std::string(e.what()).find(expected), std::string::npos) << e.what();
      }
  };
  auto r = record();
  refused(std::vector<calibration::BiaxialSample>(r.begin(), r.begin() + 2), {}, "at least 3 rows");
  auto bad = r;
  bad[10].sigma3 = 0.0;
  refused(bad, {}, "row 10: sigma3");
  bad = r;
  bad[20].axial_strain = 0.0;
  refused(bad, {}, "row 20: axial strain");
  calibration::BiaxialSettings s;
  s.yield_fraction = 1.0;
  refused(r, s, "yield fraction");
  s = {};
  s.smoothing = 2;
  refused(r, s, "smoothing");
}
