// Runs end to end: a restart continues bitwise identically to an uninterrupted run (contact
// history, neighbour lists, pour batches inserted into the running stepper, outputs), also after a real SIGINT to
// the `demfem` executable; bad checkpoints are refused with their reason; a blow-up is reported
// with the last good output; the command's exit codes and `demfem check` output.

#include <app/run.h>
#include <app/scene_file.h>

#include <dem/core/error.h>

#include <gtest/gtest.h>

#include "common/run_demfem.h"
#include "common/unique_dir.h"

#include <chrono>
#include <csignal>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <thread>

#include <sys/wait.h>
#include <unistd.h>

namespace fs = std::filesystem;
using demfem_test::demfem_executable;
using demfem_test::slurp;

namespace
{
  /// A frictional, rolling-resistant bed on a floor with a pour falling onto it and a probe:
  /// contacts exist and history matters at the interruption.
  const std::string scene_text = R"(set Random seed = 3
subsection Time
  set End time = 0.12
end
subsection Output
  set VTU interval = 0.03
  set Diagnostics interval = 0.005
  set Checkpoint interval = 0.05
end
subsection Contact
  set NDAMP = 0.5
  set TDAMP = 0.3
  set FRIC = 0.5
  set FRICR = 0.02
end
subsection Material 1
  set Name = sand
  set Young modulus = 1e8
end
subsection Plane wall 1
  set Name = floor
  subsection Coupling
    set NDAMP = 0.5
    set FRIC = 0.5
  end
end
subsection Cylinder wall 1
  set Name = tube
  set Radius = 0.03
end
subsection Insertion 1
  set Kind = fill_box
  set Material = sand
  set Box min = -0.02, -0.02, 0
  set Box max = 0.02, 0.02, 0.03
  set Count = 150
  subsection Size distribution
    set Kind = uniform
    set Min radius = 0.0015
    set Max radius = 0.0025
  end
end
subsection Insertion 2
  set Kind = pour
  set Material = sand
  set Inlet centre = 0, 0, 0.06
  set Inlet half u = 0.015
  set Inlet half v = 0.015
  set Rate = 2000
  set Stop time = 0.08
  set Insertion interval = 0.01
  subsection Size distribution
    set Radius = 0.002
  end
end
subsection Probe 1
  set Name = probe
  set Ids = 0, 7, 160
  set Every n steps = 25
end
)";


  /// Every file of `a` exists in `b` with the same bytes.
  void expect_same_files(const fs::path &a, const fs::path &b)
  {
    std::size_t n = 0;
    for (const auto &entry : fs::directory_iterator(a))
      {
        const fs::path other = b / entry.path().filename();
        ASSERT_TRUE(fs::exists(other)) << other;
        EXPECT_TRUE(slurp(entry.path()) == slurp(other)) << entry.path().filename() << " differs";
        ++n;
      }
    EXPECT_GT(n, 10u);
  }

  app::RunResult run(const fs::path &scene, const fs::path &out, const fs::path &restart = {},
                     const std::uint64_t stop_after = 0)
  {
    app::RunOptions o;
    o.output_directory = out;
    o.restart = restart;
    o.progress = app::ProgressMode::never;
    o.interrupt_after_steps = stop_after;
    std::ostringstream log;
    app::SourceMap source;
    return app::run_scene(app::read_scene_file(scene, &source), scene, &source, o, log);
  }


  /// Runs the command; returns its exit status and what it wrote to stderr.
  int command(const std::vector<std::string> &args, std::string *err = nullptr,
              std::string *out = nullptr)
  {
    const demfem_test::UniqueDir dir("command");
    std::string line = demfem_executable().string();
    for (const std::string &a : args)
      line += " '" + a + "'";
    line += " >" + (dir / "out").string() + " 2>" + (dir / "err").string();
    const int status = std::system(line.c_str());
    if (err)
      *err = slurp(dir / "err");
    if (out)
      *out = slurp(dir / "out");
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  }
} // namespace

