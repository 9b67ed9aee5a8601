// Coupled scenes on 2 MPI ranks (run by mpiexec -np 2): every rank runs the whole DEM, the FE
// solids are distributed, rank 0 writes the files (and each rank its piece of a solid's VTU).
// The sphere's momentum change is the plate's load impulse to 1e-12, as on one rank (the FE on
// 2 ranks against 1 is compared in fem_plugin_test_two_ranks_mpi); a two-structure run
// interrupted and restarted on 2 ranks writes the same bytes as an uninterrupted one.

#include "coupled_scenes.h"

#include <fem_plugin/mpi_world.h>

#include <mpi.h>

#include <optional>

using namespace coupled_scenes;

namespace
{
  /// One folder for all ranks: rank 0 makes it and tells the others; rank 0 removes it after
  /// every rank is done with it.
  class SharedDir
  {
  public:
    SharedDir()
    {
      std::string name;
      if (fem_plugin::world::rank() == 0)
        {
          dir_.emplace();
          name = dir_->path().string();
        }
      std::uint64_t size = fem_plugin::world::from_rank_0(name.size());
      name.resize(size);
      MPI_Bcast(name.data(), static_cast<int>(size), MPI_CHAR, 0, MPI_COMM_WORLD);
      path_ = name;
    }
    ~SharedDir() { fem_plugin::world::barrier(); }
    std::filesystem::path operator/(const std::string &p) const { return path_ / p; }
    operator const std::filesystem::path &() const { return path_; }

  private:
    std::optional<demfem_test::UniqueDir> dir_;
    std::filesystem::path path_;
  };
} // namespace

TEST(CoupledSceneTwoRanks, RunsOnTwoRanksWithTheMomentumCheckOfOne)
{
  ASSERT_EQ(fem_plugin::world::size(), 2u) << "run me with mpiexec -np 2";
  const SharedDir dir;
  const CoupledRun r = run(dir, plate_scene());
  ASSERT_EQ(r.result.status, app::RunResult::Status::finished) << r.result.message;
  if (fem_plugin::world::rank() != 0)
    return;
  const double p0 = r.sphere.at("momentum_z").front(), p1 = r.sphere.at("momentum_z").back();
  EXPECT_NEAR(p0, -sphere_mass * speed, 1e-15);
  ASSERT_GT(p1, 0.0) << "the sphere rebounds within the run";
  EXPECT_NEAR(-r.diagnostics.at("plate_load_impulse_z").back(), p1 - p0,
              1e-12 * std::abs(p1 - p0));
}

TEST(CoupledSceneTwoRanks, RestartOfTwoStructuresWritesTheFilesOfAnUninterruptedRun)
{
  const SharedDir dir;
  const auto d = expect_restart_writes_the_same_files(
      dir, two_plates_scene("", "  set VTU interval = 1e-4\n  set Checkpoint interval = 1e-4\n"),
      150, {"plate.pvd", "plate_0000.pvtu", "plate_0000.0.vtu", "plate_0000.1.vtu", "shelf.pvd"});
  if (fem_plugin::world::rank() == 0)
    {
      EXPECT_GT(d.at("shelf_strain").back(), 0.0);
    }
}
