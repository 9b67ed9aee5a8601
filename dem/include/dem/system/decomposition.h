#pragma once
/// @file
/// What a stepper needs from a spatial decomposition of its particles over processes. The
/// interface knows no message layer: parallel::RcbDomain (parallel/) implements it over MPI and
/// Zoltan, so that dem/ stays free of both.

#include <dem/core/types.h>

#include <cstddef>
#include <span>
#include <vector>

namespace dem
{
  class ParticleStore;

  /**
   * Bytes that travel with each particle, in compressed rows: row k is
   * data[start[k] .. start[k+1]). The stepper puts there what it keeps per particle outside
   * ParticleStore (wall contact histories, and the particle's pair contact histories keyed by
   * the partner's stable id), so that a particle that changes process keeps its contacts.
   */
  struct ParticleRows
  {
    std::vector<std::byte> data;
    std::vector<std::size_t> start{0};

    std::size_t n_rows() const { return start.size() - 1; }
    std::span<const std::byte> row(const std::size_t k) const
    {
      return {data.data() + start[k], start[k + 1] - start[k]};
    }
    /// Appends a row.
    void append(std::span<const std::byte> bytes)
    {
      data.insert(data.end(), bytes.begin(), bytes.end());
      start.push_back(data.size());
    }
  };

  /**
   * A decomposition of space over the processes of a run. A stepper made with one
   * (StepperOptions::decomposition) holds, in its System's ParticleStore, the particles this
   * process owns in slots [0, n_owned) and read-only copies of other processes' particles near
   * them (ghosts) after those. Every function is collective: all processes call it at the same
   * step, with the same arguments where the documentation says so.
   */
  class DomainDecomposition
  {
  public:
    virtual ~DomainDecomposition() = default;

    /// This process and the number of processes.
    virtual int rank() const = 0;
    virtual int size() const = 0;

    /**
     * Collective. On entry `p` holds this process's particles (no ghosts) and `rows` one row per
     * slot of `p`; `work` one measured cost per slot (> 0). When `whole_copy` is set, every
     * process holds the same whole set of particles (the first call of a run): each keeps its
     * share before anything moves. Moves each particle with its row to the process that owns
     * its position (re-balancing by `work` when the decomposition decides to), then appends to
     * `p` a ghost of every particle of another process within `cut_off` + its radius of this
     * process's region (in ascending stable id). Returns n_owned: the owned particles are slots
     * [0, n_owned) in ascending stable id, their rows in `rows` in the same order.
     */
    virtual Index redistribute(ParticleStore &p, ParticleRows &rows,
                               const std::vector<double> &work, const double cut_off,
                               const bool whole_copy) = 0;

    /// After redistribute(), the stepper re-sorted the slots of `p` (new slot k ← old slot
    /// new_to_old[k]; owned particles stay in [0, n_owned), ghosts keep their slots).
    virtual void renumber(const std::vector<Index> &new_to_old) = 0;

    /**
     * Collective, between two redistribute() calls with the owned slots unchanged: copies the
     * current position, velocity, angular velocity, force and torque of each ghost's particle
     * from its owner into the ghost slots [n_owned, n) of `p`.
     */
    virtual void update_ghosts(ParticleStore &p, const Index n_owned) = 0;

    /// Collective: the largest of each entry over all processes (exact).
    virtual void max_over_ranks(std::span<double> values) = 0;

    /// Collective: each entry summed over the processes in rank order (the same bits on every
    /// process; they depend on how the particles are split).
    virtual void sum_over_ranks(std::span<double> values) = 0;
  };
} // namespace dem
