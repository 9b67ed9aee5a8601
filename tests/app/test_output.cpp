// The readers of what a run writes (the calibration measures runs from their files): a particle
// VTU read back gives the exact doubles written, a PVD its records; foreign or torn files are
// refused with the file's name.
#include <app/output.h>

#include <dem/system/system.h>

#include <gtest/gtest.h>

#include "common/unique_dir.h"

#include <bit>
#include <cstdint>
#include <fstream>
#include <iterator>
#include <random>
#include <sstream>
#include <string>

namespace fs = std::filesystem;

TEST(Output, ParticleSnapshotReadsBackBitwise)
{
  dem::System s;
  dem::Material m;
  m.density = 2600.0;
  s.add_material(m);
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const int n = 5000;
  // the extremes of a double's text, then enough particles for the writer's 64 KiB buffer to
  // fill and flush several times in each array
  s.add_particle(dem::Vec3(-0.0, 4.9e-324, -1.7976931348623157e308), 2.2250738585072014e-308, 0);
  s.add_particle(dem::Vec3(0.1, 1.0 / 3.0, 123456789012345678.0), 5e-324, 0);
  for (int i = 2; i < n; ++i)
    s.add_particle(dem::Vec3(u(rng), 1e-7 * u(rng), 1e5 * u(rng)), 1e-3 * (1.5 + u(rng)), 0);
  for (int i = 0; i < n; ++i)
    s.particles.velocity[i] = dem::Vec3(u(rng), -u(rng), 1e300 * u(rng));
  const demfem_test::UniqueDir dir;
  app::write_file_atomically(dir / "p.vtu",
                             [&](std::ostream &o) { app::write_particles_vtu(o, s); });
  const app::ParticleSnapshot back = app::read_particles_vtu(dir / "p.vtu");
  ASSERT_EQ(back.position.size(), std::size_t(n));
  for (int i = 0; i < n; ++i)
    {
      EXPECT_EQ(back.radius[i], s.particles.radius[i]);
      for (int k = 0; k < 3; ++k)
        EXPECT_EQ(std::bit_cast<std::uint64_t>(back.position[i][k]),
                  std::bit_cast<std::uint64_t>(s.particles.position[i][k]))
          << "particle " << i << " coordinate " << k; // −0.0 included
    }
  // the velocities as written (the reader does not read them): the text of the array
  std::ifstream in(dir / "p.vtu");
  const std::string xml((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const std::size_t at = xml.find("Name=\"velocity\"");
  ASSERT_NE(at, std::string::npos);
  std::istringstream values(xml.substr(xml.find('>', at) + 1));
  for (int i = 0; i < n; ++i)
    for (int k = 0; k < 3; ++k)
      {
        double v = 0.0;
        ASSERT_TRUE(values >> v) << "velocity " << i;
        EXPECT_EQ(v, s.particles.velocity[i][k]) << "velocity " << i << " component " << k;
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
