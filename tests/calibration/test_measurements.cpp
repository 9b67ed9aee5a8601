// The measurement routines of the virtual experiments against beds of known geometry: a drum
// bed frozen at a known angle (flat, S-shaped, and spinning fast), a cone of known slope, and
// discharge rates that follow Beverloo's law exactly and with noise.
#include <calibration/measurements.h>

#include <dem/core/error.h>

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

using dem::Vec3;

namespace
{
  constexpr double deg = std::numbers::pi / 180.0;

  /// Spheres of radius r on a jittered square lattice (in x, z; a few layers along the axis y)
  /// filling the drum (axis y through the origin, radius R) below the surface z = s(x).
  template <typename Surface>
  void drum_bed(const double R, const double r, Surface s, std::mt19937 &rng,
                std::vector<Vec3> &x, std::vector<double> &radius)
  {
    std::uniform_real_distribution<double> shift(0.0, 2.0 * r), jitter(-0.2 * r, 0.2 * r);
    const double sx = shift(rng), sz = shift(rng);
    x.clear();
    radius.clear();
    for (double px = -R + sx; px < R; px += 2.0 * r)
      for (double pz = -R + sz; pz < R; pz += 2.0 * r)
        for (double py = 0.0; py < 6.0 * r; py += 2.0 * r)
          {
            const Vec3 p(px + jitter(rng), py, pz + jitter(rng));
            if (std::hypot(p.x(), p.z()) < R - r && p.z() < s(p.x()))
              {
                x.push_back(p);
                radius.push_back(r);
              }
          }
  }

  calibration::DrumImage image_of(const double omega, const double R, const double r,
                                  const std::function<double(double)> &s)
  {
    calibration::DrumGeometry g;
    g.radius = R;
    g.angular_speed = omega;
    calibration::DrumImage image(g, 200);
    std::mt19937 rng(5);
    std::vector<Vec3> x;
    std::vector<double> radius;
    for (int frame = 0; frame < 24; ++frame)
      {
        drum_bed(R, r, s, rng, x, radius);
        image.add_frame(x, radius);
      }
    return image;
  }
} // namespace

// A half-filled drum frozen at 30°, 32° and 40° (Froude number 2.5e-3: rolling): the angle to
// within the lattice's roughness (0.5°), a flat surface, no warning.
TEST(DrumMeasurement, FrozenBedAtAKnownAngle)
{
  const double R = 0.1, r = 1.5e-3;
  for (const double angle : {30.0, 32.0, 40.0})
    {
      const double t = std::tan(angle * deg);
      const calibration::DrumImage image =
        image_of(0.5, R, r, [t](const double x) { return t * x; });
      const calibration::DrumMeasurement m = calibration::measure_drum(image);
      EXPECT_NEAR(m.angle_deg, angle, 0.5);
      EXPECT_LT(m.uncertainty_deg, 0.3);
      EXPECT_EQ(m.block_angles_deg.size(), 4u);
      EXPECT_NEAR(m.froude, 0.25 * R / 9.81, 1e-12);
      EXPECT_LT(m.shape_index, 0.01);
      EXPECT_EQ(m.regime, calibration::DrumRegime::rolling);
      EXPECT_TRUE(m.warnings.empty());
      EXPECT_EQ(m.frames, 24u);
    }
}

