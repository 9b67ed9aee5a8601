#include <dem/contact/interaction_coefficients.h>
#include <dem/contact/normal/linear_lsdyna.h>
#include <dem/contact/restitution.h>
#include <dem/core/error.h>
#include <dem/system/system.h>
#include <dem/system/time_step.h>

#include <cmath>
#include <limits>
#include <numbers>
#include <sstream>

namespace dem
{
  namespace
  {
    struct RadiusRange
    {
      double movable_min = std::numeric_limits<double>::infinity();
      double movable_max = 0.0;
      double all_min = std::numeric_limits<double>::infinity();
      double all_max = 0.0;
      bool has_fixed = false;
    };

    double sphere_mass(const double r, const double rho)
    {
      return 4.0 / 3.0 * std::numbers::pi * r * r * r * rho; // eq. (2)
    }
  } // namespace

  CriticalTimeStep critical_time_step(const System &s)
  {
    const ParticleStore &p = s.particles;
    if (p.n_particles() == 0)
      throw InvalidParameter("particles", "the scene has no particles");
    const std::size_t n_mat = s.materials.size();
    std::vector<RadiusRange> range(n_mat);
    for (Index i = 0; i < p.n_particles(); ++i)
      {
        RadiusRange &g = range.at(p.material[i]);
        const double r = p.radius[i];
        g.all_min = std::min(g.all_min, r);
        g.all_max = std::max(g.all_max, r);
        if (p.inverse_mass[i] == 0.0)
          g.has_fixed = true;
        else
          {
            g.movable_min = std::min(g.movable_min, r);
            g.movable_max = std::max(g.movable_max, r);
          }
      }

    CriticalTimeStep result;
    result.limit = std::numeric_limits<double>::infinity();

    if (s.contact.normal == NormalModel::hertz)
      {
        for (std::size_t a = 0; a < n_mat; ++a)
          {
            if (!(range[a].movable_max > 0.0))
              continue;
            const Material &m = s.materials[a];
            const double r = range[a].movable_min;
            const double t = std::numbers::pi * r * std::sqrt(m.density / m.shear_modulus()) /
                             (0.1631 * m.poisson_ratio + 0.8766); // Rayleigh time
            if (t < result.limit)
              {
                result.limit = t;
                std::ostringstream d;
                d << "Rayleigh time of material '" << m.name << "' at r = " << r << " m";
                result.governing = d.str();
              }
          }
        return result;
      }

    // linear law: the stiffest oscillator over every pairing present
    auto consider = [&](const double k, const double m_eff, const double z,
                        const std::string &what) {
      const double omega = std::sqrt(k / m_eff);
      const double t = 2.0 / omega * (std::sqrt(1.0 + z * z) - z);
      if (t < result.limit)
        {
          result.limit = t;
          result.contact_duration =
            z < 1.0 ? contact_duration_linear(k, m_eff, z, s.contact.sign)
                    : std::numeric_limits<double>::infinity();
          std::ostringstream d;
          d << what << ": K_n = " << k << " N/m, m* = " << m_eff << " kg, NDAMP = " << z;
          result.governing = d.str();
        }
    };
    const auto table = make_pair_table(s.contact, s.materials);
    for (std::size_t a = 0; a < n_mat; ++a)
      {
        if (!(range[a].movable_max > 0.0))
          continue;
        const double rho_a = s.materials[a].density;
        for (const double ra : {range[a].movable_min, range[a].movable_max})
          {
            const double ma = sphere_mass(ra, rho_a);
            for (std::size_t b = 0; b < n_mat; ++b)
              {
                if (!(range[b].all_max > 0.0))
                  continue;
                const InteractionCoefficients &c = table[a * n_mat + b];
                for (const double rb : {range[b].all_min, range[b].all_max})
                  {
                    const double k = contact::normal::LinearLsDyna::pair_parameter(c, ra, rb);
                    const double mb = sphere_mass(rb, s.materials[b].density);
                    std::ostringstream w;
                    w << "particle pair '" << s.materials[a].name << "' r = " << ra << " m / '"
                      << s.materials[b].name << "' r = " << rb << " m";
                    consider(k, ma * mb / (ma + mb), s.contact.particle.ndamp, w.str());
                    if (range[b].has_fixed)
                      consider(k, ma, s.contact.particle.ndamp, w.str() + " (fixed)");
                  }
              }
            for (unsigned int wi = 0; wi < s.walls.n_walls(); ++wi)
              {
                const WallCommon &wall = s.walls.common(wi);
                const InteractionCoefficients c =
                  make_coefficients(s.contact, wall.coupling, s.materials[a], nullptr);
                const double k = contact::normal::LinearLsDyna::wall_parameter(c, ra, ra);
                std::ostringstream w;
                w << "wall '" << wall.name << "' / '" << s.materials[a].name << "' r = " << ra
                  << " m";
                consider(k, ma, wall.coupling.ndamp, w.str());
              }
          }
      }
    if (!std::isfinite(result.limit))
      throw InvalidParameter("particles", "the scene has no movable particle");
    return result;
  }
} // namespace dem
