// Figure 6 of the LS-DYNA DEM paper: a sphere dropped from 1 m under gravity onto a fixed sphere,
// linear LS-DYNA law (eqs. 5–7), for NDAMP = 0, 0.1, ..., 1.0.
//
//   drop_test [--output-dir DIR] [--sign repulsive|tensile] [--end-time T]
//
// Writes DIR/drop_test.csv (time and the surface gap of the dropped sphere for every NDAMP),
// DIR/restitution.csv (measured first-bounce restitution against dem::restitution_linear, both
// normal-force conventions), DIR/restitution_closed_form.csv (the closed forms on a fine NDAMP
// grid) and, when gnuplot is on PATH, DIR/drop_test.png and DIR/restitution.png.
#include "gnuplot.h"

#include <dem/contact/restitution.h>
#include <dem/core/error.h>
#include <dem/system/stepper.h>
#include <dem/system/system.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <limits>
#include <numbers>
#include <omp.h>
#include <sstream>
#include <string>
#include <unistd.h>
#include <vector>

namespace
{
  namespace fs = std::filesystem;

  // --- the scene --------------------------------------------------------------------------------
  constexpr double radius = 0.05;             // both spheres [m]
  constexpr double drop_height = 1.0;         // initial gap between the two surfaces [m]
  constexpr double g = 9.81;                  // [m/s²]
  constexpr double normk = 0.01;              // NORMK, the paper's suggested default
  constexpr double time_step_fraction = 0.02; // Δt = 0.02 × critical step (> 100 steps per contact)
  constexpr double output_interval = 1e-3;    // sampling of drop_test.csv [s]
  constexpr int n_ndamp = 11;                 // NDAMP = 0, 0.1, ..., 1.0
  const dem::Material rock{"rock", 5e9, 0.25, 2650.0}; // E [Pa], ν, ρ [kg/m³]

  double ndamp_of(const int k)
  {
    return 0.1 * k;
  }

  const char *sign_name(const dem::NormalForceSign s)
  {
    return s == dem::NormalForceSign::repulsive_only ? "repulsive" : "tensile";
  }

  /**
   * Restitution of the same linear contact (stiffness k, mass m against the fixed sphere, damping
   * ratio ndamp) hit at normal speed v0 when gravity g keeps acting during the contact, which the
   * closed form of dem::restitution_linear() leaves out. The overlap obeys
   * d'' = g − ω² d − 2ζω d' (ω² = k/m); the contact ends when d = 0 (tensile) or when
   * k d + D d' = 0 (repulsive only). Integrated with RK4 at 2·10⁵ steps per contact duration, i.e.
   * to round-off; returns 0 when the sphere never leaves (gravity wins over the rebound).
   */
  double restitution_with_gravity(const double ndamp, const dem::NormalForceSign sign,
                                  const double k, const double m, const double v0)
  {
    const double omega = std::sqrt(k / m), z = ndamp;
    const double h = std::numbers::pi / omega / 2e5;
    auto acc = [&](const double d, const double v) {
      return g - omega * omega * d - 2.0 * z * omega * v;
    };
    // end-of-contact function: > 0 while the contact lasts
    auto end = [&](const double d, const double v) {
      return sign == dem::NormalForceSign::tensile_allowed
                 ? d
                 : omega * omega * d + 2.0 * z * omega * v;
    };
    double d = 0.0, v = v0;
    for (long n = 0; n < 50 * 200000L; ++n) // at most 50 contact durations
      {
        const double k1d = v, k1v = acc(d, v);
        const double k2d = v + 0.5 * h * k1v, k2v = acc(d + 0.5 * h * k1d, v + 0.5 * h * k1v);
        const double k3d = v + 0.5 * h * k2v, k3v = acc(d + 0.5 * h * k2d, v + 0.5 * h * k2v);
        const double k4d = v + h * k3v, k4v = acc(d + h * k3d, v + h * k3v);
        const double d1 = d + h / 6.0 * (k1d + 2.0 * k2d + 2.0 * k3d + k4d);
        const double v1 = v + h / 6.0 * (k1v + 2.0 * k2v + 2.0 * k3v + k4v);
        const double f0 = end(d, v), f1 = end(d1, v1);
        if (n > 0 && f1 <= 0.0)
          {
            const double s = f0 / (f0 - f1); // linear interpolation inside the last step
            return -(v + s * (v1 - v)) / v0;
          }
        d = d1;
        v = v1;
      }
    return 0.0;
  }

