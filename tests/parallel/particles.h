#pragma once
/// @file
/// Helpers of the parallel tests: the same pseudo-random particles on every rank, a rank's share of
/// them, and every rank's particles gathered everywhere as packed records (the brute force).

#include <parallel/decomposition.h>
#include <parallel/particle_record.h>

#include <dem/materials/material.h>
#include <dem/particles/particle_store.h>

#include <mpi.h>

#include <cstdint>
#include <cstring>
#include <map>
#include <random>
#include <vector>

namespace parallel_test
{
  inline int rank(MPI_Comm comm = MPI_COMM_WORLD)
  {
    int r = 0;
    MPI_Comm_rank(comm, &r);
    return r;
  }

  inline int size(MPI_Comm comm = MPI_COMM_WORLD)
  {
    int s = 1;
    MPI_Comm_size(comm, &s);
    return s;
  }

  /// Uniform in [0, 1) from the raw 64 bits (std::uniform_real_distribution is not portable).
  inline double uniform(std::mt19937_64 &g)
  {
    return static_cast<double>(g() >> 11) * 0x1.0p-53;
  }

  /// A vector with components uniform in [a, b).
  inline dem::Vec3 uniform_vec(std::mt19937_64 &g, const double a, const double b)
  {
    return dem::Vec3(a + (b - a) * uniform(g), a + (b - a) * uniform(g), a + (b - a) * uniform(g));
  }

  /**
   * n particles uniform in the box [0, extent], radius 0.004-0.01 m, every per-particle field
   * set to distinct pseudo-random values (so that a lost or swapped field shows), every 17th
   * fixed. The same on every rank for the same seed; ids 0 … n−1.
   */
  inline dem::ParticleStore global_particles(const std::size_t n, const std::uint64_t seed,
                                             const dem::Vec3 &extent = dem::Vec3(1.0, 1.0, 1.0))
  {
    dem::Material m;
    m.name = "test";
    m.young_modulus = 1e7;
    m.poisson_ratio = 0.3;
    m.density = 2500.0;
    std::mt19937_64 g(seed);
    dem::ParticleStore p;
    for (std::size_t k = 0; k < n; ++k)
      {
        const dem::Vec3 x(extent[0] * uniform(g), extent[1] * uniform(g), extent[2] * uniform(g));
        const double r = 0.004 + 0.006 * uniform(g);
        const dem::Index i =
            p.add(x, r, static_cast<unsigned int>(k % 3), m, dem::MassConvention::density,
                  uniform_vec(g, -1.0, 1.0), uniform_vec(g, -10.0, 10.0));
        p.force[i] = uniform_vec(g, -5.0, 5.0);
        p.torque[i] = uniform_vec(g, -0.1, 0.1);
        if (k % 17 == 0)
          p.fix(i);
      }
    return p;
  }

  /// This rank's share of `all` for a start that ignores space: particle k on rank k mod size.
  inline dem::ParticleStore round_robin(const dem::ParticleStore &all,
                                        MPI_Comm comm = MPI_COMM_WORLD)
  {
    std::vector<dem::Index> keep;
    for (dem::Index i = 0; i < all.n_particles(); ++i)
      if (static_cast<int>(i % size(comm)) == rank(comm))
        keep.push_back(i);
    dem::ParticleStore p = all;
    p.select(keep);
    return p;
  }

  /// A particle as every rank sees it after a gather: its record and the rank that held it.
  struct Gathered
  {
    std::vector<std::byte> record;
    int rank = -1;
    dem::Vec3 position, velocity, angular_velocity;
    double radius = 0.0;
  };

  /**
   * Every rank's particles on every rank (MPI_Allgatherv of the packed records), by id; `twins`
   * counts ids met more than once.
   */
  inline std::map<dem::ParticleId, Gathered> gather(const dem::ParticleStore &p, int &twins,
                                                    MPI_Comm comm = MPI_COMM_WORLD)
  {
    std::vector<std::byte> mine;
    for (dem::Index i = 0; i < p.n_particles(); ++i)
      parallel::pack_particle(p, i, mine);
    const int n = static_cast<int>(mine.size());
    std::vector<int> counts(size(comm)), displacements(size(comm));
    MPI_Allgather(&n, 1, MPI_INT, counts.data(), 1, MPI_INT, comm);
    int total = 0;
    for (int q = 0; q < size(comm); ++q)
      {
        displacements[q] = total;
        total += counts[q];
      }
    std::vector<std::byte> all(total);
    MPI_Allgatherv(mine.data(), n, MPI_BYTE, all.data(), counts.data(), displacements.data(),
                   MPI_BYTE, comm);
    std::map<dem::ParticleId, Gathered> by_id;
    twins = 0;
    for (int q = 0; q < size(comm); ++q)
      for (int at = displacements[q]; at < displacements[q] + counts[q];
           at += static_cast<int>(parallel::particle_record_bytes))
        {
          dem::ParticleStore one;
          parallel::unpack_particle(all.data() + at, one);
          Gathered g;
          g.record.assign(all.begin() + at, all.begin() + at + parallel::particle_record_bytes);
          g.rank = q;
          g.position = one.position[0];
          g.velocity = one.velocity[0];
          g.angular_velocity = one.angular_velocity[0];
          g.radius = one.radius[0];
          if (!by_id.emplace(one.id[0], g).second)
            ++twins;
        }
    return by_id;
  }

  /// The test's own count of a flag over the ranks.
  inline int sum_over_ranks(const int local, MPI_Comm comm = MPI_COMM_WORLD)
  {
    int s = 0;
    MPI_Allreduce(&local, &s, 1, MPI_INT, MPI_SUM, comm);
    return s;
  }

  /// Bits of a double, for exact comparisons that also tell −0 from +0.
  inline std::uint64_t bits(const double v)
  {
    std::uint64_t b;
    std::memcpy(&b, &v, sizeof(b));
    return b;
  }
} // namespace parallel_test
