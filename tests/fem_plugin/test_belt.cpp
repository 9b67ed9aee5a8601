/// @file
/// The belt generator (MeshSource::Kind::belt) and the idler rolls (RollSupport) against closed
/// forms: the troughed cross-section's top and bottom widths and its area, the boundary ids of
/// the idler stations; a plate resting on rolls sinks by ρ g h / k and is carried by its weight,
/// at two time steps; rolls never pull (free flight away from them is exact); the energy balance
/// of a troughed belt bouncing on its rolls closes at second order in the step; thickness mass
/// scaling follows the folded wings.

#include "solid_fixtures.h"

#include <dem/core/error.h>

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>

using namespace fem_plugin;

namespace
{
  constexpr double pi = std::numbers::pi;
  constexpr double g = 9.81;

  /// A Q2 belt of one linear (or SVK) material: L × w × h with a centre part c and trough β.
  SolidParameters belt(const double beta_degrees, const double length = 1.0,
                       const unsigned int cells_along = 8, const double poisson_ratio = 0.3)
  {
    SolidParameters p;
    p.mesh.kind = MeshSource::Kind::belt;
    BeltGeometry &b = p.mesh.belt;
    b.length = length;
    b.width = 0.5;
    b.thickness = 0.01;
    b.centre_width = 0.2;
    b.trough_angle = beta_degrees * pi / 180.0;
    b.cells_along = cells_along;
    b.cells_centre = 2;
    b.cells_wing = 2;
    p.degree = 2;
    SolidMaterial m;
    m.youngs_modulus = 1e7;
    m.poisson_ratio = poisson_ratio;
    m.density = 1000.0;
    p.materials = {m};
    return p;
  }

  /// Σ over the coupled surface's bilinear quads of their area (exact for flat quads).
  double surface_area(const ExplicitSolid &s)
  {
    std::vector<coupling::SurfaceFace> faces(s.n_faces());
    s.faces(faces);
    std::vector<dem::Vec3> x(s.n_nodes());
    s.node_positions(x);
    double area = 0.0;
    for (const coupling::SurfaceFace &f : faces)
      area += 0.5 * (x[f.nodes[2]] - x[f.nodes[0]]).cross(x[f.nodes[3]] - x[f.nodes[1]]).norm();
    return area;
  }

  /// The solid's mass from its kinetic energy at a uniform unit velocity.
  double mass(ExplicitSolid &s)
  {
    s.set_state({}, [](const dem::Vec3 &) { return dem::Vec3(1, 0, 0); });
    const double m = 2.0 * s.energies().kinetic;
    s.set_state({}, [](const dem::Vec3 &) { return dem::Vec3::Zero(); });
    return m;
  }
} // namespace

// A 35° trough, w = 0.5 m, c = 0.2 m, h = 10 mm: the top surface is w wide, the bottom
// w + 4 h tan(β/2) (each kink adds 2 h tan(β/2) on the outside of the bend), the cross-section
// h (w + 2 h tan(β/2)); the wings' top edges reach y = ±(c/2 + (w−c)/2 cos β) at
// z = (w−c)/2 sin β. Straight-sided cells make all of this exact: tolerance 1e-12 relative.
TEST(BeltMesh, TroughedCrossSectionIsExact)
{
  const double beta = 35.0 * pi / 180.0, L = 1.0, w = 0.5, c = 0.2, h = 0.01, rho = 1000.0;
  for (const unsigned int top_or_bottom : {5u, 4u})
    {
      SolidParameters p = belt(35.0);
      p.coupled_boundaries = {top_or_bottom};
      ExplicitSolid s(p, MPI_COMM_SELF);
      const double expected = top_or_bottom == 5 ? L * w : L * (w + 4 * h * std::tan(beta / 2));
      EXPECT_NEAR(surface_area(s), expected, 1e-12 * expected) << "boundary id " << top_or_bottom;
      const double area = h * (w + 2 * h * std::tan(beta / 2));
      EXPECT_NEAR(p.mesh.belt.cross_section_area(), area, 1e-15);
      EXPECT_NEAR(mass(s), rho * L * area, 1e-12 * rho * L * area);
      if (top_or_bottom == 5)
        {
          std::vector<dem::Vec3> x(s.n_nodes());
          s.node_positions(x);
          double y_max = 0.0, z_max = -1.0, z_min = 1.0;
          for (const dem::Vec3 &X : x)
            {
              y_max = std::max(y_max, std::abs(X.y()));
              z_max = std::max(z_max, X.z());
              z_min = std::min(z_min, X.z());
            }
          EXPECT_NEAR(y_max, c / 2 + (w - c) / 2 * std::cos(beta), 1e-14);
          EXPECT_NEAR(z_max, (w - c) / 2 * std::sin(beta), 1e-14);
          EXPECT_NEAR(z_min, 0.0, 1e-15); // the centre part's top is z = 0
        }
    }
}

