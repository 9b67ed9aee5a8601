/// @file
/// main() of the tests of demfem::parallel: MPI around GoogleTest. Rank 0 prints as usual; the
/// other ranks print only their failures, prefixed with their rank.

#include <gtest/gtest.h>

#include <mpi.h>

#include <cstdio>
#include <vector>

namespace
{
  /// Prints the failed assertions of a rank other than 0.
  class RankFailurePrinter : public ::testing::EmptyTestEventListener
  {
  public:
    explicit RankFailurePrinter(const int rank) : rank_(rank) {}
    void OnTestPartResult(const ::testing::TestPartResult &r) override
    {
      if (r.failed())
        std::fprintf(stderr, "[rank %d] %s:%d: failure\n%s\n", rank_,
                     r.file_name() ? r.file_name() : "?", r.line_number(), r.summary());
    }

  private:
    int rank_;
  };
} // namespace

int main(int argc, char **argv)
{
  MPI_Init(&argc, &argv);
  ::testing::InitGoogleTest(&argc, argv);
  int rank = 0;
  MPI_Comm_rank(MPI_COMM_WORLD, &rank);
  if (rank != 0)
    {
      auto &listeners = ::testing::UnitTest::GetInstance()->listeners();
      delete listeners.Release(listeners.default_result_printer());
      listeners.Append(new RankFailurePrinter(rank));
    }
  const int failed = RUN_ALL_TESTS();
  // every rank's verdict: a failure on any rank fails the run on every rank
  int any = 0, size = 1;
  MPI_Allreduce(&failed, &any, 1, MPI_INT, MPI_MAX, MPI_COMM_WORLD);
  MPI_Comm_size(MPI_COMM_WORLD, &size);
  std::vector<int> verdicts(size);
  MPI_Gather(&failed, 1, MPI_INT, verdicts.data(), 1, MPI_INT, 0, MPI_COMM_WORLD);
  if (rank == 0 && any != 0)
    for (int q = 0; q < size; ++q)
      if (verdicts[q] != 0)
        std::fprintf(stderr, "FAILED on rank %d of %d (its failures are printed above)\n", q, size);
  MPI_Finalize();
  return any;
}
