// A horizontal rotating drum read from an STL file: the dynamic angle of repose.
//
//   rotating_drum [--output-dir DIR] [--revolutions N] [--particles N]
//
// The driver writes DIR/drum.stl (ASCII): the closed inner surface of a cylinder of radius R and
// length L, axis along y, 48 segments around, each side quad split into two triangles, each end
// cap a fan of 48 triangles around its centre. It reads it back with dem::read_stl (vertices
// merged into a conforming surface) and uses it as one dem::MeshWall with a prescribed rigid
// rotation about the y axis (pivot on the axis). Gravity is −z.
//
// The spheres start on a jittered lattice in the lower part of the drum (fixed seed), settle for
// settle_time with the drum at rest, and then the drum turns at ω for the requested revolutions.
// Every sample_interval the free surface of the bed is measured in the (x, z) cross-section: the
// particles are binned by x, the highest particle top z + r of each bin is the surface height,
// and a least-squares line z = a + b x over the bins with |x| < fit_half_width gives the dynamic
// angle of repose atan(|b|).
//
// Output: DIR/drum.stl, DIR/angle.csv (time, angle), DIR/profile.csv (the last surface profile),
// and, with gnuplot on PATH, DIR/profile.png and DIR/angle.png. Progress with an ETA goes to
// stderr, the summary to stdout.
#include "gnuplot.h"

#include <dem/core/error.h>
#include <dem/system/stepper.h>
#include <dem/system/system.h>
#include <dem/walls/mesh_wall.h>
#include <dem/walls/stl_reader.h>

#include <algorithm>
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
#include <random>
#include <sstream>
#include <string>
#include <unistd.h>
#include <vector>

namespace
{
  namespace fs = std::filesystem;
  using dem::Vec3;
  constexpr double pi = std::numbers::pi;

  // --- the scene --------------------------------------------------------------------------------
  constexpr double drum_radius = 0.1;     // R [m]
  constexpr double drum_length = 0.04;    // L [m], along y
  constexpr unsigned int segments = 48;   // around the circumference
  constexpr double radius = 0.0035;       // mean particle radius [m]
  constexpr double radius_spread = 0.05;  // radii uniform in [1 − s, 1 + s] × radius
  constexpr double g = 9.81;              // [m/s²]
  constexpr double omega = 0.99;          // drum angular speed [rad/s]: Fr = 0.0100
  constexpr double normk = -500.0;        // NORMK < 0: K_n = 500 N/m
  constexpr double ndamp = 0.5;
  constexpr double fric = 0.5;
  constexpr double fricr = 0.05;
  constexpr double time_step_fraction = 0.2;
  constexpr double settle_time = 0.5;     // drum at rest [s]
  constexpr double sample_interval = 0.05; // free-surface sampling while rotating [s]
  constexpr double bin_width = 0.01;      // x bins of the surface profile [m] (≈ 1.4 d)
  constexpr double fit_half_width = 0.5 * drum_radius; // the line is fitted over |x| < this
  constexpr unsigned int seed = 20261214;
  const dem::Material glass{"glass", 1e8, 0.3, 2500.0}; // E, ν only enter Hertz; ρ [kg/m³]

  struct Options
  {
    fs::path output_dir = "output/03_rotating_drum";
    double revolutions = 1.0;
    unsigned int particles = 1500;
  };

  [[noreturn]] void usage(const std::string &why)
  {
    std::cerr << "rotating_drum: " << why << "\n"
              << "usage: rotating_drum [--output-dir DIR] [--revolutions N] [--particles N]\n"
                 "  --revolutions N  drum revolutions after settling, N > 0 (default 1)\n"
                 "  --particles N    number of spheres, 1 <= N <= 2500 (default 1500)\n";
    std::exit(2);
  }

