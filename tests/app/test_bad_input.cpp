// The bad-input table: each wrong scene is refused with a message that names the file, the line,
// the entry, the value and the valid range (as far as they apply), before any output is
// written. Each case states the pieces of the message it expects.

#include <app/input_error.h>
#include <app/keyword_deck.h>
#include <app/output.h>
#include <app/scene_builder.h>
#include <app/scene_file.h>

#include <dem/core/error.h>
#include <dem/system/checkpoint.h>
#include <dem/system/stepper.h>
#include <dem/system/system.h>

#include <gtest/gtest.h>

#include "common/run_demfem.h"
#include "common/unique_dir.h"

#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <system_error>
#include <utility>
#include <vector>

#include <sys/wait.h>
#include <unistd.h>


namespace
{
  /// Lines 1–6 of most cases: a material and a floor. Case text starts on line 7.
  const std::string base = "subsection Material 1\n"
                           "  set Name = rock\n"
                           "end\n"
                           "subsection Plane wall 1\n"
                           "  set Name = floor\n"
                           "end\n";

  /// An explicit list insertion; its Particles entry is its 4th line.
  std::string list(const std::string &particles, const std::string &material = "rock")
  {
    return "subsection Insertion 1\n  set Kind = list\n  set Material = " + material +
           "\n  set Particles = " + particles + "\nend\n";
  }
  const std::string two_particles = list("0 0 0.02 0.01; 0 0 0.05 0.01");

  struct Case
  {
    std::string name;
    std::string scene;                 ///< contents of the scene file
    std::vector<std::string> expected; ///< pieces of the message, "@" stands for the scene path
    std::string file_name = "scene.prm";
    std::vector<std::pair<std::string, std::string>> other_files = {};
  };