  /// What one drop gives.
  struct DropResult
  {
    double dt = 0.0, critical = 0.0;
    unsigned long n_steps = 0;
    double v_in = 0.0;  ///< approach speed just before the first contact [m/s]
    double v_out = 0.0; ///< separation speed just after the first contact force vanished [m/s]
    double apex = 0.0;  ///< highest gap after the first contact [m]
    bool separated = false;
    double e_velocity = 0.0; ///< v_out / v_in
    double e_height = 0.0;   ///< sqrt(apex / drop_height)
    double e_gravity = 0.0;  ///< restitution_with_gravity() of this contact
    std::vector<double> gap; ///< gap at t = k × output_interval
    double wall_seconds = 0.0;
    std::string composition;
    double k_n = 0.0, mass = 0.0;
  };

  /// Drops the sphere with NDAMP = ndamp. Records the gap up to end_time (if record) and measures
  /// the first bounce; runs past end_time only as long as the first bounce needs.
  DropResult drop(const double ndamp, const dem::NormalForceSign sign, const double end_time,
                  const bool record)
  {
    const auto wall0 = std::chrono::steady_clock::now();
    dem::System s;
    const unsigned int mat = s.add_material(rock);
    s.contact.normal = dem::NormalModel::linear_lsdyna;
    s.contact.sign = sign;
    s.contact.particle.ndamp = ndamp;
    s.contact.particle.normk = normk;
    s.gravity = dem::Vec3(0.0, 0.0, -g);
    const dem::Index base = s.add_particle(dem::Vec3::Zero(), radius, mat);
    s.particles.fix(base);
    const double z_touch = 2.0 * radius; // centre height of the dropped sphere at first touch
    s.add_particle(dem::Vec3(0.0, 0.0, z_touch + drop_height), radius, mat);
    const dem::ParticleId dropped_id = s.particles.id.back();

    dem::StepperOptions opt;
    opt.time_step_fraction = time_step_fraction;
    opt.n_threads = 1; // two particles: threads would only add overhead
    opt.skin = 0.02;   // fewer neighbour rebuilds during the long free flights
    auto stepper = dem::make_stepper(s, opt);

    DropResult r;
    r.dt = stepper->time_step();
    r.critical = stepper->critical_time_step().limit;
    r.composition = stepper->composition();
    {
      const double kr = rock.bulk_modulus() * radius;
      r.k_n = normk * kr * kr / (kr + kr); // eq. (5)
    }

    dem::Index slot = s.particles.slot_of(dropped_id);
    r.mass = s.particles.mass[slot];
    const dem::Vec3 weight = r.mass * s.gravity;
    const std::size_t n_samples =
        record ? static_cast<std::size_t>(std::floor(end_time / output_interval + 1e-9)) + 1 : 0;
    r.gap.reserve(n_samples);
    auto gap_of = [&] { return s.particles.position[slot].z() - z_touch; };
    double t_prev = s.time, h_prev = gap_of();
    if (record)
      r.gap.push_back(h_prev);

    // first-bounce state machine: falling -> in contact -> flying up -> done
    enum class Phase
    {
      falling,
      contact,
      rising,
      done
    } phase = Phase::falling;
    double v_before = 0.0, t_contact = 0.0;
    constexpr double stuck_after = 0.2; // a contact this long (≫ its ~4 ms duration) has stuck

    while ((record && r.gap.size() < n_samples) || phase != Phase::done)
      {
        const double v_last = s.particles.velocity[slot].z();
        stepper->step(1);
        ++r.n_steps;
        slot = s.particles.slot_of(dropped_id); // slots may change when the list is rebuilt
        const double h = gap_of(), t = s.time, vz = s.particles.velocity[slot].z();
        // contact force on the dropped sphere: total force minus its weight (exactly 0 off contact)
        const bool touching = (s.particles.force[slot] - weight).squaredNorm() > 0.0;
        switch (phase)
          {
          case Phase::falling:
            if (touching)
              {
                phase = Phase::contact;
                v_before = -v_last; // speed at the last step before the force acted
                t_contact = t;
              }
            break;
          case Phase::contact:
            if (!touching)
              {
                phase = Phase::rising;
                r.separated = true;
                r.v_in = v_before;
                r.v_out = vz;
                r.apex = h;
              }
            else if (t - t_contact > stuck_after)
              {
                phase = Phase::done; // never separates: e = 0
                r.v_in = v_before;
              }
            break;
          case Phase::rising:
            r.apex = std::max(r.apex, h);
            if (vz < 0.0 || touching)
              phase = Phase::done;
            break;
          case Phase::done:
            break;
          }
        if (record)
          while (r.gap.size() < n_samples)
            {
              const double ts = static_cast<double>(r.gap.size()) * output_interval;
              if (ts > t)
                break;
              r.gap.push_back(h_prev + (h - h_prev) * (ts - t_prev) / (t - t_prev));
            }
        t_prev = t;
        h_prev = h;
      }
    r.e_gravity =
        restitution_with_gravity(ndamp, sign, r.k_n, r.mass, std::sqrt(2.0 * g * drop_height));
    if (r.separated)
      {
        r.e_velocity = r.v_out / r.v_in;
        r.e_height = std::sqrt(std::max(r.apex, 0.0) / drop_height);
      }
    r.wall_seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
    return r;
  }

