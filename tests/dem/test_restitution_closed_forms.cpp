// The closed forms of a single normal impact (dem/contact/restitution.h) and eq. (2) mass and
// inertia. The linear closed forms are also checked against an independent RK4 integration of the
// spring–dashpot ODE m d'' = −max(K d + D d', floor), D = 2ζ√(mK) (eq. 7), with the contact end
// located by interpolation, since the impact tests use them as their reference.
#include <dem/contact/restitution.h>
#include <dem/core/error.h>
#include <dem/materials/material.h>
#include <dem/particles/particle_store.h>

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <numbers>
#include <string>
#include <vector>

namespace
{
  using dem::NormalForceSign;
  constexpr double pi = std::numbers::pi;
  constexpr NormalForceSign both_signs[] = {NormalForceSign::repulsive_only,
                                            NormalForceSign::tensile_allowed};

  /// Impact of the linear spring–dashpot, d(0) = 0, d'(0) = v0, by RK4 with step 1e-4/ω.
  struct OdeImpact
  {
    double e, duration, max_overlap;
  };

  OdeImpact integrate_linear(const double k, const double m, const double z, const double v0,
                             const NormalForceSign sign)
  {
    const double d_coef = 2.0 * z * std::sqrt(m * k);
    const double h = std::sqrt(m / k) * 1e-4;
    const bool clip = sign == NormalForceSign::repulsive_only;
    // overlap x, overlap rate u; the contact lasts while x > 0 (and, clipped, while the force > 0)
    auto force = [&](const double x, const double u) { return k * x + d_coef * u; };
    auto acc = [&](const double x, const double u) {
      const double f = force(x, u);
      return -(clip ? std::max(f, 0.0) : f) / m;
    };
    double x = 0.0, u = v0, t = 0.0, x_max = 0.0;
    for (long n = 0; n < 100000000; ++n)
      {
        const double k1x = u, k1u = acc(x, u);
        const double k2x = u + 0.5 * h * k1u, k2u = acc(x + 0.5 * h * k1x, u + 0.5 * h * k1u);
        const double k3x = u + 0.5 * h * k2u, k3u = acc(x + 0.5 * h * k2x, u + 0.5 * h * k2u);
        const double k4x = u + h * k3u, k4u = acc(x + h * k3x, u + h * k3u);
        const double xn = x + h / 6.0 * (k1x + 2.0 * k2x + 2.0 * k3x + k4x);
        const double un = u + h / 6.0 * (k1u + 2.0 * k2u + 2.0 * k3u + k4u);
        // end of contact: the overlap (tensile) or the total force (repulsive) reaches zero
        const double g0 = clip ? force(x, u) : x, g1 = clip ? force(xn, un) : xn;
        if (n > 0 && g1 <= 0.0)
          {
            const double s = g0 / (g0 - g1); // linear interpolation, O(h²)
            return {-(u + s * (un - u)) / v0, t + s * h, x_max};
          }
        x = xn;
        u = un;
        t += h;
        x_max = std::max(x_max, x); // sampling error ~ (ωh)²/8 = 1e-9 relative
      }
    return {std::numeric_limits<double>::quiet_NaN(), 0.0, 0.0};
  }
} // namespace

// Physics: e(ζ = 0) = 1 for both conventions (an undamped spring returns all energy); exact.
TEST(RestitutionLinear, UndampedIsElastic)
{
  for (const NormalForceSign sign : both_signs)
    EXPECT_EQ(dem::restitution_linear(0.0, sign), 1.0);
}

// Physics: tensile_allowed e = exp(−πζ/√(1−ζ²)), the damped half period; 1e-14 relative, and
// e(1) = 0.
TEST(RestitutionLinear, TensileIsTheHalfPeriodForm)
{
  for (double z = 0.0; z < 0.999; z += 0.037)
    EXPECT_NEAR(dem::restitution_linear(z, NormalForceSign::tensile_allowed),
                std::exp(-pi * z / std::sqrt(1 - z * z)),
                1e-14 * std::exp(-pi * z / std::sqrt(1 - z * z)))
      << "z = " << z;
  EXPECT_EQ(dem::restitution_linear(1.0, NormalForceSign::tensile_allowed), 0.0);
}

// Physics: critical damping, repulsive_only e(1) = e⁻² (the end phase φ → 2√(1−ζ²), so
// e = exp(−ζφ/√(1−ζ²)) → e⁻²), tensile_allowed e(1) = 0; exact at ζ = 1 and continuous into it
// (ζ = 1 − 1e-8 within 1e-6).
TEST(RestitutionLinear, RepulsiveCriticalDampingIsExpMinusTwo)
{
  EXPECT_DOUBLE_EQ(dem::restitution_linear(1.0, NormalForceSign::repulsive_only), std::exp(-2.0));
  EXPECT_NEAR(dem::restitution_linear(1.0 - 1e-8, NormalForceSign::repulsive_only),
              std::exp(-2.0), 1e-6);
  EXPECT_NEAR(dem::restitution_linear(1.0 - 1e-8, NormalForceSign::tensile_allowed), 0.0, 1e-6);
}

