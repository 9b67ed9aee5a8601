// Insertion: the random source is deterministic and correct in distribution; fills do not
// overlap and stay in their region; size distributions give the moments and mass fractions they
// claim; a pour emits at its rate along free-flight trajectories; coarse graining scales radii
// and reports S_n.

#include <app/insertion.h>
#include <app/scene_builder.h>

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

namespace
{
  double distance(const app::Vector3 &a, const app::Vector3 &b)
  {
    return std::sqrt((a.x - b.x) * (a.x - b.x) + (a.y - b.y) * (a.y - b.y) +
                     (a.z - b.z) * (a.z - b.z));
  }

  app::InsertionContext context()
  {
    return {"test.prm", "Insertion 1", ".", {}};
  }

  void expect_no_overlap(const std::vector<app::ParticleRecord> &p)
  {
    for (std::size_t i = 0; i < p.size(); ++i)
      for (std::size_t j = i + 1; j < p.size(); ++j)
        ASSERT_GE(distance(p[i].position, p[j].position), p[i].radius + p[j].radius - 1e-15)
            << i << " " << j;
  }
} // namespace

TEST(Random, SameSeedSameStreamAndStandardMoments)
{
  app::Random a(99), b(99), c(100);
  EXPECT_EQ(a.uniform(), b.uniform());
  EXPECT_NE(a.uniform(), c.uniform());
  app::Random r(5);
  constexpr int n = 200000;
  double sum = 0, sum2 = 0, usum = 0;
  for (int k = 0; k < n; ++k)
    {
      const double x = r.normal();
      sum += x;
      sum2 += x * x;
      const double u = r.uniform();
      ASSERT_GE(u, 0.0);
      ASSERT_LT(u, 1.0);
      usum += u;
    }
  // 5 standard errors: mean 1/√n, variance √(2/n), uniform mean 1/√(12 n)
  EXPECT_NEAR(sum / n, 0.0, 5.0 / std::sqrt(n));
  EXPECT_NEAR(sum2 / n, 1.0, 5.0 * std::sqrt(2.0 / n));
  EXPECT_NEAR(usum / n, 0.5, 5.0 / std::sqrt(12.0 * n));
}

TEST(Random, StateRestoresTheStream)
{
  app::Random r(3);
  r.normal(); // leaves a cached second value
  const auto saved = r.state();
  const double x = r.normal(), y = r.uniform();
  app::Random q(0);
  q.set_state(saved);
  EXPECT_EQ(q.normal(), x);
  EXPECT_EQ(q.uniform(), y);
}

TEST(Insertion, FillBoxReachesCountInsideWithoutOverlapAndIsDeterministic)
{
  app::InsertionSpec in;
  in.kind = app::InsertionSpec::Kind::fill_box;
  in.size.kind = app::SizeDistribution::Kind::uniform;
  in.size.min_radius = 0.004;
  in.size.max_radius = 0.006;
  in.box_min = {0, 0, 0};
  in.box_max = {0.1, 0.1, 0.1};
  in.count = 300;
  dem::WallSet walls;
  auto fill = [&](const std::uint64_t seed) {
    app::Random r(seed);
    app::OverlapGrid grid(0.012);
    return app::insert_initial(in, 1.0, walls, r, grid, context());
  };
  const auto p = fill(1);
  ASSERT_EQ(p.size(), 300u);
  expect_no_overlap(p);
  for (const auto &q : p)
    {
      EXPECT_GE(q.radius, 0.004);
      EXPECT_LE(q.radius, 0.006);
      for (const double x : {q.position.x, q.position.y, q.position.z})
        {
          EXPECT_GE(x - q.radius, 0.0);
          EXPECT_LE(x + q.radius, 0.1);
        }
    }
  EXPECT_TRUE(fill(1) == p);
  EXPECT_FALSE(fill(2) == p);
}