  // --- command line -----------------------------------------------------------------------------
  struct Options
  {
    fs::path output_dir = "output/01_drop_test";
    dem::NormalForceSign sign = dem::NormalForceSign::repulsive_only;
    double end_time = 3.0;
  };

  void usage(std::ostream &os)
  {
    os << "usage: drop_test [--output-dir DIR] [--sign repulsive|tensile] [--end-time T]\n"
          "  --output-dir DIR  where the CSV and PNG files go (default output/01_drop_test)\n"
          "  --sign S          normal-force convention of the trajectories: repulsive (default,\n"
          "                    F_n = max(K d + D d', 0)) or tensile (F_n = K d + D d' while d > "
          "0)\n"
          "  --end-time T      simulated time in seconds, 0 < T <= 100 (default 3)\n";
  }

  [[noreturn]] void fail(const std::string &message)
  {
    std::cerr << "drop_test: " << message << "\n";
    usage(std::cerr);
    std::exit(2);
  }

  Options parse(int argc, char **argv)
  {
    Options o;
    for (int i = 1; i < argc; ++i)
      {
        const std::string a = argv[i];
        auto value = [&]() -> std::string {
          if (i + 1 >= argc)
            fail("option " + a + " needs a value");
          return argv[++i];
        };
        if (a == "-h" || a == "--help")
          {
            usage(std::cout);
            std::exit(0);
          }
        else if (a == "--output-dir")
          {
            o.output_dir = value();
            if (o.output_dir.empty())
              fail("--output-dir must not be empty");
          }
        else if (a == "--sign")
          {
            const std::string v = value();
            if (v == "repulsive" || v == "repulsive_only")
              o.sign = dem::NormalForceSign::repulsive_only;
            else if (v == "tensile" || v == "tensile_allowed")
              o.sign = dem::NormalForceSign::tensile_allowed;
            else
              fail("--sign must be 'repulsive' or 'tensile', not '" + v + "'");
          }
        else if (a == "--end-time")
          {
            const std::string v = value();
            std::size_t used = 0;
            double t = std::numeric_limits<double>::quiet_NaN();
            try
              {
                t = std::stod(v, &used);
              }
            catch (const std::exception &)
              {
                used = 0;
              }
            if (used != v.size() || !(t > 0.0 && t <= 100.0))
              fail("--end-time must be a number of seconds with 0 < T <= 100, not '" + v + "'");
            o.end_time = t;
          }
        else
          fail("unknown argument '" + a + "'");
      }
    return o;
  }