  std::vector<Case> table()
  {
    return {
        {"syntax error",
         "sett Title = x\n",
         {"@:1: syntax error: 'sett Title = x' is not a statement"}},
        {"set without =", "set Title x\n", {"@:1: syntax error: 'set Title x' has no '='"}},
        {"end without subsection", base + "end\n", {"@:7: 'end' without an open subsection"}},
        {"unclosed subsection",
         "subsection Contact\n  set NDAMP = 0.5\n",
         {"@:1: Contact: subsection is never closed with 'end'"}},
        {"unknown top-level entry",
         "set Tittle = x\n",
         {"@:1: Tittle = x: unknown entry; valid: ", "Title"}},
        {"unknown entry in a section",
         "subsection Contact\n  set DAMP = 0.5\nend\n",
         {"@:2: Contact/DAMP = 0.5: unknown entry in this section; valid: ", "NDAMP"}},
        {"unknown section",
         "subsection Contacts\nend\n",
         {"@:1: Contacts: unknown section; valid: ", "Contact"}},
        {"unknown numbered section",
         "subsection Sphere 1\nend\n",
         {"@:1: Sphere 1: unknown section", "Material N"}},
        {"wrong type",
         "subsection Contact\n  set NDAMP = abc\nend\n",
         {"@:2: Contact/NDAMP = abc: not a finite number; valid: 0 <= NDAMP <= 1"}},
        {"NDAMP above 1",
         "subsection Contact\n  set NDAMP = 1.5\nend\n",
         {"@:2: Contact/NDAMP = 1.5: out of range; valid: 0 <= NDAMP <= 1"}},
        {"NORMK zero",
         "subsection Contact\n  set NORMK = 0\nend\n",
         {"@:2: Contact/NORMK = 0: out of range; valid: NORMK != 0"}},
        {"SHEARK zero",
         "subsection Contact\n  set SHEARK = 0\nend\n",
         {"@:2: Contact/SHEARK = 0: out of range; valid: 0 < SHEARK <= 1"}},
        {"negative friction on a wall",
         "subsection Plane wall 1\n  subsection Coupling\n    set FRIC = -0.1\n  end\nend\n",
         {"@:3: Plane wall 1/Coupling/FRIC = -0.1: out of range; valid: 0 <= FRIC"}},
        {"Poisson ratio 0.5",
         "subsection Material 1\n  set Name = r\n  set Poisson ratio = 0.5\nend\n",
         {"@:3: Material 1/Poisson ratio = 0.5: out of range; valid: -1 < Poisson ratio < 0.5"}},
        {"negative Young modulus",
         "subsection Material 1\n  set Young modulus = -1\nend\n",
         {"@:2: Material 1/Young modulus = -1: out of range; valid: 0 < Young modulus"}},
        {"infinite density",
         "subsection Material 1\n  set Density = inf\nend\n",
         {"@:2: Material 1/Density = inf: not a finite number"}},
        {"unknown choice",
         "subsection Contact\n  set Normal law = hertzian\nend\n",
         {"@:2: Contact/Normal law = hertzian: not one of the choices; valid: one of "
          "linear_lsdyna|hertz"}},
        {"unknown rolling model",
         "subsection Contact\n  set Rolling model = spring\nend\n",
         {"@:2: Contact/Rolling model = spring: not one of the choices; valid: one of "
          "constant_torque|epsd"}},
        {"rolling damping ratio above 1",
         "subsection Contact\n  set Rolling damping ratio = 1.5\nend\n",
         {"@:2: Contact/Rolling damping ratio = 1.5: out of range; valid: 0 <= Rolling damping "
          "ratio <= 1"}},
        {"rolling damping ratio not a number",
         "subsection Contact\n  set Rolling damping ratio = high\nend\n",
         {"@:2: Contact/Rolling damping ratio = high: not a finite number; valid: 0 <= Rolling "
          "damping ratio <= 1"}},
        {"vector of two",
         "set Gravity = 0, -9.81\n",
         {"@:1: Gravity = 0, -9.81: not a vector of three finite numbers"}},
        {"zero normal",
         base.substr(0, base.size() - 4) + "  set Normal = 0, 0, 0\nend\n",
         {"@:6: Plane wall 1/Normal = 0, 0, 0: a zero vector has no direction"}},
        {"non-integer seed",
         "set Random seed = 1.5\n",
         {"@:1: Random seed = 1.5: not an integer; valid: 0 <= Random seed <= 2147483647"}},
        {"CAP on without a surface tension",
         "subsection Contact\n  set CAP = 1\n  set CAPVOL = 0.01\nend\n",
         {"Contact/GAMMA = 0: CAP = 1 needs a surface tension", "valid: GAMMA > 0 [N/m]"}},
        {"CAP on with a flooded bridge",
         "subsection Contact\n  set CAP = 1\n  set GAMMA = 0.07\n  set CAPVOL = 0.5\nend\n",
         {"@:4: Contact/CAPVOL = 0.5: CAP = 1 needs a bridge volume within the pendular regime",
          "valid: 0 < CAPVOL <= 0.1"}},
        {"CAP on at 90 degrees",
         "subsection Contact\n  set CAP = 1\n  set GAMMA = 0.07\n  set CAPVOL = 0.01\n"
         "  set CAPANG = 90\nend\n",
         {"@:5: Contact/CAPANG = 90: a contact angle of 90 degrees gives no capillary force",
          "valid: 0 <= CAPANG < 90"}},
        {"CAPANG above 90",
         "subsection Contact\n  set CAPANG = 120\nend\n",
         {"@:2: Contact/CAPANG = 120: out of range; valid: 0 <= CAPANG <= 90"}},
        {"entry set twice",
         "subsection Contact\n  set NDAMP = 0.5\n  set NDAMP = 0.6\nend\n",
         {"@:3: Contact/NDAMP = 0.6: set a second time (first on line 2)"}},
        {"gap in numbering",
         base + "subsection Material 3\n  set Name = sand\nend\n",
         {"@:7: Material 3: 'Material 2' is missing"}},
        {"duplicate material name",
         base + "subsection Material 2\n  set Name = rock\nend\n",
         {"@:8: Material 2/Name = rock: a second material of this name; valid: unique names"}},
        {"undefined material",
         base + list("0 0 0.02 0.01", "granite"),
         {"@:9: Insertion 1/Material = granite: no material of this name; valid: rock"}},
        {"negative radius",
         base + list("0 0 0.02 -0.01"),
         {"@:10: Insertion 1/Particles = 0 0 0.02 -0.01: particle 1 has radius -0.01 (must be > "
          "0)"}},
        {"particle row of 5 numbers",
         base + list("0 0 0.02 0.01 1"),
         {"@:10: Insertion 1/Particles", "particle 1 has 5 numbers"}},
        {"overlapping inserted particles",
         base + list("0 0 0.02 0.01; 0 0 0.025 0.01"),
         {"@:10: Insertion 1/Particles: particle 2 at (0, 0, 0.025) overlaps particle 1 of this "
          "insertion by 0.015 m",
          "valid: particles that do not overlap"}},
        {"particle inside the floor",
         base + list("0 0 0.005 0.01"),
         {"@:10: Insertion 1/Particles: particle 1 at (0, 0, 0.005) with radius 0.01 overlaps wall "
          "'floor'"}},
        {"no particles", base, {"@: the scene has no particles"}},
        {"time step above the limit",
         base + "subsection Time\n  set Time step kind = absolute\n  set Time step = 1\nend\n" +
             two_particles,
         {"@:9: Time/Time step = 1: above the critical time step", "valid: Time step <= "}},
        {"absolute time step missing",
         base + "subsection Time\n  set Time step kind = absolute\nend\n" + two_particles,
         {"@:7: Time/Time step = 0: Time step kind = absolute needs a step; valid: Time step > 0"}},
        {"lattice spacing below a diameter",
         base + "subsection Insertion 1\n  set Material = rock\n  set Lattice origin = 0, 0, 0.1\n"
                "  set Lattice spacing = 0.01, 0.01, 0.01\n  set Lattice counts = 2, 2, 2\n"
                "  subsection Size distribution\n    set Radius = 0.01\n  end\nend\n",
         {"@:10: Insertion 1/Lattice spacing = (0.01, 0.01, 0.01): below the largest diameter 0.02",
          "valid: each spacing >= 0.02"}},
        {"fill box upside down",
         base + "subsection Insertion 1\n  set Kind = fill_box\n  set Material = rock\n  set Count "
                "= 5\n"
                "  set Box min = 0, 0, 1\n  set Box max = 1, 1, 0.5\nend\n",
         {"@:12: Insertion 1/Box max = 1, 1, 0.5: not above Box min = 0, 0, 1"}},
        {"fill that cannot reach its count",
         base + "subsection Insertion 1\n  set Kind = fill_box\n  set Material = rock\n  set Count "
                "= 100\n"
                "  set Box min = 0, 0, 0.1\n  set Box max = 0.05, 0.05, 0.15\n"
                "  subsection Size distribution\n    set Radius = 0.01\n  end\nend\n",
         {"@:10: Insertion 1/Count = 100: the random fill stopped at ",
          "failed placements in a row"}},
        {"sieve fractions not summing to 1",
         base +
             "subsection Insertion 1\n  set Kind = fill_box\n  set Material = rock\n  set Count = "
             "5\n"
             "  set Box min = 0, 0, 0.1\n  set Box max = 1, 1, 1\n  subsection Size distribution\n"
             "    set Kind = sieve\n    set Sieve table = 0.001 0.002 0.5; 0.002 0.003 0.3\n  "
             "end\nend\n",
         {"@:15: Insertion 1/Size distribution/Sieve table", "the mass fractions sum to 0.8"}},
        {"normal mean outside its bounds",
         base +
             "subsection Insertion 1\n  set Kind = fill_box\n  set Material = rock\n  set Count = "
             "5\n"
             "  set Box min = 0, 0, 0.1\n  set Box max = 1, 1, 1\n  subsection Size distribution\n"
             "    set Kind = normal\n    set Min radius = 0.01\n    set Max radius = 0.02\n"
             "    set Std dev = 0.001\n    set Mean radius = 0.03\n  end\nend\n",
         {"@:18: Insertion 1/Size distribution/Mean radius = 0.03: outside the truncation bounds"}},
        {"an entry of another size Kind (ignored otherwise: the default Radius would be used)",
         base +
             "subsection Insertion 1\n  set Kind = fill_box\n  set Material = rock\n  set Count = "
             "5\n"
             "  set Box min = 0, 0, 0.1\n  set Box max = 1, 1, 1\n  subsection Size distribution\n"
             "    set Kind = fixed\n    set Mean radius = 0.001\n  end\nend\n",
         {"@:15: Insertion 1/Size distribution/Mean radius = 0.001: only Kind = normal reads this "
          "entry, and Insertion 1/Size distribution/Kind is fixed (given on line 14): it would be "
          "ignored; valid: remove it, or Insertion 1/Size distribution/Kind = normal"}},
        {"an entry of another size Kind, the Kind left at its default",
         base +
             "subsection Insertion 1\n  set Kind = fill_box\n  set Material = rock\n  set Count = "
             "5\n"
             "  set Box min = 0, 0, 0.1\n  set Box max = 1, 1, 1\n  subsection Size distribution\n"
             "    set Median radius = 0.002\n  end\nend\n",
         {"@:14: Insertion 1/Size distribution/Median radius = 0.002: only Kind = log_normal",
          "Kind is fixed (given by default): it would be ignored"}},
        {"a lattice entry in a list insertion",
         base + "subsection Insertion 1\n  set Kind = list\n  set Material = rock\n"
                "  set Particles = 0 0 0.02 0.01\n  set Lattice counts = 2, 2, 2\nend\n",
         {"@:11: Insertion 1/Lattice counts = 2, 2, 2: only Kind = lattice reads this entry, and "
          "Insertion 1/Kind is list (given on line 8)"}},
        {"inlet below the floor",
         base +
             "subsection Insertion 1\n  set Kind = pour\n  set Material = rock\n"
             "  set Inlet centre = 0, 0, -0.1\n  set Inlet half u = 0.1\n  set Inlet half v = 0.1\n"
             "  set Rate = 100\n  set Stop time = 1\nend\n",
         {"@:10: Insertion 1/Inlet centre = (0, 0, -0.1): the inlet point (0, 0, -0.1) lies inside "
          "wall 'floor'"}},
        {"pour stopping before it starts",
         base + "subsection Insertion 1\n  set Kind = pour\n  set Material = rock\n"
                "  set Inlet half u = 0.1\n  set Inlet half v = 0.1\n  set Rate = 100\n"
                "  set Start time = 1\n  set Stop time = 0.5\nend\n",
         {"@:14: Insertion 1/Stop time = 0.5: not after Start time = 1; valid: Stop time > Start "
          "time"}},
        {"inlet edges parallel",
         base + "subsection Insertion 1\n  set Kind = pour\n  set Material = rock\n"
                "  set Inlet v = 2, 0, 0\n  set Inlet half u = 0.1\n  set Inlet half v = 0.1\n"
                "  set Rate = 100\n  set Stop time = 1\nend\n",
         {"@:10: Insertion 1/Inlet v = 2, 0, 0: parallel to Inlet u: the inlet has no area"}},
        {"a mass-flow entry in a region probe (ignored otherwise)",
         base + two_particles +
             "subsection Probe 1\n  set Name = p\n  set Kind = region\n  set End point = 1, 1, 1\n"
             "  set Thickness = 0.05\nend\n",
         {"@:16: Probe 1/Thickness = 0.05: only Kind = mass_flow reads this entry, and Probe 1/Kind "
          "is region (given on line 14): it would be ignored; valid: remove it, or Probe 1/Kind = "
          "mass_flow"}},
        {"an end point in a mass-flow probe (an entry of two other Kinds)",
         base + two_particles +
             "subsection Probe 1\n  set Name = p\n  set Kind = mass_flow\n  set End point = 1, 1, 1\n"
             "end\n",
         {"@:15: Probe 1/End point = 1, 1, 1: only Kind = sag or region reads this entry, and "
          "Probe 1/Kind is mass_flow (given on line 14): it would be ignored; valid: remove it, or "
          "Probe 1/Kind = sag or region"}},
        {"probe without ids",
         base + two_particles + "subsection Probe 1\n  set Name = p\nend\n",
         {"@:12: Probe 1/Ids: a probe of particles needs particle ids; valid: at least one id"}},
        {"Hertz wall without material",
         "subsection Contact\n  set Normal law = hertz\nend\n" + base,
         {"@:7: Plane wall 1/Material: a Hertz-Mindlin wall needs a material"}},
        {"missing CSV file",
         base + "subsection Insertion 1\n  set Kind = csv\n  set Material = rock\n  set CSV file = "
                "none.csv\nend\n",
         {"@:10: Insertion 1/CSV file = none.csv: cannot open", "valid: a readable CSV file"}},
        {"CSV row of words",
         base + "subsection Insertion 1\n  set Kind = csv\n  set Material = rock\n  set CSV file = "
                "p.csv\nend\n",
         {"p.csv:3: row = 0,0,zero,0.01: not a row of numbers; valid: x,y,z,r or x,y,z,r,vx,vy,vz"},
         "scene.prm",
         {{"p.csv", "x,y,z,r\n0,0,0.1,0.01\n0,0,zero,0.01\n"}}},
        {"CSV radius zero",
         base + "subsection Insertion 1\n  set Kind = csv\n  set Material = rock\n  set CSV file = "
                "p.csv\nend\n",
         {"p.csv:1: r = 0: non-positive radius; valid: r > 0"},
         "scene.prm",
         {{"p.csv", "0,0,0.1,0\n"}}},
        {"missing STL file",
         base + "subsection Mesh wall 1\n  set STL file = drum.stl\nend\n" + two_particles,
         {"@:8: Mesh wall 1/STL file = drum.stl: ", "valid: a readable STL file"}},
        {"JSON syntax error",
         "{\n  \"Title\": \"x\",\n  \"Contact\": { \"NDAMP\" 0.5 }\n}\n",
         {"@:3: JSON syntax error: expected ':'"},
         "scene.json"},
        {"JSON unknown entry",
         "{\n  \"Contact\": {\n    \"NDAMP\": 0.5,\n    \"NDAMPP\": 0.5\n  }\n}\n",
         {"@:4: Contact/NDAMPP = 0.5: unknown entry in this section"},
         "scene.json"},
        {"JSON value out of range",
         "{\n  \"Time\": { \"End time\": -1 }\n}\n",
         {"@:2: Time/End time = -1: out of range; valid: 0 < End time"},
         "scene.json"},
        {"wrong extension",
         "set Title = x\n",
         {"@: a scene file must end in .prm or .json"},
         "scene.txt"},
    };
  }

