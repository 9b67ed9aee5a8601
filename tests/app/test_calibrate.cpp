// `demfem calibrate` and `demfem sweep` end to end on sweeps small enough for a test: a collapsing column at
// 3 x 3 (FRIC, NORMK) points, where the softest NORMK is refused by the run (too soft to carry
// the spheres' weight: the sweep survives and reports those runs), cached runs are not run again, and the report and plots are written. Bad
// configurations are refused with file, line, entry and range.
#include "common/run_demfem.h"
#include "common/unique_dir.h"

#include <app/output.h>

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include <sys/wait.h>

namespace fs = std::filesystem;
using demfem_test::demfem_executable;
using demfem_test::slurp;

namespace
{


  /// Runs `demfem calibrate config` in `dir`; returns the exit status, stderr in `err`.
  int calibrate(const fs::path &dir, const fs::path &config, std::string &err)
  {
    std::ostringstream line;
    line << "cd '" << dir.string() << "' && '" << demfem_executable().string() << "' calibrate '"
         << config.string() << "' 2>'" << (dir / "err.txt").string() << "'";
    const int status = std::system(line.str().c_str());
    err = slurp(dir / "err.txt");
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  }

  void write(const fs::path &p, const std::string &text)
  {
    std::ofstream(p) << text;
  }

  const char *column_scene = R"(set Title = column
set Random seed = 3
subsection Time
  set End time = 0.25
  set Critical fraction = 0.15
end
subsection Output
  set VTU interval = 0.25
end
subsection Contact
  set NDAMP  = 0.7
  set TDAMP  = 0.4
  set FRIC   = 0.41
  set FRICR  = 0.3
  set NORMK  = 0.01
end
subsection Material 1
  set Name          = gravel
  set Young modulus = 2e8
  set Poisson ratio = 0.25
  set Density       = 2600
end
subsection Plane wall 1
  set Name = floor
  subsection Coupling
    set NDAMP = 0.7
    set FRIC  = 0.6
  end
end
subsection Insertion 1
  set Kind            = fill_cylinder
  set Material        = gravel
  set Cylinder base   = 0, 0, 0.0025
  set Cylinder radius = 0.015
  set Cylinder height = 0.05
  set Count           = 200
  subsection Size distribution
    set Kind        = uniform
    set Min radius  = 0.002
    set Max radius  = 0.0025
  end
end
)";

  std::string config(const std::string &extra = "")
  {
    std::ostringstream c;
    c << R"(subsection Calibration
  set Output directory = out
  set Jobs = 2
  set Grid points = 3
  set Max degree = 1
)" << extra << R"(  subsection Parameter 1
    set Entry = Contact/FRIC
    set Lower = 0.2
    set Upper = 0.6
  end
  subsection Parameter 2
    set Entry = Contact/NORMK
    set Lower = 1e-6
    set Upper = 0.02
  end
  subsection Experiment 1
    set Name = column
    set Scene = column.prm
    set Measure = pile angle
    set Target = 20
    set Tolerance = 2
  end
end
)";
    return c.str();
  }
} // namespace

TEST(Calibrate, SweepSurvivesFailedRunsCachesAndReports)
{
  const demfem_test::UniqueDir dir;
  write(dir / "column.prm", column_scene);
  write(dir / "sweep.prm", config());
  std::string err;
  ASSERT_EQ(calibrate(dir, "sweep.prm", err), 0) << err;
  EXPECT_NE(err.find("9 runs (1 experiment(s) x 9 points), 0 cached, 9 to run, 2 at once"),
            std::string::npos)
    << err;
  // NORMK = 1e-6: each of the 3 runs refuses the scene (exit 1: too soft for the weight)
  std::size_t failed = 0;
  for (std::size_t at = err.find("FAILED (exit status 1"); at != std::string::npos;
       at = err.find("FAILED (exit status 1", at + 1))
    ++failed;
  EXPECT_EQ(failed, 3u) << err;
  EXPECT_NE(err.find("determines no pair"), std::string::npos) << err;
  const std::string report = slurp(dir / "out" / "report.md");
  EXPECT_NE(report.find("| column | 1 |"), std::string::npos) << report; // degree 1
  EXPECT_NE(report.find("| 6 |"), std::string::npos) << report;         // from 6 runs
  EXPECT_NE(report.find("failed: exit status 1"), std::string::npos) << report;
  // each failed run's log holds the run's own reason
  std::size_t refused = 0;
  for (const fs::directory_entry &run : fs::directory_iterator(dir / "out" / "runs"))
    if (slurp(run.path() / "run.log").find("too soft to carry the particles' own weight") !=
        std::string::npos)
      ++refused;
  EXPECT_EQ(refused, 3u);
  EXPECT_TRUE(fs::exists(dir / "out" / "identification.png"));
  EXPECT_TRUE(fs::exists(dir / "out" / "surface_1.png"));

  // again: the 6 finished runs are cached, only the failed ones run
  ASSERT_EQ(calibrate(dir, "sweep.prm", err), 0) << err;
  EXPECT_NE(err.find("6 cached, 3 to run"), std::string::npos) << err;
  EXPECT_EQ(slurp(dir / "out" / "report.md").find("| cached |") != std::string::npos, true);
}