// Ids 0–5 as documented; 6 + 3k, 7 + 3k, 8 + 3k for the centre and wing rolls of idler station
// k (only the centre one when the centre part is the whole width); a strip that holds no face
// centre is refused.
TEST(BeltMesh, IdlerStationsGetTheirIds)
{
  SolidParameters p = belt(35.0);
  p.mesh.belt.idler_positions = {0.25, 0.75};
  p.mesh.belt.idler_contact_length = 0.125; // the face rows either side of each station
  {
    ExplicitSolid s(p, MPI_COMM_SELF);
    const std::vector<unsigned int> ids = s.boundary_ids();
    EXPECT_EQ(ids, (std::vector<unsigned int>{0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11}));
  }
  {
    SolidParameters flat = p;
    flat.mesh.belt.centre_width = flat.mesh.belt.width;
    ExplicitSolid s(flat, MPI_COMM_SELF);
    EXPECT_EQ(s.boundary_ids(), (std::vector<unsigned int>{0, 1, 2, 3, 4, 5, 6, 9}));
  }
  p.mesh.belt.idler_contact_length = 0.01; // between two face centres (0.1875 and 0.3125)
  EXPECT_THROW(ExplicitSolid(p, MPI_COMM_SELF), dem::InvalidParameter);
  p = belt(50.0);
  EXPECT_THROW(ExplicitSolid(p, MPI_COMM_SELF), dem::InvalidParameter); // β > 45°
  p = belt(35.0);
  p.mesh.belt.centre_width = 0.6;
  EXPECT_THROW(ExplicitSolid(p, MPI_COMM_SELF), dem::InvalidParameter); // c > w
  p = belt(35.0);
  p.roll_supports = {{4, -1.0}};
  EXPECT_THROW(ExplicitSolid(p, MPI_COMM_SELF), dem::InvalidParameter); // k < 0
  p.roll_supports = {{9, 1e7}};
  EXPECT_THROW(ExplicitSolid(p, MPI_COMM_SELF), dem::InvalidParameter); // no such id
  p.roll_supports = {{4, 1e7}};
  p.dirichlet = {{4, DirichletKind::fixed, {true, true, true}, {}}};
  EXPECT_THROW(ExplicitSolid(p, MPI_COMM_SELF), dem::InvalidParameter); // both on one id
}

// A flat 10 mm plate (ρ = 1000, E = 10 MPa, ν = 0) lying on rolls under its whole bottom,
// k = 1e7 Pa/m, critically damped on them (α = 2 √(k/(ρh))): at rest it sinks by
// δ = ρ g h / k = 9.81 µm, uniformly (with ν = 0 its self-weight compression is one-dimensional,
// σ_zz linear in z, u_z quadratic: exact in Q2; a Poisson ratio would curl its edges up), and the
// rolls' reaction is its weight. Static, so both steps (0.9 and 0.45 of the
// stable step) must give it: tolerance 1e-6 relative after 0.05 s (50 foundation periods' decay
// e^{-50}). The stable step counts the rolls as engaged (the Lanczos estimate falls with them).
TEST(RollSupport, PlateSinksByWeightOverStiffnessAtTwoSteps)
{
  constexpr double k = 1e7, rho = 1000.0, h = 0.01;
  const double delta = rho * g * h / k, omega = std::sqrt(k / (rho * h));
  for (const double fraction : {0.9, 0.45})
    {
      SolidParameters p = belt(0.0, 0.5, 4, 0.0);
      p.body_acceleration = dem::Vec3(0, 0, -g);
      p.roll_supports = {{4, k}};
      p.rayleigh_mass = 2.0 * omega;
      p.time_step_fraction = fraction;
      ExplicitSolid s(p, MPI_COMM_SELF);
      const double weight = rho * g * h * 0.5 * 0.5;
      while (s.time() < 0.05)
        s.step();
      for (const dem::Vec3 &X : {dem::Vec3(0.0, -0.25, -h), dem::Vec3(0.25, 0.0, -h),
                                 dem::Vec3(0.5, 0.25, -h)})
        EXPECT_NEAR(s.displacement_at(X).z(), -delta, 1e-6 * delta) << "at fraction " << fraction;
      const dem::Vec3 r = s.reaction(4);
      EXPECT_NEAR(r.z(), weight, 1e-6 * weight);
      EXPECT_NEAR(r.x(), 0.0, 1e-9 * weight);
      EXPECT_NEAR(r.y(), 0.0, 1e-9 * weight);
      std::printf("fraction %.2f: %u steps of %.3e s, sink %.6e m (rho g h / k = %.6e)\n",
                  fraction, unsigned(std::lround(s.time() / s.time_step())), s.time_step(),
                  -s.displacement_at({0.25, 0.0, -h}).z(), delta);
    }
  SolidParameters free_plate = belt(0.0, 0.5, 4), on_rolls = free_plate;
  on_rolls.roll_supports = {{4, 1e9}};
  EXPECT_LT(ExplicitSolid(on_rolls, MPI_COMM_SELF).stable_time_step(),
            ExplicitSolid(free_plate, MPI_COMM_SELF).stable_time_step());
}

