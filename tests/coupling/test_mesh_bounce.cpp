// A sphere bouncing on a meshed plane rebounds exactly as on the analytic dem::PlaneWall.
//
// The same sphere (r = 10 mm, glass, linear LS-DYNA law, NDAMP = 0.3 against the surface) is
// dropped at 1 m/s onto z = 0, once on an infinite PlaneWall and once on a 0.2 m × 0.2 m plane grid
// of 10 × 10 cells (triangles, or bilinear quads) coupled through the StaggeredScheme and a static
// PrescribedMotionPlugin (Δt_s = Δt_d, one sub-step). On a flat mesh the seam resolution of
// dem::MeshWall leaves exactly one contact with the plane's overlap, normal and contact point
// wherever the sphere touches — a face interior, an edge, a vertex of 6 triangles or 4 quads — so
// the two runs agree to round-off. Checked after the bounce (the sphere has left the surface):
// velocity and angular velocity to 1e-9 relative, position to 1e-9 relative of the distance
// travelled. With friction (FRIC = 0.3, oblique impact sliding across edges during the contact)
// the tangential spring is carried from face to face and the spin agrees as well.
#include <coupling/prescribed_motion_plugin.h>
#include <coupling/staggered_scheme.h>

#include <dem/system/stepper.h>
#include <dem/system/system.h>
#include <dem/walls/mesh_wall.h>

#include <gtest/gtest.h>

#include <cstdio>
#include <string>

namespace
{
  using coupling::PrescribedMotionPlugin;
  using dem::Vec3;
  using Meshing = PrescribedMotionPlugin::Meshing;

  constexpr double radius = 0.01;         // [m]
  constexpr double dt = 1e-5;             // [s], about 1/200 of the critical step
  constexpr unsigned long n_steps = 1200; // 1 ms of flight, 3.6 ms of contact, then up again

  struct State
  {
    Vec3 x, v, w;
  };

  dem::InteractionParameters surface_parameters(const double fric)
  {
    dem::InteractionParameters p;
    p.ndamp = 0.3;
    p.tdamp = 0.3;
    p.fric = fric;
    return p;
  }

  dem::System scene(const Vec3 &hit, const Vec3 &velocity)
  {
    dem::System s;
    s.add_material({"glass", 1e8, 0.3, 2500.0});
    s.contact.particle.ndamp = 0.3;
    // starts 1 mm above the surface, aimed so that it first touches at `hit` (z = 0)
    const double t_flight = 1e-3 / -velocity.z();
    const Vec3 start =
        hit + Vec3(0, 0, radius + 1e-3) - t_flight * Vec3(velocity.x(), velocity.y(), 0);
    s.add_particle(start, radius, 0, velocity);
    return s;
  }

  State state(const dem::System &s)
  {
    return {s.particles.position[0], s.particles.velocity[0], s.particles.angular_velocity[0]};
  }

  State on_plane(const Vec3 &hit, const Vec3 &velocity, const double fric)
  {
    dem::System s = scene(hit, velocity);
    dem::PlaneWall plane = dem::PlaneWall::infinite(Vec3::Zero(), Vec3::UnitZ());
    plane.coupling = surface_parameters(fric);
    s.walls.planes.push_back(plane);
    dem::StepperOptions o;
    o.time_step = dt;
    auto stepper = dem::make_stepper(s, o);
    stepper->step(n_steps);
    return state(s);
  }

  State on_mesh(const Vec3 &hit, const Vec3 &velocity, const double fric, const Meshing meshing,
                std::size_t &max_contacts)
  {
    dem::System s = scene(hit, velocity);
    auto plate = PrescribedMotionPlugin::plane_grid(Vec3(-0.1, -0.1, 0), Vec3(0.2, 0, 0),
                                                    Vec3(0, 0.2, 0), 10, 10, meshing);
    dem::StepperOptions o;
    o.time_step = dt;
    coupling::StaggeredOptions so;
    so.surface = surface_parameters(fric);
    coupling::StaggeredScheme scheme(s, plate, o, so);
    EXPECT_EQ(scheme.n_substeps(), 1u);
    std::vector<dem::MeshContact> contacts;
    max_contacts = 0;
    for (unsigned long k = 0; k < n_steps; ++k)
      {
        scheme.advance(1);
        scheme.surface().contacts(s.particles.position[0], radius, contacts);
        max_contacts = std::max(max_contacts, contacts.size());
      }
    return state(s);
  }

  void compare(const char *what, const Vec3 &hit, const Vec3 &velocity, const double fric)
  {
    const State ref = on_plane(hit, velocity, fric);
    ASSERT_GT(ref.v.z(), 0.0) << "the reference sphere must have bounced";
    ASSERT_GT(ref.x.z(), radius) << "and left the surface";
    for (const Meshing m : {Meshing::triangles, Meshing::quads})
      {
        std::size_t max_contacts = 0;
        const State got = on_mesh(hit, velocity, fric, m, max_contacts);
        const char *mesh = m == Meshing::triangles ? "triangles" : "quads";
        SCOPED_TRACE(std::string(what) + " on " + mesh);
        EXPECT_EQ(max_contacts, 1u) << "one physical contact counts once";
        EXPECT_LE((got.v - ref.v).norm(), 1e-9 * ref.v.norm());
        EXPECT_LE((got.x - ref.x).norm(), 1e-9 * (dt * n_steps * velocity.norm()));
        if (fric > 0.0)
          {
            ASSERT_GT(ref.w.norm(), 1.0) << "friction must have spun the sphere";
            EXPECT_LE((got.w - ref.w).norm(), 1e-9 * ref.w.norm());
          }
        std::printf("%-34s %-9s rebound v = (%+.12f, %+.12f, %+.12f) m/s, |Δv|/|v| = %.1e\n", what,
                    mesh, got.v.x(), got.v.y(), got.v.z(), (got.v - ref.v).norm() / ref.v.norm());
      }
  }
} // namespace

// Grid nodes sit at multiples of 0.02 m; the cell [0, 0.02]² is split along y = x.
TEST(MeshBounce, FaceInterior)
{
  compare("face interior (0.013, 0.005)", Vec3(0.013, 0.005, 0), Vec3(0, 0, -1), 0.0);
}

TEST(MeshBounce, Edge)
{
  compare("edge (0.01, 0)", Vec3(0.01, 0.0, 0), Vec3(0, 0, -1), 0.0);
  compare("diagonal edge (0.01, 0.01)", Vec3(0.01, 0.01, 0), Vec3(0, 0, -1), 0.0);
}

TEST(MeshBounce, Vertex)
{
  compare("vertex (0, 0)", Vec3(0, 0, 0), Vec3(0, 0, -1), 0.0);
}

// Oblique at 0.5 m/s along x and −0.3 along y with FRIC = 0.3: touches down 1 mm before the
// vertex (0.02, 0.02) and slides about 2 mm during the contact, across the diagonal and the
// vertical edge; rotations (6 DOF) and the tangential history are compared too.
TEST(MeshBounce, ObliqueWithFrictionAcrossEdges)
{
  compare("oblique, friction, across edges", Vec3(0.019, 0.0205, 0), Vec3(0.5, -0.3, -1), 0.3);
  compare("oblique, friction, over a vertex", Vec3(-0.001, 0.0006, 0), Vec3(0.5, -0.3, -1), 0.3);
}