  /// Cases print as their name in test output.
  [[maybe_unused]] void PrintTo(const Case &c, std::ostream *os)
  {
    *os << c.name;
  }

  std::string replace_at(std::string text, const std::string &path)
  {
    for (std::size_t p; (p = text.find('@')) != std::string::npos;)
      text.replace(p, 1, path);
    return text;
  }
} // namespace

class BadInput : public testing::TestWithParam<Case>
{
};

TEST_P(BadInput, IsRefusedWithItsMessage)
{
  const Case &c = GetParam();
  const demfem_test::UniqueDir dir;
  const auto file = dir / c.file_name;
  std::ofstream(file) << c.scene;
  for (const auto &[name, content] : c.other_files)
    std::ofstream(dir / name) << content;
  try
    {
      app::SourceMap source;
      const app::Scene scene = app::read_scene_file(file, &source);
      app::build_scene(scene, file, &source);
      ADD_FAILURE() << "accepted: " << c.name;
    }
  catch (const app::InputError &e)
    {
      for (const std::string &piece : c.expected)
        EXPECT_NE(std::string(e.what()).find(replace_at(piece, file.string())), std::string::npos)
            << "case '" << c.name << "'\n  message: " << e.what()
            << "\n  expected: " << replace_at(piece, file.string());
    }
}

