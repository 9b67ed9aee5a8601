#pragma once
/// @file
/// Migration of particles to the rank that owns their position, and re-balancing by measured work.

#include <parallel/decomposition.h>
#include <parallel/particle_record.h>

#include <dem/particles/particle_store.h>

#include <cstddef>
#include <vector>

namespace parallel
{
  /// What one migration moved on this rank.
  struct MigrationCounts
  {
    std::size_t sent = 0;     ///< particles this rank sent away
    std::size_t received = 0; ///< particles this rank received
  };

  /**
   * Collective: every particle of `p` whose position this rank does not own
   * (RcbDecomposition::owner) moves to its owner with every array of the store
   * (particle_record_bytes, bit for bit) and the data of each field in `fields`; nothing else
   * travels (see parallel/README.md). Afterwards this rank holds exactly the particles it owns, in
   * ascending stable-id order — also on one rank, where nothing moves.
   *
   * Why id order: which particles a rank owns is fixed by the positions and the cuts, but the
   * order they would arrive in (kept ones first, then by source rank and the sender's slots)
   * depends on the rank count and on the history of the other ranks. Sorted by the stable id,
   * a rank's store is a function of its set of particles alone, and it is the sub-sequence of the
   * one-rank store in id order; a later re-sort (the stepper's space-filling curve) then starts
   * from the same order on any rank count.
   */
  MigrationCounts migrate(dem::ParticleStore &p, const RcbDecomposition &decomposition,
                          const FieldRegistry &fields = {});

  /// What rebalance_if_needed() found and did.
  struct RebalanceResult
  {
    double imbalance_before = 1.0; ///< max/mean work with the cuts as they were
    bool rebalanced = false;       ///< whether the cuts were recomputed
    MigrationCounts migration;     ///< what the migration after new cuts moved
  };

  /**
   * Collective: measures the imbalance of the work `weights` (one per slot of `p`, > 0) and, when
   * it exceeds `threshold` (≥ 1), or when `decomposition` has no cuts yet, recomputes the cuts
   * with these weights and migrates. `weights` is not reordered: register it in `fields` (e.g. a
   * VectorField<double>) to keep it matched to the slots after the migration.
   */
  RebalanceResult rebalance_if_needed(dem::ParticleStore &p, const std::vector<double> &weights,
                                      const double threshold, RcbDecomposition &decomposition,
                                      const FieldRegistry &fields = {});
} // namespace parallel
