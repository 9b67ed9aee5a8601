#include <dem/contact/interaction_coefficients.h>
#include <dem/contact/restitution.h>
#include <dem/core/error.h>
#include <dem/materials/material.h>

#include <cmath>
#include <limits>
#include <numbers>

namespace dem
{
  void InteractionParameters::validate(const NormalModel model, const char *context) const
  {
    const std::string c = std::string(context) + ": ";
    require_in_range(c + "NDAMP", ndamp, 0.0, 1.0, "0 <= NDAMP <= 1");
    require_in_range(c + "TDAMP", tdamp, 0.0, 1.0, "0 <= TDAMP <= 1");
    require_in_range(c + "FRIC", fric, 0.0, 1e6, "FRIC >= 0");
    require_in_range(c + "FRICR", fricr, 0.0, 1e6, "FRICR >= 0");
    if (model == NormalModel::linear_lsdyna)
      {
        if (!std::isfinite(normk) || normk == 0.0)
          throw InvalidParameter(c + "NORMK", normk,
                                 "NORMK != 0 (> 0: scale of eq. (5); < 0: |NORMK| = K_n in N/m)");
        if (!(sheark > 0.0 && sheark <= 1.0))
          throw InvalidParameter(c + "SHEARK", sheark, "0 < SHEARK <= 1");
      }
    else
      {
        if (!(restitution > 0.0 && restitution <= 1.0))
          throw InvalidParameter(c + "restitution", restitution, "0 < e <= 1");
      }
  }

  void CapillaryParameters::validate() const
  {
    if (!wet)
      return;
    require_in_range("CAP = 1: GAMMA", surface_tension, 1e-300, 1e300,
                     "GAMMA > 0 [N/m] (the liquid's surface tension)");
    require_in_range("CAP = 1: CAPVOL", volume_fraction, 1e-300, 0.1,
                     "0 < CAPVOL <= 0.1 (bridge volume over the smaller sphere's volume; the "
                     "pendular closed form holds for small bridges)");
    if (!(contact_angle >= 0.0 && contact_angle < 90.0))
      throw InvalidParameter("CAP = 1: CAPANG", contact_angle,
                             "0 <= CAPANG < 90 [deg] (a bridge attracts only for cos θ > 0)");
  }

  InteractionCoefficients make_coefficients(const ContactModel &model,
                                            const InteractionParameters &p, const Material &a,
                                            const Material *b)
  {
    InteractionCoefficients c;
    if (model.capillary.wet)
      {
        const CapillaryParameters &l = model.capillary;
        const double theta = l.contact_angle * std::numbers::pi / 180.0;
        c.capillary_force = 4.0 * std::numbers::pi * l.surface_tension * std::cos(theta);
        c.capillary_volume = 4.0 / 3.0 * std::numbers::pi * l.volume_fraction;
        c.capillary_rupture = (1.0 + 0.5 * theta) * std::cbrt(c.capillary_volume); // Lian et al.
      }
    c.fric = p.fric;
    c.fricr = p.fricr;
    c.rolling_damping = 2.0 * model.rolling_damping;
    c.normal_force_floor = model.sign == NormalForceSign::tensile_allowed
                             ? -std::numeric_limits<double>::infinity()
                             : 0.0;
    if (model.normal == NormalModel::linear_lsdyna)
      {
        c.normk = p.normk;
        c.kappa_i = a.bulk_modulus(); // κ = E/(3(1−2ν)), eq. (5)
        c.kappa_j = b ? b->bulk_modulus() : std::numeric_limits<double>::infinity();
        c.sheark = p.sheark;
        c.normal_damping = 2.0 * p.ndamp;     // eq. (7)
        c.tangential_damping = 2.0 * p.tdamp; // eq. (7)
      }
    else
      {
        const double ca = (1.0 - a.poisson_ratio * a.poisson_ratio) / a.young_modulus;
        const double cb = b ? (1.0 - b->poisson_ratio * b->poisson_ratio) / b->young_modulus : 0.0;
        c.e_star = 1.0 / (ca + cb);
        const double ga = 2.0 * (2.0 - a.poisson_ratio) * (1.0 + a.poisson_ratio) / a.young_modulus;
        const double gb =
          b ? 2.0 * (2.0 - b->poisson_ratio) * (1.0 + b->poisson_ratio) / b->young_modulus : 0.0;
        c.g_star = 1.0 / (ga + gb);
        const double d = tsuji_damping_coefficient(p.restitution, model.sign);
        c.normal_damping = d;
        // TDAMP > 0: a fraction of the critical damping of the Mindlin spring, eq. (7) with
        // k_t = 8G*√(R*d); TDAMP = 0: Tsuji's tangential dashpot with the normal γ(e)
        c.tangential_damping = p.tdamp > 0.0 ? 2.0 * p.tdamp : d;
      }
    return c;
  }

  std::vector<InteractionCoefficients> make_pair_table(const ContactModel &model,
                                                       const std::vector<Material> &materials)
  {
    const std::size_t n = materials.size();
    std::vector<InteractionCoefficients> t(n * n);
    for (std::size_t i = 0; i < n; ++i)
      for (std::size_t j = 0; j < n; ++j)
        t[i * n + j] = make_coefficients(model, model.particle, materials[i], &materials[j]);
    return t;
  }
} // namespace dem
