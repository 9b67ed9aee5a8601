/// @file
/// Selective mass scaling of thin solids (ThicknessMassScaling) against what it must and must
/// not change: the stable step grows by √(1+β) while the through-thickness modes govern and never
/// by more; a uniform motion keeps its mass (free fall is exact); the string mode of a
/// pretensioned strip and the axial mode of a bar keep their frequencies; the energy balance,
/// with reactions, closes when a column is partly held.

#include "solid_fixtures.h"

#include <dem/core/error.h>

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <numbers>

using namespace fem_plugin;
using fem_plugin::testing::box;

namespace
{
  constexpr double pi = std::numbers::pi;

  /// A thin Q2 strip one cell thick along z: 1 m × 0.05 m × 5 mm, 40 cells along x.
  SolidParameters strip(const double beta)
  {
    SolidParameters p = box({1.0, 0.05, 0.005}, {40, 1, 1}, 2, 1e7, 0.0, 1100.0);
    p.thickness_mass_scaling = {dem::Vec3(0, 0, 1), beta};
    return p;
  }

  /// First transverse frequency of the strip pretensioned by S₀_xx (St. Venant–Kirchhoff), its
  /// ends held in x and z, from the zero crossings of the mid-span deflection.
  double string_frequency(const double beta, unsigned int &n_steps)
  {
    constexpr double s0 = 1e6;
    SolidParameters p = strip(beta);
    p.materials[0].law = ElasticLaw::st_venant_kirchhoff;
    p.materials[0].initial_stress[0] = s0;
    p.dirichlet = {{0, DirichletKind::fixed, {true, false, true}, {}},
                   {1, DirichletKind::fixed, {true, false, true}, {}}};
    p.initial_velocity = [](const dem::Vec3 &X) {
      return dem::Vec3(0, 0, 1e-3 * std::sin(pi * X[0]));
    };
    ExplicitSolid s(p, MPI_COMM_SELF);
    const double omega_string = pi * std::sqrt(s0 / 1100.0);
    return fem_plugin::testing::frequency_from_zero_crossings(
      s, 2.2 * 2 * pi / omega_string,
      [](const ExplicitSolid &solid) { return solid.displacement_at({0.5, 0.025, 0.0025}).z(); },
      3, &n_steps);
  }
} // namespace

// M* ≤ (1+β) M, so ω*² ≥ ω²/(1+β): the step grows by √(1+β) at most, and by exactly that while
// the top mode is a relative (through-thickness) one, whose M-weighted column mean is zero so
// that M* x = (1+β) M x. The strip's top modes are its 5 mm thickness modes (in-plane node
// spacing 12.5 mm): measured ×2.0000 at β = 3 and ×4 at β = 15. Tolerances: the bound to 1e-9
// (Lanczos converges to 1e-10), ≥ 0.99 √(1+β) at β = 3; the unscaled figure is the plain solid's.
TEST(ThicknessMassScaling, StableStepGrowsBySqrtOnePlusBetaAtMost)
{
  const StableStep plain = ExplicitSolid(strip(0.0), MPI_COMM_SELF).stable_step();
  EXPECT_EQ(plain.unscaled_limit, 0.0);
  for (const double beta : {3.0, 15.0, 100.0})
    {
      const StableStep scaled = ExplicitSolid(strip(beta), MPI_COMM_SELF).stable_step();
      const double gain = scaled.limit / plain.limit;
      std::printf("beta = %5.1f: stable step %.4e s against %.4e s (x%.4f, sqrt(1+beta) = %.4f)\n",
                  beta, scaled.limit, plain.limit, gain, std::sqrt(1 + beta));
      EXPECT_NEAR(scaled.unscaled_limit, plain.limit, 1e-9 * plain.limit);
      EXPECT_LE(gain, std::sqrt(1 + beta) * (1 + 1e-9));
      if (beta == 3.0)
        EXPECT_GE(gain, 0.99 * std::sqrt(1 + beta));
      else
        EXPECT_GT(gain, 2.0); // somewhere the in-plane modes take over, never below β = 3's
    }
}

// Free fall of a free strip: every column moves as one, so M* a = M b gives a = b exactly and
// u = ½ b t², v = b t at every node to round-off (1e-12 relative); the kinetic energy is that of
// the whole mass ρV (the scaling adds none to a uniform motion).
TEST(ThicknessMassScaling, UniformMotionKeepsItsMass)
{
  SolidParameters p = strip(7.0);
  p.body_acceleration = dem::Vec3(0.3, 0, -9.81);
  ExplicitSolid s(p, MPI_COMM_SELF);
  for (int n = 0; n < 50; ++n)
    s.step();
  const double t = s.time();
  const dem::Vec3 expected = 0.5 * p.body_acceleration * t * t;
  for (const dem::Vec3 &X : {dem::Vec3(0, 0, 0), dem::Vec3(0.37, 0.05, 0.0025),
                             dem::Vec3(1.0, 0.02, 0.005)})
    EXPECT_LT((s.displacement_at(X) - expected).norm(), 1e-12 * expected.norm());
  const double mass = 1100.0 * 1.0 * 0.05 * 0.005;
  const double kinetic = 0.5 * mass * (p.body_acceleration * t).squaredNorm();
  EXPECT_NEAR(s.energies().kinetic, kinetic, 1e-12 * kinetic);
}

