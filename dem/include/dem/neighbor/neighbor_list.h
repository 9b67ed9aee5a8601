#pragma once
/// @file
/// Cell grid + Verlet list with a skin, and the space-filling-curve ordering of particles.

#include <dem/core/types.h>

#include <cstdint>
#include <limits>
#include <vector>

namespace dem
{
  class ParticleStore;

  /**
   * A half neighbour list in compressed-row form: row i holds every j with
   * |x_i − x_j| < r_i + r_j + skin that i "owns", where the larger sphere owns a pair (equal radii:
   * the lower stable id). Owning by size keeps the search near-linear for wide size distributions: a
   * particle only searches a neighbourhood of 2r_i + skin, so small particles, which are the many,
   * search small neighbourhoods on a grid sized by the smallest particles.
   *
   * Alongside the rows it keeps the transpose (for every particle, the entries where it is j), so
   * that forces can be gathered per particle in a fixed order: the result does not depend on the
   * number of threads. Rows and columns are ordered by stable id (a row's partners ascending, a
   * column's entries by their row particle's id), so that a particle's sum over its contacts has
   * the same terms in the same order for any slot order, and on any process of a decomposed run.
   */
  class NeighborList
  {
  public:
    /// Computes the Morton (Z-curve) order of the particles over a grid of the given cell size;
    /// returns the permutation new slot → old slot for ParticleStore::permute().
    static std::vector<Index> space_filling_order(const ParticleStore &particles,
                                                  const double cell_size);

    /// Rebuilds the list for the current positions. Pairs of two fixed particles are left out, and
    /// so are pairs of two slots ≥ n_owned (ghosts of a decomposed run: other processes own
    /// both particles).
    void build(const ParticleStore &particles, const double skin, const unsigned int n_threads,
               const Index n_owned = std::numeric_limits<Index>::max());

    /// For every entry of this list, the entry of `old` describing the same pair of stable
    /// particles (old slots are mapped with `new_to_old`): k ≥ 0 same orientation, −k−1 for the
    /// pair found with i and j swapped (history vectors change sign), and INT64_MIN when new.
    /// Runs on `n_threads` threads (0: the OpenMP default).
    std::vector<std::int64_t> match_entries(const NeighborList &old,
                                            const std::vector<Index> &new_to_old,
                                            const unsigned int n_threads = 0) const;

    std::size_t n_entries() const { return neighbor.size(); }
    Index n_rows() const { return static_cast<Index>(row_start.size() ? row_start.size() - 1 : 0); }

    /// Cell size used by the last build [m].
    double cell_size() const { return cell_size_; }

    std::vector<std::size_t> row_start; ///< entries of row i: [row_start[i], row_start[i+1])
    std::vector<Index> neighbor;        ///< j of each entry
    std::vector<std::size_t> column_start; ///< transpose: entries with j = p are
    std::vector<std::size_t> column_entry; ///< column_entry[column_start[p] .. column_start[p+1])

    static constexpr std::int64_t no_match = INT64_MIN;

  private:
    double cell_size_ = 0.0;
  };

  /// Cell size for a scene: 2 r_min + skin, enlarged until the grid over the particles' bounding
  /// box has at most 8 cells per particle.
  double grid_cell_size(const ParticleStore &particles, const double skin);
} // namespace dem
