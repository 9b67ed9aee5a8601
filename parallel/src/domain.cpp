#include <parallel/domain.h>
#include <parallel/migration.h>
#include <parallel/particle_record.h>

#include "exchange.h"

#include <dem/core/error.h>

#include <algorithm>
#include <cstdint>
#include <cstring>
#include <numeric>
#include <stdexcept>
#include <string>

namespace parallel
{
  namespace
  {
    /// Rows kept in the listed order (new row k ← old row keep[k]).
    dem::ParticleRows select_rows(const dem::ParticleRows &rows, const std::vector<dem::Index> &keep)
    {
      dem::ParticleRows kept;
      kept.start.assign(keep.size() + 1, 0);
      for (std::size_t k = 0; k < keep.size(); ++k)
        kept.start[k + 1] = kept.start[k] + rows.row(keep[k]).size();
      kept.data.resize(kept.start.back());
      for (std::size_t k = 0; k < keep.size(); ++k)
        {
          const std::span<const std::byte> row = rows.row(keep[k]);
          std::copy(row.begin(), row.end(), kept.data.begin() + kept.start[k]);
        }
      return kept;
    }

    /// The stepper's per-particle state as a field that migrates with its particle.
    class RowsField final : public MigratedField
    {
    public:
      explicit RowsField(dem::ParticleRows &rows) : rows_(&rows) {}
      void pack(const dem::Index slot, std::vector<std::byte> &out) const override
      {
        const std::span<const std::byte> row = rows_->row(slot);
        out.insert(out.end(), row.begin(), row.end());
      }
      void select(const std::vector<dem::Index> &keep) override
      {
        *rows_ = select_rows(*rows_, keep);
      }
      void append(std::span<const std::byte> bytes) override { rows_->append(bytes); }

    private:
      dem::ParticleRows *rows_;
    };
  } // namespace

  RcbDomain::RcbDomain(MPI_Comm comm, const DomainOptions &options)
    : comm_(comm), options_(options), rcb_(comm, options.rcb)
  {
    if (!(options.rebalance_threshold >= 1.0))
      throw dem::InvalidParameter("rebalance threshold", options.rebalance_threshold,
                                  "threshold >= 1 (max/mean work per rank)");
  }

  dem::Index RcbDomain::redistribute(dem::ParticleStore &p, dem::ParticleRows &rows,
                                     const std::vector<double> &work, const double cut_off,
                                     const bool whole_copy)
  {
    if (rows.n_rows() != std::size_t(p.n_particles()) || work.size() != rows.n_rows())
      throw std::invalid_argument("parallel::RcbDomain::redistribute: " +
                                  std::to_string(p.n_particles()) + " particles, " +
                                  std::to_string(rows.n_rows()) + " state rows, " +
                                  std::to_string(work.size()) + " work entries");
    std::vector<double> weights = work;
    if (whole_copy && size() > 1) // every rank holds everything: each keeps a share by slot
      {
        std::vector<dem::Index> keep;
        for (dem::Index k = static_cast<dem::Index>(rank()); k < p.n_particles();
             k += static_cast<dem::Index>(size()))
          keep.push_back(k);
        p.select(keep);
        rows = select_rows(rows, keep);
        std::vector<double> w(keep.size());
        for (std::size_t k = 0; k < keep.size(); ++k)
          w[k] = weights[keep[k]];
        weights.swap(w);
      }
    RowsField rows_field(rows);
    VectorField<double> weight_field(weights);
    FieldRegistry fields;
    fields.add(rows_field);
    fields.add(weight_field);
    const RebalanceResult r =
      rebalance_if_needed(p, weights, options_.rebalance_threshold, rcb_, fields);
    MigrationCounts moved = r.migration;
    if (!r.rebalanced)
      moved = migrate(p, rcb_, fields);
    ++counts_.redistributions;
    counts_.rebalances += r.rebalanced ? 1 : 0;
    counts_.sent += moved.sent;
    counts_.received += moved.received;
    counts_.last_imbalance = r.imbalance_before;

    ghosts_.build(p, rcb_, cut_off);
    const dem::Index n_owned = p.n_particles();
    const dem::ParticleStore &g = ghosts_.ghosts();
    std::vector<std::byte> record;
    for (dem::Index k = 0; k < g.n_particles(); ++k) // the full record, bit for bit
      {
        record.clear();
        pack_particle(g, k, record);
        unpack_particle(record.data(), p);
      }
    return n_owned;
  }

  void RcbDomain::renumber(const std::vector<dem::Index> &new_to_old)
  {
    ghosts_.renumber(new_to_old);
  }

  void RcbDomain::update_ghosts(dem::ParticleStore &p, const dem::Index n_owned)
  {
    ghosts_.update(p, true);
    const dem::ParticleStore &g = ghosts_.ghosts();
    if (std::size_t(n_owned) + g.n_particles() != std::size_t(p.n_particles()))
      throw std::logic_error("parallel::RcbDomain::update_ghosts: " +
                             std::to_string(p.n_particles() - n_owned) + " ghost slots for " +
                             std::to_string(g.n_particles()) + " ghosts");
    std::copy(g.position.begin(), g.position.end(), p.position.begin() + n_owned);
    std::copy(g.velocity.begin(), g.velocity.end(), p.velocity.begin() + n_owned);
    std::copy(g.angular_velocity.begin(), g.angular_velocity.end(),
              p.angular_velocity.begin() + n_owned);
    std::copy(g.force.begin(), g.force.end(), p.force.begin() + n_owned);
    std::copy(g.torque.begin(), g.torque.end(), p.torque.begin() + n_owned);
  }

