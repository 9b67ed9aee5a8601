// Google Benchmark of the contact laws and of the whole stepper.
//
// 1. BM_Law<Normal, Damping, Tangential, Rolling>: Law::evaluate over 10^4 precomputed contacts
//    (random unit normals, overlaps, relative velocities and spins), storing the force (and the
//    torque parts when the law is rotational) per contact as the stepper does. Items = contacts.
//    BM_HandWritten* are minimal hand-written normal-only kernels: a ContactLaw with None
//    sub-models must time the same (absent physics costs nothing).
// 2. BM_Stepper<law, physics>: the whole velocity-Verlet step of a ~4000-sphere bed in a box,
//    frictionless (3 DOF) against friction + rolling friction (6 DOF), and wet (CAP = 1: liquid
//    bridges, whose reach enlarges the neighbour list), and with the EPSD rolling spring in place of
//    the constant torque (BM_Stepper<…, Epsd = true>). Items = particle-steps.
#include <dem/contact/contact_law.h>
#include <dem/contact/interaction_coefficients.h>
#include <dem/contact/restitution.h>
#include <dem/materials/material.h>
#include <dem/system/stepper.h>
#include <dem/system/system.h>

#include <benchmark/benchmark.h>

#include <cmath>
#include <cstdio>
#include <numbers>
#include <random>
#include <type_traits>
#include <vector>

namespace
{
  using namespace dem;
  using namespace dem::contact;

  constexpr std::size_t n_contacts = 10000;
  constexpr double radius = 1.0e-3, rho = 2500.0, dt = 1.0e-5;
  const Material glass{"glass-like", 1.0e7, 0.3, rho};

  /// K_n of the linear variant (see bench/settled_bed.cpp): critical step = Hertz Rayleigh time.
  constexpr double linear_k = 1700.0;

  ContactModel model_for(const bool hertz)
  {
    ContactModel m;
    m.normal = hertz ? NormalModel::hertz : NormalModel::linear_lsdyna;
    m.particle.restitution = 0.5;
    m.particle.fric = 0.5;
    m.particle.fricr = 0.1;
    m.particle.normk = -linear_k;
    m.particle.ndamp = ndamp_for_restitution(0.5, NormalForceSign::repulsive_only);
    m.particle.tdamp = m.particle.ndamp;
    return m;
  }

  template <class Normal>
  InteractionCoefficients coefficients()
  {
    const ContactModel m = model_for(std::is_same_v<Normal, normal::Hertz>);
    return make_coefficients(m, m.particle, glass, &glass);
  }

  Vec3 random_unit(std::mt19937_64 &rng)
  {
    std::normal_distribution<double> g;
    Vec3 v(g(rng), g(rng), g(rng));
    return v.normalized();
  }

  /// 10^4 contacts of 1 mm spheres: overlaps 1e-6 .. 2e-5 m (none at onset), |v_rel| ≲ 0.1 m/s,
  /// |ω_rel| ≲ 20 rad/s. 30 % slide (tangential slip at t^{n+1/2}), 70 % stick (no slip, so that
  /// their spring stays put and the mix is stationary over the benchmark's repetitions).
  template <class Normal, class Input = ContactInput>
  std::vector<Input> make_inputs()
  {
    const InteractionCoefficients c = coefficients<Normal>();
    std::mt19937_64 rng(42);
    std::uniform_real_distribution<double> overlap(1e-6, 2e-5), u(-1.0, 1.0);
    const double m = 4.0 / 3.0 * std::numbers::pi * radius * radius * radius * rho;
    std::vector<Input> in(n_contacts);
    for (Input &x : in)
      {
        x.normal = random_unit(rng);
        x.overlap = overlap(rng);
        x.v_rel = 0.05 * Vec3(u(rng), u(rng), u(rng));
        const bool slides = rng() % 10 < 3;
        // the half-step slip velocity (tangential spring increment): none for sticking contacts
        x.v_rel_mid = slides ? x.v_rel : Vec3(x.v_rel.dot(x.normal) * x.normal);
        x.omega_rel = 10.0 * Vec3(u(rng), u(rng), u(rng));
        if constexpr (std::is_same_v<Input, RollingSpringInput>)
          {
            // EPSD: the same share rolls (spring fully mobilised), the rest holds (spring
            // elastic, dashpot on the predicted spin); I_r = (2 / (1.4 m r²))⁻¹, equal spheres
            x.omega_roll = x.omega_rel;
            x.omega_roll_mid = slides ? x.omega_rel : Vec3::Zero();
            x.rolling_inertia = 0.7 * m * radius * radius;
          }
        x.m_eff = 0.5 * m;
        x.rolling_radius = radius;
        x.parameter = Normal::pair_parameter(c, radius, radius);
        x.dt = dt;
      }
    return in;
  }