// A Latin hypercube of 6 runs: one run in each sixth of each parameter's range.
TEST(Calibrate, LatinHypercubeStratifiesBothParameters)
{
  const demfem_test::UniqueDir dir;
  write(dir / "column.prm", column_scene);
  std::string c = config("  set Design = latin hypercube\n  set Runs = 6\n  set Seed = 4\n");
  c.replace(c.find("Contact/NORMK"), 13, "Contact/FRICR");
  c.replace(c.find("set Lower = 1e-6"), 16, "set Lower = 0.05");
  c.replace(c.find("set Upper = 0.02"), 16, "set Upper = 0.35");
  write(dir / "lhs.prm", c);
  std::string err;
  ASSERT_EQ(calibrate(dir, "lhs.prm", err), 0) << err;
  const std::string report = slurp(dir / "out" / "report.md");
  EXPECT_NE(report.find("design latin hypercube, 6 points"), std::string::npos) << report;
  // the runs' table: | column | FRIC | FRICR | ...
  std::array<std::array<int, 6>, 2> hits{};
  std::istringstream rows(report.substr(report.find("## Runs")));
  std::string line;
  int n = 0;
  while (std::getline(rows, line))
    if (line.rfind("| column | ", 0) == 0)
      {
        double fric = 0.0, fricr = 0.0;
        ASSERT_EQ(std::sscanf(line.c_str(), "| column | %lf | %lf |", &fric, &fricr), 2) << line;
        ++hits[0][std::min(5, int((fric - 0.2) / 0.4 * 6.0))];
        ++hits[1][std::min(5, int((fricr - 0.05) / 0.3 * 6.0))];
        ++n;
      }
  EXPECT_EQ(n, 6);
  for (const auto &h : hits)
    for (const int k : h)
      EXPECT_EQ(k, 1) << report;
}

TEST(Calibrate, BadConfigurationsNameFileLineAndRange)
{
  const demfem_test::UniqueDir dir;
  write(dir / "column.prm", column_scene);
  struct Case
  {
    std::string extra, expected;
  };
  const Case cases[] = {
    {"  set Runs = 2\n", "sweep.prm:6: Calibration/Runs = 2: out of range; valid: 5 <= Runs <= 400"},
    {"  set Desing = grid\n",
     "sweep.prm:6: Calibration/Desing = grid: unknown entry; valid: Design, Grid points, Jobs"},
    {"  set Twin pair = 0.9, 0.01\n",
     "Calibration/Twin pair = 0.9, 0.01: outside the box; valid: Lower <= value <= Upper"},
    {"  set Design = sobol\n",
     "sweep.prm:6: Calibration/Design = sobol: unknown design; valid: grid, latin hypercube"}};
  for (const Case &c : cases)
    {
      write(dir / "sweep.prm", config(c.extra));
      std::string err;
      EXPECT_EQ(calibrate(dir, "sweep.prm", err), 1) << c.extra;
      EXPECT_NE(err.find(c.expected), std::string::npos) << err;
      EXPECT_FALSE(fs::exists(dir / "out")) << "nothing runs on a bad configuration";
    }
  // a scene the sweep cannot vary: the scene's own error, before any run
  std::string bad = config();
  bad.replace(bad.find("column.prm"), 10, "missing.prm");
  write(dir / "sweep.prm", bad);
  std::string err;
  EXPECT_EQ(calibrate(dir, "sweep.prm", err), 1);
  EXPECT_NE(err.find("missing.prm: no such file"), std::string::npos) << err;
}

