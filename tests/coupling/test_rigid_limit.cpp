// The rigid limit of the coupled scheme reproduces the rigid-wall result.
//
// 1. Prescribed rigid translation: a plate (10 × 10 quads or triangles) moving up at 0.2 m/s
//    through the PrescribedMotionPlugin, Δt_s = 5 Δt_d (5 DEM sub-steps per structure step),
//    against an infinite PlaneWall moving with the same velocity: within a step the scheme moves
//    the surface as x^n + v^n τ, which is exact for a translation, so the bounce agrees to 1e-9
//    relative in velocity.
// 2. Prescribed rigid rotation about an in-plane axis (ω = 2 rad/s, a flipper), Δt_s = Δt_d: the
//    surface's velocity inside the step is v^n (lagging the rigid wall's by ω²|x − p|Δt_s), so the
//    agreement is first order in Δt_s: 1e-5 relative at Δt_s = 1e-5 s.
// 3. A structure that is very stiff and heavy: a rigid plate of mass M = 1e4 kg on a spring of
//    k = 1e10 N/m (a structure with dynamics, not a prescribed motion), Δt_s = 10 Δt_d. The sphere
//    (m = 10.5 g) rebounds as from the rigid plane to the mass ratio m/M ≈ 1e-6 (tolerance 1e-5
//    relative), and the momentum the plate received, Σ L̄ Δt_s, equals the sphere's momentum change
//    (1e-9 relative; no gravity).
#include <coupling/load_mapping.h>
#include <coupling/prescribed_motion_plugin.h>
#include <coupling/staggered_scheme.h>

#include <dem/system/stepper.h>
#include <dem/system/system.h>
#include <dem/walls/mesh_wall.h>

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

namespace
{
  using coupling::PrescribedMotionPlugin;
  using dem::Vec3;
  using Meshing = PrescribedMotionPlugin::Meshing;

  constexpr double radius = 0.01, dt = 1e-5;

  dem::InteractionParameters surface_parameters()
  {
    dem::InteractionParameters p;
    p.ndamp = 0.2;
    p.tdamp = 0.2;
    p.fric = 0.3;
    return p;
  }

  dem::System scene(const Vec3 &x, const Vec3 &v)
  {
    dem::System s;
    s.add_material({"glass", 1e8, 0.3, 2500.0});
    s.add_particle(x, radius, 0, v);
    return s;
  }

  /// Rigid plate of mass M on a vertical spring k, guided (moves along z only), symplectic Euler.
  class SpringPlate final : public coupling::StructurePlugin
  {
  public:
    SpringPlate(const double mass, const double stiffness)
        : grid_(PrescribedMotionPlugin::plane_grid(Vec3(-0.1, -0.1, 0), Vec3(0.2, 0, 0),
                                                   Vec3(0, 0.2, 0), 4, 4, Meshing::quads)),
          mass_(mass), stiffness_(stiffness)
    {
    }
    std::size_t n_nodes() const override { return grid_.n_nodes(); }
    std::size_t n_faces() const override { return grid_.n_faces(); }
    void faces(std::span<coupling::SurfaceFace> f) const override { grid_.faces(f); }
    void node_positions(std::span<Vec3> x) const override
    {
      for (std::size_t i = 0; i < x.size(); ++i)
        x[i] = grid_.reference_positions()[i] + z_ * Vec3::UnitZ();
    }
    void node_velocities(std::span<Vec3> v) const override
    {
      for (Vec3 &vi : v)
        vi = w_ * Vec3::UnitZ();
    }
    void node_masses(std::span<double> m) const override
    {
      for (double &mi : m)
        mi = mass_ / double(m.size());
    }
    void set_node_loads(std::span<const Vec3> f) override { load_ = coupling::total_load(f); }
    double stable_time_step() const override { return 2.0 / std::sqrt(stiffness_ / mass_); }
    void advance(const double h) override
    {
      impulse_ += h * load_;
      w_ += h * (load_.z() - stiffness_ * z_) / mass_;
      z_ += h * w_;
    }
    Vec3 impulse_ = Vec3::Zero();

  private:
    PrescribedMotionPlugin grid_;
    double mass_, stiffness_, z_ = 0.0, w_ = 0.0;
    Vec3 load_ = Vec3::Zero();
  };

  struct Result
  {
    Vec3 v, w;
  };

  Result run_plane(dem::System s, const dem::PlaneWall &plane, const unsigned long n)
  {
    s.walls.planes.push_back(plane);
    s.walls.planes.back().coupling = surface_parameters();
    dem::StepperOptions o;
    o.time_step = dt;
    auto stepper = dem::make_stepper(s, o);
    stepper->step(n);
    return {s.particles.velocity[0], s.particles.angular_velocity[0]};
  }

