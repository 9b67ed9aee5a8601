// The hopper-discharge experiment (`demfem hopper`): the orifice plate's STL has the hole's
// area; a tiny silo discharges through its orifice, and the measured rate is positive, below the
// free-fall bound, and the mass that passed the probe is the mass the silo lost; a configuration
// with one orifice is refused naming the entry.
#include "common/run_demfem.h"
#include "common/unique_dir.h"

#include <app/hopper.h>
#include <app/input_error.h>
#include <app/output.h>
#include <app/run.h>
#include <app/scene_file.h>

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <sstream>
#include <string>
#include <vector>

#include <sys/wait.h>

namespace fs = std::filesystem;
using demfem_test::demfem_executable;

namespace
{

  /// The material: 4 mm spheres (radius 2 mm fixed), the card of examples/21_hopper.
  const char *material_scene = R"(set Title = hopper test material
set Random seed = 4
subsection Time
  set Critical fraction = 0.4
end
subsection Contact
  set NDAMP  = 0.7
  set TDAMP  = 0.3
  set FRIC   = 0.4
  set FRICR  = 0.02
  set NORMK  = 0.01
end
subsection Material 1
  set Name          = glass
  set Young modulus = 2e8
  set Density       = 2500
end
subsection Insertion 1
  set Kind     = fill_box
  set Material = glass
  set Box min  = 0, 0, 0
  set Box max  = 0.02, 0.02, 0.02
  set Count    = 10
  subsection Size distribution
    set Kind   = fixed
    set Radius = 0.002
  end
end
)";
} // namespace

// The plate's triangles cover the square minus a hole of area π D²/4 (the 48-gon's area is
// matched to the circle's), and every vertex of the hole lies at the 48-gon's circumradius.
TEST(Hopper, OrificePlateHasTheHolesArea)
{
  demfem_test::UniqueDir dir;
  const double a = 0.03, D = 0.021;
  app::write_orifice_plate_stl(dir / "plate.stl", a, D);
  std::ifstream in(dir / "plate.stl");
  std::string word;
  std::vector<std::array<double, 3>> v;
  while (in >> word)
    if (word == "vertex")
      {
        std::array<double, 3> p;
        in >> p[0] >> p[1] >> p[2];
        v.push_back(p);
      }
  ASSERT_EQ(v.size(), 3u * 2u * 48u);
  double area = 0.0, r_min = 1e9, r_max = 0.0;
  for (std::size_t i = 0; i < v.size(); i += 3)
    {
      const double ux = v[i + 1][0] - v[i][0], uy = v[i + 1][1] - v[i][1];
      const double wx = v[i + 2][0] - v[i][0], wy = v[i + 2][1] - v[i][1];
      area += 0.5 * std::abs(ux * wy - uy * wx);
      for (int k = 0; k < 3; ++k)
        {
          EXPECT_EQ(v[i + k][2], 0.0);
          const double r = std::hypot(v[i + k][0], v[i + k][1]);
          r_min = std::min(r_min, r);
          r_max = std::max(r_max, std::max(std::abs(v[i + k][0]), std::abs(v[i + k][1])));
        }
    }
  const double hole = std::numbers::pi * D * D / 4.0;
  EXPECT_NEAR(area, 4.0 * a * a - hole, 1e-12);
  const double n = 48.0;
  EXPECT_NEAR(r_min, 0.5 * D * std::sqrt(2.0 * std::numbers::pi / (n * std::sin(2.0 * std::numbers::pi / n))), 1e-12);
  EXPECT_NEAR(r_max, a, 1e-15); // the edge reaches the square's sides
  EXPECT_THROW(app::write_orifice_plate_stl(dir / "bad.stl", a, 2.0 * a), app::InputError);
  EXPECT_THROW(app::write_orifice_plate_stl(dir / "bad.stl", a, D, 20), app::InputError);
}

