#include <fem_plugin/mpi_world.h>

#include <mpi.h>

namespace fem_plugin::world
{
  namespace
  {
    bool running()
    {
      int initialised = 0, finalised = 0;
      MPI_Initialized(&initialised);
      MPI_Finalized(&finalised);
      return initialised && !finalised;
    }
  } // namespace

  unsigned int rank()
  {
    int r = 0;
    if (running())
      MPI_Comm_rank(MPI_COMM_WORLD, &r);
    return static_cast<unsigned int>(r);
  }

  unsigned int size()
  {
    int n = 1;
    if (running())
      MPI_Comm_size(MPI_COMM_WORLD, &n);
    return static_cast<unsigned int>(n);
  }

  bool any(const bool flag)
  {
    if (size() == 1)
      return flag;
    int local = flag ? 1 : 0, global = 0;
    MPI_Allreduce(&local, &global, 1, MPI_INT, MPI_LOR, MPI_COMM_WORLD);
    return global != 0;
  }

  std::uint64_t from_rank_0(const std::uint64_t value)
  {
    if (size() == 1)
      return value;
    std::uint64_t v = value;
    MPI_Bcast(&v, 1, MPI_UINT64_T, 0, MPI_COMM_WORLD);
    return v;
  }

  void barrier()
  {
    if (size() > 1)
      MPI_Barrier(MPI_COMM_WORLD);
  }

  void abort(const int status)
  {
    if (size() > 1)
      MPI_Abort(MPI_COMM_WORLD, status);
  }
} // namespace fem_plugin::world
