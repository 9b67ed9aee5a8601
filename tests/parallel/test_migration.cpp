/// @file
/// Migration: particles that cross every face and every corner of their rank's box arrive on the
/// owner of their new position with every field bit for bit, none lost or doubled, ids ascending;
/// extra per-particle data of any length travels with them; one rank is the identity.

#include "particles.h"

#include <parallel/decomposition.h>
#include <parallel/migration.h>
#include <parallel/reductions.h>

#include <dem/core/error.h>

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>

using namespace parallel_test;
using dem::Vec3;
using parallel::Box;

namespace
{
  /// A contact-history-like field: for particle id i, the list i·7, i·7 + 1, … of i mod 4 entries
  /// (0 to 3 partners), so that records of different lengths travel.
  class PartnerLists : public parallel::MigratedField
  {
  public:
    static std::vector<dem::ParticleId> expected(const dem::ParticleId id)
    {
      std::vector<dem::ParticleId> l;
      for (dem::ParticleId k = 0; k < id % 4; ++k)
        l.push_back(id * 7 + k);
      return l;
    }

    void pack(const dem::Index slot, std::vector<std::byte> &out) const override
    {
      const auto &l = lists[slot];
      const std::size_t at = out.size();
      out.resize(at + l.size() * sizeof(dem::ParticleId));
      if (!l.empty())
        std::memcpy(out.data() + at, l.data(), l.size() * sizeof(dem::ParticleId));
    }
    void select(const std::vector<dem::Index> &keep) override
    {
      std::vector<std::vector<dem::ParticleId>> kept;
      for (const dem::Index i : keep)
        kept.push_back(lists[i]);
      lists.swap(kept);
    }
    void append(std::span<const std::byte> bytes) override
    {
      std::vector<dem::ParticleId> l(bytes.size() / sizeof(dem::ParticleId));
      if (!l.empty())
        std::memcpy(l.data(), bytes.data(), bytes.size());
      lists.push_back(l);
    }

    std::vector<std::vector<dem::ParticleId>> lists;
  };

  /// Rank that owns x by the documented rule, lo < x ≤ hi on every axis, found by the test.
  int owner_by_boxes(const parallel::RcbDecomposition &d, const Vec3 &x)
  {
    int found = -1, n = 0;
    for (int p = 0; p < d.size(); ++p)
      {
        bool in = true;
        for (int k = 0; k < 3; ++k)
          in = in && d.box(p).lo[k] < x[k] && x[k] <= d.box(p).hi[k];
        if (in)
          {
            found = p;
            ++n;
          }
      }
    return n == 1 ? found : -2;
  }

  /**
   * Targets that leave rank p's box through each face (just beyond it, and exactly on it) and
   * each corner (just beyond it on every bounded axis), and two far outside the particles' cube.
   * Unbounded sides are clipped to the unit cube to place the other coordinates.
   */
  std::vector<Vec3> crossing_targets(const Box &b)
  {
    Box c;
    c.lo = b.lo.cwiseMax(Vec3::Zero());
    c.hi = b.hi.cwiseMin(Vec3::Ones());
    const Vec3 centre = 0.5 * (c.lo + c.hi);
    const double eps = 1e-9;
    std::vector<Vec3> t;
    for (int k = 0; k < 3; ++k)
      {
        if (std::isfinite(b.hi[k]))
          {
            Vec3 x = centre;
            x[k] = b.hi[k] + eps; // across the upper face
            t.push_back(x);
            x[k] = b.hi[k]; // on it: still this rank's (x ≤ cut goes below)
            t.push_back(x);
          }
        if (std::isfinite(b.lo[k]))
          {
            Vec3 x = centre;
            x[k] = b.lo[k] - eps; // across the lower face
            t.push_back(x);
            x[k] = b.lo[k]; // on it: the rank below
            t.push_back(x);
          }
      }
    for (int corner = 0; corner < 8; ++corner)
      {
        Vec3 x;
        bool leaves = false;
        for (int k = 0; k < 3; ++k)
          {
            const bool upper = (corner >> k) & 1;
            const double bound = upper ? b.hi[k] : b.lo[k];
            if (std::isfinite(bound))
              {
                x[k] = upper ? bound + eps : bound - eps;
                leaves = true;
              }
            else
              x[k] = upper ? c.hi[k] - 0.25 * (c.hi[k] - c.lo[k])
                           : c.lo[k] + 0.25 * (c.hi[k] - c.lo[k]);
          }
        if (leaves)
          t.push_back(x);
      }
    t.push_back(Vec3(5.0, 5.0, 5.0));
    t.push_back(Vec3(-3.0, 0.5, 0.5));
    return t;
  }

