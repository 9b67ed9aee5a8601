#include <app/calibrate.h>
#include <app/input_error.h>
#include <app/output.h>
#include <app/prm_text.h>
#include <app/scene_builder.h>
#include <app/scene_file.h>

#include "run_jobs.h"

#include <calibration/identification.h>
#include <calibration/measurements.h>
#include <calibration/response_surface.h>

#include <dem/core/error.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <functional>
#include <iterator>
#include <map>
#include <numeric>
#include <optional>
#include <random>
#include <set>
#include <sstream>
#include <stdexcept>

namespace app
{
  namespace
  {
    namespace fs = std::filesystem;
    using runs::format;

    enum class MeasureKind
    {
      pile_angle,
      drum_angle
    };

    struct ParameterSpec
    {
      std::string entry;
      double lower = 0.0, upper = 0.0;
    };

    struct ExperimentSpec
    {
      std::string name;
      fs::path scene;
      MeasureKind measure = MeasureKind::pile_angle;
      double target = 0.0, tolerance = 1.0, measure_from = 0.0;
      double bin_width = 0.0; ///< pile angle: radial bin [m]; 0: two mean diameters
    };

    struct Config
    {
      fs::path output = "output/calibration";
      unsigned int jobs = 2;
      bool latin_hypercube = false;
      unsigned int grid_points = 4, runs = 16, max_degree = 2;
      std::uint64_t seed = 1;
      std::array<ParameterSpec, 2> parameters;
      std::vector<ExperimentSpec> experiments;
      /// A twin experiment: the targets are the runs' own measurements at this pair.
      std::optional<calibration::Point> twin;
      /// The coarse-graining comparison: the whole calibration once per factor, with every
      /// experiment scene's Coarse graining/Scale factor replaced; empty: the scenes' own, once.
      std::vector<double> scale_factors;
    };

    /// The contact entries a sweep may vary, with their valid ranges.
    struct EntryRule
    {
      double InteractionSpec::*field;
      double lower, upper;
      bool lower_open;
      const char *range;
    };
    const std::map<std::string, EntryRule> &entry_rules()
    {
      static const std::map<std::string, EntryRule> rules = {
        {"Contact/FRIC", {&InteractionSpec::fric, 0.0, 1e3, false, "0 <= FRIC"}},
        {"Contact/FRICR", {&InteractionSpec::fricr, 0.0, 1e3, false, "0 <= FRICR"}},
        {"Contact/NDAMP", {&InteractionSpec::ndamp, 0.0, 1.0, false, "0 <= NDAMP <= 1"}},
        {"Contact/TDAMP", {&InteractionSpec::tdamp, 0.0, 1.0, false, "0 <= TDAMP <= 1"}},
        {"Contact/NORMK", {&InteractionSpec::normk, 0.0, 1e6, true, "0 < NORMK (a scale)"}},
        {"Contact/SHEARK", {&InteractionSpec::sheark, 0.0, 1.0, true, "0 < SHEARK <= 1"}}};
      return rules;
    }

    std::string join_keys(const std::set<std::string> &keys)
    {
      std::string s;
      for (const std::string &k : keys)
        s += (s.empty() ? "" : ", ") + k;
      return s;
    }

