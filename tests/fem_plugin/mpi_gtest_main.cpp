/// @file
/// main() of the plugin's tests: MPI (through deal.II) around GoogleTest. Only rank 0 prints.

#include <fem_plugin/explicit_solid.h>

#include <gtest/gtest.h>

int main(int argc, char **argv)
{
  fem_plugin::MpiSession mpi(argc, argv);
  ::testing::InitGoogleTest(&argc, argv);
  int rank = 0;
  MPI_Comm_rank(MPI_COMM_WORLD, &rank);
  if (rank != 0)
    {
      auto &listeners = ::testing::UnitTest::GetInstance()->listeners();
      delete listeners.Release(listeners.default_result_printer());
    }
  return RUN_ALL_TESTS();
}
