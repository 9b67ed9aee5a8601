// The field probes (mass flow, region) and outlets of `demfem run`, against closed forms:
// particles in free flight, so that every quantity is known exactly at every row.

#include <app/run.h>
#include <app/scene_file.h>

#include <gtest/gtest.h>

#include "common/read_csv.h"
#include "common/unique_dir.h"

#include <cmath>
#include <fstream>
#include <map>
#include <numbers>
#include <sstream>
#include <string>
#include <vector>

namespace
{
  using demfem_test::read_csv;

  void run(const demfem_test::UniqueDir &dir, const std::string &text)
  {
    const auto file = dir / "scene.prm";
    std::ofstream(file) << text;
    app::SourceMap source;
    const app::Scene scene = app::read_scene_file(file, &source);
    app::RunOptions options;
    options.output_directory = dir / "out";
    options.progress = app::ProgressMode::never;
    std::ostringstream log;
    const app::RunResult r = app::run_scene(scene, file, &source, options, log);
    ASSERT_EQ(r.status, app::RunResult::Status::finished) << r.message;
  }

  const std::string material = "subsection Material 1\n  set Name = rock\n  set Density = 2500\nend\n";
  const double radius = 0.01;
  const double mass = 4.0 / 3.0 * std::numbers::pi * std::pow(radius, 3) * 2500.0;
} // namespace

TEST(MassFlowProbe, IsTheSlabEstimateOfTheFlux)
{
  // Two spheres far apart fly along +x at 1 and 3 m/s (no gravity, no contact); the plane x = 0
  // with a slab of h = 0.05 m: while a sphere's centre is within h/2 of the plane it adds
  // m v / h to the flux, so each row is 0, m/h, 3m/h or 4m/h exactly (x = x0 + v t is known).
  const demfem_test::UniqueDir dir;
  run(dir, material +
               "set Gravity = 0, 0, 0\n"
               "subsection Time\n  set End time = 0.05\nend\n"
               "subsection Insertion 1\n  set Kind = list\n  set Material = rock\n"
               "  set Particles = -0.04 0 0 0.01 1 0 0; -0.1 1 0 0.01 3 0 0\nend\n"
               "subsection Probe 1\n  set Name = flow\n  set Kind = mass_flow\n"
               "  set Point = 0, 0, 0\n  set Normal = 2, 0, 0\n  set Thickness = 0.05\n"
               "  set Every n steps = 7\nend\n");
  const auto c = read_csv(dir / "out" / "flow.csv");
  ASSERT_GT(c.at("time").size(), 20u);
  std::size_t inside = 0;
  for (std::size_t k = 0; k < c.at("time").size(); ++k)
    {
      const double t = c.at("time")[k];
      double expected = 0.0;
      unsigned n = 0;
      for (const auto &[x0, v] : {std::pair{-0.04, 1.0}, std::pair{-0.1, 3.0}})
        if (std::abs(x0 + v * t) < 0.025 - 1e-9)
          {
            expected += mass * v / 0.05;
            ++n;
          }
        else if (std::abs(std::abs(x0 + v * t) - 0.025) < 1e-9)
          goto skip; // on the slab's face: either answer is right
      inside += n;
      EXPECT_NEAR(c.at("mass_flow_kg_per_s")[k], expected, 1e-12) << "t = " << t;
      EXPECT_EQ(c.at("n_in_slab")[k], n) << "t = " << t;
    skip:;
    }
  EXPECT_GT(inside, 5u) << "the test saw spheres in the slab";
}

TEST(RegionProbe, CountsMassAndMomentumInItsBox)
{
  // A lattice of 3 x 1 x 1 spheres at rest 0.05 m apart; the box holds the first two.
  const demfem_test::UniqueDir dir;
  run(dir, material +
               "set Gravity = 0, 0, 0\n"
               "subsection Time\n  set End time = 0.01\nend\n"
               "subsection Insertion 1\n  set Kind = list\n  set Material = rock\n"
               "  set Particles = 0 0 0 0.01 0 0 1; 0.05 0 0 0.01 0 0 2; 0.1 0 0 0.01 0 0 3\nend\n"
               "subsection Probe 1\n  set Name = box\n  set Kind = region\n"
               "  set Point = -0.02, -0.02, -0.5\n  set End point = 0.07, 0.02, 0.5\n"
               "  set Every n steps = 50\nend\n");
  const auto c = read_csv(dir / "out" / "box.csv");
  ASSERT_GT(c.at("time").size(), 2u);
  for (std::size_t k = 0; k < c.at("time").size(); ++k)
    {
      EXPECT_EQ(c.at("n_particles")[k], 2.0);
      EXPECT_NEAR(c.at("mass_kg")[k], 2 * mass, 1e-15);
      EXPECT_NEAR(c.at("momentum_z")[k], 3 * mass, 1e-14);
      EXPECT_EQ(c.at("momentum_x")[k], 0.0);
    }
}

TEST(Outlet, RemovesWhatCrossesAndBooksItsEnergy)
{
  // Three spheres fall freely from rest at heights 0.05, 0.1 and 0.2 m through an outlet at
  // z = 0 (checked every step). A sphere from height z0 crosses at t = sqrt(2 z0 / g); the
  // balance (kinetic + potential + removed − inserted) stays at zero to round-off.
  const demfem_test::UniqueDir dir;
  run(dir, material +
               "subsection Time\n  set End time = 0.17\nend\n"
               "subsection Output\n  set Diagnostics interval = 0.005\nend\n"
               "subsection Insertion 1\n  set Kind = list\n  set Material = rock\n"
               "  set Particles = 0 0 0.05 0.01; 0.1 0 0.1 0.01; 0.2 0 0.2 0.01\nend\n"
               "subsection Outlet 1\n  set Name = floor\n  set Point = 0, 0, 0\n"
               "  set Normal = 0, 0, 1\n  set Every n steps = 1\nend\n");
  const auto d = read_csv(dir / "out" / "diagnostics.csv");
  const double g = 9.81;
  double scale = 3 * mass * g * 0.2; // the potential energy put in
  for (std::size_t k = 0; k < d.at("time").size(); ++k)
    {
      const double t = d.at("time")[k];
      unsigned left = 0;
      for (const double z0 : {0.05, 0.1, 0.2})
        left += t < std::sqrt(2 * z0 / g) - 1e-3 ? 1 : 0;
      if (std::abs(t - std::sqrt(2 * 0.05 / g)) > 1e-3 && std::abs(t - std::sqrt(2 * 0.1 / g)) > 1e-3)
        {
          EXPECT_EQ(d.at("n_particles")[k], left) << "t = " << t;
        }
      EXPECT_NEAR(d.at("energy_balance")[k], d.at("energy_balance").front(), 1e-9 * scale)
          << "t = " << t;
    }
  EXPECT_EQ(d.at("n_particles").back(), 1.0) << "the sphere from 0.2 m crosses at 0.202 s";
  EXPECT_GT(d.at("removed_energy").back(), 0.0);
}
