// Results do not depend on the number of threads (StepperOptions::n_threads): the force loop
// writes one slot per neighbour entry and every particle gathers its entries, walls and body
// force in a fixed order, and the wall loads are summed over fixed blocks. A drum scene with
// friction, rolling resistance, damping, a spinning cylinder, two end plates, a bounded plate and
// gravity, run for 2000 steps on 1 and on 2 threads, must agree bitwise, compared by stable id.
#include <dem/system/stepper.h>
#include <dem/system/system.h>

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>

namespace
{
  struct DrumRun
  {
    dem::System s;
    std::unique_ptr<dem::Stepper> stepper;
  };

  void make_drum(DrumRun &run, const unsigned int n_threads)
  {
    dem::System &s = run.s;
    const unsigned glass = s.add_material({"glass", 1e7, 0.3, 2500.0});
    const unsigned steel = s.add_material({"steel", 2e8, 0.28, 7800.0});
    s.contact.particle.normk = 1.0; // K_n from κ and r, eq. (5): differs per pair
    s.contact.particle.ndamp = 0.3;
    s.contact.particle.tdamp = 0.2;
    s.contact.particle.fric = 0.4;
    s.contact.particle.fricr = 0.02;
    s.gravity = dem::Vec3(0, -9.81, 0);

    const double R = 0.05, L = 0.03; // drum radius and length (axis along z)
    dem::CylinderWall drum;
    drum.name = "drum";
    drum.axis = dem::Vec3::UnitZ();
    drum.radius = R;
    drum.side = dem::CylinderWall::Side::inside;
    drum.angular_velocity = dem::Vec3(0, 0, 3.0); // spins: the surface drags the particles
    drum.coupling = s.contact.particle;
    drum.coupling.fric = 0.6;
    s.walls.cylinders.push_back(drum);
    for (const double z : {0.0, L})
      {
        dem::PlaneWall cap = dem::PlaneWall::infinite(dem::Vec3(0, 0, z), dem::Vec3(0, 0, z == 0.0 ? 1.0 : -1.0));
        cap.name = z == 0.0 ? "front" : "back";
        cap.coupling = s.contact.particle;
        cap.pivot = dem::Vec3(0, 0, z);
        s.walls.planes.push_back(cap);
      }
    // a small bounded baffle inside the drum, touched on both faces and at its edges
    dem::PlaneWall baffle = dem::PlaneWall::rectangle(dem::Vec3(0.0, -0.025, 0.5 * L),
                                                      dem::Vec3::UnitX(), dem::Vec3::UnitZ(),
                                                      0.012, 0.01);
    baffle.name = "baffle";
    baffle.coupling = s.contact.particle;
    s.walls.planes.push_back(baffle);

    std::mt19937_64 rng(99);
    std::uniform_real_distribution<double> u(-1.0, 1.0), ur(0.8, 1.2);
    const double r0 = 0.0025, h = 2.04 * r0 * 1.2; // gaps ≤ 2 % of the largest diameter
    for (double x = -R + h; x < R - h; x += h)
      for (double y = -R + h; y < R - h; y += h)
        for (double z = 0.6 * h; z < L - 0.5 * h; z += h)
          {
            if (std::hypot(x, y) > R - 0.6 * h || std::abs(y + 0.025) < 0.6 * h)
              continue; // clear of the drum and the baffle
            const unsigned m = rng() % 3 == 0 ? steel : glass;
            const dem::Index i =
              s.add_particle(dem::Vec3(x, y, z), ur(rng) * r0, m, 1.5 * dem::Vec3(u(rng), u(rng), u(rng)));
            s.particles.angular_velocity[i] = 50.0 * dem::Vec3(u(rng), u(rng), u(rng));
          }
    dem::StepperOptions o;
    o.time_step_fraction = 0.2;
    o.n_threads = n_threads;
    run.stepper = dem::make_stepper(s, o);
  }
} // namespace