  // --- plotting ---------------------------------------------------------------------------------

  std::string fixed(const double x, const int digits)
  {
    std::ostringstream os;
    os << std::fixed << std::setprecision(digits) << x;
    return os.str();
  }

  void write_gnuplot_scripts(const fs::path &dir, const Options &o, const DropResult &ref)
  {
    const bool rep = o.sign == dem::NormalForceSign::repulsive_only;
    {
      // a lower panel zooms on the first impact, if the run gets there
      const double t_impact = std::sqrt(2.0 * drop_height / g);
      const bool zoom = o.end_time > t_impact + 0.01;
      std::ofstream gp(dir / "drop_test.gp");
      gp << "# gnuplot script written by drop_test; run it from this directory\n"
            "set terminal pngcairo size 1200,1050 enhanced font 'Sans,12'\n"
            "set output 'drop_test.png'\n"
            "set datafile separator ','\n"
            "array C[11] = ['#23171b', '#3b4cc0', '#2f9df5', '#1fb5a8', '#20a040', '#8fb31a', "
            "'#d4a600', '#f5821f', '#e04a1a', '#b8200c', '#7a0000']\n"
            "set multiplot title \"Sphere dropped from h_0 = 1 m onto a fixed sphere (r = 5 cm, "
            "linear LS-DYNA law, NORMK = 0.01, "
         << (rep ? "repulsive-only" : "tensile-allowed") << " F_n)\\nmass " << fixed(ref.mass, 3)
         << " kg, K_n = " << fixed(ref.k_n / 1e3, 0)
         << " kN/m, {/Symbol D}t = " << time_step_fraction
         << " {/Symbol \\264} critical step\"\n"
            "set lmargin 12\n set rmargin 16\n"
            "set grid\n"
            "set key at screen 0.995, screen 0.90 right top title 'NDAMP' box\n"
         << (zoom ? "set size 1,0.58\n set origin 0,0.36\n" : "set size 1,0.94\n set origin 0,0\n")
         << "set xlabel 'time t [s]'\n"
            "set ylabel 'gap between the sphere surfaces h [m]'\n"
            "set yrange [-0.05:1.05]\n"
            "set xrange [0:"
         << o.end_time
         << "]\n"
            "plot for [i=2:"
         << n_ndamp + 1
         << "] 'drop_test.csv' using 1:i with lines lw 2 lc rgb C[i-1] "
            "title sprintf('%.1f', (i-2)/10.0)\n"
            "set size 1,0.36\n set origin 0,0\n"
            "unset key\n";
      if (zoom)
        gp << "set title 'zoom on the first bounce (h < 0: the spheres overlap)'\n"
              "set xrange ["
           << t_impact - 0.02 << ":" << std::min(t_impact + 0.3, o.end_time)
           << "]\n"
              "set yrange [-0.008:0.10]\n"
              "plot for [i=2:"
           << n_ndamp + 1
           << "] 'drop_test.csv' using 1:i with lines lw 2 lc rgb C[i-1] notitle, "
              "0 with lines lc rgb 'gray' dt 2 notitle\n";
      gp << "unset multiplot\n";
    }
    {
      std::ofstream gp(dir / "restitution.gp");
      gp << "# gnuplot script written by drop_test; run it from this directory\n"
            "set terminal pngcairo size 1000,1000 enhanced font 'Sans,12'\n"
            "set output 'restitution.png'\n"
            "set datafile separator ','\n"
            "set datafile missing 'nan'\n"
            "set multiplot layout 2,1 title \"First-bounce restitution of the dropped sphere "
            "against dem::restitution\\\\_linear\\n(measured e = v_{out}/v_{in}, the normal speeds "
            "just after / before the contact force acts)\"\n"
            "set lmargin 12\n"
            "set size 1,0.56\n set origin 0,0.38\n"
            "set ylabel 'coefficient of restitution e [-]'\n"
            "set format x ''\n"
            "set xrange [-0.02:1.02]\n"
            "set yrange [0:1.05]\n"
            "set grid\n"
            "set key top right box opaque\n"
            "plot 'restitution_closed_form.csv' using 1:2 with lines lw 2 lc rgb '#1f3fbf' "
            "title 'closed form, repulsive-only (e(1) = e^{-2})', \\\n"
            "     'restitution_closed_form.csv' using 1:3 with lines lw 2 lc rgb '#d62728' "
            "title 'closed form, tensile-allowed (e(1) = 0)', \\\n"
            "     'restitution.csv' using 1:3 with points pt 7 ps 1.5 lc rgb '#1f3fbf' "
            "title 'measured, repulsive-only', \\\n"
            "     'restitution.csv' using 1:8 with points pt 5 ps 1.5 lc rgb '#d62728' "
            "title 'measured, tensile-allowed'\n"
            "set size 1,0.38\n set origin 0,0.0\n"
            "set format x '%g'\n"
            "set xlabel 'NDAMP (fraction of critical damping) [-]'\n"
            "set ylabel 'e - e_{closed form} [-]'\n"
            "set yrange [*:*]\n"
            "set ytics 0.002\n set format y '%.3f'\n"
            "set offsets 0, 0, graph 0.1, graph 0.55\n"
            "set key bottom center maxrows 2 box opaque font ',11'\n"
            "plot 0 with lines lc rgb 'gray' notitle, \\\n"
            "     'restitution.csv' using 1:($3-$2) with linespoints pt 7 lw 1.5 lc rgb '#1f3fbf' "
            "title 'measured, repulsive-only', \\\n"
            "     'restitution.csv' using 1:($8-$7) with linespoints pt 5 lw 1.5 lc rgb '#d62728' "
            "title 'measured, tensile-allowed', \\\n"
            "     'restitution.csv' using 1:($6-$2) with lines dt 2 lw 2 lc rgb '#1f3fbf' "
            "title 'closed form with gravity, repulsive-only', \\\n"
            "     'restitution.csv' using 1:($11-$7) with lines dt 2 lw 2 lc rgb '#d62728' "
            "title 'closed form with gravity, tensile-allowed'\n"
            "unset multiplot\n";
    }
  }
} // namespace

