#include <dem/core/error.h>
#include <dem/materials/material.h>
#include <dem/particles/particle_store.h>

#include <cmath>
#include <numbers>

namespace dem
{
  Index ParticleStore::add(const Vec3 &x, const double r, const unsigned int material_index,
                           const Material &m, const MassConvention convention, const Vec3 &v,
                           const Vec3 &w)
  {
    if (!(r > 0.0) || !std::isfinite(r))
      throw InvalidParameter("radius of particle " + std::to_string(next_id_), r, "r > 0 [m]");
    if (!x.allFinite() || !v.allFinite() || !w.allFinite())
      throw InvalidParameter("particle " + std::to_string(next_id_),
                             "position and velocity must be finite");
    if (!(m.density > 0.0))
      throw InvalidParameter("material '" + m.name + "': RO", m.density, "RO > 0 [kg/m^3]");
    constexpr double pi = std::numbers::pi;
    // eq. (2): M = 4/3 π r³ ρ, I = 2/5 M r² = 8/15 π r⁵ ρ
    double mass_value, inertia_value;
    if (convention == MassConvention::volume)
      {
        // _VOLUME: unit-density values, scaled by the material density
        const double unit_mass = 4.0 / 3.0 * pi * r * r * r;
        const double unit_inertia = 8.0 / 15.0 * pi * std::pow(r, 5);
        mass_value = unit_mass * m.density;
        inertia_value = unit_inertia * m.density;
      }
    else
      {
        mass_value = 4.0 / 3.0 * pi * r * r * r * m.density;
        inertia_value = 0.4 * mass_value * r * r;
      }
    position.push_back(x);
    velocity.push_back(v);
    angular_velocity.push_back(w);
    force.push_back(Vec3::Zero());
    torque.push_back(Vec3::Zero());
    radius.push_back(r);
    mass.push_back(mass_value);
    inverse_mass.push_back(1.0 / mass_value);
    inverse_inertia.push_back(1.0 / inertia_value);
    material.push_back(material_index);
    id.push_back(next_id_++);
    return n_particles() - 1;
  }

  void ParticleStore::fix(const Index slot)
  {
    inverse_mass.at(slot) = 0.0;
    inverse_inertia.at(slot) = 0.0;
    velocity[slot].setZero();
    angular_velocity[slot].setZero();
  }

  namespace
  {
    template <class T>
    void apply(std::vector<T> &a, const std::vector<Index> &p)
    {
      std::vector<T> b(p.size());
      for (std::size_t k = 0; k < p.size(); ++k)
        b[k] = a[p[k]];
      a.swap(b);
    }
  } // namespace

  void ParticleStore::permute(const std::vector<Index> &p) { select(p); }

  void ParticleStore::select(const std::vector<Index> &p)
  {
    apply(position, p);
    apply(velocity, p);
    apply(angular_velocity, p);
    apply(force, p);
    apply(torque, p);
    apply(radius, p);
    apply(mass, p);
    apply(inverse_mass, p);
    apply(inverse_inertia, p);
    apply(material, p);
    apply(id, p);
  }

  Index ParticleStore::slot_of(const ParticleId stable_id) const
  {
    for (Index i = 0; i < n_particles(); ++i)
      if (id[i] == stable_id)
        return i;
    throw InvalidParameter("particle id", static_cast<double>(stable_id), "an existing id");
  }

  double ParticleStore::kinetic_energy() const
  {
    double e = 0.0;
    for (Index i = 0; i < n_particles(); ++i)
      {
        if (inverse_mass[i] == 0.0)
          continue;
        e += 0.5 * mass[i] * velocity[i].squaredNorm() +
             0.5 / inverse_inertia[i] * angular_velocity[i].squaredNorm();
      }
    return e;
  }

  Vec3 ParticleStore::linear_momentum() const
  {
    Vec3 p = Vec3::Zero();
    for (Index i = 0; i < n_particles(); ++i)
      if (inverse_mass[i] != 0.0)
        p += mass[i] * velocity[i];
    return p;
  }
} // namespace dem