  /// Checks after a migration: every particle once, on the owner of its position, with the
  /// record it had before; ids ascending on every rank; the partner lists match their ids.
  void expect_migrated(const dem::ParticleStore &mine, const parallel::RcbDecomposition &d,
                       const std::map<dem::ParticleId, Gathered> &before, const PartnerLists &lists)
  {
    int twins = 0;
    const auto after = gather(mine, twins);
    EXPECT_EQ(twins, 0);
    EXPECT_EQ(after.size(), before.size());
    int changed = 0, misplaced = 0, lost = 0;
    for (const auto &[id, g] : before)
      {
        const auto it = after.find(id);
        if (it == after.end())
          {
            ++lost;
            continue;
          }
        changed += it->second.record != g.record;
        misplaced += it->second.rank != owner_by_boxes(d, g.position) ||
                     it->second.rank != d.owner(g.position);
      }
    EXPECT_EQ(lost, 0);
    EXPECT_EQ(changed, 0) << "records not bit-identical after migration";
    EXPECT_EQ(misplaced, 0) << "particles not on the owner of their position";
    EXPECT_TRUE(std::is_sorted(mine.id.begin(), mine.id.end()));
    EXPECT_EQ(std::adjacent_find(mine.id.begin(), mine.id.end()), mine.id.end());
    ASSERT_EQ(lists.lists.size(), mine.n_particles());
    int wrong_lists = 0;
    for (dem::Index i = 0; i < mine.n_particles(); ++i)
      wrong_lists += lists.lists[i] != PartnerLists::expected(mine.id[i]);
    EXPECT_EQ(wrong_lists, 0);
  }
} // namespace

TEST(Migration, ParticlesCrossingEveryFaceAndCornerArriveWhole)
{
  const std::size_t n = 2000;
  const dem::ParticleStore all = global_particles(n, 21);
  dem::ParticleStore mine = round_robin(all);
  PartnerLists lists;
  for (const dem::ParticleId id : mine.id)
    lists.lists.push_back(PartnerLists::expected(id));
  parallel::FieldRegistry fields;
  fields.add(lists);

  parallel::RcbDecomposition d(MPI_COMM_WORLD);
  d.compute(mine.position, mine.id);
  int twins = 0;
  {
    const auto before = gather(mine, twins);
    const dem::ParticleStore unmoved = mine;
    const parallel::MigrationCounts c = parallel::migrate(mine, d, fields);
    expect_migrated(mine, d, before, lists);
    if (size() == 1)
      {
        // one rank: the identity
        EXPECT_EQ(c.sent, 0u);
        EXPECT_EQ(c.received, 0u);
        EXPECT_EQ(mine.id, unmoved.id);
        int differ = 0;
        for (dem::Index i = 0; i < mine.n_particles(); ++i)
          {
            std::vector<std::byte> a, b;
            parallel::pack_particle(mine, i, a);
            parallel::pack_particle(unmoved, i, b);
            differ += a != b;
          }
        EXPECT_EQ(differ, 0);
      }
    else
      EXPECT_GT(parallel::global_count(MPI_COMM_WORLD, c.sent), 0u);
  }

  // every rank moves one of its particles to each target of its box (ids in ascending order)
  const std::vector<Vec3> targets = crossing_targets(d.box(rank()));
  ASSERT_LE(targets.size(), mine.n_particles());
  std::vector<dem::ParticleId> moved;
  int expected_to_leave = 0;
  for (std::size_t k = 0; k < targets.size(); ++k)
    {
      mine.position[k] = targets[k];
      moved.push_back(mine.id[k]);
      expected_to_leave += owner_by_boxes(d, targets[k]) != rank();
    }
  if (size() > 1)
    // at least one bounded face: beyond it (face), on a lower face, and through each corner
    EXPECT_GE(expected_to_leave, 3);
  else
    EXPECT_EQ(expected_to_leave, 0); // one rank owns all of space
  const auto before = gather(mine, twins);
  const parallel::MigrationCounts c = parallel::migrate(mine, d, fields);
  EXPECT_EQ(static_cast<int>(c.sent), expected_to_leave);
  EXPECT_EQ(parallel::global_count(MPI_COMM_WORLD, c.sent),
            parallel::global_count(MPI_COMM_WORLD, c.received));
  EXPECT_EQ(parallel::global_count(MPI_COMM_WORLD, mine.n_particles()), n);
  expect_migrated(mine, d, before, lists);

  // the moved particles themselves: each is now held by the owner the boxes say
  const auto after = gather(mine, twins);
  int wrong = 0;
  for (const dem::ParticleId id : moved)
    wrong += after.at(id).rank != owner_by_boxes(d, before.at(id).position);
  EXPECT_EQ(wrong, 0);
}

TEST(Migration, EveryParticleJumpingAtOnceIsConserved)
{
  const std::size_t n = 1500;
  dem::ParticleStore mine = round_robin(global_particles(n, 22));
  PartnerLists lists;
  for (const dem::ParticleId id : mine.id)
    lists.lists.push_back(PartnerLists::expected(id));
  parallel::FieldRegistry fields;
  fields.add(lists);
  parallel::RcbDecomposition d(MPI_COMM_WORLD);
  d.compute(mine.position, mine.id);
  parallel::migrate(mine, d, fields);
  std::mt19937_64 g(1000 + rank());
  for (int round = 0; round < 3; ++round)
    {
      for (Vec3 &x : mine.position)
        x += uniform_vec(g, -0.3, 0.3);
      int twins = 0;
      const auto before = gather(mine, twins);
      parallel::migrate(mine, d, fields);
      expect_migrated(mine, d, before, lists);
    }
}

