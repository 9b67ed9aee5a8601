/// @file
/// The explicit solid against closed forms: the first natural frequency and the wave speed of a
/// bar, energy conservation without damping, rigid rotations under St. Venant–Kirchhoff, the
/// stable step, and the matrix-free internal force against the assembled Trilinos matrix.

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

  // A bar fixed at x = 0, free at x = L, ν = 0 so that the 1-D theory is exact:
  // ω₁ = π c / (2L), c = √(E/ρ), mode shape sin(πX/2L).
  constexpr double L = 1.0, E = 1e8, rho = 1000.0;
  const double c_bar = std::sqrt(E / rho);

  SolidParameters fixed_free_bar(const unsigned int n_cells, const unsigned int degree)
  {
    SolidParameters p = box({L, 0.05, 0.05}, {n_cells, 1, 1}, degree, E, 0.0, rho);
    p.dirichlet = {{0, DirichletKind::fixed, {true, true, true}, {}}};
    return p;
  }

  /// ω₁ measured from the zero crossings of the tip displacement over three periods.
  double measured_first_frequency(const unsigned int n_cells, const unsigned int degree)
  {
    SolidParameters p = fixed_free_bar(n_cells, degree);
    p.initial_velocity = [](const dem::Vec3 &X) {
      return dem::Vec3(1e-3 * std::sin(pi * X[0] / (2 * L)), 0, 0);
    };
    ExplicitSolid bar(p, MPI_COMM_SELF);
    const double omega = pi * c_bar / (2 * L);
    return fem_plugin::testing::frequency_from_zero_crossings(
      bar, 3.2 * 2 * pi / omega,
      [](const ExplicitSolid &s) { return s.mean_boundary_displacement(1).x(); }, 5);
  }
} // namespace

// Lumped mass lowers ω by (kh)²/24, central differences raise it by (ωΔt)²/24: both small and
// second order. Tolerance 1e-3 at each mesh, and the finer mesh is at least as accurate.
TEST(ExplicitSolid, FirstNaturalFrequencyOfFixedFreeBar)
{
  const double omega = pi * c_bar / (2 * L);
  for (const unsigned int degree : {1u, 2u})
    {
      double previous = 1.0;
      for (const unsigned int n : {10u, 20u})
        {
          const double error = measured_first_frequency(n, degree) / omega - 1.0;
          std::printf("Q%u, %2u cells: omega_1 relative error %.2e\n", degree, n, error);
          EXPECT_LT(std::abs(error), 1e-3);
          EXPECT_LE(std::abs(error), previous * 1.05);
          previous = std::abs(error);
        }
    }
}

// A velocity V₀ switched on at x = 0 reaches the free end after L/c, where the reflection doubles
// it: the tip velocity crosses V₀ at t = L/c. Dispersion smears the front over a few cells;
// tolerance 1 % of L/c with 100 Q1 cells.
TEST(ExplicitSolid, WaveSpeedOfBar)
{
  SolidParameters p = box({L, 0.02, 0.02}, {100, 1, 1}, 1, E, 0.0, rho);
  const double V0 = 1e-3;
  p.dirichlet = {{0, DirichletKind::velocity, {true, false, false},
                  [V0](const dem::Vec3 &, const double) { return dem::Vec3(V0, 0, 0); }}};
  p.coupled_boundaries = {1};
  ExplicitSolid bar(p, MPI_COMM_SELF);
  std::vector<dem::Vec3> v(bar.n_nodes());
  double arrival = -1.0, v_old = 0.0, t_old = 0.0;
  while (bar.time() < 1.5 * L / c_bar && arrival < 0.0)
    {
      bar.step();
      bar.node_velocities(v);
      double mean = 0.0;
      for (const dem::Vec3 &vi : v)
        mean += vi.x() / v.size();
      if (mean >= V0 && v_old < V0)
        arrival = t_old + (bar.time() - t_old) * (V0 - v_old) / (mean - v_old);
      v_old = mean;
      t_old = bar.time();
    }
  const double error = arrival / (L / c_bar) - 1.0;
  std::printf("front arrival at %.6e s, L/c = %.6e s, relative error %.2e\n", arrival,
              L / c_bar, error);
  EXPECT_LT(std::abs(error), 1e-2);
}