// Calibration/Scale factors: a non-positive, non-finite or repeated factor is refused with the
// file, line, entry and range; a scene that cannot be built at a factor (a fill by count whose
// larger spheres the region cannot hold) is refused before any run, the factor named.
TEST(Calibrate, BadScaleFactorsNameFileLineAndRange)
{
  const demfem_test::UniqueDir dir;
  write(dir / "column.prm", column_scene);
  const std::string range = "valid: positive finite factors, each once";
  const std::pair<std::string, std::string> cases[] = {
      {"1, 0", "sweep.prm:6: Calibration/Scale factors = 1, 0: factor 0 is not positive; " + range},
      {"-2", "sweep.prm:6: Calibration/Scale factors = -2: factor -2 is not positive; " + range},
      {"1, inf",
       "sweep.prm:6: Calibration/Scale factors = 1, inf: not a list of finite numbers; " + range},
      {"1, nan",
       "sweep.prm:6: Calibration/Scale factors = 1, nan: not a list of finite numbers; " + range},
      {"2, 1, 2.0",
       "sweep.prm:6: Calibration/Scale factors = 2, 1, 2.0: factor 2 is repeated; " + range},
      {"1, x",
       "sweep.prm:6: Calibration/Scale factors = 1, x: not a list of finite numbers; " + range}};
  for (const auto &[value, expected] : cases)
    {
      write(dir / "sweep.prm", config("  set Scale factors = " + value + "\n"));
      std::string err;
      EXPECT_EQ(calibrate(dir, "sweep.prm", err), 1) << value;
      EXPECT_NE(err.find(expected), std::string::npos) << err;
      EXPECT_FALSE(fs::exists(dir / "out")) << "nothing runs on a bad configuration";
    }
  // 200 spheres of 4-5 mm (factor 2) do not fit the fill cylinder: refused, naming the factor
  write(dir / "sweep.prm", config("  set Scale factors = 1, 2\n"));
  std::string err;
  EXPECT_EQ(calibrate(dir, "sweep.prm", err), 1);
  EXPECT_NE(err.find("Insertion 1/Count = 200: the random fill stopped"), std::string::npos) << err;
  EXPECT_NE(
      err.find("(at Coarse graining/Scale factor = 2 of Calibration/Scale factors in sweep.prm)"),
      std::string::npos)
      << err;
  EXPECT_FALSE(fs::exists(dir / "out" / "runs"));
}

namespace
{
  /// The cells of a markdown table row "| a | b |" ({} when `line` is not a row).
  std::vector<std::string> cells(const std::string &line)
  {
    std::vector<std::string> out;
    if (line.rfind("| ", 0) != 0)
      return out;
    std::istringstream in(line.substr(1));
    for (std::string c; std::getline(in, c, '|');)
      {
        const std::size_t a = c.find_first_not_of(' '), b = c.find_last_not_of(' ');
        out.push_back(a == std::string::npos ? "" : c.substr(a, b - a + 1));
      }
    return out;
  }

  /// The row of `text`'s table whose first cell is `first` ({} when none).
  std::vector<std::string> row(const std::string &text, const std::string &first)
  {
    std::istringstream in(text);
    for (std::string line; std::getline(in, line);)
      if (const std::vector<std::string> c = cells(line); !c.empty() && c[0] == first)
        return c;
    return {};
  }
} // namespace

