// The critical step and the accuracy of impacts at the accepted fractions (README "Time step").
//
// 1. Stability. The stepper's in-contact map for a linear oscillator of damping ratio ζ (velocity
//    Verlet) is rebuilt here as a 3×3 matrix on (x, v, a), for two dashpot velocities. Read as
//    vⁿ⁺¹ predicted from the last force, v^{n+1/2} + ½Δt Fⁿ/m (the stepper before; the limit the
//    critical step keeps as a margin): the spectral radius must be ≤ 1 just below
//    dem::critical_omega_dt(ζ) and > 1 just above (±0.1 %), and the central-difference form
//    (2/ω)(√(1+ζ²) − ζ) the critical step used before must be unstable for ζ > 0. Solved with the
//    contact's own force, as the stepper does now: stable up to ωΔt = 2 for every ζ.
//    Then the stepper itself: a sphere pressed into a floor by gravity, perturbed by 1 % of its
//    static overlap, stays in contact; at 0.98 of the critical step the perturbation must decay
//    (ζ = 0.3; the old critical step was 1.31 × the mesh-wall limit).
// 2. Accuracy. A sphere pair (not the wall of the error map: the linear law is scale-free, so the
//    map, measured on a sphere against a plane, applies to any K, m* and speed) collides with the
//    moment of touch swept over 16 phases of a step; the worst relative restitution error must
//    stay within the map's figure (dem::fraction_accuracy) + 10 %, at two fractions each:
//    NDAMP 0 at f = 0.1 and 0.2, NDAMP 0.3 at f = 0.05 and at the largest fraction the map calls
//    accurate (≤ 1 %). Undamped, the spring's onset/separation weight closes the rebound's energy
//    exactly (plain Verlet errs by up to (ωΔt)²/8 = 2 % in e at f = 0.2): the map reads round-off
//    there, so the pair is held to 1e-12 (round-off of a few hundred steps, far below any
//    discretisation error) rather than to 1.1 × the map's round-off.
#include <dem/contact/restitution.h>
#include <dem/system/stepper.h>
#include <dem/system/system.h>
#include <dem/system/time_step.h>

#include <Eigen/Eigenvalues>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace
{
  using dem::Vec3;

  /// `solved`: the dashpot's v^{n+1} solved with its own force (the stepper), else predicted from
  /// the last force (the critical step's margin).
  double spectral_radius(const double dt, const double z, const bool solved = false)
  {
    Eigen::Matrix3d m;
    const double h = 0.5 * dt;
    for (int c = 0; c < 3; ++c)
      {
        Eigen::Vector3d s = Eigen::Vector3d::Zero();
        s[c] = 1.0;
        const double vh = s[1] + h * s[2];      // v^{n+1/2}
        const double x = s[0] + dt * vh;        // x^{n+1}
        const double vp = solved ? (vh - h * x) / (1.0 + 2.0 * z * h) // v' = vh + h a'
                                 : vh + h * s[2];                     // predicted v^{n+1}
        const double a = -x - 2.0 * z * vp;     // ω = 1
        m.col(c) << x, vh + h * a, a;
      }
    return m.eigenvalues().cwiseAbs().maxCoeff();
  }

  /// Worst |e/e_ref − 1| of an equal-sphere collision over 16 phases of touch at fraction f.
  double worst_pair_error(const double ndamp, const double f)
  {
    const double r = 0.004, v0 = 0.7, e_ref =
        dem::restitution_linear(ndamp, dem::NormalForceSign::repulsive_only);
    double worst = 0.0;
    for (int k = 0; k < 16; ++k)
      {
        dem::System s;
        const unsigned mat = s.add_material({"m", 5e6, 0.25, 1200.0});
        s.contact.particle.normk = -300.0; // K_n = 300 N/m
        s.contact.particle.ndamp = ndamp;
        s.add_particle(Vec3(-r, 0, 0), r, mat, Vec3(0.5 * v0, 0, 0));
        s.add_particle(Vec3(r, 0, 0), r, mat, Vec3(-0.5 * v0, 0, 0));
        const double dt = f * dem::critical_time_step(s).limit;
        s.particles.position[1].x() += (k + 0.5) / 16.0 * v0 * dt; // touch inside a step
        dem::StepperOptions o;
        o.time_step = dt;
        o.n_threads = 1;
        auto stepper = dem::make_stepper(s, o);
        bool touched = false;
        double e = NAN;
        for (int n = 0; n < 100000; ++n)
          {
            stepper->step(1);
            const auto &p = s.particles;
            const double gap = (p.position[1] - p.position[0]).norm() - 2.0 * r;
            touched = touched || gap < 0.0;
            if (touched && gap > 0.0 && stepper->pair_contacts().empty())
              {
                e = (p.velocity[1].x() - p.velocity[0].x()) / v0;
                break;
              }
          }
        worst = std::max(worst, std::abs(e / e_ref - 1.0));
      }
    return worst;
  }
} // namespace

