// `mpirun -np P demfem run` of a scene without a deformable structure decomposes the DEM over the P
// ranks (issue 16), run as a user runs it: the same scene on one process and on 2 and 3 ranks
// writes the same particle probe (every digit: positions, velocities, forces of the tracked
// spheres are the same bits), the same snapshot particles (a .pvtu whose pieces hold every
// particle once, at the one-process positions bit for bit), and diagnostics equal to round-off (the
// sums over the ranks are taken in rank order: 1e-11 of each column's scale). A checkpoint written
// by 2 ranks restarts on 3 and on one process, and one written by one process restarts on 3, each
// continuing bit for bit. What is not decomposed yet is refused naming the scene entry; a blow-up
// found on one rank ends every rank with exit 3 and that rank's report, printed once.

#include <app/output.h>

#include <gtest/gtest.h>

#include "common/run_demfem.h"
#include "common/unique_dir.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

namespace fs = std::filesystem;
using demfem_test::demfem_executable;
using demfem_test::exit_status;
using demfem_test::slurp;

namespace
{
  /// The physics of the drum.
  enum class Case
  {
    linear,     ///< the LS-DYNA linear law, friction, constant-torque rolling resistance
    hertz_epsd, ///< Hertz–Mindlin, friction, EPSD rolling springs
    linear_stl  ///< linear, the front end wall an STL mesh (mesh.stl beside the scene)
  };

  /// The front end wall as an ASCII STL: the square |x|, |z| <= 0.05 at y = 0.015 in 8 triangles.
  std::string front_stl()
  {
    std::ostringstream o;
    o << "solid front\n";
    const double y = 0.015, h = 0.05;
    auto facet = [&](const double x0, const double z0, const double x1, const double z1,
                     const double x2, const double z2) {
      o << " facet normal 0 -1 0\n  outer loop\n";
      for (const auto &[x, z] : {std::pair{x0, z0}, std::pair{x1, z1}, std::pair{x2, z2}})
        o << "   vertex " << x << " " << y << " " << z << "\n";
      o << "  endloop\n endfacet\n";
    };
    for (const double a : {-h, 0.0})
      for (const double b : {-h, 0.0})
        {
          facet(a, b, a + h, b, a + h, b + h);
          facet(a, b, a + h, b + h, a, b + h);
        }
    o << "endsolid front\n";
    return o.str();
  }