// The same twin calibration at scale factors 1 and 1.5 of two collapsing columns (filled to a
// solid fraction, so that the count falls as 1/f^3; the first names its diameter D = 3 cm):
// each factor's runs are scenes of that factor with radii scaled by it, S_n = D / r_max =
// 0.03 / (0.0025 f) is 12 and 8 (eq. 4), undefined for the second scene, both factors are
// calibrated against the first factor's twin targets, and the coarse-graining table's shift is
// the difference of the two factors' pairs, relative to the first factor's valley extent.
TEST(Calibrate, TwoScaleFactorsShiftOfThePair)
{
  const demfem_test::UniqueDir dir;
  std::string column = column_scene;
  column.replace(column.find("  set Count           = 200\n"), 28,
                 "  set Target          = solid_fraction\n  set Solid fraction  = 0.25\n");
  std::string tall = column;
  tall.replace(tall.find("set Random seed = 3"), 19, "set Random seed = 7");
  tall.replace(tall.find("Cylinder radius = 0.015"), 23, "Cylinder radius = 0.013");
  tall.replace(tall.find("Cylinder height = 0.05"), 22, "Cylinder height = 0.07");
  column +=
      "subsection Coarse graining\n  set Length name = column diameter\n  set Length = 0.03\nend\n";
  write(dir / "column.prm", column);
  write(dir / "tall.prm", tall);
  write(dir / "cg.prm", R"(subsection Calibration
  set Output directory = out
  set Jobs = 2
  set Grid points = 3
  set Max degree = 1
  set Twin pair = 0.6, 0.4
  set Scale factors = 1, 1.5
  subsection Parameter 1
    set Entry = Contact/FRIC
    set Lower = 0.3
    set Upper = 0.9
  end
  subsection Parameter 2
    set Entry = Contact/FRICR
    set Lower = 0.2
    set Upper = 0.6
  end
  subsection Experiment 1
    set Name = column
    set Scene = column.prm
    set Measure = pile angle
    set Bin width = 0.004
    set Target = 0
    set Tolerance = 2
  end
  subsection Experiment 2
    set Name = tall
    set Scene = tall.prm
    set Measure = pile angle
    set Bin width = 0.004
    set Target = 0
    set Tolerance = 2
  end
end
)");
  std::string err;
  const int status = calibrate(dir, "cg.prm", err);
  EXPECT_NE(err.find("38 runs (2 experiment(s) x 9 points x 2 scale factors + the twin pair at the "
                     "first), 0 cached, 38 to run"),
            std::string::npos)
      << err;
  const std::string report = slurp(dir / "out" / "report.md");
  ASSERT_NE(report.find("\n## Coarse graining\n"), std::string::npos) << err << report;
  const std::vector<std::string> header = row(report, "scale factor");
  ASSERT_EQ(header.size(), 14u) << report;
  EXPECT_EQ(header[5], "FRIC");
  EXPECT_EQ(header[8], "shift FRIC");
  EXPECT_EQ(header[10], "shift FRIC / valley extent");
  const std::vector<std::string> one = row(report, "1"), other = row(report, "1.5");
  ASSERT_EQ(one.size(), 14u) << report;
  ASSERT_EQ(other.size(), 14u) << report;

  // S_n = D / r_max with r_max = 2.5 mm x f; the second scene names no length
  EXPECT_NEAR(std::stod(one[1]), 12.0, 1e-5);
  EXPECT_NEAR(std::stod(other[1]), 8.0, 1e-5);
  EXPECT_EQ(one[2], "undefined");
  EXPECT_NE(report.find("S_n of tall is undefined: its scene names no characteristic length"),
            std::string::npos);
  EXPECT_NE(report.find("scale number S_n = D/r = 8 for column diameter"), std::string::npos)
      << "the builder's warning below 10";
  // a fill to a solid fraction: N ~ 1/f^3 (1.5^3 = 3.375), within the fill's last sphere
  for (const int k : {3, 4})
    {
      const double n1 = std::stod(one[k]), n2 = std::stod(other[k]);
      EXPECT_GT(n1, 150.0) << one[k];
      EXPECT_NEAR(n1 / n2, 3.375, 0.2) << one[k] << " / " << other[k];
    }

  // each factor's runs: scenes of that factor, their spheres' radii 2 .. 2.5 mm times it
  for (const auto &[factor, folder] : {std::pair{1.0, "scale_1"}, std::pair{1.5, "scale_1.5"}})
    {
      const std::string own = slurp(dir / "out" / folder / "report.md");
      ASSERT_FALSE(own.empty()) << folder;
      char setting[64];
      std::snprintf(setting, sizeof setting, "  set Scale factor = %g\n", factor);
      std::size_t n_runs = 0;
      std::istringstream rows(own.substr(own.find("## Runs")));
      for (std::string line; std::getline(rows, line);)
        if (const std::vector<std::string> c = cells(line); c.size() == 7 && c[6].size() > 2 &&
                                                            c[6].front() == '`' &&
                                                            c[5].rfind("failed: exit", 0) != 0)
          {
            const fs::path run = dir / "out" / "runs" / c[6].substr(1, c[6].size() - 2);
            EXPECT_NE(slurp(run / "scene.prm").find(setting), std::string::npos) << run;
            const auto snapshots = app::read_pvd(run / "particles.pvd");
            const app::ParticleSnapshot s = app::read_particles_vtu(snapshots.back().second);
            ASSERT_FALSE(s.radius.empty());
            const auto [lo, hi] = std::minmax_element(s.radius.begin(), s.radius.end());
            EXPECT_GE(*lo, 0.002 * factor * (1 - 1e-12)) << run;
            EXPECT_LE(*hi, 0.0025 * factor * (1 + 1e-12)) << run;
            ++n_runs;
          }
      // the first factor's table holds the twin runs too
      EXPECT_EQ(n_runs, factor == 1.0 ? 20u : 18u) << own;
      // the pair in the table is the factor's own report's
      const std::string pair = "**FRIC = " + (factor == 1.0 ? one : other)[5] +
                               ", FRICR = " + (factor == 1.0 ? one : other)[6] + "**";
      EXPECT_NE(own.find(pair), std::string::npos) << pair << "\n" << own;
    }
  // both factors calibrated against the first factor's twin targets
  const std::string r1 = slurp(dir / "out" / "scale_1" / "report.md");
  const std::string r2 = slurp(dir / "out" / "scale_1.5" / "report.md");
  for (const char *target : {"column: pile angle [deg]", "tall: pile angle [deg]"})
    {
      ASSERT_GE(row(r1, target).size(), 2u) << r1;
      EXPECT_EQ(row(r1, target)[1], row(r2, target).at(1)) << target;
    }

  // the shift: the two pairs' difference, over the first factor's valley extent
  const double d0 = std::stod(other[5]) - std::stod(one[5]);
  const double d1 = std::stod(other[6]) - std::stod(one[6]);
  EXPECT_NEAR(std::stod(other[8]), d0, 2e-6 * (1 + std::abs(d0)));
  EXPECT_NEAR(std::stod(other[9]), d1, 2e-6 * (1 + std::abs(d1)));
  EXPECT_EQ(one[8], "0");
  EXPECT_EQ(one[9], "0");
  EXPECT_EQ(one[12], "yes") << "the first pair lies in its own valley";
  double v[4] = {};
  const std::size_t at = r1.find("Valley of pairs meeting every target");
  ASSERT_NE(at, std::string::npos) << r1;
  const std::string valley = r1.substr(r1.find("): FRIC ", at) + 8);
  ASSERT_EQ(std::sscanf(valley.c_str(), "%lf .. %lf, FRICR %lf .. %lf", &v[0], &v[1], &v[2], &v[3]),
            4)
      << valley;
  for (const int q : {0, 1})
    {
      const double extent = v[2 * q + 1] - v[2 * q];
      if (extent > 0)
        EXPECT_NEAR(std::stod(other[10 + q]), (q == 0 ? d0 : d1) / extent,
                    1e-4 * (1 + std::abs((q == 0 ? d0 : d1) / extent)));
      else
        EXPECT_EQ(other[10 + q], "-");
    }
  // outside the first factor's valley: warned, with the paper's caveat; inside: no warning
  const bool warned = report.find("lies outside the valley of scale factor 1: coarse graining "
                                  "changed the calibrated parameters") != std::string::npos;
  EXPECT_EQ(warned, other[12] == "NO") << report;
  EXPECT_TRUE(other[12] == "NO" || other[12] == "yes") << other[12];
  if (other[12] == "yes") // inside the valley: within its extent (give or take a grid cell)
    for (const int q : {0, 1})
      {
        const double p = std::stod(other[5 + q]), cell = (q == 0 ? 0.6 : 0.4) / 100;
        EXPECT_GE(p, v[2 * q] - cell);
        EXPECT_LE(p, v[2 * q + 1] + cell);
      }
  EXPECT_TRUE(fs::exists(dir / "out" / "coarse_graining.png"));
  EXPECT_TRUE(fs::exists(dir / "out" / "scale_1.5" / "identification.png"));
  EXPECT_EQ(status, 0) << err;

  // again: every run cached, the same report
  ASSERT_EQ(calibrate(dir, "cg.prm", err), 0) << err;
  EXPECT_NE(err.find("38 cached, 0 to run"), std::string::npos) << err;
  EXPECT_EQ(slurp(dir / "out" / "report.md"), report);
}