TEST(TimeStep, CriticalStepIsTheStabilityLimitOfTheScheme)
{
  for (const double z : {0.0, 0.1, 0.3, 0.5, 0.7})
    {
      const double limit = dem::critical_omega_dt(z);
      EXPECT_LE(spectral_radius(0.999 * limit, z), 1.0 + 1e-12) << "NDAMP " << z;
      EXPECT_GT(spectral_radius(1.001 * limit, z), 1.0) << "NDAMP " << z;
      if (z > 0.0)
        {
          EXPECT_GT(spectral_radius(2.0 * (std::sqrt(1.0 + z * z) - z), z), 1.0 + 1e-3)
              << "the central-difference limit is stable at NDAMP " << z;
        }
      // the solved dashpot: stable up to ωΔt = 2 whatever the damping, unstable beyond
      for (const double omega_dt : {0.5 * limit, 0.999 * limit, 1.5, 1.999})
        EXPECT_LE(spectral_radius(omega_dt, z, true), 1.0 + 1e-12)
            << "NDAMP " << z << ", omega dt " << omega_dt;
      EXPECT_GT(spectral_radius(2.001, z, true), 1.0) << "NDAMP " << z;
    }
}

TEST(TimeStep, PressedSphereIsStableJustBelowTheCriticalStep)
{
  const double r = 0.01, z = 0.3;
  dem::System s;
  const unsigned mat = s.add_material({"m", 1e7, 0.3, 2500.0});
  s.contact.particle.normk = -1000.0;
  s.contact.particle.ndamp = z;
  s.contact.sign = dem::NormalForceSign::tensile_allowed;
  s.gravity = Vec3(0, 0, -9.81);
  dem::PlaneWall floor = dem::PlaneWall::infinite(Vec3::Zero(), Vec3::UnitZ());
  floor.name = "floor";
  floor.coupling = s.contact.particle;
  // K_wall = 2000 N/m with m* = m is as stiff as the hypothetical pair of two such spheres
  // (K = 1000 N/m, m* = m/2) that the critical step also covers, so the floor is at the limit
  floor.coupling.normk = -2000.0;
  s.walls.planes.push_back(floor);
  s.add_particle(Vec3(0, 0, r), r, mat);
  const double m = s.particles.mass[0];
  const double d_static = m * 9.81 / 2000.0, delta = 0.01 * d_static;
  s.particles.position[0].z() = r - d_static - delta;
  dem::StepperOptions o;
  o.time_step_fraction = 0.98;
  o.n_threads = 1;
  auto stepper = dem::make_stepper(s, o);
  const double omega_dt = stepper->time_step() * std::sqrt(2000.0 / m);
  EXPECT_NEAR(omega_dt, 0.98 * dem::critical_omega_dt(z), 1e-9);
  stepper->step(400);
  const double left = std::abs(r - s.particles.position[0].z() - d_static);
  std::printf("omega dt = %.4f: perturbation %.3e -> %.3e of the static overlap after 400 steps\n",
              omega_dt, delta / d_static, left / d_static);
  EXPECT_LT(left, 1e-3 * delta);
}

TEST(TimeStep, RestitutionAtTheAcceptedFractionsIsWithinTheMap)
{
  struct Point
  {
    double ndamp, f;
  };
  const double f_accurate =
      dem::fraction_accuracy(dem::NormalModel::linear_lsdyna, 0.3, 0.1).largest_accurate_fraction;
  for (const Point p : {Point{0.0, 0.1}, Point{0.0, 0.2}, Point{0.3, 0.05}, Point{0.3, f_accurate}})
    {
      const dem::FractionAccuracy map =
          dem::fraction_accuracy(dem::NormalModel::linear_lsdyna, p.ndamp, p.f);
      const double measured = worst_pair_error(p.ndamp, p.f);
      std::printf("NDAMP %.1f f = %.4f: worst restitution error %.3e (error map %.3e)\n", p.ndamp,
                  p.f, measured, map.restitution_error);
      EXPECT_LE(measured, std::max(1.1 * map.restitution_error, 1e-12))
          << "NDAMP " << p.ndamp << ", f " << p.f;
      EXPECT_LE(measured, 0.011) << "NDAMP " << p.ndamp << ", f " << p.f;
    }
}
