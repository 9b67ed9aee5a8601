// The time-step policy of `demfem` (README "Time step"): a Critical fraction that the measured
// error map (dem::fraction_accuracy, bench/time_step_map.cpp) says can create energy is refused,
// naming the entry, its value, the measured figures and the accurate range, unless the scene says
// `Allow unstable fraction = true`; one whose measured rebound error exceeds 1 % warns with the
// figure; `demfem import` maps TSSFAC explicitly and never defaults to an inaccurate fraction; the
// energy watchdog fires on a run whose rebounds gain energy and stays silent on an accurate one.
#include <app/input_error.h>
#include <app/keyword_deck.h>
#include <app/run.h>
#include <app/scene_builder.h>
#include <app/scene_file.h>
#include <dem/system/time_step.h>

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <unistd.h>

namespace
{
  namespace fs = std::filesystem;

  fs::path fresh_directory(const std::string &name)
  {
    const fs::path d = fs::temp_directory_path() /
                       ("demfem_time_step_policy_" + name + "_" + std::to_string(getpid()));
    fs::remove_all(d);
    fs::create_directories(d);
    return d;
  }

  /// One frictionless sphere bouncing between a floor and a ceiling at 0.2 m/s (largest overlap
  /// 0.11 r), no gravity, for 5 s: about 12 impacts.
  std::string bouncing(const double fraction, const double ndamp, const std::string &extra = "")
  {
    std::ostringstream s;
    s << "set Gravity = 0, 0, 0\n"
         "subsection Time\n  set End time = 5\n  set Critical fraction = "
      << fraction << "\n" << extra
      << "end\n"
         "subsection Contact\n  set NDAMP = "
      << ndamp
      << "\nend\n"
         "subsection Material 1\n  set Name = m\n  set Young modulus = 1e7\nend\n"
         "subsection Plane wall 1\n  set Name = floor\n  set Origin = 0, 0, 0\n"
         "  set Normal = 0, 0, 1\n  subsection Coupling\n    set NDAMP = "
      << ndamp
      << "\n  end\nend\n"
         "subsection Plane wall 2\n  set Name = ceiling\n  set Origin = 0, 0, 0.1\n"
         "  set Normal = 0, 0, -1\n  subsection Coupling\n    set NDAMP = "
      << ndamp
      << "\n  end\nend\n"
         "subsection Insertion 1\n  set Kind = list\n  set Material = m\n"
         "  set Particles = 0 0 0.05 0.01 0 0 0.2\nend\n";
    return s.str();
  }

  app::BuiltScene build(const std::string &text)
  {
    app::SourceMap source;
    const app::Scene scene = app::read_scene_text(text, "scene.prm", &source);
    return app::build_scene(scene, "scene.prm", &source);
  }

  std::string format_like_the_app(const double v)
  {
    std::ostringstream s;
    s << v;
    return s.str();
  }
} // namespace

// NDAMP 0 at f = 0.9: the map measures rebounds up to +123 % (e > 1), so the scene is refused at
// its entry and line with the measured figures and the accurate range.
TEST(TimeStepPolicy, FractionThatCreatesEnergyIsRefused)
{
  const dem::FractionAccuracy a =
      dem::fraction_accuracy(dem::NormalModel::linear_lsdyna, 0.0, 0.9);
  ASSERT_TRUE(a.creates_energy);
  try
    {
      build(bouncing(0.9, 0.0));
      FAIL() << "accepted";
    }
  catch (const app::InputError &e)
    {
      const std::string m = e.what();
      EXPECT_NE(m.find("scene.prm:4"), std::string::npos) << m; // the Critical fraction line
      EXPECT_NE(m.find("Time/Critical fraction"), std::string::npos) << m;
      EXPECT_NE(m.find("0.9"), std::string::npos) << m;
      EXPECT_NE(m.find("up to " + format_like_the_app(100.0 * a.restitution_error) + " % off"),
                std::string::npos)
          << m;
      EXPECT_NE(m.find("this step creates energy"), std::string::npos) << m;
      EXPECT_NE(m.find("Critical fraction <= " + format_like_the_app(a.largest_accurate_fraction) +
                       " (rebound error <= 1 %, no energy created), or Allow unstable "
                       "fraction = true"),
                std::string::npos)
          << m;
    }
}