INSTANTIATE_TEST_SUITE_P(Table, BadInput, testing::ValuesIn(table()),
                         [](const testing::TestParamInfo<Case> &info) {
                           std::string n = info.param.name;
                           for (char &ch : n)
                             if (!std::isalnum(static_cast<unsigned char>(ch)))
                               ch = '_';
                           return n;
                         });

TEST(BadInputTable, HasAtLeastThirtyCases)
{
  EXPECT_GE(table().size(), 30u);
}

TEST(BadInput, MissingSceneFile)
{
  try
    {
      app::read_scene_file("/nonexistent/scene.prm");
      FAIL();
    }
  catch (const app::InputError &e)
    {
      EXPECT_STREQ(e.what(), "/nonexistent/scene.prm: no such file");
    }
}

// ---------------------------------------------------------------------------------------------
// Inputs that ran silently wrong or were refused vaguely (issue 12 §5). Each test checks the whole
// message; "@" stands for the scene file's path.

namespace
{
  /// Reads and builds `scene` (written with `other_files` into a directory of its own); returns
  /// the refusal's whole message with the scene path replaced by "@", or "accepted".
  std::string refusal(const std::string &scene,
                      const std::vector<std::pair<std::string, std::string>> &other_files = {},
                      app::BuiltScene *built = nullptr)
  {
    const demfem_test::UniqueDir dir;
    const auto file = dir / "scene.prm";
    std::ofstream(file) << scene;
    for (const auto &[name, content] : other_files)
      std::ofstream(dir / name, std::ios::binary) << content;
    try
      {
        app::SourceMap source;
        app::BuiltScene b = app::build_scene(app::read_scene_file(file, &source), file, &source);
        if (built)
          *built = std::move(b);
        return "accepted";
      }
    catch (const app::InputError &e)
      {
        std::string m = e.what();
        for (std::size_t p; (p = m.find(file.string())) != std::string::npos;)
          m.replace(p, file.string().size(), "@");
        return m;
      }
  }
} // namespace

