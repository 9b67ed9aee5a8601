// The time-step error map: how accurate an impact and how energy-conserving a gas are at a given
// `Critical fraction` f = Δt / Δt_crit, for the linear LS-DYNA law and Hertz–Mindlin, NDAMP 0–0.7.
// The README's "Time step" section quotes its table; the accepted range, the warning threshold of
// app/src/scene_builder.cpp and the `demfem import` default come from it.
//
//   time_step_map [--out DIR] [--quick]
//
// prints four tables, writes tables 2 and 3 to DIR/time_step_map.dat (from which
// `scripts/update-error-map DIR` regenerates the tables of dem/src/time_step.cpp and the README)
// and, with gnuplot on the PATH, DIR/time_step_map.png (DIR defaults to the current directory):
//  1. stability of the stepper's in-contact map: the largest ωΔt by bisection on the spectral
//     radius of its 3×3 amplification matrix, against dem::critical_omega_dt() (the closed form)
//     and the central-difference form (2/ω)(√(1+ζ²) − ζ) the critical step used before, for the
//     dashpot reading the predicted velocity (kept by the critical step as a margin) and, last
//     column, solved with its own force, as the stepper does (2 for every ζ);
//  2. restitution of a sphere dropped on a plane at 2 m/s, with the moment of touch swept over 16
//     phases of a step (an impact in a real scene begins anywhere inside a step): worst relative
//     error against the closed form (restitution_linear(); the e given for Hertz) and the largest
//     e / e_ref − 1 (> 0: the rebound has more energy than it should);
//  3. a gas of 216 spheres (solid fraction 0.065, rms speed 2 m/s) in a box of six planes:
//     drift of the energy balance KE + E_c + D (dem::energy_balance) per 1e5 steps, relative to
//     the initial kinetic energy, from the mean of the first fifth of the run to the last;
//  4. Hertz: the ω of the contact at its largest overlap against the Rayleigh time, per speed.
#include <dem/contact/restitution.h>
#include <dem/core/error.h>
#include <dem/system/energy.h>
#include <dem/system/stepper.h>
#include <dem/system/system.h>
#include <dem/system/time_step.h>

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <numbers>
#include <random>
#include <string>
#include <vector>

namespace
{
  using dem::Vec3;

  /// Spectral radius of the stepper's in-contact map for ω = 1, damping ratio z (stepper_impl.h:
  /// v^{n+1/2} = vⁿ + ½Δt aⁿ, x' = x + Δt v^{n+1/2}, a' = −x' − 2z·v', v^{n+1} = v^{n+1/2} + ½Δt a'),
  /// with the dashpot's v' predicted, v^{n+1/2} + ½Δt aⁿ (the critical step's margin), or
  /// `solved` with its own force, v' = v^{n+1} (the stepper).
  double spectral_radius(const double dt, const double z, const bool solved = false)
  {
    Eigen::Matrix3d m;
    const double h = 0.5 * dt;
    for (int c = 0; c < 3; ++c)
      {
        Eigen::Vector3d s = Eigen::Vector3d::Zero();
        s[c] = 1.0;
        const double vh = s[1] + h * s[2], x = s[0] + dt * vh;
        const double vp = solved ? (vh - h * x) / (1.0 + 2.0 * z * h) : vh + h * s[2];
        const double a = -x - 2.0 * z * vp;
        m.col(c) << x, vh + h * a, a;
      }
    return m.eigenvalues().cwiseAbs().maxCoeff();
  }

  double measured_limit(const double z, const bool solved = false)
  {
    double lo = 1e-3; // stable: found by a scan first, as the radius need not be monotonic
    while (spectral_radius(lo + 1e-3, z, solved) <= 1.0 + 1e-12 && lo < 4.0)
      lo += 1e-3;
    double hi = lo + 1e-3;
    for (int i = 0; i < 60; ++i)
      {
        const double mid = 0.5 * (lo + hi);
        (spectral_radius(mid, z, solved) <= 1.0 + 1e-12 ? lo : hi) = mid;
      }
    return lo;
  }

  enum class Law
  {
    linear,
    hertz
  };