TEST(Threads, OneAndTwoThreadsAreBitwiseIdentical)
{
  DrumRun one, two;
  make_drum(one, 1);
  make_drum(two, 2);
  const dem::Index n = one.s.particles.n_particles();
  ASSERT_EQ(n, two.s.particles.n_particles());
  ASSERT_GT(n, 512u) << "at least two gathering blocks of 512";
  EXPECT_EQ(one.stepper->composition(), two.stepper->composition());
  EXPECT_TRUE(one.stepper->rotational());
  std::size_t contacts_seen = 0;
  for (int chunk = 0; chunk < 10; ++chunk)
    {
      one.stepper->step(200);
      two.stepper->step(200);
      contacts_seen += one.stepper->n_contacts();
    }
  std::printf("%u particles, 2000 steps of %.3g s: %zu contacts seen in 10 samples, %lu "
              "rebuilds; wall forces drum (%.4g %.4g %.4g) N, baffle (%.4g %.4g %.4g) N\n",
              n, one.stepper->time_step(), contacts_seen,
              one.stepper->phase_times().n_rebuilds, one.s.walls.cylinders[0].force.x(),
              one.s.walls.cylinders[0].force.y(), one.s.walls.cylinders[0].force.z(),
              one.s.walls.planes[2].force.x(), one.s.walls.planes[2].force.y(),
              one.s.walls.planes[2].force.z());
  EXPECT_GT(contacts_seen, n / 4); // a busy scene
  EXPECT_GT(one.s.walls.cylinders[0].force.norm(), 0.0);
  EXPECT_GT(one.stepper->phase_times().n_rebuilds, 1u);

  int mismatches = 0;
  const dem::ParticleStore &a = one.s.particles, &b = two.s.particles;
  for (dem::Index i = 0; i < n; ++i)
    {
      const dem::Index j = b.slot_of(a.id[i]);
      for (int d = 0; d < 3; ++d)
        {
          EXPECT_EQ(a.position[i][d], b.position[j][d]) << "id " << a.id[i];
          EXPECT_EQ(a.velocity[i][d], b.velocity[j][d]) << "id " << a.id[i];
          EXPECT_EQ(a.angular_velocity[i][d], b.angular_velocity[j][d]) << "id " << a.id[i];
          mismatches += a.position[i][d] != b.position[j][d] || a.velocity[i][d] != b.velocity[j][d] ||
                        a.angular_velocity[i][d] != b.angular_velocity[j][d];
        }
      if (mismatches > 10)
        break; // one broken scene does not need 10⁴ messages
    }
  for (unsigned int w = 0; w < one.s.walls.n_walls(); ++w)
    for (int d = 0; d < 3; ++d)
      {
        EXPECT_EQ(one.s.walls.common(w).force[d], two.s.walls.common(w).force[d]) << "wall " << w;
        EXPECT_EQ(one.s.walls.common(w).torque[d], two.s.walls.common(w).torque[d]) << "wall " << w;
      }
  EXPECT_EQ(one.stepper->contact_elastic_energy(), two.stepper->contact_elastic_energy());
}

TEST(Threads, ThreeThreadsSplittingTheRowsUnevenlyAreBitwiseIdentical)
{
  // Each thread takes one contiguous range of rows with an equal share of the neighbour entries
  // (the ranges end wherever the entries fall, not at block boundaries): three threads over the
  // drum, oversubscribing this 2-core machine, end where one thread does.
  DrumRun one, three;
  make_drum(one, 1);
  make_drum(three, 3);
  for (int chunk = 0; chunk < 5; ++chunk)
    {
      one.stepper->step(200);
      three.stepper->step(200);
    }
  const dem::ParticleStore &a = one.s.particles, &b = three.s.particles;
  ASSERT_EQ(a.n_particles(), b.n_particles());
  int mismatches = 0;
  for (dem::Index i = 0; i < a.n_particles() && mismatches < 10; ++i)
    {
      const dem::Index j = b.slot_of(a.id[i]);
      for (int d = 0; d < 3; ++d)
        if (a.position[i][d] != b.position[j][d] || a.velocity[i][d] != b.velocity[j][d] ||
            a.angular_velocity[i][d] != b.angular_velocity[j][d])
          {
            ADD_FAILURE() << "id " << a.id[i] << " component " << d << " differs";
            ++mismatches;
          }
    }
  for (unsigned int w = 0; w < one.s.walls.n_walls(); ++w)
    for (int d = 0; d < 3; ++d)
      EXPECT_EQ(one.s.walls.common(w).force[d], three.s.walls.common(w).force[d]) << "wall " << w;
}