// An End time whose step count passes 2^53 overflowed the step counter: 0 steps, exit 0.
TEST(SilentlyWrong, EndTimeBeyondTheStepCounter)
{
  const std::string time = "subsection Time\n  set End time = 1e30\n  set Time step kind = "
                           "absolute\n  set Time step = 1e-6\nend\n";
  EXPECT_EQ(refusal(base + time + two_particles),
            "@:8: Time/End time = 1e+30: is 1e+36 steps of 1e-06 s, more than 2^53 = 9.0072e+15 "
            "(the most a run counts exactly); valid: 0 < End time <= 9.0072e+09 s");
  // the largest accepted End time is accepted
  const std::string longest = "subsection Time\n  set End time = 9e9\n  set Time step kind = "
                              "absolute\n  set Time step = 1e-6\nend\n";
  EXPECT_EQ(refusal(base + longest + two_particles), "accepted");
}

// Merge tolerance is in metres: an STL in millimetres (Scale = 1e-3) whose two facets miss each
// other's corner by 0.01 mm = 1e-5 m shares the node with a tolerance of 1e-4 m (4 nodes), not
// with 1e-6 m (5 nodes). It was applied in file units: 1e-4 mm kept the seam open.
TEST(SilentlyWrong, MergeToleranceIsInMetres)
{
  const std::string stl = "solid strip\n"
                          "facet normal 0 0 1\n outer loop\n  vertex 0 0 0\n  vertex 1000 0 0\n"
                          "  vertex 0 1000 0\n endloop\nendfacet\n"
                          "facet normal 0 0 1\n outer loop\n  vertex 1000.01 0 0\n"
                          "  vertex 1000 1000 0\n  vertex 0 1000 0\n endloop\nendfacet\n"
                          "endsolid strip\n";
  const auto mesh = [&](const std::string &tolerance) {
    return "subsection Mesh wall 1\n  set STL file = strip.stl\n  set Scale = 0.001\n"
           "  set Translation = 0, 0, -1\n  set Merge tolerance = " +
           tolerance + "\nend\n";
  };
  app::BuiltScene built;
  ASSERT_EQ(refusal(base + mesh("1e-4") + two_particles, {{"strip.stl", stl}}, &built),
            "accepted");
  EXPECT_EQ(built.system.walls.meshes.at(0).node_position.size(), 4u);
  ASSERT_EQ(refusal(base + mesh("1e-6") + two_particles, {{"strip.stl", stl}}, &built),
            "accepted");
  EXPECT_EQ(built.system.walls.meshes.at(0).node_position.size(), 5u);
}