  constexpr double radius = 0.01, density = 2500.0, v_impact = 2.0;

  dem::System impact_scene(const Law law, const double ndamp)
  {
    dem::System s;
    // linear: NORMK = 1 gives K = κr = 8.3e4 N/m, d_max ≈ 0.07 r at 2 m/s; Hertz: E = 1e9 Pa
    const unsigned mat = s.add_material({"sphere", law == Law::linear ? 1e7 : 1e9, 0.3, density});
    if (law == Law::linear)
      {
        s.contact.normal = dem::NormalModel::linear_lsdyna;
        s.contact.particle.normk = 1.0;
        s.contact.particle.ndamp = ndamp;
      }
    else
      {
        s.contact.normal = dem::NormalModel::hertz;
        s.contact.particle.restitution =
          dem::restitution_linear(ndamp, dem::NormalForceSign::repulsive_only);
      }
    dem::PlaneWall floor = dem::PlaneWall::infinite(Vec3::Zero(), Vec3::UnitZ());
    floor.name = "floor";
    floor.coupling = s.contact.particle;
    s.walls.planes.push_back(floor);
    s.add_particle(Vec3(0, 0, radius), radius, mat, Vec3(0, 0, -v_impact));
    return s;
  }

  /// Restitution of one drop at fraction f, touch at `phase` ∈ (0, 1) of a step.
  double restitution(const Law law, const double ndamp, const double f, const double phase)
  {
    dem::System s = impact_scene(law, ndamp);
    const double dt = f * dem::critical_time_step(s).limit;
    s.particles.position[0].z() += phase * v_impact * dt;
    dem::StepperOptions o;
    o.time_step = dt;
    o.n_threads = 1;
    o.max_overlap_fraction = 0.99; // the largest accepted: the map explores steps near instability
    auto stepper = dem::make_stepper(s, o);
    bool touched = false;
    for (long n = 0; n < 2000000; ++n)
      {
        stepper->step(1);
        const double d = radius - s.particles.position[0].z();
        touched = touched || d > 0.0;
        if (touched && d < 0.0 && s.particles.velocity[0].z() > 0.0 &&
            s.walls.planes[0].force.isZero(0.0))
          return s.particles.velocity[0].z() / v_impact;
      }
    return std::nan("");
  }

  struct ImpactRow
  {
    double e_ref, worst, max_excess;
  };

  ImpactRow impact_row(const Law law, const double ndamp, const double f, const int phases)
  {
    ImpactRow r;
    r.e_ref = dem::restitution_linear(ndamp, dem::NormalForceSign::repulsive_only);
    r.worst = 0.0;
    r.max_excess = -1.0;
    for (int k = 0; k < phases; ++k)
      {
        const double e = restitution(law, ndamp, f, (k + 0.5) / phases);
        const double rel = e / r.e_ref - 1.0;
        r.worst = std::isfinite(e) ? std::max(r.worst, std::abs(rel)) : INFINITY;
        r.max_excess = std::max(r.max_excess, rel);
      }
    return r;
  }

