// Coupled scenes as scene files: a Structure section is read, checked and run through the app
// as `demfem run` runs it. A steel sphere hits a clamped aluminium plate; the momentum it loses
// is the impulse handed to the plate (exactly, by construction of the staggered scheme), the
// coupled energy balance stays closed, and `Model = rigid` gives the rigid-wall rebound of the
// linear law. Bad structure entries are refused with the file, line, entry and range.

#include <app/input_error.h>
#include <app/run.h>
#include <app/scene_file.h>
#include <dem/contact/restitution.h>

#include <gtest/gtest.h>

#include "common/read_csv.h"
#include "common/unique_dir.h"
#include "coupled_scenes.h"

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

using namespace coupled_scenes;


TEST(CoupledScene, MomentumTheSphereLostIsTheImpulseOnThePlate)
{
  const demfem_test::UniqueDir dir;
  const CoupledRun r = run(dir, plate_scene());
  ASSERT_EQ(r.result.status, app::RunResult::Status::finished);
  const double p0 = r.sphere.at("momentum_z").front(), p1 = r.sphere.at("momentum_z").back();
  EXPECT_NEAR(p0, -sphere_mass * speed, 1e-15);
  ASSERT_GT(p1, 0.0) << "the sphere rebounds within the run";
  // Σ L̄ Δt_s against the momentum change: the scheme hands the plate the time average of the
  // loads it booked on the sphere, so the two agree to round-off (the probe's last row and the
  // diagnostics' are both at the end)
  EXPECT_DOUBLE_EQ(r.sphere.at("time").back(), r.diagnostics.at("time").back());
  const double impulse = r.diagnostics.at("plate_load_impulse_z").back();
  EXPECT_NEAR(-impulse, p1 - p0, 1e-12 * std::abs(p1 - p0));
  // the plate ends up moving, and its supports carry what it took
  EXPECT_GT(r.diagnostics.at("plate_kinetic").back() + r.diagnostics.at("plate_strain").back(),
            0.0);
}

TEST(CoupledScene, CoupledEnergyBalanceStaysClosed)
{
  // The coupled balance (particles + plate, the interface works taken out) is constant up to
  // the staggering and integration error, which is first order in the structure step
  // (coupling::InterfaceEnergy). Measured: its largest drift is 5.3e-3 of the impact energy at
  // 0.9 of the plate's stable step and 2.6e-3 at 0.45; the bound is 1e-2 and the ratio of the
  // two must show the first order (0.4 ... 0.6).
  const double impact = 0.5 * sphere_mass * speed * speed;
  std::vector<double> drift;
  for (const double fraction : {0.9, 0.45})
    {
      const demfem_test::UniqueDir dir;
      const CoupledRun r =
          run(dir, plate_scene({{"", "Time step fraction", std::to_string(fraction)}}));
      const auto &b = r.diagnostics.at("coupled_energy_balance");
      double worst = 0.0;
      for (const double v : b)
        worst = std::max(worst, std::abs(v - b.front()));
      drift.push_back(worst / impact);
      EXPECT_LT(worst / impact, 1e-2) << "structure step fraction " << fraction;
    }
  std::printf("coupled energy drift / impact energy: %.3g (0.9 of the stable step), %.3g (0.45)\n",
              drift[0], drift[1]);
  EXPECT_GT(drift[1] / drift[0], 0.4) << "first order in the structure step";
  EXPECT_LT(drift[1] / drift[0], 0.6) << "first order in the structure step";
}

TEST(CoupledScene, RigidModelGivesTheRigidWallRebound)
{
  // Model = rigid: the plate's top face as a rigid mesh wall. A linear contact with NDAMP 0.3
  // whose total force may not pull (the default) rebounds with the closed form of
  // dem::restitution_linear (0.451); at the DEM's 0.1 of its critical step the measured error
  // map (README "Time step") gives 0.5 %; the bound is 1 %.
  const demfem_test::UniqueDir dir;
  const CoupledRun r = run(dir, plate_scene({{"", "Model", "rigid"}}));
  const double e = dem::restitution_linear(0.3, dem::NormalForceSign::repulsive_only);
  const double v_out = r.sphere.at("momentum_z").back() / sphere_mass;
  EXPECT_NEAR(v_out / speed, e, 0.01 * e);
  EXPECT_EQ(r.diagnostics.count("plate_kinetic"), 0u) << "a rigid structure has no FE columns";
  EXPECT_EQ(r.diagnostics.count("plate_fz"), 1u) << "its wall force is reported like any wall's";
}



TEST(CoupledScene, RestartWritesTheFilesOfAnUninterruptedRun)
{
  // The plate scene with snapshots, a checkpoint interval, and a pour of small spheres that
  // starts after the first contact, interrupted after 200 structure steps, while the sphere
  // presses the plate.
  const std::string scene = plate_scene(
      {},
      "subsection Insertion 2\n  set Kind = pour\n  set Material = steel\n"
      "  set Velocity = 0, 0, -1\n  set Inlet centre = 0.03, 0.05, 0.02\n"
      "  set Inlet half u = 0.01\n  set Inlet half v = 0.01\n"
      "  set Rate = 20000\n  set Start time = 1e-4\n  set Stop time = 2e-4\n"
      "  set Insertion interval = 5e-5\n"
      "  subsection Size distribution\n    set Radius = 0.002\n  end\nend\n",
      "  set VTU interval = 5e-5\n  set Checkpoint interval = 1e-4\n");
  const demfem_test::UniqueDir dir;
  const auto d =
      expect_restart_writes_the_same_files(dir, scene, 200, {"plate.pvd", "diagnostics.csv"});
  EXPECT_GT(d.at("n_particles").back(), 1.0) << "the pour added spheres";
}

// ------------------------------------------------------------------ several structures


// Two plates, one sphere on each, coupled by one scheme. Each plate's load impulse is the
// momentum its own sphere lost (1e-12, as for one plate), and the first plate, whose stable
// step is the smaller and so sets the common step, behaves as it does alone: its columns agree
// with the one-plate run's to 1e-12 of their range (its sphere never comes near the shelf).
// The coupled balance takes in both structures and stays closed (1e-2 of the impact energy,
// as for one plate).
TEST(CoupledScene, TwoStructuresEachTakeTheMomentumOfTheirOwnSphere)
{
  const demfem_test::UniqueDir dir, alone_dir;
  const std::string text = two_plates_scene();
  CoupledRun r = run(dir, text);
  ASSERT_EQ(r.result.status, app::RunResult::Status::finished) << r.result.message;
  const auto sphere_b = read_csv(dir / "out" / "sphere_b.csv");
  for (const auto &[name, sphere] :
       {std::pair{std::string("plate"), r.sphere}, std::pair{std::string("shelf"), sphere_b}})
    {
      const double p0 = sphere.at("momentum_z").front(), p1 = sphere.at("momentum_z").back();
      EXPECT_NEAR(p0, -sphere_mass * speed, 1e-15) << name;
      EXPECT_GT(p1, 0.0) << name << ": the sphere rebounds within the run";
      const double impulse = r.diagnostics.at(name + "_load_impulse_z").back();
      EXPECT_NEAR(-impulse, p1 - p0, 1e-12 * std::abs(p1 - p0)) << name;
      EXPECT_GT(r.diagnostics.at(name + "_strain").back(), 0.0) << name;
    }
  const CoupledRun alone = run(alone_dir, plate_scene());
  ASSERT_EQ(alone.result.status, app::RunResult::Status::finished);
  ASSERT_EQ(alone.diagnostics.at("time").size(), r.diagnostics.at("time").size())
      << "the first plate sets the common step";
  for (const char *column : {"plate_kinetic", "plate_strain", "plate_load_impulse_z"})
    expect_columns_agree(alone.diagnostics.at(column), r.diagnostics.at(column), column, 1e-12);
  const double impact = 2.0 * 0.5 * sphere_mass * speed * speed;
  const auto &b = r.diagnostics.at("coupled_energy_balance");
  double worst = 0.0;
  for (const double v : b)
    worst = std::max(worst, std::abs(v - b.front()));
  std::printf("two plates: coupled energy drift %.3g of the impact energy\n", worst / impact);
  EXPECT_LT(worst / impact, 1e-2);
  const auto &e = r.diagnostics.at("interface_energy_error");
  EXPECT_NEAR(e.back(),
              r.diagnostics.at("plate_interface_energy_error").back() +
                  r.diagnostics.at("shelf_interface_energy_error").back(),
              1e-12 * impact);
}

