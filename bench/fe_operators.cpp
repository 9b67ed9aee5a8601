/// @file
/// The FE plugin's internal force on a conveyor-belt mesh, three ways: a Trilinos (Epetra) sparse
/// matrix assembled once and applied; the batched matrix-free kernel that the solver uses (four
/// cells per AVX2 instruction; it also serves St. Venant–Kirchhoff, which no constant matrix
/// can); and deal.II's FEEvaluation cell loop, which it replaced (Debian's deal.II has no SIMD,
/// so that loop runs one cell at a time). Prints one row per element degree: dofs, assembly
/// time, seconds per product each way, the ratios, and the solver's explicit step rate
/// (dof-steps/s) with the linear and the St. Venant–Kirchhoff law.
///
///   build/bench/fe_operators [repetitions]            (one rank)
///   mpirun -np 2 build/bench/fe_operators [repetitions]

#include <fem_plugin/explicit_solid.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <string>

int main(int argc, char **argv)
{
  fem_plugin::MpiSession mpi(argc, argv);
  const unsigned int repetitions = argc > 1 ? std::atoi(argv[1]) : 20;
  int rank = 0;
  MPI_Comm_rank(MPI_COMM_WORLD, &rank);

  // A belt span: 2 m long, 1.2 m wide, 10 mm of rubber (E = 20 MPa, ν = 0.45, ρ = 1100 kg/m³).
  const auto belt = [](const unsigned int degree) {
    fem_plugin::SolidParameters p;
    p.mesh.lower = dem::Vec3(0, 0, 0);
    p.mesh.upper = dem::Vec3(2.0, 1.2, 0.01);
    p.mesh.subdivisions = degree == 1 ? std::array<unsigned int, 3>{200, 120, 2}
                                      : std::array<unsigned int, 3>{100, 60, 1};
    p.degree = degree;
    p.materials = {{20e6, 0.45, 1100.0, fem_plugin::ElasticLaw::linear, {}}};
    p.dirichlet = {{0, fem_plugin::DirichletKind::fixed, {true, true, true}, {}}};
    return p;
  };

  if (rank == 0)
    std::printf("%-6s %9s %10s %12s %12s %12s %14s %9s %9s %16s %16s\n", "degree", "dofs",
                "nonzeros", "assembly[s]", "trilinos[s]", "batched[s]", "FEEvaluation[s]",
                "tri/bat", "FEE/bat", "linear dof-st/s", "SVK dof-st/s");
  for (const unsigned int degree : {1u, 2u})
    {
      fem_plugin::SolidParameters p = belt(degree);
      const fem_plugin::OperatorComparison c =
        fem_plugin::compare_trilinos_and_matrix_free(p, repetitions);
      double rate[2];
      for (const int law : {0, 1})
        {
          p.materials[0].law =
            law == 0 ? fem_plugin::ElasticLaw::linear : fem_plugin::ElasticLaw::st_venant_kirchhoff;
          fem_plugin::ExplicitSolid solid(p);
          const auto start = std::chrono::steady_clock::now();
          solid.step(repetitions);
          const double seconds =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
          rate[law] = double(solid.n_dofs()) * repetitions / seconds;
        }
      if (rank == 0)
        std::printf("Q%-5u %9zu %10zu %12.3f %12.3e %12.3e %14.3e %9.2f %9.2f %16.3e %16.3e\n",
                    degree, c.n_dofs, c.matrix_nonzeros, c.trilinos_assembly_seconds,
                    c.trilinos_apply_seconds, c.matrix_free_apply_seconds,
                    c.fe_evaluation_apply_seconds,
                    c.trilinos_apply_seconds / c.matrix_free_apply_seconds,
                    c.fe_evaluation_apply_seconds / c.matrix_free_apply_seconds, rate[0], rate[1]);
    }
  return 0;
}
