#include <dem/neighbor/neighbor_list.h>
#include <dem/particles/particle_store.h>

#include <omp.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

namespace dem
{
  namespace
  {
    struct Grid
    {
      Vec3 lower;
      double h;
      int n[3];

      int coordinate(const double x, const int d) const
      {
        // clamped as a double: converting an out-of-range double to int is undefined
        const double c = std::floor((x - lower[d]) / h);
        return c >= 0.0 ? static_cast<int>(std::min(c, double(n[d] - 1))) : 0;
      }
      std::size_t n_cells() const { return std::size_t(n[0]) * n[1] * n[2]; }
    };

    Grid make_grid(const ParticleStore &p, const double h)
    {
      Vec3 lo = Vec3::Constant(std::numeric_limits<double>::max());
      Vec3 hi = -lo;
      for (const Vec3 &x : p.position)
        {
          lo = lo.cwiseMin(x);
          hi = hi.cwiseMax(x);
        }
      Grid g;
      g.lower = lo;
      g.h = h;
      // at most 2^20 cells along an axis (n_cells stays far inside size_t; grid_cell_size then
      // widens h): a particle 1e200 m away must not overflow the cell count
      constexpr double max_per_axis = double(1 << 20);
      for (int d = 0; d < 3; ++d)
        {
          const double span = std::floor((hi[d] - lo[d]) / h);
          g.n[d] = span >= 0.0 ? static_cast<int>(std::min(span, max_per_axis - 1)) + 1 : 1;
        }
      return g;
    }

    /// Spreads the low 21 bits of v to every third bit (Morton encoding).
    std::uint64_t spread_bits(std::uint64_t v)
    {
      v &= 0x1fffff;
      v = (v | v << 32) & 0x1f00000000ffffULL;
      v = (v | v << 16) & 0x1f0000ff0000ffULL;
      v = (v | v << 8) & 0x100f00f00f00f00fULL;
      v = (v | v << 4) & 0x10c30c30c30c30c3ULL;
      v = (v | v << 2) & 0x1249249249249249ULL;
      return v;
    }
  } // namespace

  double grid_cell_size(const ParticleStore &p, const double skin)
  {
    const double r_min = *std::min_element(p.radius.begin(), p.radius.end());
    double h = 2.0 * r_min + skin;
    const std::size_t max_cells = 8 * std::size_t(p.n_particles()) + 64;
    while (make_grid(p, h).n_cells() > max_cells)
      h *= 1.25;
    return h;
  }

  std::vector<Index> NeighborList::space_filling_order(const ParticleStore &p,
                                                       const double cell_size)
  {
    const Grid g = make_grid(p, cell_size);
    const Index n = p.n_particles();
    std::vector<std::uint64_t> key(n);
    for (Index i = 0; i < n; ++i)
      {
        const Vec3 &x = p.position[i];
        key[i] = spread_bits(g.coordinate(x[0], 0)) | spread_bits(g.coordinate(x[1], 1)) << 1 |
                 spread_bits(g.coordinate(x[2], 2)) << 2;
      }
    std::vector<Index> order(n);
    std::iota(order.begin(), order.end(), Index(0));
    std::stable_sort(order.begin(), order.end(),
                     [&](const Index a, const Index b) { return key[a] < key[b]; });
    return order;
  }