// Mesh/Shift moves a structure without changing its physics: the plate shifted by (1, 2, 3) m
// under the sphere shifted alike gives the sphere the same rebound and the plate the same
// energies, to 1e-9 of their range (the coordinates' round-off).
TEST(CoupledScene, ShiftedStructureBehavesAsTheUnshiftedOne)
{
  const demfem_test::UniqueDir dir, shifted_dir;
  const CoupledRun r = run(dir, plate_scene());
  const std::string text =
      replaced(plate_scene({{"Mesh", "Shift", "1, 2, 3"}}),
               {{"0.05 0.05 0.0092 0.005", "1.05 2.05 3.0092 0.005"},
                {"  set Point = -1, -1, -1\n  set End point = 1, 1, 1\n",
                 "  set Point = 0, 1, 2\n  set End point = 2, 3, 4\n"}});
  const CoupledRun q = run(shifted_dir, text);
  ASSERT_EQ(q.result.status, app::RunResult::Status::finished) << q.result.message;
  expect_columns_agree(r.sphere.at("momentum_z"), q.sphere.at("momentum_z"), "momentum_z", 1e-9);
  for (const char *column : {"plate_kinetic", "plate_strain", "plate_load_impulse_z"})
    expect_columns_agree(r.diagnostics.at(column), q.diagnostics.at(column), column, 1e-9);
}

// Structure N/Stiffness operator: the batched kernel (the default), deal.II's FEEvaluation and the
// assembled matrix give the same impact, to 1e-12 of each column's range (the forces agree to
// round-off; the particle sees the same surface), and check names the one in use.
TEST(CoupledScene, EveryStiffnessOperatorGivesTheSameImpact)
{
  const demfem_test::UniqueDir dir, fe_evaluation_dir, matrix_dir;
  const CoupledRun r = run(dir, plate_scene());
  for (const auto &[op, where] : {std::pair{"fe_evaluation", &fe_evaluation_dir},
                                  std::pair{"trilinos_matrix", &matrix_dir}})
    {
      const CoupledRun q = run(*where, plate_scene({{"", "Stiffness operator", op}}));
      ASSERT_EQ(q.result.status, app::RunResult::Status::finished) << q.result.message;
      expect_columns_agree(r.sphere.at("momentum_z"), q.sphere.at("momentum_z"), "momentum_z", 1e-12);
      for (const char *column : {"plate_kinetic", "plate_strain", "plate_load_impulse_z"})
        expect_columns_agree(r.diagnostics.at(column), q.diagnostics.at(column), column, 1e-12);
    }
  EXPECT_NE(check_text(plate_scene()).find("internal force by the batched matrix-free kernel"),
            std::string::npos);
  EXPECT_NE(check_text(plate_scene({{"", "Stiffness operator", "fe_evaluation"}}))
              .find("internal force by deal.II's FEEvaluation"),
            std::string::npos);
  EXPECT_NE(check_text(plate_scene({{"", "Stiffness operator", "trilinos_matrix"}}))
              .find("internal force by the assembled matrix"),
            std::string::npos);
}

TEST(CoupledScene, RestartOfTwoStructuresWritesTheFilesOfAnUninterruptedRun)
{
  const demfem_test::UniqueDir dir;
  expect_restart_writes_the_same_files(
      dir, two_plates_scene("", "  set VTU interval = 1e-4\n  set Checkpoint interval = 1e-4\n"), 150,
      {"plate.pvd", "shelf.pvd", "sphere_b.csv"});
}

TEST(CoupledScene, CheckReportsEveryStructure)
{
  const std::string s = check_text(two_plates_scene());
  for (const char *line :
       {"structure        'plate' (deformable): 16 cells of Q1, 150 dofs",
        "structure        'shelf' (deformable): 16 cells of Q1, 150 dofs",
        "common step      "})
    EXPECT_NE(s.find(line), std::string::npos) << line << "\n" << s;
}

// ------------------------------------------------------------------ bad structure input

// Model = rigid with a Rigid motion: the plate's surface rises at V = 1 m/s into the sphere
// falling at 2 m/s. Against a wall of infinite mass the sphere leaves at V + e (2 + V), with e of
// dem::restitution_linear for NDAMP 0.3 (1 %, as for the wall at rest); the displacement probe
// of the rigid structure reads V t to 1e-12 m, and without the motion the same scene rebounds at
// e · 2 (the test above).
TEST(CoupledScene, RigidStructureInRigidMotionHitsLikeAMovingWall)
{
  const demfem_test::UniqueDir dir;
  const double V = 1.0;
  const CoupledRun r =
      run(dir, plate_scene({{"", "Model", "rigid"}, {"Rigid motion", "Velocity", "0, 0, 1"}},
                           "subsection Probe 2\n  set Name = lift\n  set Kind = displacement\n"
                           "  set Structure = plate\n  set Point = 0.05, 0.05, 0.004\n"
                           "  set Every n steps = 10\nend\n"));
  ASSERT_EQ(r.result.status, app::RunResult::Status::finished) << r.result.message;
  const double e = dem::restitution_linear(0.3, dem::NormalForceSign::repulsive_only);
  const double v_out = r.sphere.at("momentum_z").back() / sphere_mass;
  const double expected = V + e * (speed + V);
  EXPECT_NEAR(v_out, expected, 0.01 * expected);
  const auto lift = read_csv(dir / "out" / "lift.csv");
  ASSERT_GT(lift.at("time").size(), 2u);
  for (std::size_t i = 0; i < lift.at("time").size(); ++i)
    EXPECT_NEAR(lift.at("uz")[i], V * lift.at("time")[i], 1e-12) << "row " << i;
}

