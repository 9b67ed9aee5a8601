#include <parallel/migration.h>

#include "exchange.h"

#include <dem/core/error.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numeric>
#include <stdexcept>
#include <string>

namespace parallel
{
  namespace
  {
    /// Appends slot i's data of every field as (uint64 length, bytes).
    void pack_fields(const FieldRegistry &fields, const dem::Index i, std::vector<std::byte> &out,
                     std::vector<std::byte> &scratch)
    {
      for (const MigratedField *f : fields.fields())
        {
          scratch.clear();
          f->pack(i, scratch);
          const std::uint64_t n = scratch.size();
          const std::size_t at = out.size();
          out.resize(at + sizeof(n));
          std::memcpy(out.data() + at, &n, sizeof(n));
          out.insert(out.end(), scratch.begin(), scratch.end());
        }
    }

    [[noreturn]] void truncated(const std::size_t at)
    {
      throw std::runtime_error("parallel::migrate: a received record is cut short at byte " +
                               std::to_string(at) +
                               " (do all ranks register the same fields in the same order?)");
    }
  } // namespace

  MigrationCounts migrate(dem::ParticleStore &p, const RcbDecomposition &decomposition,
                          const FieldRegistry &fields)
  {
    const int me = decomposition.rank();
    const int size = decomposition.size();
    MigrationCounts counts;
    std::vector<std::vector<std::byte>> send(size);
    std::vector<dem::Index> kept;
    kept.reserve(p.n_particles());
    std::vector<std::byte> scratch;
    for (dem::Index i = 0; i < p.n_particles(); ++i)
      {
        const int owner = decomposition.owner(p.position[i]);
        if (owner == me)
          {
            kept.push_back(i);
            continue;
          }
        pack_particle(p, i, send[owner]);
        pack_fields(fields, i, send[owner], scratch);
        ++counts.sent;
      }

    const internal::Received received = internal::exchange(decomposition.communicator(), send);

    p.select(kept);
    for (MigratedField *f : fields.fields())
      f->select(kept);
    const std::vector<std::byte> &in = received.bytes;
    std::size_t at = 0;
    while (at < in.size())
      {
        if (at + particle_record_bytes > in.size())
          truncated(at);
        unpack_particle(in.data() + at, p);
        at += particle_record_bytes;
        for (MigratedField *f : fields.fields())
          {
            std::uint64_t n = 0;
            if (at + sizeof(n) > in.size())
              truncated(at);
            std::memcpy(&n, in.data() + at, sizeof(n));
            at += sizeof(n);
            if (n > in.size() - at)
              truncated(at);
            f->append(std::span<const std::byte>(in.data() + at, n));
            at += n;
          }
        ++counts.received;
      }

    // ascending stable ids (see the header for why)
    if (!std::is_sorted(p.id.begin(), p.id.end()))
      {
        std::vector<dem::Index> order(p.n_particles());
        std::iota(order.begin(), order.end(), dem::Index{0});
        std::sort(order.begin(), order.end(),
                  [&](const dem::Index a, const dem::Index b) { return p.id[a] < p.id[b]; });
        p.permute(order);
        for (MigratedField *f : fields.fields())
          f->select(order);
      }
    const auto twin = std::adjacent_find(p.id.begin(), p.id.end());
    if (twin != p.id.end())
      throw std::logic_error("parallel::migrate: particle id " + std::to_string(*twin) +
                             " is held twice on rank " + std::to_string(me) +
                             " (stable ids must be unique over all ranks)");
    return counts;
  }

  RebalanceResult rebalance_if_needed(dem::ParticleStore &p, const std::vector<double> &weights,
                                      const double threshold, RcbDecomposition &decomposition,
                                      const FieldRegistry &fields)
  {
    if (!(threshold >= 1.0) || !std::isfinite(threshold))
      throw dem::InvalidParameter("rebalance threshold (max work / mean work)", threshold,
                                  "1 <= threshold < infinity");
    std::string error;
    if (weights.size() != p.n_particles())
      error = "rebalance weights: one per particle is needed (" + std::to_string(weights.size()) +
              " for " + std::to_string(p.n_particles()) + " particles)";
    internal::throw_on_any_rank<std::invalid_argument>(decomposition.communicator(), error);
    RebalanceResult r;
    r.imbalance_before = imbalance(decomposition.communicator(), weights);
    if (decomposition.computed() && !(r.imbalance_before > threshold))
      return r;
    decomposition.compute(p.position, p.id, weights);
    r.rebalanced = true;
    r.migration = migrate(p, decomposition, fields);
    return r;
  }
} // namespace parallel
