#include <parallel/reductions.h>

#include "exchange.h"

#include <algorithm>
#include <numeric>
#include <stdexcept>
#include <string>

namespace parallel
{
  std::uint64_t global_count(MPI_Comm comm, const std::uint64_t local)
  {
    std::uint64_t total = 0;
    MPI_Allreduce(&local, &total, 1, MPI_UINT64_T, MPI_SUM, comm);
    return total;
  }

  double sum_in_rank_order(MPI_Comm comm, const double local)
  {
    int size = 1;
    MPI_Comm_size(comm, &size);
    std::vector<double> partial(size);
    MPI_Allgather(&local, 1, MPI_DOUBLE, partial.data(), 1, MPI_DOUBLE, comm);
    double sum = 0.0;
    for (const double v : partial)
      sum += v;
    return sum;
  }

  namespace
  {
    /// The components of every rank's (id, value) entries gathered on rank 0, summed per
    /// component in ascending id, broadcast. `values` holds `n_components` doubles per id.
    std::vector<double> sum_components(MPI_Comm comm, const std::vector<dem::ParticleId> &ids,
                                       const double *values, const std::size_t n_values,
                                       const int n_components)
    {
      internal::throw_on_any_rank<std::invalid_argument>(
          comm, n_values == ids.size() ? std::string()
                                       : "parallel::sum_by_id: " + std::to_string(ids.size()) +
                                             " ids for " + std::to_string(n_values) + " values");
      int rank = 0, size = 1;
      MPI_Comm_rank(comm, &rank);
      MPI_Comm_size(comm, &size);
      const int n = static_cast<int>(ids.size());
      std::vector<int> counts(size), displacements(size), value_counts(size),
          value_displacements(size);
      MPI_Gather(&n, 1, MPI_INT, counts.data(), 1, MPI_INT, 0, comm);
      std::size_t total = 0;
      if (rank == 0)
        for (int q = 0; q < size; ++q)
          {
            displacements[q] = static_cast<int>(total);
            value_counts[q] = counts[q] * n_components;
            value_displacements[q] = static_cast<int>(total) * n_components;
            total += static_cast<std::size_t>(counts[q]);
          }
      std::vector<dem::ParticleId> all_ids(total);
      std::vector<double> all_values(total * n_components);
      MPI_Gatherv(ids.data(), n, MPI_UINT64_T, all_ids.data(), counts.data(), displacements.data(),
                  MPI_UINT64_T, 0, comm);
      MPI_Gatherv(values, n * n_components, MPI_DOUBLE, all_values.data(), value_counts.data(),
                  value_displacements.data(), MPI_DOUBLE, 0, comm);
      // result, then a flag: 1 when an id occurred twice
      std::vector<double> result(n_components + 1, 0.0);
      if (rank == 0)
        {
          std::vector<std::size_t> order(total);
          std::iota(order.begin(), order.end(), std::size_t{0});
          std::sort(order.begin(), order.end(), [&](const std::size_t a, const std::size_t b) {
            return all_ids[a] < all_ids[b];
          });
          for (std::size_t k = 0; k < total; ++k)
            {
              if (k > 0 && all_ids[order[k]] == all_ids[order[k - 1]])
                result[n_components] = 1.0;
              for (int c = 0; c < n_components; ++c)
                result[c] += all_values[order[k] * n_components + c];
            }
        }
      MPI_Bcast(result.data(), n_components + 1, MPI_DOUBLE, 0, comm);
      if (result[n_components] != 0.0)
        throw std::invalid_argument("parallel::sum_by_id: a particle id occurs twice");
      result.pop_back();
      return result;
    }
  } // namespace

  double sum_by_id(MPI_Comm comm, const std::vector<dem::ParticleId> &ids,
                   const std::vector<double> &values)
  {
    return sum_components(comm, ids, values.data(), values.size(), 1)[0];
  }

  dem::Vec3 sum_by_id(MPI_Comm comm, const std::vector<dem::ParticleId> &ids,
                      const std::vector<dem::Vec3> &values)
  {
    static_assert(sizeof(dem::Vec3) == 3 * sizeof(double));
    const std::vector<double> s = sum_components(
        comm, ids, values.empty() ? nullptr : values.front().data(), values.size(), 3);
    return dem::Vec3(s[0], s[1], s[2]);
  }
} // namespace parallel