// A surface probe counts the particles touching a wall or structure and reports the force they
// put on it: three steel spheres set down 20 µm above the rigid plate fall onto it (2 ms) and
// settle under gravity (NDAMP 0.3, to 6 ms); at the start none touches, at the end all three do, with their
// mass, and the force is their weight, −3 m g along z, to 1e-3 (what is left of the bounce).
TEST(CoupledScene, SurfaceProbeCountsTheParticlesOnThePlateAndTheirWeight)
{
  const demfem_test::UniqueDir dir;
  const std::string text =
      replaced(plate_scene({{"", "Model", "rigid"}},
                           "subsection Probe 2\n  set Name = on_plate\n"
                           "  set Kind = surface\n  set Wall = plate\n"
                           "  set Every n steps = 10\nend\n"),
               {{"set Gravity = 0, 0, 0", "set Gravity = 0, 0, -9.81"},
                {"  set End time = 3e-4\n", "  set End time = 6e-3\n"},
                {"0.05 0.05 0.0092 0.005 0 0 -2",
                 "0.03 0.05 0.00902 0.005; 0.05 0.05 0.00902 0.005; 0.07 0.05 0.00902 0.005"}});
  const CoupledRun r = run(dir, text);
  ASSERT_EQ(r.result.status, app::RunResult::Status::finished) << r.result.message;
  const auto on = read_csv(dir / "out" / "on_plate.csv");
  EXPECT_EQ(on.at("n_particles").front(), 0.0);
  EXPECT_EQ(on.at("n_particles").back(), 3.0);
  EXPECT_NEAR(on.at("mass_kg").back(), 3 * sphere_mass, 1e-15);
  const double weight = 3 * sphere_mass * 9.81;
  EXPECT_NEAR(on.at("force_z").back(), -weight, 1e-3 * weight);
  EXPECT_NEAR(on.at("force_x").back(), 0.0, 1e-9 * weight);
  EXPECT_DOUBLE_EQ(on.at("force_z").back(), r.diagnostics.at("plate_fz").back())
      << "the wall's force in diagnostics.csv";
}

namespace
{
  struct Case
  {
    std::string name;
    std::string scene;
    std::string locate;   ///< the message's line is the first line holding this text
    std::string expected; ///< the message after "<file>:<line>: "; "@" stands for the folder
    std::vector<std::pair<std::string, std::string>> other_files = {};
  };

