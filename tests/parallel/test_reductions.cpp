/// @file
/// Reductions: counts exact; the rank-ordered sum the same on every rank and equal to the left
/// fold of the partial sums; the id-ordered sum bit for bit the one-rank sum in id order.

#include "particles.h"

#include <parallel/decomposition.h>
#include <parallel/migration.h>
#include <parallel/reductions.h>

#include <gtest/gtest.h>

#include <cmath>

using namespace parallel_test;
using dem::Vec3;

namespace
{
  /// Values over 30 orders of magnitude, so that the order of summation shows in the bits.
  double value_of(const dem::ParticleId id)
  {
    std::mt19937_64 g(id * 2654435761u + 7);
    return (uniform(g) - 0.3) * std::pow(10.0, 30.0 * uniform(g) - 15.0);
  }
} // namespace

TEST(Reductions, CountsAndSumsInAFixedOrder)
{
  const std::size_t n = 2000;
  dem::ParticleStore mine = round_robin(global_particles(n, 41));
  parallel::RcbDecomposition d(MPI_COMM_WORLD);
  d.compute(mine.position, mine.id);
  parallel::migrate(mine, d);
  EXPECT_EQ(parallel::global_count(MPI_COMM_WORLD, mine.n_particles()), n);

  std::vector<double> values;
  std::vector<Vec3> vectors;
  double local = 0.0;
  for (const dem::ParticleId id : mine.id)
    {
      values.push_back(value_of(id));
      vectors.push_back(Vec3(value_of(id), -value_of(id + n), value_of(id + 2 * n)));
      local += values.back();
    }

  // the same bits on every rank: the left fold of the gathered partial sums
  const double ordered = parallel::sum_in_rank_order(MPI_COMM_WORLD, local);
  std::vector<double> partial(size());
  MPI_Allgather(&local, 1, MPI_DOUBLE, partial.data(), 1, MPI_DOUBLE, MPI_COMM_WORLD);
  double fold = 0.0;
  for (const double v : partial)
    fold += v;
  EXPECT_EQ(bits(ordered), bits(fold));
  double root = ordered;
  MPI_Bcast(&root, 1, MPI_DOUBLE, 0, MPI_COMM_WORLD);
  EXPECT_EQ(bits(root), bits(ordered));

  // by id: the one-rank answer in id order, bit for bit, on any rank count
  double serial = 0.0;
  Vec3 serial_vec = Vec3::Zero();
  for (dem::ParticleId id = 0; id < n; ++id)
    {
      serial += value_of(id);
      serial_vec += Vec3(value_of(id), -value_of(id + n), value_of(id + 2 * n));
    }
  EXPECT_EQ(bits(parallel::sum_by_id(MPI_COMM_WORLD, mine.id, values)), bits(serial));
  const Vec3 s = parallel::sum_by_id(MPI_COMM_WORLD, mine.id, vectors);
  for (int k = 0; k < 3; ++k)
    EXPECT_EQ(bits(s[k]), bits(serial_vec[k]));

  // the sum in another order differs in the last bits (the values are chosen so): the id order
  // is what makes sum_by_id independent of the rank count
  double reversed = 0.0;
  for (dem::ParticleId id = n; id-- > 0;)
    reversed += value_of(id);
  EXPECT_NE(bits(reversed), bits(serial));

  // an id counted twice is refused on every rank
  std::vector<dem::ParticleId> ids = mine.id;
  if (rank() == 0)
    {
      ids.push_back(0);
      values.push_back(1.0);
    }
  EXPECT_THROW(parallel::sum_by_id(MPI_COMM_WORLD, ids, values), std::invalid_argument);
}

TEST(Reductions, ImbalanceIsTheMaximumOverTheMeanWork)
{
  // rank 0 has work 4 (two particles of 2), every other rank 1: max/mean = 4P/(P + 3)
  const int P = size();
  const std::vector<double> w = rank() == 0 ? std::vector<double>{2.0, 2.0} : std::vector{1.0};
  EXPECT_DOUBLE_EQ(parallel::imbalance(MPI_COMM_WORLD, w), 4.0 * P / (P + 3.0));
  // nobody has work: balanced by definition
  EXPECT_EQ(parallel::imbalance(MPI_COMM_WORLD, {}), 1.0);
}
