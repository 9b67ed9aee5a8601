// Scene benchmark "settled_bed" (see ../shared/bench/README.md, relative to the checkout):
// 27 x 27 x 28 = 20412 spheres poured into a 60 x 60 mm box, phase "pour" (default 30000 steps)
// then the timed phase "dense" (default 5000 steps). Prints, per phase, the LAMMPS/LIGGGHTS line
//   Loop time of <s> on <threads> procs for <steps> steps with <N> atoms
// so one parser reads every code, then `particle-steps/s: <x>` and the dense-phase split.
//
// Usage: settled_bed [--law hertz|linear] [--settle N] [--dense N] [--threads T]
//                    [--thermo N] [--normk K] [--write-bed FILE] [--read-bed FILE]
//        mpirun -np P settled_bed_mpi [the same options but --write-bed/--read-bed]
//
// settled_bed_mpi is this program built with DEMFEM_BENCH_MPI: the stepper decomposed over the
// MPI ranks (parallel::RcbDomain), every figure printed by rank 0 for the whole bed ("on P procs"
// counts the ranks). The bed is bitwise the one-process bed: `zmax ... bits` prints the same
// 17 digits on any rank count.
//
// Linear variant: NORMK < 0 (K_n = |NORMK| N/m, the same for pairs and walls), chosen so that the
// critical step of the linear law (for the governing particle pair, m* = m/2, with the NDAMP of
// e = 0.5) equals the Hertz critical step (Rayleigh time) of the same scene: the same Δt = 1e-5 s
// is then the same fraction of the stability limit for both laws. --normk overrides it.
#include <dem/contact/restitution.h>
#include <dem/system/stepper.h>
#include <dem/system/system.h>

#ifdef DEMFEM_BENCH_MPI
#include <parallel/domain.h>

#include <mpi.h>
#endif

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <numbers>
#include <random>
#include <stdexcept>
#include <string>
#include <utility>

#include <time.h>

namespace
{
  struct Options
  {
    std::string law = "hertz";
    unsigned long settle = 30000;
    unsigned long dense = 5000;
    unsigned int threads = 1;
    unsigned long thermo = 2000;
    double normk = 0.0; // 0: derived from the Hertz critical step
    std::string write_bed, read_bed; // checkpoint of x, v, ω after the pour (for profiling)
  };

  [[noreturn]] void usage(const char *argv0)
  {
    std::fprintf(stderr,
                 "usage: %s [--law hertz|linear] [--settle N] [--dense N] [--threads T] "
                 "[--thermo N] [--normk K] [--write-bed FILE] [--read-bed FILE]\n"
                 "  --write-bed: save positions and velocities after the pour; --read-bed: start\n"
                 "  from such a file instead of the lattice (tangential history starts at zero;\n"
                 "  for profiling and quick A/B tests, not for the quoted figure)\n",
                 argv0);
    std::exit(2);
  }

  Options parse(int argc, char **argv)
  {
    Options o;
    for (int a = 1; a < argc; ++a)
      {
        const std::string k = argv[a];
        if (a + 1 >= argc)
          usage(argv[0]);
        const char *v = argv[++a];
        if (k == "--law")
          o.law = v;
        else if (k == "--settle")
          o.settle = std::stoul(v);
        else if (k == "--dense")
          o.dense = std::stoul(v);
        else if (k == "--threads")
          o.threads = static_cast<unsigned int>(std::stoul(v));
        else if (k == "--thermo")
          o.thermo = std::stoul(v);
        else if (k == "--normk")
          o.normk = std::stod(v);
        else if (k == "--write-bed")
          o.write_bed = v;
        else if (k == "--read-bed")
          o.read_bed = v;
        else
          usage(argv[0]);
      }
    if (o.law != "hertz" && o.law != "linear")
      usage(argv[0]);
    if (o.threads == 0)
      o.threads = 1;
    return o;
  }

  constexpr double E = 1.0e7, nu = 0.3, rho = 2500.0, e_rest = 0.5, mu = 0.5, mu_r = 0.1;
  constexpr double radius = 1.0e-3, spacing = 2.2e-3, box = 0.06, dt = 1.0e-5, skin = 2.0e-4;
  constexpr int nx = 27, ny = 27, nz = 28;