  /// A spinning drum of 400 polydisperse spheres between flat end walls: friction and rolling
  /// resistance (or Hertz–Mindlin with EPSD rolling springs), walls with their own friction, a
  /// probe of four spheres. 0.16 s is about 10 000 steps, with hundreds of rebuilds.
  std::string drum_scene(const Case physics)
  {
    const bool hertz = physics == Case::hertz_epsd;
    const std::string contact =
      hertz ? "  set Normal law    = hertz\n  set Rolling model = epsd\n" : "";
    // a Hertz–Mindlin wall needs a material for E* and ν
    const std::string wall_material = hertz ? "  set Material = gravel\n" : "";
    return R"(set Random seed = 5
subsection Time
  set End time = 0.16
  set Critical fraction = 0.2
end
subsection Output
  set Directory            = out
  set VTU interval         = 0.04
  set Diagnostics interval = 0.01
end
subsection Contact
)" + contact + R"(  set NDAMP  = 0.7
  set TDAMP  = 0.4
  set FRIC   = 0.41
  set FRICR  = 0.3
  set NORMK  = 0.01
end
subsection Material 1
  set Name          = gravel
  set Young modulus = 2e7
  set Poisson ratio = 0.25
  set Density       = 2600
end
subsection Cylinder wall 1
  set Name             = drum
  set Axis             = 0, 1, 0
  set Radius           = 0.04
  set Side             = inside
  set Angular velocity = 0, 3, 0
)" + wall_material + R"(  subsection Coupling
    set NDAMP = 0.7
    set FRIC  = 0.8
    set FRICR = 0.3
  end
end
subsection Plane wall 1
  set Name   = back
  set Origin = 0, -0.015, 0
  set Normal = 0, 1, 0
)" + wall_material + R"(  subsection Coupling
    set NDAMP = 0.7
    set FRIC  = 0.3
  end
end
)" + (physics == Case::linear_stl ? std::string(R"(subsection Mesh wall 1
  set Name     = front
  set STL file = mesh.stl
  subsection Coupling
    set NDAMP = 0.7
    set FRIC  = 0.3
  end
end
)")
                                     : R"(subsection Plane wall 2
  set Name   = front
  set Origin = 0, 0.015, 0
  set Normal = 0, -1, 0
)" + wall_material + R"(  subsection Coupling
    set NDAMP = 0.7
    set FRIC  = 0.3
  end
end
)") + R"(subsection Insertion 1
  set Kind            = fill_cylinder
  set Material        = gravel
  set Cylinder base   = 0, -0.0125, 0
  set Cylinder axis   = 0, 1, 0
  set Cylinder radius = 0.037
  set Cylinder height = 0.025
  set Target          = count
  set Count           = 400
  subsection Size distribution
    set Kind        = normal
    set Mean radius = 0.002
    set Std dev     = 0.0002
    set Min radius  = 0.0018
    set Max radius  = 0.0022
  end
end
subsection Probe 1
  set Name          = tracked
  set Kind          = particles
  set Ids           = 0, 17, 211, 399
  set Every n steps = 100
end
subsection Probe 2
  set Name          = lower_half
  set Kind          = region
  set Point         = -0.05, -0.02, -0.05
  set End point     = 0.05, 0.02, 0
  set Every n steps = 500
end
)";
  }

  /// `demfem run` on `ranks` processes (mpirun for more than one) in `dir`; returns the exit
  /// status, standard error in `err`.
  int run(const fs::path &dir, const int ranks, const std::string &args, std::string &err)
  {
    std::ostringstream line;
    line << "cd '" << dir.string() << "' && ";
    if (ranks > 1)
      line << "OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 "
              "OMPI_MCA_mpi_yield_when_idle=1 mpirun --allow-run-as-root --oversubscribe -np "
           << ranks << " ";
    line << "'" << demfem_executable().string() << "' run " << args << " --quiet 2> err.txt";
    const int status = exit_status(std::system(line.str().c_str()));
    err = slurp(dir / "err.txt");
    return status;
  }

  std::vector<std::vector<double>> read_csv(const fs::path &file, std::vector<std::string> &header)
  {
    std::ifstream in(file);
    std::string line;
    std::getline(in, line);
    header.clear();
    std::istringstream h(line);
    for (std::string c; std::getline(h, c, ',');)
      header.push_back(c);
    std::vector<std::vector<double>> rows;
    while (std::getline(in, line))
      {
        std::vector<double> row;
        std::istringstream r(line);
        for (std::string c; std::getline(r, c, ',');)
          row.push_back(std::stod(c));
        rows.push_back(row);
      }
    return rows;
  }

  /// diagnostics.csv of two runs: the same rows, counts exact, every other column within 1e-11
  /// of its largest magnitude over the run.
  void expect_same_diagnostics(const fs::path &a, const fs::path &b)
  {
    std::vector<std::string> ha, hb;
    const auto ra = read_csv(a, ha), rb = read_csv(b, hb);
    ASSERT_EQ(ha, hb);
    ASSERT_EQ(ra.size(), rb.size());
    ASSERT_GT(ra.size(), 10u);
    for (std::size_t c = 0; c < ha.size(); ++c)
      {
        double scale = 0.0;
        for (const auto &r : ra)
          scale = std::max(scale, std::abs(r[c]));
        const bool count = ha[c] == "step" || ha[c] == "n_particles" || ha[c].rfind("n_", 0) == 0;
        for (std::size_t k = 0; k < ra.size(); ++k)
          if (count || ha[c] == "time")
            EXPECT_EQ(ra[k][c], rb[k][c]) << ha[c] << " row " << k;
          else
            EXPECT_NEAR(ra[k][c], rb[k][c], 1e-11 * scale) << ha[c] << " row " << k;
      }
  }

  /// The last snapshot of a run (a .vtu or a .pvtu) by particle id.
  std::map<std::uint64_t, std::pair<dem::Vec3, double>> last_snapshot(const fs::path &out)
  {
    const auto snapshots = app::read_pvd(out / "particles.pvd");
    const app::ParticleSnapshot s = app::read_particles_vtu(snapshots.back().second);
    std::map<std::uint64_t, std::pair<dem::Vec3, double>> by_id;
    for (std::size_t i = 0; i < s.id.size(); ++i)
      EXPECT_TRUE(by_id.emplace(s.id[i], std::make_pair(s.position[i], s.radius[i])).second)
        << "particle " << s.id[i] << " twice in " << snapshots.back().second;
    return by_id;
  }

  /// The probe's rows without those of `step` (a run stopped there writes its end rows).
  std::string without_step(const std::string &csv, const std::string &step)
  {
    std::istringstream in(csv);
    std::string out;
    for (std::string line; std::getline(in, line);)
      {
        const std::size_t comma = line.find(',');
        if (line.substr(comma + 1, line.find(',', comma + 1) - comma - 1) != step)
          out += line + "\n";
      }
    return out;
  }

  class DecomposedRun : public ::testing::TestWithParam<Case>
  {
  protected:
    /// The scene (and its STL) in `dir`.
    void write_scene(const fs::path &dir) const
    {
      std::ofstream(dir / "drum.prm") << drum_scene(GetParam());
      std::ofstream(dir / "mesh.stl") << front_stl();
    }
  };
} // namespace