    /// Reads and checks the configuration: every entry known, every value in range.
    Config read_config(const fs::path &file)
    {
      const std::string name = file.string();
      const std::string c = "Calibration/";
      std::set<std::string> known_sections = {"Calibration", c + "Parameter 1", c + "Parameter 2"};
      std::set<std::string> known = {c + "Output directory", c + "Jobs",  c + "Design",
                                     c + "Grid points",      c + "Runs",  c + "Seed",
                                     c + "Max degree",       c + "Twin pair",
                                     c + "Scale factors"};
      for (int k = 1; k <= 2; ++k)
        for (const char *e : {"Entry", "Lower", "Upper"})
          known.insert(c + "Parameter " + std::to_string(k) + "/" + e);
      for (int k = 1; k <= 4; ++k)
        {
          known_sections.insert(c + "Experiment " + std::to_string(k));
          for (const char *e : {"Name", "Scene", "Measure", "Target", "Tolerance", "Measure from",
                               "Bin width"})
            known.insert(c + "Experiment " + std::to_string(k) + "/" + e);
        }
      const PrmConfig t(file, known_sections, known);
      auto line_of = [&](const std::string &path) { return t.line(path); };
      auto text_of = [&](const std::string &path, const std::string &fallback) {
        return t.text(path, fallback);
      };
      auto number = [&](const std::string &path, const double fallback, const double lo,
                        const double hi, const std::string &range) {
        return t.number(path, fallback, lo, hi, range);
      };
      auto integer = [&](const std::string &path, const double fallback, const double lo,
                         const double hi, const std::string &range) {
        return t.integer(path, fallback, lo, hi, range);
      };

      Config cfg;
      cfg.output = text_of(c + "Output directory", "output/calibration");
      if (cfg.output.empty())
        throw InputError(name, line_of(c + "Output directory"), c + "Output directory", "",
                         "empty", "a directory, relative to the working directory");
      cfg.jobs = unsigned(integer(c + "Jobs", 2, 1, 64, "1 <= Jobs <= 64"));
      const std::string design = text_of(c + "Design", "grid");
      if (design != "grid" && design != "latin hypercube")
        throw InputError(name, line_of(c + "Design"), c + "Design", design, "unknown design",
                         "grid, latin hypercube");
      cfg.latin_hypercube = design == "latin hypercube";
      cfg.grid_points = unsigned(integer(c + "Grid points", 4, 3, 20, "3 <= Grid points <= 20"));
      cfg.runs = unsigned(integer(c + "Runs", 16, 5, 400, "5 <= Runs <= 400"));
      cfg.seed = std::uint64_t(integer(c + "Seed", 1, 0, 4294967295.0, "0 <= Seed <= 2^32 - 1"));
      cfg.max_degree = unsigned(integer(c + "Max degree", 2, 1, 3, "1 <= Max degree <= 3"));
      if (!t.text(c + "Twin pair").empty())
        {
          const std::vector<double> v =
            t.numbers(c + "Twin pair", "p1, p2 inside the box (empty: no twin)");
          if (v.size() != 2)
            throw InputError(name, line_of(c + "Twin pair"), c + "Twin pair",
                             text_of(c + "Twin pair", ""), "not two numbers",
                             "p1, p2 inside the box (empty: no twin)");
          cfg.twin = calibration::Point{v[0], v[1]};
        }
      if (!t.text(c + "Scale factors").empty())
        {
          const std::string entry = c + "Scale factors";
          const std::string range =
            "positive finite factors, each once (e.g. 1, 2; not set: the scenes' own factor)";
          cfg.scale_factors = t.numbers(entry, range);
          for (std::size_t k = 0; k < cfg.scale_factors.size(); ++k)
            {
              const double f = cfg.scale_factors[k];
              if (!(f > 0.0))
                throw InputError(name, line_of(entry), entry, text_of(entry, ""),
                                 "factor " + format(f) + " is not positive", range);
              // the same printed factor names the same report folder: a repetition
              for (std::size_t j = 0; j < k; ++j)
                if (format(cfg.scale_factors[j]) == format(f))
                  throw InputError(name, line_of(entry), entry, text_of(entry, ""),
                                   "factor " + format(f) + " is repeated", range);
            }
        }
      for (int k = 0; k < 2; ++k)
        {
          const std::string s = c + "Parameter " + std::to_string(k + 1) + "/";
          ParameterSpec &p = cfg.parameters[k];
          p.entry = text_of(s + "Entry", "");
          std::set<std::string> entries;
          for (const auto &[e, rule] : entry_rules())
            entries.insert(e);
          const auto rule = entry_rules().find(p.entry);
          if (rule == entry_rules().end())
            throw InputError(name, line_of(s + "Entry"), s + "Entry", p.entry,
                             p.entry.empty() ? "not set: a sweep varies two entries"
                                             : "not an entry a sweep can vary",
                             join_keys(entries));
          const EntryRule &r = rule->second;
          p.lower = number(s + "Lower", std::nan(""), r.lower, r.upper, r.range);
          p.upper = number(s + "Upper", std::nan(""), r.lower, r.upper, r.range);
          if (std::isnan(p.lower) || std::isnan(p.upper))
            throw InputError(name, line_of(s + "Lower"), s + (std::isnan(p.lower) ? "Lower" : "Upper"),
                             "", "not set", r.range);
          if (r.lower_open && !(p.lower > r.lower))
            throw InputError(name, line_of(s + "Lower"), s + "Lower", text_of(s + "Lower", ""),
                             "out of range", r.range);
          if (!(p.upper > p.lower))
            throw InputError(name, line_of(s + "Upper"), s + "Upper", text_of(s + "Upper", ""),
                             "not above Lower", "Upper > Lower = " + text_of(s + "Lower", ""));
        }
      if (cfg.twin)
        for (unsigned int d = 0; d < 2; ++d)
          if (!((*cfg.twin)[d] >= cfg.parameters[d].lower && (*cfg.twin)[d] <= cfg.parameters[d].upper))
            throw InputError(name, line_of(c + "Twin pair"), c + "Twin pair",
                             text_of(c + "Twin pair", ""), "outside the box",
                             "Lower <= value <= Upper of both parameters");
      if (cfg.parameters[0].entry == cfg.parameters[1].entry)
        throw InputError(name, line_of(c + "Parameter 2/Entry"), c + "Parameter 2/Entry",
                         cfg.parameters[1].entry, "the same entry as Parameter 1",
                         "two different entries");
      for (int k = 1; k <= 4; ++k)
        {
          const std::string s = c + "Experiment " + std::to_string(k) + "/";
          if (!t.has_section(c + "Experiment " + std::to_string(k)))
            continue;
          ExperimentSpec e;
          e.name = text_of(s + "Name", "experiment " + std::to_string(k));
          if (e.name.empty() || e.name.find_first_of("/\\\"'") != std::string::npos)
            throw InputError(name, line_of(s + "Name"), s + "Name", e.name,
                             "not a usable name (it names run folders and plots)",
                             "a non-empty name without / \\ \" '");
          for (const ExperimentSpec &other : cfg.experiments)
            if (other.name == e.name)
              throw InputError(name, line_of(s + "Name"), s + "Name", e.name,
                               "used by another experiment", "unique names");
          const std::string scene = text_of(s + "Scene", "");
          if (scene.empty())
            throw InputError(name, line_of(s + "Scene"), s + "Scene", "", "not set",
                             "a scene file (.prm or .json), relative to this file");
          e.scene = fs::path(scene).is_absolute() ? fs::path(scene) : file.parent_path() / scene;
          const std::string measure = text_of(s + "Measure", "");
          if (measure == "pile angle")
            e.measure = MeasureKind::pile_angle;
          else if (measure == "drum angle")
            e.measure = MeasureKind::drum_angle;
          else
            throw InputError(name, line_of(s + "Measure"), s + "Measure", measure,
                             measure.empty() ? "not set" : "unknown measurement",
                             "pile angle, drum angle");
          e.target = number(s + "Target", std::nan(""), -1e300, 1e300, "a finite number");
          if (std::isnan(e.target))
            throw InputError(name, line_of(s + "Target"), s + "Target", "", "not set",
                             "the measured value to match");
          e.tolerance = number(s + "Tolerance", 1.0, 0.0, 1e300, "0 < Tolerance");
          if (!(e.tolerance > 0.0))
            throw InputError(name, line_of(s + "Tolerance"), s + "Tolerance",
                             text_of(s + "Tolerance", ""), "out of range", "0 < Tolerance");
          e.measure_from = number(s + "Measure from", 0.0, 0.0, 1e300, "0 <= Measure from [s]");
          e.bin_width = number(s + "Bin width", 0.0, 0.0, 1e300, "0 <= Bin width [m]");
          cfg.experiments.push_back(e);
        }
      if (cfg.experiments.empty())
        throw InputError(name, t.line("Calibration/x"), c + "Experiment 1", "", "no experiment",
                         "subsection Experiment 1 .. Experiment 4");
      return cfg;
    }