// An S-shaped (cascading) surface is classified cascading and warned about at a Froude number
// that alone would allow rolling; a drum at Fr = 0.3 is cataracting, the paper's Fig. 7 case.
TEST(DrumMeasurement, ClassifiesTheRegimeAndWarns)
{
  const double R = 0.1, r = 1.5e-3;
  const double t = std::tan(35.0 * deg);
  const calibration::DrumImage s_shape = image_of(
    0.5, R, r, [&](const double x) { return t * x + 0.15 * R * std::sin(std::numbers::pi * x / R); });
  const calibration::DrumMeasurement m = calibration::measure_drum(s_shape);
  EXPECT_GT(m.shape_index, 0.02);
  EXPECT_EQ(m.regime, calibration::DrumRegime::cascading);
  ASSERT_EQ(m.warnings.size(), 1u);
  EXPECT_NE(m.warnings[0].find("cascading regime"), std::string::npos) << m.warnings[0];
  EXPECT_NE(m.warnings[0].find("Fig. 7"), std::string::npos);

  const double omega = std::sqrt(0.3 * 9.81 / R);
  const calibration::DrumImage fast =
    image_of(omega, R, r, [t](const double x) { return t * x; });
  const calibration::DrumMeasurement f = calibration::measure_drum(fast);
  EXPECT_NEAR(f.froude, 0.3, 1e-12);
  EXPECT_EQ(f.regime, calibration::DrumRegime::cataracting);
  EXPECT_EQ(f.warnings.size(), 1u);

  calibration::DrumGeometry g;
  calibration::DrumImage empty(g);
  EXPECT_THROW(calibration::measure_drum(empty), dem::InvalidParameter);
  g.gravity = Vec3(0.0, -9.81, 0.0); // along the axis
  EXPECT_THROW(calibration::DrumImage{g}, dem::InvalidParameter);
}

// A cone of lattice spheres with a 30° (and 38°) flank: the angle to within 1°, and the
// sectors agree.
TEST(PileMeasurement, ConeOfKnownSlope)
{
  const double r = 1e-3, H = 0.05;
  for (const double angle : {30.0, 38.0})
    {
      const double t = std::tan(angle * deg);
      std::vector<Vec3> x;
      std::vector<double> radius;
      std::mt19937 rng(2);
      std::uniform_real_distribution<double> jitter(-0.2 * r, 0.2 * r);
      const double base = H / t;
      for (double px = -base; px <= base; px += 2.0 * r)
        for (double py = -base; py <= base; py += 2.0 * r)
          for (double pz = r; pz < H; pz += 2.0 * r)
            {
              const Vec3 p(px + jitter(rng), py + jitter(rng), pz);
              if (p.z() + r <= H - t * std::hypot(p.x(), p.y()))
                {
                  x.push_back(p);
                  radius.push_back(r);
                }
            }
      const calibration::PileMeasurement m = calibration::measure_pile(x, radius);
      EXPECT_NEAR(m.angle_deg, angle, 1.0);
      EXPECT_EQ(m.sector_angles_deg.size(), 4u);
      EXPECT_LT(m.uncertainty_deg, 0.5);
      EXPECT_NEAR(m.height, H, 4.0 * r);
    }
  std::vector<Vec3> few(5, Vec3::Zero());
  std::vector<double> rr(5, 1e-3);
  EXPECT_THROW(calibration::measure_pile(few, rr), dem::InvalidParameter);
}

// Rates from Beverloo's law with C = 0.58, k = 1.4 are fitted back exactly; with 2 % noise
// the constants are within three of their reported standard errors.
TEST(BeverlooFit, RecoversTheConstants)
{
  const double c = 0.58, k = 1.4, d = 2e-3, rho = 1500.0, g = 9.81;
  std::vector<double> orifice, rate, noisy;
  std::mt19937 rng(8);
  std::normal_distribution<double> noise(0.0, 0.02);
  for (double D = 10e-3; D <= 30.01e-3; D += 2.5e-3)
    {
      orifice.push_back(D);
      rate.push_back(c * rho * std::sqrt(g) * std::pow(D - k * d, 2.5));
      noisy.push_back(rate.back() * (1.0 + noise(rng)));
    }
  const calibration::BeverlooFit exact = calibration::fit_beverloo(orifice, rate, d, rho, g);
  EXPECT_NEAR(exact.c, c, 1e-10);
  EXPECT_NEAR(exact.k, k, 1e-8);
  EXPECT_LT(exact.rms_relative, 1e-10);
  const calibration::BeverlooFit fit = calibration::fit_beverloo(orifice, noisy, d, rho, g);
  EXPECT_GT(fit.c_error, 0.0);
  EXPECT_GT(fit.k_error, 0.0);
  EXPECT_LT(std::abs(fit.c - c), 3.0 * fit.c_error);
  EXPECT_LT(std::abs(fit.k - k), 3.0 * fit.k_error);
  EXPECT_NEAR(fit.rms_relative, 0.02, 0.015);
  noisy[2] = 0.0; // a jammed orifice
  EXPECT_THROW(calibration::fit_beverloo(orifice, noisy, d, rho, g), dem::InvalidParameter);
}