// A silo of 40 mm with a 20 mm orifice (D/d = 5), 700 spheres of 4 mm filled up to 0.1 m,
// 0.6 s of discharge. Checks that cannot pass by accident:
// - the rate is positive with an uncertainty below a third of it (a steady flow was measured);
// - it is below the free-fall bound ρ_b A √(2 g H) (every grain falling freely from the fill's
//   top through the orifice's area A = π D²/4);
// - the mass that passed the probe plane, ∫ W dt, is the mass the silo lost, inventory minus
//   what remains less the spheres in flight between the floor and the plane, to 2 % plus the
//   mass of 2 spheres (the slab estimator's own noise), and the silo's loss rate over the
//   window is W;
// - the inventory is the 700 spheres' mass, ρ (4/3) π r³ each.
TEST(Hopper, TinySiloDischargesWithAMassBalance)
{
  demfem_test::UniqueDir dir;
  std::ofstream(dir / "material.prm") << material_scene;
  const app::Scene material = app::read_scene_file(dir / "material.prm");
  app::HopperSpec spec;
  spec.orifice_diameters = {0.02, 0.025};
  spec.silo_diameter = 0.04;
  spec.particles = 700;
  spec.fill_height = 0.1;
  spec.end_time = 0.6;
  spec.probe_interval = 10;
  spec.discharge = {.start_fraction = 0.05, .start_time = 0.25, .end_fraction = 0.7, .blocks = 5};
  const double D = 0.02;
  app::write_orifice_plate_stl(dir / "plate.stl", 0.5 * spec.silo_diameter + 0.004, D);
  app::Scene scene = app::hopper_scene(material, spec, D, dir / "plate.stl");
  scene.output.directory = (dir / "run").string();
  scene.output.vtu_interval = spec.end_time; // the last snapshot: the spheres still in flight
  app::RunOptions options;
  options.progress = app::ProgressMode::never;
  std::ostringstream log;
  const app::RunResult result = app::run_scene(scene, dir / "scene.prm", nullptr, options, log);
  ASSERT_EQ(result.status, app::RunResult::Status::finished) << result.message << log.str();
  const app::HopperRun r = app::measure_hopper_run(dir / "run", scene, spec, D);

  const double r0 = 0.002, m1 = 2500.0 * 4.0 / 3.0 * std::numbers::pi * r0 * r0 * r0;
  EXPECT_NEAR(r.inventory, 700 * m1, 1e-9 * 700 * m1);
  EXPECT_NEAR(r.particle_diameter, 2.0 * r0, 1e-9);
  const double w = r.discharge.rate;
  EXPECT_GT(w, 0.0);
  EXPECT_LT(r.discharge.uncertainty, w / 3.0);
  ASSERT_GT(r.bulk_density, 0.0);
  EXPECT_LT(r.bulk_density, 2500.0 * 0.74); // below the densest packing of spheres
  const double bound = r.bulk_density * std::numbers::pi * D * D / 4.0 *
                       std::sqrt(2.0 * 9.81 * spec.fill_height);
  EXPECT_LT(w, bound);
  const double lost = r.inventory - r.remaining;
  EXPECT_GT(lost, 0.2 * r.inventory); // most of the window's mass did leave
  // the spheres that left the silo but have not reached the probe plane yet
  const auto snapshots = app::read_pvd(dir / "run" / "particles.pvd");
  ASSERT_FALSE(snapshots.empty());
  const app::ParticleSnapshot last = app::read_particles_vtu(snapshots.back().second);
  const double z_probe = scene.probes.front().point.z;
  ASSERT_EQ(scene.probes.front().name, "flow");
  double in_flight = 0.0;
  for (const auto &x : last.position)
    if (x.z() < 0.0 && x.z() > z_probe)
      in_flight += m1;
  EXPECT_NEAR(r.discharge.discharged_mass, lost - in_flight, 0.02 * lost + 2.0 * m1);
  // the silo's own loss rate over the window is the probe's W, within 3 of W's errors and the
  // mass of 3 spheres in flight over the window's length
  const double span = r.discharge.window_end - r.discharge.window_start;
  EXPECT_NEAR(r.silo_rate, w, 3.0 * r.discharge.uncertainty + 3.0 * m1 / span);
  std::printf("W = %g +- %g kg/s (free-fall bound %g), rho_b = %g kg/m^3, passed the probe %g kg, "
              "silo lost %g kg, %g kg in flight, silo's loss rate %g kg/s\n",
              w, r.discharge.uncertainty, bound, r.bulk_density, r.discharge.discharged_mass, lost,
              in_flight, r.silo_rate);
}

