#pragma once
/// @file
/// Per material pair coefficients derived once from materials and parameters, read by the
/// contact kernels. Nothing here is evaluated per contact except table look-ups.

#include <dem/contact/interaction_parameters.h>

#include <limits>
#include <vector>

namespace dem
{
  struct Material;

  /// Everything a contact kernel needs about one (material, material) or (material, wall) pairing.
  struct InteractionCoefficients
  {
    // linear LS-DYNA law, eq. (5)
    double normk = 0.0;      ///< NORMK as given (sign selects the branch of eq. 5)
    double kappa_i = 0.0;    ///< bulk modulus κ of the first partner [Pa]
    double kappa_j = 0.0;    ///< bulk modulus κ of the second partner [Pa]; unused for walls
    double sheark = 0.0;     ///< K_t / K_n
    // Hertz–Mindlin
    double e_star = 0.0;     ///< effective modulus E* = 1/((1−ν₁²)/E₁ + (1−ν₂²)/E₂) [Pa]
    double g_star = 0.0;     ///< effective shear modulus G* = 1/(2(2−ν₁)(1+ν₁)/E₁ + …) [Pa]
    // damping: D = coefficient · sqrt(m* k) for both laws
    double normal_damping = 0.0;     ///< 2·NDAMP (eq. 7) or γ(e) of tsuji_damping_coefficient()
    double tangential_damping = 0.0; ///< 2·TDAMP (eq. 7) or the same γ(e)
    // friction
    double fric = 0.0;       ///< μ, eq. (8)
    double fricr = 0.0;      ///< μ_r, eq. (9)
    double rolling_damping = 0.0; ///< 2·η_r: C_r = rolling_damping·√(I_r k_r) (rolling/epsd.h)
    // capillary bridge (CAP = 1, contact/cohesion/capillary.h); all 0 for dry contacts
    double capillary_force = 0.0;   ///< 4π γ cos θ [N/m]: times R* the force at touch
    double capillary_volume = 0.0;  ///< 4/3 π CAPVOL [-]: times r_min³ the bridge volume V
    double capillary_rupture = 0.0; ///< (1 + θ/2)(4/3 π CAPVOL)^{1/3} [-]: times r_min, D_rupt
    /// Lower bound of the total normal force: 0 (repulsive only) or −∞ (tensile allowed).
    double normal_force_floor = 0.0;
  };

  /// Builds the coefficients of one pairing. `second` is nullptr for a rigid wall.
  InteractionCoefficients make_coefficients(const ContactModel &model,
                                            const InteractionParameters &parameters,
                                            const Material &first, const Material *second);

  /// Square table of particle–particle coefficients indexed [a · n_materials + b].
  std::vector<InteractionCoefficients>
  make_pair_table(const ContactModel &model, const std::vector<Material> &materials);
} // namespace dem
