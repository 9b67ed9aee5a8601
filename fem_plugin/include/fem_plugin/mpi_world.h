#pragma once
/// @file
/// What a driver that replicates the DEM on every MPI rank (and distributes only the FE solid)
/// needs from MPI_COMM_WORLD: who writes the files, and collective agreement on decisions that
/// would otherwise depend on the rank (a signal, a wall-clock chunk size). Every function is
/// safe without MPI: when MPI is not initialised there is one rank, rank 0.

#include <cstdint>

namespace fem_plugin::world
{
  /// This process's rank in MPI_COMM_WORLD; 0 without MPI.
  unsigned int rank();
  /// The number of ranks in MPI_COMM_WORLD; 1 without MPI.
  unsigned int size();
  /// True on every rank if `flag` is true on any (collective on several ranks).
  bool any(const bool flag);
  /// Rank 0's `value`, on every rank (collective on several ranks).
  std::uint64_t from_rank_0(const std::uint64_t value);
  /// Waits until every rank arrives (collective on several ranks; nothing on one).
  void barrier();
  /// Ends every rank with `status` (MPI_Abort) on several ranks: a rank that fails alone must
  /// not leave the others waiting in a collective. Returns on one rank.
  void abort(const int status);
} // namespace fem_plugin::world
