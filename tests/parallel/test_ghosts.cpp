/// @file
/// Ghosts: every rank receives exactly the particles of the other ranks that the rule
/// d(x, box) ≤ r + h selects (brute force over all particles gathered, with particles exactly on
/// the boundary of the rule), the layer holds every partner within contact + skin, and the forward
/// update reproduces moved owners bit for bit.

#include "particles.h"

#include <parallel/decomposition.h>
#include <parallel/ghosts.h>
#include <parallel/migration.h>
#include <parallel/reductions.h>

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

using namespace parallel_test;
using dem::Vec3;
using parallel::Box;

namespace
{
  constexpr double r_max = 0.01; // largest radius of global_particles()
  constexpr double skin = 0.005;
  constexpr double h = r_max + skin; // the cut-off of the ghost layer

  /// The test's own distance rule: squared distance from x to the closed box via the nearest
  /// point of the box (clamping), compared with (r + h)².
  bool should_be_ghost(const Vec3 &x, const double r, const Box &b)
  {
    double d2 = 0.0;
    for (int k = 0; k < 3; ++k)
      {
        const double nearest = std::clamp(x[k], b.lo[k], b.hi[k]);
        d2 += (x[k] - nearest) * (x[k] - nearest);
      }
    return d2 <= (r + h) * (r + h);
  }

  /// A particle layout with a ghost layer built: pseudo-random particles migrated to their
  /// owners, plus for every rank p two particles placed just outside one bounded face of p's
  /// box: one exactly at the limit of the rule, d = r + h (a ghost of p), one a rounding step
  /// inside the limit, r + h < d (not a ghost of p).
  struct Layout
  {
    static constexpr std::size_t n = 3000;
    dem::ParticleStore mine;
    parallel::RcbDecomposition d{MPI_COMM_WORLD};

    static dem::ParticleId at_limit(const int p) { return n - 2 * size() + 2 * p; }
    static dem::ParticleId beyond_limit(const int p) { return at_limit(p) + 1; }

    Layout()
    {
      mine = round_robin(global_particles(n, 31));
      d.compute(mine.position, mine.id);
      parallel::migrate(mine, d);
      for (int p = 0; p < size(); ++p)
        {
          const Box &b = d.box(p);
          // a bounded face: the first upper one, else the first lower one
          int k = 0;
          while (k < 3 && !std::isfinite(b.hi[k]))
            ++k;
          const bool upper = k < 3;
          if (!upper)
            for (k = 0; k < 3 && !std::isfinite(b.lo[k]);)
              ++k;
          if (k == 3)
            continue; // one rank: no bounded face
          Vec3 x = 0.5 * (b.lo.cwiseMax(Vec3::Zero()) + b.hi.cwiseMin(Vec3::Ones()));
          x[k] = upper ? b.hi[k] + 0.02 : b.lo[k] - 0.02;
          // the distance to the box, along axis k only
          const double e = upper ? x[k] - b.hi[k] : b.lo[k] - x[k];
          double r = e - h;
          while (r + h < e)
            r = std::nextafter(r, 1.0);
          while (r + h > e)
            r = std::nextafter(r, 0.0);
          double r_in = r;
          while (!(r_in + h < e))
            r_in = std::nextafter(r_in, 0.0);
          for (dem::Index i = 0; i < mine.n_particles(); ++i)
            if (mine.id[i] == at_limit(p) || mine.id[i] == beyond_limit(p))
              {
                mine.position[i] = x;
                mine.radius[i] = mine.id[i] == at_limit(p) ? r : r_in;
              }
        }
      parallel::migrate(mine, d);
    }
  };
} // namespace