    /// The design's points in the box.
    std::vector<calibration::Point> design_points(const Config &cfg)
    {
      std::vector<calibration::Point> pts;
      const auto &p = cfg.parameters;
      if (!cfg.latin_hypercube)
        {
          const unsigned int n = cfg.grid_points;
          for (unsigned int j = 0; j < n; ++j)
            for (unsigned int i = 0; i < n; ++i)
              pts.push_back({p[0].lower + (p[0].upper - p[0].lower) * i / (n - 1),
                             p[1].lower + (p[1].upper - p[1].lower) * j / (n - 1)});
          return pts;
        }
      std::mt19937_64 rng(cfg.seed);
      std::uniform_real_distribution<double> u(0.0, 1.0);
      std::array<std::vector<unsigned int>, 2> strata;
      for (auto &s : strata)
        {
          s.resize(cfg.runs);
          std::iota(s.begin(), s.end(), 0u);
          std::shuffle(s.begin(), s.end(), rng);
        }
      for (unsigned int k = 0; k < cfg.runs; ++k)
        {
          calibration::Point q;
          for (unsigned int d = 0; d < 2; ++d)
            q[d] = p[d].lower + (p[d].upper - p[d].lower) * (strata[d][k] + u(rng)) / cfg.runs;
          pts.push_back(q);
        }
      return pts;
    }

    /// One run of the sweep.
    struct Run
    {
      std::size_t experiment = 0;
      calibration::Point p;
      bool twin = false; ///< the run at the twin pair, whose measurement is the target
      std::size_t factor = 0; ///< index in Config::scale_factors (0 without them)
      runs::Job job;
      enum class State
      {
        pending,
        done,
        failed
      } state = State::pending;
      std::string failure;
      double value = 0.0, uncertainty = 0.0;
      std::size_t n_particles = 0; ///< in the last snapshot measured
      std::vector<std::string> warnings;
    };

    /// Measures a finished run from its particle snapshots.
    void measure(const ExperimentSpec &e, const Scene &scene, Run &run)
    {
      const auto snapshots = read_pvd(run.job.directory / "particles.pvd");
      if (e.measure == MeasureKind::pile_angle)
        {
          const ParticleSnapshot s = read_particles_vtu(snapshots.back().second);
          run.n_particles = s.position.size();
          calibration::PileSettings settings;
          // the heap's axis: its centroid on the floor
          dem::Vec3 c = dem::Vec3::Zero();
          for (const dem::Vec3 &x : s.position)
            c += x;
          c /= double(std::max<std::size_t>(s.position.size(), 1));
          double floor = 1e300;
          for (std::size_t i = 0; i < s.position.size(); ++i)
            floor = std::min(floor, s.position[i].z() - s.radius[i]);
          settings.base = dem::Vec3(c.x(), c.y(), floor);
          settings.bin_width = e.bin_width;
          const calibration::PileMeasurement m = calibration::measure_pile(s.position, s.radius, settings);
          run.value = m.angle_deg;
          run.uncertainty = m.uncertainty_deg;
          return;
        }
      if (scene.cylinders.empty())
        throw std::runtime_error("a drum angle needs the scene's first cylinder wall (the drum)");
      const CylinderSpec &cyl = scene.cylinders.front();
      calibration::DrumGeometry g;
      g.centre = dem::Vec3(cyl.axis_point.x, cyl.axis_point.y, cyl.axis_point.z);
      g.axis = dem::Vec3(cyl.axis.x, cyl.axis.y, cyl.axis.z);
      g.gravity = dem::Vec3(scene.gravity.x, scene.gravity.y, scene.gravity.z);
      g.radius = cyl.radius;
      const Vector3 &w = cyl.common.angular_velocity;
      g.angular_speed = std::sqrt(w.x * w.x + w.y * w.y + w.z * w.z);
      calibration::DrumImage image(g);
      for (const auto &[time, file] : snapshots)
        if (time >= e.measure_from * (1.0 - 1e-9))
          {
            const ParticleSnapshot s = read_particles_vtu(file);
            image.add_frame(s.position, s.radius);
            run.n_particles = s.position.size();
          }
      if (image.n_frames() < 2)
        throw std::runtime_error("fewer than 2 snapshots after Measure from = " +
                                 format(e.measure_from) + " s (VTU interval of the scene?)");
      const calibration::DrumMeasurement m = calibration::measure_drum(image);
      run.value = m.angle_deg;
      run.uncertainty = m.uncertainty_deg;
      run.warnings = m.warnings;
    }

    /// The report's plots: per experiment the surface as a map with its target's iso-line and
    /// the runs; all iso-lines (target ± tolerance dashed) with the pair and the valley.
    void write_plots(const fs::path &dir, const Config &cfg,
                     const std::vector<calibration::ResponseSurface> &surfaces,
                     const std::vector<calibration::Target> &targets, const std::vector<Run> &runs,
                     const calibration::Identification &id, std::ostream &log)
    {
      const std::string x = cfg.parameters[0].entry.substr(cfg.parameters[0].entry.find('/') + 1);
      const std::string y = cfg.parameters[1].entry.substr(cfg.parameters[1].entry.find('/') + 1);
      std::ofstream gp(dir / "plots.gp");
      gp << "set terminal pngcairo size 900,700\nset xlabel '" << x << "'\nset ylabel '" << y
         << "'\nset xrange [" << cfg.parameters[0].lower << ":" << cfg.parameters[0].upper
         << "]\nset yrange [" << cfg.parameters[1].lower << ":" << cfg.parameters[1].upper << "]\n";
      for (std::size_t k = 0; k < surfaces.size(); ++k)
        {
          const std::string stem = "surface_" + std::to_string(k + 1);
          std::ofstream grid(dir / (stem + ".dat"));
          const calibration::ParameterBox &b = surfaces[k].box();
          const unsigned int n = 60;
          for (unsigned int j = 0; j <= n; ++j)
            {
              for (unsigned int i = 0; i <= n; ++i)
                {
                  const calibration::Point p = {b.lower[0] + (b.upper[0] - b.lower[0]) * i / n,
                                                b.lower[1] + (b.upper[1] - b.lower[1]) * j / n};
                  grid << p[0] << ' ' << p[1] << ' ' << surfaces[k](p) << '\n';
                }
              grid << '\n';
            }
          for (int s = -1; s <= 1; ++s)
            {
              std::ofstream iso(dir / (stem + "_iso" + std::to_string(s + 1) + ".dat"));
              for (const calibration::Segment &g :
                   calibration::iso_line(surfaces[k], targets[k].value + s * id.effective_tolerance[k], 200))
                iso << g.a[0] << ' ' << g.a[1] << '\n' << g.b[0] << ' ' << g.b[1] << "\n\n";
            }
          std::ofstream pts(dir / (stem + "_runs.dat"));
          for (const Run &r : runs)
            if (r.experiment == k && r.state == Run::State::done && !r.twin)
              pts << r.p[0] << ' ' << r.p[1] << ' ' << r.value << '\n';
          gp << "set output '" << stem << ".png'\nset title '" << targets[k].quantity
             << ": runs (white), fitted surface, target " << format(targets[k].value)
             << " (black)'\nplot '" << stem << ".dat' using 1:2:3 with image notitle, '" << stem
             << "_iso1.dat' with lines lw 3 lc 'black' title 'target', '" << stem
             << "_runs.dat' using 1:2 with points pt 7 ps 1.5 lc 'white' title 'runs'\n";
        }
      {
        std::ofstream pair(dir / "pair.dat");
        pair << id.pair[0] << ' ' << id.pair[1] << '\n';
        std::ofstream valley(dir / "valley.dat");
        for (const calibration::Point &p : id.valley)
          valley << p[0] << ' ' << p[1] << '\n';
      }
      gp << "set output 'identification.png'\nset title 'iso-lines of the targets (thin: +- "
            "tolerance and surface error), the joint valley and the identified pair'\nset key "
            "outside\nplot ";
      const char *colours[] = {"'#1f77b4'", "'#d62728'", "'#2ca02c'", "'#9467bd'"};
      for (std::size_t k = 0; k < surfaces.size(); ++k)
        gp << "'surface_" << k + 1 << "_iso1.dat' with lines lw 2 lc rgb " << colours[k]
           << " title '" << cfg.experiments[k].name << "', 'surface_" << k + 1
           << "_iso0.dat' with lines lw 1 lc rgb " << colours[k] << " notitle, 'surface_" << k + 1
           << "_iso2.dat' with lines lw 1 lc rgb " << colours[k] << " notitle, ";
      gp << "'valley.dat' with points pt 7 ps 0.3 lc 'gray' title 'valley', 'pair.dat' with "
            "points pt 9 ps 3 lc 'black' title 'identified pair'\n";
      gp.close();
      const std::string cmd = "cd '" + dir.string() + "' && gnuplot plots.gp > gnuplot.log 2>&1";
      if (std::system(cmd.c_str()) != 0)
        log << "demfem calibrate: warning: gnuplot did not make the PNGs (see " << (dir / "gnuplot.log").string()
            << "); the data and plots.gp are in " << dir.string() << "\n";
    }