namespace
{
  /// Largest |balance(t) − balance(0)| / E_kin(0) of an undamped, free Q2 block set moving with
  /// a smooth bending and twisting velocity, over `duration`, at `fraction` of the stable step.
  double energy_drift(const double fraction, const double duration)
  {
    SolidParameters p = box({1.0, 0.2, 0.2}, {10, 2, 2}, 2, 1e7, 0.3, 1000.0);
    p.time_step_fraction = fraction;
    p.initial_velocity = [](const dem::Vec3 &X) {
      const double s = X[0] - 0.5;
      return dem::Vec3(0.02 * (X[2] - 0.1), 0.05 * (X[2] - 0.1) * s, 0.1 * (s * s - 1.0 / 12));
    };
    ExplicitSolid block(p, MPI_COMM_SELF);
    const SolidEnergies e0 = block.energies();
    double drift = 0.0;
    while (block.time() < duration)
      {
        block.step();
        drift = std::max(drift, std::abs(block.energies().balance() - e0.balance()));
      }
    return drift / e0.kinetic;
  }
} // namespace

// Without damping, velocity Verlet keeps a modified energy: the physical energy oscillates by
// O((ωΔt)²) and does not drift. Measured 3.6e-3 at 0.9 Δt_crit (the initial field excites modes
// up to the top of the spectrum), and second order: halving Δt divides it by about 4.
// Tolerances: 5e-3 at 0.9, 1.25e-3 at 0.45, ratio at least 3.
TEST(ExplicitSolid, UndampedEnergyIsConserved)
{
  const double duration = 0.05; // about a period of the first bending mode
  const double coarse = energy_drift(0.9, duration), fine = energy_drift(0.45, duration);
  std::printf("energy fluctuation / E_kin(0): %.2e at 0.9 dt_crit, %.2e at 0.45 dt_crit\n",
              coarse, fine);
  EXPECT_LT(coarse, 5e-3);
  EXPECT_LT(fine, 1.25e-3);
  EXPECT_GT(coarse / fine, 3.0);
}

// A rigid rotation u = (R − I) X: St. Venant–Kirchhoff's Green strain E = ½(RᵀR − I) vanishes,
// so the strain energy is round-off; the linear law reads sym(R − I) as a strain.
TEST(ExplicitSolid, RigidRotationIsStrainFreeUnderStVenantKirchhoff)
{
  const Eigen::Matrix3d R = (Eigen::AngleAxisd(pi / 2, dem::Vec3::UnitZ()) *
                             Eigen::AngleAxisd(pi / 3, dem::Vec3::UnitX()))
                              .toRotationMatrix();
  const auto rotation = [&R](const dem::Vec3 &X) -> dem::Vec3 { return R * X - X; };
  for (const unsigned int degree : {1u, 2u})
    for (const ElasticLaw law : {ElasticLaw::st_venant_kirchhoff, ElasticLaw::linear})
      {
        SolidParameters p = box({1.0, 0.3, 0.1}, {4, 2, 1}, degree, 1e7, 0.3, 1000.0);
        p.materials[0].law = law;
        ExplicitSolid solid(p, MPI_COMM_SELF);
        solid.set_state(rotation);
        const double volume = 0.03, scale = 1e7 * volume;
        const double strain = solid.energies().strain / scale;
        std::printf("Q%u %s: strain energy of a rigid rotation / (E V) = %.2e\n", degree,
                    law == ElasticLaw::linear ? "linear" : "SVK   ", strain);
        if (law == ElasticLaw::st_venant_kirchhoff)
          EXPECT_LT(strain, 1e-28);
        else
          EXPECT_GT(strain, 0.1);
      }
}