// NDAMP 0 at f = 0.3: the rebound is exact (round-off), but the map's undamped gas gains 7.8 % of
// its energy per 1e5 steps there (+1.0 at 0.4, a blow-up at 0.5): refused for the gas, and the
// accurate range ends below 0.3 (0.23: the gas gains more than 1e-2 from there).
TEST(TimeStepPolicy, FractionWhoseGasGainsEnergyIsRefused)
{
  const dem::FractionAccuracy a =
      dem::fraction_accuracy(dem::NormalModel::linear_lsdyna, 0.0, 0.3);
  ASSERT_LT(a.restitution_excess, dem::energy_creation_threshold);
  ASSERT_GT(a.gas_drift, dem::gas_energy_creation_threshold);
  ASSERT_TRUE(a.creates_energy);
  EXPECT_LT(a.largest_accurate_fraction, 0.3);
  EXPECT_GT(a.largest_accurate_fraction, 0.2);
  try
    {
      build(bouncing(0.3, 0.0));
      FAIL() << "accepted";
    }
  catch (const app::InputError &e)
    {
      EXPECT_EQ(std::string(e.what()),
                "scene.prm:4: Time/Critical fraction = 0.3: Dt = 0.3 x the critical step; the "
                "measured error map (README, Time step; linear law, NDAMP 0) gives a rebound "
                "restitution up to " +
                    format_like_the_app(100.0 * a.restitution_error) +
                    " % off (an elastic gas at this fraction gains " +
                    format_like_the_app(100.0 * a.gas_drift) +
                    " % of its energy per 1e5 steps): this step creates energy; valid: Critical "
                    "fraction <= " +
                    format_like_the_app(a.largest_accurate_fraction) +
                    " (rebound error <= 1 %, no energy created), or Allow unstable fraction = "
                    "true");
    }
}

// The same with `Allow unstable fraction = true`: built, with the warning.
TEST(TimeStepPolicy, AllowUnstableFractionRunsWithAWarning)
{
  const app::BuiltScene b = build(bouncing(0.9, 0.0, "  set Allow unstable fraction = true\n"));
  ASSERT_EQ(b.warnings.size(), 1u);
  EXPECT_NE(b.warnings[0].find("this step creates energy; run anyway (Allow unstable fraction = "
                               "true)"),
            std::string::npos)
      << b.warnings[0];
}

// NDAMP 0.3 at f = 0.3: accurate to 4.5 % only (measured), dissipative: a warning with the figure.
// At the default 0.1 (0.51 %) no warning.
TEST(TimeStepPolicy, InaccurateFractionWarnsWithTheMeasuredFigure)
{
  const dem::FractionAccuracy a =
      dem::fraction_accuracy(dem::NormalModel::linear_lsdyna, 0.3, 0.3);
  ASSERT_FALSE(a.creates_energy);
  ASSERT_GT(a.restitution_error, 0.01);
  const app::BuiltScene b = build(bouncing(0.3, 0.3));
  ASSERT_EQ(b.warnings.size(), 1u);
  EXPECT_EQ(b.warnings[0],
            "Dt = 0.3 x the critical step; the measured error map (README, Time step; linear "
            "law, NDAMP 0.3) gives a rebound restitution up to " +
                format_like_the_app(100.0 * a.restitution_error) +
                " % off; below 1 % needs Critical fraction <= " +
                format_like_the_app(a.largest_accurate_fraction));
  EXPECT_TRUE(build(bouncing(0.1, 0.3)).warnings.empty());
}