TEST(Run, RestartContinuesBitwise)
{
  const demfem_test::UniqueDir dir("restart");
  const fs::path scene = dir / "scene.prm";
  std::ofstream(scene) << scene_text;

  const app::RunResult whole = run(scene, dir / "whole");
  ASSERT_EQ(whole.status, app::RunResult::Status::finished);
  EXPECT_GT(whole.n_particles, 150u); // the pour added particles

  // stop in the middle of the pour, between checkpoint intervals, with contacts in the bed
  const app::RunResult first = run(scene, dir / "pieces", {}, 1500);
  ASSERT_EQ(first.status, app::RunResult::Status::interrupted);
  EXPECT_EQ(first.steps, 1500u);
  EXPECT_LT(first.time, 0.08);
  EXPECT_GT(first.n_particles, 150u);
  const app::RunResult rest = run(scene, dir / "pieces", dir / "pieces" / "checkpoint.bin");
  ASSERT_EQ(rest.status, app::RunResult::Status::finished);
  EXPECT_EQ(rest.steps, whole.steps);
  EXPECT_EQ(rest.n_particles, whole.n_particles);
  expect_same_files(dir / "whole", dir / "pieces");
}

TEST(Run, BadCheckpointsAreRefusedWithTheirReason)
{
  const demfem_test::UniqueDir dir("bad_checkpoint");
  const fs::path scene = dir / "scene.prm";
  std::ofstream(scene) << scene_text;
  ASSERT_EQ(run(scene, dir / "a", {}, 300).status, app::RunResult::Status::interrupted);
  const std::string good = slurp(dir / "a" / "checkpoint.bin");

  auto refused = [&](const std::string &bytes, const fs::path &with_scene) {
    std::ofstream(dir / "bad.bin", std::ios::binary) << bytes;
    try
      {
        run(with_scene, dir / "b", dir / "bad.bin");
      }
    catch (const dem::CheckpointError &e)
      {
        return e.reason();
      }
    ADD_FAILURE() << "accepted";
    return dem::CheckpointError::Reason::io_error;
  };
  std::string flipped = good;
  flipped[flipped.size() / 2] ^= 0x10;
  using Reason = dem::CheckpointError::Reason;
  EXPECT_EQ(refused(flipped, scene), Reason::corrupt);
  EXPECT_EQ(refused(good.substr(0, good.size() - 100), scene), Reason::truncated);
  EXPECT_EQ(refused("not a checkpoint at all, just some text of enough length....", scene),
            Reason::not_a_checkpoint);
  // the same checkpoint for a scene with another material: refused by its fingerprint
  std::string other_text = scene_text;
  other_text.replace(other_text.find("set Young modulus = 1e8"), 23, "set Young modulus = 2e8");
  std::ofstream(dir / "other.prm") << other_text;
  EXPECT_EQ(refused(good, dir / "other.prm"), Reason::scene_mismatch);
}

TEST(Run, BlowUpIsReportedAndLeavesTheLastGoodOutput)
{
  const demfem_test::UniqueDir dir("blow_up");
  // two spheres meeting at 10 m/s at Δt = the critical step (8e-4 s): they close 8 mm in one
  // step from a gap of 0.5 mm, an overlap of 0.75 radii
  const std::string text =
      "set Gravity = 0, 0, 0\n"
      "subsection Time\n  set End time = 0.01\n  set Critical fraction = 1\n"
      "  set Allow unstable fraction = true\nend\n" // f = 1 creates energy (error map)
      "subsection Output\n  set VTU interval = 0.001\nend\n"
      "subsection Material 1\n  set Name = m\nend\n"
      "subsection Insertion 1\n  set Kind = list\n  set Material = m\n"
      "  set Particles = 0 0 0 0.01 5 0 0; 0.0205 0 0 0.01 -5 0 0\nend\n";
  std::ofstream(dir / "scene.prm") << text;
  const app::RunResult r = run(dir / "scene.prm", dir / "out");
  ASSERT_EQ(r.status, app::RunResult::Status::blew_up);
  EXPECT_NE(r.message.find("blow-up"), std::string::npos) << r.message;
  EXPECT_NE(r.message.find("particle"), std::string::npos) << r.message;
  EXPECT_NE(r.message.find("the last snapshot is"), std::string::npos) << r.message;
  EXPECT_TRUE(fs::exists(dir / "out" / "particles_000000.vtu"));
}

