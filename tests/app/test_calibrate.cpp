// `demfem calibrate` and `demfem sweep` end to end on sweeps small enough for a test: a collapsing column at
// 3 x 3 (FRIC, NORMK) points, where the softest NORMK is refused by the run (too soft to carry
// the spheres' weight: the sweep survives and reports those runs), cached runs are not run again, and the report and plots are written. Bad
// configurations are refused with file, line, entry and range.
#include "common/run_demfem.h"
#include "common/unique_dir.h"

#include <gtest/gtest.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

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
