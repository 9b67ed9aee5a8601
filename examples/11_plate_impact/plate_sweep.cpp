/// @file
/// Speed against error for the plate of example 11 (issue 6 §4): runs the scene of
/// plate_scene.h for a sweep of the structure step (fraction of the plate's stable step), of the
/// DEM sub-steps per structure step (and so of the DEM step as a fraction of its critical step)
/// and of the NORMK scaling, and measures for each the error of the plate's centre deflection
/// against a fine reference run, and the wall time of the time loop. Writes sweep.csv and
/// sweep.png and prints the table and the cheapest setting under 1 %.
///
///   plate_sweep [--output-dir DIR] [--duration SECONDS] [--spheres N] [--repeat N] [--quick]
///
/// The error measure is the relative L2 norm of the centre-deflection history over the run,
///   e = ‖w − w_ref‖₂ / ‖w_ref‖₂  (w interpolated linearly onto the reference's step times),
/// which sees amplitude and phase of the whole response; the error of the peak deflection and
/// the max norm ‖w − w_ref‖∞ / ‖w_ref‖∞ are written next to it.

#include "command_line.h"
#include "gnuplot.h"
#include "plate_scene.h"

#include <coupling/staggered_scheme.h>
#include <dem/system/system.h>
#include <fem_plugin/explicit_solid.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

namespace
{
  struct Options
  {
    std::filesystem::path output_dir = "output/11_plate_impact/sweep";
    double duration = 0.005;  ///< [s]: two impacts (at 0 and 2.5 ms) and their ringing
    unsigned int n_spheres = 2;
    unsigned int repeat = 3; ///< runs per setting (1 with --quick); the fastest time loop counts
    bool quick = false;
  };

  /// The ranges of the options: a sweep runs every setting `repeat` times for the whole duration
  /// (the default 5 ms takes minutes), so these are far beyond any useful study, and a value
  /// above them is refused, never truncated.
  constexpr double max_duration = 10.0;           ///< [s]
  constexpr unsigned long max_spheres = 100000;   ///< one sphere per 2.5 ms of the stream
  constexpr unsigned long max_repeat = 1000;

  Options parse(int argc, char **argv)
  {
    Options o;
    bool duration_given = false, spheres_given = false, repeat_given = false;
    examples::CommandLine line(argc, argv);
    while (line.next())
      {
        if (line.is("--output-dir"))
          o.output_dir = line.text();
        else if (line.is("--duration"))
          {
            o.duration = line.number();
            duration_given = true;
          }
        else if (line.is("--spheres"))
          {
            o.n_spheres = static_cast<unsigned int>(line.count(max_spheres));
            spheres_given = true;
          }
        else if (line.is("--repeat"))
          {
            o.repeat = static_cast<unsigned int>(line.count(max_repeat));
            repeat_given = true;
          }
        else if (line.is("--quick"))
          o.quick = true;
        else
          throw std::invalid_argument("unknown option '" + line.current() +
                                      "' (valid: --output-dir DIR, --duration S, --spheres N, "
                                      "--repeat N, --quick)");
      }
    if (o.quick)
      {
        // one impact, its load pulse (~0.1 ms) and a little ringing, five settings
        if (!duration_given)
          o.duration = 3e-4;
        if (!spheres_given)
          o.n_spheres = 1;
        if (!repeat_given)
          o.repeat = 1;
      }
    if (!(o.duration > 0.0 && o.duration <= max_duration))
      {
        char b[160];
        std::snprintf(b, sizeof b, "--duration %g: out of range; valid: 0 < --duration <= %g s",
                      o.duration, max_duration);
        throw std::invalid_argument(b);
      }
    if (o.n_spheres == 0 || o.repeat == 0)
      throw std::invalid_argument("--spheres and --repeat: valid: >= 1");
    return o;
  }

  /// One setting of the sweep.
  struct Setting
  {
    std::string group; ///< what is swept
    std::string label;
    double structure_fraction = 0.9; ///< Δt_s / the plate's stable step
    /// DEM sub-steps per structure step, set through the DEM step Δt_s/m; 0: from dem_fraction.
    unsigned int substeps = 1;
    double dem_fraction = 0.1; ///< of the DEM critical step, when substeps is 0
    double normk_scale = 1.0;  ///< × the default NORMK, sphere–sphere and sphere–plate
  };