  /// Drift of the energy balance per 1e5 steps relative to the initial kinetic energy.
  double gas_drift(const Law law, const double ndamp, const double f, const long steps)
  {
    dem::System s;
    const unsigned mat = s.add_material({"sphere", law == Law::linear ? 1e7 : 1e9, 0.3, density});
    if (law == Law::linear)
      {
        s.contact.normal = dem::NormalModel::linear_lsdyna;
        s.contact.particle.normk = 1.0;
        s.contact.particle.ndamp = ndamp;
      }
    else
      {
        s.contact.normal = dem::NormalModel::hertz;
        s.contact.particle.restitution =
          dem::restitution_linear(ndamp, dem::NormalForceSign::repulsive_only);
      }
    const int n_side = 6;
    const double spacing = 4.0 * radius, box = n_side * spacing; // solid fraction 0.065
    const Vec3 normals[3] = {Vec3::UnitX(), Vec3::UnitY(), Vec3::UnitZ()};
    for (const Vec3 &n : normals)
      for (const double side : {0.0, 1.0})
        {
          dem::PlaneWall w = dem::PlaneWall::infinite(side * box * n, side == 0.0 ? n : -n);
          w.name = "box";
          w.coupling = s.contact.particle;
          s.walls.planes.push_back(w);
        }
    std::mt19937 rng(7);
    std::normal_distribution<double> g(0.0, v_impact / std::sqrt(3.0));
    for (int i = 0; i < n_side; ++i)
      for (int j = 0; j < n_side; ++j)
        for (int k = 0; k < n_side; ++k)
          s.add_particle(spacing * Vec3(i + 0.5, j + 0.5, k + 0.5), radius, mat,
                         Vec3(g(rng), g(rng), g(rng)));
    dem::StepperOptions o;
    o.time_step_fraction = f;
    o.n_threads = 1;
    o.max_overlap_fraction = 0.99; // the largest accepted: the map explores steps near instability
    o.energy = dem::EnergyTracking::on;
    auto stepper = dem::make_stepper(s, o);
    const double ke0 = s.particles.kinetic_energy();
    // the balance of a step in which contacts are open fluctuates by O((ωΔt)²) of their energy
    // (Verlet conserves a modified energy); the drift is the change of its mean from the first
    // fifth of the run to the last, per 1e5 steps
    const long every = 10, samples = steps / every, window = samples / 5;
    double first = 0.0, last = 0.0;
    try
      {
        for (long k = 0; k < samples; ++k)
          {
            stepper->step(every);
            const double total = dem::energy_balance(s, *stepper).total();
            if (!std::isfinite(total))
              return INFINITY;
            if (k < window)
              first += total / window;
            if (k >= samples - window)
              last += total / window;
          }
      }
    catch (const dem::BlowUp &)
      {
        return INFINITY;
      }
    return (last - first) / ke0 * (1e5 / (static_cast<double>(every) * (samples - window)));
  }
} // namespace