TEST(Insertion, FillCylinderToSolidFraction)
{
  app::InsertionSpec in;
  in.kind = app::InsertionSpec::Kind::fill_cylinder;
  in.size.radius = 0.005;
  in.cylinder_base = {0, 0, 0.1};
  in.cylinder_axis = {0, 0, 1};
  in.cylinder_radius = 0.05;
  in.cylinder_height = 0.1;
  in.target = app::InsertionSpec::Target::solid_fraction;
  in.solid_fraction = 0.2;
  app::Random r(4);
  app::OverlapGrid grid(0.01);
  const auto p = app::insert_initial(in, 1.0, dem::WallSet{}, r, grid, context());
  const double region = std::numbers::pi * 0.05 * 0.05 * 0.1;
  const double one = 4.0 / 3.0 * std::numbers::pi * std::pow(0.005, 3);
  const double fraction = double(p.size()) * one / region;
  // stops with the first particle that reaches the target
  EXPECT_GE(fraction, 0.2);
  EXPECT_LT(fraction, 0.2 + one / region);
  expect_no_overlap(p);
  for (const auto &q : p)
    {
      EXPECT_LE(std::hypot(q.position.x, q.position.y) + q.radius, 0.05 + 1e-15);
      EXPECT_GE(q.position.z - q.radius, 0.1 - 1e-15);
      EXPECT_LE(q.position.z + q.radius, 0.2 + 1e-15);
    }
}

TEST(Insertion, LatticePositions)
{
  app::InsertionSpec in;
  in.kind = app::InsertionSpec::Kind::lattice;
  in.size.radius = 0.01;
  in.lattice_origin = {1, 2, 3};
  in.lattice_spacing = {0.02, 0.03, 0.04};
  in.n_x = 2, in.n_y = 3, in.n_z = 4;
  app::Random r(1);
  app::OverlapGrid grid(0.02);
  const auto p = app::insert_initial(in, 1.0, dem::WallSet{}, r, grid, context());
  ASSERT_EQ(p.size(), 24u);
  EXPECT_EQ(p.back().position.x, 1 + 0.02);
  EXPECT_EQ(p.back().position.y, 2 + 2 * 0.03);
  EXPECT_EQ(p.back().position.z, 3 + 3 * 0.04);
}

TEST(SizeDistribution, SieveGivesItsMassFractions)
{
  app::SizeDistribution d;
  d.kind = app::SizeDistribution::Kind::sieve;
  d.sieve = {{0.001, 0.002, 0.2}, {0.002, 0.004, 0.5}, {0.004, 0.005, 0.3}};
  app::Random r(11);
  double mass[3] = {0, 0, 0}, total = 0;
  for (int k = 0; k < 200000; ++k)
    {
      const double x = app::sample_radius(d, r);
      const int c = x < 0.002 ? 0 : x < 0.004 ? 1 : 2;
      mass[c] += x * x * x;
      total += x * x * x;
    }
  // statistical error of the largest-mass class is about 0.002 for this sample
  EXPECT_NEAR(mass[0] / total, 0.2, 0.01);
  EXPECT_NEAR(mass[1] / total, 0.5, 0.01);
  EXPECT_NEAR(mass[2] / total, 0.3, 0.01);
}

TEST(SizeDistribution, TruncatedNormalAndLogNormal)
{
  app::SizeDistribution n;
  n.kind = app::SizeDistribution::Kind::normal;
  n.mean_radius = 0.005;
  n.std_dev = 0.001;
  n.min_radius = 0.004; // symmetric truncation keeps the mean
  n.max_radius = 0.006;
  app::SizeDistribution l;
  l.kind = app::SizeDistribution::Kind::log_normal;
  l.median_radius = 0.005;
  l.log_std_dev = 0.3;
  l.min_radius = 0.005 / 1.5; // symmetric in ln r: keeps the median
  l.max_radius = 0.005 * 1.5;
  app::Random r(8);
  constexpr int count = 100000;
  double mean = 0;
  std::vector<double> logs;
  for (int k = 0; k < count; ++k)
    {
      const double a = app::sample_radius(n, r), b = app::sample_radius(l, r);
      ASSERT_GE(a, 0.004);
      ASSERT_LE(a, 0.006);
      ASSERT_GE(b, l.min_radius);
      ASSERT_LE(b, l.max_radius);
      mean += a / count;
      logs.push_back(b);
    }
  EXPECT_NEAR(mean, 0.005, 5 * 0.001 / std::sqrt(count));
  std::nth_element(logs.begin(), logs.begin() + count / 2, logs.end());
  EXPECT_NEAR(logs[count / 2], 0.005, 0.005 * 0.01);
}