// `demfem hopper` with one orifice is refused before any run, naming the entry and its line; so
// is a silo too narrow for an orifice, with the bound.
TEST(Hopper, OneOrificeIsRefused)
{
  demfem_test::UniqueDir dir;
  std::ofstream(dir / "material.prm") << material_scene;
  std::ofstream(dir / "hopper.prm") << "subsection Hopper\n  set Scene = material.prm\n"
                                       "  set Orifice diameters = 0.02\nend\n";
  const std::string cmd = "cd '" + dir.path().string() + "' && '" + demfem_executable().string() +
                          "' hopper hopper.prm 2> err.txt";
  const int status = std::system(cmd.c_str());
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 1);
  std::ifstream in(dir / "err.txt");
  std::stringstream err;
  err << in.rdbuf();
  EXPECT_NE(err.str().find("hopper.prm:3: Hopper/Orifice diameters"), std::string::npos) << err.str();
  EXPECT_FALSE(fs::exists(dir / "output")) << "nothing is written for a refused configuration";

  // a silo too narrow for its largest orifice: refused before a plate or a run is written
  std::ofstream(dir / "hopper.prm") << "subsection Hopper\n  set Scene = material.prm\n"
                                       "  set Orifice diameters = 0.02, 0.025\n"
                                       "  set Silo diameter = 0.03\nend\n";
  const int narrow = std::system(cmd.c_str());
  ASSERT_TRUE(WIFEXITED(narrow));
  EXPECT_EQ(WEXITSTATUS(narrow), 1);
  std::ifstream in2(dir / "err.txt");
  std::stringstream err2;
  err2 << in2.rdbuf();
  EXPECT_NE(err2.str().find("hopper.prm:4: Hopper/Silo diameter = 0.03"), std::string::npos)
    << err2.str();
  EXPECT_NE(err2.str().find("> D + 8 r_max = 0.036 m"), std::string::npos) << err2.str();
  EXPECT_FALSE(fs::exists(dir / "output")) << "nothing is written for a refused configuration";
}