  void RcbDomain::max_over_ranks(std::span<double> values)
  {
    if (values.empty())
      return;
    MPI_Allreduce(MPI_IN_PLACE, values.data(), static_cast<int>(values.size()), MPI_DOUBLE,
                  MPI_MAX, comm_);
  }

  void RcbDomain::sum_over_ranks(std::span<double> values)
  {
    if (values.empty() || size() == 1)
      return;
    const std::size_t n = values.size();
    std::vector<double> all(n * std::size_t(size()));
    MPI_Allgather(values.data(), static_cast<int>(n), MPI_DOUBLE, all.data(), static_cast<int>(n),
                  MPI_DOUBLE, comm_);
    for (std::size_t k = 0; k < n; ++k) // ((v_0 + v_1) + v_2) + …: the same bits everywhere
      {
        double sum = all[k];
        for (int q = 1; q < size(); ++q)
          sum += all[std::size_t(q) * n + k];
        values[k] = sum;
      }
  }

  namespace
  {
    /// Blocks of bytes of every rank, concatenated in rank order on `root` (empty elsewhere).
    std::vector<std::byte> gather_bytes(MPI_Comm comm, const std::vector<std::byte> &mine,
                                        const int root)
    {
      int me = 0, size = 1;
      MPI_Comm_rank(comm, &me);
      MPI_Comm_size(comm, &size);
      const int count = static_cast<int>(mine.size());
      std::vector<int> counts(size), displacements(size);
      MPI_Gather(&count, 1, MPI_INT, counts.data(), 1, MPI_INT, root, comm);
      std::vector<std::byte> all;
      if (me == root)
        {
          std::size_t total = 0;
          for (int q = 0; q < size; ++q)
            {
              displacements[q] = static_cast<int>(total);
              total += static_cast<std::size_t>(counts[q]);
            }
          all.resize(total);
        }
      MPI_Gatherv(mine.data(), count, MPI_BYTE, all.data(), counts.data(), displacements.data(),
                  MPI_BYTE, root, comm);
      return all;
    }

    /// The owned particles of every rank on `root`, in rank order, and the permutation that
    /// puts them in ascending id.
    dem::ParticleStore gather_in_rank_order(MPI_Comm comm, const dem::ParticleStore &p,
                                            const dem::Index n_owned, const int root,
                                            std::vector<dem::Index> &id_order)
    {
      std::vector<std::byte> mine;
      mine.reserve(std::size_t(n_owned) * particle_record_bytes);
      for (dem::Index i = 0; i < n_owned; ++i)
        pack_particle(p, i, mine);
      const std::vector<std::byte> all = gather_bytes(comm, mine, root);
      dem::ParticleStore out;
      for (std::size_t at = 0; at < all.size(); at += particle_record_bytes)
        unpack_particle(all.data() + at, out);
      id_order.resize(out.n_particles());
      std::iota(id_order.begin(), id_order.end(), dem::Index{0});
      std::sort(id_order.begin(), id_order.end(),
                [&](const dem::Index a, const dem::Index b) { return out.id[a] < out.id[b]; });
      return out;
    }
  } // namespace

  dem::ParticleStore gather_owned(MPI_Comm comm, const dem::ParticleStore &p,
                                  const dem::Index n_owned, const int root)
  {
    std::vector<dem::Index> order;
    dem::ParticleStore out = gather_in_rank_order(comm, p, n_owned, root, order);
    out.permute(order);
    return out;
  }

  GatheredParticles gather_owned(MPI_Comm comm, const dem::ParticleStore &p,
                                 const dem::Index n_owned, const dem::ParticleRows &rows,
                                 const int root)
  {
    if (rows.n_rows() != std::size_t(n_owned))
      throw std::invalid_argument("gather_owned: " + std::to_string(rows.n_rows()) +
                                  " rows for " + std::to_string(n_owned) + " owned particles");
    GatheredParticles g;
    std::vector<dem::Index> order;
    g.particles = gather_in_rank_order(comm, p, n_owned, root, order);
    // each row as its length (8 bytes) and its bytes
    std::vector<std::byte> mine;
    mine.reserve(rows.data.size() + 8 * rows.n_rows());
    for (std::size_t k = 0; k < rows.n_rows(); ++k)
      {
        const std::span<const std::byte> r = rows.row(k);
        const std::uint64_t length = r.size();
        const auto *l = reinterpret_cast<const std::byte *>(&length);
        mine.insert(mine.end(), l, l + sizeof length);
        mine.insert(mine.end(), r.begin(), r.end());
      }
    const std::vector<std::byte> all = gather_bytes(comm, mine, root);
    std::vector<std::pair<std::size_t, std::size_t>> spans; // (offset, length) in rank order
    for (std::size_t at = 0; at < all.size();)
      {
        std::uint64_t length = 0;
        std::memcpy(&length, all.data() + at, sizeof length);
        at += sizeof length;
        spans.emplace_back(at, std::size_t(length));
        at += length;
      }
    if (spans.size() != std::size_t(g.particles.n_particles()))
      throw std::logic_error("gather_owned: rows and particles of the ranks differ in number");
    for (const dem::Index k : order)
      g.rows.append(std::span<const std::byte>(all.data() + spans[k].first, spans[k].second));
    g.particles.permute(order);
    return g;
  }
} // namespace parallel
