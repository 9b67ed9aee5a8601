#include <parallel/ghosts.h>

#include "exchange.h"

#include <dem/core/error.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <numeric>
#include <stdexcept>
#include <string>

namespace parallel
{
  namespace
  {
    /**
     * Whether x lies in the closed box b farther than `reach` from each of its bounded faces,
     * fl((x − face)²) > fl(reach²). Then no other rank's box is within reach: the boxes of a
     * bisection do not overlap, so another box lies beyond a face of b along some axis k, its
     * e_k ≥ the distance to that face (rounding is monotone), and d² ≥ fl(e_k²) > fl(reach²):
     * the rule rejects it too. Such particles skip the Zoltan query.
     */
    bool deep_inside(const dem::Vec3 &x, const double reach, const Box &b)
    {
      if (!b.contains_closed(x))
        return false;
      const double reach2 = reach * reach;
      for (int k = 0; k < 3; ++k)
        {
          const double below = x[k] - b.lo[k], above = b.hi[k] - x[k];
          if ((std::isfinite(b.lo[k]) && !(below * below > reach2)) ||
              (std::isfinite(b.hi[k]) && !(above * above > reach2)))
            return false;
        }
      return true;
    }
  } // namespace

  void GhostLayer::build(const dem::ParticleStore &owned, const RcbDecomposition &decomposition,
                         const double h)
  {
    if (!(h >= 0.0) || !std::isfinite(h))
      throw dem::InvalidParameter("ghost cut-off h", h, "0 <= h < infinity [m]");
    if (!decomposition.computed())
      throw std::logic_error("parallel::GhostLayer::build: the decomposition has no cuts yet");
    comm_ = decomposition.communicator();
    size_ = decomposition.size();
    h_ = h;
    const int me = decomposition.rank();

    // destinations of each owned particle: the ranks whose box it reaches, d(x, box) ≤ r + h
    // (parallel::within_reach with the reach 0 + (r + h), the same bits as r + h)
    std::vector<std::vector<dem::Index>> slots(size_);
    const Box &own = decomposition.box(me);
    for (dem::Index i = 0; i < owned.n_particles(); ++i)
      {
        const dem::Vec3 &x = owned.position[i];
        if (deep_inside(x, owned.radius[i] + h, own))
          continue;
        for (const int q : decomposition.ranks_near(x, owned.radius[i] + h))
          if (q != me)
            slots[q].push_back(i);
      }

    send_slot_.clear();
    send_id_.clear();
    send_begin_.assign(size_ + 1, 0);
    std::vector<std::vector<std::byte>> send(size_);
    for (int q = 0; q < size_; ++q)
      {
        send_begin_[q] = send_slot_.size();
        send[q].reserve(slots[q].size() * particle_record_bytes);
        for (const dem::Index i : slots[q])
          {
            pack_particle(owned, i, send[q]);
            send_slot_.push_back(i);
            send_id_.push_back(owned.id[i]);
          }
      }
    send_begin_[size_] = send_slot_.size();

    const internal::Received received = internal::exchange(comm_, send);

    dem::ParticleStore arrived;
    std::vector<int> source;
    for (int q = 0; q < size_; ++q)
      {
        const std::size_t n = static_cast<std::size_t>(received.counts[q]) / particle_record_bytes;
        for (std::size_t k = 0; k < n; ++k)
          {
            unpack_particle(received.bytes.data() + received.displacements[q] +
                                k * particle_record_bytes,
                            arrived);
            source.push_back(q);
          }
      }
    // ascending id; ids are unique over the ranks, so the order does not depend on the senders
    std::vector<dem::Index> order(arrived.n_particles());
    std::iota(order.begin(), order.end(), dem::Index{0});
    std::sort(order.begin(), order.end(), [&](const dem::Index a, const dem::Index b) {
      return arrived.id[a] < arrived.id[b];
    });
    arrived.permute(order);
    received_to_ghost_.assign(order.size(), 0);
    owner_.resize(order.size());
    for (std::size_t g = 0; g < order.size(); ++g)
      {
        received_to_ghost_[order[g]] = static_cast<dem::Index>(g);
        owner_[g] = source[order[g]];
      }
    ghosts_ = std::move(arrived);
  }

  void GhostLayer::update(const dem::ParticleStore &owned, const bool with_loads)
  {
    if (comm_ == MPI_COMM_NULL)
      throw std::logic_error("parallel::GhostLayer::update before build()");
    std::string error;
    for (std::size_t k = 0; k < send_slot_.size() && error.empty(); ++k)
      if (send_slot_[k] >= owned.n_particles() || owned.id[send_slot_[k]] != send_id_[k])
        error = "parallel::GhostLayer::update: the owned particles changed slots since build() "
                "(particle id " +
                std::to_string(send_id_[k]) +
                "); rebuild the ghost layer after a migration or re-sort";
    internal::throw_on_any_rank<std::logic_error>(comm_, error);
    const std::size_t n_vectors = with_loads ? 5 : 3;
    const std::size_t bytes = n_vectors * sizeof(dem::Vec3);
    std::vector<std::vector<std::byte>> send(size_);
    for (int q = 0; q < size_; ++q)
      {
        send[q].resize((send_begin_[q + 1] - send_begin_[q]) * bytes);
        std::byte *at = send[q].data();
        for (std::size_t k = send_begin_[q]; k < send_begin_[q + 1]; ++k)
          {
            const dem::Index i = send_slot_[k];
            const dem::Vec3 *from[5] = {&owned.position[i], &owned.velocity[i],
                                        &owned.angular_velocity[i], &owned.force[i],
                                        &owned.torque[i]};
            for (std::size_t v = 0; v < n_vectors; ++v)
              {
                std::memcpy(at, from[v]->data(), sizeof(dem::Vec3));
                at += sizeof(dem::Vec3);
              }
          }
      }
    const internal::Received received = internal::exchange(comm_, send);
    if (received.bytes.size() != received_to_ghost_.size() * bytes)
      throw std::logic_error("parallel::GhostLayer::update: received " +
                             std::to_string(received.bytes.size()) + " bytes for " +
                             std::to_string(received_to_ghost_.size()) + " ghosts");
    const std::byte *at = received.bytes.data();
    for (const dem::Index g : received_to_ghost_)
      {
        dem::Vec3 *to[5] = {&ghosts_.position[g], &ghosts_.velocity[g],
                            &ghosts_.angular_velocity[g], &ghosts_.force[g], &ghosts_.torque[g]};
        for (std::size_t v = 0; v < n_vectors; ++v)
          {
            std::memcpy(to[v]->data(), at, sizeof(dem::Vec3));
            at += sizeof(dem::Vec3);
          }
      }
  }

  void GhostLayer::renumber(const std::vector<dem::Index> &new_to_old)
  {
    dem::Index n_old = 0;
    for (const dem::Index old : new_to_old)
      n_old = std::max(n_old, old + 1);
    std::vector<dem::Index> old_to_new(n_old, std::numeric_limits<dem::Index>::max());
    for (std::size_t k = 0; k < new_to_old.size(); ++k)
      old_to_new[new_to_old[k]] = static_cast<dem::Index>(k);
    for (dem::Index &slot : send_slot_)
      {
        if (slot >= n_old || old_to_new[slot] == std::numeric_limits<dem::Index>::max())
          throw std::logic_error("parallel::GhostLayer::renumber: slot " + std::to_string(slot) +
                                 " sent at build() has no new place");
        slot = old_to_new[slot];
      }
  }
} // namespace parallel
