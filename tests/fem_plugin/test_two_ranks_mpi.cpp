/// @file
/// Run on 2 MPI ranks (CTest: fem_plugin_test_two_ranks_mpi_2_ranks): a plate (and a troughed
/// belt on rolls) distributed over both ranks against the same solid solved by each rank alone
/// (MPI_COMM_SELF). The coupled
/// surface must be identical (nodes and faces, bit for bit) and the solution equal to round-off
/// (the ranks sum shared-dof contributions in another order): positions to 1e-10 of the largest
/// displacement, velocities to 1e-8 of the largest velocity, after 300 steps.

#include "solid_fixtures.h"

#include <dem/core/error.h>

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

using namespace fem_plugin;
using fem_plugin::testing::box;
using fem_plugin::testing::uniform_surface_load;

namespace
{
  SolidParameters plate(const unsigned int degree, const ElasticLaw law)
  {
    SolidParameters p = box({1.0, 0.5, 0.02}, {12, 6, 1}, degree, 7e10, 0.33, 2700.0);
    p.dirichlet = {{0, DirichletKind::fixed, {true, true, true}, {}},
                   {1, DirichletKind::fixed, {true, true, true}, {}}};
    p.coupled_boundaries = {5, 4};
    p.body_acceleration = dem::Vec3(0, 0, -9.81);
    p.rayleigh_stiffness = 1e-7;
    p.materials[0].law = law;
    return p;
  }

  struct Snapshot
  {
    std::vector<coupling::SurfaceFace> faces;
    std::vector<dem::Vec3> x, v;
    std::vector<double> m;
    double limit;
    dem::Vec3 reaction;      ///< of the held ends, ids 0 and 1
    dem::Vec3 roll_reaction; ///< of the roll supports, if any
    SolidEnergies energy;
  };

  Snapshot run(const SolidParameters &p, MPI_Comm comm, const double dt, const unsigned int n)
  {
    ExplicitSolid s(p, comm);
    Snapshot out;
    out.limit = s.stable_time_step();
    out.faces.resize(s.n_faces());
    s.faces(out.faces);
    const std::vector<dem::Vec3> load = uniform_surface_load(s, dem::Vec3(0, 0, -500.0));
    for (unsigned int k = 0; k < n; ++k)
      {
        s.set_node_loads(load);
        s.advance(dt);
      }
    out.x.resize(s.n_nodes());
    out.v.resize(s.n_nodes());
    out.m.resize(s.n_nodes());
    s.node_positions(out.x);
    s.node_velocities(out.v);
    s.node_masses(out.m);
    out.reaction = s.reaction(0) + s.reaction(1);
    out.roll_reaction = dem::Vec3::Zero();
    for (const RollSupport &r : p.roll_supports)
      out.roll_reaction += s.reaction(r.boundary_id);
    out.energy = s.energies();
    return out;
  }

  /// How far the 2-rank run is from the 1-rank one: the largest displacement and velocity of the
  /// 1-rank run (from the reference positions X) and the largest differences.
  struct Deviation
  {
    double u_max = 0.0, v_max = 0.0, dx = 0.0, dv = 0.0;
  };

  Deviation deviation(const Snapshot &one, const Snapshot &two, const std::vector<dem::Vec3> &X)
  {
    Deviation d;
    for (std::size_t i = 0; i < one.x.size(); ++i)
      {
        d.u_max = std::max(d.u_max, (one.x[i] - X[i]).norm());
        d.v_max = std::max(d.v_max, one.v[i].norm());
        d.dx = std::max(d.dx, (two.x[i] - one.x[i]).norm());
        d.dv = std::max(d.dv, (two.v[i] - one.v[i]).norm());
      }
    return d;
  }
} // namespace

