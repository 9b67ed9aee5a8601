// Scene files: a scene written as .prm reads back equal (every field, exact doubles), the
// .json syntax reads the same scene, compare() names the first difference, and
// --print-parameters documents every entry with its range.

#include <app/scene_file.h>

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>

namespace
{
  /// A scene with every field away from its default, and awkward doubles (1/3, 1e-300).
  app::Scene rich_scene()
  {
    app::Scene s;
    s.title = "every field set";
    s.materials.push_back({"rock", 5e9, 0.25, 2600.0, app::MassConvention::density});
    s.materials.push_back({"steel", 2.1e11, 0.3, 7850.0, app::MassConvention::volume});
    s.contact.normal = app::NormalLaw::hertz;
    s.contact.sign = app::ForceSign::tensile_allowed;
    s.contact.rolling_model = app::RollingModelSpec::epsd;
    s.contact.rolling_damping = 0.45;
    s.contact.control.particle = {0.7, 0.4, 0.41, 0.001, 0.01, 0.0029, 0.6};
    s.contact.control.mxnsc = 12;
    s.contact.control.gamma = 26.4;
    s.contact.control.capvol = 0.66;
    s.contact.control.capang = 10.0;
    app::PlaneSpec floor;
    floor.common.name = "floor";
    floor.common.material = "steel";
    floor.common.coupling = {0.5, 0.3, 0.6, 0.002, -1e5, 0.5, 0.7};
    floor.common.surface_velocity = {1.0 / 3.0, 0, 0};
    floor.kind = app::PlaneSpec::Kind::rectangle;
    floor.origin = {0, 0, -1e-300};
    floor.normal = {0, 0, 2};
    floor.half_extent_u = 0.5;
    floor.half_extent_v = 0.25;
    floor.servo.pressure = 1.0 / 3.0;
    floor.servo.mass = 2.5;
    floor.servo.damping = 0.75;
    floor.servo.area = 0.125;
    floor.servo.release_time = 1.5;
    floor.servo.release_velocity = {0, 1e-3, -1.0 / 7.0};
    floor.servo.release_ramp = 0.0625;
    s.planes.push_back(floor);
    app::PlaneSpec top; // a servo wall whose area is the cross-section of four planes
    top.common.name = "top";
    top.common.material = "steel";
    top.origin = {0, 0, 1};
    top.normal = {0, 0, -1};
    top.common.velocity = {0, 0, -0.25};
    top.servo.pressure = 1e5;
    top.servo.mass = 0.5;
    top.servo.area_walls = {1, 2, 1, 2};
    s.planes.push_back(top);
    app::CylinderSpec drum;
    drum.common.name = "drum";
    drum.common.material = "steel";
    drum.common.angular_velocity = {0, 0, 3.14159};
    drum.radius = 0.3;
    drum.side = app::CylinderSpec::Side::outside;
    s.cylinders.push_back(drum);
    app::MeshWallSpec hopper;
    hopper.common.material = "steel";
    hopper.stl_file = "hopper.stl";
    hopper.scale = 1e-3;
    hopper.translation = {0.1, 0.2, 0.3};
    hopper.merge_tolerance = 1e-9;
    s.meshes.push_back(hopper);
    s.gravity = {0.1, -0.2, -9.81};
    s.time = {2.5, app::TimeSpec::StepKind::absolute, 0.2, 1e-6, 1e-4, 2, 0.3};
    s.output = {"out dir", 0.1, 0.01, 0.5};
    s.seed = 4242;
    app::InsertionSpec list;
    list.name = "given";
    list.kind = app::InsertionSpec::Kind::list;
    list.material = "rock";
    list.particles = {{{0, 0, 0.1}, 0.01, {0, 0, -1}}, {{0.1, 0, 0.1}, 1.0 / 7.0, {}}};
    s.insertions.push_back(list);
    app::InsertionSpec pour;
    pour.kind = app::InsertionSpec::Kind::pour;
    pour.material = "steel";
    pour.size.kind = app::SizeDistribution::Kind::sieve;
    pour.size.sieve = {{0.001, 0.002, 0.25}, {0.002, 0.004, 0.75}};
    pour.inlet_centre = {0, 0, 1};
    pour.inlet_half_u = pour.inlet_half_v = 0.1;
    pour.rate_kind = app::InsertionSpec::RateKind::mass;
    pour.rate = 2.5;
    pour.stop_time = 1.0;
    pour.max_particles = 1000;
    pour.count = 17;
    pour.target = app::InsertionSpec::Target::solid_fraction;
    pour.solid_fraction = 0.3;
    s.insertions.push_back(pour);
    // (an entry of one Kind is written only for that Kind: the reader refuses it under another)
    app::InsertionSpec lattice;
    lattice.kind = app::InsertionSpec::Kind::lattice;
    lattice.material = "steel";
    lattice.n_x = 3;
    lattice.lattice_spacing = {0.03, 0.02, 0.02};
    s.insertions.push_back(lattice);
    s.coarse_graining = {2.0, "outlet diameter", 0.05};
    app::ProbeSpec watch;
    watch.name = "watch";
    watch.ids = {0, 1, 5};
    watch.every_n_steps = 10;
    s.probes.push_back(watch);
    app::ProbeSpec sag;
    sag.name = "sag";
    sag.kind = app::ProbeSpec::Kind::sag;
    sag.structure = "belt";
    sag.point = {0.5, -0.2, 0};
    sag.end_point = {0.5, 0.2, 0};
    sag.n_points = 9;
    s.probes.push_back(sag);
    app::ProbeSpec pose;
    pose.name = "pose";
    pose.kind = app::ProbeSpec::Kind::wall;
    pose.wall = "top";
    pose.every_n_steps = 3;
    s.probes.push_back(pose);
    app::OutletSpec outlet;
    outlet.name = "chute end";
    outlet.point = {0, 0, -1};
    outlet.normal = {0, 0.5, 1};
    outlet.every_n_steps = 7;
    s.outlets.push_back(outlet);
    app::StructureSpec belt;
    belt.name = "belt";
    belt.model = app::StructureSpec::Model::rigid;
    belt.lower = {0, -0.25, -0.01};
    belt.upper = {3, 0.25, 0};
    belt.n_x = 60;
    belt.n_y = 3;
    belt.degree = 2;
    belt.young_modulus = 4e7;
    belt.density = 1100;
    belt.law = app::StructureLaw::st_venant_kirchhoff;
    belt.pretension = 900;
    belt.rayleigh_mass = 16.075;
    belt.patches = {{6, {0.97, -0.5, -0.015}, {1.03, 0.5, -0.005}}};
    belt.supports = {{0, true, true, true}, {6, false, false, true}};
    belt.coupled_boundaries = {5, 4};
    belt.surface_velocity = {2, 0, 0};
    belt.coupling.fric = 0.7;
    belt.material = "steel";
    belt.time_step_fraction = 0.8;
    s.structures.push_back(belt);
    return s;
  }
} // namespace