  void NeighborList::build(const ParticleStore &p, const double skin, const unsigned int n_threads,
                           const Index n_owned)
  {
    const Index n = p.n_particles();
    const Index owned_end = std::min(n_owned, n);
    cell_size_ = grid_cell_size(p, skin);
    const Grid g = make_grid(p, cell_size_);

    // bin the particles: counting sort by linear cell index
    std::vector<std::size_t> cell_start(g.n_cells() + 1, 0);
    std::vector<std::size_t> cell_of(n);
    std::vector<int> coord(3 * std::size_t(n));
    for (Index i = 0; i < n; ++i)
      {
        int c[3];
        for (int d = 0; d < 3; ++d)
          c[d] = coord[3 * std::size_t(i) + d] = g.coordinate(p.position[i][d], d);
        cell_of[i] = std::size_t(c[0]) + std::size_t(g.n[0]) * (c[1] + std::size_t(g.n[1]) * c[2]);
        ++cell_start[cell_of[i] + 1];
      }
    std::partial_sum(cell_start.begin(), cell_start.end(), cell_start.begin());
    std::vector<Index> cell_particles(n);
    {
      std::vector<std::size_t> fill(cell_start.begin(), cell_start.end() - 1);
      for (Index i = 0; i < n; ++i)
        cell_particles[fill[cell_of[i]]++] = i;
    }

    // Visits every j that i owns within r_i + r_j + skin. The larger sphere owns the pair (equal
    // radii: the lower stable id), so i only searches a cube of half-width 2 r_i + skin.
    auto visit = [&](const Index i, auto &&emit) {
      const Vec3 xi = p.position[i];
      const double ri = p.radius[i];
      const ParticleId id_i = p.id[i];
      const bool i_fixed = p.inverse_mass[i] == 0.0;
      const bool i_ghost = i >= owned_end;
      const int m = static_cast<int>(std::ceil((2.0 * ri + skin) / g.h));
      int lo[3], hi[3];
      for (int d = 0; d < 3; ++d)
        {
          lo[d] = std::max(0, coord[3 * std::size_t(i) + d] - m);
          hi[d] = std::min(g.n[d] - 1, coord[3 * std::size_t(i) + d] + m);
        }
      for (int cz = lo[2]; cz <= hi[2]; ++cz)
        for (int cy = lo[1]; cy <= hi[1]; ++cy)
          {
            const std::size_t row = std::size_t(g.n[0]) * (cy + std::size_t(g.n[1]) * cz);
            for (std::size_t s = cell_start[row + lo[0]]; s < cell_start[row + hi[0] + 1]; ++s)
              {
                const Index j = cell_particles[s];
                const double rj = p.radius[j];
                if (!(rj < ri || (rj == ri && p.id[j] > id_i)))
                  continue;
                if (i_fixed && p.inverse_mass[j] == 0.0)
                  continue;
                if (i_ghost && j >= owned_end) // two ghosts: their owners compute the pair
                  continue;
                const double cut = ri + rj + skin;
                if ((p.position[j] - xi).squaredNorm() < cut * cut)
                  emit(j);
              }
          }
    };

    row_start.assign(std::size_t(n) + 1, 0);
#pragma omp parallel for schedule(dynamic, 256) num_threads(n_threads) if (n_threads > 1)
    for (Index i = 0; i < n; ++i)
      {
        std::size_t count = 0;
        visit(i, [&](Index) { ++count; });
        row_start[std::size_t(i) + 1] = count;
      }
    std::partial_sum(row_start.begin(), row_start.end(), row_start.begin());
    neighbor.resize(row_start.back());
#pragma omp parallel for schedule(dynamic, 256) num_threads(n_threads) if (n_threads > 1)
    for (Index i = 0; i < n; ++i)
      {
        std::size_t k = row_start[i];
        visit(i, [&](const Index j) { neighbor[k++] = j; });
        // partners in ascending stable id: a row's sum then has the same terms in the same order
        // whatever the slots, the grid and the process that holds the particles
        std::sort(neighbor.begin() + row_start[i], neighbor.begin() + row_start[i + 1],
                  [&](const Index a, const Index b) { return p.id[a] < p.id[b]; });
      }

    // transpose: the entries of each column ordered by the stable id of their row's particle
    column_start.assign(std::size_t(n) + 1, 0);
    for (const Index j : neighbor)
      ++column_start[std::size_t(j) + 1];
    std::partial_sum(column_start.begin(), column_start.end(), column_start.begin());
    column_entry.resize(neighbor.size());
    std::vector<std::size_t> fill(column_start.begin(), column_start.end() - 1);
    std::vector<Index> row_of(neighbor.size());
    for (Index i = 0; i < n; ++i)
      for (std::size_t k = row_start[i]; k < row_start[i + 1]; ++k)
        {
          row_of[k] = i;
          column_entry[fill[neighbor[k]]++] = k;
        }
#pragma omp parallel for schedule(dynamic, 256) num_threads(n_threads) if (n_threads > 1)
    for (Index j = 0; j < n; ++j)
      std::sort(column_entry.begin() + column_start[j], column_entry.begin() + column_start[j + 1],
                [&](const std::size_t a, const std::size_t b) {
                  return p.id[row_of[a]] < p.id[row_of[b]];
                });
  }

  std::vector<std::int64_t> NeighborList::match_entries(const NeighborList &old,
                                                        const std::vector<Index> &new_to_old,
                                                        const unsigned int n_threads) const
  {
    const int threads = n_threads > 0 ? static_cast<int>(n_threads) : omp_get_max_threads();
    std::vector<std::int64_t> match(neighbor.size(), no_match);
    const Index n = n_rows();
    auto find = [&](const Index row, const Index col) -> std::int64_t {
      if (row + 1 >= old.row_start.size())
        return -1;
      for (std::size_t k = old.row_start[row]; k < old.row_start[row + 1]; ++k)
        if (old.neighbor[k] == col)
          return static_cast<std::int64_t>(k);
      return -1;
    };
#pragma omp parallel for schedule(dynamic, 256) num_threads(threads) if (threads > 1)
    for (Index i = 0; i < n; ++i)
      for (std::size_t k = row_start[i]; k < row_start[i + 1]; ++k)
        {
          const Index oi = new_to_old[i], oj = new_to_old[neighbor[k]];
          std::int64_t m = find(oi, oj);
          if (m >= 0)
            match[k] = m;
          else if ((m = find(oj, oi)) >= 0)
            match[k] = -m - 1;
        }
    return match;
  }
} // namespace dem
