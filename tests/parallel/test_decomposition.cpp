/// @file
/// The RCB decomposition (Zoltan): the same cuts for the same particles, one owner per point, the
/// boxes tile space, weights move the cuts by the closed-form share, re-balancing a skewed bed.

#include "particles.h"

#include <parallel/decomposition.h>
#include <parallel/migration.h>
#include <parallel/reductions.h>

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>

using namespace parallel_test;
using dem::Vec3;
using parallel::Box;

namespace
{
  /// The 6 bounds of every rank's box as bits.
  std::vector<std::uint64_t> box_bits(const parallel::RcbDecomposition &d)
  {
    std::vector<std::uint64_t> b;
    for (const Box &box : d.boxes())
      for (int k = 0; k < 3; ++k)
        {
          b.push_back(bits(box.lo[k]));
          b.push_back(bits(box.hi[k]));
        }
    return b;
  }

  /// Volume of the box clipped to [lo, hi].
  double clipped_volume(const Box &b, const Vec3 &lo, const Vec3 &hi)
  {
    double v = 1.0;
    for (int k = 0; k < 3; ++k)
      v *= std::max(0.0, std::min(b.hi[k], hi[k]) - std::max(b.lo[k], lo[k]));
    return v;
  }

  /// The ownership rule written out: lo < x ≤ hi along every axis (unbounded sides hold anything).
  bool owns(const Box &b, const Vec3 &x)
  {
    for (int k = 0; k < 3; ++k)
      if (!(b.lo[k] < x[k] && x[k] <= b.hi[k]))
        return false;
    return true;
  }
} // namespace

TEST(Decomposition, SameParticlesGiveTheSameCuts)
{
  const dem::ParticleStore all = global_particles(3000, 11);
  dem::ParticleStore mine = round_robin(all);
  parallel::RcbDecomposition a(MPI_COMM_WORLD), b(MPI_COMM_WORLD);
  a.compute(mine.position, mine.id);
  const auto first = box_bits(a);
  a.compute(mine.position, mine.id); // the same Zoltan structure again: no memory of the cuts
  EXPECT_EQ(box_bits(a), first);
  b.compute(mine.position, mine.id); // a second structure
  EXPECT_EQ(box_bits(b), first);

  // every rank has the same boxes
  std::vector<std::uint64_t> root = first;
  MPI_Bcast(root.data(), static_cast<int>(root.size()), MPI_UINT64_T, 0, MPI_COMM_WORLD);
  EXPECT_EQ(root, first);

  // the same particles held by other ranks (after migration): unit weights, the same cuts
  // with weights too, on repeated calls
  std::vector<double> w;
  for (const Vec3 &x : mine.position)
    w.push_back(1.0 + 3.0 * x[0] * x[0]);
  b.compute(mine.position, mine.id, w);
  const auto weighted = box_bits(b);
  EXPECT_EQ(size() == 1, weighted == first) << "weights must move the cuts on several ranks";
  a.compute(mine.position, mine.id, w);
  EXPECT_EQ(box_bits(a), weighted);
  b.compute(mine.position, mine.id, w);
  EXPECT_EQ(box_bits(b), weighted);

  parallel::migrate(mine, a);
  parallel::RcbDecomposition c(MPI_COMM_WORLD);
  c.compute(mine.position, mine.id);
  EXPECT_EQ(box_bits(c), first);

  if (size() == 1)
    for (int k = 0; k < 3; ++k)
      {
        EXPECT_EQ(a.box(0).lo[k], -std::numeric_limits<double>::infinity());
        EXPECT_EQ(a.box(0).hi[k], std::numeric_limits<double>::infinity());
      }
  else
    {
      // the cuts are interior: every rank has at least one bounded side inside the unit cube
      int bounded = 0;
      for (int k = 0; k < 3; ++k)
        bounded += std::isfinite(a.box(rank()).lo[k]) + std::isfinite(a.box(rank()).hi[k]);
      EXPECT_GE(bounded, 1);
    }
}