TEST_P(DecomposedRun, TwoAndThreeRanksWriteTheOneProcessResults)
{
  const demfem_test::UniqueDir dir("decomposed_run");
  write_scene(dir.path());
  std::string err;
  ASSERT_EQ(run(dir.path(), 1, "drum.prm --output-dir one", err), 0) << err;
  for (const int ranks : {2, 3})
    {
      const std::string out = "ranks_" + std::to_string(ranks);
      ASSERT_EQ(run(dir.path(), ranks, "drum.prm --output-dir " + out, err), 0) << err;
      const std::string probe = slurp(dir / out / "tracked.csv");
      EXPECT_GT(std::count(probe.begin(), probe.end(), '\n'), 80) << "a probe row every 100 steps";
      EXPECT_EQ(probe, slurp(dir / "one" / "tracked.csv"))
        << ranks << " ranks: the tracked spheres' state, every digit";
      expect_same_diagnostics(dir / "one" / "diagnostics.csv", dir / out / "diagnostics.csv");
      std::vector<std::string> h1, h2;
      const auto region_one = read_csv(dir / "one" / "lower_half.csv", h1);
      const auto region = read_csv(dir / out / "lower_half.csv", h2);
      ASSERT_EQ(region.size(), region_one.size());
      for (std::size_t k = 0; k < region.size(); ++k)
        {
          EXPECT_EQ(region[k][2], region_one[k][2]) << "the region's particle count, exactly";
          EXPECT_NEAR(region[k][3], region_one[k][3], 1e-13 * region_one[k][3]);
        }
      // the last snapshot: pieces per rank, every particle once, at the same bits
      ASSERT_TRUE(fs::exists(dir / out / "particles_000004.pvtu"));
      for (int r = 0; r < ranks; ++r)
        {
          char piece[64];
          std::snprintf(piece, sizeof piece, "particles_000004_%04d.vtu", r);
          EXPECT_TRUE(fs::exists(dir / out / piece)) << piece;
        }
      const auto reference = last_snapshot(dir / "one"), decomposed = last_snapshot(dir / out);
      ASSERT_EQ(decomposed.size(), 400u);
      EXPECT_TRUE(reference == decomposed) << ranks << " ranks: the snapshot's positions and radii";
    }
}