  std::vector<Case> table()
  {
    const std::string ids = "valid: boundary ids of this mesh: 0, 1, 2, 3, 4, 5";
    const std::vector<Entry> file_mesh = {{"Mesh", "Kind", "file"},
                                          {"Mesh", "Lower", "<none>"},
                                          {"Mesh", "Upper", "<none>"},
                                          {"Mesh", "Cells", "<none>"}};
    // the plate's size as a flat belt from the generator (ids 0/1 at its ends, 4/5 below/above)
    const std::vector<Entry> belt_mesh = {{"Mesh", "Kind", "belt"},
                                          {"Mesh", "Lower", "<none>"},
                                          {"Mesh", "Upper", "<none>"},
                                          {"Mesh", "Cells", "<none>"},
                                          {"Mesh", "Length", "0.1"},
                                          {"Mesh", "Width", "0.1"},
                                          {"Mesh", "Thickness", "0.004"},
                                          {"Mesh", "Cells along", "4"},
                                          {"", "Supports", "0: xyz; 1: xyz"}};
    auto with = [](std::vector<Entry> a, const std::vector<Entry> &b) {
      a.insert(a.end(), b.begin(), b.end());
      return a;
    };
    return {
        {"missing mesh file", plate_scene(with(file_mesh, {{"Mesh", "File", "nothing.msh"}})),
         "set File",
         "Structure 1/Mesh/File = nothing.msh: no such file (looked for @/nothing.msh); valid: a "
         "Gmsh .msh, Abaqus .inp or UCD .ucd file, relative to the scene file"},
        {"mesh file that is not a mesh",
         plate_scene(with(file_mesh, {{"Mesh", "File", "notes.msh"}})), "set File",
         "Structure 1/Mesh/File = notes.msh: mesh.file: '@/notes.msh' could not be read",
         {{"notes.msh", "these are not the nodes you are looking for\n"}}},
        {"mesh file of another kind", plate_scene(with(file_mesh, {{"Mesh", "File", "wall.stl"}})),
         "set File",
         "Structure 1/Mesh/File = wall.stl: not a mesh file extension deal.II reads; valid: .msh "
         "(Gmsh), .inp (Abaqus), .ucd (UCD)",
         {{"wall.stl", "solid x\nendsolid x\n"}}},
        {"file kind without a file", plate_scene(file_mesh), "subsection Mesh",
         "Structure 1/Mesh/File: Kind = file needs a mesh file; valid: a .msh, .inp or .ucd file"},
        {"support on a boundary id the mesh lacks",
         plate_scene({{"", "Supports", "0: xyz; 9: z"}}), "set Supports",
         "Structure 1/Supports = 9: the mesh has no boundary face of this id; " + ids},
        {"coupled boundary id the mesh lacks", plate_scene({{"", "Coupled boundaries", "5, 12"}}),
         "set Coupled boundaries",
         "Structure 1/Coupled boundaries = 12: the mesh has no boundary face of this id; " + ids},
        {"coupled surface with no faces", plate_scene({{"", "Coupled boundaries", "<none>"}}),
         "subsection Structure 1",
         "Structure 1/Coupled boundaries: a structure needs a surface to touch; valid: at least "
         "one boundary id"},
        {"patch that catches nothing", plate_scene({{"", "Patches", "6: 5 5 5 6 6 6"}}),
         "set Patches",
         "Structure 1/Patches: boundary_patches: the patch for boundary id 6 contains no boundary "
         "face centre; valid: boxes that hold boundary face centres"},
        {"Poisson ratio of 0.5", plate_scene({{"Material", "Poisson ratio", "0.5"}}),
         "set Poisson ratio = 0.5",
         "Structure 1/Material/Poisson ratio = 0.5: out of range; valid: -1 < Poisson ratio < 0.5"},
        {"pretension under the linear law", plate_scene({{"Material", "Pretension", "100"}}),
         "set Pretension",
         "Structure 1/Material/Pretension = 100: under the linear law a constant stress has no "
         "geometric stiffness and only loads the supports; valid: Pretension = 0, or Law = "
         "st_venant_kirchhoff"},
        {"assembled matrix under St. Venant-Kirchhoff",
         plate_scene({{"", "Stiffness operator", "trilinos_matrix"},
                      {"Material", "Law", "st_venant_kirchhoff"}}),
         "set Stiffness operator",
         "Structure 1/Stiffness operator = trilinos_matrix: the assembled matrix is the linear "
         "stiffness K0; St. Venant-Kirchhoff's stiffness changes with the deformation; valid: "
         "Stiffness operator = automatic, matrix_free or fe_evaluation, or Material/Law = linear"},
        {"operator that does not exist", plate_scene({{"", "Stiffness operator", "fast"}}),
         "set Stiffness operator",
         "Structure 1/Stiffness operator = fast: not one of the choices; valid: one of "
         "automatic|matrix_free|fe_evaluation|trilinos_matrix"},
        {"pretension on a mesh file",
         plate_scene(with(file_mesh, {{"Mesh", "File", "plate.msh"},
                                      {"Material", "Law", "st_venant_kirchhoff"},
                                      {"Material", "Pretension", "100"}})),
         "set Pretension",
         "Structure 1/Material/Pretension = 100: the tension is turned into a stress over the "
         "box's or the belt's cross-section, and a mesh file has neither; valid: Pretension = 0 "
         "with Mesh/Kind = file"},
        {"centre part wider than the belt",
         plate_scene(with(belt_mesh, {{"Mesh", "Centre width", "0.2"}})), "set Centre width",
         "Structure 1/Mesh/Centre width = 0.2: wider than the belt (Width = 0.1); valid: 0 < "
         "Centre width <= Width, or 0 for a third of it"},
        {"trough steeper than 45 degrees",
         plate_scene(with(belt_mesh, {{"Mesh", "Trough angle", "50"}})), "set Trough angle",
         "Structure 1/Mesh/Trough angle = 50: out of range; valid: 0 <= Trough angle <= 45"},
        {"idler station off the belt",
         plate_scene(with(belt_mesh, {{"Mesh", "Idler positions", "0.05, 0.2"},
                                      {"Mesh", "Idler contact length", "0.025"}})),
         "set Idler positions",
         "Structure 1/Mesh/Idler positions = 0.2: outside the belt (Length = 0.1); valid: 0 < x "
         "< Length"},
        {"idler strip that holds no face",
         plate_scene(with(belt_mesh, {{"Mesh", "Idler positions", "0.05"},
                                      {"Mesh", "Idler contact length", "0.001"}})),
         "set Idler contact length",
         "Structure 1/Mesh/Idler contact length = 0.001: the strip of idler station 1 (x = "
         "0.05 m) holds no bottom face centre (they lie every 0.025 m along x, from 0.0125 m); "
         "valid: Idler contact length >= 0.025 m (a cell length) holds at least one"},
        {"box corner under a belt mesh",
         plate_scene(with(belt_mesh, {{"Mesh", "Upper", "0.1, 0.1, 0.004"}})), "set Upper",
         "Structure 1/Mesh/Upper = 0.1, 0.1, 0.004: only Kind = box reads this entry, and "
         "Structure 1/Mesh/Kind is belt (given on line "},
        {"thickness direction of a belt",
         plate_scene(with(belt_mesh, {{"Mass scaling", "Added thickness mass", "3"},
                                      {"Mass scaling", "Thickness direction", "0, 0.5, 1"}})),
         "set Thickness direction",
         "Structure 1/Mass scaling/Thickness direction = 0, 0.5, 1: a belt's mass scaling "
         "follows its own thickness (the wings' normals too): this entry would be ignored; "
         "valid: remove it with Mesh/Kind = belt"},
        {"roll supports without a stiffness",
         plate_scene(with(belt_mesh, {{"", "Supports", "0: xyz; 4: roll"}})),
         "subsection Structure 1",
         "Structure 1/Roll stiffness = 0: roll Supports need a stiffness; valid: Roll stiffness > "
         "0 [Pa/m]"},
        {"roll stiffness without roll supports", plate_scene({{"", "Roll stiffness", "1e9"}}),
         "set Roll stiffness",
         "Structure 1/Roll stiffness = 1e+09: no Supports item is 'roll': it would be ignored; "
         "valid: Roll stiffness = 0, or a support 'id: roll'"},
        {"roll support with a component",
         plate_scene(with(belt_mesh, {{"", "Supports", "0: xyz; 4: rollz"}})), "set Supports",
         "Structure 1/Supports = 0: xyz; 4: rollz: support 2: 'r' is not x, y or z (or 'roll' "
         "alone)"},
        {"negative pretension", plate_scene({{"Material", "Pretension", "-5"}}), "set Pretension",
         "Structure 1/Material/Pretension = -5: out of range; valid: 0 <= Pretension"},
        {"structure step above its stable step", plate_scene({{"", "Time step", "1e-3"}}),
         "set Time step", "Structure 1/Time step = 0.001: above the structure's stable step "},
        {"structure step fraction above 1", plate_scene({{"", "Time step fraction", "1.5"}}),
         "set Time step fraction",
         "Structure 1/Time step fraction = 1.5: out of range; valid: 0 < Time step fraction <= 1"},
        {"structure step above the coupled stable step",
         plate_scene({{"Coupling", "NORMK", "-1e12"}}), "subsection Structure 1",
         "Structure 1/Time step fraction = 0.9: the structure step "},
        {"degree 3", plate_scene({{"", "Degree", "3"}}), "set Degree",
         "Structure 1/Degree = 3: out of range; valid: 1 <= Degree <= 2, an integer"},
        {"zero Young modulus", plate_scene({{"Material", "Young modulus", "0"}}),
         "set Young modulus = 0",
         "Structure 1/Material/Young modulus = 0: a structure needs a stiffness; valid: Young "
         "modulus > 0 [Pa]"},
        {"box upside down", plate_scene({{"Mesh", "Upper", "0.1, 0.1, -0.004"}}), "set Upper",
         "Structure 1/Mesh/Upper = 0.1, 0.1, -0.004: not above Lower = 0, 0, 0: the box is "
         "empty; valid: Upper > Lower in x, y and z"},
        {"two cell counts", plate_scene({{"Mesh", "Cells", "4, 4"}}), "set Cells",
         "Structure 1/Mesh/Cells = 4, 4: not three integers; valid: three integers >= 1 "
         "separated by commas"},
        {"zero cells", plate_scene({{"Mesh", "Cells", "4, 0, 1"}}), "set Cells",
         "Structure 1/Mesh/Cells = 4, 0, 1: '0' is not an integer 1 ... 100000; valid: three "
         "integers >= 1 separated by commas"},
        {"support component w", plate_scene({{"", "Supports", "0: xw"}}), "set Supports",
         "Structure 1/Supports = 0: xw: support 1: 'w' is not x, y or z (or 'roll' alone); "
         "valid: 'id: components' items separated by ';', id a boundary id or a range "
         "first-last, components from x, y, z, or the word roll"},
        {"support id range backwards", plate_scene({{"", "Supports", "0: xyz; 3-1: z"}}),
         "set Supports",
         "Structure 1/Supports = 0: xyz; 3-1: z: support 2: '3-1' is not a range first-last of "
         "ids 0 ... 254"},
        {"support id range overlapping an id", plate_scene({{"", "Supports", "0: xyz; 0-3: z"}}),
         "set Supports",
         "Structure 1/Supports = 0: xyz; 0-3: z: support 2: boundary id 0 is listed twice"},
        {"support component twice", plate_scene({{"", "Supports", "0: xx"}}), "set Supports",
         "Structure 1/Supports = 0: xx: support 1 names 'x' twice"},
        {"support without a colon", plate_scene({{"", "Supports", "0 xyz"}}), "set Supports",
         "Structure 1/Supports = 0 xyz: support 1 is not 'id: components'"},
        {"support listed twice", plate_scene({{"", "Supports", "0: xyz; 0: z"}}), "set Supports",
         "Structure 1/Supports = 0: xyz; 0: z: support 2: boundary id 0 is listed twice"},
        {"patch with three coordinates", plate_scene({{"", "Patches", "6: 1 2 3"}}), "set Patches",
         "Structure 1/Patches = 6: 1 2 3: patch 1 has 3 coordinates, not 6"},
        {"patch that is not a box", plate_scene({{"", "Patches", "6: 0 0 0 1 1 -1"}}),
         "set Patches",
         "Structure 1/Patches = 6: 0 0 0 1 1 -1: patch 1 is not a box: needs x0 < x1, y0 < y1, "
         "z0 < z1"},
        {"patch id out of range", plate_scene({{"", "Patches", "300: 0 0 0 1 1 1"}}),
         "set Patches",
         "Structure 1/Patches = 300: 0 0 0 1 1 1: patch 1: '300' is not a boundary id 0 ... 254"},
        {"unknown model", plate_scene({{"", "Model", "elastic"}}), "set Model",
         "Structure 1/Model = elastic: not one of the choices; valid: one of deformable|rigid"},
        {"structure without a Young modulus",
         plate_scene({{"Material", "Young modulus", "<none>"}}), "  subsection Material",
         "Structure 1/Material/Young modulus = 0: a structure needs a stiffness; valid: Young "
         "modulus > 0 [Pa]"},
        {"two structures of one name",
         plate_scene({}, "subsection Structure 2\n  set Name = plate # again\n"
                         "  set Coupled boundaries = 5\nend\n"),
         "# again",
         "Structure 2/Name = plate: a second wall or structure of this name; valid: unique "
         "names"},
        {"structure named like a wall",
         plate_scene({}, "subsection Plane wall 1\n  set Name = plate\nend\n"),
         "set Name = plate",
         "Structure 1/Name = plate: a second wall or structure of this name; valid: unique names"},
        {"unknown surface material", plate_scene({{"", "Surface material", "rubber"}}),
         "set Surface material = rubber",
         "Structure 1/Surface material = rubber: no material of this name; valid: steel"},
        {"Hertz surface without a material",
         plate_scene({}, "subsection Contact\n  set Normal law = hertz\nend\n"),
         "subsection Structure 1",
         "Structure 1/Surface material: a Hertz-Mindlin surface needs a material (for E* and nu); valid: "
         "a material name"},
        {"negative added thickness mass",
         plate_scene({{"Mass scaling", "Added thickness mass", "-2"}}),
         "set Added thickness mass",
         "Structure 1/Mass scaling/Added thickness mass = -2: out of range; valid: 0 <= Added "
         "thickness mass <= 1000"},
        {"mass scaling along no direction",
         plate_scene({{"Mass scaling", "Added thickness mass", "3"},
                      {"Mass scaling", "Thickness direction", "0, 0, 0"}}),
         "set Thickness direction",
         "Structure 1/Mass scaling/Thickness direction = 0, 0, 0: not a direction; valid: a "
         "nonzero vector through the structure's thickness"},
        {"motion of an unknown kind",
         plate_scene({{"", "Prescribed motion", "1: rotation z = t"}}),
         "set Prescribed motion",
         "Structure 1/Prescribed motion = 1: rotation z = t: motion 1: 'rotation' is not "
         "displacement or velocity"},
        {"motion of a component twice",
         plate_scene({{"", "Supports", "0: xyz"},
                      {"", "Prescribed motion", "1: velocity z = t; 1: displacement z = 0"}}),
         "set Prescribed motion",
         "Structure 1/Prescribed motion = 1: velocity z = t; 1: displacement z = 0: motion 2: "
         "component z of boundary id 1 is prescribed twice"},
        {"motion of a held component",
         plate_scene({{"", "Prescribed motion", "1: displacement z = 1e-6*t"}}),
         "set Prescribed motion",
         "Structure 1/Prescribed motion = 1e-6*t: component z of boundary id 1 is also held by "
         "Supports; valid: each component of a boundary id either fixed or moved"},
        {"motion that does not parse",
         plate_scene({{"", "Supports", "0: xyz"},
                      {"", "Prescribed motion", "1: displacement z = 1e-6*sin(2*pi*"}}),
         "set Prescribed motion",
         "Structure 1/Prescribed motion = 1e-6*sin(2*pi*: not an expression of x, y, z, t "
         "deal.II's FunctionParser reads; valid: a muParser expression"},
        {"motion of an unknown variable",
         plate_scene({{"", "Supports", "0: xyz"},
                      {"", "Prescribed motion", "1: velocity x = omega*t"}}),
         "set Prescribed motion",
         "Structure 1/Prescribed motion = omega*t: not an expression of x, y, z, t"},
        {"motion of a boundary the mesh lacks",
         plate_scene({{"", "Supports", "0: xyz"},
                      {"", "Prescribed motion", "9: velocity x = 0.1"}}),
         "set Prescribed motion",
         "Structure 1/Prescribed motion = 9: the mesh has no boundary face of this id; valid: "
         "boundary ids of this mesh: 0, 1, 2, 3, 4, 5"},
        {"motion of a rigid structure",
         plate_scene({{"", "Model", "rigid"}, {"", "Supports", "0: xyz"},
                      {"", "Prescribed motion", "1: velocity x = 0.1"}}),
         "set Prescribed motion",
         "Structure 1/Prescribed motion: a rigid structure is a rigid mesh wall: it moves as a "
         "whole, by its Rigid motion; valid: no Prescribed motion with Model = rigid (Rigid "
         "motion instead), or Model = deformable"},
        {"material id missing",
         plate_scene({{"Material", "Materials by id", "2: 2e11 0.3 7850"}}),
         "set Materials by id",
         "Structure 1/Material/Materials by id = 2: 2e11 0.3 7850: material id 1 is missing: the "
         "ids are 1 ... 1, each once"},
        {"material of Poisson ratio 0.5",
         plate_scene({{"Material", "Materials by id", "1: 2e11 0.5 7850"}}),
         "set Materials by id",
         "Structure 1/Material/Materials by id = 1: 2e11 0.5 7850: material 1: Poisson ratio 0.5 "
         "is not in -1 < nu < 0.5"},
        {"surface probe of an unknown wall",
         plate_scene({}, "subsection Probe 2\n  set Name = s\n  set Kind = surface\n"
                         "  set Wall = floor\nend\n"),
         "set Wall = floor",
         "Probe 2/Wall = floor: no wall or structure of this name; valid: plate"},
        {"surface probe without a wall",
         plate_scene({}, "subsection Probe 2\n  set Name = s\n  set Kind = surface\nend\n"),
         "subsection Probe 2",
         "Probe 2/Wall: a surface probe needs the wall or structure it watches; valid: the Name "
         "of a wall or structure"},
        {"rigid motion of a deformable structure",
         plate_scene({{"Rigid motion", "Velocity", "0, 0, 1"}}), "set Velocity = 0, 0, 1",
         "Structure 1/Rigid motion/Velocity = 0, 0, 1: a deformable structure moves by its "
         "Supports and Prescribed motion; valid: 0, 0, 0, or Model = rigid"},
        {"displacement probe of an unknown structure",
         plate_scene({}, "subsection Probe 2\n  set Name = u\n  set Kind = displacement\n"
                         "  set Structure = beam\nend\n"),
         "set Structure = beam",
         "Probe 2/Structure = beam: no structure of this name; valid: plate"},
        {"mass flow probe without a slab",
         plate_scene({}, "subsection Probe 2\n  set Name = flow\n  set Kind = mass_flow\nend\n"),
         "subsection Probe 2",
         "Probe 2/Thickness = 0: a mass flow probe needs a slab to count particles in; valid: "
         "Thickness > 0 [m]"},
        {"sag probe of no length",
         plate_scene({}, "subsection Probe 2\n  set Name = sag\n  set Kind = sag\n"
                         "  set Structure = plate\nend\n"),
         "subsection Probe 2",
         "Probe 2/End point = 0, 0, 0: the line has no length; valid: an End point other than "
         "Point"},
        {"region probe that is not a box",
         plate_scene({}, "subsection Probe 2\n  set Name = r\n  set Kind = region\n"
                         "  set End point = -1, 1, 1\nend\n"),
         "set End point = -1, 1, 1",
         "Probe 2/End point = -1, 1, 1: the region is not a box above Point = 0, 0, 0; valid: End "
         "point > Point in x, y and z"},
        {"displacement probe outside the structure",
         plate_scene({}, "subsection Probe 2\n  set Name = u\n  set Kind = displacement\n"
                         "  set Structure = plate\n  set Point = 0.05, 0.05, 0.1\nend\n"),
         "set Point = 0.05, 0.05, 0.1",
         "Probe 2/Point = 0.05, 0.05, 0.1: outside structure 'plate': the probe would read the "
         "displacement of the nearest node instead; valid: a point of the structure's box 0, 0, "
         "0 ... 0.1, 0.1, 0.004"},
        {"sag line leaving the structure",
         plate_scene({}, "subsection Probe 2\n  set Name = s\n  set Kind = sag\n"
                         "  set Structure = plate\n  set Point = 0, 0.05, 0.004\n"
                         "  set End point = 0.2, 0.05, 0.004\nend\n"),
         "set End point = 0.2",
         "Probe 2/End point = 0.2, 0.05, 0.004: outside structure 'plate'"},
        {"structure probe with particle ids",
         plate_scene({}, "subsection Probe 2\n  set Name = u\n  set Kind = displacement\n"
                         "  set Structure = plate\n  set Ids = 0\nend\n"),
         "set Ids",
         "Probe 2/Ids: only a probe of Kind = particles records particle ids; valid: no Ids, or "
         "Kind = particles"},
    };
  }