int main(int argc, char **argv)
{
  const Options o = parse(argc, argv);
  try
    {
      std::error_code ec;
      fs::create_directories(o.output_dir, ec);
      if (ec || !fs::is_directory(o.output_dir))
        {
          std::cerr << "drop_test: cannot create output directory " << o.output_dir << ": "
                    << ec.message() << "\n";
          return 1;
        }
      const dem::NormalForceSign other = o.sign == dem::NormalForceSign::repulsive_only
                                             ? dem::NormalForceSign::tensile_allowed
                                             : dem::NormalForceSign::repulsive_only;

      std::cout << "drop_test: sphere (r = " << radius << " m, " << rock.name
                << " E = " << rock.young_modulus << " Pa, nu = " << rock.poisson_ratio
                << ", rho = " << rock.density << " kg/m^3) dropped from a gap of " << drop_height
                << " m onto a fixed sphere, g = " << g << " m/s^2, NORMK = " << normk << "\n"
                << "           trajectories with " << sign_name(o.sign)
                << " F_n up to t = " << o.end_time << " s; first bounce also with "
                << sign_name(other) << " F_n\n\n";

      // trajectories (and first bounce) with the chosen sign, first bounce with the other one
      std::vector<DropResult> main_runs, other_runs;
      const char *table_header =
          " NDAMP  sign        dt [s]     steps    e closed  e closed+g  e measured"
          "  meas/closed-1  meas/(closed+g)-1  sqrt(h1/h0)  wall [s]\n";
      auto percent = [](const double measured, const double reference) {
        std::ostringstream os;
        if (reference > 0.0)
          os << std::showpos << std::fixed << std::setprecision(3)
             << 100.0 * (measured - reference) / reference << "%";
        else
          os << (measured == 0.0 ? "0 (both 0)" : "n/a");
        return os.str();
      };
      auto print = [&](const double z, const dem::NormalForceSign sg, const DropResult &r) {
        const double e_cf = dem::restitution_linear(z, sg);
        std::cout << "  " << std::fixed << std::setprecision(1) << z << "   " << std::setw(9)
                  << std::left << sign_name(sg) << std::right << "  " << std::scientific
                  << std::setprecision(3) << r.dt << "  " << std::setw(7) << r.n_steps << "  "
                  << std::fixed << std::setprecision(5) << std::setw(8) << e_cf << "   "
                  << std::setw(8) << r.e_gravity << "   " << std::setw(8) << r.e_velocity << "   "
                  << std::setw(12) << percent(r.e_velocity, e_cf) << "   " << std::setw(15)
                  << percent(r.e_velocity, r.e_gravity) << "      " << std::setw(8) << r.e_height
                  << "   " << std::setw(6) << std::setprecision(2) << r.wall_seconds
                  << (r.separated ? "" : "  (never separated)") << "\n"
                  << std::defaultfloat;
      };
      // the 22 independent drops run concurrently (one OpenMP thread each, longest first);
      // results do not depend on the number of threads
      main_runs.resize(n_ndamp);
      other_runs.resize(n_ndamp);
      std::string error;
      const auto wall0 = std::chrono::steady_clock::now();
      std::cout << "  running " << 2 * n_ndamp << " drops on " << omp_get_max_threads()
                << " thread(s) ..." << std::flush;
#pragma omp parallel for schedule(dynamic, 1)
      for (int job = 0; job < 2 * n_ndamp; ++job)
        {
          const int k = n_ndamp - 1 - job % n_ndamp; // high NDAMP (small Δt) first
          try
            {
              if (job < n_ndamp)
                main_runs[k] = drop(ndamp_of(k), o.sign, o.end_time, true);
              else
                other_runs[k] = drop(ndamp_of(k), other, o.end_time, false);
            }
          catch (const std::exception &e)
            {
#pragma omp critical(drop_test_error)
              error = e.what();
            }
        }
      if (!error.empty())
        throw std::runtime_error(error);
      std::cout << " done in " << std::fixed << std::setprecision(1)
                << std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count()
                << " s\n\n"
                << std::defaultfloat;
      std::cout << table_header;
      for (int k = 0; k < n_ndamp; ++k)
        print(ndamp_of(k), o.sign, main_runs[k]);
      for (int k = 0; k < n_ndamp; ++k)
        print(ndamp_of(k), other, other_runs[k]);
      std::cout << std::setprecision(6) << "\n  composition: " << main_runs.front().composition
                << "\n"
                << "  mass " << main_runs.front().mass << " kg, K_n = " << main_runs.front().k_n
                << " N/m, impact speed sqrt(2 g h0) = " << std::sqrt(2.0 * g * drop_height)
                << " m/s (measured " << main_runs.front().v_in << " m/s)\n";

      // drop_test.csv: wide format, one gap column per NDAMP
      {
        std::ofstream f(o.output_dir / "drop_test.csv");
        f << "time";
        for (int k = 0; k < n_ndamp; ++k)
          f << ",h_ndamp_" << fixed(ndamp_of(k), 1);
        f << "\n" << std::setprecision(10);
        for (std::size_t i = 0; i < main_runs.front().gap.size(); ++i)
          {
            f << fixed(static_cast<double>(i) * output_interval, 4);
            for (const DropResult &r : main_runs)
              f << "," << r.gap[i];
            f << "\n";
          }
        if (!f)
          throw std::runtime_error("cannot write drop_test.csv");
      }
      // restitution.csv: both conventions side by side
      {
        const std::vector<DropResult> &rep =
            o.sign == dem::NormalForceSign::repulsive_only ? main_runs : other_runs;
        const std::vector<DropResult> &ten =
            o.sign == dem::NormalForceSign::repulsive_only ? other_runs : main_runs;
        std::ofstream f(o.output_dir / "restitution.csv");
        f << "ndamp,e_closed_repulsive,e_measured_repulsive,rel_diff_repulsive,"
             "e_from_height_repulsive,e_closed_gravity_repulsive,"
             "e_closed_tensile,e_measured_tensile,rel_diff_tensile,"
             "e_from_height_tensile,e_closed_gravity_tensile\n"
          << std::setprecision(8);
        for (int k = 0; k < n_ndamp; ++k)
          {
            const double z = ndamp_of(k);
            f << fixed(z, 1);
            for (const auto &[runs, sg] : {std::pair{&rep, dem::NormalForceSign::repulsive_only},
                                           std::pair{&ten, dem::NormalForceSign::tensile_allowed}})
              {
                const DropResult &r = (*runs)[k];
                const double e_cf = dem::restitution_linear(z, sg);
                f << "," << e_cf << "," << r.e_velocity << ",";
                if (e_cf > 0.0)
                  f << (r.e_velocity - e_cf) / e_cf;
                else
                  f << "nan";
                f << "," << r.e_height << "," << r.e_gravity;
              }
            f << "\n";
          }
        if (!f)
          throw std::runtime_error("cannot write restitution.csv");
      }
      // restitution_closed_form.csv: the closed forms on a fine grid, for the plot
      {
        std::ofstream f(o.output_dir / "restitution_closed_form.csv");
        f << "ndamp,e_repulsive,e_tensile\n" << std::setprecision(10);
        for (int i = 0; i <= 200; ++i)
          {
            const double z = i / 200.0;
            f << z << "," << dem::restitution_linear(z, dem::NormalForceSign::repulsive_only) << ","
              << dem::restitution_linear(z, dem::NormalForceSign::tensile_allowed) << "\n";
          }
      }
      write_gnuplot_scripts(o.output_dir, o, main_runs.front());

      const fs::path dir = fs::absolute(o.output_dir).lexically_normal();
      std::cout << "\n  wrote " << (dir / "drop_test.csv").string() << "\n"
                << "        " << (dir / "restitution.csv").string() << "\n"
                << "        " << (dir / "restitution_closed_form.csv").string() << "\n";
      const examples::PlotResult plot = examples::run_gnuplot(dir, {"drop_test.gp", "restitution.gp"});
      if (plot != examples::PlotResult::no_gnuplot)
        {
          if (plot == examples::PlotResult::failed)
            {
              std::cerr << "drop_test: gnuplot failed (the scripts drop_test.gp and "
                           "restitution.gp are in "
                        << dir.string() << ")\n";
              return 1;
            }
          std::cout << "        " << (dir / "drop_test.png").string() << "\n"
                    << "        " << (dir / "restitution.png").string() << "\n";
        }
      else
        std::cout << "  note: gnuplot not found on PATH; skipped the PNGs (run 'gnuplot "
                     "drop_test.gp' and 'gnuplot restitution.gp' in "
                  << dir.string() << " later)\n";
    }
  catch (const std::exception &e)
    {
      std::cerr << "drop_test: error: " << e.what() << "\n";
      return 1;
    }
  return 0;
}