// `demfem sweep`: the DEM critical fraction of the column against a fine reference, the
// kinetic energy's history compared; the cheapest setting below the target is the one with the
// least CPU time among those below it; a missing column names the file and its columns.
TEST(Sweep, SpeedAgainstErrorOfOneSetting)
{
  const demfem_test::UniqueDir dir;
  std::string scene = column_scene;
  scene.replace(scene.find("  set VTU interval = 0.25\n"), 26,
                "  set VTU interval = 0.25\n  set Diagnostics interval = 0.005\n");
  write(dir / "column.prm", scene);
  const std::string sweep = R"(subsection Sweep
  set Output directory = out
  set Scene = column.prm
  set Entry = Time/Critical fraction
  set Values = 0.4, 0.1
  set Reference = 0.025
  set Measure = diagnostics.csv:kinetic_translational
  set Error target = 0.2
end
)";
  write(dir / "sweep.prm", sweep);
  std::ostringstream line;
  line << "cd '" << dir.path().string() << "' && '" << demfem_executable().string()
       << "' sweep sweep.prm 2>err.txt";
  ASSERT_EQ(std::system(line.str().c_str()), 0) << slurp(dir / "err.txt");
  const std::string err = slurp(dir / "err.txt");
  EXPECT_NE(err.find("over 2 values and the reference 0.025, 0 cached, 3 to run"),
            std::string::npos)
    << err;
  // the table: value, CPU seconds, error; the cheapest below 0.2 named in the report
  std::ifstream csv(dir / "out" / "sweep.csv");
  std::string header, row;
  std::getline(csv, header);
  EXPECT_EQ(header, "value,cpu_seconds,error");
  double best_value = -1.0, best_seconds = 1e300;
  int rows = 0;
  while (std::getline(csv, row))
    {
      double v = 0.0, t = 0.0, e = 0.0;
      ASSERT_EQ(std::sscanf(row.c_str(), "%lf,%lf,%lf", &v, &t, &e), 3) << row;
      EXPECT_GT(t, 0.0);
      EXPECT_GT(e, 0.0);  // a coarser step changes the history
      EXPECT_LT(e, 1.0);
      if (e <= 0.2 && t < best_seconds)
        {
          best_seconds = t;
          best_value = v;
        }
      ++rows;
    }
  EXPECT_EQ(rows, 2);
  const std::string report = slurp(dir / "out" / "report.md");
  if (best_value > 0.0)
    {
      char expected[64];
      std::snprintf(expected, sizeof expected, "**Critical fraction = %g**", best_value);
      EXPECT_NE(report.find(expected), std::string::npos) << report;
    }
  EXPECT_TRUE(fs::exists(dir / "out" / "sweep.png"));

  std::string bad = sweep;
  bad.replace(bad.find("kinetic_translational"), 21, "kinetic_energy");
  write(dir / "bad.prm", bad);
  std::ostringstream again;
  again << "cd '" << dir.path().string() << "' && '" << demfem_executable().string()
        << "' sweep bad.prm 2>err2.txt";
  EXPECT_NE(std::system(again.str().c_str()), 0);
  EXPECT_NE(slurp(dir / "err2.txt").find("diagnostics.csv: no column 'kinetic_energy' (its columns: time,step"),
            std::string::npos)
    << slurp(dir / "err2.txt");
}