// Rolls push and never pull: with gravity pointing away from them the plate falls off freely,
// u = ½ g t² — which central differences integrate exactly for a constant acceleration
// (tolerance 1e-12 relative) — and the rolls' reaction is exactly zero.
TEST(RollSupport, RollsNeverPull)
{
  SolidParameters p = belt(0.0, 0.5, 4);
  p.body_acceleration = dem::Vec3(0, 0, g);
  p.roll_supports = {{4, 1e7}};
  ExplicitSolid s(p, MPI_COMM_SELF);
  s.step(200);
  const double t = s.time(), expected = 0.5 * g * t * t;
  EXPECT_NEAR(s.displacement_at({0.25, 0.0, -0.01}).z(), expected, 1e-12 * expected);
  EXPECT_EQ(s.reaction(4), dem::Vec3::Zero());
}

// A 35° troughed belt dropped at 0.2 m/s onto rolls under its whole bottom, no damping, no
// gravity: it lands, bounces off the centre and the inclined wing rolls, and the energy balance
// (kinetic + strain, with the rolls' ½ k A (u·n)²) must close — which it only does if each roll
// pushes along the normal its energy is written with. Central differences conserve a smooth
// potential's energy to O(Δt²): the drift over 20 ms at half the step must be about 1/4 of that
// at the full step (measured 0.250; tolerance: below 0.35), and at 0.8 of the stable step under
// 5e-3 of the kinetic energy (measured 1.6e-3).
TEST(RollSupport, TroughedBeltBouncingOnItsRollsConservesEnergyAtSecondOrder)
{
  std::vector<double> drifts;
  double kinetic_0 = 0.0;
  for (const double fraction : {0.8, 0.4})
    {
      SolidParameters p = belt(35.0, 0.5, 4);
      p.roll_supports = {{4, 1e8}};
      p.initial_velocity = [](const dem::Vec3 &) { return dem::Vec3(0, 0, -0.2); };
      p.time_step_fraction = fraction;
      ExplicitSolid s(p, MPI_COMM_SELF);
      const double b0 = s.energies().balance();
      kinetic_0 = s.energies().kinetic;
      double drift = 0.0, largest_strain = 0.0;
      while (s.time() < 0.02)
        {
          s.step();
          const SolidEnergies e = s.energies();
          drift = std::max(drift, std::abs(e.balance() - b0));
          largest_strain = std::max(largest_strain, e.strain);
        }
      drifts.push_back(drift);
      std::printf("fraction %.1f: step %.3e s, largest strain energy %.4e J of %.4e J kinetic, "
                  "balance drift %.3e J\n",
                  fraction, s.time_step(), largest_strain, kinetic_0, drift);
      EXPECT_GT(largest_strain, 0.1 * kinetic_0); // it did land on the rolls
      EXPECT_NEAR(s.energies().kinetic + s.energies().strain, kinetic_0, 1e-2 * kinetic_0);
    }
  std::printf("drift ratio (half step / full step) %.3f (second order: 0.25)\n",
              drifts[1] / drifts[0]);
  EXPECT_LT(drifts[0], 5e-3 * kinetic_0);
  EXPECT_LT(drifts[1] / drifts[0], 0.35);
}