// A contact whose stiffness or mass over- or underflows said "time step = 0 is outside its valid
// range" without an entry; a contact too soft to carry a sphere's weight passed `check`.
TEST(SilentlyWrong, DegenerateContactNamesItsEntry)
{
  const std::string floor = "subsection Plane wall 1\n  set Name = floor\nend\n";
  const auto material = [&](const std::string &e) {
    return "subsection Material 1\n  set Name = rock\n  set Young modulus = " + e + "\nend\n";
  };
  const std::string overflow_range =
      "valid: a Young modulus and density whose contact stiffness and mass are finite and "
      "non-zero";
  EXPECT_EQ(refusal(material("1e308") + floor + two_particles),
            "@:3: Material 1/Young modulus = 1e+308: makes the contact degenerate: the critical "
            "time step of material 'rock' at r = 0.01 m is 0 s (its stiffness or mass over- or "
            "underflows a double); " +
                overflow_range);
  EXPECT_EQ(refusal(material("1e-300") + floor + two_particles),
            "@:3: Material 1/Young modulus = 1e-300: makes the contact degenerate: the critical "
            "time step of material 'rock' at r = 0.01 m cannot be computed (its stiffness or "
            "mass over- or underflows a double); " +
                overflow_range);
  // a radius too small for its coordinates is refused at its entry
  EXPECT_EQ(refusal(base + list("0 0 0.02 1e-300; 0 0 0.05 0.01")),
            "@:10: Insertion 1/Particles: particle 1 at (0, 0, 0.02) with radius 1e-300 m: its "
            "coordinates cannot resolve its radius (their round-off, |x| 2^-52, exceeds 1e-7 of "
            "the radius); valid: |x|, |y|, |z| <= 2^52 * 1e-7 * radius = 4.5036e-292 m: a "
            "position nearer the origin, or a larger radius");
  // E = 1 Pa (a unit slip): the floor's contact cannot carry a sphere's weight
  EXPECT_EQ(refusal(material("1") + floor + two_particles),
            "@:3: Material 1/Young modulus = 1: too soft to carry the particles' own weight: a "
            "sphere of r = 0.01 m weighs 0.10273 N, its contact with a wall holds 3.33333e-07 N "
            "at the blow-up overlap 0.5 r; valid: Young modulus >= 308190 Pa, or Contact/NORMK "
            ">= 3081.9");
}

// A particle at x = 1e200 m ran (with a signed overflow in the insertion grid): far outside the
// domain where its coordinates resolve its radius.
TEST(SilentlyWrong, ParticleFarOutside)
{
  EXPECT_EQ(refusal(base + list("1e200 0 0.02 0.01")),
            "@:10: Insertion 1/Particles: particle 1 at (1e+200, 0, 0.02) with radius 0.01 m: its "
            "coordinates cannot resolve its radius (their round-off, |x| 2^-52, exceeds 1e-7 of "
            "the radius); valid: |x|, |y|, |z| <= 2^52 * 1e-7 * radius = 4.5036e+06 m: a "
            "position nearer the origin, or a larger radius");
}

// A lattice of 1e15 spheres ended in std::bad_alloc: refused with the memory estimate.
TEST(SilentlyWrong, LatticeLargerThanTheMemory)
{
  const std::string lattice = "subsection Insertion 1\n  set Kind = lattice\n"
                              "  set Material = rock\n  set Lattice origin = 0, 0, 1\n"
                              "  set Lattice spacing = 1, 1, 1\n"
                              "  set Lattice counts = 100000, 100000, 100000\nend\n";
  const double memory = double(::sysconf(_SC_PHYS_PAGES)) * double(::sysconf(_SC_PAGESIZE));
  char have[64], most[64];
  std::snprintf(have, sizeof have, "%.3g GB", memory / 1e9);
  std::snprintf(most, sizeof most, "%.6g", std::floor(memory / 1160));
  EXPECT_EQ(refusal(base + lattice),
            "@:12: Insertion 1/Lattice counts = 100000, 100000, 100000: 1e+15 particles need "
            "about 1.16e+09 GB of memory (1160 bytes per particle), more than the " +
                std::string(have) + " of this machine; valid: at most " + most +
                " particles here");
}

// A probe of an id no particle has wrote an empty CSV.
TEST(SilentlyWrong, ProbeOfAMissingParticle)
{
  EXPECT_EQ(refusal(base + two_particles + "subsection Probe 1\n  set Name = p\n"
                                           "  set Ids = 0, 5\nend\n"),
            "@:14: Probe 1/Ids = 5: no particle has this id: the scene inserts 2 particles and "
            "no pour; valid: ids 0 ... 1");
}

// A UTF-8 byte-order mark (as Windows editors write it) was an invisible "syntax error"; it is
// skipped, in scene files and keyword decks.
TEST(SilentlyWrong, ByteOrderMarkIsSkipped)
{
  EXPECT_EQ(refusal("\xEF\xBB\xBF" + base + two_particles), "accepted");
  const auto deck_file = std::filesystem::path(__FILE__).parent_path().parent_path().parent_path() /
                         "examples" / "02_keyword_deck" / "drop_test.k";
  std::ifstream f(deck_file);
  std::stringstream deck;
  deck << "\xEF\xBB\xBF" << f.rdbuf();
  EXPECT_EQ(app::compare(app::import_keyword_deck(deck, "bom.k").scene,
                         app::import_keyword_deck(deck_file).scene),
            "");
}