  /// Tangential springs loaded to 30 % of the Coulomb limit, in each contact's tangent plane.
  template <class Normal, class Input>
  std::vector<Vec3> make_history(const std::vector<Input> &in)
  {
    const InteractionCoefficients c = coefficients<Normal>();
    std::mt19937_64 rng(7);
    std::vector<Vec3> xi(in.size());
    for (std::size_t k = 0; k < in.size(); ++k)
      {
        const normal::NormalResponse r = Normal::response(c, in[k].parameter, in[k].overlap);
        Vec3 t = random_unit(rng);
        t -= t.dot(in[k].normal) * in[k].normal;
        xi[k] = (0.3 * c.fric * r.elastic_force / r.tangential_stiffness) * t.normalized();
      }
    return xi;
  }

  template <class Normal, class Damping, class Tangential, class Rolling>
  void BM_Law(benchmark::State &state)
  {
    using Law = ContactLaw<Normal, Damping, Tangential, Rolling>;
    const InteractionCoefficients c = coefficients<Normal>();
    const std::vector<typename Law::Input> in = make_inputs<Normal, typename Law::Input>();
    std::vector<Vec3> xi = make_history<Normal>(in);
    std::vector<Vec3> roll(Law::has_rolling_history ? n_contacts : 0, Vec3::Zero());
    std::vector<Vec3> force(n_contacts), torque(Law::rotational ? n_contacts : 0);
    Vec3 scratch = Vec3::Zero();
    auto evaluate = [&](const std::size_t k, ContactOutput &out) {
      if constexpr (Law::has_rolling_history)
        Law::evaluate(c, in[k], Law::has_tangential ? xi[k] : scratch, roll[k], out);
      else
        Law::evaluate(c, in[k], Law::has_tangential ? xi[k] : scratch, out);
    };
    // warm-up: the sliding contacts reach the Coulomb limit, after which every pass is alike
    for (int pass = 0; pass < 200; ++pass)
      for (std::size_t k = 0; k < n_contacts; ++k)
        {
          ContactOutput out;
          evaluate(k, out);
        }
    for (auto _ : state)
      {
        for (std::size_t k = 0; k < n_contacts; ++k)
          {
            ContactOutput out;
            evaluate(k, out);
            force[k] = out.force;
            if constexpr (Law::rotational)
              {
                Vec3 t = Vec3::Zero();
                if constexpr (Law::has_tangential)
                  t = -in[k].normal.cross(out.tangential);
                if constexpr (Law::has_rolling)
                  t += out.rolling_torque;
                torque[k] = t;
              }
          }
        benchmark::DoNotOptimize(force.data());
        benchmark::DoNotOptimize(torque.data());
        benchmark::ClobberMemory();
      }
    state.SetItemsProcessed(state.iterations() * std::int64_t(n_contacts));
    state.SetLabel(Law::composition());
  }

  /// Dashpot weight at contact onset, as ContactLaw::evaluate applies it (1 after the first step).
  double onset_weight(const double overlap, const double v_n, const double dt)
  {
    const double reach = -dt * v_n;
    return overlap < reach ? 0.5 + overlap / reach : 1.0;
  }