namespace
{
  /// A hopper's mass-flow record sampled every dt: nothing before t0 (the fill settling), then
  /// w0 + noise until the inventory m0 has left (at t0 + m0/w0), then nothing.
  void discharge_record(const double w0, const double sigma, const double m0, const double t0,
                        const double dt, const double t_end, std::mt19937 &rng,
                        std::vector<double> &t, std::vector<double> &w)
  {
    std::normal_distribution<double> noise(0.0, sigma);
    t.clear();
    w.clear();
    for (double s = 0.0; s < t_end; s += dt)
      {
        t.push_back(s);
        w.push_back(s >= t0 && s < t0 + m0 / w0 ? w0 + noise(rng) : 0.0);
      }
  }
} // namespace

// A noiseless record: the rate is w0 exactly, its error 0, and the window opens and closes where
// Q(t) = w0 (t − t0) reaches 20 % and 70 % of the inventory, t0 + 0.2 m0/w0 and t0 + 0.7 m0/w0
// (to one sample).
TEST(DischargeMeasurement, WindowAndRateOfAnExactRecord)
{
  const double w0 = 0.25, m0 = 0.5, t0 = 0.3, dt = 1e-3;
  std::mt19937 rng(1);
  std::vector<double> t, w;
  discharge_record(w0, 0.0, m0, t0, dt, 3.0, rng, t, w);
  const calibration::DischargeMeasurement m = calibration::measure_discharge(t, w, m0);
  EXPECT_DOUBLE_EQ(m.rate, w0);
  EXPECT_EQ(m.uncertainty, 0.0);
  EXPECT_NEAR(m.window_start, t0 + 0.2 * m0 / w0, 1.5 * dt);
  EXPECT_NEAR(m.window_end, t0 + 0.7 * m0 / w0, 1.5 * dt);
  EXPECT_TRUE(m.window_closed_by_fraction);
  EXPECT_NEAR(m.discharged_mass, m0, w0 * dt);
  EXPECT_EQ(m.block_rates.size(), 5u);
  EXPECT_TRUE(m.warnings.empty());
  // a start time later than the start fraction's opens the window itself
  const calibration::DischargeMeasurement late =
    calibration::measure_discharge(t, w, m0, {.start_fraction = 0.05, .start_time = 1.0});
  EXPECT_NEAR(late.window_start, 1.0, 1.5 * dt);
  EXPECT_NEAR(late.window_end, t0 + 0.7 * m0 / w0, 1.5 * dt);
  EXPECT_DOUBLE_EQ(late.rate, w0);
  // ... and one earlier changes nothing
  EXPECT_NEAR(calibration::measure_discharge(t, w, m0, {.start_time = 0.1}).window_start,
              t0 + 0.2 * m0 / w0, 1.5 * dt);
}