// A write that fails leaves no `.tmp` file behind (here the rename onto a directory fails).
TEST(SilentlyWrong, FailedWriteLeavesNoTemporary)
{
  const demfem_test::UniqueDir dir;
  std::filesystem::create_directories(dir / "target" / "inside");
  const std::string target = (dir / "target").string();
  try
    {
      app::write_file_atomically(target, "data");
      ADD_FAILURE() << "the write onto a directory succeeded";
    }
  catch (const std::runtime_error &e)
    {
      EXPECT_EQ(std::string(e.what()),
                "cannot rename '" + target + ".tmp' to '" + target + "': " +
                    std::error_code(EISDIR, std::generic_category()).message());
    }
  EXPECT_FALSE(std::filesystem::exists(target + ".tmp"));
}

using demfem_test::demfem;

// A checkpoint of another scene said "another scene" and listed counts that were identical: it
// names the entry that differs, both values, the scene and the checkpoint file; exit status 1.
TEST(SilentlyWrong, CheckpointOfAnotherSceneNamesTheEntry)
{
  const demfem_test::UniqueDir dir;
  const std::string time = "subsection Time\n  set End time = 1e-3\nend\n";
  const auto scene = [&](const std::string &name, const std::string &fric) {
    const auto file = dir / name;
    std::ofstream(file) << base + two_particles + time + "subsection Contact\n  set FRIC = " +
                               fric + "\nend\n";
    return file.string();
  };
  const std::string a = scene("a.prm", "0.3"), b = scene("b.prm", "0.5");
  const std::string checkpoint = (dir / "a" / "checkpoint.bin").string();
  std::string err;
  ASSERT_EQ(demfem("run " + a + " --quiet --output-dir " + (dir / "a").string(), err), 0) << err;
  ASSERT_TRUE(std::filesystem::exists(checkpoint));
  EXPECT_EQ(demfem("run " + b + " --quiet --restart " + checkpoint + " --output-dir " +
                       (dir / "b").string(),
                   err),
            1);
  EXPECT_EQ(err, "demfem: error: cannot restart " + b + ": checkpoint '" + checkpoint +
                     "': written for another scene: Contact/FRIC: checkpoint 0.3, scene 0.5\n");
  // its own scene restarts from it
  EXPECT_EQ(demfem("run " + a + " --quiet --restart " + checkpoint + " --output-dir " +
                       (dir / "a2").string(),
                   err),
            0)
      << err;
}

// An output interval beyond the run's steps (1e30 s, 1e300 s) converted to step 0: every chunk of
// steps was empty and `demfem run` hung (SIGTERM included). Such an event never happens now: the
// run ends, with the diagnostics rows of t = 0 and of the end only.
TEST(SilentlyWrong, HugeOutputIntervalDoesNotHang)
{
  const demfem_test::UniqueDir dir;
  const auto file = dir / "scene.prm";
  std::ofstream(file) << base + two_particles +
                             "subsection Time\n  set End time = 1e-3\nend\n"
                             "subsection Output\n  set Diagnostics interval = 1e30\n"
                             "  set VTU interval = 1e300\nend\n";
  std::string err;
  EXPECT_EQ(demfem("run " + file.string() + " --quiet --output-dir " + (dir / "o").string(), err),
            0)
      << err;
  std::ifstream csv(dir / "o" / "diagnostics.csv");
  std::string line;
  int rows = 0;
  while (std::getline(csv, line))
    ++rows;
  EXPECT_EQ(rows, 3); // the header, t = 0 and the end
}

// A checkpoint whose rename fails (its target is a directory) leaves no `.tmp` file behind, and
// says which file and why.
TEST(SilentlyWrong, FailedCheckpointWriteLeavesNoTemporary)
{
  const demfem_test::UniqueDir dir;
  std::filesystem::create_directories(dir / "checkpoint.bin" / "inside");
  const std::string target = (dir / "checkpoint.bin").string();
  dem::System s;
  s.add_material({"rock", 1e7, 0.3, 2600.0});
  s.add_particle(dem::Vec3(0, 0, 0), 0.01, 0);
  auto stepper = dem::make_stepper(s, {.time_step_fraction = 0.1});
  try
    {
      dem::write_checkpoint(target, s, *stepper);
      ADD_FAILURE() << "the checkpoint was written onto a directory";
    }
  catch (const dem::CheckpointError &e)
    {
      EXPECT_EQ(e.reason(), dem::CheckpointError::Reason::io_error);
      EXPECT_EQ(std::string(e.what()),
                "checkpoint '" + target + "': input/output error: cannot rename '" + target +
                    ".tmp' to it: " + std::error_code(EISDIR, std::generic_category()).message());
    }
  EXPECT_FALSE(std::filesystem::exists(target + ".tmp"));
  EXPECT_TRUE(std::filesystem::is_directory(target)); // what was there is left alone
}