// `demfem hopper` end to end on two orifices of a 45 mm silo: exit 0, one discharge.csv row per
// orifice, and the reported C and k, with the ρ_b and d of discharge.csv, put Beverloo's curve
// through both measured rates (two points determine the line exactly: the report, the CSV and
// the fit agree); a second call finds both runs cached; a third with two seeds runs only the
// new seed's and reports the replicates' mean and standard error.
TEST(Hopper, CommandFitsTwoOrificesAndCachesItsRuns)
{
  demfem_test::UniqueDir dir;
  std::ofstream(dir / "material.prm") << material_scene;
  std::ofstream(dir / "hopper.prm") << R"(subsection Hopper
  set Output directory  = out
  set Scene             = material.prm
  set Orifice diameters = 0.02, 0.025
  set Silo diameter     = 0.045
  set Particles         = 700
  set Fill height       = 0.1
  set End time          = 0.6
  set Probe interval    = 10
  set Start time        = 0.25
  set Start fraction    = 0.05
end
)";
  auto run = [&](std::string &err) {
    const std::string cmd = "cd '" + dir.path().string() + "' && '" +
                            demfem_executable().string() + "' hopper hopper.prm 2> err.txt";
    const int status = std::system(cmd.c_str());
    std::ifstream in(dir / "err.txt");
    std::stringstream s;
    s << in.rdbuf();
    err = s.str();
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  };
  std::string err;
  ASSERT_EQ(run(err), 0) << err;
  EXPECT_NE(err.find("2 orifices, 0 cached, 2 to run"), std::string::npos) << err;
  // C and k as the report states them
  std::ifstream report(dir / "out" / "report.md");
  std::stringstream md;
  md << report.rdbuf();
  const std::string text = md.str();
  const std::size_t c_at = text.find("**C = "), k_at = text.find(", k = ", c_at);
  ASSERT_NE(c_at, std::string::npos) << text;
  ASSERT_NE(k_at, std::string::npos) << text;
  const double c = std::stod(text.substr(c_at + 6)), k = std::stod(text.substr(k_at + 6));
  // the rows: D, W, ..., rho_b (column 6), d (column 7)
  std::ifstream csv(dir / "out" / "discharge.csv");
  std::string line;
  std::getline(csv, line);
  std::vector<std::vector<double>> rows;
  while (std::getline(csv, line))
    {
      std::vector<double> v;
      std::stringstream s(line);
      for (std::string x; std::getline(s, x, ',');)
        v.push_back(std::stod(x));
      rows.push_back(v);
    }
  ASSERT_EQ(rows.size(), 2u);
  const double rho_b = 0.5 * (rows[0][5] + rows[1][5]), d = 0.5 * (rows[0][6] + rows[1][6]);
  for (const auto &row : rows)
    {
      const double beverloo = c * rho_b * std::sqrt(9.81) * std::pow(row[0] - k * d, 2.5);
      EXPECT_NEAR(beverloo / row[1], 1.0, 0.01) << "D = " << row[0];
    }
  EXPECT_TRUE(fs::exists(dir / "out" / "beverloo.gp"));
  ASSERT_EQ(run(err), 0) << err;
  EXPECT_NE(err.find("2 orifices, 2 cached, 0 to run"), std::string::npos) << err;

  // a second seed per orifice: the first seed's runs are the cached ones, W is the mean of the
  // two replicates, ± their standard error |W1 − W2| / 2
  {
    std::ifstream in(dir / "hopper.prm");
    std::stringstream text;
    text << in.rdbuf();
    std::string t = text.str();
    t.replace(t.find("end\n"), 4, "  set Seeds = 2\nend\n");
    std::ofstream(dir / "hopper.prm") << t;
  }
  ASSERT_EQ(run(err), 0) << err;
  EXPECT_NE(err.find("2 orifices x 2 seeds, 2 cached, 2 to run"), std::string::npos) << err;
  std::ifstream csv2(dir / "out" / "discharge.csv");
  std::getline(csv2, line);
  std::vector<std::vector<double>> runs;
  while (std::getline(csv2, line))
    {
      std::vector<double> v;
      std::stringstream s(line);
      for (std::string x; std::getline(s, x, ',');)
        v.push_back(std::stod(x));
      runs.push_back(v);
    }
  ASSERT_EQ(runs.size(), 4u); // D1 seeds 4, 5; D2 seeds 4, 5
  EXPECT_EQ(runs[0][1], rows[0][1]); // the cached run of seed 4 measures as before
  EXPECT_EQ(runs[0][11], 4.0);
  EXPECT_EQ(runs[1][11], 5.0);
  EXPECT_NE(runs[1][1], runs[0][1]); // another random fill, another rate
  std::ifstream report2(dir / "out" / "report.md");
  std::stringstream md2;
  md2 << report2.rdbuf();
  const double w_mean = 0.5 * (runs[0][1] + runs[1][1]);
  char expected[64];
  std::snprintf(expected, sizeof expected, "| 20 | %.3g | %.5g | %.2g |",
                0.02 / (0.5 * (runs[0][6] + runs[1][6])), w_mean,
                0.5 * std::abs(runs[0][1] - runs[1][1]));
  EXPECT_NE(md2.str().find(expected), std::string::npos) << expected << "\n" << md2.str();
}