  [[maybe_unused]] void PrintTo(const Case &c, std::ostream *os)
  {
    *os << c.name;
  }
} // namespace

class BadStructure : public testing::TestWithParam<Case>
{
};

TEST_P(BadStructure, IsRefusedWithItsWholeMessage)
{
  const Case &c = GetParam();
  const demfem_test::UniqueDir dir;
  const auto file = dir / "scene.prm";
  std::ofstream(file) << c.scene;
  for (const auto &[name, content] : c.other_files)
    std::ofstream(dir / name) << content;
  std::string expected = c.expected;
  for (std::size_t p; (p = expected.find('@')) != std::string::npos;)
    expected.replace(p, 1, dir.path().string());
  const std::size_t line = line_of(c.scene, c.locate);
  ASSERT_GT(line, 0u) << "the case's text has no line with '" << c.locate << "'";
  expected = file.string() + ":" + std::to_string(line) + ": " + expected;
  try
    {
      app::SourceMap source;
      const app::Scene scene = app::read_scene_file(file, &source);
      std::ostringstream out;
      app::check_scene(scene, file, &source, out);
      ADD_FAILURE() << "accepted: " << c.name << "\n" << out.str();
    }
  catch (const app::InputError &e)
    {
      EXPECT_EQ(std::string(e.what()).substr(0, expected.size()), expected)
          << "case '" << c.name << "'";
    }
}

