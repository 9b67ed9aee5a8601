// The direct shear test (`demfem shear`) and the wall held until its release it rests on:
// - a held wall in the scene language: its bad entries are refused naming the entry;
// - the shear template reads back equal once written, and builds what it states: the lower half
//   held until the consolidation time and then moving along +x at the shear speed, the upper half
//   fixed, the plate a servo wall at σ_n on L D, no gravity;
// - `demfem shear` on a tiny specimen, twice: with the material's friction (FRIC 0.4, FRICR 0.02)
//   and frictionless (FRIC = FRICR = 0). Closed checks: the lower half has moved the shear
//   displacement when the run ends (the held-then-ramped motion, to one step); the plate holds σ_n
//   (mean within 3 %); the two halves' shear loads balance (quasi-static: the mean difference over
//   the second half of the test under 5 % of τ); no sphere leaves the box (the command's count of
//   the spheres outside the walls at the end is 0 in every run); and friction between
//   the spheres raises the residual τ/σ by more than 0.1 above the frictionless one (whose
//   resistance is the spheres' interlocking alone, > 0); the report's stiffness number κ is the
//   card's closed form NORMK κ_b/(4 σ_n), below 1e3 and warned about;
// - the count of spheres outside the box against hand-placed centres, inside and out of each
//   half, over each flange and past each wall;
// - the stiffness number κ of the template's card against its closed forms (1e-12 relative): the
//   linear law's K_n/(σ_n d) with K_n of eq. (5), NORMK κ_b d/4 or |NORMK|, and Hertz's
//   (E*/σ_n)^(2/3);
// - bad configurations are refused with the file, line, entry and valid range, exit status 1.
#include "common/read_csv.h"
#include "common/run_demfem.h"
#include "common/unique_dir.h"

#include <app/input_error.h>
#include <app/output.h>
#include <app/scene_builder.h>
#include <app/scene_file.h>
#include <app/shear.h>

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace fs = std::filesystem;

namespace
{
  std::string material_scene(const double fric, const double fricr)
  {
    std::ostringstream s;
    s << R"(set Title = shear test material
set Random seed = 4
subsection Time
  set Critical fraction = 0.4
end
subsection Contact
  set NDAMP  = 0.7
  set TDAMP  = 0.3
  set FRIC   = )"
      << fric << "\n  set FRICR  = " << fricr << R"(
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
    return s.str();
  }

  const char *tiny_config = R"(subsection Shear
  set Output directory   = out
  set Scene              = material.prm
  set Normal stresses    = 1000, 2000
  set Length             = 0.03
  set Depth              = 0.03
  set Shear plane        = 0.009
  set Fill height        = 0.04
  set Particles          = 250
  set Consolidation time = 0.15
  set Shear speed        = 0.005
  set Shear displacement = 0.003
  set Ramp time          = 0.01
  set Probe interval     = 25
  set Smoothing          = 3
end
)";

  /// The cells of the report's table (its lines starting with "| " and a letter or digit),
  /// trimmed; the header first.
  std::vector<std::vector<std::string>> report_table(const std::string &report)
  {
    std::vector<std::vector<std::string>> rows;
    std::istringstream in(report);
    for (std::string line; std::getline(in, line);)
      {
        if (line.rfind("| ", 0) != 0 || line.rfind("|---", 0) == 0)
          continue;
        std::vector<std::string> cells;
        std::istringstream cs(line.substr(1));
        for (std::string c; std::getline(cs, c, '|');)
          {
            const auto a = c.find_first_not_of(' '), b = c.find_last_not_of(' ');
            cells.push_back(a == std::string::npos ? "" : c.substr(a, b - a + 1));
          }
        rows.push_back(cells);
      }
    return rows;
  }

  /// The index of the column `name` of the table's header (its size when there is none).
  std::size_t column_of(const std::vector<std::string> &header, const std::string &name)
  {
    std::size_t k = 0;
    while (k < header.size() && header[k] != name)
      ++k;
    return k;
  }

  /// `demfem <args>` run in `dir` (the configuration's output directory is relative to it);
  /// returns the exit status, its standard error in `err`.
  int demfem_in(const fs::path &dir, const std::string &args, std::string &err)
  {
    const int status =
        std::system(("cd '" + dir.string() + "' && '" + demfem_test::demfem_executable().string() +
                     "' " + args + " 2> err.txt")
                        .c_str());
    err = demfem_test::slurp(dir / "err.txt");
    return demfem_test::exit_status(status);
  }
} // namespace

