#include <parallel/particle_record.h>

namespace parallel
{
  // The record holds every array of dem::ParticleStore. A new array in the store changes its size
  // and stops the build here: add it to pack_particle(), unpack_particle() and
  // particle_record_bytes (and to the README's table) before changing this check.
  static_assert(sizeof(dem::ParticleStore) ==
                    11 * sizeof(std::vector<double>) + sizeof(dem::ParticleId),
                "dem::ParticleStore has changed: update parallel's particle record");
  static_assert(sizeof(dem::Vec3) == 3 * sizeof(double), "Vec3 must be 3 packed doubles");
  static_assert(particle_record_bytes == 164);

  namespace
  {
    template <class T> void put(std::byte *&at, const T &v)
    {
      std::memcpy(at, &v, sizeof(T));
      at += sizeof(T);
    }

    void put(std::byte *&at, const dem::Vec3 &v)
    {
      std::memcpy(at, v.data(), sizeof(dem::Vec3));
      at += sizeof(dem::Vec3);
    }

    template <class T> T take(const std::byte *&at)
    {
      T v;
      if constexpr (std::is_same_v<T, dem::Vec3>)
        std::memcpy(v.data(), at, sizeof(T));
      else
        std::memcpy(&v, at, sizeof(T));
      at += sizeof(T);
      return v;
    }
  } // namespace

  void pack_particle(const dem::ParticleStore &p, const dem::Index i, std::vector<std::byte> &out)
  {
    const std::size_t start = out.size();
    out.resize(start + particle_record_bytes);
    std::byte *at = out.data() + start;
    put(at, p.position[i]);
    put(at, p.velocity[i]);
    put(at, p.angular_velocity[i]);
    put(at, p.force[i]);
    put(at, p.torque[i]);
    put(at, p.radius[i]);
    put(at, p.mass[i]);
    put(at, p.inverse_mass[i]);
    put(at, p.inverse_inertia[i]);
    put(at, p.material[i]);
    put(at, p.id[i]);
  }

  void unpack_particle(const std::byte *in, dem::ParticleStore &p)
  {
    const std::byte *at = in;
    p.position.push_back(take<dem::Vec3>(at));
    p.velocity.push_back(take<dem::Vec3>(at));
    p.angular_velocity.push_back(take<dem::Vec3>(at));
    p.force.push_back(take<dem::Vec3>(at));
    p.torque.push_back(take<dem::Vec3>(at));
    p.radius.push_back(take<double>(at));
    p.mass.push_back(take<double>(at));
    p.inverse_mass.push_back(take<double>(at));
    p.inverse_inertia.push_back(take<double>(at));
    p.material.push_back(take<unsigned int>(at));
    p.id.push_back(take<dem::ParticleId>(at));
  }
} // namespace parallel