  /// The scene with the given particle–particle (and wall) parameters.
  dem::System make_scene(const dem::NormalModel model, const dem::InteractionParameters &ip)
  {
    dem::System s;
    const unsigned int m = s.add_material({"glass-like", E, nu, rho});
    s.contact.normal = model;
    s.contact.sign = dem::NormalForceSign::repulsive_only;
    s.contact.particle = ip;
    s.gravity = dem::Vec3(0.0, 0.0, -9.81);
    auto wall = [&](const char *name, const dem::Vec3 &origin, const dem::Vec3 &normal) {
      dem::PlaneWall w = dem::PlaneWall::infinite(origin, normal);
      w.name = name;
      w.coupling = ip;
      w.material = static_cast<int>(m); // LIGGGHTS: the walls are of atom type 1's material
      s.walls.planes.push_back(w);
    };
    wall("x0", dem::Vec3(0, 0, 0), dem::Vec3::UnitX());
    wall("x1", dem::Vec3(box, 0, 0), -dem::Vec3::UnitX());
    wall("y0", dem::Vec3(0, 0, 0), dem::Vec3::UnitY());
    wall("y1", dem::Vec3(0, box, 0), -dem::Vec3::UnitY());
    wall("z0", dem::Vec3(0, 0, 0), dem::Vec3::UnitZ());
    std::mt19937_64 rng(15485863);
    std::uniform_real_distribution<double> jitter(-0.05e-3, 0.05e-3);
    for (int k = 0; k < nz; ++k)
      for (int j = 0; j < ny; ++j)
        for (int i = 0; i < nx; ++i)
          {
            const dem::Vec3 x((i + 0.5) * spacing + jitter(rng), (j + 0.5) * spacing + jitter(rng),
                              (k + 0.5) * spacing);
            s.add_particle(x, radius, m);
          }
    return s;
  }

  double cpu_seconds()
  {
    timespec t;
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
    return double(t.tv_sec) + 1e-9 * double(t.tv_nsec);
  }

  /// The particles this process owns: all of them without MPI; set once the stepper exists.
  const dem::Stepper *owner = nullptr;
  dem::Index n_owned(const dem::System &s)
  {
    return owner ? owner->n_owned_particles() : s.particles.n_particles();
  }

  int mpi_rank()
  {
#ifdef DEMFEM_BENCH_MPI
    int r = 0;
    MPI_Comm_rank(MPI_COMM_WORLD, &r);
    return r;
#else
    return 0;
#endif
  }

  int mpi_size()
  {
#ifdef DEMFEM_BENCH_MPI
    int r = 1;
    MPI_Comm_size(MPI_COMM_WORLD, &r);
    return r;
#else
    return 1;
#endif
  }

  /// The largest of a value over the ranks (exact), or the value.
  double global_max(double x)
  {
#ifdef DEMFEM_BENCH_MPI
    MPI_Allreduce(MPI_IN_PLACE, &x, 1, MPI_DOUBLE, MPI_MAX, MPI_COMM_WORLD);
#endif
    return x;
  }

  /// Σ over the ranks (for printed diagnostics: the last digits depend on the split).
  double global_sum(double x)
  {
#ifdef DEMFEM_BENCH_MPI
    MPI_Allreduce(MPI_IN_PLACE, &x, 1, MPI_DOUBLE, MPI_SUM, MPI_COMM_WORLD);
#endif
    return x;
  }

  double zmax(const dem::System &s)
  {
    double z = -1e300;
    for (dem::Index i = 0; i < n_owned(s); ++i)
      z = std::max(z, s.particles.position[i].z());
    return global_max(z);
  }

  /// Translational and rotational kinetic energy of the owned particles, over all ranks.
  std::pair<double, double> kinetic_energies(const dem::System &s)
  {
    const auto &p = s.particles;
    double et = 0.0, er = 0.0;
    for (dem::Index i = 0; i < n_owned(s); ++i)
      {
        if (p.inverse_mass[i] != 0.0)
          et += 0.5 * p.mass[i] * p.velocity[i].squaredNorm();
        if (p.inverse_inertia[i] != 0.0)
          er += 0.5 / p.inverse_inertia[i] * p.angular_velocity[i].squaredNorm();
      }
    return {global_sum(et), global_sum(er)};
  }

  double global_count(const dem::System &s) { return global_sum(double(n_owned(s))); }

  void thermo(const dem::System &s, const unsigned long step)
  {
    const auto [ke, rke] = kinetic_energies(s);
    const double z = zmax(s);
    const double n = global_count(s);
    if (mpi_rank() == 0)
      std::printf("%10lu %8.0f %14.6e %14.6e %12.6f\n", step, n, ke, rke, z);
  }

  void barrier()
  {
#ifdef DEMFEM_BENCH_MPI
    MPI_Barrier(MPI_COMM_WORLD);
#endif
  }

