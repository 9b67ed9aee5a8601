// Response surfaces and the identification of a pair of parameters from two experiments,
// against closed forms: exact polynomials are reproduced, noise is not interpolated, iso-lines
// lie on their level, and a twin experiment recovers the pair it was generated from.
#include <calibration/identification.h>
#include <calibration/response_surface.h>

#include <dem/core/error.h>

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

using calibration::ParameterBox;
using calibration::Point;
using calibration::ResponseSurface;
using calibration::Sample;

namespace
{
  /// Runs on an n × n grid over the box, measuring f (plus Gaussian noise of `sigma`).
  template <typename F>
  std::vector<Sample> grid(const ParameterBox &box, const unsigned int n, F f,
                           const double sigma = 0.0, const unsigned int seed = 1)
  {
    std::mt19937 rng(seed);
    std::normal_distribution<double> noise(0.0, 1.0);
    std::vector<Sample> s;
    for (unsigned int j = 0; j < n; ++j)
      for (unsigned int i = 0; i < n; ++i)
        {
          const Point p = {box.lower[0] + (box.upper[0] - box.lower[0]) * i / (n - 1),
                           box.lower[1] + (box.upper[1] - box.lower[1]) * j / (n - 1)};
          s.push_back({p, f(p) + sigma * noise(rng), sigma});
        }
    return s;
  }

  ParameterBox friction_box()
  {
    ParameterBox b;
    b.lower = {0.1, 0.0};
    b.upper = {0.9, 0.3};
    b.names = {"FRIC", "FRICR"};
    return b;
  }
} // namespace

// A quadratic is reproduced to round-off (degree 2 chosen: the cubic does no better), value
// and gradient, anywhere in the box.
TEST(ResponseSurface, ReproducesAQuadraticExactly)
{
  const ParameterBox box = friction_box();
  auto f = [](const Point &p) {
    return 20.0 + 15.0 * p[0] + 70.0 * p[1] - 8.0 * p[0] * p[0] + 30.0 * p[0] * p[1] -
           90.0 * p[1] * p[1];
  };
  const std::vector<Sample> s = grid(box, 5, f);
  const ResponseSurface rs(s, box, 3, "angle");
  EXPECT_EQ(rs.degree(), 2u);
  EXPECT_LT(rs.residual_rms(), 1e-12);
  EXPECT_LT(rs.loo_rms(), 1e-11);
  std::mt19937 rng(4);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (int k = 0; k < 100; ++k)
    {
      const Point p = {0.1 + 0.8 * u(rng), 0.3 * u(rng)};
      EXPECT_NEAR(rs(p), f(p), 1e-11);
      const Point g = rs.gradient(p);
      EXPECT_NEAR(g[0], 15.0 - 16.0 * p[0] + 30.0 * p[1], 1e-9);
      EXPECT_NEAR(g[1], 70.0 + 30.0 * p[0] - 180.0 * p[1], 1e-9);
    }
}

// A plane measured with noise σ: the leave-one-out residual chooses a low degree (a cubic
// through 36 noisy runs would chase the noise) and reports about σ.
TEST(ResponseSurface, DoesNotInterpolateNoise)
{
  const ParameterBox box = friction_box();
  const double sigma = 0.5;
  const std::vector<Sample> s =
    grid(box, 6, [](const Point &p) { return 30.0 + 10.0 * p[0] + 40.0 * p[1]; }, sigma, 7);
  const ResponseSurface rs(s, box, 3);
  EXPECT_LE(rs.degree(), 2u);
  EXPECT_GT(rs.loo_rms(), 0.6 * sigma);
  EXPECT_LT(rs.loo_rms(), 1.6 * sigma);
  EXPECT_LT(rs.residual_rms(), rs.loo_rms());
  // the fitted plane within a few σ/√n of the truth at the centre
  EXPECT_NEAR(rs({0.5, 0.15}), 30.0 + 5.0 + 6.0, 3.0 * sigma / std::sqrt(36.0));
}