  Options parse(int argc, char **argv)
  {
    Options o;
    for (int k = 1; k < argc; ++k)
      {
        const std::string a = argv[k];
        if (a == "--help" || a == "-h")
          usage("help");
        if (k + 1 >= argc)
          usage("missing value or unknown argument '" + a + "'");
        const std::string v = argv[++k];
        try
          {
            std::size_t used = 0;
            if (a == "--output-dir")
              o.output_dir = v;
            else if (a == "--revolutions")
              {
                o.revolutions = std::stod(v, &used);
                if (used != v.size() || !(o.revolutions > 0.0) || o.revolutions > 100.0)
                  usage("--revolutions must be a number in (0, 100], got '" + v + "'");
              }
            else if (a == "--particles")
              {
                const long n = std::stol(v, &used);
                if (used != v.size() || n < 1 || n > 2500)
                  usage("--particles must be an integer in [1, 2500], got '" + v + "'");
                o.particles = static_cast<unsigned int>(n);
              }
            else
              usage("unknown argument '" + a + "'");
          }
        catch (const std::logic_error &)
          {
            usage("bad value '" + v + "' for " + a);
          }
      }
    return o;
  }


  /// Writes the closed drum (side and both end caps) as an ASCII STL; facet normals point inwards.
  void write_drum_stl(const fs::path &file)
  {
    std::ofstream f(file);
    f << std::setprecision(17);
    auto facet = [&](const Vec3 &a, const Vec3 &b, const Vec3 &c) {
      const Vec3 n = (b - a).cross(c - a).normalized();
      f << "  facet normal " << n.x() << ' ' << n.y() << ' ' << n.z() << "\n    outer loop\n";
      for (const Vec3 *p : {&a, &b, &c})
        f << "      vertex " << p->x() << ' ' << p->y() << ' ' << p->z() << "\n";
      f << "    endloop\n  endfacet\n";
    };
    auto rim = [](const unsigned int k, const double y) {
      const double t = 2.0 * pi * (k % segments) / segments;
      return Vec3(drum_radius * std::cos(t), y, drum_radius * std::sin(t));
    };
    const double h = 0.5 * drum_length;
    f << "solid drum\n";
    for (unsigned int k = 0; k < segments; ++k)
      {
        const Vec3 a0 = rim(k, -h), a1 = rim(k + 1, -h), b0 = rim(k, h), b1 = rim(k + 1, h);
        facet(a0, b0, a1); // side, inward normal
        facet(a1, b0, b1);
        facet(Vec3(0, -h, 0), a0, a1); // cap y = −h, normal +y
        facet(Vec3(0, h, 0), b1, b0);  // cap y = +h, normal −y
      }
    f << "endsolid drum\n";
    if (!f)
      throw std::runtime_error("cannot write " + file.string());
  }

  /// One free-surface measurement.
  struct Surface
  {
    std::vector<double> x, z; ///< bin centres and highest particle top, non-empty bins only
    double a = std::numeric_limits<double>::quiet_NaN(), b = a; ///< fit z = a + b x
    double angle_deg = a;
    unsigned int n_fit = 0;
  };

  Surface measure_surface(const dem::ParticleStore &p)
  {
    const int n_bins = static_cast<int>(std::ceil(2.0 * drum_radius / bin_width));
    std::vector<double> top(n_bins, -std::numeric_limits<double>::infinity());
    for (dem::Index i = 0; i < p.n_particles(); ++i)
      {
        const Vec3 &x = p.position[i];
        const int bin = static_cast<int>(std::floor((x.x() + drum_radius) / bin_width));
        if (bin >= 0 && bin < n_bins)
          top[bin] = std::max(top[bin], x.z() + p.radius[i]);
      }
    Surface s;
    double sx = 0, sz = 0, sxx = 0, sxz = 0;
    for (int k = 0; k < n_bins; ++k)
      {
        if (!std::isfinite(top[k]))
          continue;
        const double xc = -drum_radius + (k + 0.5) * bin_width;
        s.x.push_back(xc);
        s.z.push_back(top[k]);
        if (std::abs(xc) < fit_half_width)
          {
            ++s.n_fit;
            sx += xc;
            sz += top[k];
            sxx += xc * xc;
            sxz += xc * top[k];
          }
      }
    if (s.n_fit >= 3)
      {
        const double n = s.n_fit;
        s.b = (n * sxz - sx * sz) / (n * sxx - sx * sx);
        s.a = (sz - s.b * sx) / n;
        s.angle_deg = std::atan(std::abs(s.b)) * 180.0 / pi;
      }
    return s;
  }

