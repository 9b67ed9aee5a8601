// The scenes and helpers the coupled-scene tests share (test_coupled_scene.cpp on one rank,
// test_coupled_scene_mpi.cpp on two): a steel sphere over a clamped aluminium plate, the same
// with a second plate beside it, runs through app::run_scene, and the restart comparison.
#pragma once

#include <app/input_error.h>
#include <app/run.h>
#include <app/scene_file.h>
#include <fem_plugin/mpi_world.h>

#include <gtest/gtest.h>

#include "common/read_csv.h"
#include "common/unique_dir.h"

#include <algorithm>
#include <cmath>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <map>
#include <numbers>
#include <sstream>
#include <string>
#include <vector>

namespace coupled_scenes
{
  /// `text` with the first occurrence of each `from` replaced by its `to`; a `from` that is
  /// missing fails the test.
  inline std::string replaced(std::string text,
                              const std::vector<std::pair<std::string, std::string>> &edits)
  {
    for (const auto &[from, to] : edits)
      {
        const std::size_t at = text.find(from);
        EXPECT_NE(at, std::string::npos) << from;
        if (at != std::string::npos)
          text.replace(at, from.size(), to);
      }
    return text;
  }

  /// Every row of `y` agrees with `x` to `relative` of the range of `x` (which must be > 0):
  /// one column of two runs that should give the same history.
  inline void expect_columns_agree(const std::vector<double> &x, const std::vector<double> &y,
                                   const std::string &column, const double relative)
  {
    ASSERT_EQ(x.size(), y.size()) << column;
    const double range =
        *std::max_element(x.begin(), x.end()) - *std::min_element(x.begin(), x.end());
    ASSERT_GT(range, 0.0) << column;
    for (std::size_t i = 0; i < x.size(); ++i)
      ASSERT_NEAR(x[i], y[i], relative * range) << column << " row " << i;
  }

  /// An entry of the Structure section: its subsection ("" for none), name and value.
  struct Entry
  {
    std::string sub, key, value;
  };

  /// A 0.1 x 0.1 x 4 mm aluminium plate, clamped on its edges (ids 0-3), 4 x 4 x 1 Q1 cells,
  /// top face (id 5) coupled, and one steel sphere, r = 5 mm, 0.2 mm above the plate centre at
  /// 2 m/s downwards; no gravity. `changes` replace entries of the Structure section or add
  /// them (an empty value drops the entry); `extra` goes at the end of the file.
  inline std::string plate_scene(const std::vector<Entry> &changes = {}, const std::string &extra = "",
                          const std::string &output = "")
  {
    std::vector<Entry> entries = {{"", "Name", "plate"},
                                  {"", "Model", "deformable"},
                                  {"Mesh", "Kind", "box"},
                                  {"Mesh", "Lower", "0, 0, 0"},
                                  {"Mesh", "Upper", "0.1, 0.1, 0.004"},
                                  {"Mesh", "Cells", "4, 4, 1"},
                                  {"Material", "Young modulus", "7e10"},
                                  {"Material", "Poisson ratio", "0.33"},
                                  {"Material", "Density", "2700"},
                                  {"", "Supports", "0: xyz; 1: xyz; 2: xyz; 3: xyz"},
                                  {"", "Coupled boundaries", "5"},
                                  {"Coupling", "NDAMP", "0.3"}};
    for (const Entry &c : changes)
      {
        bool found = false;
        for (Entry &e : entries)
          if (e.sub == c.sub && e.key == c.key)
            {
              e.value = c.value;
              found = true;
            }
        if (!found)
          entries.push_back(c);
      }
    std::string structure = "subsection Structure 1\n";
    std::vector<std::string> subs{""};
    for (const Entry &e : entries)
      if (std::find(subs.begin(), subs.end(), e.sub) == subs.end())
        subs.push_back(e.sub);
    for (const std::string &sub : subs)
      {
        if (!sub.empty())
          structure += "  subsection " + sub + "\n";
        for (const Entry &e : entries)
          if (e.sub == sub && e.value != "<none>")
            structure += std::string(sub.empty() ? "  " : "    ") + "set " + e.key + " = " +
                         e.value + "\n";
        if (!sub.empty())
          structure += "  end\n";
      }
    structure += "end\n";
    return "set Gravity = 0, 0, 0\n"
           "subsection Time\n"
           "  set End time = 3e-4\n"
           "  set Critical fraction = 0.1\n"
           "end\n"
           "subsection Output\n"
           "  set Diagnostics interval = 1e-5\n" +
           output +
           "end\n"
           "subsection Material 1\n"
           "  set Name = steel\n"
           "  set Young modulus = 2e11\n"
           "  set Density = 7850\n"
           "end\n" +
           structure +
           "subsection Insertion 1\n"
           "  set Kind = list\n"
           "  set Material = steel\n"
           "  set Particles = 0.05 0.05 0.0092 0.005 0 0 -2\n"
           "end\n"
           "subsection Probe 1\n"
           "  set Name = sphere\n"
           "  set Kind = region\n"
           "  set Point = -1, -1, -1\n"
           "  set End point = 1, 1, 1\n"
           "  set Every n steps = 10\n"
           "end\n" +
           extra;
  }

