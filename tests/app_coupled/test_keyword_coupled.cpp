// An LS-DYNA deck with solids through `demfem import`: examples/12_keyword_coupled/plate.k (a
// clamped aluminium plate of 8 x 8 x 2 *ELEMENT_SOLID, four steel spheres falling on it) is
// imported, its mesh written beside the scene and read back by the structure's own builder
// (fem_plugin::ExplicitSolid through deal.II's GridIn), and the imported scene runs as the
// hand-written plate_box.prm of the same model does.

#include <app/keyword_deck.h>
#include <app/run.h>
#include <app/scene_file.h>
#include <fem_plugin/explicit_solid.h>

#include <gtest/gtest.h>

#include "common/read_csv.h"
#include "common/unique_dir.h"

#include <cmath>
#include <filesystem>
#include <map>
#include <numbers>
#include <sstream>
#include <string>
#include <vector>

namespace
{
  const std::filesystem::path example_dir =
      std::filesystem::path(__FILE__).parent_path().parent_path().parent_path() / "examples" /
      "12_keyword_coupled";

  /// The example deck imported and written to `dir`/plate.prm (+ plate.structure.msh).
  app::KeywordImport import_example(const demfem_test::UniqueDir &dir)
  {
    app::KeywordImport imported = app::import_keyword_deck(example_dir / "plate.k");
    app::write_imported_scene(imported, dir / "plate.prm");
    return imported;
  }

  struct SceneRun
  {
    app::RunResult result;
    std::map<std::string, std::vector<double>> diagnostics, spheres;
  };

  /// Runs `file` to `end_time` with a region probe of the spheres' momentum.
  SceneRun run(const std::filesystem::path &file, const std::filesystem::path &out,
               const double end_time)
  {
    app::SourceMap source;
    app::Scene scene = app::read_scene_file(file, &source);
    scene.time.end_time = end_time;
    scene.output.vtu_interval = 0; // no snapshots: only the CSVs are compared
    app::ProbeSpec probe;
    probe.name = "spheres";
    probe.kind = app::ProbeSpec::Kind::region;
    probe.point = {-1, -1, -1};
    probe.end_point = {1, 1, 1};
    probe.every_n_steps = 50;
    scene.probes.push_back(probe);
    app::RunOptions options;
    options.output_directory = out;
    options.progress = app::ProgressMode::never;
    std::ostringstream log;
    SceneRun r;
    r.result = app::run_scene(scene, file, &source, options, log);
    r.diagnostics = demfem_test::read_csv(out / "diagnostics.csv");
    r.spheres = demfem_test::read_csv(out / "spheres.csv");
    return r;
  }
} // namespace

TEST(KeywordCoupled, ImportedMeshReadsBackThroughTheStructureBuilder)
{
  const demfem_test::UniqueDir dir;
  const app::KeywordImport imported = import_example(dir);
  const app::StructureSpec &spec = imported.scene.structures.at(0);
  ASSERT_EQ(spec.mesh_file, "plate.structure.msh");
  fem_plugin::SolidParameters p;
  p.mesh.kind = fem_plugin::MeshSource::Kind::file;
  p.mesh.file = dir / spec.mesh_file;
  p.degree = spec.degree;
  fem_plugin::SolidMaterial m;
  m.youngs_modulus = spec.young_modulus;
  m.poisson_ratio = spec.poisson_ratio;
  m.density = spec.density;
  p.materials = {m};
  p.coupled_boundaries = spec.coupled_boundaries;
  fem_plugin::ExplicitSolid solid(p);
  // 8 x 8 x 2 hexahedra on 9 x 9 x 3 nodes, Q1: 3 dofs a node; ids 0 (free: the bottom),
  // 1 (the clamped sides, SPC set 1) and 2 (the top, segment set 1)
  EXPECT_EQ(solid.n_cells(), 128u);
  EXPECT_EQ(solid.n_dofs(), 3u * 243u);
  EXPECT_EQ(solid.boundary_ids(), (std::vector<unsigned int>{0, 1, 2}));
  EXPECT_EQ(spec.supports, (std::vector<app::SupportSpec>{{1, true, true, true, false}}));
  EXPECT_EQ(spec.coupled_boundaries, (std::vector<unsigned int>{2}));
  EXPECT_EQ(solid.n_faces(), 64u); // the coupled top faces
  // the volume, through the mass: a uniform velocity v carries ½ ρ V v², V = 0.2 x 0.2 x 0.006
  const double volume = 0.2 * 0.2 * 0.006;
  solid.set_state([](const dem::Vec3 &) { return dem::Vec3::Zero(); },
                  [](const dem::Vec3 &) { return dem::Vec3(1.0, 0.0, 0.0); });
  EXPECT_NEAR(solid.energies().kinetic, 0.5 * 2700.0 * volume, 1e-12 * 2700.0 * volume);
  // where each id lies: with u(X) = X, the mean displacement of an id's faces is the centroid of
  // its area: the bottom at z = 0, the four sides around the middle of the thickness, the top
  // at z = 6 mm, each centred on (0.1, 0.1) (to round-off)
  solid.set_state([](const dem::Vec3 &X) { return X; });
  const std::map<unsigned int, dem::Vec3> centroid{
      {0, {0.1, 0.1, 0.0}}, {1, {0.1, 0.1, 0.003}}, {2, {0.1, 0.1, 0.006}}};
  for (const auto &[id, c] : centroid)
    EXPECT_LT((solid.mean_boundary_displacement(id) - c).norm(), 1e-15) << "boundary id " << id;
}

