#pragma once
/// @file
/// Elastic particle and wall materials, as LS-DYNA's `*MAT_ELASTIC` card gives them.

#include <string>

namespace dem
{
  /// An isotropic linear-elastic material: what `*MAT_ELASTIC` carries.
  struct Material
  {
    std::string name;            ///< for messages and output
    double young_modulus = 0.0;  ///< E [Pa], E > 0
    double poisson_ratio = 0.0;  ///< ν [-], -1 < ν < 0.5
    double density = 0.0;        ///< ρ [kg/m³], ρ > 0

    /// Compression (bulk) modulus κ = E / (3(1 − 2ν)) [Pa], as used in eq. (5).
    double bulk_modulus() const { return young_modulus / (3.0 * (1.0 - 2.0 * poisson_ratio)); }

    /// Shear modulus G = E / (2(1 + ν)) [Pa].
    double shear_modulus() const { return young_modulus / (2.0 * (1.0 + poisson_ratio)); }

    /// Throws InvalidParameter naming the field and its range. `needs_bulk_modulus` is true when the
    /// LS-DYNA law scales its stiffness with κ (NORMK > 0), which requires ν < 0.5 strictly.
    void validate(const bool needs_bulk_modulus) const;
  };
} // namespace dem