TEST_P(DecomposedRun, CheckpointsRestartOnAnyNumberOfRanksBitForBit)
{
  const demfem_test::UniqueDir dir("decomposed_restart");
  write_scene(dir.path());
  std::string err;
  ASSERT_EQ(run(dir.path(), 1, "drum.prm --output-dir whole", err), 0) << err;
  const std::string reference = slurp(dir / "whole" / "tracked.csv");
  // stopped at t = 0.07 s (a step between probe rows: its end rows are left out below)
  ASSERT_EQ(run(dir.path(), 2, "drum.prm --output-dir two --end-time 0.07", err), 0) << err;
  ASSERT_EQ(run(dir.path(), 1, "drum.prm --output-dir one --end-time 0.07", err), 0) << err;
  std::vector<std::string> h;
  const auto rows = read_csv(dir / "two" / "tracked.csv", h);
  const std::string stop_step = std::to_string(static_cast<long>(rows.back()[1]));
  ASSERT_NE(std::stol(stop_step) % 100, 0) << "the stop falls between probe rows";
  struct Case
  {
    const char *from;
    int ranks;
  };
  for (const Case c : {Case{"two", 3}, Case{"two", 1}, Case{"one", 3}})
    {
      const std::string out = std::string(c.from) + "_on_" + std::to_string(c.ranks);
      fs::copy(dir / c.from, dir / out, fs::copy_options::recursive);
      ASSERT_EQ(run(dir.path(), c.ranks,
                    "drum.prm --output-dir " + out + " --restart " + c.from + "/checkpoint.bin", err),
                0)
        << err;
      EXPECT_EQ(without_step(slurp(dir / out / "tracked.csv"), stop_step), reference)
        << "written by " << c.from << ", restarted on " << c.ranks;
      const auto whole = last_snapshot(dir / "whole"), resumed = last_snapshot(dir / out);
      EXPECT_TRUE(whole == resumed) << out << ": the last snapshot";
    }
}

INSTANTIATE_TEST_SUITE_P(Laws, DecomposedRun,
                         ::testing::Values(Case::linear, Case::hertz_epsd, Case::linear_stl),
                         [](const auto &info) {
                           return info.param == Case::linear       ? "Linear"
                                  : info.param == Case::hertz_epsd ? "HertzEpsd"
                                                                   : "LinearStlEndWall";
                         });

// A pour into the spinning drum and an outlet at its bottom: insertion and removal during the
// run on 2 and 3 ranks write the one-process probe bytes, particle counts and snapshot.
TEST(DecomposedRunPourAndOutlet, TwoAndThreeRanksWriteTheOneProcessResults)
{
  const demfem_test::UniqueDir dir("decomposed_pour");
  std::string scene = drum_scene(Case::linear);
  scene += R"(subsection Insertion 2
  set Kind         = pour
  set Material     = gravel
  set Inlet centre = 0, 0, 0.02
  set Inlet half u = 0.012
  set Inlet half v = 0.01
  set Velocity     = 0, 0, -0.3
  set Rate kind    = particles
  set Rate         = 1500
  set Stop time    = 0.1
  subsection Size distribution
    set Kind        = normal
    set Mean radius = 0.002
    set Std dev     = 0.0002
    set Min radius  = 0.0018
    set Max radius  = 0.0022
  end
end
subsection Outlet 1
  set Name          = bottom
  set Point         = 0, 0, -0.034
  set Normal        = 0, 0, 1
  set Every n steps = 50
end
)";
  std::ofstream(dir / "drum.prm") << scene;
  std::string err;
  ASSERT_EQ(run(dir.path(), 1, "drum.prm --output-dir one", err), 0) << err;
  std::vector<std::string> h;
  const auto rows = read_csv(dir / "one" / "diagnostics.csv", h);
  const std::size_t n_col = std::find(h.begin(), h.end(), "n_particles") - h.begin();
  const std::size_t inserted_col = std::find(h.begin(), h.end(), "inserted_energy") - h.begin();
  ASSERT_LT(inserted_col, h.size());
  bool grew = false, shrank = false;
  for (std::size_t k = 1; k < rows.size(); ++k)
    {
      grew = grew || rows[k][n_col] > rows[k - 1][n_col];
      shrank = shrank || rows[k][n_col] < rows[k - 1][n_col];
    }
  EXPECT_TRUE(grew) << "the pour inserted particles";
  EXPECT_TRUE(shrank) << "the outlet removed particles";
  EXPECT_GT(rows.back()[inserted_col], 0.0);
  for (const int ranks : {2, 3})
    {
      const std::string out = "ranks_" + std::to_string(ranks);
      ASSERT_EQ(run(dir.path(), ranks, "drum.prm --output-dir " + out, err), 0) << err;
      EXPECT_EQ(slurp(dir / out / "tracked.csv"), slurp(dir / "one" / "tracked.csv")) << ranks;
      expect_same_diagnostics(dir / "one" / "diagnostics.csv", dir / out / "diagnostics.csv");
      EXPECT_TRUE(last_snapshot(dir / "one") == last_snapshot(dir / out)) << ranks;
    }
}

