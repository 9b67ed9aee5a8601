/// @file
/// Cost of the distributed DEM's bookkeeping (parallel/, issue 16) with no stepping: N particles
/// uniform in the unit cube (radius 4-10 mm), dealt round-robin to the ranks, then Zoltan's RCB,
/// the first migration (most particles move), the ghost build for the cut-off h, the forward
/// update, and a second RCB + migration where nothing moves (a rebuild step). Prints seconds per
/// phase (slowest rank; a barrier before each clock) and the ghosts as a share of N with the
/// bytes sent per update.
///
///   mpirun -np 2 build/bench/parallel_exchange [N = 200000] [h = 0.015]

#include <parallel/decomposition.h>
#include <parallel/ghosts.h>
#include <parallel/migration.h>
#include <parallel/reductions.h>

#include <dem/materials/material.h>
#include <dem/particles/particle_store.h>

#include <mpi.h>

#include <chrono>
#include <cstdio>
#include <random>
#include <string>

namespace
{
  double now()
  {
    MPI_Barrier(MPI_COMM_WORLD);
    return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch())
        .count();
  }

  double uniform(std::mt19937_64 &g)
  {
    return static_cast<double>(g() >> 11) * 0x1.0p-53;
  }
} // namespace

int main(int argc, char **argv)
{
  MPI_Init(&argc, &argv);
  {
    int rank = 0, size = 1;
    MPI_Comm_rank(MPI_COMM_WORLD, &rank);
    MPI_Comm_size(MPI_COMM_WORLD, &size);
    const std::size_t n = argc > 1 ? std::stoul(argv[1]) : 200000;
    const double h = argc > 2 ? std::stod(argv[2]) : 0.015;
    dem::Material m{"bench", 1e7, 0.3, 2500.0};
    dem::ParticleStore all;
    std::mt19937_64 g(5);
    for (std::size_t k = 0; k < n; ++k)
      {
        const dem::Vec3 x(uniform(g), uniform(g), uniform(g));
        all.add(x, 0.004 + 0.006 * uniform(g), 0, m);
      }
    std::vector<dem::Index> keep;
    for (dem::Index i = 0; i < all.n_particles(); ++i)
      if (static_cast<int>(i % size) == rank)
        keep.push_back(i);
    dem::ParticleStore mine = all;
    mine.select(keep);
    all = dem::ParticleStore();

    parallel::RcbDecomposition d(MPI_COMM_WORLD);
    parallel::GhostLayer ghosts;
    const double t0 = now();
    d.compute(mine.position, mine.id);
    const double t1 = now();
    const parallel::MigrationCounts first = parallel::migrate(mine, d);
    const double t2 = now();
    ghosts.build(mine, d, h);
    const double t3 = now();
    const int updates = 20;
    for (int k = 0; k < updates; ++k)
      ghosts.update(mine);
    const double t4 = now();
    d.compute(mine.position, mine.id);
    const double t5 = now();
    parallel::migrate(mine, d);
    const double t6 = now();

    const std::uint64_t n_ghosts =
        parallel::global_count(MPI_COMM_WORLD, ghosts.ghosts().n_particles());
    const std::uint64_t moved = parallel::global_count(MPI_COMM_WORLD, first.sent);
    if (rank == 0)
      std::printf("%d ranks, N = %zu, h = %g m: RCB %.4f s, first migration %.4f s (%llu moved), "
                  "ghost build %.4f s, update %.5f s, RCB again %.4f s, migration with nothing "
                  "to move %.4f s; ghosts %llu = %.2f %% of N, %.0f bytes per update per rank\n",
                  size, n, h, t1 - t0, t2 - t1, static_cast<unsigned long long>(moved), t3 - t2,
                  (t4 - t3) / updates, t5 - t4, t6 - t5, static_cast<unsigned long long>(n_ghosts),
                  100.0 * static_cast<double>(n_ghosts) / static_cast<double>(n),
                  static_cast<double>(n_ghosts * parallel::ghost_update_bytes) / size);
  }
  MPI_Finalize();
  return 0;
}