// The string mode of a pretensioned strip is a column-mean motion up to the rotation of its
// normals, whose rotary inertia is (k h)²/12 = 2e-5 of the translational one (k = π/m,
// h = 5 mm): ×16 at β = 15 moves ω by about −½·15·2e-5 ≈ −1.5e-4 of it at most (only the
// bending share of the mode feels it). Measured: see the printout. Tolerance 3e-4 against the
// unscaled strip, which the test PretensionedStripVibratesAsAString checks against the closed
// form; and β = 15 takes at least 3.5× fewer steps.
TEST(ThicknessMassScaling, StringModeOfAPretensionedStripIsUnchanged)
{
  unsigned int steps_plain = 0, steps_scaled = 0;
  const double plain = string_frequency(0.0, steps_plain);
  const double scaled = string_frequency(15.0, steps_scaled);
  std::printf("string mode: omega = %.6f rad/s unscaled (%u steps), %.6f at beta = 15 (%u "
              "steps): %+.2e\n",
              plain, steps_plain, scaled, steps_scaled, scaled / plain - 1);
  EXPECT_NEAR(scaled / plain, 1.0, 3e-4);
  EXPECT_GT(double(steps_plain) / steps_scaled, 3.5);
}

// The axial mode of a fixed-free bar (ν = 0: 1-D theory exact, ω₁ = πc/2L) moves every column
// as one: the scaling along z leaves it alone. The bar is 1 m × 0.05 m × 0.05 m, 20 Q2 cells by
// 1 by 1. Tolerance 1e-3 of the closed form, as the unscaled bar's test.
TEST(ThicknessMassScaling, AxialModeOfABarIsUnchanged)
{
  constexpr double L = 1.0, E = 1e8, rho = 1000.0;
  SolidParameters p = box({L, 0.05, 0.05}, {20, 1, 1}, 2, E, 0.0, rho);
  p.dirichlet = {{0, DirichletKind::fixed, {true, true, true}, {}}};
  p.thickness_mass_scaling = {dem::Vec3(0, 0, 2), 7.0};
  p.initial_velocity = [](const dem::Vec3 &X) {
    return dem::Vec3(1e-3 * std::sin(pi * X[0] / 2), 0, 0);
  };
  ExplicitSolid bar(p, MPI_COMM_SELF);
  const double omega = pi * std::sqrt(E / rho) / (2 * L);
  const double measured = fem_plugin::testing::frequency_from_zero_crossings(
    bar, 3.2 * 2 * pi / omega,
    [](const ExplicitSolid &s) { return s.mean_boundary_displacement(1).x(); }, 5);
  std::printf("axial mode at beta = 7: omega = %.6f rad/s, closed form %.6f (%+.2e)\n", measured,
              omega, measured / omega - 1);
  EXPECT_NEAR(measured / omega, 1.0, 1e-3);
}

// Columns partly held: the strip's bottom face (boundary 4) follows a prescribed lift
// w(t) = δ sin²(πt/T) in z while its middle and top nodes are free, without damping, under
// gravity. The reactions then carry the coupling of the held node to the free ones through M*
// ((1+β) m a_C − β m Ā − r), and the balance (kinetic ½vᵀM*v, strain, body-force and prescribed
// work) stays closed. Measured: see the printout. Tolerance: drift ≤ 2e-3 of the largest
// prescribed work, at β = 0 and β = 7 alike.
TEST(ThicknessMassScaling, EnergyBalanceClosesWithPartlyHeldColumns)
{
  for (const double beta : {0.0, 7.0})
    {
      constexpr double delta = 1e-3, period = 0.02;
      SolidParameters p = strip(beta);
      p.body_acceleration = dem::Vec3(0, 0, -9.81);
      p.dirichlet = {{4, DirichletKind::displacement, {false, false, true},
                      [](const dem::Vec3 &X, const double t) {
                        const double s = std::sin(pi * t / period) * (1 + X[0]);
                        return dem::Vec3(0, 0, delta * s * s);
                      }}};
      ExplicitSolid s(p, MPI_COMM_SELF);
      const double b0 = s.energies().balance();
      double drift = 0.0, largest_work = 0.0;
      while (s.time() < period)
        {
          s.step();
          const SolidEnergies e = s.energies();
          drift = std::max(drift, std::abs(e.balance() - b0));
          largest_work = std::max(largest_work, std::abs(e.prescribed_work));
        }
      std::printf("beta = %.0f: largest prescribed work %.4e J, balance drift %.3e J (%.2e)\n",
                  beta, largest_work, drift, drift / largest_work);
      EXPECT_GT(largest_work, 0.0);
      EXPECT_LT(drift, 5e-4 * largest_work);
    }
}

TEST(ThicknessMassScaling, BadScalingIsRefused)
{
  SolidParameters p = strip(-1.0);
  EXPECT_THROW(ExplicitSolid(p, MPI_COMM_SELF), dem::InvalidParameter);
  p.thickness_mass_scaling.added_mass = std::nan("");
  EXPECT_THROW(ExplicitSolid(p, MPI_COMM_SELF), dem::InvalidParameter);
  p.thickness_mass_scaling = {dem::Vec3(std::nan(""), 0, 1), 2.0};
  EXPECT_THROW(ExplicitSolid(p, MPI_COMM_SELF), dem::InvalidParameter);
}
