// Servo walls in the scene language and the biaxial test (`demfem biaxial`):
// - a sphere under a servo top wall whose area is the cross-section of four other plane walls,
//   run from a scene file, settles where K δ = p A (the Area walls' numbers map to the right
//   planes), recorded by a probe of Kind = wall;
// - bad Servo entries and wall probes are refused naming the entry;
// - the biaxial template reads back equal once written, and builds the servo walls it states;
// - `demfem biaxial` on a tiny specimen: the side walls hold σ3 = p during the compression, the
//   specimen starts isotropic (σ1/σ3 ≈ 1 at the release), and the curve, report and plot exist.
#include "common/read_csv.h"
#include "common/run_demfem.h"
#include "common/unique_dir.h"

#include <app/biaxial.h>
#include <app/input_error.h>
#include <app/run.h>
#include <app/scene_builder.h>
#include <app/scene_file.h>

#include <gtest/gtest.h>

#include <cmath>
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
  std::string plane(const int n, const char *name, const char *origin, const char *normal,
                    const std::string &extra = "")
  {
    return "subsection Plane wall " + std::to_string(n) + "\n  set Name = " + name +
           "\n  set Origin = " + origin + "\n  set Normal = " + normal +
           "\n  subsection Coupling\n    set NORMK = -1e4\n    set NDAMP = 0.5\n  end\n" + extra +
           "end\n";
  }

  const char *material_scene = R"(set Title = biaxial test material
set Random seed = 3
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
subsection Plane wall 1
  subsection Coupling
    set NDAMP = 0.7
    set TDAMP = 0.3
    set FRIC  = 0
    set FRICR = 0
  end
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

// A sphere of r = 1 cm (ρ = 2500) on the floor z = 0 under a servo top wall at p = 50 Pa, its
// area the cross-section of the side walls x = ±0.1 and y = ±0.05 (Area walls = 3, 4, 5, 6:
// A = 0.2 × 0.1 = 0.02 m², p A = 1 N), K = |NORMK| = 1e4 N/m against both walls, no gravity:
// at rest δ = p A / K = 1e-4 m on each side, the top at z = 2r − 2δ = 0.0198 m, its load 1 N.
// Servo mass = the sphere's, damping critical for it on the two springs in series; 40 periods.
// The wall probe's last row: to 1e-6 of δ.
TEST(ServoScene, SphereUnderServoTopSettlesWhereTheContactCarriesPA)
{
  const double r = 0.01, m = 2500.0 * 4.0 / 3.0 * std::numbers::pi * r * r * r, K = 1e4;
  const double c = 2.0 * std::sqrt(m * K / 2.0),
               period = 2 * std::numbers::pi * std::sqrt(m / (K / 2));
  std::ostringstream servo;
  servo.precision(17);
  servo << "  subsection Servo\n    set Pressure = 50\n    set Mass = " << m
        << "\n    set Damping = " << c << "\n    set Area walls = 3, 4, 5, 6\n  end\n";
  std::ostringstream scene;
  scene.precision(17);
  scene << "set Gravity = 0, 0, 0\nsubsection Time\n  set End time = " << 40 * period
        << "\nend\nsubsection Contact\n  set NORMK = -1e4\n  set NDAMP = 0.5\nend\n"
        << "subsection Material 1\n  set Name = rock\n  set Density = 2500\nend\n"
        << plane(1, "floor", "0, 0, 0", "0, 0, 1")
        << plane(2, "top", "0, 0, 0.02", "0, 0, -1", servo.str())
        << plane(3, "x-", "-0.1, 0, 0", "1, 0, 0") << plane(4, "x+", "0.1, 0, 0", "-1, 0, 0")
        << plane(5, "y-", "0, -0.05, 0", "0, 1, 0") << plane(6, "y+", "0, 0.05, 0", "0, -1, 0")
        << "subsection Insertion 1\n  set Kind = list\n  set Material = rock\n"
        << "  set Particles = 0 0 0.01 0.01\nend\n"
        << "subsection Probe 1\n  set Name = top\n  set Kind = wall\n  set Wall = top\n"
        << "  set Every n steps = 10\nend\n";
  const demfem_test::UniqueDir dir;
  const auto file = dir / "scene.prm";
  std::ofstream(file) << scene.str();
  app::SourceMap source;
  const app::Scene s = app::read_scene_file(file, &source);
  app::RunOptions options;
  options.output_directory = dir / "out";
  options.progress = app::ProgressMode::never;
  std::ostringstream log;
  const app::RunResult result = app::run_scene(s, file, &source, options, log);
  ASSERT_EQ(result.status, app::RunResult::Status::finished) << result.message;
  const auto top = demfem_test::read_csv(dir / "out" / "top.csv");
  ASSERT_GT(top.at("z").size(), 10u);
  const double delta = 50.0 * 0.02 / K;
  std::printf("top wall at %.9g m (closed form %.9g), load %.9g N (p A = 1)\n", top.at("z").back(),
              2 * r - 2 * delta, top.at("force_z").back());
  EXPECT_NEAR(top.at("z").back(), 2 * r - 2 * delta, 1e-6 * delta);
  EXPECT_NEAR(top.at("force_z").back(), 1.0, 1e-6);
  EXPECT_EQ(top.at("x").back(), 0.0);
  EXPECT_EQ(top.at("vx").back(), 0.0);
  EXPECT_NEAR(top.at("vz").back(), 0.0, 1e-9);
}