// The energy watchdog: lightly damped rebounds (NDAMP 0.1) at f = 0.9 (allowed) gain energy, and
// with `Stop on energy drift = true` the run ends like a blow-up, naming the time, the drift and
// the time step as the likely cause; at f = 0.05 the same run, undamped, ends normally with no
// warning. (The run that fires was undamped at f = 0.9 until the boundary spring weight became
// exact for an isolated contact: such a rebound now keeps its energy to round-off at any
// ωΔt < 2 — tests/dem/test_normal_impact_linear.cpp, test_conservation.cpp — and ran on until
// its 0.56-radius steps were stopped as a tunnelling risk. With NDAMP 0.1 the predicted-velocity
// dashpot near its stability limit still creates energy: +18.8 % of the energy put in by
// t = 1.12 s, measured.)
TEST(TimeStepPolicy, EnergyWatchdogFiresOnAnUnstableRunOnly)
{
  const fs::path dir = fresh_directory("watchdog");
  app::RunOptions o;
  o.progress = app::ProgressMode::never;
  double stopped_at = 0.0;
  {
    std::ofstream(dir / "bad.prm") << bouncing(
        0.9, 0.1, "  set Allow unstable fraction = true\n  set Stop on energy drift = true\n");
    app::SourceMap source;
    o.output_directory = dir / "bad";
    std::ostringstream log;
    const app::RunResult r = app::run_scene(app::read_scene_file(dir / "bad.prm", &source),
                                            dir / "bad.prm", &source, o, log);
    ASSERT_EQ(r.status, app::RunResult::Status::blew_up) << log.str();
    EXPECT_NE(r.message.find("energy drift: at t = "), std::string::npos) << r.message;
    EXPECT_NE(r.message.find("the energy balance has drifted by"), std::string::npos)
        << r.message;
    EXPECT_NE(r.message.find("likely cause: the time step, 0.9 x the critical step"),
              std::string::npos)
        << r.message;
    EXPECT_NE(r.message.find("no checkpoint was written before it"), std::string::npos)
        << r.message;
    EXPECT_LT(r.time, 5.0);
    stopped_at = r.time;
  }
  {
    // without Stop on energy drift: one warning in the log, and the run goes on (until the
    // growing rebounds overlap the walls by half a radius: a blow-up of its own)
    std::ofstream(dir / "warn.prm")
        << bouncing(0.9, 0.1, "  set Allow unstable fraction = true\n");
    app::SourceMap source;
    o.output_directory = dir / "warn";
    std::ostringstream log;
    const app::RunResult r = app::run_scene(app::read_scene_file(dir / "warn.prm", &source),
                                            dir / "warn.prm", &source, o, log);
    EXPECT_GT(r.time, stopped_at) << r.message;
    const std::string l = log.str();
    const auto first = l.find("demfem: warning: energy drift: at t = ");
    EXPECT_NE(first, std::string::npos) << l;
    EXPECT_EQ(l.find("energy drift:", first + 40), std::string::npos) << "warned twice:\n" << l;
  }
  {
    std::ofstream(dir / "good.prm") << bouncing(0.05, 0.0, "  set Stop on energy drift = true\n");
    app::SourceMap source;
    o.output_directory = dir / "good";
    std::ostringstream log;
    const app::RunResult r = app::run_scene(app::read_scene_file(dir / "good.prm", &source),
                                            dir / "good.prm", &source, o, log);
    EXPECT_EQ(r.status, app::RunResult::Status::finished) << r.message;
    EXPECT_EQ(log.str().find("warning"), std::string::npos) << log.str();
  }
  fs::remove_all(dir);
}

// `demfem import`: without *CONTROL_TIMESTEP the fraction is the accurate one for the deck's
// NDAMP (at most 0.1), never LS-DYNA's 0.9, with a warning; a TSSFAC is carried over as the
// Critical fraction, with the map's figures when they exceed 1 %.
TEST(TimeStepPolicy, ImportMapsTssfacExplicitly)
{
  const fs::path deck =
      fs::path(__FILE__).parent_path().parent_path().parent_path() / "examples" /
      "02_keyword_deck" / "drop_test.k";
  std::ifstream in(deck);
  std::ostringstream all;
  all << in.rdbuf();
  const std::string text = all.str();
  const auto begin = text.find("*CONTROL_TIMESTEP");
  ASSERT_NE(begin, std::string::npos);
  const auto end = text.find("\n*", begin + 1);
  const std::string without = text.substr(0, begin) + text.substr(end + 1);
  {
    std::istringstream s(without);
    const app::KeywordImport imported = app::import_keyword_deck(s, "deck.k");
    const double ndamp = 0.7; // the deck's *CONTROL_DISCRETE_ELEMENT NDAMP
    const dem::FractionAccuracy a =
        dem::fraction_accuracy(dem::NormalModel::linear_lsdyna, ndamp, 0.1);
    EXPECT_EQ(imported.scene.time.fraction, std::min(0.1, a.largest_accurate_fraction));
    EXPECT_LE(
        dem::fraction_accuracy(dem::NormalModel::linear_lsdyna, ndamp, imported.scene.time.fraction)
            .restitution_error,
        0.01);
    bool warned = false;
    for (const std::string &w : imported.warnings)
      warned = warned || w.find("deck.k: the deck has no *CONTROL_TIMESTEP: LS-DYNA would take "
                                "TSSFAC = 0.9") != std::string::npos;
    EXPECT_TRUE(warned);
  }
  {
    std::string with = text;
    const auto card = with.find("0.05", begin); // TSSFAC of the example deck
    ASSERT_NE(card, std::string::npos);
    with.replace(card, 4, "0.50");
    std::istringstream s(with);
    const app::KeywordImport imported = app::import_keyword_deck(s, "deck.k");
    EXPECT_EQ(imported.scene.time.fraction, 0.5);
    bool warned = false;
    for (const std::string &w : imported.warnings)
      warned = warned || w.find("*CONTROL_TIMESTEP TSSFAC = 0.5 becomes Critical fraction = 0.5 "
                                "of demfem's critical step") != std::string::npos;
    EXPECT_TRUE(warned);
  }
}
