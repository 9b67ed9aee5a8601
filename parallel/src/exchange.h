#pragma once
/// @file
/// The one communication pattern of the module (internal): every rank sends a byte buffer to every
/// other, MPI_Alltoall of the byte counts then MPI_Alltoallv of the bytes.

#include <mpi.h>

#include <climits>
#include <cstddef>
#include <stdexcept>
#include <string>
#include <vector>

namespace parallel::internal
{
  /**
   * Collective: throws `E(message)` on every rank when any rank has a non-empty `error`, so that
   * no rank is left waiting in a collective call that a failing rank skipped.
   */
  template <class E> void throw_on_any_rank(MPI_Comm comm, const std::string &error)
  {
    int local = error.empty() ? 0 : 1, any = 0;
    MPI_Allreduce(&local, &any, 1, MPI_INT, MPI_MAX, comm);
    if (any != 0)
      throw E(error.empty() ? std::string("parallel: an error on another rank") : error);
  }

  /// Received bytes, concatenated in rank order, and where each source rank's bytes start.
  struct Received
  {
    std::vector<std::byte> bytes;
    std::vector<int> counts;        ///< bytes from each rank
    std::vector<int> displacements; ///< offset of each rank's bytes
  };

  /// Collective: sends send[q] to rank q (send has one buffer per rank; send[self] stays empty).
  inline Received exchange(MPI_Comm comm, const std::vector<std::vector<std::byte>> &send)
  {
    int size = 1;
    MPI_Comm_size(comm, &size);
    std::vector<int> send_counts(size), send_displacements(size);
    std::size_t total = 0;
    for (int q = 0; q < size; ++q)
      {
        if (send[q].size() > static_cast<std::size_t>(INT_MAX) || total > INT_MAX)
          throw std::runtime_error("parallel: more than 2 GiB to send to rank " +
                                   std::to_string(q) + " (MPI counts are int)");
        send_counts[q] = static_cast<int>(send[q].size());
        send_displacements[q] = static_cast<int>(total);
        total += send[q].size();
      }
    if (total > INT_MAX)
      throw std::runtime_error("parallel: more than 2 GiB to send in one exchange");
    std::vector<std::byte> packed;
    packed.reserve(total);
    for (int q = 0; q < size; ++q)
      packed.insert(packed.end(), send[q].begin(), send[q].end());

    Received r;
    r.counts.resize(size);
    r.displacements.resize(size);
    MPI_Alltoall(send_counts.data(), 1, MPI_INT, r.counts.data(), 1, MPI_INT, comm);
    std::size_t received = 0;
    for (int q = 0; q < size; ++q)
      {
        if (received > INT_MAX)
          throw std::runtime_error("parallel: more than 2 GiB to receive in one exchange");
        r.displacements[q] = static_cast<int>(received);
        received += static_cast<std::size_t>(r.counts[q]);
      }
    if (received > INT_MAX)
      throw std::runtime_error("parallel: more than 2 GiB to receive in one exchange");
    r.bytes.resize(received);
    MPI_Alltoallv(packed.data(), send_counts.data(), send_displacements.data(), MPI_BYTE,
                  r.bytes.data(), r.counts.data(), r.displacements.data(), MPI_BYTE, comm);
    return r;
  }
} // namespace parallel::internal
