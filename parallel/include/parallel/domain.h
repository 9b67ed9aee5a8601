#pragma once
/// @file
/// The stepper's decomposition over MPI ranks: dem::DomainDecomposition implemented with Zoltan's
/// recursive coordinate bisection, migration and the ghost layer of this module.

#include <parallel/decomposition.h>
#include <parallel/ghosts.h>

#include <dem/system/decomposition.h>

#include <mpi.h>

#include <cstddef>

namespace parallel
{
  /// How RcbDomain decomposes.
  struct DomainOptions
  {
    /// New cuts, weighted by the measured work, when max/mean work per rank exceeds this (≥ 1).
    double rebalance_threshold = 1.1;
    RcbOptions rcb;
  };

  /// What RcbDomain has done since it was made (this rank's counts).
  struct DomainCounts
  {
    std::size_t redistributions = 0; ///< redistribute() calls (the stepper's rebuilds)
    std::size_t rebalances = 0;      ///< of which computed new cuts
    std::size_t sent = 0, received = 0; ///< particles migrated away from and to this rank
    double last_imbalance = 1.0;     ///< max/mean work at the last redistribute()
  };

  /**
   * dem::DomainDecomposition over the ranks of a communicator: an RCB of space (parallel::
   * RcbDecomposition), particles moved to their owner with their stepper state (parallel::
   * migrate, the state as one MigratedField), re-balanced by the stepper's measured work
   * (parallel::rebalance_if_needed), and a GhostLayer of cut-off h = the stepper's r_max + skin,
   * updated with positions, velocities and loads between rebuilds. Give it to
   * dem::StepperOptions::decomposition; it must outlive the stepper. Destroy it before
   * MPI_Finalize.
   */
  class RcbDomain final : public dem::DomainDecomposition
  {
  public:
    explicit RcbDomain(MPI_Comm comm, const DomainOptions &options = {});

    int rank() const override { return rcb_.rank(); }
    int size() const override { return rcb_.size(); }
    dem::Index redistribute(dem::ParticleStore &p, dem::ParticleRows &rows,
                            const std::vector<double> &work, const double cut_off,
                            const bool whole_copy) override;
    void renumber(const std::vector<dem::Index> &new_to_old) override;
    void update_ghosts(dem::ParticleStore &p, const dem::Index n_owned) override;
    void max_over_ranks(std::span<double> values) override;
    void sum_over_ranks(std::span<double> values) override;

    const RcbDecomposition &decomposition() const { return rcb_; }
    const GhostLayer &ghost_layer() const { return ghosts_; }
    const DomainCounts &counts() const { return counts_; }

  private:
    MPI_Comm comm_;
    DomainOptions options_;
    RcbDecomposition rcb_;
    GhostLayer ghosts_;
    DomainCounts counts_;
  };

  /**
   * Collective: the particles every rank owns (slots [0, n_owned) of `p`), gathered on `root` in
   * ascending stable id, every array bit for bit (an empty store on the other ranks). For
   * outputs and tests: O(N) on the root.
   */
  dem::ParticleStore gather_owned(MPI_Comm comm, const dem::ParticleStore &p,
                                  const dem::Index n_owned, const int root = 0);

  /// Every rank's owned particles and one row of bytes per owned particle, on one rank.
  struct GatheredParticles
  {
    dem::ParticleStore particles; ///< in ascending stable id
    dem::ParticleRows rows;       ///< row k belongs to particles slot k
  };

  /**
   * Collective: gather_owned() with a row per owned particle (`rows` row i belongs to slot i of
   * `p`, i < n_owned), gathered in the same (id) order: the decomposed stepper's
   * dem::ResumeState::rows for a checkpoint. Empty on the other ranks.
   */
  GatheredParticles gather_owned(MPI_Comm comm, const dem::ParticleStore &p,
                                 const dem::Index n_owned, const dem::ParticleRows &rows,
                                 const int root = 0);
} // namespace parallel