  /// Minimal linear spring–dashpot, normal only: what a hand-written kernel would do.
  void BM_HandWrittenLinearNormal(benchmark::State &state)
  {
    const InteractionCoefficients c = coefficients<normal::LinearLsDyna>();
    const std::vector<ContactInput> in = make_inputs<normal::LinearLsDyna>();
    std::vector<Vec3> force(n_contacts);
    for (auto _ : state)
      {
        for (std::size_t k = 0; k < n_contacts; ++k)
          {
            const ContactInput &x = in[k];
            const double v_n = x.v_rel.dot(x.normal);
            const double w = onset_weight(x.overlap, v_n, x.dt);
            const double f = std::max(x.parameter * x.overlap - w * c.normal_damping *
                                                                  std::sqrt(x.m_eff * x.parameter) * v_n,
                                      0.0);
            force[k] = f * x.normal;
          }
        benchmark::DoNotOptimize(force.data());
        benchmark::ClobberMemory();
      }
    state.SetItemsProcessed(state.iterations() * std::int64_t(n_contacts));
  }

  /// Minimal Hertz + Tsuji, normal only.
  void BM_HandWrittenHertzNormal(benchmark::State &state)
  {
    const InteractionCoefficients c = coefficients<normal::Hertz>();
    const std::vector<ContactInput> in = make_inputs<normal::Hertz>();
    std::vector<Vec3> force(n_contacts);
    for (auto _ : state)
      {
        for (std::size_t k = 0; k < n_contacts; ++k)
          {
            const ContactInput &x = in[k];
            const double a = std::sqrt(x.parameter * x.overlap);
            const double s = 2.0 * c.e_star * a;
            const double v_n = x.v_rel.dot(x.normal);
            const double w = onset_weight(x.overlap, v_n, x.dt);
            const double f = std::max((2.0 / 3.0) * s * x.overlap -
                                        w * c.normal_damping * std::sqrt(x.m_eff * s) * v_n,
                                      0.0);
            force[k] = f * x.normal;
          }
        benchmark::DoNotOptimize(force.data());
        benchmark::ClobberMemory();
      }
    state.SetItemsProcessed(state.iterations() * std::int64_t(n_contacts));
  }

  using Lin = normal::LinearLsDyna;
  using Hz = normal::Hertz;
  using CF = damping::CriticalFraction;
  using Ts = damping::Tsuji;
  using TN = tangential::None;
  using TC = tangential::Coulomb;
  using RN = rolling::None;
  using RC = rolling::ConstantTorque;
  using RE = rolling::Epsd;

  BENCHMARK(BM_HandWrittenLinearNormal);
  BENCHMARK(BM_Law<Lin, CF, TN, RN>);
  BENCHMARK(BM_Law<Lin, CF, TN, RC>);
  BENCHMARK(BM_Law<Lin, CF, TC, RN>);
  BENCHMARK(BM_Law<Lin, CF, TC, RC>);
  BENCHMARK(BM_Law<Lin, CF, TC, RE>);
  BENCHMARK(BM_HandWrittenHertzNormal);
  BENCHMARK(BM_Law<Hz, Ts, TN, RN>);
  BENCHMARK(BM_Law<Hz, Ts, TN, RC>);
  BENCHMARK(BM_Law<Hz, Ts, TC, RN>);
  BENCHMARK(BM_Law<Hz, Ts, TC, RC>);
  BENCHMARK(BM_Law<Hz, Ts, TC, RE>);

  // ---------------------------------------------------------------- whole stepper
  constexpr int bed_n = 16;          // 16 x 16 x 16 = 4096 spheres
  constexpr double bed_spacing = 2.2e-3;
  constexpr double bed_box = bed_n * bed_spacing;

  System bed_scene(const bool hertz, const bool friction)
  {
    System s;
    const unsigned int m = s.add_material(glass);
    s.contact = model_for(hertz);
    if (!friction)
      s.contact.particle.fric = s.contact.particle.fricr = 0.0;
    s.gravity = Vec3(0, 0, -9.81);
    auto wall = [&](const Vec3 &o, const Vec3 &n) {
      PlaneWall w = PlaneWall::infinite(o, n);
      w.coupling = s.contact.particle;
      w.material = static_cast<int>(m);
      s.walls.planes.push_back(w);
    };
    wall(Vec3::Zero(), Vec3::UnitZ()); // the floor
    wall(Vec3::Zero(), Vec3::UnitX());
    wall(Vec3(bed_box, 0, 0), -Vec3::UnitX());
    wall(Vec3::Zero(), Vec3::UnitY());
    wall(Vec3(0, bed_box, 0), -Vec3::UnitY());
    return s;
  }