  /// The 1-based number of the first line of `text` that contains `piece` (0: none).
  inline std::size_t line_of(const std::string &text, const std::string &piece)
  {
    std::istringstream in(text);
    std::size_t n = 0;
    for (std::string line; std::getline(in, line);)
      {
        ++n;
        if (line.find(piece) != std::string::npos)
          return n;
      }
    return 0;
  }

  using demfem_test::read_csv;

  struct CoupledRun
  {
    app::RunResult result;
    std::map<std::string, std::vector<double>> diagnostics, sphere;
  };

  inline CoupledRun run(const std::filesystem::path &dir, const std::string &text)
  {
    const auto file = dir / "scene.prm";
    if (fem_plugin::world::rank() == 0) // on several ranks, `dir` is shared
      std::ofstream(file) << text;
    fem_plugin::world::barrier();
    app::SourceMap source;
    const app::Scene scene = app::read_scene_file(file, &source);
    app::RunOptions options;
    options.output_directory = dir / "out";
    options.progress = app::ProgressMode::never;
    std::ostringstream log;
    CoupledRun r;
    r.result = app::run_scene(scene, file, &source, options, log);
    r.diagnostics = read_csv(dir / "out" / "diagnostics.csv");
    r.sphere = read_csv(dir / "out" / "sphere.csv");
    return r;
  }

  /// What `demfem check` prints for the scene `text`.
  inline std::string check_text(const std::string &text)
  {
    const demfem_test::UniqueDir dir;
    const auto file = dir / "scene.prm";
    std::ofstream(file) << text;
    app::SourceMap source;
    const app::Scene scene = app::read_scene_file(file, &source);
    std::ostringstream out;
    app::check_scene(scene, file, &source, out);
    return out.str();
  }