TEST(Pour, EmitsItsRateAlongFreeFlight)
{
  app::InsertionSpec in;
  in.kind = app::InsertionSpec::Kind::pour;
  in.size.radius = 0.002;
  in.inlet_centre = {0, 0, 1};
  in.inlet_half_u = in.inlet_half_v = 0.1;
  in.velocity = {0, 0, -1};
  in.rate = 2000; // particles/s
  in.stop_time = 0.2;
  const app::Vector3 g{0, 0, -9.81};
  app::Pour pour(in, 1.0, 2500, dem::WallSet{}, g, context());
  app::Random r(1);
  std::vector<app::Vector3> x;
  std::vector<double> radius;
  std::size_t total = 0;
  double last = 0;
  while (std::isfinite(pour.next_time()))
    {
      last = pour.next_time();
      const auto batch = pour.batch(x, radius, r);
      for (const auto &p : batch)
        {
          // v = v0 + g τ and z = z0 + v0 τ + g τ²/2 for one emission time τ
          const double tau = (p.velocity.z - in.velocity.z) / g.z;
          EXPECT_GE(tau, 0.0);
          EXPECT_LE(tau, pour.interval() * (1 + 1e-12));
          EXPECT_NEAR(p.position.z, 1.0 + in.velocity.z * tau + 0.5 * g.z * tau * tau, 1e-12);
          EXPECT_LE(std::abs(p.position.x), 0.1 - 0.002 + 1e-15);
        }
      total += batch.size();
    }
  // 2000/s over 0.2 s; the inlet has room for all; the sum of the windows is 0.2 s up to
  // round-off, so the last particle may be owed by a hair
  EXPECT_NEAR(double(total), 400.0, 1.0);
  EXPECT_EQ(pour.n_inserted(), total);
  EXPECT_GE(last, 0.2 - 1e-12);
}

TEST(CoarseGraining, ScalesRadiiAndWarnsBelowTen)
{
  app::Scene s;
  s.materials.push_back({"m", 1e8, 0.25, 2500, app::MassConvention::density});
  app::InsertionSpec in;
  in.kind = app::InsertionSpec::Kind::list;
  in.material = "m";
  in.particles = {{{0, 0, 1}, 0.01, {}}};
  s.insertions.push_back(in);
  s.coarse_graining = {3.0, "outlet diameter", 0.25};
  const app::BuiltScene b = app::build_scene(s, "scene.prm");
  EXPECT_DOUBLE_EQ(b.system.particles.radius[0], 0.03);
  EXPECT_DOUBLE_EQ(b.scale_number, 0.25 / 0.03);
  ASSERT_EQ(b.warnings.size(), 1u);
  EXPECT_NE(b.warnings[0].find("S_n = D/r = 8.333"), std::string::npos) << b.warnings[0];
  s.coarse_graining.length = 0.5; // S_n = 16.7: no warning
  EXPECT_TRUE(app::build_scene(s, "scene.prm").warnings.empty());
}

// The overlap grid of a scene whose radii are not known in advance (a CSV list) starts without a
// cell size and takes 2 r from the first sphere; a larger sphere later re-bins everything with
// twice its radius. Checked against the brute-force answer (the lowest overlapping index) for
// 2000 random queries over a packing of 1 mm spheres with one 20 mm sphere added half way —
// before, such a grid had 1 m cells and every query scanned the whole packing.
TEST(OverlapGrid, AdaptsItsCellToTheSpheresAdded)
{
  app::OverlapGrid grid(0.0);
  std::vector<app::Vector3> c;
  std::vector<double> r;
  app::Random random(17);
  auto brute = [&](const app::Vector3 &x, const double rad) {
    for (std::size_t k = 0; k < c.size(); ++k)
      {
        const double d = std::sqrt((c[k].x - x.x) * (c[k].x - x.x) +
                                   (c[k].y - x.y) * (c[k].y - x.y) +
                                   (c[k].z - x.z) * (c[k].z - x.z));
        if (r[k] + rad - d > 0.0)
          return long(k);
      }
    return -1L;
  };
  EXPECT_EQ(grid.overlapping({0, 0, 0}, 1.0), -1); // empty
  for (int k = 0; k < 4000; ++k)
    {
      const app::Vector3 x{0.1 * random.uniform(), 0.1 * random.uniform(),
                           0.1 * random.uniform()};
      const double rad = k == 2000 ? 0.02 : 0.001;
      c.push_back(x);
      r.push_back(rad);
      grid.add(x, rad);
    }
  int hits = 0;
  for (int q = 0; q < 2000; ++q)
    {
      const app::Vector3 x{0.12 * random.uniform() - 0.01, 0.12 * random.uniform() - 0.01,
                           0.12 * random.uniform() - 0.01};
      const double rad = 0.0005 + 0.003 * random.uniform();
      const long expected = brute(x, rad);
      EXPECT_EQ(grid.overlapping(x, rad), expected);
      hits += expected >= 0;
    }
  EXPECT_GT(hits, 100); // the queries do find overlaps
  EXPECT_LT(hits, 1900); // and misses
}