TEST(SceneFile, WrittenSceneReadsBackEqual)
{
  const app::Scene s = rich_scene();
  std::ostringstream text;
  app::write_scene_file(s, text);
  const app::Scene back = app::read_scene_text(text.str(), "written.prm");
  EXPECT_EQ(app::compare(s, back), "");
  EXPECT_TRUE(s == back);
}

TEST(SceneFile, DefaultSceneReadsBackEqual)
{
  std::ostringstream text;
  app::write_scene_file(app::Scene{}, text);
  EXPECT_EQ(app::compare(app::Scene{}, app::read_scene_text(text.str(), "defaults.prm")), "");
}

TEST(SceneFile, CompareNamesTheFirstDifference)
{
  app::Scene a = rich_scene(), b = rich_scene();
  b.contact.control.particle.ndamp = 0.5;
  EXPECT_EQ(app::compare(a, b), "contact.control.particle.ndamp: 0.69999999999999996 vs 0.5");
  b = a;
  b.insertions[0].particles[1].radius = 0.2;
  EXPECT_NE(app::compare(a, b).find("insertions[0].particles[1].radius"), std::string::npos);
  b = a;
  b.planes.clear();
  EXPECT_EQ(app::compare(a, b), "planes: 2 vs 0 entries");
}

TEST(SceneFile, JsonReadsLikePrm)
{
  const std::string prm = "set Title = drop\n"
                          "subsection Contact\n  set NDAMP = 0.7\n  set FRIC = 0.41\nend\n"
                          "subsection Material 1\n  set Name = rock\n  set Density = 2600\nend\n"
                          "subsection Insertion 1\n  set Material = rock\n"
                          "  subsection Size distribution\n    set Radius = 0.01\n  end\nend\n";
  const std::string json = R"({
  "Title": "drop",
  "Contact": { "NDAMP": 0.7, "FRIC": "0.41" },
  "Material 1": { "Name": "rock", "Density": 2600 },
  "Insertion 1": { "Material": "rock", "Size distribution": { "Radius": "0.01" } }
})";
  const app::Scene a = app::read_scene_text(prm, "s.prm");
  const app::Scene b = app::read_scene_text(json, "s.json");
  EXPECT_EQ(app::compare(a, b), "");
  EXPECT_EQ(b.contact.control.particle.fric, 0.41);
  EXPECT_EQ(b.insertions.at(0).size.radius, 0.01);
}