    /// One calibration's fit (at one scale factor): its surfaces, targets and identified pair.
    struct Fit
    {
      std::vector<calibration::ResponseSurface> surfaces;
      std::vector<calibration::Target> targets;
      calibration::Identification id;
      std::string failure; ///< why there is no pair; empty: identified
    };

    /// The response surfaces of the runs at scale factor `factor` and their identification.
    /// The targets are the configured ones, or the measurements at the twin pair, whose runs
    /// are those of the first factor: every factor is calibrated against the same targets.
    /// `where` (" at scale factor f", empty without factors) goes into the logged failures.
    Fit fit(const Config &cfg, const calibration::ParameterBox &box, const std::vector<Run> &runs,
            const std::size_t factor, const std::string &where, std::ostream &log)
    {
      Fit out;
      for (std::size_t k = 0; k < cfg.experiments.size(); ++k)
        {
          const ExperimentSpec &e = cfg.experiments[k];
          std::vector<calibration::Sample> samples;
          double target = e.target;
          for (const Run &r : runs)
            if (r.experiment == k && r.state == Run::State::done)
              {
                if (r.twin)
                  target = r.value;
                else if (r.factor == factor)
                  samples.push_back({r.p, r.value, r.uncertainty});
              }
          if (cfg.twin && std::none_of(runs.begin(), runs.end(), [&](const Run &r) {
                return r.experiment == k && r.twin && r.state == Run::State::done;
              }))
            {
              out.failure = e.name + ": the run at the twin pair failed: no target";
              log << "demfem calibrate: " << e.name << where
                  << ": the run at the twin pair failed: no target\n";
              return out;
            }
          if (samples.size() < 5)
            {
              out.failure = e.name + ": only " + std::to_string(samples.size()) +
                            " successful runs, at least 5 are needed for a response surface";
              log << "demfem calibrate: " << e.name << where << ": only " << samples.size()
                  << " successful runs, at least 5 are needed for a response surface; see the "
                     "failures above\n";
              return out;
            }
          const std::string quantity =
              e.measure == MeasureKind::pile_angle ? "pile angle [deg]" : "drum angle [deg]";
          out.surfaces.emplace_back(samples, box, cfg.max_degree, e.name + ": " + quantity);
          out.targets.push_back({e.name + ": " + quantity, target, e.tolerance});
        }
      out.id = calibration::identify(out.surfaces, out.targets);
      return out;
    }