TEST(Decomposition, EveryPointHasExactlyOneOwnerAndTheBoxesTileSpace)
{
  const dem::ParticleStore all = global_particles(2000, 12);
  const dem::ParticleStore mine = round_robin(all);
  parallel::RcbDecomposition d(MPI_COMM_WORLD);
  d.compute(mine.position, mine.id);
  const int P = size();

  // random points in and around the particles' cube, and points exactly on every cut
  std::mt19937_64 g(99);
  std::vector<Vec3> points;
  for (int k = 0; k < 3000; ++k)
    points.push_back(uniform_vec(g, -0.5, 1.5));
  for (const Box &b : d.boxes())
    for (int k = 0; k < 3; ++k)
      for (const double cut : {b.lo[k], b.hi[k]})
        if (std::isfinite(cut))
          {
            Vec3 x;
            for (int j = 0; j < 3; ++j)
              x[j] = 0.5 * (std::max(b.lo[j], 0.0) + std::min(b.hi[j], 1.0));
            x[k] = cut;
            points.push_back(x);
          }
  int bad_owner = 0, bad_near = 0;
  for (const Vec3 &x : points)
    {
      const int o = d.owner(x);
      int holders = 0;
      for (int p = 0; p < P; ++p)
        holders += owns(d.box(p), x);
      if (o < 0 || o >= P || holders != 1 || !owns(d.box(o), x))
        ++bad_owner;
      // ranks_near(x, 0): exactly the ranks whose closed box holds x, the owner among them
      const std::vector<int> near = d.ranks_near(x, 0.0);
      std::vector<int> expected;
      for (int p = 0; p < P; ++p)
        if (d.box(p).contains_closed(x))
          expected.push_back(p);
      if (near != expected || std::find(near.begin(), near.end(), o) == near.end())
        ++bad_near;
    }
  EXPECT_EQ(bad_owner, 0) << "of " << points.size() << " points";
  EXPECT_EQ(bad_near, 0);

  // the boxes clipped to a cube around the particles fill it without overlap
  const Vec3 lo(-0.5, -0.5, -0.5), hi(1.5, 1.5, 1.5);
  double volume = 0.0, overlap = 0.0;
  for (int p = 0; p < P; ++p)
    {
      volume += clipped_volume(d.box(p), lo, hi);
      for (int q = p + 1; q < P; ++q)
        {
          Box both;
          both.lo = d.box(p).lo.cwiseMax(d.box(q).lo);
          both.hi = d.box(p).hi.cwiseMin(d.box(q).hi);
          overlap += clipped_volume(both, lo, hi);
        }
    }
  EXPECT_NEAR(volume, 8.0, 1e-12);
  EXPECT_EQ(overlap, 0.0);

  // ranks_near(box, h): the ranks whose box comes within h of this rank's box along every axis
  const double h = 0.03;
  const Box &own = d.box(rank());
  std::vector<int> expected;
  for (int p = 0; p < P; ++p)
    {
      bool near = true;
      for (int k = 0; k < 3; ++k)
        near = near && d.box(p).lo[k] <= own.hi[k] + h && d.box(p).hi[k] >= own.lo[k] - h;
      if (near)
        expected.push_back(p);
    }
  EXPECT_EQ(d.ranks_near(own, h), expected);
}