  constexpr double radius = 0.005, speed = 2.0;
  inline const double sphere_mass = 4.0 / 3.0 * std::numbers::pi * std::pow(radius, 3) * 7850.0;
  /// Every file of a directory (name → bytes).
  inline std::map<std::string, std::string> files_of(const std::filesystem::path &dir)
  {
    std::map<std::string, std::string> files;
    for (const auto &entry : std::filesystem::directory_iterator(dir))
      {
        std::ifstream in(entry.path(), std::ios::binary);
        std::ostringstream bytes;
        bytes << in.rdbuf();
        files[entry.path().filename().string()] = bytes.str();
      }
    return files;
  }
  /// Runs `scene` once to the end, and once interrupted after `steps` steps (as SIGINT would:
  /// checkpoint, outputs, exit) and restarted from its checkpoint: every file of the two output
  /// folders (under `dir`) must be byte-identical, and hold `expected` among them. Returns the
  /// uninterrupted run's diagnostics. On several MPI ranks every rank runs, `dir` must be the
  /// same folder on all of them, and rank 0 compares.
  inline std::map<std::string, std::vector<double>> expect_restart_writes_the_same_files(
      const std::filesystem::path &dir, const std::string &scene, const std::uint64_t steps,
      const std::vector<std::string> &expected)
  {
    const auto file = dir / "scene.prm";
    if (fem_plugin::world::rank() == 0)
      std::ofstream(file) << scene;
    fem_plugin::world::barrier();
    app::SourceMap source;
    const app::Scene parsed = app::read_scene_file(file, &source);
    std::ostringstream log;
    app::RunOptions whole;
    whole.output_directory = dir / "whole";
    whole.progress = app::ProgressMode::never;
    EXPECT_EQ(app::run_scene(parsed, file, &source, whole, log).status,
              app::RunResult::Status::finished)
        << log.str();

    app::RunOptions first = whole;
    first.output_directory = dir / "interrupted";
    first.interrupt_after_steps = steps;
    const app::RunResult stopped = app::run_scene(parsed, file, &source, first, log);
    EXPECT_EQ(stopped.status, app::RunResult::Status::interrupted) << stopped.message;
    EXPECT_EQ(stopped.steps, first.interrupt_after_steps);
    app::RunOptions second_part = whole;
    second_part.output_directory = dir / "interrupted";
    second_part.restart = dir / "interrupted" / "checkpoint.bin";
    EXPECT_EQ(app::run_scene(parsed, file, &source, second_part, log).status,
              app::RunResult::Status::finished)
        << log.str();

    if (fem_plugin::world::rank() != 0)
      return {};
    const auto a = files_of(dir / "whole"), b = files_of(dir / "interrupted");
    EXPECT_EQ(a.size(), b.size());
    // Byte-identical only if no file holds the wall-clock time: a run that crossed a second
    // would differ (deal.II stamps its VTU and PVTU files with the date unless told not to).
    const std::time_t now = std::time(nullptr);
    char today[16];
    std::strftime(today, sizeof today, "%Y/%m/%d", std::localtime(&now));
    for (const auto &[name, bytes] : a)
      EXPECT_EQ(bytes.find(today), std::string::npos) << name << " holds today's date " << today;
    for (const auto &[name, bytes] : a)
      {
        if (b.count(name) != 1)
          {
            ADD_FAILURE() << name << " is missing after the restart";
            continue;
          }
        if (b.at(name) != bytes && name.ends_with(".csv"))
          {
            // the first row that differs, for the message
            std::istringstream x(bytes), y(b.at(name));
            std::string lx, ly;
            while (std::getline(x, lx) && std::getline(y, ly) && lx == ly)
              ;
            ADD_FAILURE() << name << " differs after the restart, first at\n  " << lx << "\n  "
                          << ly;
          }
        else
          EXPECT_TRUE(b.at(name) == bytes) << name << " differs after the restart";
      }
    for (const std::string &name : expected)
      EXPECT_EQ(a.count(name), 1u) << name;
    return read_csv(dir / "whole" / "diagnostics.csv");
  }
  /// The plate scene with a second structure: a 6 mm 'shelf' of the same aluminium beside it
  /// (x from 0.2 to 0.3 m, clamped on its edges) under a second sphere, 0.2 mm above its centre
  /// at 2 m/s downwards. Probe 'sphere' sees the first sphere, 'sphere_b' the second.
  inline std::string two_plates_scene(const std::string &extra = "", const std::string &output = "")
  {
    return replaced(plate_scene({}, "", output),
                    {{"  set Particles = 0.05 0.05 0.0092 0.005 0 0 -2\n",
                      "  set Particles = 0.05 0.05 0.0092 0.005 0 0 -2; "
                      "0.25 0.05 0.0112 0.005 0 0 -2\n"},
                     {"  set End point = 1, 1, 1\n", "  set End point = 0.15, 1, 1\n"}}) +
           "subsection Structure 2\n"
           "  set Name = shelf\n"
           "  subsection Mesh\n    set Kind = box\n    set Lower = 0.2, 0, 0\n"
           "    set Upper = 0.3, 0.1, 0.006\n    set Cells = 4, 4, 1\n  end\n"
           "  subsection Material\n    set Young modulus = 7e10\n    set Poisson ratio = 0.33\n"
           "    set Density = 2700\n  end\n"
           "  set Supports = 0-3: xyz\n"
           "  set Coupled boundaries = 5\n"
           "  subsection Coupling\n    set NDAMP = 0.3\n  end\n"
           "end\n"
           "subsection Probe 2\n  set Name = sphere_b\n  set Kind = region\n"
           "  set Point = 0.15, -1, -1\n  set End point = 1, 1, 1\n  set Every n steps = 10\n"
           "end\n" +
           extra;
  }
} // namespace coupled_scenes
