/// @file
/// Static limits reached by dynamic relaxation (mass-proportional damping α = 2ω₁, which damps
/// every mode at the rate ω₁): a cantilever and a simply supported beam against beam theory,
/// under refinement, with the load set through the coupling interface; and the supports'
/// reactions against the load put in.

#include "solid_fixtures.h"

#include <dem/core/error.h>

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>

using namespace fem_plugin;
using fem_plugin::testing::box;
using fem_plugin::testing::uniform_surface_load;

namespace
{
  constexpr double L = 1.0, b = 0.1, h = 0.1, E = 1e7, rho = 1000.0;
  constexpr double I = b * h * h * h / 12, A = b * h;
  // ν = 0: no Poisson coupling at the clamped or supported faces, so beam theory applies as is.
  constexpr double shear_modulus = E / 2, kappa = 5.0 / 6.0;

  struct Relaxed
  {
    double deflection;  ///< −u_z where the closed form is evaluated [m]
    dem::Vec3 reaction; ///< Σ of the supports' reactions [N]
    double residual_kinetic; ///< kinetic / strain energy at the end: how static it is
  };

  /// Runs the solid under the constant surface loads `loads` for 14/ω₁ (residual e^{−14}).
  Relaxed relax(SolidParameters p, const double omega_1,
                const std::function<std::vector<dem::Vec3>(const ExplicitSolid &)> &loads,
                const std::function<double(const ExplicitSolid &)> &deflection,
                const std::vector<unsigned int> &supports)
  {
    p.rayleigh_mass = 2.0 * omega_1;
    ExplicitSolid solid(p, MPI_COMM_SELF);
    const std::vector<dem::Vec3> f = loads(solid);
    solid.set_node_loads(f);
    const double end = 14.0 / omega_1;
    while (solid.time() < end)
      solid.step();
    dem::Vec3 r = dem::Vec3::Zero();
    for (const unsigned int s : supports)
      r += solid.reaction(s);
    const SolidEnergies e = solid.energies();
    return {deflection(solid), r, e.kinetic / e.strain};
  }
} // namespace

// Cantilever clamped at x = 0 (boundary 0), tip load P = −P e_z spread uniformly over the tip
// face (boundary 1, the coupled surface): δ = P L³/(3EI) (Euler–Bernoulli). Timoshenko's shear
// term P L/(κ G A) adds 0.6 % at L/h = 10; the meshes converge to Timoshenko's value (measured:
// Q1 −16.4 % → −4.7 % from shear locking, Q2 −0.15 % → −0.01 %). Tolerances: 2 % of P L³/(3EI)
// and 0.5 % of Timoshenko on the finest Q2 mesh, the error against Timoshenko shrinking under
// refinement for Q1 and Q2; the supports carry the load to 1e-4.
TEST(StaticLimits, CantileverTipDeflection)
{
  const double P = 0.25;
  const double euler_bernoulli = P * L * L * L / (3 * E * I);
  const double timoshenko = euler_bernoulli + P * L / (kappa * shear_modulus * A);
  const double omega_1 = 1.8751 * 1.8751 * std::sqrt(E * I / (rho * A * L * L * L * L));
  struct Mesh
  {
    unsigned int degree, nx, ny;
  };
  double previous_error = 1.0, last_deflection = 0.0;
  unsigned int previous_degree = 0;
  for (const Mesh m : {Mesh{1, 16, 2}, Mesh{1, 32, 4}, Mesh{2, 8, 1}, Mesh{2, 16, 2}})
    {
      SolidParameters p = box({L, b, h}, {m.nx, m.ny, m.ny}, m.degree, E, 0.0, rho);
      p.dirichlet = {{0, DirichletKind::fixed, {true, true, true}, {}}};
      p.coupled_boundaries = {1};
      const Relaxed r = relax(
        p, omega_1,
        [P](const ExplicitSolid &s) { return uniform_surface_load(s, dem::Vec3(0, 0, -P)); },
        [](const ExplicitSolid &s) { return -s.mean_boundary_displacement(1).z(); }, {0});
      const double error = r.deflection / timoshenko - 1.0;
      std::printf("Q%u %2ux%ux%u: tip deflection %.5e m, vs PL^3/3EI %+.2f %%, vs Timoshenko "
                  "%+.2f %%, reaction %+.6f N, E_kin/E_strain %.1e\n",
                  m.degree, m.nx, m.ny, m.ny, r.deflection,
                  100 * (r.deflection / euler_bernoulli - 1), 100 * error, r.reaction.z(),
                  r.residual_kinetic);
      last_deflection = r.deflection;
      if (m.degree == previous_degree)
        {
          EXPECT_LT(std::abs(error), previous_error);
        }
      previous_error = std::abs(error);
      previous_degree = m.degree;
      EXPECT_NEAR(r.reaction.z(), P, 1e-4 * P);
      EXPECT_NEAR(r.reaction.x(), 0.0, 1e-4 * P);
      EXPECT_LT(r.residual_kinetic, 1e-6);
    }
  // the finest Q2 mesh
  EXPECT_LT(std::abs(last_deflection / euler_bernoulli - 1.0), 0.02);
  EXPECT_LT(std::abs(previous_error), 0.005);
}