TEST(TwoRanks, SameSurfaceAndSolutionAsOneRank)
{
  int n_ranks = 0;
  MPI_Comm_size(MPI_COMM_WORLD, &n_ranks);
  ASSERT_EQ(n_ranks, 2) << "run with mpiexec -np 2";
  // Q1 and Q2 St. Venant–Kirchhoff run matrix-free; Q1 linear runs on the Trilinos matrix; Q2
  // with selective mass scaling through the thickness (the plate is one cell thick, so each
  // column of nodes lies on one rank whatever the partition).
  struct Case
  {
    unsigned int degree;
    ElasticLaw law;
    double added_mass;
  };
  const Case cases[] = {{1, ElasticLaw::st_venant_kirchhoff, 0.0},
                        {2, ElasticLaw::st_venant_kirchhoff, 0.0},
                        {1, ElasticLaw::linear, 0.0},
                        {2, ElasticLaw::st_venant_kirchhoff, 7.0}};
  for (const auto &[degree, law, added_mass] : cases)
    {
      SolidParameters p = plate(degree, law);
      p.thickness_mass_scaling = {dem::Vec3(0, 0, 1), added_mass};
      const double dt = 0.8 * ExplicitSolid(p, MPI_COMM_SELF).stable_time_step();
      const Snapshot one = run(p, MPI_COMM_SELF, dt, 300);
      const Snapshot two = run(p, MPI_COMM_WORLD, dt, 300);

      EXPECT_NEAR(two.limit, one.limit, 1e-9 * one.limit);
      ASSERT_EQ(two.faces.size(), one.faces.size());
      for (std::size_t f = 0; f < one.faces.size(); ++f)
        {
          EXPECT_EQ(two.faces[f].nodes, one.faces[f].nodes);
          EXPECT_EQ(two.faces[f].id, one.faces[f].id);
        }
      ASSERT_EQ(two.x.size(), one.x.size());
      const auto [u_max, v_max, dx, dv] =
          deviation(one, two, ExplicitSolid(p, MPI_COMM_SELF).node_reference_positions());
      double dm = 0.0;
      for (std::size_t i = 0; i < one.x.size(); ++i)
        {
          if (std::isinf(one.m[i])) // a clamped node
            EXPECT_TRUE(std::isinf(two.m[i]));
          else
            dm = std::max(dm, std::abs(two.m[i] - one.m[i]) / one.m[i]);
        }
      int rank = 0;
      MPI_Comm_rank(MPI_COMM_WORLD, &rank);
      if (rank == 0)
        std::printf("Q%u %s, added thickness mass %g: largest displacement %.3e m; 2 ranks vs "
                    "1: |dx| %.1e m, |dv| %.1e m/s, mass %.1e, reaction %.3e vs %.3e N\n",
                    degree, law == ElasticLaw::linear ? "linear (Trilinos matrix)" : "SVK (matrix-free)",
                    added_mass, u_max, dx, dv, dm, two.reaction.z(), one.reaction.z());
      EXPECT_GT(u_max, 1e-6); // the plate did deflect
      EXPECT_LT(dx, 1e-10 * u_max);
      EXPECT_LT(dv, 1e-8 * v_max); // velocities carry the round-off of 300 steps' accelerations
      EXPECT_LT(dm, 1e-14);
      EXPECT_NEAR(two.reaction.z(), one.reaction.z(), 1e-9 * std::abs(one.reaction.z()));
      EXPECT_NEAR(two.energy.strain, one.energy.strain, 1e-9 * one.energy.strain);
    }
}