  void write_bed(const dem::System &s, const std::string &path)
  {
    std::FILE *f = std::fopen(path.c_str(), "wb");
    if (!f)
      throw std::runtime_error("cannot write " + path);
    const auto &p = s.particles;
    const std::uint64_t n = p.n_particles();
    std::fwrite(&n, sizeof n, 1, f);
    for (dem::Index i = 0; i < p.n_particles(); ++i)
      for (const dem::Vec3 *v : {&p.position[i], &p.velocity[i], &p.angular_velocity[i]})
        std::fwrite(v->data(), sizeof(double), 3, f);
    std::fclose(f);
  }

  void read_bed(dem::System &s, const std::string &path)
  {
    std::FILE *f = std::fopen(path.c_str(), "rb");
    if (!f)
      throw std::runtime_error("cannot read " + path);
    auto &p = s.particles;
    std::uint64_t n = 0;
    if (std::fread(&n, sizeof n, 1, f) != 1 || n != p.n_particles())
      throw std::runtime_error(path + ": not a bed of this scene");
    for (dem::Index i = 0; i < p.n_particles(); ++i)
      for (dem::Vec3 *v : {&p.position[i], &p.velocity[i], &p.angular_velocity[i]})
        if (std::fread(v->data(), sizeof(double), 3, f) != 3)
          throw std::runtime_error(path + ": truncated");
    std::fclose(f);
  }

  /// Runs one phase like a LAMMPS `run`; returns the wall seconds.
  double run_phase(dem::System &s, dem::Stepper &st, const unsigned long n_steps,
                   const unsigned long thermo_every, unsigned long &step, const unsigned threads)
  {
    if (mpi_rank() == 0)
      std::printf("%10s %8s %14s %14s %12s\n", "Step", "Atoms", "KinEng", "c_rke", "v_zmax");
    thermo(s, step);
    barrier();
    const auto t0 = std::chrono::steady_clock::now();
    unsigned long done = 0;
    while (done < n_steps)
      {
        unsigned long chunk = n_steps - done;
        if (thermo_every > 0)
          chunk = std::min(chunk, thermo_every - step % thermo_every);
        st.step(chunk);
        done += chunk;
        step += chunk;
        if ((thermo_every > 0 && step % thermo_every == 0) || done == n_steps)
          thermo(s, step);
      }
    barrier();
    const double sec = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const double n = global_count(s);
    if (mpi_rank() == 0)
      std::printf("Loop time of %g on %u procs for %lu steps with %.0f atoms\n\n", sec,
                  threads * unsigned(mpi_size()), n_steps, n);
    std::fflush(stdout);
    return sec;
  }
} // namespace