TEST(ResponseSurface, RefusesBadRuns)
{
  const ParameterBox box = friction_box();
  auto f = [](const Point &p) { return p[0] + p[1]; };
  std::vector<Sample> s = grid(box, 2, f); // 4 runs
  EXPECT_THROW(ResponseSurface(s, box), dem::InvalidParameter);
  s = grid(box, 3, f);
  s[4].p = {1.5, 0.1}; // outside the box
  try
    {
      ResponseSurface rs(s, box);
      FAIL() << "a run outside the box was accepted";
    }
  catch (const dem::InvalidParameter &e)
    {
      EXPECT_NE(std::string(e.what()).find("FRIC of a run"), std::string::npos) << e.what();
    }
  s = grid(box, 3, f);
  s[2].value = std::nan("");
  EXPECT_THROW(ResponseSurface(s, box), dem::InvalidParameter);
  // every run on one line: no surface over two parameters
  std::vector<Sample> line;
  for (int k = 0; k < 8; ++k)
    line.push_back({{0.1 + 0.1 * k, 0.1}, double(k)});
  EXPECT_THROW(ResponseSurface(line, box), dem::InvalidParameter);
}

// Iso-lines lie on their level: a plane's is a straight segment across the box (its length
// known), a paraboloid's a circle (length 2πρ to the grid's second-order error).
TEST(IsoLine, LiesOnItsLevel)
{
  ParameterBox box;
  box.lower = {-1.0, -1.0};
  box.upper = {1.0, 1.0};
  const std::vector<Sample> plane = grid(box, 4, [](const Point &p) { return p[0] + p[1]; });
  const ResponseSurface rp(plane, box, 1);
  double length = 0.0;
  for (const calibration::Segment &s : calibration::iso_line(rp, 0.0, 64))
    {
      EXPECT_NEAR(s.a[0] + s.a[1], 0.0, 1e-12);
      EXPECT_NEAR(s.b[0] + s.b[1], 0.0, 1e-12);
      length += std::hypot(s.b[0] - s.a[0], s.b[1] - s.a[1]);
    }
  EXPECT_NEAR(length, 2.0 * std::sqrt(2.0), 1e-9);

  const std::vector<Sample> bowl =
    grid(box, 5, [](const Point &p) { return p[0] * p[0] + p[1] * p[1]; });
  const ResponseSurface rb(bowl, box, 2);
  for (const unsigned int n : {50u, 100u})
    {
      double l = 0.0, worst = 0.0;
      for (const calibration::Segment &s : calibration::iso_line(rb, 0.25, n))
        {
          worst = std::max(worst, std::abs(std::hypot(s.a[0], s.a[1]) - 0.5));
          l += std::hypot(s.b[0] - s.a[0], s.b[1] - s.a[1]);
        }
      const double h = 2.0 / n;
      EXPECT_LT(worst, h * h);                          // on the circle to O(h²)
      EXPECT_NEAR(l, std::numbers::pi, 2.0 * h * h); // its length too
    }
  EXPECT_TRUE(calibration::iso_line(rb, 5.0, 20).empty()); // never reached in the box
}

namespace
{
  // Two virtual experiments with closed-form responses over (FRIC, FRICR): a drum angle that
  // saturates in FRIC and grows with FRICR, a pile angle more sensitive to FRICR.
  double drum(const Point &p) { return 20.0 + 30.0 * std::tanh(2.0 * p[0]) + 40.0 * p[1]; }
  double pile(const Point &p) { return 15.0 + 10.0 * p[0] + 80.0 * p[1] - 50.0 * p[1] * p[1]; }
} // namespace

// Twin experiment: targets generated at a known pair, surfaces fitted to a coarse 6 × 6 design,
// the pair recovered to the surfaces' accuracy, inside the joint valley; each experiment's own
// valley is a long band (the ambiguity the paper warns about), the joint one a small patch.
TEST(Identification, TwinExperimentRecoversThePair)
{
  const ParameterBox box = friction_box();
  const Point truth = {0.4, 0.1};
  const std::vector<ResponseSurface> surfaces = {ResponseSurface(grid(box, 6, drum), box, 3, "drum angle"),
                                                 ResponseSurface(grid(box, 6, pile), box, 3, "pile angle")};
  const std::vector<calibration::Target> targets = {{"drum angle", drum(truth), 0.5},
                                                    {"pile angle", pile(truth), 0.5}};
  const calibration::Identification id = calibration::identify(surfaces, targets);
  EXPECT_TRUE(id.targets_met);
  EXPECT_FALSE(id.ill_conditioned);
  EXPECT_GT(id.crossing_angle_deg, 15.0);
  EXPECT_NEAR(id.pair[0], truth[0], 0.01);
  EXPECT_NEAR(id.pair[1], truth[1], 0.002);
  EXPECT_TRUE(id.warnings.empty()) << id.warnings.front();
  ASSERT_FALSE(id.valley.empty());
  EXPECT_LE(id.valley_range[0][0], truth[0]);
  EXPECT_GE(id.valley_range[0][1], truth[0]);
  EXPECT_LE(id.valley_range[1][0], truth[1]);
  EXPECT_GE(id.valley_range[1][1], truth[1]);
  // one experiment alone: a band across the box, many times the joint patch
  ASSERT_EQ(id.single_valleys.size(), 2u);
  for (const auto &v : id.single_valleys)
    EXPECT_GT(v.size(), 5 * id.valley.size());
  double fric_lo = 1.0, fric_hi = 0.0;
  for (const Point &p : id.single_valleys[0])
    {
      fric_lo = std::min(fric_lo, p[0]);
      fric_hi = std::max(fric_hi, p[0]);
    }
  EXPECT_GT(fric_hi - fric_lo, 0.25); // FRIC from ~0.23 to ~0.57 fits the drum alone
}