TEST(Ghosts, EqualTheBruteForceAnswerOfTheRule)
{
  Layout l;
  parallel::GhostLayer ghosts;
  ghosts.build(l.mine, l.d, h);
  const int me = rank();
  int twins = 0;
  const auto all = gather(l.mine, twins);
  ASSERT_EQ(twins, 0);

  std::vector<dem::ParticleId> expected;
  for (const auto &[id, g] : all)
    if (g.rank != me && should_be_ghost(g.position, g.radius, l.d.box(me)))
      expected.push_back(id);
  const dem::ParticleStore &gs = ghosts.ghosts();
  EXPECT_EQ(gs.id, expected) << "ghost ids differ from the brute force";
  ASSERT_EQ(ghosts.owner_rank().size(), gs.n_particles());
  int wrong_owner = 0, wrong_record = 0;
  for (dem::Index gi = 0; gi < gs.n_particles(); ++gi)
    {
      const Gathered &g = all.at(gs.id[gi]);
      wrong_owner += ghosts.owner_rank()[gi] != g.rank;
      std::vector<std::byte> record;
      parallel::pack_particle(gs, gi, record);
      wrong_record += record != g.record;
    }
  EXPECT_EQ(wrong_owner, 0);
  EXPECT_EQ(wrong_record, 0) << "a ghost is not a bit-identical copy of its owner's particle";
  EXPECT_EQ(parallel::global_count(MPI_COMM_WORLD, ghosts.n_sent()),
            parallel::global_count(MPI_COMM_WORLD, gs.n_particles()));

  if (size() == 1)
    {
      EXPECT_EQ(gs.n_particles(), 0u);
      EXPECT_EQ(ghosts.n_sent(), 0u);
      return;
    }
  // the boundary of the rule is exercised: d = r + h is in, a rounding step closer is out
  const auto is_ghost = [&](const dem::ParticleId id) {
    return std::binary_search(gs.id.begin(), gs.id.end(), id);
  };
  EXPECT_TRUE(is_ghost(Layout::at_limit(me))) << "the particle at d = r + h must be a ghost";
  EXPECT_FALSE(is_ghost(Layout::beyond_limit(me))) << "the particle at d > r + h must not be";
  EXPECT_GT(gs.n_particles(), 1u);

  // enough for contacts: every particle of another rank within r_i + r_j + skin of one of this
  // rank's particles is among the ghosts
  int missing = 0;
  for (const auto &[id, g] : all)
    {
      if (g.rank == me || is_ghost(id))
        continue;
      for (dem::Index i = 0; i < l.mine.n_particles(); ++i)
        if ((l.mine.position[i] - g.position).norm() <= l.mine.radius[i] + g.radius + skin)
          {
            ++missing;
            break;
          }
    }
  EXPECT_EQ(missing, 0) << "partners within contact + skin that are not ghosts";
  if (me == 0)
    std::printf("%d ranks: rank 0 owns %u particles and has %u ghosts (%zu bytes to build, "
                "%zu per update)\n",
                size(), l.mine.n_particles(), gs.n_particles(),
                gs.n_particles() * parallel::particle_record_bytes,
                gs.n_particles() * parallel::ghost_update_bytes);
}

TEST(Ghosts, ForwardUpdateReproducesTheOwnersBitForBit)
{
  Layout l;
  parallel::GhostLayer ghosts;
  ghosts.build(l.mine, l.d, h);
  const std::vector<dem::ParticleId> members = ghosts.ghosts().id;
  const std::vector<double> radii = ghosts.ghosts().radius;

  // the owners move (some far, out of the reach that made them ghosts) and change velocity
  std::mt19937_64 g(500 + rank());
  for (dem::Index i = 0; i < l.mine.n_particles(); ++i)
    {
      l.mine.position[i] += uniform_vec(g, -0.05, 0.05);
      l.mine.velocity[i] = uniform_vec(g, -2.0, 2.0);
      l.mine.angular_velocity[i] = uniform_vec(g, -30.0, 30.0);
    }
  for (int round = 0; round < 2; ++round)
    {
      ghosts.update(l.mine);
      int twins = 0;
      const auto all = gather(l.mine, twins);
      const dem::ParticleStore &gs = ghosts.ghosts();
      EXPECT_EQ(gs.id, members) << "an update must not change who is a ghost";
      EXPECT_EQ(gs.radius, radii);
      int differ = 0;
      for (dem::Index gi = 0; gi < gs.n_particles(); ++gi)
        {
          const Gathered &o = all.at(gs.id[gi]);
          for (int k = 0; k < 3; ++k)
            differ += bits(gs.position[gi][k]) != bits(o.position[k]) ||
                      bits(gs.velocity[gi][k]) != bits(o.velocity[k]) ||
                      bits(gs.angular_velocity[gi][k]) != bits(o.angular_velocity[k]);
        }
      EXPECT_EQ(differ, 0);
      for (Vec3 &x : l.mine.position)
        x *= 1.0 + 1e-3;
    }

  // after the owners changed slots the send lists are stale: refused on every rank
  if (parallel::global_count(MPI_COMM_WORLD, ghosts.n_sent()) > 0)
    {
      std::vector<dem::Index> reversed;
      for (dem::Index i = l.mine.n_particles(); i-- > 0;)
        reversed.push_back(i);
      l.mine.permute(reversed);
      EXPECT_THROW(ghosts.update(l.mine), std::logic_error);
    }
}