// Each bad entry of a wall held until its release is refused with the entry and the valid range.
TEST(HeldWallScene, BadEntriesAreRefused)
{
  const std::string base = "subsection Material 1\n  set Name = rock\nend\n"
                           "subsection Insertion 1\n  set Kind = list\n  set Material = rock\n"
                           "  set Particles = 0 0 0.02 0.01\nend\n";
  auto wall = [](const std::string &servo, const std::string &extra = "") {
    return "subsection Plane wall 1\n  set Name = lower\n" + extra + "  subsection Servo\n" +
           servo + "  end\nend\n";
  };
  struct Case
  {
    const char *name;
    std::string scene;
    std::vector<std::string> expected;
  };
  const std::vector<Case> cases = {
      {"a release velocity without a release time",
       base + wall("    set Release velocity = 0.01, 0, 0\n"),
       {"Plane wall 1/Servo/Release time = 0: a wall held until its release needs the release time",
        "valid: Release time > 0 [s]"}},
      {"a held wall with a velocity of its own",
       base + wall("    set Release time = 0.1\n", "  set Velocity = 0, 0, 1\n"),
       {"Plane wall 1/Velocity", "a wall held until its release rests until then"}},
      {"a pressure without a mass",
       base + wall("    set Release time = 0.1\n    set Pressure = 100\n"),
       {"Plane wall 1/Servo/Mass = 0: a servo entry is set but no servo mass"}},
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

// The template, written and read back, is the same scene and builds the walls it states.
TEST(Shear, TemplateReadsBackAndBuildsItsHalvesAndPlate)
{
  const demfem_test::UniqueDir dir;
  std::ofstream(dir / "material.prm") << material_scene(0.4, 0.02);
  const app::Scene material = app::read_scene_file(dir / "material.prm");
  app::ShearSpec spec;
  spec.length = 0.03;
  spec.depth = 0.03;
  spec.shear_plane = 0.009;
  spec.fill_height = 0.04;
  spec.particles = 250;
  spec.consolidation_time = 0.15;
  spec.shear_speed = 0.005;
  spec.shear_displacement = 0.003;
  const app::Scene s = app::shear_scene(material, spec, 1500.0);
  std::ostringstream text;
  app::write_scene_file(s, text);
  const app::Scene back = app::read_scene_text(text.str(), (dir / "shear.prm").string());
  EXPECT_EQ(app::compare(s, back), "");
  const app::BuiltScene built = app::build_scene(back, dir / "shear.prm");
  const auto &planes = built.system.walls.planes;
  ASSERT_EQ(planes.size(), 12u);
  EXPECT_EQ(built.system.particles.n_particles(), 250u);
  for (int w = 0; w < 6; ++w) // the lower half: held, then moving along +x
    {
      EXPECT_TRUE(planes[w].servo.held_until_release()) << planes[w].name;
      EXPECT_EQ(planes[w].servo.release_time, 0.15);
      EXPECT_EQ(planes[w].servo.release_velocity, dem::Vec3(0.005, 0, 0));
      EXPECT_EQ(planes[w].bounded, w > 0) << planes[w].name;
    }
  for (int w = 6; w < 11; ++w) // the upper half: fixed rectangles
    {
      EXPECT_FALSE(planes[w].servo.scheduled()) << planes[w].name;
      EXPECT_TRUE(planes[w].bounded);
      EXPECT_EQ(planes[w].velocity, dem::Vec3::Zero());
    }
  EXPECT_TRUE(planes[11].servo.active());
  EXPECT_EQ(planes[11].servo.pressure, 1500.0);
  EXPECT_NEAR(planes[11].servo.area, 0.03 * 0.03, 1e-18);
  EXPECT_EQ(planes[11].normal, dem::Vec3(0, 0, -1));
  EXPECT_EQ(built.system.gravity.norm(), 0.0);
  // the lower flange closes the gap the lower half leaves behind (x < 0 at the shear plane),
  // the upper flange the one it opens ahead (x > L)
  EXPECT_NEAR(planes[5].origin.x() + planes[5].half_extent[0], 0.0, 1e-15);
  EXPECT_NEAR(planes[10].origin.x() - planes[10].half_extent[0], 0.03, 1e-15);
  EXPECT_GE(2 * planes[5].half_extent[0], spec.shear_displacement);
}

// The spheres outside the box at a displacement d = 3 mm of the lower half and the plate at
// 20 mm: hand-placed centres in a 30 x 30 mm box split at h = 9 mm, the box's faces included.
TEST(Shear, SpheresOutsideTheBoxAreCounted)
{
  app::ShearSpec spec;
  spec.length = spec.depth = 0.03;
  spec.shear_plane = 0.009;
  const double d = 0.003, plate = 0.02;
  struct Centre
  {
    const char *where;
    dem::Vec3 x;
    bool inside;
  };
  const std::vector<Centre> centres = {
      {"in the upper half", {0.015, 0.015, 0.015}, true},
      {"in the lower half", {0.015, 0.015, 0.004}, true},
      {"on the lower half's moved left wall", {d, 0.015, 0.004}, true},
      {"on the shear plane", {0.015, 0.015, 0.009}, true},
      {"over the lower flange (in the upper half)", {0.001, 0.015, 0.012}, true},
      {"under the upper flange (in the lower half)", {0.032, 0.015, 0.004}, true},
      {"under the lower flange, behind the lower half", {0.001, 0.015, 0.004}, false},
      {"past the upper right wall, over the upper flange", {0.032, 0.015, 0.012}, false},
      {"past the lower half's moved right wall", {0.034, 0.015, 0.004}, false},
      {"above the plate", {0.015, 0.015, 0.021}, false},
      {"in front of the front walls", {0.015, -0.001, 0.004}, false},
      {"behind the back walls", {0.015, 0.031, 0.015}, false},
      {"below the bottom", {0.015, 0.015, -0.0005}, false},
  };
  std::size_t expected = 0;
  for (const Centre &c : centres)
    {
      app::ParticleSnapshot one;
      one.position = {c.x};
      one.radius = {0.001};
      EXPECT_EQ(app::spheres_outside_box(one, spec, d, plate), c.inside ? 0u : 1u) << c.where;
      expected += !c.inside;
    }
  app::ParticleSnapshot all;
  for (const Centre &c : centres)
    {
      all.position.push_back(c.x);
      all.radius.push_back(0.001);
    }
  EXPECT_EQ(app::spheres_outside_box(all, spec, d, plate), expected);
  // before the lower half moves, the sphere under the upper flange is outside, the one under
  // the lower flange (x > 0) inside
  EXPECT_EQ(app::spheres_outside_box(all, spec, 0.0, plate), expected);
}

// The contacts' stiffness number of the template's card (E = 2e8 Pa, ν = 0.25, NORMK = 0.01)
// against its closed forms, 1e-12 relative: the linear law's κ = K_n/(σ_n d) with K_n of eq. (5)
// for two spheres of radius d/2, NORMK κ_b d/4 (κ_b = E/(3(1 − 2ν))), independent of d; with
// NORMK < 0, K_n = |NORMK|; for Hertz κ = (E*/σ_n)^(2/3) with E* = E/(2(1 − ν²)).
TEST(Shear, StiffnessNumberIsTheCardsClosedForm)
{
  const demfem_test::UniqueDir dir;
  std::ofstream(dir / "material.prm") << material_scene(0.4, 0.02);
  const app::Scene material = app::read_scene_file(dir / "material.prm");
  app::ShearSpec spec;
  spec.length = spec.depth = 0.03;
  spec.shear_plane = 0.009;
  spec.fill_height = 0.04;
  app::Scene s = app::shear_scene(material, spec, 1000.0);
  ASSERT_EQ(s.materials.size(), 1u);
  ASSERT_EQ(s.materials[0].young_modulus, 2e8);
  ASSERT_EQ(s.materials[0].poisson_ratio, 0.25);
  ASSERT_EQ(s.contact.control.particle.normk, 0.01);
  const double E = 2e8, nu = 0.25, bulk = E / (3.0 * (1.0 - 2.0 * nu));
  auto relative = [](const double a, const double b) { return std::abs(a / b - 1.0); };
  for (const double sigma : {1000.0, 2000.0, 4000.0})
    for (const double d : {0.004, 0.0037})
      {
        const double linear = 0.01 * bulk * d / 4.0 / (sigma * d);
        EXPECT_LT(relative(app::contact_stiffness_number(s, d, sigma), linear), 1e-12)
            << sigma << " Pa, d = " << d << ": " << app::contact_stiffness_number(s, d, sigma)
            << " against " << linear;
        app::Scene fixed = s;
        fixed.contact.control.particle.normk = -500.0; // K_n = 500 N/m
        EXPECT_LT(relative(app::contact_stiffness_number(fixed, d, sigma), 500.0 / (sigma * d)),
                  1e-12);
        app::Scene hertz = s;
        hertz.contact.normal = app::NormalLaw::hertz;
        const double e_star = E / (2.0 * (1.0 - nu * nu));
        EXPECT_LT(relative(app::contact_stiffness_number(hertz, d, sigma),
                           std::pow(e_star / sigma, 2.0 / 3.0)),
                  1e-12);
      }
  // the template's card at 1 kPa: 333, soft
  EXPECT_NEAR(app::contact_stiffness_number(s, 0.004, 1000.0), 1e3 / 3.0, 1e-9);
  app::Scene unnamed = s;
  unnamed.insertions.front().material = "sand";
  EXPECT_THROW(app::contact_stiffness_number(unnamed, 0.004, 1000.0), std::runtime_error);
}

// `demfem shear` on 250 spheres, with and without friction (see the file comment).
TEST(Shear, CommandOnATinySpecimenHoldsSigmaBalancesTheHalvesAndFeelsFriction)
{
  double residual[2] = {0.0, 0.0};
  int k = 0;
  for (const double fric : {0.4, 0.0})
    {
      const demfem_test::UniqueDir dir;
      std::ofstream(dir / "material.prm") << material_scene(fric, fric > 0 ? 0.02 : 0.0);
      std::ofstream(dir / "shear.prm") << tiny_config;
      std::string err;
      const int status = demfem_in(dir.path(), "shear shear.prm", err);
      ASSERT_EQ(status, 0) << err;
      std::printf("FRIC = %g:\n%s", fric, err.c_str());
      EXPECT_TRUE(fs::exists(dir / "out" / "report.md"));
      EXPECT_TRUE(fs::exists(dir / "out" / "shear.gp"));
      const auto c = demfem_test::read_csv(dir / "out" / "shear.csv");
      const auto &sigma_target = c.at("normal_stress_Pa"), &x = c.at("displacement_m"),
                 &tau = c.at("shear_stress_Pa"), &tau_lower = c.at("lower_shear_stress_Pa"),
                 &sigma = c.at("measured_normal_stress_Pa");
      ASSERT_GT(x.size(), 40u);
      for (const double p : {1000.0, 2000.0})
        {
          double sum_sigma = 0, sum_ratio = 0, sum_tau = 0, sum_diff = 0, x_end = 0;
          std::size_t n = 0, n_res = 0;
          for (std::size_t i = 0; i < x.size(); ++i)
            if (sigma_target[i] == p)
              {
                sum_sigma += sigma[i];
                ++n;
                x_end = x[i];
                if (x[i] >= 0.0015) // the second half of the test
                  {
                    sum_ratio += tau[i] / sigma[i];
                    sum_tau += tau[i];
                    sum_diff += tau[i] - tau_lower[i];
                    ++n_res;
                  }
              }
          ASSERT_GT(n_res, 10u);
          std::printf("  sigma_n %g: mean sigma %.1f Pa, end displacement %.6g m, mean tau/sigma "
                      "%.3f, halves differ by %.2f %%\n",
                      p, sum_sigma / n, x_end, sum_ratio / n_res, 100 * sum_diff / sum_tau);
          EXPECT_NEAR(sum_sigma / double(n), p, 0.03 * p);
          EXPECT_NEAR(x_end, 0.003, 2e-5); // one probe interval of 25 steps at 5 mm/s
          EXPECT_LT(std::abs(sum_diff / sum_tau), 0.05);
          residual[k] += 0.5 * sum_ratio / double(n_res);
        }
      const std::string report = demfem_test::slurp(dir / "out" / "report.md");
      EXPECT_NE(report.find("Mohr-Coulomb"), std::string::npos);
      // the report's κ per normal stress: NORMK κ_b/(4 σ_n) (κ_b = 2e8/1.5 Pa) to its 3 digits,
      // below 1e3 and so warned about
      const std::vector<std::vector<std::string>> table = report_table(report);
      ASSERT_EQ(table.size(), 3u) << report; // the header and two normal stresses
      const std::size_t kappa = column_of(table.front(), "kappa");
      const std::size_t left = column_of(table.front(), "left the box");
      ASSERT_LT(kappa, table.front().size()) << report;
      ASSERT_LT(left, table.front().size()) << report;
      for (std::size_t row = 1; row < table.size(); ++row)
        {
          const double p = std::stod(table[row].at(0));
          EXPECT_EQ(table[row].at(left), "0") << "spheres left the box:\n" << report;
          EXPECT_NEAR(std::stod(table[row].at(kappa)), 0.01 * 2e8 / 1.5 / (4.0 * p), 0.5) << report;
          EXPECT_NE(report.find("sigma_n " + table[row].at(0) +
                                " Pa, seed 4: soft contacts: the stiffness number kappa = " +
                                table[row].at(kappa) + " is below 1e3"),
                    std::string::npos)
              << report;
        }
      ++k;
    }
  std::printf("residual tau/sigma: frictional %.3f, frictionless %.3f\n", residual[0], residual[1]);
  EXPECT_GT(residual[1], 0.0);
  EXPECT_GT(residual[0], residual[1] + 0.1);
}

// A bad configuration is refused before any run: the file, line, entry and valid range, exit 1.
TEST(Shear, BadConfigurationsAreRefused)
{
  struct Case
  {
    const char *name;
    std::string from, to;
    std::vector<std::string> expected;
  };
  const std::vector<Case> cases = {
      {"one normal stress",
       "set Normal stresses    = 1000, 2000",
       "set Normal stresses    = 1000",
       {"Shear/Normal stresses", "a friction angle needs two"}},
      {"a normal stress twice",
       "set Normal stresses    = 1000, 2000",
       "set Normal stresses    = 1000, 1000",
       {"Shear/Normal stresses = 1000: given twice"}},
      {"a negative normal stress",
       "set Normal stresses    = 1000, 2000",
       "set Normal stresses    = 1000, -5",
       {"Shear/Normal stresses = -5", "0 < normal stress"}},
      {"a displacement beyond a quarter of the box",
       "set Shear displacement = 0.003",
       "set Shear displacement = 0.01",
       {"Shear/Shear displacement = 0.01: more than a quarter of the Length", "<= Length / 4"}},
      {"the shear plane above the fill",
       "set Shear plane        = 0.009",
       "set Shear plane        = 0.05",
       {"Shear/Shear plane = 0.05: not below the Fill height"}},
      {"the shear plane too low for the spheres",
       "set Shear plane        = 0.009",
       "set Shear plane        = 0.005",
       {"Shear/Shear plane = 0.005", "less than two particle diameters"}},
      {"an even smoothing",
       "set Smoothing          = 3",
       "set Smoothing          = 4",
       {"Shear/Smoothing = 4: even"}},
      {"an unknown entry",
       "set Smoothing          = 3",
       "set Smoothng           = 3",
       {"Smoothng"}},
      {"no scene", "set Scene              = material.prm", "", {"Shear/Scene", "not set"}},
  };
  const demfem_test::UniqueDir dir;
  std::ofstream(dir / "material.prm") << material_scene(0.4, 0.02);
  for (const Case &c : cases)
    {
      std::string text = tiny_config;
      const auto at = text.find(c.from);
      ASSERT_NE(at, std::string::npos) << c.name;
      text.replace(at, c.from.size(), c.to);
      const fs::path file = dir / "bad.prm";
      std::ofstream(file) << text;
      std::string err;
      const int status = demfem_in(dir.path(), "shear '" + file.string() + "'", err);
      EXPECT_EQ(status, 1) << c.name << ": " << err;
      EXPECT_NE(err.find(file.string()), std::string::npos) << c.name << ": " << err;
      for (const std::string &piece : c.expected)
        EXPECT_NE(err.find(piece), std::string::npos)
            << "case '" << c.name << "'\n  message: " << err << "\n  expected: " << piece;
      EXPECT_FALSE(fs::exists(dir / "out" / "runs")) << c.name << ": a run was started";
    }
}