// A free block spinning at ω about its axis for a quarter turn. Under St. Venant–Kirchhoff it
// keeps its shape (corner radius to the physical centrifugal stretch, ρω²r²/E ≈ 1e-4) and the
// energy; strain energy stays at the centrifugal level. Under the linear law a rotation is no
// strain at first order, so nothing holds the points on their circles: they fly off along their
// tangents and the block grows by √(1 + θ²) ≈ 1.86 — why belts need the large-rotation law.
TEST(ExplicitSolid, SpinningBlockKeepsItsShapeUnderStVenantKirchhoff)
{
  const double omega = 1.0;
  const dem::Vec3 centre(0.25, 0.25, 0.05), corner(0.5, 0.5, 0.1);
  for (const ElasticLaw law : {ElasticLaw::st_venant_kirchhoff, ElasticLaw::linear})
    {
      SolidParameters p = box({0.5, 0.5, 0.1}, {4, 4, 1}, 1, 1e6, 0.3, 1000.0);
      p.materials[0].law = law;
      p.initial_velocity = [&](const dem::Vec3 &X) -> dem::Vec3 {
        return (omega * dem::Vec3::UnitZ()).cross(X - centre);
      };
      ExplicitSolid block(p, MPI_COMM_SELF);
      const double kinetic0 = block.energies().kinetic;
      double worst_strain = 0.0, worst_balance = 0.0;
      while (block.time() < 0.5 * pi / omega)
        {
          block.step();
          const SolidEnergies e = block.energies();
          worst_strain = std::max(worst_strain, e.strain / kinetic0);
          worst_balance = std::max(worst_balance, std::abs(e.balance() - kinetic0) / kinetic0);
        }
      const double stretch = (corner + block.displacement_at(corner) - centre).norm() /
                               (corner - centre).norm() - 1.0;
      std::printf("%s: corner radius change %.2e, largest strain energy / E_kin %.2e, energy "
                  "error %.2e\n",
                  law == ElasticLaw::linear ? "linear" : "SVK", stretch, worst_strain,
                  worst_balance);
      if (law == ElasticLaw::st_venant_kirchhoff)
        {
          EXPECT_LT(std::abs(stretch), 1e-3);
          EXPECT_LT(worst_strain, 1e-3);
          EXPECT_LT(worst_balance, 1e-4);
        }
      else
        EXPECT_GT(stretch, 0.5);
    }
}

// The Lanczos step against the power iteration and the element-size estimate, and the step
// itself: from a rough start that puts energy into the highest modes, 6000 steps at 0.99 of it
// stay bounded. Near the limit the energy read at full steps swings by up to 1/(1 − (ωΔt/2)²)
// about the conserved (modified) one, so the test compares the largest energy of the last third
// with that of the first: an unstable mode grows like ρⁿ and would multiply it many times over.
TEST(ExplicitSolid, LanczosStepIsStable)
{
  for (const unsigned int degree : {1u, 2u})
    {
      SolidParameters p = box({1.0, 0.2, 0.1}, {10, 2, 1}, degree, 2e11, 0.3, 7850.0);
      p.dirichlet = {{0, DirichletKind::fixed, {true, true, true}, {}}};
      p.time_step_fraction = 0.99;
      p.initial_velocity = [](const dem::Vec3 &X) {
        return dem::Vec3(std::sin(97 * X[0] + 13 * X[1]), std::cos(71 * X[1] + 31 * X[2]),
                         std::sin(53 * X[2] + 89 * X[0]));
      };
      ExplicitSolid solid(p, MPI_COMM_SELF);
      const StableStep &s = solid.stable_step();
      std::printf("Q%u: Lanczos dt %.4e s (%u products), power iteration after as many %.4e s, "
                  "element-size estimate %.4e s\n",
                  degree, s.limit, s.n_iterations, s.power_iteration, s.wave_speed);
      EXPECT_GT(s.limit, 0.3 * s.wave_speed);
      EXPECT_LT(s.limit, 3.0 * s.wave_speed);
      EXPECT_LE(s.limit, s.power_iteration * (1 + 1e-9)); // both approach ω² from below
      double first = 0.0, last = 0.0;
      for (unsigned int n = 0; n < 6000; ++n)
        {
          solid.step();
          const SolidEnergies e = solid.energies();
          const double energy = e.kinetic + e.strain;
          if (n < 2000)
            first = std::max(first, energy);
          else if (n >= 4000)
            last = std::max(last, energy);
        }
      std::printf("Q%u: largest energy, steps 4000-6000 / steps 0-2000: %.3f\n", degree,
                  last / first);
      EXPECT_LT(last / first, 1.1);
      EXPECT_THROW(solid.advance(1.01 * s.limit), dem::InvalidParameter);
    }
}

// K u by the matrix-free cell loop equals K u by the assembled Trilinos matrix to round-off.
TEST(ExplicitSolid, MatrixFreeForceEqualsTrilinosMatrix)
{
  for (const unsigned int degree : {1u, 2u})
    {
      SolidParameters p = box({1.0, 0.4, 0.2}, {5, 2, 1}, degree, 7e10, 0.33, 2700.0);
      const OperatorComparison c = compare_trilinos_and_matrix_free(p, 3, MPI_COMM_SELF);
      std::printf("Q%u: |K u (Trilinos) - K u (matrix-free)| / |K u| = %.2e, FEEvaluation %.2e\n",
                  degree, c.max_relative_difference, c.fe_evaluation_relative_difference);
      EXPECT_LT(c.max_relative_difference, 1e-12);
      EXPECT_LT(c.fe_evaluation_relative_difference, 1e-12);
    }
}