  /// What a run measured.
  struct Run
  {
    std::string status = "ok";
    double structure_step = 0.0, substep = 0.0, dem_critical = 0.0, coupled_limit = 0.0;
    unsigned long n_substeps = 0, n_steps = 0;
    double wall = std::numeric_limits<double>::infinity(); ///< time loop only [s], best of repeats
    double cpu = std::numeric_limits<double>::infinity();  ///< its process CPU time [s]
    double peak = 0.0;         ///< max |w| [m]
    std::vector<double> w;     ///< centre deflection at t = n Δt_s, n = 0 … n_steps [m]
  };

  double cpu_seconds()
  {
    timespec t{};
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
    return double(t.tv_sec) + 1e-9 * double(t.tv_nsec);
  }

  /// One run of `s`, merged into `r`: the history is kept from the first run, the times are the
  /// fastest over the runs. A run that fails (refused over a stable step, or blown up) marks `r`.
  void run(const Setting &s, const Options &o, Run &r)
  {
    if (r.status != "ok")
      return;
    try
      {
        fem_plugin::ExplicitSolid solid(plate_scene::plate_parameters());
        dem::System system;
        plate_scene::add_stream(system, o.n_spheres, s.normk_scale);
        coupling::StaggeredOptions options = plate_scene::coupling_options(s.normk_scale);
        options.structure_step_fraction = s.structure_fraction;
        dem::StepperOptions dem_options;
        if (s.substeps > 0) // Δt_d = Δt_s/m, Δt_s as the scheme computes it
          dem_options.time_step =
            s.structure_fraction * solid.stable_time_step() / double(s.substeps);
        else
          dem_options.time_step_fraction = s.dem_fraction;
        coupling::StaggeredScheme scheme(system, solid, dem_options, options);

        const unsigned long n_steps =
          static_cast<unsigned long>(std::ceil(o.duration / scheme.structure_step()));
        std::vector<double> w;
        w.reserve(n_steps + 1);
        double wall = 0.0, cpu = 0.0;
        for (unsigned long n = 0; n <= n_steps; ++n)
          {
            if (n > 0)
              {
                // only the step is timed, not the probe of the deflection
                const auto t0 = std::chrono::steady_clock::now();
                const double c0 = cpu_seconds();
                scheme.advance();
                cpu += cpu_seconds() - c0;
                wall +=
                  std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
              }
            w.push_back(solid.displacement_at(plate_scene::centre()).z());
          }
        r.structure_step = scheme.structure_step();
        r.n_substeps = scheme.n_substeps();
        r.substep = scheme.substep();
        r.dem_critical = scheme.stepper().critical_time_step().limit;
        r.coupled_limit = scheme.coupled_stable_step().limit;
        r.n_steps = n_steps;
        r.wall = std::min(r.wall, wall);
        r.cpu = std::min(r.cpu, cpu);
        if (r.w.empty())
          {
            r.w = std::move(w);
            r.peak = 0.0;
            for (const double x : r.w)
              r.peak = std::max(r.peak, std::abs(x));
          }
      }
    catch (const std::exception &e)
      {
        // reported in the table, not fatal
        r.status = e.what();
        std::replace(r.status.begin(), r.status.end(), ',', ';');
        std::replace(r.status.begin(), r.status.end(), '\n', ' ');
        r.w.clear();
      }
  }

  /// Relative errors of `r` against the reference `ref`.
  struct Errors
  {
    double l2 = std::numeric_limits<double>::quiet_NaN();
    double max = std::numeric_limits<double>::quiet_NaN();
    double peak = std::numeric_limits<double>::quiet_NaN();
  };

  Errors errors(const Run &r, const Run &ref)
  {
    Errors e;
    if (r.w.empty() || ref.w.empty())
      return e;
    // r's history, linear between its steps, at the reference's step times t_j = j Δt_ref up to
    // the common end (both runs reach at least the duration)
    const double t_end = std::min(double(r.n_steps) * r.structure_step,
                                  double(ref.n_steps) * ref.structure_step);
    double diff2 = 0.0, ref2 = 0.0, diff_max = 0.0, ref_max = 0.0;
    for (std::size_t j = 0; j < ref.w.size(); ++j)
      {
        const double t = double(j) * ref.structure_step;
        if (t > t_end * (1.0 + 1e-12))
          break;
        const double x = t / r.structure_step;
        const std::size_t i = std::min(static_cast<std::size_t>(x), r.w.size() - 2);
        const double f = x - double(i);
        const double w = (1.0 - f) * r.w[i] + f * r.w[i + 1];
        const double d = w - ref.w[j];
        diff2 += d * d;
        ref2 += ref.w[j] * ref.w[j];
        diff_max = std::max(diff_max, std::abs(d));
        ref_max = std::max(ref_max, std::abs(ref.w[j]));
      }
    e.l2 = std::sqrt(diff2 / ref2);
    e.max = diff_max / ref_max;
    e.peak = std::abs(r.peak - ref.peak) / ref.peak;
    return e;
  }