int main(int argc, char **argv)
{
  std::string out_dir = ".";
  bool quick = false;
  for (int i = 1; i < argc; ++i)
    {
      const std::string a = argv[i];
      if (a == "--out" && i + 1 < argc)
        out_dir = argv[++i];
      else if (a == "--quick")
        quick = true;
      else
        {
          std::fprintf(stderr, "usage: time_step_map [--out DIR] [--quick]\n");
          return 2;
        }
    }
  const std::vector<double> ndamps = {0.0, 0.1, 0.3, 0.5, 0.7};
  const std::vector<double> fractions =
    quick ? std::vector<double>{0.1, 0.5}
          : std::vector<double>{0.02, 0.05, 0.1, 0.15, 0.2, 0.3, 0.4, 0.5, 0.7, 0.9, 1.0};
  const int phases = quick ? 4 : 16;
  const long gas_steps = quick ? 2000 : 20000;

  std::printf("1. Stability of the in-contact map (largest omega*dt)\n");
  std::printf("%6s %12s %12s %14s %8s %14s\n", "NDAMP", "eigenvalues", "closed form",
              "old (2/w)(..)", "new/old", "solved dashpot");
  for (const double z : {0.0, 0.1, 0.2, 0.3, 0.5, 0.7, 1.0})
    {
      const double old_limit = 2.0 * (std::sqrt(1.0 + z * z) - z);
      std::printf("%6.2f %12.6f %12.6f %14.6f %8.4f %14.6f\n", z, measured_limit(z),
                  dem::critical_omega_dt(z), old_limit, dem::critical_omega_dt(z) / old_limit,
                  measured_limit(z, true));
    }
  std::printf("(eigenvalues, closed form: the dashpot reading the predicted velocity, the limit\n"
              " the critical step keeps as a margin; solved dashpot: the stepper's)\n");

  std::ofstream data(out_dir + "/time_step_map.dat");
  data << "# law ndamp f worst_restitution_error max_excess gas_drift_per_1e5_steps e_ref\n";
  for (const Law law : {Law::linear, Law::hertz})
    {
      std::printf("\n2./3. %s: restitution at 2 m/s over %d phases of touch, gas drift\n",
                  law == Law::linear ? "linear LS-DYNA" : "Hertz-Mindlin (e from NDAMP)", phases);
      std::printf("%6s %6s %8s %12s %12s %14s\n", "NDAMP", "f", "e_ref", "worst |err|",
                  "max excess", "gas drift/1e5");
      for (const double z : ndamps)
        {
          for (const double f : fractions)
            {
              const ImpactRow r = impact_row(law, z, f, phases);
              const double drift = gas_drift(law, z, f, gas_steps);
              std::printf("%6.1f %6.2f %8.4f %12.3e %+12.3e %+14.3e\n", z, f, r.e_ref, r.worst,
                          r.max_excess, drift);
              std::fflush(stdout);
              data << (law == Law::linear ? "linear" : "hertz") << ' ' << z << ' ' << f << ' '
                   << r.worst << ' ' << r.max_excess << ' ' << drift << ' ' << r.e_ref << '\n';
            }
          data << "\n\n";
        }
    }
  data.close();

  std::printf("\n4. Hertz: omega at the largest overlap times the Rayleigh time, r = %g m\n",
              radius);
  for (const double young : {1e7, 1e9, 7e10})
    for (const double v : {0.2, 2.0, 20.0, 100.0})
      {
        dem::System s = impact_scene(Law::hertz, 0.0);
        s.materials[0].young_modulus = young;
        const double t_r = dem::critical_time_step(s).limit;
        const double e_star = young / (1.0 - 0.09); // rigid wall: E* = E/(1−ν²)
        const double m = s.particles.mass[0];
        const double d = dem::max_overlap_hertz(e_star, radius, m, v);
        const double omega = std::sqrt(2.0 * e_star * std::sqrt(radius * d) / m); // S = 2E*√(Rd)
        std::printf("E = %8.1e Pa  v0 = %6.1f m/s: d_max/r = %9.3e, omega*T_R = %7.4f, "
                    "T_R / t_contact = %7.4f\n",
                    young, v, d / radius, omega * t_r,
                    t_r / dem::contact_duration_hertz(e_star, radius, m, v));
      }

  const std::string plot = out_dir + "/time_step_map.gp";
  std::ofstream gp(plot);
  gp << "set terminal pngcairo size 1400,520 font ',10'\nset output '" << out_dir
     << "/time_step_map.png'\nset multiplot layout 1,2\nset logscale y\nset grid\n"
        "set format y '10^{%L}'\nset xlabel 'Critical fraction f'\n"
        "set key right bottom spacing 0.9 font ',9'\n"
        "set ylabel 'worst restitution error (16 phases, 2 m/s)'\n"
        "set title 'Rebound on a plane'\nset arrow from 0,0.01 to 1,0.01 nohead dt 2\n"
        "plot for [i=0:4] '"
     << out_dir
     << "/time_step_map.dat' index i using 3:4 w lp title sprintf('linear NDAMP %s', "
        "word('0 0.1 0.3 0.5 0.7', i+1)), for [i=5:9] '"
     << out_dir
     << "/time_step_map.dat' index i using 3:4 w lp dt 2 lw 1 title sprintf('Hertz e(NDAMP %s)', "
        "word('0 0.1 0.3 0.5 0.7', i-4))\n"
        "unset arrow\nset title '216-sphere gas in a box'\n"
        "set ylabel '|energy balance drift| / KE_0 per 1e5 steps'\n"
        "plot for [i=0:4] '"
     << out_dir
     << "/time_step_map.dat' index i using 3:(abs($6)) w lp title sprintf('linear NDAMP %s', "
        "word('0 0.1 0.3 0.5 0.7', i+1)), for [i=5:9] '"
     << out_dir
     << "/time_step_map.dat' index i using 3:(abs($6)) w lp dt 2 lw 1 title sprintf('Hertz e(NDAMP "
        "%s)', word('0 0.1 0.3 0.5 0.7', i-4))\nunset multiplot\n";
  gp.close();
  if (std::system(("gnuplot '" + plot + "' 2>/dev/null").c_str()) == 0)
    std::printf("\nwrote %s/time_step_map.png\n", out_dir.c_str());
  else
    std::printf("\ngnuplot failed or is missing: %s/time_step_map.dat holds the data\n",
                out_dir.c_str());
  return 0;
}
