#include <app/input_error.h>
#include <app/prm_text.h>
#include <app/scene_file.h>
#include <app/sweep.h>

#include "run_jobs.h"

#include <app/output.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <limits>
#include <map>
#include <ostream>
#include <sstream>

namespace app
{
  namespace
  {
    namespace fs = std::filesystem;

    /// The numerical settings a sweep may vary.
    const std::map<std::string, std::pair<double, double>> &sweep_entries()
    {
      static const std::map<std::string, std::pair<double, double>> e = {
        {"Time/Critical fraction", {0.0, 1.0}},
        {"Contact/NORMK", {0.0, 1e6}},
        {"Structure 1/Time step fraction", {0.0, 1.0}},
        {"Coarse graining/Scale factor", {0.0, 1e3}}};
      return e;
    }

    void apply(Scene &s, const std::string &entry, const double v)
    {
      if (entry == "Time/Critical fraction")
        {
          s.time.step_kind = TimeSpec::StepKind::critical_fraction;
          s.time.fraction = v;
        }
      else if (entry == "Contact/NORMK")
        s.contact.control.particle.normk = v;
      else if (entry == "Structure 1/Time step fraction")
        {
          s.structures.at(0).time_step_fraction = v;
          s.structures.at(0).time_step = 0.0;
        }
      else
        s.coarse_graining.scale_factor = v;
    }

    using runs::format;

    /// The time column and the chosen column of a run's CSV.
    struct Series
    {
      std::vector<double> t, y;
    };

    Series read_series(const fs::path &file, const std::string &column)
    {
      std::ifstream in(file);
      if (!in)
        throw std::runtime_error(file.string() + ": cannot be read (does the scene write it?)");
      std::string header;
      std::getline(in, header);
      std::vector<std::string> names;
      std::stringstream hs(header);
      for (std::string n; std::getline(hs, n, ',');)
        names.push_back(n);
      const auto at = std::find(names.begin(), names.end(), column);
      if (at == names.end())
        throw std::runtime_error(file.string() + ": no column '" + column + "' (its columns: " +
                                 header + ")");
      const std::size_t k = std::size_t(at - names.begin());
      Series s;
      for (std::string line; std::getline(in, line);)
        {
          std::vector<double> v;
          std::stringstream ls(line);
          for (std::string cell; std::getline(ls, cell, ',');)
            v.push_back(std::strtod(cell.c_str(), nullptr));
          if (v.size() > k)
            {
              s.t.push_back(v[0]);
              s.y.push_back(v[k]);
            }
        }
      if (s.t.empty())
        throw std::runtime_error(file.string() + ": no rows");
      return s;
    }

    /// ‖y − y_ref‖₂ / ‖y_ref‖₂ with y interpolated linearly onto the reference's times (inside
    /// the run's range), or the final value's relative error.
    double error_of(const Series &run, const Series &ref, const bool history)
    {
      if (!history)
        {
          const double r = ref.y.back();
          return std::abs(run.y.back() - r) / (r != 0.0 ? std::abs(r) : 1.0);
        }
      double num = 0.0, den = 0.0;
      std::size_t j = 0;
      for (std::size_t i = 0; i < ref.t.size(); ++i)
        {
          const double t = ref.t[i];
          if (t < run.t.front() || t > run.t.back())
            continue;
          while (j + 1 < run.t.size() && run.t[j + 1] < t)
            ++j;
          double y = run.y[j];
          if (j + 1 < run.t.size() && run.t[j + 1] > run.t[j])
            y += (run.y[j + 1] - run.y[j]) * (t - run.t[j]) / (run.t[j + 1] - run.t[j]);
          num += (y - ref.y[i]) * (y - ref.y[i]);
          den += ref.y[i] * ref.y[i];
        }
      return den > 0.0 ? std::sqrt(num / den) : std::sqrt(num);
    }
  } // namespace