// A troughed belt from the generator (30°, Q2 St. Venant–Kirchhoff, thickness mass scaling along
// the wings' normals) pressed by gravity and a load onto compression-only rolls under its whole
// bottom, its ends held: on 2 ranks as on 1 — the same surface, the same solution to round-off
// (as the plate above), the same roll reaction and strain energy (with the rolls' share).
TEST(TwoRanks, TroughedBeltOnRollsAsOnOneRank)
{
  SolidParameters p = fem_plugin::testing::troughed_belt(2, ElasticLaw::st_venant_kirchhoff);
  p.roll_supports = {{4, 1e8}};
  p.coupled_boundaries = {5};
  p.body_acceleration = dem::Vec3(0, 0, -9.81);
  p.rayleigh_stiffness = 1e-7;
  p.thickness_mass_scaling.added_mass = 7.0;
  const double dt = 0.8 * ExplicitSolid(p, MPI_COMM_SELF).stable_time_step();
  const Snapshot one = run(p, MPI_COMM_SELF, dt, 300);
  const Snapshot two = run(p, MPI_COMM_WORLD, dt, 300);
  EXPECT_NEAR(two.limit, one.limit, 1e-9 * one.limit);
  ASSERT_EQ(two.faces.size(), one.faces.size());
  for (std::size_t f = 0; f < one.faces.size(); ++f)
    EXPECT_EQ(two.faces[f].nodes, one.faces[f].nodes);
  ASSERT_EQ(two.x.size(), one.x.size());
  const auto [u_max, v_max, dx, dv] =
      deviation(one, two, ExplicitSolid(p, MPI_COMM_SELF).node_reference_positions());
  const dem::Vec3 ra = one.roll_reaction, rb = two.roll_reaction;
  int rank = 0;
  MPI_Comm_rank(MPI_COMM_WORLD, &rank);
  if (rank == 0)
    std::printf("troughed belt on rolls: largest displacement %.3e m; 2 ranks vs 1: |dx| %.1e m, "
                "|dv| %.1e m/s; roll reaction %.6e vs %.6e N\n",
                u_max, dx, dv, rb.z(), ra.z());
  EXPECT_GT(u_max, 1e-6); // it did sink into the rolls and sag
  EXPECT_LT(dx, 1e-10 * u_max);
  EXPECT_LT(dv, 1e-8 * v_max);
  EXPECT_GT(ra.z(), 0.0); // the rolls carry it
  EXPECT_NEAR(rb.z(), ra.z(), 1e-9 * ra.z());
  EXPECT_NEAR(rb.y(), ra.y(), 1e-9 * ra.z());
  EXPECT_NEAR(two.energy.strain, one.energy.strain, 1e-9 * one.energy.strain);
}

// A plate four cells thick: the coarse cells are partitioned in their lexicographic order
// (x fastest, z last), so each rank holds two of the layers and every column of nodes through
// the thickness is cut. Thickness mass scaling would need the other rank's dofs every step:
// both ranks refuse it, with the same exception.
TEST(TwoRanks, MassScalingRefusesColumnsCutByThePartition)
{
  SolidParameters p = box({1.0, 0.5, 0.02}, {12, 6, 4}, 1, 7e10, 0.33, 2700.0);
  p.thickness_mass_scaling = {dem::Vec3(0, 0, 1), 3.0};
  EXPECT_THROW(ExplicitSolid(p, MPI_COMM_WORLD), dem::InvalidParameter);
  EXPECT_NO_THROW(ExplicitSolid(p, MPI_COMM_SELF));
}

// The batched internal-force kernel on the cells each rank owns, with the ghost dofs' sums
// exchanged, against deal.II's FEEvaluation cell loop on the same distributed solid: a troughed
// belt (cells at the kinks are not parallelepipeds), Q1 and Q2, St. Venant–Kirchhoff with a
// pretension, at strains of a few per cent. Bound 1e-12 of the largest force.
TEST(TwoRanks, BatchedKernelEqualsFEEvaluation)
{
  for (const unsigned int degree : {1u, 2u})
    {
      SolidParameters p = fem_plugin::testing::troughed_belt(degree, ElasticLaw::st_venant_kirchhoff);
      p.materials[0].initial_stress = {2e5, 0, 0, 0, 0, 0, 0, 0, 0};
      const OperatorComparison c = compare_batched_and_fe_evaluation(p, 2, MPI_COMM_WORLD);
      int rank = 0;
      MPI_Comm_rank(MPI_COMM_WORLD, &rank);
      if (rank == 0)
        std::printf("Q%u on 2 ranks: |f (batched) - f (FEEvaluation)| / |f| = %.2e\n", degree,
                    c.fe_evaluation_relative_difference);
      EXPECT_LT(c.fe_evaluation_relative_difference, 1e-12);
    }
}