    /// The report of one calibration and its plots in `dir`, from `runs` (those of its scale
    /// factor); `note` (empty without scale factors) says which factor it is. Prints the
    /// report's warnings and the pair to `log`.
    void write_report(const fs::path &dir, const fs::path &config_file, const Config &cfg,
                      const std::size_t n_points, const calibration::ParameterBox &box,
                      const std::vector<Run> &runs, const Fit &fit, const std::string &note,
                      const std::function<std::string(const Run &)> &describe, std::ostream &log)
    {
      const std::vector<calibration::ResponseSurface> &surfaces = fit.surfaces;
      const std::vector<calibration::Target> &targets = fit.targets;
      const calibration::Identification &id = fit.id;
      fs::create_directories(dir);
      std::ostringstream md;
      md << "# Calibration report\n\nConfiguration: `" << config_file.string() << "`; design "
         << (cfg.latin_hypercube ? "latin hypercube" : "grid") << ", " << n_points
         << " points per experiment over " << box.names[0] << " in [" << format(box.lower[0])
         << ", " << format(box.upper[0]) << "] and " << box.names[1] << " in ["
         << format(box.lower[1]) << ", " << format(box.upper[1]) << "].\n\n";
      if (!note.empty())
        md << note << "\n\n";
      if (cfg.twin)
        {
          const calibration::Point &tw = *cfg.twin;
          bool inside = !id.valley.empty();
          for (unsigned int d = 0; d < 2 && inside; ++d)
            inside = tw[d] >= id.valley_range[d][0] && tw[d] <= id.valley_range[d][1];
          md << "**Twin experiment**: the targets are this library's own measurements at "
             << box.names[0] << " = " << format(tw[0]) << ", " << box.names[1] << " = "
             << format(tw[1]) << ". The identified pair differs from it by "
             << format(id.pair[0] - tw[0]) << " in " << box.names[0] << " and "
             << format(id.pair[1] - tw[1]) << " in " << box.names[1] << "; the twin pair lies "
             << (inside ? "inside" : "OUTSIDE") << " the valley's range.\n\n";
        }
      md << "## Identified pair\n\n";
      if (cfg.experiments.size() >= 2)
        md << "**" << box.names[0] << " = " << format(id.pair[0]) << ", " << box.names[1] << " = "
           << format(id.pair[1]) << "** (targets " << (id.targets_met ? "met" : "NOT met")
           << "; iso-lines cross at " << format(id.crossing_angle_deg) << " deg).\n\n";
      else
        md << "One experiment determines no pair; the best point of its iso-line is "
           << box.names[0] << " = " << format(id.pair[0]) << ", " << box.names[1] << " = "
           << format(id.pair[1]) << ".\n\n";
      md << "| target | value | tolerance | judged with (tolerance and surface error) | surface at "
            "the pair | misfit / judged |\n|---|---|---|---|---|---|\n";
      for (std::size_t k = 0; k < targets.size(); ++k)
        md << "| " << targets[k].quantity << " | " << format(targets[k].value) << " | "
           << format(targets[k].tolerance) << " | " << format(id.effective_tolerance[k]) << " | "
           << format(surfaces[k](id.pair)) << " | " << format(id.misfit[k]) << " |\n";
      if (!id.valley.empty())
        md << "\nValley of pairs meeting every target (" << id.valley.size() << " of " << 101 * 101
           << " grid points): " << box.names[0] << " " << format(id.valley_range[0][0]) << " .. "
           << format(id.valley_range[0][1]) << ", " << box.names[1] << " "
           << format(id.valley_range[1][0]) << " .. " << format(id.valley_range[1][1]) << ".\n";
      for (std::size_t k = 0; k < id.single_valleys.size(); ++k)
        md << "\n"
           << cfg.experiments[k].name << " alone: " << id.single_valleys[k].size()
           << " grid points meet its target (the one-experiment valley).\n";
      std::vector<std::string> warnings = id.warnings;
      for (const Run &r : runs)
        for (const std::string &w : r.warnings)
          warnings.push_back(describe(r) + ": " + w);
      if (!warnings.empty())
        {
          md << "\n## Warnings\n\n";
          for (const std::string &w : warnings)
            {
              md << "- " << w << "\n";
              log << "demfem calibrate: warning: " << w << "\n";
            }
        }
      md << "\n## Response surfaces\n\n| experiment | degree | RMS residual | leave-one-out RMS | "
            "runs |\n|---|---|---|---|---|\n";
      for (std::size_t k = 0; k < surfaces.size(); ++k)
        md << "| " << cfg.experiments[k].name << " | " << surfaces[k].degree() << " | "
           << format(surfaces[k].residual_rms()) << " | " << format(surfaces[k].loo_rms()) << " | "
           << surfaces[k].n_samples() << " |\n";
      md << "\n![identification](identification.png)\n";
      for (std::size_t k = 0; k < surfaces.size(); ++k)
        md << "\n![" << cfg.experiments[k].name << "](surface_" << k + 1 << ".png)\n";
      md << "\n## Runs\n\n| experiment | " << box.names[0] << " | " << box.names[1]
         << " | measured | +- | status | folder |\n|---|---|---|---|---|---|---|\n";
      for (const Run &r : runs)
        md << "| " << cfg.experiments[r.experiment].name << " | " << format(r.p[0]) << " | "
           << format(r.p[1]) << " | " << (r.state == Run::State::done ? format(r.value) : "-")
           << " | " << (r.state == Run::State::done ? format(r.uncertainty) : "-") << " | "
           << (r.state == Run::State::done ? std::string(r.job.cached ? "cached" : "run") +
                                                 (r.twin ? " (twin pair: the target)" : "")
                                           : "failed: " + r.failure)
           << " | `" << r.job.directory.filename().string() << "` |\n";
      write_file_atomically(dir / "report.md", md.str());
      write_plots(fs::absolute(dir), cfg, surfaces, targets, runs, id, log);
      log << "demfem calibrate: " << (cfg.experiments.size() >= 2 ? "identified " : "best point ")
          << box.names[0] << " = " << format(id.pair[0]) << ", " << box.names[1] << " = "
          << format(id.pair[1]) << "; report: " << (dir / "report.md").string() << "\n";
    }

    /// What coarse graining makes of one experiment's scene at one factor.
    struct ScaleInfo
    {
      /// S_n = D / r_max of eq. (4), the built scene's (scene_builder): D the scene's
      /// characteristic length, r_max its largest radius at the factor; 0: the scene names no
      /// characteristic length, S_n is undefined.
      double scale_number = 0.0;
      std::vector<std::string> warnings; ///< the builder's (S_n below 10)
    };

    /// Builds `scene` (its Scale factor replaced by `factor`) as a run would: its scale number,
    /// and a scene that cannot be built at this factor (a fill the region cannot hold) is
    /// refused before any run starts, the factor named.
    ScaleInfo scale_info(const Scene &scene, const fs::path &scene_file, const fs::path &config,
                         const double factor)
    {
      ScaleInfo info;
      try
        {
          const BuiltScene built = build_scene(scene, scene_file);
          info.scale_number = built.scale_number;
          for (const std::string &w : built.warnings)
            if (w.find("scale number") != std::string::npos)
              info.warnings.push_back(w);
        }
      catch (const InputError &e)
        {
          throw InputError(e.file(), e.line(), e.parameter(), e.value(),
                           e.problem() + " (at Coarse graining/Scale factor = " + format(factor) +
                               " of Calibration/Scale factors in " + config.string() + ")",
                           e.valid_range());
        }
      return info;
    }

    /// The folder of one scale factor's report, in the output directory.
    std::string factor_folder(const double factor)
    {
      return "scale_" + format(factor);
    }

