// The readers of what a run writes (the calibration measures runs from their files): a particle
// VTU read back gives the exact doubles written, a PVD its records; foreign or torn files are
// refused with the file's name.
#include <app/output.h>

#include <dem/system/system.h>

#include <gtest/gtest.h>

#include "common/unique_dir.h"

#include <fstream>
#include <random>

namespace fs = std::filesystem;

TEST(Output, ParticleSnapshotReadsBackBitwise)
{
  dem::System s;
  dem::Material m;
  m.density = 2600.0;
  s.add_material(m);
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int i = 0; i < 50; ++i)
    s.add_particle(dem::Vec3(u(rng), 1e-7 * u(rng), 1e5 * u(rng)), 1e-3 * (1.5 + u(rng)), 0);
  const demfem_test::UniqueDir dir;
  app::write_file_atomically(dir / "p.vtu",
                             [&](std::ostream &o) { app::write_particles_vtu(o, s); });
  const app::ParticleSnapshot back = app::read_particles_vtu(dir / "p.vtu");
  ASSERT_EQ(back.position.size(), 50u);
  for (int i = 0; i < 50; ++i)
    {
      EXPECT_EQ(back.radius[i], s.particles.radius[i]);
      for (int k = 0; k < 3; ++k)
        EXPECT_EQ(back.position[i][k], s.particles.position[i][k]);
    }

  app::write_file_atomically(dir / "p.pvd", app::pvd({{0.0, "a.vtu"}, {0.05, "b.vtu"}}));
  const auto records = app::read_pvd(dir / "p.pvd");
  ASSERT_EQ(records.size(), 2u);
  EXPECT_EQ(records[1].first, 0.05);
  EXPECT_EQ(records[1].second, dir / "b.vtu");

  std::ofstream(dir / "foreign.vtu") << "<VTKFile><DataArray Name=\"position\">1 2 3</DataArray>";
  try
    {
      app::read_particles_vtu(dir / "foreign.vtu");
      FAIL() << "a file without radii was read";
    }
  catch (const std::runtime_error &e)
    {
      EXPECT_NE(std::string(e.what()).find("foreign.vtu: no DataArray 'radius'"), std::string::npos)
        << e.what();
    }
  EXPECT_THROW(app::read_pvd(dir / "missing.pvd"), std::runtime_error);
}