// Each bad Servo entry or wall probe is refused with the entry, the value and the valid range.
TEST(ServoScene, BadEntriesAreRefused)
{
  const std::string base = "subsection Material 1\n  set Name = rock\nend\n"
                           "subsection Plane wall 1\n  set Name = floor\nend\n"
                           "subsection Cylinder wall 1\n  set Name = drum\nend\n"
                           "subsection Insertion 1\n  set Kind = list\n  set Material = rock\n"
                           "  set Particles = 0 0 0.02 0.01\nend\n";
  auto top = [](const std::string &servo, const std::string &extra = "") {
    return "subsection Plane wall 2\n  set Name = top\n  set Origin = 0, 0, 0.1\n"
           "  set Normal = 0, 0, -1\n" +
           extra + "  subsection Servo\n" + servo + "  end\nend\n";
  };
  struct Case
  {
    const char *name;
    std::string scene;
    std::vector<std::string> expected;
  };
  const std::vector<Case> cases = {
      {"a servo entry without a mass",
       base + top("    set Pressure = 100\n"),
       {"Plane wall 2/Servo/Mass = 0: a servo entry is set but no servo mass",
        "valid: Mass > 0 [kg]"}},
      {"no area",
       base + top("    set Pressure = 100\n    set Mass = 1\n"),
       {"Plane wall 2/Servo/Area = 0: a servo wall needs its area",
        "valid: Area > 0 [m^2], or four Area walls"}},
      {"three area walls",
       base + top("    set Mass = 1\n    set Area walls = 1, 2, 1\n"),
       {"Plane wall 2/Servo/Area walls", "3 wall numbers, the cross-section needs four"}},
      {"an area wall that does not exist",
       base + top("    set Mass = 1\n    set Area walls = 1, 2, 1, 7\n"),
       {"Plane wall 2/Servo/Area walls = 7: no Plane wall of this number", "1 <= wall <= 2"}},
      {"area and area walls",
       base + top("    set Mass = 1\n    set Area = 1\n    set Area walls = 1, 2, 1, 2\n"),
       {"Plane wall 2/Servo/Area = 1: given with Area walls"}},
      {"a negative pressure",
       base + top("    set Mass = 1\n    set Area = 1\n    set Pressure = -5\n"),
       {"Plane wall 2/Servo/Pressure = -5: out of range"}},
      {"a rotating servo wall",
       base + top("    set Mass = 1\n    set Area = 1\n", "  set Angular velocity = 0, 1, 0\n"),
       {"Plane wall 2/Angular velocity", "a servo wall moves along its normal only"}},
      {"a servo wall moving sideways",
       base + top("    set Mass = 1\n    set Area = 1\n", "  set Velocity = 1, 0, 0\n"),
       {"Plane wall 2/Velocity", "a servo wall moves along its normal only",
        "a velocity along Normal"}},
      {"a wall probe without a wall",
       base + "subsection Probe 1\n  set Name = w\n  set Kind = wall\nend\n",
       {"Probe 1/Wall", "a wall probe needs the plane wall it watches"}},
      {"a wall probe of a cylinder",
       base + "subsection Probe 1\n  set Name = w\n  set Kind = wall\n  set Wall = drum\nend\n",
       {"Probe 1/Wall = drum: no plane wall of this name", "floor"}},
  };
  const demfem_test::UniqueDir dir;
  for (const Case &c : cases)
    {
      const auto file = dir / "scene.prm";
      std::ofstream(file) << c.scene;
      try
        {
          app::SourceMap source;
          const app::Scene s = app::read_scene_file(file, &source);
          app::build_scene(s, file, &source);
          ADD_FAILURE() << "accepted: " << c.name;
        }
      catch (const app::InputError &e)
        {
          for (const std::string &piece : c.expected)
            EXPECT_NE(std::string(e.what()).find(piece), std::string::npos)
                << "case '" << c.name << "'\n  message: " << e.what() << "\n  expected: " << piece;
          EXPECT_NE(std::string(e.what()).find(file.string()), std::string::npos) << e.what();
        }
    }
}