TEST(Decomposition, WeightsMoveTheCutsByTheirShare)
{
  // a bar 4 × 1 × 1 m, particles uniform; the half x < 2 costs 3 per particle, the rest 1
  const Vec3 extent(4.0, 1.0, 1.0);
  const dem::ParticleStore all = global_particles(4000, 13, extent);
  dem::ParticleStore mine = round_robin(all);
  const auto work = [](const dem::ParticleStore &p) {
    std::vector<double> w;
    for (const Vec3 &x : p.position)
      w.push_back(x[0] < 2.0 ? 3.0 : 1.0);
    return w;
  };
  parallel::RcbDecomposition plain(MPI_COMM_WORLD), weighted(MPI_COMM_WORLD);
  plain.compute(mine.position, mine.id);
  weighted.compute(mine.position, mine.id, work(mine));
  const int P = size();
  if (P == 1)
    {
      EXPECT_EQ(box_bits(plain), box_bits(weighted));
      return;
    }
  if (P == 2)
    {
      // one cut across the long side. Unit weights: at x = 2. Weights 3 | 1: the left work
      // 3c/4·N equals half the total 2N at c = 4/3. Both within IMBALANCE_TOL 1.05 (weight share
      // 0.475-0.525, i.e. ±0.1 m and ±0.067 m) and the sampling noise of 4000 particles (±0.03 m).
      ASSERT_TRUE(std::isfinite(plain.box(0).hi[0]));
      EXPECT_NEAR(plain.box(0).hi[0], 2.0, 0.15);
      EXPECT_NEAR(weighted.box(0).hi[0], 4.0 / 3.0, 0.12);
    }
  // the heavier half gets the smaller boxes: mean clipped volume of the ranks whose box centre
  // lies in x < 2 against those in x > 2
  double heavy = 0.0, light = 0.0;
  int n_heavy = 0, n_light = 0;
  for (int p = 0; p < P; ++p)
    {
      const Box &b = weighted.box(p);
      const double centre = 0.5 * (std::max(b.lo[0], 0.0) + std::min(b.hi[0], 4.0));
      const double v = clipped_volume(b, Vec3::Zero(), extent);
      (centre < 2.0 ? heavy : light) += v;
      ++(centre < 2.0 ? n_heavy : n_light);
    }
  ASSERT_GT(n_heavy, 0);
  ASSERT_GT(n_light, 0);
  EXPECT_LT(heavy / n_heavy, light / n_light);
  EXPECT_GE(n_heavy, n_light);

  // measured: the plain cuts leave the weighted work unbalanced, the weighted cuts balance it
  dem::ParticleStore a = mine, b = mine;
  parallel::migrate(a, plain);
  parallel::migrate(b, weighted);
  const double before = parallel::imbalance(MPI_COMM_WORLD, work(a));
  const double after = parallel::imbalance(MPI_COMM_WORLD, work(b));
  EXPECT_GT(before, 1.3);
  EXPECT_LT(after, 1.12);
}

TEST(Decomposition, RebalancingASkewedBedBringsTheImbalanceBelowTheThreshold)
{
  // 70 % of the particles packed in a corner, their work = 1 + neighbours within 0.05 m
  const std::size_t n = 3000;
  dem::ParticleStore all = global_particles(n, 14);
  for (dem::Index i = 0; i < n; ++i)
    if (i % 10 < 7)
      all.position[i] *= 0.3;
  std::vector<double> work_of_id(n, 1.0);
  for (dem::Index i = 0; i < n; ++i)
    for (dem::Index j = 0; j < n; ++j)
      if (i != j && (all.position[i] - all.position[j]).norm() < 0.05)
        work_of_id[i] += 1.0;
  dem::ParticleStore mine = round_robin(all);
  std::vector<double> work;
  for (const dem::ParticleId id : mine.id)
    work.push_back(work_of_id[id]);
  parallel::VectorField<double> work_field(work);
  parallel::FieldRegistry fields;
  fields.add(work_field);

  // cuts by particle count first: the corner's ranks have far more work
  parallel::RcbDecomposition d(MPI_COMM_WORLD);
  d.compute(mine.position, mine.id);
  parallel::migrate(mine, d, fields);
  const double threshold = 1.15;
  const parallel::RebalanceResult r =
      parallel::rebalance_if_needed(mine, work, threshold, d, fields);
  const double after = parallel::imbalance(MPI_COMM_WORLD, work);
  // the work travelled with its particle
  int mismatched = 0;
  for (dem::Index i = 0; i < mine.n_particles(); ++i)
    mismatched += work[i] != work_of_id[mine.id[i]];
  EXPECT_EQ(mismatched, 0);
  EXPECT_EQ(parallel::global_count(MPI_COMM_WORLD, mine.n_particles()), n);
  if (size() == 1)
    {
      EXPECT_EQ(r.imbalance_before, 1.0);
      EXPECT_FALSE(r.rebalanced);
      return;
    }
  EXPECT_GT(r.imbalance_before, 1.2) << "the count-balanced cuts should leave the work skewed";
  EXPECT_TRUE(r.rebalanced);
  EXPECT_LE(after, threshold);
  EXPECT_LT(after, r.imbalance_before);
  // below the threshold: nothing moves
  const parallel::RebalanceResult again =
      parallel::rebalance_if_needed(mine, work, threshold, d, fields);
  EXPECT_FALSE(again.rebalanced);
  EXPECT_EQ(again.imbalance_before, after);
  if (rank() == 0)
    std::printf("skewed bed on %d ranks: imbalance %.3f with count cuts, %.3f after rebalancing\n",
                size(), r.imbalance_before, after);
}