// `demfem import x.k -o x.k` overwrote the deck with the scene.
TEST(SilentlyWrong, ImportDoesNotOverwriteTheDeck)
{
  const demfem_test::UniqueDir dir;
  const auto deck = dir / "x.k";
  std::filesystem::copy_file(std::filesystem::path(__FILE__).parent_path().parent_path()
                                 .parent_path() / "examples" / "02_keyword_deck" / "drop_test.k",
                             deck);
  const auto before = std::filesystem::file_size(deck);
  std::string err;
  EXPECT_EQ(demfem("import " + deck.string() + " -o " + deck.string(), err), 1);
  EXPECT_EQ(err, "demfem: error: " + deck.string() + ": -o = " + deck.string() +
                     ": the imported scene is written as a .prm scene file; valid: -o "
                     "<scene>.prm or -o -\n");
  EXPECT_EQ(std::filesystem::file_size(deck), before);
  // a .json name got .prm text, which the JSON reader then refused
  EXPECT_EQ(demfem("import " + deck.string() + " -o " + (dir / "x.json").string(), err), 1);
  EXPECT_FALSE(std::filesystem::exists(dir / "x.json"));
  EXPECT_EQ(demfem("import " + deck.string() + " -o " + (dir / "x.prm").string(), err), 0) << err;
  EXPECT_TRUE(std::filesystem::exists(dir / "x.prm"));
}

// A non-finite blow-up whose position and velocity are still finite (the displacement since the
// neighbour build overflows) named "particle 0 at (0 0 0)", placeholders: it names the culprit.
TEST(SilentlyWrong, NonFiniteReportNamesTheCulprit)
{
  dem::System s;
  s.add_material({"steel", 2e11, 0.3, 7800.0});
  s.add_particle(dem::Vec3(0, 0, 0), 0.01, 0);
  s.add_particle(dem::Vec3(0.5, 0, 0), 0.01, 0);
  const dem::Index culprit = s.add_particle(dem::Vec3(1, 0, 0), 0.01, 0, dem::Vec3(1e160, 0, 0));
  auto stepper = dem::make_stepper(s, {.time_step_fraction = 0.1});
  try
    {
      stepper->step(3);
      ADD_FAILURE() << "no blow-up";
    }
  catch (const dem::BlowUp &e)
    {
      std::printf("  %s\n", e.what());
      EXPECT_EQ(e.report().particle, s.particles.id[culprit]);
      EXPECT_EQ(e.report().position, s.particles.position[culprit]);
      EXPECT_NE(e.report().position, dem::Vec3::Zero());
      // the whole message: its head names the culprit, its cause the overflow (the figures
      // between them are the culprit's state, checked above)
      EXPECT_EQ(std::string(e.what()).rfind("blow-up at t = 0 s: particle " +
                                                std::to_string(s.particles.id[culprit]) +
                                                " has a non-finite position or velocity "
                                                "(NaN/Inf); position (",
                                            0),
                0u)
          << e.what();
      EXPECT_EQ(e.report().cause,
                "its displacement since the last neighbour-list build (from 1 0 0) overflows "
                "although position and velocity are finite: a coordinate beyond ~1e154 m; keep "
                "the scene within a sane domain");
      EXPECT_EQ(std::string(e.what()), e.report().message());
    }
}

// A big sphere resting on a small one crushes the small contact: the blow-up said "the approach
// speed is too high"; it now names the static load and the NORMK that would carry it. Sphere of
// r = 0.2 m (2.6e3 kg/m^3, weight W = 855 N) on one of 0.01 m on the floor, NORMK = 0.01 with
// E = 1e7 Pa: K_n = NORMK k1 r1 k2 r2/(k1 r1 + k2 r2) = 794 N/m holds 3.97 N at 0.5 r_min, so
// NORMK >= 0.01 * 855 / 3.97 = 2.15 would carry it.
TEST(SilentlyWrong, CrushedContactNamesTheStaticLoad)
{
  dem::System s;
  s.add_material({"soft", 1e7, 0.3, 2600.0});
  s.contact.particle.normk = 0.01;
  s.contact.particle.ndamp = 0.7;
  s.gravity = dem::Vec3(0, 0, -9.81);
  auto floor = dem::PlaneWall::infinite(dem::Vec3::Zero(), dem::Vec3::UnitZ());
  floor.name = "floor";
  floor.coupling = s.contact.particle;
  s.walls.planes.push_back(floor);
  s.add_particle(dem::Vec3(0, 0, 0.01), 0.01, 0);
  s.add_particle(dem::Vec3(0, 0, 0.02 + 0.2), 0.2, 0);
  auto stepper = dem::make_stepper(s, {.time_step_fraction = 0.1, .max_overlap_fraction = 0.5});
  try
    {
      stepper->step(2000000);
      ADD_FAILURE() << "no blow-up";
    }
  catch (const dem::BlowUp &e)
    {
      std::printf("  %s\n", e.what());
      EXPECT_EQ(e.report().cause,
                "the static load on the contact, about 855 N (the weight of particle 1 over its "
                "1 contact(s)), exceeds the 3.97 N it holds at the blow-up overlap 0.5 r: "
                "crushed, not struck; NORMK >= 2.15 would carry it");
    }
}