// The template's scene, written and read back, is the same scene, and builds the servo walls it
// says: the sides at p on the current D × H (planes 3, 4 and 1, 2, 0-based 2, 3, 0, 1), the top
// on W × D (0-based 4, 5, 2, 3), released at the consolidation time to move down.
TEST(Biaxial, TemplateReadsBackAndBuildsItsServoWalls)
{
  const demfem_test::UniqueDir dir;
  std::ofstream(dir / "material.prm") << material_scene;
  const app::Scene material = app::read_scene_file(dir / "material.prm");
  app::BiaxialSpec spec;
  spec.width = 0.036;
  spec.depth = 0.02;
  spec.height = 0.06;
  spec.particles = 300;
  spec.consolidation_time = 0.2;
  const app::Scene s = app::biaxial_scene(material, spec);
  std::ostringstream text;
  app::write_scene_file(s, text);
  const app::Scene back = app::read_scene_text(text.str(), (dir / "biaxial.prm").string());
  EXPECT_EQ(app::compare(s, back), "");
  const app::BuiltScene built = app::build_scene(back, dir / "biaxial.prm");
  const auto &planes = built.system.walls.planes;
  ASSERT_EQ(planes.size(), 6u);
  EXPECT_EQ(built.system.particles.n_particles(), 300u);
  for (const int side : {4, 5})
    {
      EXPECT_EQ(planes[side].servo.pressure, spec.pressure);
      EXPECT_EQ(planes[side].servo.area_planes[0], 2);
      EXPECT_EQ(planes[side].servo.area_planes[3], 1);
      EXPECT_TRUE(std::isinf(planes[side].servo.release_time));
      EXPECT_NEAR(built.system.walls.servo_area(side), spec.depth * spec.height, 1e-15);
    }
  EXPECT_EQ(planes[1].servo.area_planes[0], 4);
  EXPECT_NEAR(built.system.walls.servo_area(1), spec.width * spec.depth, 1e-15);
  EXPECT_EQ(planes[1].servo.release_time, 0.2);
  EXPECT_LT(planes[1].servo.release_velocity.z(), 0.0);
  for (const int fixed : {0, 2, 3})
    EXPECT_FALSE(planes[fixed].servo.active());
  EXPECT_EQ(built.system.gravity.norm(), 0.0);
}

// `demfem biaxial` on 300 spheres to about 4 % axial strain: the side walls hold σ3 within 10 % of
// p throughout the compression (the servo works in a real specimen), the consolidated specimen
// is isotropic (σ1 and σ3 within 5 % of p just before the release), it is loaded (σ1/σ3 rises
// above 1.2), and the curve, report and plot script are written.
TEST(Biaxial, CommandHoldsTheConfiningStressOfATinySpecimen)
{
  demfem_test::UniqueDir dir;
  std::ofstream(dir / "material.prm") << material_scene;
  std::ofstream(dir / "biaxial.prm") << R"(subsection Biaxial
  set Output directory   = out
  set Scene              = material.prm
  set Pressure           = 1000
  set Width              = 0.036
  set Depth              = 0.02
  set Height             = 0.06
  set Particles          = 300
  set Consolidation time = 0.25
  set Axial strain rate  = 0.1
  set Axial strain       = 0.04
  set Probe interval     = 50
  set Smoothing          = 3
end
)";
  const std::string cmd = "cd '" + dir.path().string() + "' && '" + demfem_executable().string() +
                          "' biaxial biaxial.prm 2> err.txt";
  const int status = std::system(cmd.c_str());
  std::ifstream in(dir / "err.txt");
  std::stringstream err;
  err << in.rdbuf();
  ASSERT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << err.str();
  std::printf("%s", err.str().c_str());
  const auto curve = demfem_test::read_csv(dir / "out" / "biaxial.csv");
  const auto &s1 = curve.at("sigma1_Pa"), &s3 = curve.at("sigma3_Pa"),
             &ea = curve.at("axial_strain");
  ASSERT_GT(s3.size(), 20u);
  double worst = 0.0, peak = 0.0;
  for (std::size_t i = 0; i < s3.size(); ++i)
    {
      worst = std::max(worst, std::abs(s3[i] / 1000.0 - 1.0));
      peak = std::max(peak, s1[i] / s3[i]);
    }
  std::printf("sigma3 within %.2f %% of p; sigma1/sigma3 at release %.4f, largest %.4f; strain "
              "reached %.4f\n",
              100 * worst, s1.front() / s3.front(), peak, ea.back());
  EXPECT_LT(worst, 0.10);
  EXPECT_NEAR(s1.front() / 1000.0, 1.0, 0.05);
  EXPECT_NEAR(s3.front() / 1000.0, 1.0, 0.05);
  EXPECT_GT(peak, 1.2);
  // the top moves 4 % of the estimated consolidated height, H (phi0/0.6)^(1/3): of the actual one,
  // between 2.5 and 5 %
  EXPECT_GT(ea.back(), 0.025);
  EXPECT_LT(ea.back(), 0.05);
  EXPECT_NE(err.str().find("elastic slope dq/de = "), std::string::npos);
  EXPECT_TRUE(fs::exists(dir / "out" / "report.md"));
  EXPECT_TRUE(fs::exists(dir / "out" / "biaxial.gp"));
}