INSTANTIATE_TEST_SUITE_P(Table, BadStructure, testing::ValuesIn(table()),
                         [](const testing::TestParamInfo<Case> &info) {
                           std::string n = info.param.name;
                           for (char &ch : n)
                             if (!std::isalnum(static_cast<unsigned char>(ch)))
                               ch = '_';
                           return n;
                         });

TEST(BadStructureTable, HasAtLeastTwentyFiveCases)
{
  EXPECT_GE(table().size(), 25u);
}

TEST(CoupledScene, CheckReportsTheStructure)
{
  const std::string s = check_text(plate_scene());
  EXPECT_NE(s.find("structure        'plate' (deformable): 16 cells of Q1, 150 dofs, 16 coupled "
                   "faces on 25 nodes, linear"),
            std::string::npos)
      << s;
  EXPECT_NE(s.find("structure step   "), std::string::npos) << s;
  EXPECT_NE(s.find("coupled step     limit "), std::string::npos) << s;
  EXPECT_NE(s.find("DEM sub-steps    1 of "), std::string::npos) << s;
  EXPECT_EQ(s.find("mass scaling"), std::string::npos) << s;
}

// A prescribed displacement: the plate (ν = 0, so that it is a bar in uniaxial tension) held at
// x = 0 and its x = L face pulled by δ = 1 µm along x with a smooth ramp over 0.2 ms, damped
// (α = 2ω₁ of the fixed-free bar) to rest by 0.5 ms: each end carries E A δ / L = 280 N, in
// opposite directions, and the pulled face sits at δ. Tolerance 1e-3 of E A δ / L.
TEST(CoupledScene, PrescribedDisplacementPullsWithTheReactionOfItsStiffness)
{
  constexpr double E = 7e10, length = 0.1, area = 0.1 * 0.004, delta = 1e-6;
  const double omega_1 = std::numbers::pi * std::sqrt(E / 2700.0) / (2 * length);
  std::string scene = plate_scene(
      {{"Material", "Poisson ratio", "0"},
       {"", "Supports", "0: xyz"},
       {"", "Prescribed motion",
        "1: displacement x = 1e-6*min(t/2e-4,1)^2*(3-2*min(t/2e-4,1))"},
       {"Damping", "Rayleigh mass", std::to_string(2 * omega_1)}},
      "subsection Probe 2\n  set Name = end\n  set Kind = displacement\n"
      "  set Structure = plate\n  set Point = 0.1, 0.05, 0.002\nend\n");
  // the sphere far above the plate, at rest (no gravity): a structure-only run
  const std::string falling = "0.05 0.05 0.0092 0.005 0 0 -2", resting = "0.05 0.05 0.5 0.005 0 0 0";
  scene.replace(scene.find(falling), falling.size(), resting);
  scene.replace(scene.find("End time = 3e-4"), 15, "End time = 5e-4");
  const demfem_test::UniqueDir dir;
  const CoupledRun r = run(dir, scene);
  const double expected = E * area * delta / length;
  const double pulled = r.diagnostics.at("plate_reaction_1_x").back();
  const double held = r.diagnostics.at("plate_reaction_0_x").back();
  const auto end = read_csv(dir / "out" / "end.csv");
  std::printf("pulled plate: reactions %+.6e and %+.6e N, E A delta / L = %.6e N; end at %.6e m\n",
              pulled, held, expected, end.at("ux").back());
  EXPECT_NEAR(pulled, expected, 1e-3 * expected);
  EXPECT_NEAR(held, -expected, 1e-3 * expected);
  EXPECT_NEAR(end.at("ux").back(), delta, 1e-9 * delta);
}

