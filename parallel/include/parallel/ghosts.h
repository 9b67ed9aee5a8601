#pragma once
/// @file
/// Ghost particles: read-only copies of the other ranks' particles near this rank's sub-domain.

#include <parallel/decomposition.h>
#include <parallel/particle_record.h>

#include <dem/particles/particle_store.h>

#include <cstddef>
#include <vector>

namespace parallel
{
  /**
   * The ghosts of this rank: a copy of every particle owned by another rank that reaches within the
   * cut-off h of this rank's box (parallel::within_reach: d(x, box) ≤ r + h, with h = the largest
   * partner radius r_max + skin + any range beyond touching). A particle of this rank can then
   * find every partner it may touch before the next rebuild among its own particles and the
   * ghosts.
   *
   * build() decides membership and sends full records (particle_record_bytes per ghost);
   * update(), between rebuilds, refreshes position, velocity and angular velocity of the same
   * ghosts from the same owner slots (ghost_update_bytes per ghost) without re-deciding who is
   * a ghost. Ghosts are stored in ascending stable-id order, with their owner rank beside them.
   * Ghost forces are not sent back: each rank computes the pair forces of its own particles.
   */
  class GhostLayer
  {
  public:
    /**
     * Collective: builds the ghost layer of the particles `owned` by this rank (after migrate(),
     * so that they lie in this rank's box) for the cut-off h ≥ 0 [m]. Remembers, for every
     * other rank, which slots of `owned` it sent, for update().
     */
    void build(const dem::ParticleStore &owned, const RcbDecomposition &decomposition,
               const double h);

    /**
     * Collective: sends the current position, velocity and angular velocity (with `with_loads`
     * also force and torque: ghost_update_with_loads_bytes) of the slots sent at build() and
     * writes them into the ghosts. `owned` must have the slots it had at build(), or those
     * renumber() was told of (no migration or removal in between; checked by id,
     * std::logic_error otherwise). Slots of `owned` beyond those sent are not read.
     */
    void update(const dem::ParticleStore &owned, const bool with_loads = false);

    /// The owned store was re-sorted since build() (new slot k ← old slot new_to_old[k]): the
    /// slots sent are followed to their new places.
    void renumber(const std::vector<dem::Index> &new_to_old);

    /// The ghosts, ascending stable id (force and torque are the owner's at build()).
    const dem::ParticleStore &ghosts() const { return ghosts_; }

    /// Owner rank of each ghost (same index as ghosts()).
    const std::vector<int> &owner_rank() const { return owner_; }

    /// Copies this rank sent at build() (a particle near two other ranks counts twice).
    std::size_t n_sent() const { return send_slot_.size(); }

    /// The cut-off of the last build() [m].
    double cut_off() const { return h_; }

  private:
    MPI_Comm comm_ = MPI_COMM_NULL;
    int size_ = 1;
    double h_ = 0.0;
    /// Slots of the owned store sent, grouped by destination rank (ascending), slot order
    /// inside a group; their ids at build() and where each destination's group starts.
    std::vector<dem::Index> send_slot_;
    std::vector<dem::ParticleId> send_id_;
    std::vector<std::size_t> send_begin_;
    /// Ghost slot of the k-th particle received (the receive order is source rank, then the
    /// sender's slot order).
    std::vector<dem::Index> received_to_ghost_;
    dem::ParticleStore ghosts_;
    std::vector<int> owner_;
  };
} // namespace parallel