// Thickness mass scaling on a troughed belt follows each part's own normal: a uniform motion
// keeps its mass (ρ L A), and the stable step grows (the through-thickness modes of the wings
// too: a column across the wing along z would mix in-plane dofs and change the mass of the
// uniform motion or fail to raise the step). β = 15: at most ×4.
TEST(BeltMesh, ThicknessMassScalingFollowsTheWings)
{
  SolidParameters p = belt(35.0);
  p.dirichlet = {{0, DirichletKind::fixed, {true, true, true}, {}},
                 {1, DirichletKind::fixed, {true, true, true}, {}}};
  ExplicitSolid plain(p, MPI_COMM_SELF);
  p.thickness_mass_scaling.added_mass = 15.0; // no direction: the belt's own
  ExplicitSolid scaled(p, MPI_COMM_SELF);
  const double ratio = scaled.stable_time_step() / plain.stable_time_step();
  std::printf("stable step %.4e -> %.4e s (x%.3f), columns %.4f m long across a %.3f m span\n",
              plain.stable_time_step(), scaled.stable_time_step(), ratio,
              scaled.stable_step().scaled_thickness, scaled.stable_step().scaled_span);
  EXPECT_GT(ratio, 1.5);
  EXPECT_LE(ratio, 4.0 * (1 + 1e-9));
  // the longest column runs along a kink's bisector: h / cos(β/2)
  EXPECT_NEAR(scaled.stable_step().scaled_thickness, 0.01 / std::cos(17.5 * pi / 180.0), 1e-12);
  EXPECT_NEAR(scaled.stable_step().scaled_span, 0.5, 1e-12);
  SolidParameters free_belt = belt(35.0);
  free_belt.thickness_mass_scaling.added_mass = 15.0;
  ExplicitSolid moving(free_belt, MPI_COMM_SELF);
  const double area = free_belt.mesh.belt.cross_section_area();
  EXPECT_NEAR(mass(moving), 1000.0 * 1.0 * area, 1e-12 * 1000.0 * area);
}

// The three rolls of an idler station push along their own normals: the centre roll straight up,
// each wing roll leaning towards the belt's middle by the trough angle, so the wing rolls'
// reactions have |R_y| / R_z = tan β exactly (every node's push is along the one face normal;
// tolerance 1e-12), their y parts cancel by symmetry (1e-9 of R_z) and the centre roll's has
// none. The belt (ends held) sags onto the rolls under gravity for 5 ms.
TEST(RollSupport, WingRollsPushAlongTheirInclinedNormals)
{
  const double beta = 35.0 * pi / 180.0;
  SolidParameters p = belt(35.0);
  p.mesh.belt.idler_positions = {0.5};
  p.mesh.belt.idler_contact_length = 0.25;
  p.body_acceleration = dem::Vec3(0, 0, -g);
  p.dirichlet = {{0, DirichletKind::fixed, {true, true, true}, {}},
                 {1, DirichletKind::fixed, {true, true, true}, {}}};
  p.roll_supports = {{6, 1e8}, {7, 1e8}, {8, 1e8}};
  ExplicitSolid s(p, MPI_COMM_SELF);
  while (s.time() < 5e-3)
    s.step();
  const dem::Vec3 centre = s.reaction(6), minus = s.reaction(7), plus = s.reaction(8);
  std::printf("centre roll (%.4e, %.4e, %.4e) N, wing rolls (%.4e, %.4e, %.4e) and "
              "(%.4e, %.4e, %.4e) N\n",
              centre.x(), centre.y(), centre.z(), minus.x(), minus.y(), minus.z(), plus.x(),
              plus.y(), plus.z());
  ASSERT_GT(minus.z(), 0.0);
  ASSERT_GT(centre.z(), 0.0);
  EXPECT_NEAR(minus.y() / minus.z(), std::tan(beta), 1e-12);  // pushes the y < 0 wing to +y
  EXPECT_NEAR(plus.y() / plus.z(), -std::tan(beta), 1e-12);
  EXPECT_NEAR(minus.y() + plus.y(), 0.0, 1e-9 * minus.z());
  EXPECT_NEAR(centre.y(), 0.0, 1e-12 * centre.z());
  EXPECT_EQ(centre.x(), 0.0);
}