  void write_gnuplot_scripts(const fs::path &dir, const Surface &last, const double fr,
                             const double mean, const double sd)
  {
    {
      std::ofstream gp(dir / "profile.gp");
      gp << std::setprecision(10)
         << "# gnuplot script written by rotating_drum; run it from this directory\n"
            "set terminal pngcairo size 900,900 enhanced font 'Sans,12'\n"
            "set output 'profile.png'\n"
            "set datafile separator ','\n"
            "set title \"Free surface of the bed (last sample), drum cross-section\\nFr = "
         << std::setprecision(3) << fr << ", fitted angle " << std::fixed
         << std::setprecision(1) << last.angle_deg << std::defaultfloat << std::setprecision(10)
         << "°\"\n"
            "set xlabel 'x [m]'\nset ylabel 'z [m]'\n"
            "set size ratio -1\nset grid\n"
            "set xrange [-0.11:0.11]\nset yrange [-0.11:0.11]\n"
            "set key top right box opaque\n"
            "set parametric\nset trange [0:2*pi]\n"
            "R = "
         << drum_radius << "\na = " << last.a << "\nb = " << last.b << "\nw = " << fit_half_width
         << "\n"
            "plot R*cos(t), R*sin(t) with lines lw 2 lc rgb 'gray30' title 'drum (R = 0.1 m)', \\\n"
            "     'profile.csv' using 1:2 with linespoints pt 7 lc rgb '#1f3fbf' "
            "title 'highest particle top per x bin', \\\n"
            "     -w + 2*w*t/(2*pi), a + b*(-w + 2*w*t/(2*pi)) with lines lw 3 lc rgb '#d62728' "
            "title 'least-squares line over |x| < R/2'\n";
    }
    {
      std::ofstream gp(dir / "angle.gp");
      gp << "# gnuplot script written by rotating_drum; run it from this directory\n"
            "set terminal pngcairo size 1000,600 enhanced font 'Sans,12'\n"
            "set output 'angle.png'\n"
            "set datafile separator ','\n"
            "set datafile missing 'nan'\n"
            "set title \"Dynamic angle of repose, Fr = ω^2R/g = "
         << std::setprecision(3) << fr << "\\nmean over the second half of the rotation "
         << std::fixed << std::setprecision(1) << mean << "° ± " << sd << "°\"\n"
         << std::defaultfloat
         << "set xlabel 'time since the drum started turning [s]'\n"
            "set ylabel 'angle [deg]'\nset grid\nset key bottom right box opaque\n"
            "set yrange [0:*]\n"
            "plot 'angle.csv' using 1:2 with linespoints pt 7 ps 0.6 lc rgb '#1f3fbf' "
            "title 'atan(|b|) of the fitted surface line'";
      if (std::isfinite(mean))
        gp << ", \\\n     " << std::setprecision(10) << mean
           << " with lines dt 2 lw 2 lc rgb '#d62728' title 'mean, second half'";
      gp << "\n";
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
          std::cerr << "rotating_drum: cannot create output directory " << o.output_dir << "\n";
          return 1;
        }
      const fs::path dir = fs::absolute(o.output_dir).lexically_normal();

      // --- the drum: write the STL, read it back -------------------------------------------------
      write_drum_stl(dir / "drum.stl");
      dem::MeshWall drum = dem::read_stl((dir / "drum.stl").string());
      drum.name = "drum";
      drum.prescribed_motion = true;
      drum.pivot = Vec3::Zero();
      drum.angular_velocity = Vec3::Zero(); // at rest while the bed settles
      drum.coupling = {.ndamp = ndamp, .tdamp = 0.0, .fric = fric, .fricr = fricr,
                       .normk = normk, .sheark = 2.0 / 7.0};

      dem::System s;
      const unsigned int mat = s.add_material(glass);
      s.contact.normal = dem::NormalModel::linear_lsdyna;
      s.contact.particle = drum.coupling;
      s.gravity = Vec3(0, 0, -g);
      const std::size_t n_nodes = drum.node_position.size(), n_faces = drum.faces.size();
      s.walls.meshes.push_back(std::move(drum));

      // --- particles: jittered lattice in the lower part of the drum, filled from the bottom ----
      std::mt19937_64 rng(seed);
      std::uniform_real_distribution<double> unit(-1.0, 1.0);
      const double r_max = radius * (1.0 + radius_spread);
      const double spacing = 2.2 * r_max;
      const double r_in = drum_radius * std::cos(pi / segments) - 1.1 * r_max; // inscribed polygon
      const double y_max = 0.5 * drum_length - 1.1 * r_max;
      std::vector<Vec3> sites;
      const int nx = static_cast<int>(r_in / spacing);
      const int ny = static_cast<int>(2.0 * y_max / spacing);
      for (int k = -nx; k <= nx; ++k)
        for (int i = -nx; i <= nx; ++i)
          for (int j = 0; j <= ny; ++j)
            {
              const double y = ny > 0 ? -y_max + j * (2.0 * y_max / ny) : 0.0; // spread over L
              const Vec3 x(i * spacing, y, k * spacing);
              if (std::hypot(x.x(), x.z()) <= r_in - 0.1 * radius)
                sites.push_back(x);
            }
      std::stable_sort(sites.begin(), sites.end(),
                       [](const Vec3 &a, const Vec3 &b) { return a.z() < b.z(); });
      if (sites.size() < o.particles)
        usage("at most " + std::to_string(sites.size()) + " particles fit the start lattice");
      double particle_volume = 0.0;
      for (unsigned int n = 0; n < o.particles; ++n)
        {
          const double r = radius * (1.0 + radius_spread * unit(rng));
          const Vec3 jitter = 0.05 * radius * Vec3(unit(rng), unit(rng), unit(rng));
          s.add_particle(sites[n] + jitter, r, mat);
          particle_volume += 4.0 / 3.0 * pi * r * r * r;
        }
      // fill fraction of the drum volume at a bed packing fraction of 0.6
      const double fill = particle_volume / 0.6 / (pi * drum_radius * drum_radius * drum_length);

      dem::StepperOptions so;
      so.time_step_fraction = time_step_fraction;
      so.n_threads = 1;
      auto stepper = dem::make_stepper(s, so);
      const double dt = stepper->time_step();
      const double fr = omega * omega * drum_radius / g;
      const double t_rot = o.revolutions * 2.0 * pi / omega;
      const auto settle_steps = static_cast<unsigned long>(std::ceil(settle_time / dt));
      const auto sample_steps =
          std::max<unsigned long>(1, static_cast<unsigned long>(std::llround(sample_interval / dt)));
      const auto rot_steps = static_cast<unsigned long>(std::ceil(t_rot / dt));
      const unsigned long total = settle_steps + rot_steps;

      std::cout << "rotating_drum: drum R = " << drum_radius << " m, L = " << drum_length
                << " m from " << (dir / "drum.stl").string() << " (" << n_nodes << " nodes, "
                << n_faces << " triangles)\n"
                << "  " << o.particles << " spheres r = " << radius << " m ± "
                << 100 * radius_spread << " %, nominal fill " << std::fixed
                << std::setprecision(1) << 100 * fill << " % (at packing 0.6)\n"
                << std::defaultfloat << std::setprecision(6) << "  NORMK = " << normk << " (K_n = " << -normk
                << " N/m), NDAMP = " << ndamp << ", FRIC = " << fric << ", FRICR = " << fricr
                << " (particles and drum)\n"
                << "  " << stepper->composition() << "\n"
                << "  dt = " << dt << " s (critical " << stepper->critical_time_step().limit
                << " s); settle " << settle_time << " s, then omega = " << omega
                << " rad/s for " << o.revolutions << " rev = " << t_rot << " s; " << total
                << " steps\n"
                << "  Froude number Fr = omega^2 R / g = " << std::setprecision(4) << fr
                << std::defaultfloat << "\n";

      const auto wall0 = std::chrono::steady_clock::now();
      unsigned long done = 0;
      double next_report = 0.0;
      auto progress = [&](const char *phase) {
        const double wall =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
        const double frac = double(done) / double(total);
        if (frac < next_report && done < total)
          return;
        next_report = frac + 0.05;
        const double eta = frac > 0 ? wall * (1.0 - frac) / frac : 0.0;
        std::fprintf(stderr, "  [%3.0f%%] %-8s t = %7.3f s  KE = %.3e J  wall %5.1f s  ETA %5.1f s\n",
                     100 * frac, phase, s.time, s.particles.kinetic_energy(), wall, eta);
      };

      // settle with the drum at rest
      for (unsigned long n = 0; n < settle_steps;)
        {
          const unsigned long m = std::min(sample_steps, settle_steps - n);
          stepper->step(m);
          n += m;
          done += m;
          progress("settle");
        }

      // turn the drum
      s.walls.meshes[0].angular_velocity = Vec3(0, omega, 0);
      const double t_start = s.time;
      std::ofstream angle_csv(dir / "angle.csv");
      angle_csv << "time,angle_deg,slope,intercept,n_bins_fitted\n" << std::setprecision(8);
      std::vector<std::pair<double, double>> samples;
      Surface last;
      for (unsigned long n = 0; n < rot_steps;)
        {
          const unsigned long m = std::min(sample_steps, rot_steps - n);
          stepper->step(m);
          n += m;
          done += m;
          last = measure_surface(s.particles);
          const double t = s.time - t_start;
          angle_csv << t << ',' << last.angle_deg << ',' << last.b << ',' << last.a << ','
                    << last.n_fit << '\n';
          samples.emplace_back(t, last.angle_deg);
          progress("rotate");
        }
      angle_csv.close(); // gnuplot reads it below
      if (!angle_csv)
        throw std::runtime_error("cannot write angle.csv");
      const double wall =
          std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();

      {
        std::ofstream f(dir / "profile.csv");
        f << "x,z_surface\n" << std::setprecision(8);
        for (std::size_t k = 0; k < last.x.size(); ++k)
          f << last.x[k] << ',' << last.z[k] << '\n';
        if (!f)
          throw std::runtime_error("cannot write profile.csv");
      }

      // mean and standard deviation over the second half of the rotation
      double sum = 0, sum2 = 0;
      unsigned int count = 0;
      for (const auto &[t, a] : samples)
        if (t > 0.5 * t_rot && std::isfinite(a))
          {
            sum += a;
            sum2 += a * a;
            ++count;
          }
      const double mean = count ? sum / count : std::numeric_limits<double>::quiet_NaN();
      const double sd =
          count > 1 ? std::sqrt(std::max(0.0, (sum2 - count * mean * mean) / (count - 1))) : 0.0;

      // particles outside the drum (centre farther than R from the axis or past a cap)
      unsigned int outside = 0;
      for (dem::Index i = 0; i < s.particles.n_particles(); ++i)
        {
          const Vec3 &x = s.particles.position[i];
          outside += std::hypot(x.x(), x.z()) > drum_radius ||
                     std::abs(x.y()) > 0.5 * drum_length;
        }

      std::cout << std::fixed << std::setprecision(2) << "\nsummary\n"
                << "  Froude number Fr = " << std::setprecision(4) << fr << " (omega = " << omega
                << " rad/s, R = " << drum_radius << " m)\n"
                << std::setprecision(2) << "  dynamic angle of repose over the second half of the "
                << o.revolutions << " rev: " << mean << " deg +- " << sd << " deg (std, "
                << count << " samples)\n"
                << "  last sample: " << last.angle_deg << " deg from " << last.n_fit
                << " bins; particles outside the drum: " << outside << "\n"
                << "  " << total << " steps of " << o.particles << " particles in "
                << std::setprecision(1) << wall << " s wall time\n"
                << std::defaultfloat;

      write_gnuplot_scripts(dir, last, fr, mean, sd);
      std::cout << "  wrote " << (dir / "drum.stl").string() << "\n        "
                << (dir / "angle.csv").string() << "\n        " << (dir / "profile.csv").string()
                << "\n";
      const examples::PlotResult plot = examples::run_gnuplot(dir, {"profile.gp", "angle.gp"});
      if (plot != examples::PlotResult::no_gnuplot)
        {
          if (plot == examples::PlotResult::failed)
            {
              std::cerr << "rotating_drum: gnuplot failed (profile.gp and angle.gp are in "
                        << dir.string() << ")\n";
              return 1;
            }
          std::cout << "        " << (dir / "profile.png").string() << "\n        "
                    << (dir / "angle.png").string() << "\n";
        }
      else
        std::cout << "  note: gnuplot not found on PATH; skipped the PNGs\n";
      if (outside > 0)
        {
          std::cerr << "rotating_drum: " << outside << " particles left the drum\n";
          return 1;
        }
    }
  catch (const std::exception &e)
    {
      std::cerr << "rotating_drum: error: " << e.what() << "\n";
      return 1;
    }
  return 0;
}