TEST(Command, SigintWritesACheckpointThatRestartsBitwise)
{
  const demfem_test::UniqueDir dir("sigint");
  const fs::path scene = dir / "scene.prm";
  std::string longer = scene_text;
  longer.replace(longer.find("set End time = 0.12"), 19, "set End time = 0.40");
  std::ofstream(scene) << longer;
  ASSERT_EQ(command({"run", scene.string(), "--quiet", "--output-dir", (dir / "whole").string()}),
            0);

  const pid_t child = fork();
  ASSERT_GE(child, 0);
  if (child == 0)
    {
      const std::string exe = demfem_executable().string(), s = scene.string(),
                        out = (dir / "pieces").string();
      execl(exe.c_str(), exe.c_str(), "run", s.c_str(), "--quiet", "--output-dir", out.c_str(),
            static_cast<char *>(nullptr));
      _exit(127);
    }
  // wait for the first snapshot (written inside the time loop, after the handlers are set)
  for (int k = 0; k < 400 && !fs::exists(dir / "pieces" / "particles.pvd"); ++k)
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  kill(child, SIGINT);
  int status = 0;
  waitpid(child, &status, 0);
  ASSERT_TRUE(WIFEXITED(status));
  ASSERT_EQ(WEXITSTATUS(status), 130) << "the run ended before the signal arrived?";
  ASSERT_TRUE(fs::exists(dir / "pieces" / "checkpoint.bin"));
  std::string err;
  ASSERT_EQ(command({"run", scene.string(), "--quiet", "--output-dir", (dir / "pieces").string(),
                     "--restart", (dir / "pieces" / "checkpoint.bin").string()},
                    &err),
            0)
      << err;
  expect_same_files(dir / "whole", dir / "pieces");
}

// --threads replaces the scene's Time/Threads (what `demfem calibrate`, `sweep` and `hopper`
// pass to runs side by side); the results do not depend on it: one and two threads write the
// same files, checkpoint included.
TEST(Command, ThreadsOptionWritesTheSameFiles)
{
  const demfem_test::UniqueDir dir("threads");
  const fs::path scene = dir / "scene.prm";
  std::ofstream(scene) << scene_text;
  ASSERT_EQ(command({"run", scene.string(), "--quiet", "--threads", "1", "--output-dir",
                     (dir / "one").string()}),
            0);
  ASSERT_EQ(command({"run", scene.string(), "--quiet", "--threads", "2", "--output-dir",
                     (dir / "two").string()}),
            0);
  expect_same_files(dir / "one", dir / "two");
}

TEST(Command, ExitCodesAndMessages)
{
  const demfem_test::UniqueDir dir("exit_codes");
  std::string err, out;
  EXPECT_EQ(command({}, &err), 2);
  EXPECT_NE(err.find("usage: demfem run"), std::string::npos);
  EXPECT_EQ(command({"frobnicate"}, &err), 2);
  EXPECT_EQ(command({"run", "x.prm", "--threads", "two"}, &err), 2);
  EXPECT_NE(err.find("--threads two: valid: an integer 0 ... 1024"), std::string::npos) << err;
  EXPECT_EQ(command({"run", "x.prm", "--threads", "-1"}, &err), 2);

  std::ofstream(dir / "bad.prm") << "subsection Output\n  set Directory = "
                                 << (dir / "never").string()
                                 << "\nend\nsubsection Contact\n  set NDAMP = 2\nend\n";
  EXPECT_EQ(command({"run", (dir / "bad.prm").string()}, &err), 1);
  EXPECT_NE(err.find("bad.prm:5: Contact/NDAMP = 2: out of range; valid: 0 <= NDAMP <= 1"),
            std::string::npos)
      << err;
  EXPECT_FALSE(fs::exists(dir / "never")) << "a refused scene must not write anything";

  std::ofstream(dir / "scene.prm") << scene_text;
  EXPECT_EQ(command({"check", (dir / "scene.prm").string()}, &err, &out), 0) << err;
  EXPECT_NE(
      out.find("contact law      linear-lsdyna / critical-fraction / coulomb / constant-torque"),
      std::string::npos)
      << out;
  EXPECT_NE(out.find("critical step"), std::string::npos);
  EXPECT_NE(out.find("K_n = "), std::string::npos);

  EXPECT_EQ(command({"--print-parameters"}, &err, &out), 0);
  EXPECT_NE(out.find("set NDAMP"), std::string::npos);
  EXPECT_EQ(command({"run", (dir / "scene.prm").string(), "--restart", (dir / "none.bin").string(),
                     "--output-dir", (dir / "o").string()},
                    &err),
            1);
  EXPECT_NE(err.find("cannot restart"), std::string::npos) << err;
}