    /// The coarse-graining comparison (report.md in the output directory, with
    /// coarse_graining.png): per scale factor the scale number and particle count of each
    /// experiment, the identified pair and its shift from the first factor's pair, in the
    /// parameters' units and relative to the first factor's valley, and whether it lies in that
    /// valley (a warning when not). Returns the warnings.
    std::vector<std::string>
    write_coarse_graining(const fs::path &config_file, const Config &cfg,
                          const std::size_t n_points, const calibration::ParameterBox &box,
                          const std::vector<Run> &runs, const std::vector<Fit> &fits,
                          const std::vector<std::vector<ScaleInfo>> &scale, std::ostream &log)
    {
      const std::vector<double> &factor = cfg.scale_factors;
      const std::size_t n_e = cfg.experiments.size();
      const std::string &x = box.names[0], &y = box.names[1];
      std::string list;
      for (const double f : factor)
        list += (list.empty() ? "" : ", ") + format(f);
      const std::string first = format(factor[0]);
      const bool reference = fits[0].failure.empty();
      std::vector<std::string> warnings;

      std::ostringstream md;
      md << "# Calibration report: coarse graining\n\nConfiguration: `" << config_file.string()
         << "`; the same calibration (design " << (cfg.latin_hypercube ? "latin hypercube" : "grid")
         << ", " << n_points << " points per experiment over " << x << " in ["
         << format(box.lower[0]) << ", " << format(box.upper[0]) << "] and " << y << " in ["
         << format(box.lower[1]) << ", " << format(box.upper[1])
         << "]) at Coarse graining/Scale factor = " << list
         << " in every experiment's scene: the radii of its particles scaled by the factor, "
            "everything else as the scene has it. Each factor's own report (surfaces, runs, "
            "warnings) is in its folder.\n\n";
      if (cfg.twin)
        md << "**Twin experiment**: the targets are this library's own measurements at " << x
           << " = " << format((*cfg.twin)[0]) << ", " << y << " = " << format((*cfg.twin)[1])
           << " at the first scale factor, " << first
           << " (the \"real\" material); every factor is calibrated against them.\n\n";
      md << "## Coarse graining\n\n| scale factor |";
      for (const ExperimentSpec &e : cfg.experiments)
        md << " S_n " << e.name << " |";
      for (const ExperimentSpec &e : cfg.experiments)
        md << " particles " << e.name << " |";
      md << " " << x << " | " << y << " | targets met | shift " << x << " | shift " << y
         << " | shift " << x << " / valley extent | shift " << y
         << " / valley extent | in the valley of factor " << first << " | report |\n|---|";
      for (std::size_t k = 0; k < 2 * n_e + 9; ++k)
        md << "---|";
      md << "\n";
      std::vector<std::optional<calibration::PairShift>> shifts(factor.size());
      std::vector<std::vector<std::array<std::size_t, 2>>> particles(
          factor.size(), std::vector<std::array<std::size_t, 2>>(n_e, {0, 0}));
      for (const Run &r : runs)
        if (r.state == Run::State::done)
          {
            std::array<std::size_t, 2> &n = particles[r.factor][r.experiment];
            n = n[1] == 0 ? std::array<std::size_t, 2>{r.n_particles, r.n_particles}
                          : std::array<std::size_t, 2>{std::min(n[0], r.n_particles),
                                                       std::max(n[1], r.n_particles)};
          }
      for (std::size_t q = 0; q < factor.size(); ++q)
        {
          const Fit &f = fits[q];
          md << "| " << format(factor[q]) << " |";
          for (std::size_t k = 0; k < n_e; ++k)
            md << " "
               << (scale[q][k].scale_number > 0 ? format(scale[q][k].scale_number) : "undefined")
               << " |";
          for (std::size_t k = 0; k < n_e; ++k)
            {
              const auto &n = particles[q][k];
              md << " "
                 << (n[1] == 0      ? std::string("-")
                     : n[0] == n[1] ? std::to_string(n[0])
                                    : std::to_string(n[0]) + " .. " + std::to_string(n[1]))
                 << " |";
            }
          if (!f.failure.empty())
            {
              md << " none | none | - | - | - | - | - | - | - |\n";
              continue;
            }
          md << " " << format(f.id.pair[0]) << " | " << format(f.id.pair[1]) << " | "
             << (f.id.targets_met ? "yes" : "NO") << " |";
          if (reference)
            {
              shifts[q] =
                  calibration::pair_shift(fits[0].surfaces, fits[0].targets, fits[0].id, f.id.pair);
              const calibration::PairShift &s = *shifts[q];
              auto rel = [](const double v) {
                return std::isnan(v) ? std::string("-") : format(v);
              };
              md << " " << format(s.shift[0]) << " | " << format(s.shift[1]) << " | "
                 << rel(s.relative[0]) << " | " << rel(s.relative[1]) << " | "
                 << (s.inside_valley ? "yes" : "NO") << " |";
            }
          else
            md << " - | - | - | - | - |";
          md << " [" << factor_folder(factor[q]) << "](" << factor_folder(factor[q])
             << "/report.md) |\n";
        }
      md << "\nS_n = D/r (eq. 4): D the scene's characteristic length (Coarse graining/Length "
            "name and Length), r its largest particle radius at the factor; the paper asks for "
            "S_n >= 10. Particles: in the last snapshot of the factor's runs (least .. most).\n";
      for (std::size_t k = 0; k < n_e; ++k)
        if (scale[0][k].scale_number == 0.0)
          md << "\nS_n of " << cfg.experiments[k].name
             << " is undefined: its scene names no characteristic length D (set Coarse "
                "graining/Length name and Length in "
             << cfg.experiments[k].scene.filename().string() << ").\n";

      // how far the pair moved
      md << "\n";
      for (std::size_t q = 0; q < factor.size(); ++q)
        {
          const std::string f = format(factor[q]);
          if (!fits[q].failure.empty())
            {
              md << "At scale factor " << f << " no pair was identified: " << fits[q].failure
                 << ".\n\n";
              warnings.push_back("at scale factor " + f + " no pair: " + fits[q].failure);
              continue;
            }
          {
            const calibration::Identification &id = fits[q].id;
            std::string edge;
            for (unsigned int d = 0; d < 2; ++d)
              if (const double w = box.upper[d] - box.lower[d];
                  id.pair[d] <= box.lower[d] + 1e-9 * w || id.pair[d] >= box.upper[d] - 1e-9 * w)
                edge += (edge.empty() ? "" : " and ") + box.names[d];
            if (!edge.empty())
              md << "At scale factor " << f << " the pair lies on the box's edge in " << edge
                 << ": the best pair may lie beyond the box.\n\n";
            for (std::size_t k = 0; k < n_e; ++k)
              if (calibration::iso_line(fits[q].surfaces[k], fits[q].targets[k].value, 200).empty())
                md << "At scale factor " << f << " the surface of " << cfg.experiments[k].name
                   << " does not reach its target " << format(fits[q].targets[k].value)
                   << " anywhere in the box: no iso-line (the pair is the least misfit).\n\n";
          }
          if (q == 0 || !shifts[q])
            continue;
          const calibration::PairShift &s = *shifts[q];
          const calibration::Identification &ref = fits[0].id;
          md << "From scale factor " << first << " to " << f << " the identified pair moved by "
             << x << " " << format(s.shift[0]) << " and " << y << " " << format(s.shift[1]);
          if (ref.valley.empty())
            md << " (the valley of scale factor " << first
               << " is empty: no target met there, no extent to compare with)";
          else
            md << ", " << (std::isnan(s.relative[0]) ? std::string("-") : format(s.relative[0]))
               << " and " << (std::isnan(s.relative[1]) ? std::string("-") : format(s.relative[1]))
               << " of the extent of the valley of scale factor " << first << " (" << x << " "
               << format(ref.valley_range[0][0]) << " .. " << format(ref.valley_range[0][1]) << ", "
               << y << " " << format(ref.valley_range[1][0]) << " .. "
               << format(ref.valley_range[1][1]) << ")";
          md << "; it lies " << (s.inside_valley ? "inside" : "OUTSIDE")
             << " that valley (judged by its own criterion: every target met on the surfaces of "
                "scale factor "
             << first << " within the tolerance they were judged with).\n\n";
          if (!s.inside_valley)
            warnings.push_back(
                "at scale factor " + f + " the identified pair (" + x + " = " +
                format(fits[q].id.pair[0]) + ", " + y + " = " + format(fits[q].id.pair[1]) +
                ") lies outside the valley of scale factor " + first +
                ": coarse graining changed the calibrated parameters (the paper: unless the "
                "scaling "
                "laws hold, the parameters found at one scale do not carry over to another; "
                "calibrate at the scale factor the model will run with)");
        }
      md << "![coarse graining](coarse_graining.png)\n";

      for (std::size_t q = 0; q < factor.size(); ++q)
        for (std::size_t k = 0; k < n_e; ++k)
          for (const std::string &w : scale[q][k].warnings)
            warnings.push_back(cfg.experiments[k].name + " at scale factor " + format(factor[q]) +
                               ": " + w);
      // a fill by count keeps the count: the coarse-grained bulk is larger, not the same
      for (std::size_t k = 0; k < n_e; ++k)
        {
          bool same = factor.size() >= 2;
          for (std::size_t q = 0; q < factor.size() && same; ++q)
            same = particles[q][k][1] > 0 && particles[q][k][0] == particles[q][k][1] &&
                   particles[q][k][0] == particles[0][k][0];
          if (same)
            warnings.push_back(
                cfg.experiments[k].name + ": " + std::to_string(particles[0][k][0]) +
                " particles at every scale factor: its scene inserts a fixed count, so a larger "
                "factor makes a larger bulk, not the same bulk of fewer particles (fill by solid "
                "fraction or pour by mass to compare the same material)");
        }
      if (!warnings.empty())
        {
          md << "\n## Warnings\n\n";
          for (const std::string &w : warnings)
            {
              md << "- " << w << "\n";
              log << "demfem calibrate: warning: " << w << "\n";
            }
        }
      fs::create_directories(cfg.output);
      write_file_atomically(cfg.output / "report.md", md.str());

      // the iso-lines of every factor over the first factor's valley
      const fs::path dir = fs::absolute(cfg.output);
      std::ofstream gp(dir / "coarse_graining.gp");
      gp << "set terminal pngcairo size 1000,700\nset xlabel '" << x << "'\nset ylabel '" << y
         << "'\nset xrange [" << box.lower[0] << ":" << box.upper[0] << "]\nset yrange ["
         << box.lower[1] << ":" << box.upper[1]
         << "]\nset key outside\nset output "
            "'coarse_graining.png'\nset title 'target iso-lines per scale factor (colour) and "
            "experiment (line, dots); gray: the valley of factor "
         << first << "'\nplot ";
      const char *colours[] = {"'#000000'", "'#d62728'", "'#1f77b4'", "'#2ca02c'",
                               "'#9467bd'", "'#ff7f0e'", "'#8c564b'", "'#e377c2'"};
      std::string sep;
      if (reference && !fits[0].id.valley.empty())
        {
          gp << "'" << factor_folder(factor[0]) << "/valley.dat' with points pt 7 ps 0.3 lc "
             << "'gray' title 'valley, factor " << first << "'";
          sep = ", ";
        }
      for (std::size_t q = 0; q < factor.size(); ++q)
        if (fits[q].failure.empty())
          {
            const std::string folder = factor_folder(factor[q]);
            const char *c = colours[q % 8];
            for (std::size_t k = 0; k < n_e; ++k)
              {
                // the iso-line is a set of short segments: the first experiment's drawn as a
                // line, the others' ends as dots (a dash pattern restarts on every segment)
                const char *dots[] = {"7", "5", "9"};
                gp << sep << "'" << folder << "/surface_" << k + 1 << "_iso1.dat' with "
                   << (k == 0 ? std::string("lines lw 2")
                              : "points pt " + std::string(dots[(k - 1) % 3]) + " ps 0.4")
                   << " lc rgb " << c << " title '" << cfg.experiments[k].name << ", factor "
                   << format(factor[q]) << "'";
                sep = ", ";
              }
            gp << sep << "'" << folder << "/pair.dat' with points pt 9 ps 2.5 lc rgb " << c
               << " title 'pair, factor " << format(factor[q]) << "'";
          }
      gp << "\n";
      gp.close();
      const std::string cmd =
          "cd '" + dir.string() + "' && gnuplot coarse_graining.gp > coarse_graining.log 2>&1";
      if (sep.empty() || std::system(cmd.c_str()) != 0)
        log << "demfem calibrate: warning: gnuplot did not make coarse_graining.png (see "
            << (dir / "coarse_graining.log").string() << ")\n";

      log << "demfem calibrate: coarse graining at scale factors " << list;
      for (std::size_t q = 1; q < factor.size(); ++q)
        if (shifts[q])
          log << "; at " << format(factor[q]) << " the pair moved by " << x << " "
              << format(shifts[q]->shift[0]) << ", " << y << " " << format(shifts[q]->shift[1])
              << " (" << (shifts[q]->inside_valley ? "inside" : "OUTSIDE") << " the valley of "
              << first << ")";
      log << "; report: " << (cfg.output / "report.md").string() << "\n";
      return warnings;
    }
  } // namespace

