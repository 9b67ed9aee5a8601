// A static mesh wall in a running stepper (issue #12, §4): its broad phase is built once however
// many steps run, and a sphere bouncing on a flat mesh floor follows the trajectory it has on the
// analytic plane (one contact with the plane's overlap and normal, mesh_wall.h) to round-off;
// a mesh floor that moves (prescribed velocity) is refitted and rebuilt as it goes.
#include <dem/system/stepper.h>
#include <dem/system/system.h>
#include <dem/walls/mesh_wall.h>

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

namespace
{
  using dem::Vec3;
  constexpr double radius = 0.01;

  dem::System scene()
  {
    dem::System s;
    s.add_material({"steel", 2e11, 0.3, 7800.0});
    s.contact.particle.normk = -1e5;
    s.contact.particle.ndamp = 0.3;
    s.contact.particle.fric = 0.3;
    s.gravity = Vec3(0, 0, -9.81);
    return s;
  }

  dem::MeshWall floor_mesh(const dem::System &s, const unsigned int n)
  {
    dem::MeshWall w;
    w.name = "floor";
    w.coupling = s.contact.particle;
    for (unsigned int j = 0; j <= n; ++j)
      for (unsigned int i = 0; i <= n; ++i)
        w.node_position.emplace_back(-0.5 + double(i) / n, -0.5 + double(j) / n, 0.0);
    for (unsigned int j = 0; j < n; ++j)
      for (unsigned int i = 0; i < n; ++i)
        {
          const std::uint32_t a = j * (n + 1) + i, b = a + 1, c = a + n + 2, d = a + n + 1;
          w.faces.push_back({{a, b, c, 0}, 3, -1});
          w.faces.push_back({{a, c, d, 0}, 3, -1});
        }
    return w;
  }
} // namespace

TEST(MeshStatic, BuiltOnceAndFollowsThePlane)
{
  dem::System plane = scene(), mesh = scene();
  auto p = dem::PlaneWall::infinite(Vec3::Zero(), Vec3::UnitZ());
  p.name = "floor";
  p.coupling = plane.contact.particle;
  plane.walls.planes.push_back(p);
  mesh.walls.meshes.push_back(floor_mesh(mesh, 40)); // 3200 triangles of 25 mm
  for (dem::System *s : {&plane, &mesh})
    {
      // one sphere dropped with spin and a sideways speed (it slides, rolls and crosses seams),
      // one resting
      s->add_particle(Vec3(0.013, -0.021, 3 * radius), radius, 0, Vec3(0.4, 0.1, -0.5));
      s->add_particle(Vec3(-0.2, 0.2, radius), radius, 0);
    }
  auto sp = dem::make_stepper(plane, {.time_step_fraction = 0.1});
  auto sm = dem::make_stepper(mesh, {.time_step_fraction = 0.1});
  const unsigned long n_steps = 5000;
  sp->step(n_steps);
  sm->step(n_steps);
  EXPECT_EQ(mesh.walls.meshes[0].n_broad_phase_builds(), 1u);
  for (unsigned int i = 0; i < 2; ++i)
    for (unsigned int k = 0; k < 3; ++k)
      {
        EXPECT_NEAR(mesh.particles.position[i][k], plane.particles.position[i][k], 1e-12)
          << i << " " << k;
        EXPECT_NEAR(mesh.particles.velocity[i][k], plane.particles.velocity[i][k], 1e-10)
          << i << " " << k;
      }
  // the sphere did travel over several faces and rests on the floor
  EXPECT_GT(std::abs(mesh.particles.position[0].x() - 0.013), 0.05);
  EXPECT_NEAR(mesh.particles.position[0].z(), radius, 0.05 * radius);
  // the nodal loads carry the weight of both spheres (only the loaded nodes are cleared each
  // step: a stale load would show here)
  Vec3 total = Vec3::Zero();
  for (const Vec3 &l : mesh.walls.meshes[0].node_load)
    total += l;
  const double weight = (mesh.particles.mass[0] + mesh.particles.mass[1]) * 9.81;
  EXPECT_NEAR(total.z(), -weight, 1e-3 * weight);
}

