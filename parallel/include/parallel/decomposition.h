#pragma once
/// @file
/// Spatial decomposition of the particles over the ranks of a communicator by Zoltan's recursive
/// coordinate bisection (RCB), one sub-domain (box) per rank.

#include <parallel/box.h>

#include <dem/core/types.h>

#include <mpi.h>

#include <memory>
#include <vector>

struct Zoltan_Struct;

namespace parallel
{
  /// Zoltan parameters of the bisection that a caller may choose.
  struct RcbOptions
  {
    /// Zoltan's IMBALANCE_TOL: each bisection stops when the heavier side holds at most
    /// `imbalance_tolerance` × its target share of the weight (≥ 1).
    double imbalance_tolerance = 1.05;
  };

  /**
   * A recursive coordinate bisection of space over the ranks of `comm`, computed by Zoltan from the
   * particles every rank holds, one part per rank (rank p owns part p).
   *
   * Ownership: a point belongs to the rank whose box holds it, the box being half-open: at every
   * cut the point goes to the lower side when x_k ≤ cut (Zoltan_LB_Point_Assign), so a rank owns
   * lo < x ≤ hi along each cut and the outer sides are unbounded. Every point of space has exactly
   * one owner, whatever the particles that made the cuts.
   *
   * Determinism: the same particles (positions and weights) on the same ranks give the same cuts:
   * RCB_REUSE = 0 (no memory of the previous cuts), AVERAGE_CUTS = 1 (a cut lies midway between the
   * two dots on either side of the median, a function of the dots alone), REMAP = 0 (part p stays
   * on rank p, not renumbered to reduce migration), RCB_LOCK_DIRECTIONS = 0, no random numbers.
   * With unit weights the cuts also do not depend on which rank holds which particle (the weight
   * sums are integers, exact in any order); with fractional weights the weight sums are reduced
   * over the ranks in MPI's order, so a particle sitting exactly on the median may be placed
   * differently for another distribution of the same particles.
   *
   * One rank: no Zoltan call; the single box is all of space and every point is owned by rank 0.
   */
  class RcbDecomposition
  {
  public:
    /// Creates the Zoltan structure on `comm` (MPI must be initialised). No cuts yet.
    explicit RcbDecomposition(MPI_Comm comm, const RcbOptions &options = {});
    /// Frees the Zoltan structure; destroy it before MPI_Finalize (afterwards it is leaked, as
    /// Zoltan would free a communicator).
    ~RcbDecomposition();
    RcbDecomposition(const RcbDecomposition &) = delete;
    RcbDecomposition &operator=(const RcbDecomposition &) = delete;

    /**
     * Collective: computes the bisection of the particles of every rank, this rank contributing
     * `positions` with stable `ids` and, if not empty, `weights` (work per particle, > 0 and
     * finite, e.g. neighbour entries + 1; no weights: all 1). Replaces the previous cuts.
     * Throws dem::InvalidParameter for sizes that differ or a bad weight, std::runtime_error
     * when Zoltan fails.
     */
    void compute(const std::vector<dem::Vec3> &positions, const std::vector<dem::ParticleId> &ids,
                 const std::vector<double> &weights = {});

    /// Whether compute() has run.
    bool computed() const { return computed_; }

    /// Rank that owns the point x (Zoltan_LB_Point_Assign).
    int owner(const dem::Vec3 &x) const;

    /// Sub-domain of a rank (Zoltan_RCB_Box; unbounded sides are ∓infinity).
    const Box &box(const int rank) const { return boxes_.at(rank); }

    /// Sub-domains of all ranks, indexed by rank.
    const std::vector<Box> &boxes() const { return boxes_; }

    /**
     * Ranks, ascending, whose box lies within a distance `h` ≥ 0 of the point x: d(x, box) ≤ h.
     * Zoltan_LB_Box_Assign on the cube x ± h gives the candidates, the exact distance to their
     * boxes decides. Includes owner(x).
     */
    std::vector<int> ranks_near(const dem::Vec3 &x, const double h) const;

    /// Ranks, ascending, whose closed box intersects the closed box `b` grown by `h` ≥ 0 along
    /// each axis (Zoltan_LB_Box_Assign): every box within a Euclidean distance h of b, and also
    /// those only diagonally within h√3 at a corner (a superset, for choosing neighbour ranks).
    std::vector<int> ranks_near(const Box &b, const double h) const;

    /// Rank of this process in the communicator.
    int rank() const { return rank_; }
    /// Number of ranks (= parts).
    int size() const { return size_; }
    /// The communicator.
    MPI_Comm communicator() const { return comm_; }

  private:
    void require_computed() const;
    /// Zoltan_LB_Box_Assign on [lo, hi]: candidate ranks, ascending.
    std::vector<int> box_assign(const dem::Vec3 &lo, const dem::Vec3 &hi) const;

    MPI_Comm comm_;
    int rank_ = 0;
    int size_ = 1;
    Zoltan_Struct *zz_ = nullptr;
    bool computed_ = false;
    std::vector<Box> boxes_;
  };

  /**
   * Collective: the measured imbalance max_p W_p / mean_p W_p of the work W_p = Σ weights this rank
   * holds (1 when no rank has work). `weights` are this rank's per-particle work.
   */
  double imbalance(MPI_Comm comm, const std::vector<double> &weights);
} // namespace parallel