// Materials by id: a bar of two cells from a UCD file, aluminium (id 0, E₀ = 70 GPa) for
// x < 0.05 m and steel (id 1, E₁ = 200 GPa) beyond, ν = 0, held at x = 0 and pulled by
// δ = 1 µm at x = 0.1 m as above. The two halves are springs in series: the reaction is
// δ A / (L₀/E₀ + L₁/E₁) = 414.8 N (one material would give 560 N or 1600 N), and the
// interface moves by F L₀ / (E₀ A); tolerance 1e-3 as above (damped to rest by 0.5 ms).
TEST(CoupledScene, MaterialsByIdMakeABarOfTwoSpringsInSeries)
{
  constexpr double E0 = 7e10, E1 = 2e11, half = 0.05, area = 0.1 * 0.004, delta = 1e-6;
  const demfem_test::UniqueDir dir;
  {
    // nodes (i, j, k) at x = 0.05 i, y = 0.1 j, z = 0.004 k, numbered 1 + 4i + 2j + k
    std::ofstream ucd(dir / "bar.ucd");
    ucd << "12 7 0 0 0\n";
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 2; ++j)
        for (int k = 0; k < 2; ++k)
          ucd << 1 + 4 * i + 2 * j + k << " " << 0.05 * i << " " << 0.1 * j << " " << 0.004 * k
              << "\n";
    auto n = [](int i, int j, int k) { return 1 + 4 * i + 2 * j + k; };
    for (int i = 0; i < 2; ++i) // bottom face counter-clockwise, then the top face
      ucd << i + 1 << " " << i << " hex " << n(i, 0, 0) << " " << n(i + 1, 0, 0) << " "
          << n(i + 1, 1, 0) << " " << n(i, 1, 0) << " " << n(i, 0, 1) << " " << n(i + 1, 0, 1)
          << " " << n(i + 1, 1, 1) << " " << n(i, 1, 1) << "\n";
    for (const int i : {0, 2}) // the end faces: id 1 held, id 2 pulled
      ucd << 3 + i / 2 << " " << 1 + i / 2 << " quad " << n(i, 0, 0) << " " << n(i, 1, 0) << " "
          << n(i, 1, 1) << " " << n(i, 0, 1) << "\n";
    for (int i = 0; i < 2; ++i) // the top faces, coupled (id 5)
      ucd << 5 + i << " 5 quad " << n(i, 0, 1) << " " << n(i + 1, 0, 1) << " " << n(i + 1, 1, 1)
          << " " << n(i, 1, 1) << "\n";
    ucd << "7 0 quad " << n(0, 0, 0) << " " << n(0, 1, 0) << " " << n(1, 1, 0) << " "
        << n(1, 0, 0) << "\n"; // one bottom face with the default id, to be explicit
  }
  const double omega_1 = std::numbers::pi * std::sqrt(E0 / 2700.0) / (4 * half);
  std::string scene = plate_scene(
      {{"Mesh", "Kind", "file"},
       {"Mesh", "File", "bar.ucd"},
       {"Mesh", "Lower", "<none>"},
       {"Mesh", "Upper", "<none>"},
       {"Mesh", "Cells", "<none>"},
       {"Material", "Poisson ratio", "0"},
       {"Material", "Materials by id", "1: 2e11 0 7850"},
       {"", "Supports", "1: xyz"},
       {"", "Prescribed motion",
        "2: displacement x = 1e-6*min(t/2e-4,1)^2*(3-2*min(t/2e-4,1))"},
       {"Damping", "Rayleigh mass", std::to_string(2 * omega_1)}},
      "subsection Probe 2\n  set Name = joint\n  set Kind = displacement\n"
      "  set Structure = plate\n  set Point = 0.05, 0, 0\nend\n");
  const std::string falling = "0.05 0.05 0.0092 0.005 0 0 -2", resting = "0.05 0.05 0.5 0.005 0 0 0";
  scene.replace(scene.find(falling), falling.size(), resting);
  scene.replace(scene.find("End time = 3e-4"), 15, "End time = 5e-4");
  const CoupledRun r = run(dir, scene);
  ASSERT_EQ(r.result.status, app::RunResult::Status::finished) << r.result.message;
  const double expected = delta * area / (half / E0 + half / E1);
  const double pulled = r.diagnostics.at("plate_reaction_2_x").back();
  const double joint = read_csv(dir / "out" / "joint.csv").at("ux").back();
  std::printf("two-material bar: reaction %.6e N against %.6e N; joint at %.6e m against %.6e m\n",
              pulled, expected, joint, expected * half / (E0 * area));
  EXPECT_NEAR(pulled, expected, 1e-3 * expected);
  EXPECT_NEAR(r.diagnostics.at("plate_reaction_1_x").back(), -expected, 1e-3 * expected);
  EXPECT_NEAR(joint, expected * half / (E0 * area), 1e-3 * delta);
}

// A prescribed velocity w(t) = 2 mm/s · t/T on the x = L face: its displacement integrates it,
// u = 1 mm/s · t²/T, to round-off at every recorded time (the half-step velocity w(t − Δt/2)
// integrates a linear w exactly).
TEST(CoupledScene, PrescribedVelocityIsIntegratedExactly)
{
  std::string scene = plate_scene(
      {{"", "Supports", "0: xyz"}, {"", "Prescribed motion", "1: velocity x = 2e-3*t/3e-4"}},
      "subsection Probe 2\n  set Name = end\n  set Kind = displacement\n"
      "  set Structure = plate\n  set Point = 0.1, 0.05, 0.002\nend\n");
  const std::string falling = "0.05 0.05 0.0092 0.005 0 0 -2", resting = "0.05 0.05 0.5 0.005 0 0 0";
  scene.replace(scene.find(falling), falling.size(), resting);
  const demfem_test::UniqueDir dir;
  run(dir, scene);
  const auto end = read_csv(dir / "out" / "end.csv");
  ASSERT_GT(end.at("time").size(), 10u);
  for (std::size_t k = 0; k < end.at("time").size(); ++k)
    {
      const double t = end.at("time")[k];
      EXPECT_NEAR(end.at("ux")[k], 1e-3 * t * t / 3e-4, 1e-12 * 1e-3 * 3e-4) << "t = " << t;
    }
}