TEST(MeshStatic, MovingFloorIsRefitted)
{
  // a floor sinking at 0.05 m/s with a sphere resting on it: refitted most steps, rebuilt
  // whenever it has sunk by the skin (half the radius), and the sphere follows it down
  dem::System s = scene();
  dem::MeshWall w = floor_mesh(s, 10);
  w.velocity = Vec3(0, 0, -0.05);
  s.walls.meshes.push_back(w);
  s.add_particle(Vec3(0.01, 0.02, radius), radius, 0);
  auto st = dem::make_stepper(s, {.time_step_fraction = 0.1});
  const double dt = st->time_step();
  const unsigned long n_steps = 4000;
  st->step(n_steps);
  const double sunk = 0.05 * dt * n_steps;
  EXPECT_NEAR(s.particles.position[0].z(), radius - sunk, 0.05 * radius);
  const double expected_builds = 1.0 + sunk / (0.5 * radius);
  EXPECT_NEAR(double(s.walls.meshes[0].n_broad_phase_builds()), expected_builds, 1.5)
    << "sunk " << sunk << " m";
}

// The particles a static mesh cannot reach before the next neighbour-list rebuild are skipped
// (update_mesh_reach() in the stepper). That changes no contact: a rain of spheres falling onto
// a static floor at up to 2 m/s (many rebuilds; particles far from the floor at one rebuild
// reach it before the next) follows bit for bit the trajectories of the same rain on the same
// floor declared moved every step (mark_nodes_moved(): every particle checked every step).
TEST(MeshStatic, SkippedParticlesChangeNoContact)
{
  dem::System culled = scene(), checked = scene();
  for (dem::System *s : {&culled, &checked})
    {
      s->walls.meshes.push_back(floor_mesh(*s, 20));
      for (unsigned int k = 0; k < 40; ++k)
        {
          const double u = std::sin(7.3 * k), v = std::cos(3.1 * k);
          s->add_particle(Vec3(0.3 * u, 0.3 * v, (2.0 + 1.3 * k) * radius), radius, 0,
                          Vec3(0.2 * v, -0.2 * u, -0.05 * k));
        }
    }
  auto sc = dem::make_stepper(culled, {.time_step_fraction = 0.1});
  auto sk = dem::make_stepper(checked, {.time_step_fraction = 0.1});
  // to t = 0.45 s: the highest sphere (0.53 m, falling at 1.95 m/s) lands at 0.19 s
  std::vector<double> lowest(culled.particles.n_particles(), 1.0);
  while (culled.time < 0.45)
    {
      sc->step(1);
      for (dem::Index i = 0; i < culled.particles.n_particles(); ++i)
        lowest[i] = std::min(lowest[i], culled.particles.position[i].z());
      checked.walls.meshes[0].mark_nodes_moved();
      sk->step(1);
    }
  EXPECT_EQ(culled.walls.meshes[0].n_broad_phase_builds(), 1u);
  EXPECT_GT(sc->phase_times().n_rebuilds, 20u);
  unsigned int on_floor = 0;
  for (dem::Index i = 0; i < culled.particles.n_particles(); ++i)
    {
      for (unsigned int k = 0; k < 3; ++k)
        {
          EXPECT_EQ(culled.particles.position[i][k], checked.particles.position[i][k]) << i;
          EXPECT_EQ(culled.particles.velocity[i][k], checked.particles.velocity[i][k]) << i;
          EXPECT_EQ(culled.particles.angular_velocity[i][k],
                    checked.particles.angular_velocity[i][k]) << i;
        }
      on_floor += lowest[i] < radius;
    }
  EXPECT_EQ(on_floor, 40u); // every sphere has hit the floor
}