TEST(SceneFile, SourceMapGivesLines)
{
  const std::string prm =
      "# comment\nset Title = x\n\nsubsection Contact\n  set NDAMP = 0.7\nend\n";
  app::SourceMap map;
  app::read_scene_text(prm, "s.prm", &map);
  EXPECT_EQ(map.line_of("Contact/NDAMP"), 5u);
  EXPECT_EQ(map.line_of("Contact/FRIC"), 4u); // not set: the section's line
  EXPECT_EQ(map.line_of("Time/End time"), 0u);
}

TEST(SceneFile, PrintParametersDocumentsEveryEntry)
{
  std::ostringstream out;
  app::print_parameters(out);
  const std::string doc = out.str();
  for (const char *entry : {"set NDAMP",
                            "set TDAMP",
                            "set FRIC ",
                            "set FRICR",
                            "set NORMK",
                            "set SHEARK",
                            "set CAP ",
                            "set MXNSC",
                            "set GAMMA",
                            "set CAPVOL",
                            "set CAPANG",
                            "subsection Material 1",
                            "subsection Plane wall 1",
                            "subsection Cylinder wall 1",
                            "subsection Mesh wall 1",
                            "subsection Insertion 1",
                            "subsection Probe 1",
                            "subsection Size distribution",
                            "set Sieve table",
                            "set Surface velocity",
                            "subsection Coupling"})
    EXPECT_NE(doc.find(entry), std::string::npos) << entry;
  EXPECT_NE(doc.find("Valid: 0 <= NDAMP <= 1"), std::string::npos);
  EXPECT_NE(doc.find("Valid: 0 < Young modulus"), std::string::npos);
  EXPECT_NE(doc.find("[Pa]"), std::string::npos);
}

TEST(SceneFile, ExampleSceneReads)
{
  const auto file = std::filesystem::path(__FILE__).parent_path().parent_path().parent_path() /
                    "examples/06_pile/pile.prm";
  const app::Scene s = app::read_scene_file(file);
  ASSERT_EQ(s.insertions.size(), 1u);
  EXPECT_EQ(s.insertions[0].kind, app::InsertionSpec::Kind::pour);
  EXPECT_EQ(s.contact.control.particle.fric, 0.41);
  EXPECT_EQ(s.planes.at(0).common.name, "floor");
}

TEST(SceneFile, PrintedTemplateReadsDespiteItsEntriesOfOtherKinds)
{
  // --print-parameters lists every entry at its default, those of every Kind included: the
  // refusal of an entry that the section's Kind ignores (test_bad_input) must not refuse a
  // section copied from it: its Insertion section (entries of six Kinds, a Size distribution
  // of five), with a material.
  std::ostringstream out;
  app::print_parameters(out);
  const std::string doc = out.str();
  const std::size_t begin = doc.find("subsection Insertion 1\n");
  ASSERT_NE(begin, std::string::npos);
  const std::size_t end = doc.find("\nend\n", begin);
  ASSERT_NE(end, std::string::npos);
  const std::string insertion = std::regex_replace(
    doc.substr(begin, end + 5 - begin), std::regex(R"(set Material( +)= *\n)"),
    "set Material$1= rock\n");
  const std::string material = "subsection Material 1\n  set Name = rock\nend\n";
  const app::Scene s = app::read_scene_text(material + insertion, "template.prm");
  ASSERT_EQ(s.insertions.size(), 1u);
  EXPECT_EQ(s.insertions[0].kind, app::InsertionSpec::Kind::lattice);
}