// Selective mass scaling of the 4 mm plate (one Q1 cell thick, so its top modes are the
// thickness modes): check reports the gain, at most √(1+β) = 2 at β = 3 (measured 1.997). The
// coupled energy balance, first order in the structure step, drifts as the unscaled run at the
// same step: measured 0.0097 of the impact energy at 0.9 of the doubled stable step (the
// unscaled run: 0.0050 at 0.9, 0.0025 at 0.45), so at 0.45 of it (the unscaled run's step) the
// bound is the unscaled run's 1e-2 halved.
TEST(CoupledScene, MassScalingRaisesTheStepAndKeepsTheBalance)
{
  const std::vector<Entry> scaling = {{"Mass scaling", "Added thickness mass", "3"}};
  {
    const std::string s = check_text(plate_scene(scaling));
    EXPECT_NE(s.find("mass scaling     added thickness mass 3: stable step "), std::string::npos)
        << s;
    const std::size_t at = s.find("s without (x");
    ASSERT_NE(at, std::string::npos) << s;
    const double gain = std::stod(s.substr(at + 12));
    EXPECT_GT(gain, 1.99) << s; // measured 1.997: the in-plane modes are near
    EXPECT_LE(gain, 2.0) << s;  // never above √(1+β)
    EXPECT_EQ(s.find("warning"), std::string::npos) << s;
  }
  {
    // β = 1000 slows the plate's modes until the in-plane ones govern (×6.3, measured), which
    // keeps them 6.2 times above the sphere's contact at NORMK = 0.01; ten times stiffer
    // contacts bring them within 3×: the check warns, naming the entry and the largest β that
    // keeps the margin
    const std::string s = check_text(plate_scene(
        {{"Mass scaling", "Added thickness mass", "1000"}, {"Coupling", "NORMK", "0.1"}}));
    EXPECT_NE(s.find("warning: Structure 1/Mass scaling/Added thickness mass = 1000: the "
                     "structure's highest mode, "),
              std::string::npos)
        << s;
    EXPECT_NE(s.find("times above"), std::string::npos) << s;
    EXPECT_EQ(s.find("not thin"), std::string::npos) << s; // 4 mm over 0.1 m
  }
  {
    // the same plate 20 mm thick over its 0.1 m: not thin, and the check says so
    const std::string s = check_text(plate_scene({{"Mass scaling", "Added thickness mass", "3"},
                                                  {"Mesh", "Upper", "0.1, 0.1, 0.02"}}));
    EXPECT_NE(s.find("warning: Structure 1/Mass scaling/Added thickness mass = 3: the structure "
                     "is 0.02 m thick along the Thickness direction and 0.1 m across it, not "
                     "thin"),
              std::string::npos)
        << s;
  }
  const demfem_test::UniqueDir dir;
  const CoupledRun r =
      run(dir, plate_scene({scaling[0], {"", "Time step fraction", "0.45"}}));
  const auto &b = r.diagnostics.at("coupled_energy_balance");
  double worst = 0.0;
  for (const double v : b)
    worst = std::max(worst, std::abs(v - b.front()));
  const double impact = 0.5 * sphere_mass * speed * speed;
  std::printf("coupled energy drift / impact energy with mass scaling beta = 3: %.3g\n",
              worst / impact);
  EXPECT_LT(worst / impact, 5e-3);
}

// The belt generator and roll supports through the scene language: the plate's size as a flat
// belt (Mesh/Kind = belt) lying on rolls under its whole bottom ('4: roll', k = 1e9 Pa/m) under
// gravity, critically damped on them (α = 2 √(k/(ρh))), with the sphere far above. Once at rest
// the rolls carry its weight ρ g h A = 1.0595 N, reported as the reaction of id 4 in
// diagnostics.csv; tolerance 1e-4 relative after 2 ms (e^{-19} of the start).
TEST(CoupledScene, BeltOnRollsReportsItsWeightAsTheRollReaction)
{
  constexpr double k = 1e9, rho = 2700.0, h = 0.004, g = 9.81, area = 0.1 * 0.1;
  const double alpha = 2.0 * std::sqrt(k / (rho * h));
  std::string text = plate_scene({{"Mesh", "Kind", "belt"},
                                  {"Mesh", "Lower", "<none>"},
                                  {"Mesh", "Upper", "<none>"},
                                  {"Mesh", "Cells", "<none>"},
                                  {"Mesh", "Length", "0.1"},
                                  {"Mesh", "Width", "0.1"},
                                  {"Mesh", "Thickness", "0.004"},
                                  {"Mesh", "Cells along", "4"},
                                  {"", "Supports", "4: roll"},
                                  {"", "Roll stiffness", "1e9"},
                                  {"Damping", "Rayleigh mass", std::to_string(alpha)}});
  const auto replace = [&](const std::string &from, const std::string &to) {
    const std::size_t at = text.find(from);
    ASSERT_NE(at, std::string::npos) << from;
    text.replace(at, from.size(), to);
  };
  replace("set Gravity = 0, 0, 0", "set Gravity = 0, 0, -9.81");
  replace("set End time = 3e-4", "set End time = 2e-3");
  replace("set Diagnostics interval = 1e-5", "set Diagnostics interval = 1e-4");
  replace("0.05 0.05 0.0092 0.005 0 0 -2", "0 0 1 0.005 0 0 0");
  const std::string check = check_text(text); // what `demfem check` says of belt and rolls
  EXPECT_NE(check.find("belt             0.1 m long, 0.1 m wide, 0.004 m thick; flat; 0 idler "
                       "station(s)\n"),
            std::string::npos)
      << check;
  EXPECT_NE(check.find("supports         rolls (compression only, along each face's normal, "
                       "k = 1e+09 Pa/m) on ids 4\n"),
            std::string::npos)
      << check;
  const demfem_test::UniqueDir dir;
  const CoupledRun r = run(dir, text);
  const double weight = rho * g * h * area;
  ASSERT_EQ(r.diagnostics.count("plate_reaction_4_z"), 1u);
  EXPECT_NEAR(r.diagnostics.at("plate_reaction_4_z").back(), weight, 1e-4 * weight);
  EXPECT_NEAR(r.diagnostics.at("plate_reaction_4_x").back(), 0.0, 1e-9 * weight);
  EXPECT_NEAR(r.diagnostics.at("plate_reaction_4_y").back(), 0.0, 1e-9 * weight);
}

// The troughed conveyor (the belt generator's entries, roll supports by an id range) written
// back as a scene file reads back equal, every field.
TEST(CoupledScene, TroughedConveyorSceneWritesBackEqual)
{
  const auto file = std::filesystem::path(__FILE__).parent_path().parent_path().parent_path() /
                    "examples/10_conveyor_belt/conveyor_troughed.prm";
  const app::Scene scene = app::read_scene_file(file);
  ASSERT_EQ(scene.structures.size(), 1u);
  const app::StructureSpec &belt = scene.structures[0];
  EXPECT_EQ(belt.mesh_kind, app::StructureSpec::MeshKind::belt);
  EXPECT_EQ(belt.trough_angle, 35.0);
  EXPECT_EQ(belt.idler_positions, (std::vector<double>{1.0, 2.0}));
  ASSERT_EQ(belt.supports.size(), 8u); // 0, 1, and 6 ... 11 from '6-11: roll'
  for (std::size_t k = 2; k < 8; ++k)
    {
      EXPECT_TRUE(belt.supports[k].roll);
      EXPECT_EQ(belt.supports[k].boundary_id, 4 + k);
    }
  std::ostringstream out;
  app::write_scene_file(scene, out);
  EXPECT_EQ(app::compare(scene, app::read_scene_text(out.str(), "written.prm")), "");
}
