/// @file
/// The energy balance of diagnostics.csv closes in a `demfem run`: 1000 spheres filled at random
/// into a box settle on a frictional floor (normal and tangential damping, Coulomb friction)
/// for 0.4 s. The column energy_balance = kinetic + potential + elastic + dissipated − work −
/// inserted must stay at its initial value (the potential energy of the fill).
///
/// Measured largest deviation, all of it gained while the fill lands on the floor (0.05–0.1 s):
/// 6.8e-4 of it at the default Critical fraction 0.1 (Δt = 4.0e-5 s) and 3.2e-4 at 0.05
/// (1.5e-4 at Δt = 1e-5 s): first order, what remains being the stick–slip transitions
/// (energy.h). Before the dissipation was booked with the velocities of t^{n+1}: 7.3e-3 at 0.1,
/// 1.95e-3 at Δt = 2e-5 s, 5.4e-4 at 1e-5 s — the O(Δt²) error of booking the dashpots and the
/// Coulomb force with the predicted velocity the dashpots read, about 2.8e-3 of the energy of each
/// damped impact at t_c/50, which grew from 1.5e-3 when the clamp of the sliding reset
/// (coulomb.h) removed a first-order error of the opposite sign that had hidden it (the old reset
/// loaded the spring against the cap: −7.7e-3, −4.3e-3, −2.3e-3 of KE₀ at t_c/50, 100, 200 for a
/// sphere hitting the floor at v_t = 2 v_n). Tolerances: 1e-3 at 0.1, 5e-4 at 0.05, and the drift
/// at 0.05 below 0.65 of that at 0.1 (first order gives 0.5). The tallies of dissipation only
/// grow.

#include <app/run.h>
#include <app/scene_file.h>

#include <gtest/gtest.h>

#include "common/unique_dir.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace fs = std::filesystem;

namespace
{
  const char *const scene_text = R"(set Title       = fill settling on a frictional floor
set Random seed = 7
subsection Time
  set End time = 0.4
end
subsection Output
  set VTU interval         = 0.4
  set Diagnostics interval = 0.05
  set Checkpoint interval  = 1
end
subsection Contact
  set NDAMP = 0.3
  set TDAMP = 0.3
  set FRIC  = 0.5
end
subsection Material 1
  set Name          = g
  set Young modulus = 1e7
  set Poisson ratio = 0.3
  set Density       = 2500
end
subsection Plane wall 1
  set Name   = floor
  subsection Coupling
    set NDAMP = 0.3
    set TDAMP = 0.3
    set FRIC  = 0.5
  end
end
subsection Insertion 1
  set Kind     = fill_box
  set Material = g
  set Box min  = 0, 0, 0.001
  set Box max  = 0.03, 0.03, 0.05
  set Count    = 1000
  subsection Size distribution
    set Kind   = fixed
    set Radius = 0.001
  end
end
)";

  /// The scene at Critical fraction `fraction` (the default is 0.1).
  std::string scene_at(const double fraction)
  {
    std::string text = scene_text;
    const std::string at = "  set End time = 0.4\n";
    text.insert(text.find(at) + at.size(),
                "  set Critical fraction = " + std::to_string(fraction) + "\n");
    return text;
  }

  std::vector<std::vector<std::string>> read_csv(const fs::path &path)
  {
    std::ifstream in(path);
    std::vector<std::vector<std::string>> rows;
    std::string line;
    while (std::getline(in, line))
      {
        std::vector<std::string> row;
        std::stringstream ss(line);
        std::string cell;
        while (std::getline(ss, cell, ','))
          row.push_back(cell);
        rows.push_back(row);
      }
    return rows;
  }
} // namespace

struct FillDrift
{
  double worst = 0.0, e0 = 0.0, friction = 0.0;
};

FillDrift settle(const double fraction)
{
  const demfem_test::UniqueDir dir;
  const fs::path scene = dir / "fill.prm";
  std::ofstream(scene) << scene_at(fraction);

  app::RunOptions o;
  o.output_directory = dir / "out";
  o.progress = app::ProgressMode::never;
  std::ostringstream log;
  app::SourceMap source;
  const app::RunResult r =
    app::run_scene(app::read_scene_file(scene, &source), scene, &source, o, log);
  EXPECT_EQ(r.status, app::RunResult::Status::finished) << r.message;

  const auto rows = read_csv(dir / "out" / "diagnostics.csv");
  EXPECT_GT(rows.size(), 5u);
  if (rows.size() < 2)
    return {};
  const auto column = [&](const std::string &name) {
    const auto &h = rows.front();
    const auto it = std::find(h.begin(), h.end(), name);
    EXPECT_NE(it, h.end()) << name;
    return std::size_t(it - h.begin());
  };
  const std::size_t balance = column("energy_balance"), friction = column("dissipated_friction"),
                    normal = column("dissipated_normal_damping");
  FillDrift d;
  d.e0 = std::stod(rows[1][balance]);
  double last_friction = 0.0, last_normal = 0.0;
  for (std::size_t k = 1; k < rows.size(); ++k)
    {
      d.worst = std::max(d.worst, std::abs(std::stod(rows[k][balance]) - d.e0) / d.e0);
      EXPECT_GE(std::stod(rows[k][friction]), last_friction);
      EXPECT_GE(std::stod(rows[k][normal]), last_normal);
      last_friction = std::stod(rows[k][friction]);
      last_normal = std::stod(rows[k][normal]);
    }
  d.friction = last_friction;
  std::printf("Critical fraction %.2f: energy balance drift over 0.4 s: %.2e of %.4e J (friction "
              "dissipated %.3e J)\n",
              fraction, d.worst, d.e0, d.friction);
  return d;
}

TEST(EnergyDiagnostics, BalanceOfASettlingFillCloses)
{
  const FillDrift coarse = settle(0.1), fine = settle(0.05);
  std::printf("drift ratio %.2f (order %.2f)\n", fine.worst / coarse.worst,
              std::log2(coarse.worst / fine.worst));
  EXPECT_LT(coarse.worst, 1e-3);
  EXPECT_LT(fine.worst, 5e-4);
  EXPECT_LT(fine.worst, 0.65 * coarse.worst);
  EXPECT_GT(coarse.friction, 0.1 * coarse.e0); // friction did work
  EXPECT_GT(fine.friction, 0.1 * fine.e0);
}