  int sweep(const fs::path &config, const fs::path &exe, std::ostream &log)
  {
    const std::string c = "Sweep/";
    std::set<std::string> entries;
    for (const char *e : {"Output directory", "Scene", "Entry", "Values", "Reference", "Measure",
                          "Error", "Error target", "Jobs"})
      entries.insert(c + e);
    const PrmConfig cfg(config, {"Sweep"}, entries);
    const std::string name = cfg.file();
    const fs::path output = cfg.text(c + "Output directory", "output/sweep");
    const std::string scene_name = cfg.text(c + "Scene");
    if (scene_name.empty())
      throw InputError(name, cfg.line(c + "Scene"), c + "Scene", "", "not set",
                       "a scene file (.prm or .json), relative to this file");
    const fs::path scene_file =
      fs::path(scene_name).is_absolute() ? fs::path(scene_name) : config.parent_path() / scene_name;
    const std::string entry = cfg.text(c + "Entry");
    const auto rule = sweep_entries().find(entry);
    if (rule == sweep_entries().end())
      {
        std::string valid;
        for (const auto &[e, r] : sweep_entries())
          valid += (valid.empty() ? "" : ", ") + e;
        throw InputError(name, cfg.line(c + "Entry"), c + "Entry", entry,
                         entry.empty() ? "not set" : "not a setting a sweep can vary", valid);
      }
    const std::string range = "values in (" + format(rule->second.first) + ", " +
                              format(rule->second.second) + "]";
    std::vector<double> values = cfg.numbers(c + "Values", range);
    const double reference =
      cfg.number(c + "Reference", std::nan(""), rule->second.first, rule->second.second, range);
    if (std::isnan(reference))
      throw InputError(name, cfg.line(c + "Reference"), c + "Reference", "", "not set",
                       "the finest setting, the errors are measured against its run");
    for (const double v : values)
      if (!(v > rule->second.first && v <= rule->second.second))
        throw InputError(name, cfg.line(c + "Values"), c + "Values", cfg.text(c + "Values"),
                         "a value out of range (" + format(v) + ")", range);
    const std::string measure = cfg.text(c + "Measure");
    const std::size_t colon = measure.find(':');
    if (colon == std::string::npos || colon == 0 || colon + 1 == measure.size())
      throw InputError(name, cfg.line(c + "Measure"), c + "Measure", measure,
                       measure.empty() ? "not set" : "not <file>:<column>",
                       "<CSV file the run writes>:<column>, e.g. diagnostics.csv:kinetic_translational");
    const std::string csv = measure.substr(0, colon), column = measure.substr(colon + 1);
    const std::string error_kind = cfg.text(c + "Error", "history");
    if (error_kind != "history" && error_kind != "final")
      throw InputError(name, cfg.line(c + "Error"), c + "Error", error_kind, "unknown error measure",
                       "history, final");
    const double target = cfg.number(c + "Error target", 0.01, 0.0, 1e300, "0 < Error target");
    const unsigned int jobs = unsigned(cfg.integer(c + "Jobs", 1, 1, 64, "1 <= Jobs <= 64"));

    Scene base = read_scene_file(scene_file);
    runs::absolutize_files(base, scene_file);
    if (entry == "Structure 1/Time step fraction" && base.structures.empty())
      throw InputError(name, cfg.line(c + "Entry"), c + "Entry", entry,
                       "the scene has no structure", "a setting of the scene");
    const std::string leaf = entry.substr(entry.rfind('/') + 1);
    std::vector<runs::Job> list;
    values.insert(values.begin(), reference); // the reference runs first
    for (const double v : values)
      {
        Scene s = base;
        apply(s, entry, v);
        list.push_back(runs::make_job(s, output / "runs", "sweep", leaf + " = " + format(v)));
      }
    std::size_t cached = 0;
    for (const runs::Job &j : list)
      cached += j.cached;
    log << "demfem sweep: " << entry << " over " << values.size() - 1
        << " values and the reference " << format(reference) << ", " << cached << " cached, "
        << list.size() - cached << " to run, " << jobs << " at once\n";
    if (runs::run_jobs(list, exe, jobs, "sweep", log) == 130)
      return 130;
    if (list[0].failed)
      {
        log << "demfem sweep: the reference run failed (" << list[0].failure << ")\n";
        return 1;
      }
    const Series ref = read_series(list[0].directory / csv, column);

    struct Row
    {
      double value, seconds, error;
      bool ok;
      std::string note;
    };
    std::vector<Row> rows;
    for (std::size_t i = 1; i < list.size(); ++i)
      {
        Row r{values[i], list[i].cpu_seconds, 0.0, !list[i].failed, list[i].failure};
        if (r.ok)
          try
            {
              r.error = error_of(read_series(list[i].directory / csv, column), ref,
                                 error_kind == "history");
            }
          catch (const std::exception &e)
            {
              r.ok = false;
              r.note = e.what();
            }
        rows.push_back(r);
        log << "  " << leaf << " = " << format(r.value) << ": "
            << (r.ok ? "error " + format(r.error) + ", " + format(r.seconds) + " s CPU"
                     : "FAILED: " + r.note)
            << "\n";
      }
    const Row *best = nullptr;
    for (const Row &r : rows)
      if (r.ok && r.error <= target && (!best || r.seconds < best->seconds))
        best = &r;

    fs::create_directories(output);
    std::ostringstream table, md;
    table << "value,cpu_seconds,error\n";
    for (const Row &r : rows)
      if (r.ok)
        table << r.value << ',' << r.seconds << ',' << r.error << '\n';
    write_file_atomically(output / "sweep.csv", table.str());
    md << "# Speed against error\n\nScene `" << scene_name << "`; " << entry << " swept, the "
       << "reference " << format(reference) << " (" << format(list[0].cpu_seconds)
       << " s CPU); measured: `" << column << "` of `" << csv << "`, error "
       << (error_kind == "history" ? "‖y − y_ref‖₂ / ‖y_ref‖₂ over the run"
                                   : "|y − y_ref| / |y_ref| at the end")
       << ".\n\n| " << leaf << " | CPU time [s] | error | |\n|---|---|---|---|\n";
    for (const Row &r : rows)
      md << "| " << format(r.value) << " | " << format(r.seconds) << " | "
         << (r.ok ? format(r.error) : "-") << " | "
         << (r.ok ? (&r == best ? "**cheapest below the target**" : "") : "failed: " + r.note)
         << " |\n";
    if (best)
      md << "\nThe cheapest setting below the error target " << format(target) << ": **" << leaf
         << " = " << format(best->value) << "** (error " << format(best->error) << ", "
         << format(best->seconds) << " s CPU, " << format(list[0].cpu_seconds / best->seconds)
         << "x faster than the reference).\n";
    else
      md << "\nNo setting reaches the error target " << format(target) << ".\n";
    md << "\n![error against CPU time](sweep.png)\n";
    write_file_atomically(output / "report.md", md.str());
    {
      std::ofstream gp(output / "sweep.gp");
      gp << "set terminal pngcairo size 900,650\nset output 'sweep.png'\nset logscale xy\n"
         << "set xlabel 'CPU time of the run [s]'\nset ylabel 'error against the reference'\n"
         << "set title '" << entry << ": speed against error'\nset grid\n"
         << "set datafile separator ','\nplot 'sweep.csv' every ::1 using 2:3 with linespoints "
            "pt 7 notitle, '' every ::1 using 2:3:(sprintf('%g', $1)) with labels offset 1,1 "
            "notitle, "
         << target << " with lines dt 2 title 'target'\n";
    }
    const std::string cmd = "cd '" + output.string() + "' && gnuplot sweep.gp > gnuplot.log 2>&1";
    if (std::system(cmd.c_str()) != 0)
      log << "demfem sweep: warning: gnuplot did not make sweep.png (see "
          << (output / "gnuplot.log").string() << ")\n";
    if (best)
      log << "demfem sweep: cheapest below " << format(target) << ": " << leaf << " = "
          << format(best->value) << " (error " << format(best->error) << "); report: "
          << (output / "report.md").string() << "\n";
    else
      log << "demfem sweep: no setting reaches the error target " << format(target)
          << "; report: " << (output / "report.md").string() << "\n";
    return 0;
  }
} // namespace app