// Nearly parallel iso-lines (a second experiment that responds like the first) and a single
// experiment are flagged; an unreachable target says so.
TEST(Identification, WarnsWhenThePairIsIllDetermined)
{
  const ParameterBox box = friction_box();
  auto twin = [](const Point &p) { return 0.5 * drum(p) + 0.3 * p[0] + 2.0; };
  const std::vector<ResponseSurface> s = {ResponseSurface(grid(box, 6, drum), box, 3, "drum angle"),
                                          ResponseSurface(grid(box, 6, twin), box, 3, "drum at 2 rpm")};
  const Point truth = {0.4, 0.1};
  const std::vector<calibration::Target> t = {{"drum angle", drum(truth), 0.5},
                                              {"drum at 2 rpm", twin(truth), 0.25}};
  const calibration::Identification id = calibration::identify(s, t);
  EXPECT_TRUE(id.ill_conditioned);
  EXPECT_LT(id.crossing_angle_deg, 15.0);
  ASSERT_FALSE(id.warnings.empty());
  EXPECT_NE(id.warnings[0].find("ill-determined"), std::string::npos) << id.warnings[0];

  const calibration::Identification one =
    calibration::identify(std::span(s).first(1), std::span(t).first(1));
  EXPECT_TRUE(one.ill_conditioned);
  EXPECT_NE(one.warnings.at(0).find("determines no pair"), std::string::npos);

  const std::vector<calibration::Target> far = {{"drum angle", 500.0, 0.5},
                                                {"drum at 2 rpm", twin(truth), 0.25}};
  const calibration::Identification none = calibration::identify(s, far);
  EXPECT_FALSE(none.targets_met);
  EXPECT_TRUE(none.valley.empty());
  EXPECT_NE(none.warnings.back().find("no pair in the box"), std::string::npos);

  const std::vector<calibration::Target> bad = {{"drum angle", 30.0, 0.0}, {"x", 1.0, 1.0}};
  EXPECT_THROW(calibration::identify(s, bad), dem::InvalidParameter);
}