  int calibrate(const fs::path &config_file, const fs::path &exe, std::ostream &log)
  {
    const Config cfg = read_config(config_file);
    const std::vector<calibration::Point> points = design_points(cfg);
    // the coarse-graining comparison: the whole calibration once per factor
    const bool coarse = !cfg.scale_factors.empty();
    const std::size_t n_factors = coarse ? cfg.scale_factors.size() : 1;

    // every run's scene, checked before anything starts
    std::vector<Scene> scenes;
    std::vector<std::vector<ScaleInfo>> scale(n_factors,
                                              std::vector<ScaleInfo>(cfg.experiments.size()));
    std::vector<Run> runs;
    auto at_factor = [&](const std::size_t q) {
      return coarse ? " at scale factor " + format(cfg.scale_factors[q]) : std::string();
    };
    const std::function<std::string(const Run &)> describe = [&](const Run &r) {
      return cfg.experiments[r.experiment].name + " " + cfg.parameters[0].entry.substr(8) + " = " +
             format(r.p[0]) + ", " + cfg.parameters[1].entry.substr(8) + " = " + format(r.p[1]) +
             at_factor(r.factor);
    };
    for (std::size_t k = 0; k < cfg.experiments.size(); ++k)
      {
        const ExperimentSpec &e = cfg.experiments[k];
        Scene base = read_scene_file(e.scene);
        runs::absolutize_files(base, e.scene);
        scenes.push_back(base);
        for (std::size_t q = 0; q < n_factors; ++q)
          {
            Scene scaled = base;
            if (coarse)
              {
                scaled.coarse_graining.scale_factor = cfg.scale_factors[q];
                scale[q][k] = scale_info(scaled, e.scene, config_file, cfg.scale_factors[q]);
              }
            // the twin pair's runs are the first factor's: the targets of every factor
            std::vector<calibration::Point> at = points;
            const bool with_twin = cfg.twin && q == 0;
            if (with_twin)
              at.push_back(*cfg.twin);
            for (std::size_t i = 0; i < at.size(); ++i)
              {
                Run run;
                run.experiment = k;
                run.factor = q;
                run.p = at[i];
                run.twin = with_twin && i + 1 == at.size();
                Scene s = scaled;
                for (unsigned int d = 0; d < 2; ++d)
                  s.contact.control.particle.*(entry_rules().at(cfg.parameters[d].entry).field) =
                      run.p[d];
                run.job = runs::make_job(s, cfg.output / "runs", e.name, describe(run));
                runs.push_back(run);
              }
          }
      }

    // the runs: Jobs at once, each a process of its own
    std::vector<runs::Job> jobs;
    for (const Run &r : runs)
      jobs.push_back(r.job);
    const std::size_t cached =
        std::count_if(jobs.begin(), jobs.end(), [](const runs::Job &j) { return j.cached; });
    log << "demfem calibrate: " << runs.size() << " runs (" << cfg.experiments.size()
        << " experiment(s) x " << points.size() << " points"
        << (coarse ? " x " + std::to_string(n_factors) + " scale factors" : std::string())
        << (cfg.twin ? (coarse ? " + the twin pair at the first" : " + the twin pair") : "")
        << "), " << cached << " cached, " << runs.size() - cached << " to run, " << cfg.jobs
        << " at once\n";
    if (runs::run_jobs(jobs, exe, cfg.jobs, "calibrate", log) == 130)
      return 130;
    for (std::size_t i = 0; i < runs.size(); ++i)
      {
        runs[i].job = jobs[i];
        if (jobs[i].failed)
          {
            runs[i].state = Run::State::failed;
            runs[i].failure = jobs[i].failure;
          }
      }

    // measurements
    for (Run &r : runs)
      if (r.state != Run::State::failed)
        try
          {
            measure(cfg.experiments[r.experiment], scenes[r.experiment], r);
            r.state = Run::State::done;
            log << "  " << describe(r) << (r.twin ? " (twin pair)" : "") << ": measured "
                << format(r.value) << " +- " << format(r.uncertainty) << " deg\n";
          }
        catch (const std::exception &e)
          {
            r.state = Run::State::failed;
            r.failure = std::string("measurement: ") + e.what();
            log << "demfem calibrate: warning: " << describe(r) << ": " << r.failure << "\n";
          }

    // surfaces and identification, per factor
    calibration::ParameterBox box;
    for (unsigned int d = 0; d < 2; ++d)
      {
        box.lower[d] = cfg.parameters[d].lower;
        box.upper[d] = cfg.parameters[d].upper;
        box.names[d] = cfg.parameters[d].entry.substr(8);
      }
    std::vector<Fit> fits;
    for (std::size_t q = 0; q < n_factors; ++q)
      fits.push_back(fit(cfg, box, runs, q, at_factor(q), log));

    // the report(s)
    if (!coarse)
      {
        if (!fits[0].failure.empty())
          return 1;
        write_report(cfg.output, config_file, cfg, points.size(), box, runs, fits[0], "", describe,
                     log);
        return 0;
      }
    bool all = true;
    for (std::size_t q = 0; q < n_factors; ++q)
      {
        if (!fits[q].failure.empty())
          {
            all = false;
            continue;
          }
        std::vector<Run> own;
        std::copy_if(runs.begin(), runs.end(), std::back_inserter(own),
                     [q](const Run &r) { return r.factor == q; });
        std::string note = "Coarse graining/Scale factor = " + format(cfg.scale_factors[q]) +
                           " in every experiment's scene: factor " + std::to_string(q + 1) +
                           " of " + std::to_string(n_factors) +
                           " of the coarse-graining comparison in [../report.md](../report.md).";
        if (cfg.twin && q > 0)
          note += " The targets are the measurements at the twin pair at the first scale factor, " +
                  format(cfg.scale_factors[0]) + " (its runs are in its report).";
        write_report(cfg.output / factor_folder(cfg.scale_factors[q]), config_file, cfg,
                     points.size(), box, own, fits[q], note, describe, log);
      }
    write_coarse_graining(config_file, cfg, points.size(), box, runs, fits, scale, log);
    return all ? 0 : 1;
  }
} // namespace app
