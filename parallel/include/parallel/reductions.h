#pragma once
/// @file
/// Global reductions for the distributed DEM, with what is bitwise reproducible stated for each.

#include <dem/core/types.h>

#include <mpi.h>

#include <cstdint>
#include <vector>

namespace parallel
{
  /// Collective: Σ over the ranks of `local` (integers: exact on any rank count).
  std::uint64_t global_count(MPI_Comm comm, const std::uint64_t local);

  /**
   * Collective: Σ_p local_p summed on every rank in rank order, ((l_0 + l_1) + l_2) + …, from the
   * gathered partial sums (MPI_Allgather). The same bits on every rank and in every run on the
   * same rank count (MPI_Allreduce promises neither); but the partial sums depend on how the
   * particles are split, so the result differs in the last bits between rank counts.
   */
  double sum_in_rank_order(MPI_Comm comm, const double local);

  /**
   * Collective: Σ_i values[i] over every rank's particles, summed in ascending stable id from left
   * to right on rank 0 (the entries are gathered there, MPI_Gatherv) and broadcast: the same bits
   * on every rank and on ANY rank count, equal to summing the one-rank store in id order. Costs
   * O(N) memory and work on rank 0: for diagnostics and output steps, not for every step.
   * Throws std::invalid_argument on every rank when sizes differ or an id occurs twice.
   */
  double sum_by_id(MPI_Comm comm, const std::vector<dem::ParticleId> &ids,
                   const std::vector<double> &values);

  /// sum_by_id() of vectors, component by component (each component in ascending id).
  dem::Vec3 sum_by_id(MPI_Comm comm, const std::vector<dem::ParticleId> &ids,
                      const std::vector<dem::Vec3> &values);
} // namespace parallel