int main(int argc, char **argv)
{
#ifdef DEMFEM_BENCH_MPI
  MPI_Init(&argc, &argv);
  // stdout of ranks > 0 is dropped: rank 0 prints the whole bed's figures
  if (mpi_rank() != 0 && !std::freopen("/dev/null", "w", stdout))
    return 1;
#endif
  const Options o = parse(argc, argv);

  // Hertz–Mindlin parameters, also used to derive the linear stiffness
  dem::InteractionParameters hertz;
  hertz.restitution = e_rest;
  hertz.fric = mu;
  hertz.fricr = mu_r;

  dem::System scene;
  const double m = 4.0 / 3.0 * std::numbers::pi * radius * radius * radius * rho;
  const double m_pair = 0.5 * m;
  const double e_star = E / (2.0 * (1.0 - nu * nu)); // same material on both sides, walls too
  const double r_pair = 0.5 * radius;
  if (o.law == "hertz")
    scene = make_scene(dem::NormalModel::hertz, hertz);
  else
    {
      const double t_hertz = dem::critical_time_step(make_scene(dem::NormalModel::hertz, hertz)).limit;
      dem::InteractionParameters lin;
      lin.ndamp = dem::ndamp_for_restitution(e_rest, dem::NormalForceSign::repulsive_only);
      lin.tdamp = lin.ndamp; // Tsuji damps the tangential spring alike
      lin.fric = mu;
      lin.fricr = mu_r;
      // critical step of the pair: (2/ω)(√(1+ζ²) − ζ) = t_hertz, ω = √(K/m*)
      const double z = lin.ndamp;
      const double omega = 2.0 * (std::sqrt(1.0 + z * z) - z) / t_hertz;
      const double k = o.normk != 0.0 ? std::abs(o.normk) : omega * omega * m_pair;
      lin.normk = -k;
      scene = make_scene(dem::NormalModel::linear_lsdyna, lin);
      // what this K means against Hertz, for the record
      const double f_bottom = nz * m * 9.81; // a column's weight
      const double d_settled = std::pow(f_bottom / (4.0 / 3.0 * e_star * std::sqrt(r_pair)), 2.0 / 3.0);
      const double s_settled = 2.0 * e_star * std::sqrt(r_pair * d_settled);
      std::printf("linear law: NORMK = %.6g (K_n = %.6g N/m), NDAMP = TDAMP = %.6f, SHEARK = %.4f\n",
                  lin.normk, k, lin.ndamp, lin.sheark);
      std::printf("  chosen so the linear critical step equals the Hertz one (%.6g s); for "
                  "comparison: Hertz tangent stiffness %.4g N/m at the overlap %.3g m of a "
                  "28-sphere column's weight;\n  contact duration at 0.1 m/s: linear %.4g s, "
                  "Hertz (undamped) %.4g s\n",
                  t_hertz, s_settled, d_settled,
                  dem::contact_duration_linear(k, m_pair, lin.ndamp,
                                               dem::NormalForceSign::repulsive_only),
                  dem::contact_duration_hertz(e_star, r_pair, m_pair, 0.1));
    }

  if (!o.read_bed.empty())
    read_bed(scene, o.read_bed);

  dem::StepperOptions so;
  so.time_step = dt;
  so.skin = skin;
  so.n_threads = o.threads;
#ifdef DEMFEM_BENCH_MPI
  if (!o.read_bed.empty() || !o.write_bed.empty())
    usage(argv[0]); // the bed files hold one process's store
  auto domain = std::make_unique<parallel::RcbDomain>(MPI_COMM_WORLD);
  so.decomposition = domain.get();
#endif
  auto st = dem::make_stepper(scene, so);
  owner = st.get();
  std::printf("settled_bed: %u spheres, law %s, dt = %g s (%.4f of the critical step %.6g s: %s), "
              "skin %g m, %u thread(s)\n\n",
              scene.particles.n_particles(), st->composition().c_str(), st->time_step(),
              st->time_step() / st->critical_time_step().limit, st->critical_time_step().limit,
              st->critical_time_step().governing.c_str(), so.skin, so.n_threads);

  unsigned long step = 0;
  run_phase(scene, *st, o.settle, o.thermo, step, o.threads);
  const double z_pour = zmax(scene);
  std::printf("zmax after pour: %.6f m (bed height, max particle centre z); bits %.17g\n\n",
              z_pour, z_pour);
  if (!o.write_bed.empty())
    write_bed(scene, o.write_bed);

  const dem::PhaseTimes before = st->phase_times();
  const double cpu0 = cpu_seconds();
  const double sec = run_phase(scene, *st, o.dense, o.thermo, step, o.threads);
  const double cpu = global_sum(cpu_seconds() - cpu0);
  const dem::PhaseTimes after = st->phase_times();
  const double n = global_count(scene);
  std::printf("particle-steps/s: %.6g\n", n * double(o.dense) / sec);
  // CPU time of the process: on a loaded machine less noisy than the wall clock (1 thread only)
  std::printf("dense phase CPU time %.4g s (all ranks): %.6g particle-steps per CPU second\n", cpu,
              n * double(o.dense) / cpu);
  const double f = after.force - before.force, nb = after.neighbor - before.neighbor,
               in = after.integrate - before.integrate;
  const double tot = f + nb + in;
  std::printf("dense phase split: force %.4g s (%.1f %%), neighbor %.4g s (%.1f %%), "
              "integrate %.4g s (%.1f %%), other %.4g s; %lu rebuilds in %lu steps\n",
              f, 100.0 * f / sec, nb, 100.0 * nb / sec, in, 100.0 * in / sec, sec - tot,
              after.n_rebuilds - before.n_rebuilds, o.dense);
  // contacts and entries of each rank, summed: a pair that straddles two ranks counts twice
  const double contacts = global_sum(double(st->n_contacts()));
  const double entries = global_sum(double(st->n_neighbor_entries()));
  const double z_end = zmax(scene);
  std::printf("contacts: %.0f pair contacts, %.0f neighbour entries (summed over the ranks); zmax "
              "%.6f m, bits %.17g\n",
              contacts, entries, z_end, z_end);
  if (mpi_size() > 1)
    std::printf("ghosts on rank 0: %u for %u owned\n", scene.particles.n_particles() - n_owned(scene),
                n_owned(scene));
  st.reset();
#ifdef DEMFEM_BENCH_MPI
  domain.reset();
  MPI_Finalize();
#endif
  return 0;
}