// The solver's batched kernel (four cells per vector instruction) against deal.II's FEEvaluation
// cell loop: a troughed belt whose kink cells are not parallelepipeds, Q1 and Q2, both laws (St.
// Venant–Kirchhoff with a pretension), strains of a few per cent. Bound 1e-12 of the largest force.
TEST(ExplicitSolid, BatchedKernelEqualsFEEvaluation)
{
  for (const unsigned int degree : {1u, 2u})
    for (const ElasticLaw law : {ElasticLaw::linear, ElasticLaw::st_venant_kirchhoff})
      {
        SolidParameters p = fem_plugin::testing::troughed_belt(degree, law);
        if (law == ElasticLaw::st_venant_kirchhoff)
          p.materials[0].initial_stress = {2e5, 1e4, 0, 1e4, -5e4, 0, 0, 0, 3e4};
        const OperatorComparison c = compare_batched_and_fe_evaluation(p, 2, MPI_COMM_SELF);
        std::printf("Q%u %s: |f (batched) - f (FEEvaluation)| / |f| = %.2e; one product %.3e s "
                    "batched, %.3e s FEEvaluation\n",
                    degree, law == ElasticLaw::linear ? "linear" : "SVK",
                    c.fe_evaluation_relative_difference, c.matrix_free_apply_seconds,
                    c.fe_evaluation_apply_seconds);
        EXPECT_LT(c.fe_evaluation_relative_difference, 1e-12);
      }
}

// The batched kernel's threads (its colours run one after the other, the batches of a colour
// write disjoint dofs) do not change the motion: a troughed St. Venant–Kirchhoff belt of Q2
// cells sagging under gravity for 100 steps on 1 and on 2 threads (asked for: the automatic
// count threads from 128 cells), node positions and velocities equal bit for bit.
TEST(ExplicitSolid, ThreadsOfTheInternalForceGiveTheSameBits)
{
  std::vector<dem::Vec3> x[2], v[2];
  for (const unsigned int threads : {1u, 2u})
    {
      SolidParameters p = fem_plugin::testing::troughed_belt(2, ElasticLaw::st_venant_kirchhoff);
      p.body_acceleration = dem::Vec3(0, 0, -9.81);
      p.coupled_boundaries = {5}; // the top surface: the nodes compared
      p.threads = threads;
      ExplicitSolid solid(p, MPI_COMM_SELF);
      for (int n = 0; n < 100; ++n)
        solid.step();
      x[threads - 1].resize(solid.n_nodes());
      v[threads - 1].resize(solid.n_nodes());
      solid.node_positions(x[threads - 1]);
      solid.node_velocities(v[threads - 1]);
    }
  ASSERT_GT(x[0].size(), 100u);
  double sag = 0.0;
  for (std::size_t i = 0; i < x[0].size(); ++i)
    {
      ASSERT_EQ(x[0][i], x[1][i]) << "node " << i;
      ASSERT_EQ(v[0][i], v[1][i]) << "node " << i;
      sag = std::max(sag, v[0][i].norm());
    }
  EXPECT_GT(sag, 0.0); // it moved
}

TEST(ExplicitSolid, BadParametersAreRefused)
{
  SolidParameters p = box({1, 1, 1}, {1, 1, 1}, 3, 1e7, 0.3, 1000.0);
  EXPECT_THROW(ExplicitSolid(p, MPI_COMM_SELF), dem::InvalidParameter);
  p.degree = 1;
  p.materials[0].poisson_ratio = 0.5;
  EXPECT_THROW(ExplicitSolid(p, MPI_COMM_SELF), dem::InvalidParameter);
  p.materials[0].poisson_ratio = 0.3;
  p.materials[0].initial_stress[0] = 1e5; // pretension needs St. Venant–Kirchhoff
  EXPECT_THROW(ExplicitSolid(p, MPI_COMM_SELF), dem::InvalidParameter);
  p.materials[0].initial_stress[0] = 0.0;
  p.mesh.upper = dem::Vec3(1, -1, 1);
  EXPECT_THROW(ExplicitSolid(p, MPI_COMM_SELF), dem::InvalidParameter);
}