TEST(KeywordCoupled, ImportedPlateRunsAsTheHandWrittenScene)
{
  // To 24 ms: the first sphere (2 mm above the plate, at rest) lands at sqrt(2 x 2 mm / g) =
  // 20.2 ms and rebounds within the run. Both scenes are one model, the mesh and its numbering
  // apart (deal.II's box orders cells and dofs otherwise), so every output agrees to round-off;
  // measured: 4e-9 of each column's largest value over a 40 ms run (compare.sh), bound 1e-7.
  const demfem_test::UniqueDir dir;
  import_example(dir);
  const double end_time = 0.024;
  const SceneRun imported = run(dir / "plate.prm", dir / "imported", end_time);
  const SceneRun box = run(example_dir / "plate_box.prm", dir / "box", end_time);
  ASSERT_EQ(imported.result.status, app::RunResult::Status::finished);
  ASSERT_EQ(box.result.status, app::RunResult::Status::finished);
  ASSERT_EQ(imported.result.steps, box.result.steps);
  std::vector<std::pair<std::string, std::string>> columns = {
      {"kinetic_translational", "kinetic_translational"},
      {"plate_kinetic", "plate_kinetic"},
      {"plate_strain", "plate_strain"},
      {"plate_load_impulse_z", "plate_load_impulse_z"},
      {"coupled_energy_balance", "coupled_energy_balance"}};
  for (const auto &[a, b] : columns)
    {
      const std::vector<double> &x = imported.diagnostics.at(a), &y = box.diagnostics.at(b);
      ASSERT_EQ(x.size(), y.size()) << a;
      double scale = 0, diff = 0;
      for (std::size_t k = 0; k < x.size(); ++k)
        {
          scale = std::max(scale, std::abs(y[k]));
          diff = std::max(diff, std::abs(x[k] - y[k]));
        }
      EXPECT_GT(scale, 0.0) << a;
      EXPECT_LE(diff, 1e-7 * scale) << a;
    }
  // the reaction of the one imported support id against the sum of the box's four side ids
  const std::vector<double> &r1 = imported.diagnostics.at("plate_reaction_1_z");
  double scale = 0, diff = 0;
  for (std::size_t k = 0; k < r1.size(); ++k)
    {
      double sum = 0;
      for (int id = 0; id < 4; ++id)
        sum += box.diagnostics.at("plate_reaction_" + std::to_string(id) + "_z")[k];
      scale = std::max(scale, std::abs(sum));
      diff = std::max(diff, std::abs(r1[k] - sum));
    }
  EXPECT_LE(diff, 1e-7 * scale);

  // momentum: the spheres, at rest at t = 0, gain -M g T from gravity and the opposite of the
  // impulse the coupling handed the plate; the scheme hands the plate exactly the loads it
  // booked on the spheres, so the balance closes to round-off
  const double mass = 4 * 4.0 / 3.0 * std::numbers::pi * std::pow(0.008, 3) * 7850.0;
  const double T = imported.spheres.at("time").back();
  ASSERT_DOUBLE_EQ(T, imported.diagnostics.at("time").back());
  const double p = imported.spheres.at("momentum_z").back();
  const double impulse = imported.diagnostics.at("plate_load_impulse_z").back();
  EXPECT_NEAR(imported.spheres.at("mass_kg").back(), mass, 1e-12 * mass);
  EXPECT_NEAR(p, -mass * 9.81 * T - impulse, 1e-10 * mass * 9.81 * T);
  // the first sphere has landed: the plate took more than a tenth of its fall momentum
  const double first_fall = mass / 4 * 9.81 * std::sqrt(2 * 0.002 / 9.81);
  EXPECT_LT(impulse, -0.1 * first_fall);
}