  std::string percent(const double x)
  {
    if (std::isnan(x))
      return "-";
    char b[32];
    std::snprintf(b, sizeof b, "%.4f", 100.0 * x);
    return b;
  }
} // namespace

int main(int argc, char **argv)
{
  fem_plugin::MpiSession mpi(argc, argv);
  try
    {
      const Options o = parse(argc, argv);
      std::filesystem::create_directories(o.output_dir);

      // The sweep. At the default NORMK the DEM's critical step (3.6e-5 s) is ~110 × the plate's
      // stable step (3.3e-7 s), so the scheme runs one DEM sub-step at ~0.008 of the critical
      // step whatever the DEM's fraction: the sub-steps are set through the DEM step Δt_s/m.
      // The stiff contact (NORMK × 100, critical step 3.6e-6 s) is the case where the DEM step
      // the fraction gives falls below the structure step and the scheme sub-cycles by itself.
      std::vector<Setting> settings;
      std::size_t reference = 0, stiff_reference = std::numeric_limits<std::size_t>::max();
      const double stiff = 100.0;
      if (o.quick)
        {
          settings = {{"reference", "ref: dt_s 0.45 m 2", 0.45, 2, 0.1, 1.0},
                      {"structure step", "dt_s 0.9 (default)", 0.9, 1, 0.1, 1.0},
                      {"structure step", "dt_s 1.0", 1.0, 1, 0.1, 1.0},
                      {"DEM sub-steps", "m 2", 0.9, 2, 0.1, 1.0},
                      {"NORMK", "NORMK x2", 0.9, 0, 0.1, 2.0}};
        }
      else
        {
          settings.push_back({"reference", "ref: dt_s 0.1125 m 8", 0.1125, 8, 0.1, 1.0});
          for (const double f : {1.0, 0.9, 0.75, 0.6, 0.45, 0.225})
            {
              std::ostringstream l;
              l << "dt_s " << f << (f == 1.0 ? ".0" : "") << (f == 0.9 ? " (default)" : "");
              settings.push_back({"structure step", l.str(), f, 1, 0.1, 1.0});
            }
          for (const unsigned int m : {2u, 4u, 8u})
            settings.push_back({"DEM sub-steps", "m " + std::to_string(m), 0.9, m, 0.1, 1.0});
          for (const unsigned int m : {2u, 4u})
            settings.push_back(
              {"dt_s 1.0 + sub-steps", "dt_s 1.0 m " + std::to_string(m), 1.0, m, 0.1, 1.0});
          settings.push_back({"DEM fraction", "DEM fraction 1.0", 0.9, 0, 1.0, 1.0});
          for (const double k : {0.25, 0.5, 2.0, 5.0, 10.0, stiff})
            {
              std::ostringstream l;
              l << "NORMK x" << k;
              settings.push_back({"NORMK", l.str(), 0.9, 0, 0.1, k});
            }
          stiff_reference = settings.size();
          settings.push_back(
            {"stiff reference", "ref NORMK x100: dt_s 0.1125", 0.1125, 0, 0.1, stiff});
          for (const double f : {0.05, 0.025})
            {
              std::ostringstream l;
              l << "NORMK x100 DEM fraction " << f;
              settings.push_back({"stiff sub-steps", l.str(), 0.9, 0, f, stiff});
            }
        }

      std::printf("plate_sweep: %zu settings, %.3g ms, %u sphere(s), best of %u run(s) each; "
                  "times are of the time loop on a shared machine (noisy)\n",
                  settings.size(), 1e3 * o.duration, o.n_spheres, o.repeat);
      // The repetitions go round the whole sweep, so that a busy spell of the machine slows
      // one run of each setting rather than every run of one. The process CPU time of the loop
      // is kept too: the program is serial, so it is the wall time the loop takes on an idle
      // core, and what is left of the difference after the best of the repeats is contention.
      std::vector<Run> runs(settings.size());
      const auto sweep_start = std::chrono::steady_clock::now();
      // The references (the slowest runs, timed only for the speed-up) run once.
      for (unsigned int rep = 0; rep < o.repeat; ++rep)
        for (std::size_t k = 0; k < settings.size(); ++k)
          {
            if (rep > 0 && (k == reference || k == stiff_reference))
              continue;
            run(settings[k], o, runs[k]);
            const Run &r = runs[k];
            if (r.status == "ok")
              std::printf("  [%u.%2zu] %-30s dt_s %.3e s, m %lu, %lu steps, best %.2f s\n", rep, k,
                          settings[k].label.c_str(), r.structure_step, r.n_substeps, r.n_steps,
                          r.wall);
            else
              std::printf("  [%u.%2zu] %-30s %s\n", rep, k, settings[k].label.c_str(),
                          r.status.c_str());
            std::fflush(stdout);
          }
      const double sweep_seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - sweep_start).count();
      if (runs[reference].status != "ok")
        throw std::runtime_error("the reference run failed: " + runs[reference].status);

      // the table
      const std::filesystem::path csv_path = o.output_dir / "sweep.csv";
      std::ofstream csv(csv_path);
      csv << "group,setting,structure_fraction,structure_step_s,n_substeps,dem_substep_s,"
             "dem_fraction_of_critical,dem_critical_step_s,coupled_stable_step_s,normk_scale,"
             "normk,structure_steps,wall_s,cpu_s,peak_deflection_m,err_l2,err_max,err_peak,"
             "err_l2_same_normk,status\n";
      csv.precision(6);
      std::printf("\n%-20s %-30s %6s %2s %9s %6s %7s %7s %7s %10s %8s %8s %8s %9s\n",
                  "group", "setting", "dt_s", "m", "dt_d/crit", "NORMK", "steps", "wall[s]",
                  "cpu[s]", "peak[m]", "L2 [%]", "max [%]", "peak [%]", "L2same[%]");
      std::vector<Errors> errs(settings.size()), same(settings.size());
      for (std::size_t k = 0; k < settings.size(); ++k)
        {
          const Setting &s = settings[k];
          const Run &r = runs[k];
          errs[k] = errors(r, runs[reference]);
          if (s.normk_scale == 1.0)
            same[k] = errs[k];
          else if (s.normk_scale == stiff && stiff_reference < runs.size())
            same[k] = errors(r, runs[stiff_reference]);
          const double dem_fraction = r.dem_critical > 0.0 ? r.substep / r.dem_critical : 0.0;
          csv << s.group << ',' << s.label << ',' << s.structure_fraction << ','
              << r.structure_step << ',' << r.n_substeps << ',' << r.substep << ','
              << dem_fraction << ',' << r.dem_critical << ',' << r.coupled_limit << ','
              << s.normk_scale << ',' << plate_scene::normk(s.normk_scale) << ',' << r.n_steps
              << ',' << (r.status == "ok" ? r.wall : 0.0) << ','
              << (r.status == "ok" ? r.cpu : 0.0) << ',' << r.peak << ',' << errs[k].l2 << ','
              << errs[k].max << ',' << errs[k].peak << ',' << same[k].l2 << ',' << r.status
              << '\n';
          if (r.status != "ok")
            {
              std::printf("%-20s %-30s %s\n", s.group.c_str(), s.label.c_str(), r.status.c_str());
              continue;
            }
          std::printf("%-20s %-30s %6.4g %2lu %9.2e %6.3g %7lu %7.2f %7.2f %10.4e %8s %8s %8s "
                      "%9s\n",
                      s.group.c_str(), s.label.c_str(), s.structure_fraction, r.n_substeps,
                      dem_fraction, plate_scene::normk(s.normk_scale), r.n_steps, r.wall, r.cpu,
                      r.peak,
                      percent(errs[k].l2).c_str(), percent(errs[k].max).c_str(),
                      percent(errs[k].peak).c_str(), percent(same[k].l2).c_str());
        }
      csv.close();

      // the verdict: the fastest time loop among the settings under 1 % (L2 of the history)
      std::size_t best = settings.size();
      for (std::size_t k = 0; k < settings.size(); ++k)
        if (k != reference && k != stiff_reference && runs[k].status == "ok" &&
            errs[k].l2 < 0.01 && (best == settings.size() || runs[k].wall < runs[best].wall))
          best = k;
      std::printf("\nsweep: %.0f s in all (runs, set-up and reference included)\n", sweep_seconds);
      if (best == settings.size())
        std::printf("verdict: no setting keeps the error under 1 %%\n");
      else
        {
          const Setting &s = settings[best];
          const Run &r = runs[best];
          std::printf("verdict: cheapest setting under 1 %% (relative L2 of the centre-deflection "
                      "history): %s — structure step %.3g × the plate's stable step (%.3e s), %lu "
                      "DEM sub-step(s) of %.3e s, NORMK %.3g; error %.3f %% (peak %.3f %%), %.2f s "
                      "(CPU %.2f s) against %.2f s for the reference (%.1f × faster)\n",
                      s.label.c_str(), s.structure_fraction, r.structure_step, r.n_substeps,
                      r.substep, plate_scene::normk(s.normk_scale), 100 * errs[best].l2,
                      100 * errs[best].peak, r.wall, r.cpu, runs[reference].wall,
                      runs[reference].wall / r.wall);
        }

      // The plot. Left: error against wall time for the steps at the default NORMK (against the
      // reference) and for the stiff contact (against its own fine run). Right: error against
      // the NORMK scale, a change of the model, at the default steps (the time is the same for
      // all of them, so it is written at each point). The references are not drawn.
      struct Point
      {
        std::size_t row;
        std::string label;
      };
      struct Series
      {
        std::string title;
        bool same_normk;          ///< error against the reference of the same NORMK
        const char *placement;    ///< of the point labels
        bool right;               ///< in the right panel
        std::vector<Point> points;
      };
      std::vector<Series> series = {
        {"structure step (m 1)", false, "offset 0,1", false, {}},
        {"DEM sub-steps at dt_s 0.9", false, "offset 0,-1", false, {}},
        {"DEM sub-steps at dt_s 1.0", false, "left offset 1,0.5", false, {}},
        {"DEM fraction 1.0 (m 1)", false, "right offset -1,-0.7", false, {}},
        {"NORMK x100, against its own fine run", true, "offset 0,1", false, {}},
        {"NORMK scaling", false, "left offset 1,0", true, {}}};
      const auto fraction_label = [](const double f) {
        std::ostringstream l;
        l << "dt_s " << f << (f == 1.0 ? ".0" : "");
        return l.str();
      };
      for (std::size_t k = 0; k < settings.size(); ++k)
        {
          const Setting &s = settings[k];
          const Run &r = runs[k];
          if (k == reference || k == stiff_reference || r.status != "ok")
            continue;
          const std::string m = "m " + std::to_string(r.n_substeps);
          if (s.normk_scale != 1.0)
            {
              if (s.group == "NORMK")
                {
                  char time[32];
                  std::snprintf(time, sizeof time, "%.1f s", r.wall);
                  series[5].points.push_back({k, time});
                }
              if (s.normk_scale == stiff && stiff_reference < runs.size())
                series[4].points.push_back({k, m});
            }
          else if (s.group == "structure step")
            {
              series[0].points.push_back({k, fraction_label(s.structure_fraction)});
              // m 1 opens the sub-step series of its step, and is the default on the right
              if (s.structure_fraction == 1.0)
                series[2].points.insert(series[2].points.begin(), {k, ""});
              if (s.structure_fraction == 0.9)
                {
                  series[1].points.insert(series[1].points.begin(), {k, ""});
                  series[5].points.push_back({k, "default"});
                }
            }
          else if (s.substeps > 1)
            series[s.structure_fraction == 1.0 ? 2 : 1].points.push_back({k, m});
          else
            series[3].points.push_back({k, "DEM fraction 1.0"});
        }
      for (Series &p : series)
        if (p.points.size() == 1 && p.points[0].label.empty())
          p.points.clear(); // only the opening point: no sub-step was run
      std::sort(series[5].points.begin(), series[5].points.end(),
                [&](const Point &a, const Point &b) {
                  return settings[a.row].normk_scale < settings[b.row].normk_scale;
                });
      double t_min = std::numeric_limits<double>::infinity(), t_max = 0.0;
      for (const Series &p : series)
        if (!p.right)
          for (const Point &q : p.points)
            {
              t_min = std::min(t_min, std::min(runs[q.row].cpu, runs[q.row].wall));
              t_max = std::max(t_max, runs[q.row].wall);
            }
      bool plotted_any = false;
      {
        // only the series with points are written: gnuplot's `index` does not count empty ones
        std::ofstream dat(o.output_dir / "sweep_plot.dat");
        dat.precision(6);
        std::vector<int> index(series.size(), -1);
        int n_written = 0;
        for (std::size_t g = 0; g < series.size(); ++g)
          {
            const Series &p = series[g];
            if (p.points.empty())
              continue;
            index[g] = n_written++;
            dat << "# " << p.title << ": wall time [s], error [%], CPU time [s], label, NORMK "
                                      "scale\n";
            for (const Point &q : p.points)
              {
                const Errors &e = p.same_normk ? same[q.row] : errs[q.row];
                // log axes: an error of 0 (identical to the reference) is drawn at 1e-6 %
                dat << runs[q.row].wall << ' ' << std::max(1e-6, 100 * e.l2) << ' '
                    << std::min(runs[q.row].cpu, runs[q.row].wall) << " \"" << q.label << "\" "
                    << settings[q.row].normk_scale << '\n';
              }
            dat << "\n\n";
          }
        std::ofstream gp(o.output_dir / "sweep.gp");
        gp << "set terminal pngcairo size 1500,700 noenhanced\nset output 'sweep.png'\n"
              "set grid\nset format x '%g'\nset format y '%g'\n"
              "set arrow 1 from graph 0, first 1 to graph 1, first 1 nohead dt 2 lc rgb 'red'\n"
              "set multiplot layout 1,2 title 'plate impact, "
           << 1e3 * o.duration << " ms, " << o.n_spheres
           << " sphere(s): relative L2 error of the centre-deflection history "
              "(red: 1 %)'\n";
        for (const bool right : {false, true})
          {
            if (right)
              gp << "set title 'NORMK scaling at the default steps (a change of the model); "
                    "labels: wall time'\n"
                    "set xlabel 'NORMK / default NORMK (0.01)'\nset ylabel 'error [%]'\n"
                    "set xtics (0.1, 0.25, 0.5, 1, 2, 5, 10, 20, 50, 100)\n"
                    "set xrange [0.15:200]\nset key bottom right\n";
            else
              gp << "set title 'steps at the default NORMK, against the reference'\n"
                    "set xlabel 'wall time of the time loop [s], best of the repeats (bar: back "
                    "to its CPU time; shared machine)'\n"
                    "set ylabel 'centre-deflection error [%]'\n"
                    "set xtics (0.1, 0.2, 0.3, 0.5, 1, 2, 3, 4, 5, 6, 8, 10, 15, 20, 30, 50, "
                    "100)\n"
                    "set xrange ["
                 << t_min / 1.15 << ':' << t_max * 1.25 << "]\nset key bottom left\n";
            gp << "set logscale xy\n";
            std::string clauses;
            for (std::size_t g = 0; g < series.size(); ++g)
              if (series[g].right == right && index[g] >= 0)
                {
                  const std::string data = "'sweep_plot.dat' index " + std::to_string(index[g]);
                  const std::string colour = " lc " + std::to_string(g + 1);
                  const std::string x = right ? "5" : "1";
                  if (!clauses.empty())
                    clauses += ", \\\n     ";
                  if (!right)
                    clauses += data + " using 1:2:3:1 with xerrorbars pt 7 ps 1.3" + colour +
                               " notitle, ";
                  clauses += data + " using " + x + ":2 with linespoints pt 7 ps 1.3" + colour +
                             " title '" + series[g].title + "', " + data + " using " + x +
                             ":2:4 with labels " + series[g].placement + " font ',9' notitle";
                }
            if (clauses.empty())
              gp << "unset logscale\nplot [0:1] [0:1] -1 notitle\n"; // an empty panel
            else
              {
                gp << "plot " << clauses << "\n";
                plotted_any = true;
              }
          }
        gp << "unset multiplot\n";
      }
      if (plotted_any)
        {
          const examples::PlotResult plot = examples::run_gnuplot(o.output_dir, {"sweep.gp"});
          if (plot == examples::PlotResult::failed)
            std::cerr << "plate_sweep: gnuplot failed on sweep.gp\n";
        }
      std::printf("written: %s (sweep.csv, sweep.png)\n", o.output_dir.c_str());
    }
  catch (const std::exception &e)
    {
      std::cerr << "plate_sweep: " << e.what() << '\n';
      return 1;
    }
  return 0;
}