namespace
{
  /// First transverse frequency of a pretensioned strip (St. Venant–Kirchhoff, S₀_xx = s0),
  /// ends held in x and z, from the zero crossings of its mid-span deflection.
  double pretensioned_strip_frequency(const double s0)
  {
    constexpr double length = 1.0, thickness = 0.005;
    SolidParameters p = box({length, 0.05, thickness}, {40, 1, 1}, 2, 1e7, 0.0, 1100.0);
    p.materials[0].law = ElasticLaw::st_venant_kirchhoff;
    p.materials[0].initial_stress[0] = s0;
    p.dirichlet = {{0, DirichletKind::fixed, {true, false, true}, {}},
                   {1, DirichletKind::fixed, {true, false, true}, {}}};
    p.initial_velocity = [](const dem::Vec3 &X) {
      return dem::Vec3(0, 0, 1e-3 * std::sin(pi * X[0] / length));
    };
    ExplicitSolid strip(p, MPI_COMM_SELF);
    const double omega_string = pi / length * std::sqrt(s0 / 1100.0);
    return fem_plugin::testing::frequency_from_zero_crossings(
      strip, 2.2 * 2 * pi / omega_string,
      [&](const ExplicitSolid &s) {
        return s.displacement_at({0.5 * length, 0.025, 0.5 * thickness}).z();
      },
      3);
  }
} // namespace

// Pretension through the initial stress S₀ (St. Venant–Kirchhoff's geometric stiffness): a strip
// under S₀_xx vibrates as a string, ω_s = (π/L)√(S₀/ρ), stiffened by its bending at the held
// ends: ω ≈ ω_s (1 + 2√(EI/T)/L) to first order, with √(EI/T) = h/√(12 S₀/E) (0.91 % at S₀,
// 0.46 % at 4 S₀). Measured +1.21 % and +0.60 % over the string. Tolerances: 2 % of the string,
// 0.5 % of the corrected form, at both tensions.
TEST(ExplicitSolid, PretensionedStripVibratesAsAString)
{
  for (const double s0 : {1e6, 4e6})
    {
      const double omega = pretensioned_strip_frequency(s0);
      const double string = pi * std::sqrt(s0 / 1100.0);
      const double corrected = string * (1 + 2 * 0.005 / std::sqrt(12 * s0 / 1e7));
      std::printf("pretensioned strip, S0 = %.0e Pa: omega_1 = %.4f rad/s, string %.4f "
                  "(%+.2f %%), with the bending correction %.4f (%+.2f %%)\n",
                  s0, omega, string, 100 * (omega / string - 1), corrected,
                  100 * (omega / corrected - 1));
      EXPECT_NEAR(omega / string, 1.0, 0.02);
      EXPECT_NEAR(omega / corrected, 1.0, 0.005);
    }
}

// A prescribed displacement: one end of a bar pulled by δ (a smooth ramp, then held), the other
// fixed, damped to rest: both supports carry E A δ / L, in opposite directions (tolerance 1e-4).
TEST(ExplicitSolid, PrescribedDisplacementReactions)
{
  constexpr double length = 1.0, area = 0.01, delta = 1e-4, ramp = 0.02;
  SolidParameters p = box({length, 0.1, 0.1}, {10, 1, 1}, 1, E, 0.0, rho);
  p.dirichlet = {{0, DirichletKind::fixed, {true, true, true}, {}},
                 {1, DirichletKind::displacement, {true, false, false},
                  [](const dem::Vec3 &, const double t) {
                    const double s = std::min(1.0, t / ramp);
                    return dem::Vec3(delta * s * s * (3 - 2 * s), 0, 0);
                  }}};
  p.rayleigh_mass = 2 * pi * c_bar / (2 * length); // α = 2ω₁
  ExplicitSolid bar(p, MPI_COMM_SELF);
  while (bar.time() < ramp + 14 / (pi * c_bar / (2 * length)))
    bar.step();
  const double expected = E * area * delta / length;
  std::printf("pulled bar: reactions %+.6e and %+.6e N, E A delta / L = %.6e N\n",
              bar.reaction(1).x(), bar.reaction(0).x(), expected);
  EXPECT_NEAR(bar.reaction(1).x(), expected, 1e-4 * expected);
  EXPECT_NEAR(bar.reaction(0).x(), -expected, 1e-4 * expected);
  EXPECT_NEAR(bar.mean_boundary_displacement(1).x(), delta, 1e-12);
}