TEST(Migration, RefusesDuplicateIdsAndBadWeights)
{
  dem::ParticleStore mine = round_robin(global_particles(200, 23));
  parallel::RcbDecomposition d(MPI_COMM_WORLD);
  std::vector<double> weights(mine.n_particles(), 1.0);
  if (rank() == 0 && !weights.empty())
    weights[0] = -1.0;
  // one rank's bad weight stops every rank (no rank left waiting inside Zoltan)
  EXPECT_THROW(d.compute(mine.position, mine.id, weights), dem::InvalidParameter);
  EXPECT_THROW(parallel::rebalance_if_needed(mine, weights, 0.5, d), dem::InvalidParameter);
  // weights from some ranks only: refused on every rank (Zoltan needs them from all)
  if (size() > 1)
    {
      std::vector<double> some(rank() == 0 ? mine.n_particles() : 0, 1.0);
      EXPECT_THROW(d.compute(mine.position, mine.id, some), dem::InvalidParameter);
    }

  // a particle held twice (the same stable id in two slots) is refused where the copies meet
  d.compute(mine.position, mine.id);
  ASSERT_GT(mine.n_particles(), 0u);
  mine.select([&] {
    std::vector<dem::Index> twice{0};
    for (dem::Index i = 0; i < mine.n_particles(); ++i)
      twice.push_back(i);
    return twice;
  }());
  int threw = 0;
  try
    {
      parallel::migrate(mine, d);
    }
  catch (const std::logic_error &e)
    {
      threw = 1;
      EXPECT_NE(std::string(e.what()).find("held twice"), std::string::npos) << e.what();
    }
  EXPECT_GE(sum_over_ranks(threw), 1);
}

TEST(Migration, EveryParticleStartingOnRankZeroSpreadsToTheSameCuts)
{
  // an insertion on one rank: rank 0 holds everything, the others nothing
  const std::size_t n = 1500;
  const dem::ParticleStore all = global_particles(n, 24);
  dem::ParticleStore mine = all;
  if (rank() != 0)
    mine.select({});
  PartnerLists lists;
  for (const dem::ParticleId id : mine.id)
    lists.lists.push_back(PartnerLists::expected(id));
  parallel::FieldRegistry fields;
  fields.add(lists);
  parallel::RcbDecomposition d(MPI_COMM_WORLD), spread(MPI_COMM_WORLD);
  d.compute(mine.position, mine.id);
  const dem::ParticleStore round = round_robin(all);
  spread.compute(round.position, round.id);
  // unit weights: the cuts do not depend on which rank held which particle
  int differ = 0;
  for (int p = 0; p < size(); ++p)
    for (int k = 0; k < 3; ++k)
      differ += bits(d.box(p).lo[k]) != bits(spread.box(p).lo[k]) ||
                bits(d.box(p).hi[k]) != bits(spread.box(p).hi[k]);
  EXPECT_EQ(differ, 0);
  int twins = 0;
  const auto before = gather(mine, twins);
  const parallel::MigrationCounts c = parallel::migrate(mine, d, fields);
  expect_migrated(mine, d, before, lists);
  EXPECT_EQ(parallel::global_count(MPI_COMM_WORLD, c.received),
            n - parallel::global_count(MPI_COMM_WORLD, rank() == 0 ? mine.n_particles() : 0));
  if (size() > 1)
    {
      EXPECT_GT(mine.n_particles(), 0u) << "every rank gets a share";
    }
}

TEST(Migration, AFlatLayerIsCutInItsPlane)
{
  // a monolayer (all centres at z = 0.5): RCB cuts x and y only, z stays unbounded
  dem::ParticleStore mine = round_robin(global_particles(1200, 25));
  for (Vec3 &x : mine.position)
    x[2] = 0.5;
  PartnerLists lists;
  for (const dem::ParticleId id : mine.id)
    lists.lists.push_back(PartnerLists::expected(id));
  parallel::FieldRegistry fields;
  fields.add(lists);
  parallel::RcbDecomposition d(MPI_COMM_WORLD);
  d.compute(mine.position, mine.id);
  for (int p = 0; p < size(); ++p)
    {
      EXPECT_EQ(d.box(p).lo[2], -std::numeric_limits<double>::infinity());
      EXPECT_EQ(d.box(p).hi[2], std::numeric_limits<double>::infinity());
    }
  int twins = 0;
  const auto before = gather(mine, twins);
  parallel::migrate(mine, d, fields);
  expect_migrated(mine, d, before, lists);
}