// Physics: the repulsive_only end phase atan2(2ζ√(1−ζ²), 2ζ²−1) passes π/2 at ζ = 1/√2 without a
// jump: e on both sides within 1e-8 (step 1e-9 in ζ) of each other and of the centre value.
TEST(RestitutionLinear, ContinuousAcrossOneOverSqrtTwo)
{
  const double zc = 1.0 / std::sqrt(2.0);
  const auto sign = NormalForceSign::repulsive_only;
  const double e_c = dem::restitution_linear(zc, sign);
  EXPECT_NEAR(dem::restitution_linear(zc - 1e-9, sign), e_c, 1e-8);
  EXPECT_NEAR(dem::restitution_linear(zc + 1e-9, sign), e_c, 1e-8);
  // at ζ = 1/√2 the phase is exactly π/2: e = exp(−(π/2)·ζ/√(1−ζ²)) = exp(−π/2)
  EXPECT_NEAR(e_c, std::exp(-pi / 2.0), 1e-14);
}

// Physics: more damping dissipates more: e strictly decreasing in ζ on [0, 1] for both
// conventions (grid of 10⁴ points), and clipping never lowers e (repulsive ≥ tensile).
TEST(RestitutionLinear, MonotonicInDamping)
{
  for (const NormalForceSign sign : both_signs)
    {
      double previous = dem::restitution_linear(0.0, sign);
      for (int k = 1; k <= 10000; ++k)
        {
          const double z = k / 10000.0;
          const double e = dem::restitution_linear(z, sign);
          EXPECT_LT(e, previous) << "z = " << z;
          previous = e;
        }
    }
  for (double z = 0.0; z <= 1.0; z += 0.01)
    EXPECT_GE(dem::restitution_linear(z, NormalForceSign::repulsive_only),
              dem::restitution_linear(z, NormalForceSign::tensile_allowed));
}

// Physics: ndamp_for_restitution() inverts restitution_linear(): e(ζ(e)) = e within 1e-12 for
// e on a grid of the reachable range, and ζ(e(ζ)) = ζ within 1e-12 for ζ = 0, 0.05, …, 0.95,
// 0.99, 0.999, 1 (ζ = 1 ↔ e = 0 tensile / e⁻² repulsive), both conventions.
TEST(RestitutionLinear, NdampForRestitutionInverts)
{
  for (const NormalForceSign sign : both_signs)
    {
      const double e_min = sign == NormalForceSign::repulsive_only ? std::exp(-2.0) : 0.0;
      for (int k = 0; k <= 200; ++k)
        {
          const double e = e_min + (1.0 - e_min) * k / 200.0;
          const double z = dem::ndamp_for_restitution(e, sign);
          EXPECT_GE(z, 0.0);
          EXPECT_LE(z, 1.0);
          EXPECT_NEAR(dem::restitution_linear(z, sign), e, 1e-12) << "e = " << e;
        }
      std::vector<double> zs{0.99, 0.999, 1.0};
      for (int k = 0; k <= 19; ++k)
        zs.push_back(0.05 * k);
      for (const double z : zs)
        EXPECT_NEAR(dem::ndamp_for_restitution(dem::restitution_linear(z, sign), sign), z, 1e-12)
          << "z = " << z;
    }
}

// Physics: a restitution outside what the law can reach is refused with dem::InvalidParameter:
// e > 1, e < 0, and e < e⁻² for repulsive_only.
TEST(RestitutionLinear, UnreachableRestitutionThrows)
{
  for (const NormalForceSign sign : both_signs)
    {
      EXPECT_THROW(dem::ndamp_for_restitution(1.5, sign), dem::InvalidParameter);
      EXPECT_THROW(dem::ndamp_for_restitution(-0.1, sign), dem::InvalidParameter);
      EXPECT_THROW(dem::ndamp_for_restitution(std::nan(""), sign), dem::InvalidParameter);
    }
  EXPECT_THROW(dem::ndamp_for_restitution(0.1, NormalForceSign::repulsive_only),
               dem::InvalidParameter);
  EXPECT_THROW(dem::ndamp_for_restitution(0.0, NormalForceSign::repulsive_only),
               dem::InvalidParameter);
  EXPECT_NO_THROW(dem::ndamp_for_restitution(0.1, NormalForceSign::tensile_allowed));
  EXPECT_NEAR(dem::ndamp_for_restitution(0.0, NormalForceSign::tensile_allowed), 1.0, 1e-12);
  try
    {
      dem::ndamp_for_restitution(0.1, NormalForceSign::repulsive_only);
    }
  catch (const dem::InvalidParameter &ex)
    {
      EXPECT_NE(std::string(ex.what()).find("restitution"), std::string::npos) << ex.what();
    }
}