  /// A bed poured once (frictional Hertz, 12000 steps from a jittered lattice), shared by all.
  const ParticleStore &settled_bed()
  {
    static const ParticleStore bed = [] {
      System s = bed_scene(true, true);
      std::mt19937_64 rng(15485863);
      std::uniform_real_distribution<double> jitter(-0.05e-3, 0.05e-3);
      for (int k = 0; k < bed_n; ++k)
        for (int j = 0; j < bed_n; ++j)
          for (int i = 0; i < bed_n; ++i)
            s.add_particle(Vec3((i + 0.5) * bed_spacing + jitter(rng),
                                (j + 0.5) * bed_spacing + jitter(rng), (k + 0.5) * bed_spacing),
                           radius, 0);
      StepperOptions o;
      o.time_step = dt;
      o.skin = 2e-4;
      o.n_threads = 1;
      auto st = make_stepper(s, o);
      st->step(12000);
      double zmax = 0.0;
      for (const Vec3 &x : s.particles.position)
        zmax = std::max(zmax, x.z());
      std::fprintf(stderr, "stepper bed: %u spheres poured, zmax %.4f m (lattice top %.4f m), "
                           "KE %.3e J, %zu contacts\n",
                   s.particles.n_particles(), zmax, (bed_n - 0.5) * bed_spacing,
                   s.particles.kinetic_energy(), st->n_contacts());
      return s.particles;
    }();
    return bed;
  }

  template <bool Hertz, bool Friction, bool Wet = false, bool Epsd = false>
  void BM_Stepper(benchmark::State &state)
  {
    System s = bed_scene(Hertz, Friction);
    if constexpr (Epsd) // the rolling spring in place of the constant torque
      s.contact.rolling_model = RollingModel::epsd;
    if constexpr (Wet) // water bridges of 1 % of a sphere's volume (cohesion::Capillary)
      {
        s.contact.capillary.wet = true;
        s.contact.capillary.surface_tension = 0.072;
        s.contact.capillary.volume_fraction = 0.01;
      }
    s.particles = settled_bed();
    StepperOptions o;
    o.time_step = dt;
    o.skin = 2e-4;
    o.n_threads = 1;
    auto st = make_stepper(s, o);
    st->step(1); // first neighbour build
    constexpr unsigned long chunk = 20;
    const unsigned long rebuilds0 = st->phase_times().n_rebuilds;
    for (auto _ : state)
      st->step(chunk);
    const double n = s.particles.n_particles();
    state.SetItemsProcessed(state.iterations() * std::int64_t(chunk) * std::int64_t(n));
    state.counters["DOF"] = st->rotational() ? 6 : 3;
    state.counters["contacts/particle"] = double(st->n_contacts()) / n;
    state.counters["rebuilds/1000steps"] =
      1000.0 * double(st->phase_times().n_rebuilds - rebuilds0) /
      double(state.iterations() * chunk);
    state.SetLabel(st->composition());
  }

  BENCHMARK(BM_Stepper<false, false>)->Unit(benchmark::kMillisecond)->MinTime(2.0);
  BENCHMARK(BM_Stepper<false, true>)->Unit(benchmark::kMillisecond)->MinTime(2.0);
  BENCHMARK(BM_Stepper<true, false>)->Unit(benchmark::kMillisecond)->MinTime(2.0);
  BENCHMARK(BM_Stepper<true, true>)->Unit(benchmark::kMillisecond)->MinTime(2.0);
  BENCHMARK(BM_Stepper<false, true, true>)->Unit(benchmark::kMillisecond)->MinTime(2.0);
  BENCHMARK(BM_Stepper<true, true, true>)->Unit(benchmark::kMillisecond)->MinTime(2.0);
  BENCHMARK(BM_Stepper<false, true, false, true>)->Unit(benchmark::kMillisecond)->MinTime(2.0);
  BENCHMARK(BM_Stepper<true, true, false, true>)->Unit(benchmark::kMillisecond)->MinTime(2.0);
} // namespace

BENCHMARK_MAIN();
