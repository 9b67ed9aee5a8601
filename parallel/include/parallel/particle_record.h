#pragma once
/// @file
/// A particle packed into bytes for another rank, and the registry of per-particle data kept
/// outside dem::ParticleStore that travels with its particle (the stepper's contact histories).

#include <dem/core/types.h>
#include <dem/particles/particle_store.h>

#include <cstddef>
#include <cstring>
#include <span>
#include <type_traits>
#include <vector>

namespace parallel
{
  /**
   * Bytes of one particle's record: every array of dem::ParticleStore, in the order of its
   * declaration — position, velocity, angular velocity, force, torque (5 × 3 doubles), radius,
   * mass, inverse mass, inverse inertia (4 doubles), material (uint32), stable id (uint64):
   * 120 + 32 + 4 + 8 = 164 bytes, copied bit for bit.
   */
  inline constexpr std::size_t particle_record_bytes =
      5 * sizeof(dem::Vec3) + 4 * sizeof(double) + sizeof(unsigned int) + sizeof(dem::ParticleId);

  /// Bytes of a ghost's forward update: position, velocity and angular velocity (9 doubles).
  inline constexpr std::size_t ghost_update_bytes = 3 * sizeof(dem::Vec3);

  /// Bytes of a ghost's forward update with its loads: position, velocity, angular velocity,
  /// force and torque (15 doubles), what a stepper needs for the ghost's predicted velocities.
  inline constexpr std::size_t ghost_update_with_loads_bytes = 5 * sizeof(dem::Vec3);

  /// Appends the record of slot `i` of `p` to `out` (particle_record_bytes bytes).
  void pack_particle(const dem::ParticleStore &p, const dem::Index i, std::vector<std::byte> &out);

  /// Appends the particle of the record at `in` (particle_record_bytes bytes) to `p`, with the
  /// record's stable id. `p`'s own id counter is not advanced: a store that receives particles
  /// must not create new ones with ParticleStore::add (ids are global in a distributed run).
  void unpack_particle(const std::byte *in, dem::ParticleStore &p);

  /**
   * Per-particle data that lives outside dem::ParticleStore, indexed by the store's slots, and
   * that must move with its particle when the particle changes rank (e.g. the contact histories
   * of the stepper, keyed by the partner's stable id, or a measured work per particle).
   * Migration calls, in this order: pack() for every particle that leaves; select() with the slots
   * that stay; append() once per particle received, in the order they are appended to the store;
   * select() again with the final (id-sorted) order. A field may hold any number of bytes per
   * particle (also none).
   */
  class MigratedField
  {
  public:
    virtual ~MigratedField() = default;
    /// Appends the data of slot `slot` to `out`.
    virtual void pack(const dem::Index slot, std::vector<std::byte> &out) const = 0;
    /// Keeps the listed slots in that order (new slot k ← old slot keep[k]), as
    /// dem::ParticleStore::select().
    virtual void select(const std::vector<dem::Index> &keep) = 0;
    /// Appends one particle's data: exactly the bytes pack() wrote for it on the sending rank.
    virtual void append(std::span<const std::byte> bytes) = 0;
  };

  /// A MigratedField over a std::vector<T> of trivially copyable T, one entry per slot.
  template <class T> class VectorField : public MigratedField
  {
    static_assert(std::is_trivially_copyable_v<T>, "VectorField copies T as bytes");

  public:
    /// Migrates `data` (one entry per slot of the store it goes with; not owned).
    explicit VectorField(std::vector<T> &data) : data_(&data) {}

    void pack(const dem::Index slot, std::vector<std::byte> &out) const override
    {
      const std::size_t at = out.size();
      out.resize(at + sizeof(T));
      std::memcpy(out.data() + at, &(*data_)[slot], sizeof(T));
    }

    void select(const std::vector<dem::Index> &keep) override
    {
      std::vector<T> kept(keep.size());
      for (std::size_t k = 0; k < keep.size(); ++k)
        kept[k] = (*data_)[keep[k]];
      data_->swap(kept);
    }

    void append(std::span<const std::byte> bytes) override
    {
      T value;
      std::memcpy(&value, bytes.data(), sizeof(T));
      data_->push_back(value);
    }

  private:
    std::vector<T> *data_;
  };

  /**
   * The extra fields that travel with the particles, in the order they were added. Every rank must
   * add the same fields in the same order: a record carries, after its particle_record_bytes, each
   * field's bytes as (uint64 length, bytes) in that order.
   */
  class FieldRegistry
  {
  public:
    /// Adds a field (not owned; it must outlive the registry's use).
    void add(MigratedField &field) { fields_.push_back(&field); }
    /// The fields, in order.
    const std::vector<MigratedField *> &fields() const { return fields_; }

  private:
    std::vector<MigratedField *> fields_;
  };
} // namespace parallel