// The coarse-graining comparison's shift of a pair from a reference identification, on exact
// planes (their leave-one-out error is round-off, so the judged tolerance is the given one):
// f0 = 10 p0 = 5 ± 1.05 and f1 = 10 p1 = 3 ± 1.05 make the valley p0 in [0.395, 0.605], p1 in
// [0.195, 0.405], i.e. the 101-point grid's 0.40 .. 0.60 and 0.20 .. 0.40 (extent 0.2 each),
// around the pair (0.5, 0.3).
TEST(Identification, PairShiftAgainstAHandMadeValley)
{
  ParameterBox box;
  box.names = {"FRIC", "FRICR"};
  auto f0 = [](const Point &p) { return 10.0 * p[0]; };
  auto f1 = [](const Point &p) { return 10.0 * p[1]; };
  const std::vector<ResponseSurface> s = {ResponseSurface(grid(box, 4, f0), box, 1, "a"),
                                          ResponseSurface(grid(box, 4, f1), box, 1, "b")};
  const std::vector<calibration::Target> t = {{"a", 5.0, 1.05}, {"b", 3.0, 1.05}};
  const calibration::Identification ref = calibration::identify(s, t);
  ASSERT_NEAR(ref.pair[0], 0.5, 1e-9);
  ASSERT_NEAR(ref.pair[1], 0.3, 1e-9);
  ASSERT_NEAR(ref.valley_range[0][0], 0.4, 1e-12);
  ASSERT_NEAR(ref.valley_range[0][1], 0.6, 1e-12);
  ASSERT_NEAR(ref.valley_range[1][0], 0.2, 1e-12);
  ASSERT_NEAR(ref.valley_range[1][1], 0.4, 1e-12);

  // the reference pair itself: no shift, inside
  const calibration::PairShift same = calibration::pair_shift(s, t, ref, ref.pair);
  EXPECT_NEAR(same.shift[0], 0.0, 1e-12);
  EXPECT_NEAR(same.relative[1], 0.0, 1e-9);
  EXPECT_TRUE(same.inside_valley);
  // (0.55, 0.25): shift (0.05, -0.05) = (0.25, -0.25) of the extents; f = (5.5, 2.5) inside
  const calibration::PairShift a = calibration::pair_shift(s, t, ref, {0.55, 0.25});
  EXPECT_NEAR(a.shift[0], 0.05, 1e-9);
  EXPECT_NEAR(a.shift[1], -0.05, 1e-9);
  EXPECT_NEAR(a.relative[0], 0.25, 1e-8);
  EXPECT_NEAR(a.relative[1], -0.25, 1e-8);
  EXPECT_TRUE(a.inside_valley);
  // (0.62, 0.3): 0.6 of the extent, but f0 = 6.2 misses 5 by 1.2 > 1.05: outside
  const calibration::PairShift b = calibration::pair_shift(s, t, ref, {0.62, 0.3});
  EXPECT_NEAR(b.relative[0], 0.6, 1e-8);
  EXPECT_FALSE(b.inside_valley);

  // a valley rotated by 45 deg: f0 = 10 (p0 + p1) = 8 ± 1.05, f1 = 10 (p0 - p1) = 2 ± 1.05, a
  // square with its corners at p0 = 0.5 ± 0.105, p1 = 0.3 ± 0.105. (0.59, 0.39) lies inside its
  // extent (0.40 .. 0.60, 0.20 .. 0.40) but f0 = 9.8 misses 8 by 1.8: outside the valley.
  auto g0 = [](const Point &p) { return 10.0 * (p[0] + p[1]); };
  auto g1 = [](const Point &p) { return 10.0 * (p[0] - p[1]); };
  const std::vector<ResponseSurface> r = {ResponseSurface(grid(box, 4, g0), box, 1, "a"),
                                          ResponseSurface(grid(box, 4, g1), box, 1, "b")};
  const std::vector<calibration::Target> rt = {{"a", 8.0, 1.05}, {"b", 2.0, 1.05}};
  const calibration::Identification rotated = calibration::identify(r, rt);
  ASSERT_NEAR(rotated.valley_range[0][1], 0.6, 1e-12);
  ASSERT_NEAR(rotated.valley_range[1][1], 0.4, 1e-12);
  const calibration::PairShift corner = calibration::pair_shift(r, rt, rotated, {0.59, 0.39});
  EXPECT_NEAR(corner.shift[0], 0.09, 1e-9);
  EXPECT_NEAR(corner.relative[1], 0.45, 1e-8);
  EXPECT_FALSE(corner.inside_valley);
  EXPECT_TRUE(calibration::pair_shift(r, rt, rotated, {0.55, 0.35}).inside_valley); // f = (9, 2)

  // no reference valley (a target out of reach): no relative shift, never inside
  const std::vector<calibration::Target> far = {{"a", 50.0, 1.05}, {"b", 3.0, 1.05}};
  const calibration::Identification none = calibration::identify(s, far);
  ASSERT_TRUE(none.valley.empty());
  const calibration::PairShift n = calibration::pair_shift(s, far, none, {0.5, 0.3});
  EXPECT_TRUE(std::isnan(n.relative[0]) && std::isnan(n.relative[1]));
  EXPECT_FALSE(n.inside_valley);
  EXPECT_THROW(calibration::pair_shift(std::span(s).first(1), t, ref, {0.5, 0.3}),
               dem::InvalidParameter);
  EXPECT_THROW(calibration::pair_shift(s, t, ref, {std::nan(""), 0.3}), dem::InvalidParameter);
}