TEST(DecomposedRunRefuses, WhatIsNotDecomposedYetNamingTheEntry)
{
  const demfem_test::UniqueDir dir("decomposed_refusal");
  std::string scene = drum_scene(Case::linear);
  const std::string back = "  set Name   = back\n";
  scene.replace(scene.find(back), back.size(),
                back + "  subsection Servo\n    set Pressure = 100\n    set Mass = 0.1\n    set Area = 0.0024\n"
                       "  end\n");
  std::ofstream(dir / "drum.prm") << scene;
  std::string err;
  EXPECT_EQ(run(dir.path(), 2, "drum.prm --output-dir o", err), 1);
  EXPECT_NE(err.find("drum.prm:"), std::string::npos) << err;
  EXPECT_NE(err.find("Plane wall 1/Servo/Mass = 0.1: a pressure-controlled (servo) wall is not "
                     "available yet on a decomposition over 2 MPI ranks"),
            std::string::npos)
    << err;
  EXPECT_FALSE(fs::exists(dir / "o" / "diagnostics.csv")) << "nothing written";
}

TEST(DecomposedRunRefuses, ABlowUpOnOneRankEndsEveryRankWithItsReport)
{
  const demfem_test::UniqueDir dir("decomposed_blow_up");
  std::string scene = drum_scene(Case::linear);
  // close to the stability limit, with a tight overlap limit: a pair fails within 0.05 s
  const std::string from = "  set Critical fraction = 0.2\n";
  scene.replace(scene.find(from), from.size(),
                "  set Critical fraction = 0.95\n  set Allow unstable fraction = true\n"
                "  set Blow-up overlap fraction = 0.02\n");
  std::ofstream(dir / "drum.prm") << scene;
  std::string err_one, err;
  ASSERT_EQ(run(dir.path(), 1, "drum.prm --output-dir one", err_one), 3) << err_one;
  ASSERT_EQ(run(dir.path(), 2, "drum.prm --output-dir two", err), 3) << err;
  const auto report = [](const std::string &e) {
    const std::size_t b = e.find("blow-up at t =");
    return b == std::string::npos ? std::string() : e.substr(b, e.find(". Likely", b) - b);
  };
  ASSERT_FALSE(report(err_one).empty()) << err_one;
  EXPECT_EQ(report(err), report(err_one)) << "the same pair at the same time, from its rank";
  EXPECT_NE(err.find("(found on MPI rank"), std::string::npos) << err;
  const std::size_t first = err.find("demfem: error: blow-up");
  EXPECT_EQ(err.find("demfem: error: blow-up", first + 1), std::string::npos)
    << "printed once: " << err;
}