// Physics: restitution, contact duration and largest overlap of the linear closed forms equal an
// independent RK4 integration of m d'' = −max(K d + D d', floor) (step 1e-4/ω, contact end and
// maximum interpolated); tolerance 1e-6 relative for e and duration, 1e-7 for the overlap.
TEST(RestitutionLinear, ClosedFormsMatchOdeIntegration)
{
  const double k = 1000.0, m = 0.0104719755, v0 = 0.1;
  for (const NormalForceSign sign : both_signs)
    for (const double z : {0.0, 0.1, 0.3, 0.5, 0.7, 0.9})
      {
        const OdeImpact ode = integrate_linear(k, m, z, v0, sign);
        const double e = dem::restitution_linear(z, sign);
        const double t = dem::contact_duration_linear(k, m, z, sign);
        const double d = dem::max_overlap_linear(k, m, z, v0);
        EXPECT_NEAR(ode.e, e, 1e-6 * e) << "z = " << z;
        EXPECT_NEAR(ode.duration, t, 1e-6 * t) << "z = " << z;
        EXPECT_NEAR(ode.max_overlap, d, 1e-7 * d) << "z = " << z;
      }
  // undamped: t_c = π√(m/K), d_max = v₀√(m/K)
  EXPECT_NEAR(dem::contact_duration_linear(k, m, 0.0, NormalForceSign::tensile_allowed),
              pi * std::sqrt(m / k), 1e-15);
  EXPECT_NEAR(dem::max_overlap_linear(k, m, 0.0, v0), v0 * std::sqrt(m / k), 1e-17);
}

// Physics: undamped Hertz impact, energy balance ½m*v₀² = 8/15 E*√R* d_max^{5/2} and
// t_c = 2·I·d_max/v₀ with I = ∫₀¹ dx/√(1−x^{5/2}) = 1.47164 (midpoint rule with the endpoint
// singularity removed by x = 1 − s², 1e-6); both 1e-12 / 1e-6 relative.
TEST(RestitutionHertz, ClosedForms)
{
  const double e_star = 1.1e7, r = 0.01, m = 0.0104719755, v0 = 0.3;
  const double d = dem::max_overlap_hertz(e_star, r, m, v0);
  EXPECT_NEAR(8.0 / 15.0 * e_star * std::sqrt(r) * std::pow(d, 2.5), 0.5 * m * v0 * v0,
              1e-12 * 0.5 * m * v0 * v0);
  // I with x = 1 − s²: dx = 2s ds, 1 − x^{5/2} ≈ (5/2)s² near s = 0, so the integrand is regular
  double integral = 0.0;
  const int n = 200000;
  for (int i = 0; i < n; ++i)
    {
      const double s = (i + 0.5) / n, x = 1.0 - s * s;
      integral += 2.0 * s / std::sqrt(1.0 - std::pow(x, 2.5)) / n;
    }
  EXPECT_NEAR(integral, 1.47164, 1e-5);
  EXPECT_NEAR(dem::contact_duration_hertz(e_star, r, m, v0), 2.0 * integral * d / v0,
              1e-6 * 2.0 * integral * d / v0);
}

// Physics: Tsuji β = ln e/√(ln²e + π²): 0 for e = 1, negative below, → −1 as e → 0; 1e-15.
TEST(RestitutionHertz, TsujiBeta)
{
  EXPECT_EQ(dem::tsuji_beta(1.0), 0.0);
  for (const double e : {0.1, 0.5, 0.8, 0.99})
    EXPECT_NEAR(dem::tsuji_beta(e), std::log(e) / std::hypot(std::log(e), pi), 1e-15);
  EXPECT_LT(dem::tsuji_beta(1e-300), -0.99);
  EXPECT_THROW(dem::tsuji_beta(0.0), dem::InvalidParameter);
  EXPECT_THROW(dem::tsuji_beta(1.2), dem::InvalidParameter);
}

// Physics: eq. (2), M = 4/3 π r³ ρ and I = 2/5 M r² = 8/15 π r⁵ ρ, for both LS-DYNA sphere
// elements (MassConvention::density and ::volume), 1e-14 relative.
TEST(MassAndInertia, EquationTwoForBothConventions)
{
  const dem::Material m{"steel", 2e11, 0.3, 7850.0};
  for (const dem::MassConvention convention :
       {dem::MassConvention::density, dem::MassConvention::volume})
    for (const double r : {1e-4, 0.01, 0.37, 5.0})
      {
        dem::ParticleStore p;
        const auto i = p.add(dem::Vec3(1, 2, 3), r, 0, m, convention);
        const double mass = 4.0 / 3.0 * pi * r * r * r * m.density;
        const double inertia = 8.0 / 15.0 * pi * std::pow(r, 5) * m.density;
        EXPECT_NEAR(p.mass[i], mass, 1e-14 * mass);
        EXPECT_NEAR(p.inverse_mass[i], 1.0 / mass, 1e-14 / mass);
        EXPECT_NEAR(1.0 / p.inverse_inertia[i], inertia, 1e-14 * inertia);
        EXPECT_NEAR(1.0 / p.inverse_inertia[i], 0.4 * p.mass[i] * r * r, 1e-14 * inertia);
        EXPECT_EQ(p.radius[i], r);
      }
}