// Simply supported beam: u_z = 0 on the end faces (boundaries 0 and 1, which leaves them free to
// rotate), a line load P across the width at mid-span on the top face (boundary 5, coupled).
// Timoshenko: δ = P L³/(48EI) + P L/(4κGA) (the shear term is 2.4 % at L/h = 10), read at the
// centroid of the mid-span section. Tolerance: 2 % on the finer Q2 mesh, error shrinking.
TEST(StaticLimits, SimplySupportedBeamUnderCentralLoad)
{
  const double P = 1.0;
  const double timoshenko = P * L * L * L / (48 * E * I) + P * L / (4 * kappa * shear_modulus * A);
  const double omega_1 = std::numbers::pi * std::numbers::pi *
                         std::sqrt(E * I / (rho * A * L * L * L * L));
  double previous_error = 1.0;
  for (const unsigned int nx : {8u, 16u})
    {
      SolidParameters p = box({L, b, h}, {nx, nx / 8, nx / 8}, 2, E, 0.0, rho);
      p.dirichlet = {{0, DirichletKind::fixed, {false, false, true}, {}},
                     {1, DirichletKind::fixed, {false, false, true}, {}}};
      p.coupled_boundaries = {5};
      const auto line_load = [P](const ExplicitSolid &s) {
        // trapezoidal weights along the line x = L/2 of the top face
        const std::vector<dem::Vec3> X = s.node_reference_positions();
        std::vector<std::size_t> line;
        for (std::size_t i = 0; i < X.size(); ++i)
          if (std::abs(X[i].x() - 0.5 * L) < 1e-12)
            line.push_back(i);
        std::sort(line.begin(), line.end(),
                  [&X](const std::size_t i, const std::size_t j) { return X[i].y() < X[j].y(); });
        std::vector<dem::Vec3> f(X.size(), dem::Vec3::Zero());
        for (std::size_t k = 0; k + 1 < line.size(); ++k)
          {
            const double share = 0.5 * P * (X[line[k + 1]].y() - X[line[k]].y()) / b;
            f[line[k]].z() -= share;
            f[line[k + 1]].z() -= share;
          }
        return f;
      };
      const Relaxed r = relax(
        p, omega_1, line_load,
        [](const ExplicitSolid &s) { return -s.displacement_at({0.5 * L, 0.5 * b, 0.5 * h}).z(); },
        {0, 1});
      const double error = r.deflection / timoshenko - 1.0;
      std::printf("Q2 %2ux%ux%u: mid-span deflection %.5e m, vs Timoshenko %+.2f %%, reactions "
                  "%+.6f N\n",
                  nx, nx / 8, nx / 8, r.deflection, 100 * error, r.reaction.z());
      EXPECT_LT(std::abs(error), previous_error);
      previous_error = std::abs(error);
      EXPECT_NEAR(r.reaction.z(), P, 1e-4 * P);
    }
  EXPECT_LT(previous_error, 0.02);
}

// A belt span resting on two idlers: u_z = 0 on two strips of the bottom face (boundary patches
// 10 and 11, one cell wide), under its own weight (the body force). Statics: the idlers carry
// the weight ρ g V (tolerance 1e-4 after relaxation; measured 5e-7). The split is even only
// nearly: strip 10 holds x, y and z over its width, strip 11 only z, so strip 10 also takes a
// moment (measured 0.36 % of the weight between them; tolerance 1 %).
TEST(StaticLimits, IdlerPatchesCarryTheWeight)
{
  constexpr double length = 1.0, width = 0.4, thick = 0.01;
  SolidParameters p = box({length, width, thick}, {20, 4, 1}, 1, 2e7, 0.45, 1100.0);
  p.materials[0].law = ElasticLaw::st_venant_kirchhoff;
  p.body_acceleration = dem::Vec3(0, 0, -9.81);
  p.boundary_patches = {{10, {0.1, -1, -1}, {0.15, 2, 1e-9}}, {11, {0.85, -1, -1}, {0.9, 2, 1e-9}}};
  p.dirichlet = {{10, DirichletKind::fixed, {true, true, true}, {}},
                 {11, DirichletKind::fixed, {false, false, true}, {}}};
  const double weight = 1100.0 * 9.81 * length * width * thick;
  // first bending mode of the span between the idlers (pinned–pinned, 0.75 m)
  const double omega_1 = 9.87 * std::sqrt(2e7 * thick * thick / 12 / 1100.0) / (0.75 * 0.75);
  p.rayleigh_mass = 2 * omega_1;
  ExplicitSolid belt(p, MPI_COMM_SELF);
  while (belt.time() < 14 / omega_1)
    belt.step();
  const double r10 = belt.reaction(10).z(), r11 = belt.reaction(11).z();
  std::printf("idlers carry %.6f + %.6f N of a weight %.6f N\n", r10, r11, weight);
  EXPECT_NEAR(r10 + r11, weight, 1e-4 * weight);
  EXPECT_NEAR(r10, r11, 1e-2 * weight);

  p.boundary_patches.push_back({12, {5, 5, 5}, {6, 6, 6}}); // outside the belt
  EXPECT_THROW(ExplicitSolid(p, MPI_COMM_SELF), dem::InvalidParameter);
}