  Result run_coupled(dem::System &s, coupling::StructurePlugin &plugin, const double dt_s,
                     const unsigned long n_dem_steps, unsigned long &m)
  {
    dem::StepperOptions o;
    o.time_step = dt;
    coupling::StaggeredOptions so;
    so.surface = surface_parameters();
    so.structure_step = dt_s;
    coupling::StaggeredScheme scheme(s, plugin, o, so);
    m = scheme.n_substeps();
    scheme.advance(n_dem_steps / m);
    return {s.particles.velocity[0], s.particles.angular_velocity[0]};
  }
} // namespace

TEST(RigidLimit, PrescribedTranslationMatchesMovingPlane)
{
  const Vec3 x0(0.013, 0.004, radius + 2e-3), v0(0.3, 0.1, -1.0), up(0, 0, 0.2);
  dem::PlaneWall plane = dem::PlaneWall::infinite(Vec3::Zero(), Vec3::UnitZ());
  plane.velocity = up;
  const unsigned long n = 1000;
  const Result ref = run_plane(scene(x0, v0), plane, n);
  ASSERT_GT(ref.v.z(), 0.2) << "bounced off the moving plate";
  for (const Meshing mesh : {Meshing::triangles, Meshing::quads})
    {
      auto plate = PrescribedMotionPlugin::plane_grid(Vec3(-0.1, -0.1, 0), Vec3(0.2, 0, 0),
                                                      Vec3(0, 0.2, 0), 10, 10, mesh);
      plate.set_rigid_motion(up, Vec3::Zero(), Vec3::Zero());
      dem::System s = scene(x0, v0);
      unsigned long m = 0;
      const Result got = run_coupled(s, plate, 5 * dt, n, m);
      EXPECT_EQ(m, 5u);
      EXPECT_LE((got.v - ref.v).norm(), 1e-9 * ref.v.norm());
      EXPECT_LE((got.w - ref.w).norm(), 1e-9 * ref.w.norm());
      std::printf("translation, %s: |Δv|/|v| = %.1e, |Δω|/|ω| = %.1e\n",
                  mesh == Meshing::quads ? "quads" : "triangles",
                  (got.v - ref.v).norm() / ref.v.norm(), (got.w - ref.w).norm() / ref.w.norm());
    }
}

TEST(RigidLimit, PrescribedRotationMatchesRotatingPlane)
{
  // a flipper turning about the y axis through the origin: at x = 0.05 the surface moves up at
  // ω x = 0.1 m/s
  const Vec3 omega(0, -2.0, 0), x0(0.05, 0.0, radius + 2e-3), v0(0, 0, -1.0);
  dem::PlaneWall plane = dem::PlaneWall::infinite(Vec3::Zero(), Vec3::UnitZ());
  plane.angular_velocity = omega;
  const unsigned long n = 1000;
  const Result ref = run_plane(scene(x0, v0), plane, n);
  auto plate = PrescribedMotionPlugin::plane_grid(Vec3(-0.1, -0.1, 0), Vec3(0.2, 0, 0),
                                                  Vec3(0, 0.2, 0), 10, 10, Meshing::triangles);
  plate.set_rigid_motion(Vec3::Zero(), omega, Vec3::Zero());
  dem::System s = scene(x0, v0);
  unsigned long m = 0;
  const Result got = run_coupled(s, plate, dt, n, m);
  EXPECT_EQ(m, 1u);
  const double err = (got.v - ref.v).norm() / ref.v.norm();
  std::printf("rotation: |Δv|/|v| = %.2e (ω Δt_s = %.0e)\n", err, omega.norm() * dt);
  EXPECT_LE(err, 1e-5);
}

TEST(RigidLimit, StiffHeavyStructureMatchesRigidPlane)
{
  const Vec3 x0(0.013, 0.004, radius + 2e-3), v0(0.3, 0.1, -1.0);
  const unsigned long n = 1000;
  const Result ref =
      run_plane(scene(x0, v0), dem::PlaneWall::infinite(Vec3::Zero(), Vec3::UnitZ()), n);
  SpringPlate plate(1e4, 1e10);
  dem::System s = scene(x0, v0);
  unsigned long m = 0;
  const Result got = run_coupled(s, plate, 10 * dt, n, m);
  EXPECT_EQ(m, 10u);
  const double err = (got.v - ref.v).norm() / ref.v.norm();
  const double mass = s.particles.mass[0];
  const Vec3 dp = mass * (got.v - v0);
  std::printf("stiff heavy plate: |Δv|/|v| = %.2e (m/M = %.1e), plate impulse %.9e N s, "
              "sphere momentum change %.9e N s\n",
              err, mass / 1e4, plate.impulse_.z(), dp.z());
  EXPECT_LE(err, 1e-5);
  EXPECT_LE((plate.impulse_ + dp).norm(), 1e-9 * dp.norm());
}