// White noise of standard deviation σ on w0, N samples in the window: the block averages' standard
// error estimates σ/√N. Over 400 records, the mean squared error estimate is σ²/N within 10 %, the
// scatter of the measured rates about w0 is σ/√N within 10 %, and the t-statistic
// (W − w0)/error, with 4 degrees of freedom, lies within ±1 for P(|t₄| < 1) = 62.6 % of them
// (within 5 %).
TEST(DischargeMeasurement, BlockAverageErrorMatchesWhiteNoise)
{
  const double w0 = 0.1, sigma = 0.05, m0 = 0.2, t0 = 0.2, dt = 2e-3;
  std::mt19937 rng(2);
  std::vector<double> t, w;
  double mean_var = 0.0, scatter = 0.0, inside = 0.0;
  std::size_t n_samples = 0;
  const int records = 400;
  for (int r = 0; r < records; ++r)
    {
      discharge_record(w0, sigma, m0, t0, dt, 3.0, rng, t, w);
      const calibration::DischargeMeasurement m = calibration::measure_discharge(t, w, m0);
      n_samples = m.samples;
      mean_var += m.uncertainty * m.uncertainty / records;
      scatter += (m.rate - w0) * (m.rate - w0) / records;
      inside += std::abs(m.rate - w0) < m.uncertainty ? 1.0 / records : 0.0;
    }
  // the window holds 50 % of m0 at w0: 0.5 m0/w0/dt samples, the noise moves its ends a little
  EXPECT_NEAR(double(n_samples), 0.5 * m0 / w0 / dt, 0.1 * 0.5 * m0 / w0 / dt);
  const double expected = sigma * sigma / double(n_samples);
  EXPECT_NEAR(mean_var / expected, 1.0, 0.1);
  EXPECT_NEAR(scatter / expected, 1.0, 0.15);
  EXPECT_NEAR(inside, 0.626, 0.05);
}

// A rate that falls by a quarter per second is reported as not steady; a run too short for a
// window, a record of mismatched lengths, times that go back and bad settings are refused.
TEST(DischargeMeasurement, DriftWarnsAndBadRecordsAreRefused)
{
  std::vector<double> t, w;
  for (int i = 0; i < 2000; ++i)
    {
      t.push_back(i * 1e-3);
      w.push_back(0.2 * (1.0 - 0.5 * i / 2000.0));
    }
  const calibration::DischargeMeasurement m = calibration::measure_discharge(t, w, 0.5);
  EXPECT_FALSE(m.window_closed_by_fraction); // 0.3 kg of 0.5 passed: the record ends first
  ASSERT_EQ(m.warnings.size(), 1u);
  EXPECT_NE(m.warnings[0].find("drifts"), std::string::npos);
  // the white-noise records of the test above: a steady rate; |t₃| > 4 in 2.8 % of them
  std::mt19937 rng(3);
  std::vector<double> tn, wn;
  int warned = 0;
  for (int r = 0; r < 100; ++r)
    {
      discharge_record(0.1, 0.05, 0.2, 0.2, 2e-3, 3.0, rng, tn, wn);
      warned += !calibration::measure_discharge(tn, wn, 0.2).warnings.empty();
    }
  EXPECT_LE(warned, 8);
  EXPECT_THROW(calibration::measure_discharge(t, w, 10.0), dem::InvalidParameter); // jammed
  std::vector<double> shorter(w.begin(), w.end() - 1);
  EXPECT_THROW(calibration::measure_discharge(t, shorter, 0.4), dem::InvalidParameter);
  std::vector<double> back = t;
  back[10] = back[9];
  EXPECT_THROW(calibration::measure_discharge(back, w, 0.4), dem::InvalidParameter);
  EXPECT_THROW(calibration::measure_discharge(t, w, 0.0), dem::InvalidParameter);
  EXPECT_THROW(calibration::measure_discharge(t, w, 0.4, {.start_fraction = 0.5, .end_fraction = 0.4}),
               dem::InvalidParameter);
  EXPECT_THROW(calibration::measure_discharge(t, w, 0.4, {.end_fraction = 1.5}),
               dem::InvalidParameter);
  EXPECT_THROW(calibration::measure_discharge(t, w, 0.4, {.blocks = 1}), dem::InvalidParameter);
  EXPECT_THROW(calibration::measure_discharge(t, w, 0.4, {.start_time = -1.0}), dem::InvalidParameter);
  EXPECT_THROW(calibration::measure_discharge(t, w, 0.4, {.start_time = 5.0}), dem::InvalidParameter);
  // 0.2 .. 0.201 of 0.4 kg pass in 2 ms: 3 samples, fewer than 2 per block
  EXPECT_THROW(calibration::measure_discharge(t, w, 0.4, {.start_fraction = 0.2, .end_fraction = 0.201}),
               dem::InvalidParameter);
}
