// The energy balance closes: KE + PE + contact elastic energy + dissipated − wall work stays
// constant (dem/system/energy.h explains how the dissipation is defined), checked every step at
// two time steps, and the tally is compared with closed forms:
//   (a) a damped head-on impact (sphere–plane and sphere–sphere, linear law, repulsive-only):
//       the normal dashpots dissipate ½ m* v² (1 − e²), e = restitution_linear(NDAMP);
//   (b) a sphere launched sliding on a plane starts rolling at 5/7 v0: friction dissipates
//       ½ m v0² · 2/7; and a sphere at rest on a conveyor belt moving at V is dragged up to
//       2/7 V: the belt does the work m V² · 2/7, half of it dissipated by friction;
//   (c) a small frictional, rolling-friction bed settling under gravity.
// The balance error is the largest |E(t) − E(0)| over the run, relative to the energy scale of the
// case (initial kinetic energy, or the energy dissipated in the bed).
#include <dem/contact/restitution.h>
#include <dem/core/error.h>
#include <dem/system/energy.h>
#include <dem/system/stepper.h>
#include <dem/system/system.h>

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <memory>
#include <numbers>
#include <random>
#include <utility>

namespace
{
  using dem::Vec3;
  constexpr double g = 9.81;

  struct Scene
  {
    dem::System system;
    std::unique_ptr<dem::Stepper> stepper;
  };

  /// Steps `n` times and returns the largest |E − E(0)| of the balance over the steps.
  double run_balance(Scene &sc, const unsigned long n)
  {
    const double e0 = dem::energy_balance(sc.system, *sc.stepper).total();
    double worst = 0.0;
    for (unsigned long s = 0; s < n; ++s)
      {
        sc.stepper->step(1);
        worst = std::max(worst, std::abs(dem::energy_balance(sc.system, *sc.stepper).total() - e0));
      }
    return worst;
  }

  dem::StepperOptions options(const double dt)
  {
    dem::StepperOptions o;
    o.time_step = dt;
    o.n_threads = 1;
    o.energy = dem::EnergyTracking::on;
    return o;
  }

  // --- (a) damped normal impact ---
  constexpr double r_impact = 0.01, k_impact = 1e5, ndamp = 0.3, v_impact = 1.0;

  /// Contact duration scale π/ω_d of the linear oscillator of stiffness K and mass m*.
  double contact_time(const double m_eff)
  {
    return std::numbers::pi / (std::sqrt(k_impact / m_eff) * std::sqrt(1.0 - ndamp * ndamp));
  }

  struct ImpactResult
  {
    double dissipated, expected, balance_error, scale;
    double final_error; ///< |balance − its start| after the impact, the contact open [J]
  };

  ImpactResult impact(const bool against_wall, const double steps_per_contact,
                      const dem::NormalForceSign sign = dem::NormalForceSign::repulsive_only)
  {
    Scene sc;
    dem::System &s = sc.system;
    s.contact.sign = sign;
    const unsigned m = s.add_material({"steel", 2e11, 0.3, 7800.0});
    s.contact.particle.normk = -k_impact;
    s.contact.particle.ndamp = ndamp;
    const double mass = 4.0 / 3.0 * std::numbers::pi * std::pow(r_impact, 3) * 7800.0;
    const double m_eff = against_wall ? mass : 0.5 * mass;
    const double dt = contact_time(m_eff) / steps_per_contact;
    const double gap = 0.37 * v_impact * dt; // first touch inside a step
    if (against_wall)
      {
        auto wall = dem::PlaneWall::infinite(Vec3::Zero(), Vec3::UnitZ());
        wall.name = "plate";
        wall.coupling = s.contact.particle;
        s.walls.planes.push_back(wall);
        s.add_particle(Vec3(0, 0, r_impact + gap), r_impact, m, Vec3(0, 0, -v_impact));
      }
    else
      {
        // closing speed v_impact: each moves at v/2
        s.add_particle(Vec3(0, 0, 0), r_impact, m, Vec3(0, 0, 0.5 * v_impact));
        s.add_particle(Vec3(0, 0, 2 * r_impact + gap), r_impact, m, Vec3(0, 0, -0.5 * v_impact));
      }
    sc.stepper = dem::make_stepper(s, options(dt));
    const auto n = static_cast<unsigned long>(3.0 * steps_per_contact);
    const double b0 = dem::energy_balance(s, *sc.stepper).total();
    const double err = run_balance(sc, n);
    const double final_error = std::abs(dem::energy_balance(s, *sc.stepper).total() - b0);
    const double e = dem::restitution_linear(ndamp, sign);
    const dem::EnergyTally &t = sc.stepper->energy_tally();
    EXPECT_EQ(sc.stepper->n_contacts(), 0u);
    EXPECT_EQ(t.tangential_damping + t.friction + t.rolling_friction, 0.0);
    EXPECT_EQ(t.work(), 0.0); // the plane does not move
    const double ke0 = 0.5 * m_eff * v_impact * v_impact;
    return {t.normal_damping, ke0 * (1.0 - e * e), err, ke0, final_error};
  }
} // namespace

// Measured: dissipated / closed form − 1 = 2.9e-4 at t_c/50 and 1.8e-5 at t_c/200 (the restitution
// error of the scheme; 6.4e-4 and 3.9e-5 before the dashpot solved its own velocity and the
// onset's lag was taken out), the largest balance error during the impact 9.9e-4 and 6.3e-5 of the
// impact energy (the trapezoidal booking runs half a step behind the kinetic energy while the
// dashpot acts), and after the impact, the contact open, 1.9e-5 at t_c/50 (3.5e-7 at t_c/200) —
// the same for the plane and the pair. Before the dissipation was booked again with the velocity of t^{n+1}
// (StepperImpl::rebook_dissipation, energy.h) the balance drifted by the O(Δt²) error of booking
// it with the predicted velocity the dashpot reads, all of one sign: 1.9e-3 and 1.1e-4 at the
// largest, 2.76e-3 and 1.7e-4 after the impact at t_c/50 and t_c/200, and the restitution
// error was 3.3e-3. Tolerances: dissipation 0.5 % at t_c/50, largest balance error 0.3 % and
// both shrinking at second order (t_c/200: below 0.1 × the t_c/50 error; second order gives
// 1/16), the balance after the impact 1e-4 of the impact energy at t_c/50.
//
// The same with the tensile convention (the dashpot acts until the overlap is back to zero, and
// the first step out of contact applies its tail, ContactLaw::separation_tail_force(), booked
// like the dashpot): dissipated / closed form − 1 = 1.1e-4 at t_c/50 (5.2e-6 at t_c/200; before
// this pass 6.8e-4, 4.4e-5), the balance after the impact 2.1e-5 of the impact energy, under the
// same tolerances.
TEST(EnergyBalance, DampedNormalImpact)
{
  for (const auto sign : {dem::NormalForceSign::repulsive_only, dem::NormalForceSign::tensile_allowed})
  for (const bool wall : {true, false})
    {
      const ImpactResult coarse = impact(wall, 50.0, sign), fine = impact(wall, 200.0, sign);
      std::printf("%s\n", sign == dem::NormalForceSign::tensile_allowed ? "tensile allowed"
                                                                         : "repulsive only");
      const double err_coarse = std::abs(coarse.dissipated / coarse.expected - 1.0);
      const double err_fine = std::abs(fine.dissipated / fine.expected - 1.0);
      std::printf("  %s: dissipated / closed form - 1 = %.2e (t_c/50), %.2e (t_c/200); balance "
                  "error / KE0 = %.2e, %.2e\n",
                  wall ? "sphere-plane " : "sphere-sphere", err_coarse, err_fine,
                  coarse.balance_error / coarse.scale, fine.balance_error / fine.scale);
      EXPECT_LT(err_coarse, 5e-3);
      EXPECT_LT(err_fine, 0.1 * err_coarse);
      EXPECT_LT(coarse.balance_error / coarse.scale, 3e-3);
      EXPECT_LT(fine.balance_error, 0.1 * coarse.balance_error);
      std::printf("  %s: balance error after the impact / KE0 = %.2e (t_c/50), %.2e (t_c/200)\n",
                  wall ? "sphere-plane " : "sphere-sphere", coarse.final_error / coarse.scale,
                  fine.final_error / fine.scale);
      EXPECT_LT(coarse.final_error / coarse.scale, 1e-4);
    }
}

namespace
{
  // --- (b) sliding and rolling on a plane ---
  constexpr double r_roll = 0.01, k_roll = 1e5, mu = 0.3;

  struct RollResult
  {
    dem::EnergyTally tally;
    double mass, balance_error;
  };

  /// A sphere resting on z = 0 at its static overlap, sliding at v0 along x, on a floor whose
  /// surface moves at `belt` along x; runs three times the slip-to-roll time of the relative
  /// slip speed |v0 − belt|.
  RollResult roll(const double v0, const double belt, const double dt_fraction,
                  const bool hertz = false)
  {
    Scene sc;
    dem::System &s = sc.system;
    const unsigned m = s.add_material({"steel", hertz ? 1e8 : 2e11, 0.3, 2500.0});
    s.gravity = Vec3(0, 0, -g);
    auto floor = dem::PlaneWall::infinite(Vec3::Zero(), Vec3::UnitZ());
    floor.name = "belt";
    floor.coupling.normk = -k_roll;
    floor.coupling.ndamp = 0.5;
    floor.coupling.tdamp = 0.3;
    floor.coupling.fric = mu;
    floor.surface_velocity = Vec3(belt, 0, 0);
    const double mass = 4.0 / 3.0 * std::numbers::pi * std::pow(r_roll, 3) * 2500.0;
    double overlap = mass * g / k_roll;
    if (hertz)
      {
        // Hertz–Mindlin with Tsuji damping (e = 0.3) and TDAMP = 0.3 of the Mindlin spring;
        // static overlap (3 m g / (4 E* √r))^(2/3), E* = E / (2(1 − ν²)) against a wall of the
        // same material
        s.contact.normal = dem::NormalModel::hertz;
        floor.coupling.restitution = 0.3;
        floor.material = static_cast<int>(m);
        const double e_star = 1e8 / (2 * (1 - 0.09));
        overlap = std::pow(3 * mass * g / (4 * e_star * std::sqrt(r_roll)), 2.0 / 3.0);
      }
    s.walls.planes.push_back(floor);
    s.contact.particle = floor.coupling;
    s.add_particle(Vec3(0, 0, r_roll - overlap), r_roll, m, Vec3(v0, 0, 0));
    dem::StepperOptions o = options(0.0);
    o.time_step_fraction = dt_fraction;
    sc.stepper = dem::make_stepper(s, o);
    const double t_star = 2.0 * std::abs(v0 - belt) / (7.0 * mu * g);
    const double err = run_balance(sc, static_cast<unsigned long>(3.0 * t_star /
                                                                  sc.stepper->time_step()));
    return {sc.stepper->energy_tally(), mass, err};
  }
} // namespace

// Sliding to rolling: the slip falls at (7/2) μ g and the sphere ends rolling at 5/7 v0 with
// 5/7 of its kinetic energy; the other 2/7 is friction. What the tangential dashpot dissipates
// after the contact sticks (the spring's small oscillation) is booked apart and is below 0.1 % of
// it. Tolerances: friction = ½ m v0² · 2/7 to 0.2 % at both steps (the closed form ignores the
// 1e-4 r static overlap and the start-up of the normal contact); balance error below 0.1 % of
// ½ m v0², smaller at the finer step.
TEST(EnergyBalance, SlidingToRollingFriction)
{
  const double v0 = 1.0;
  double previous_error = 1e300;
  for (const double fraction : {0.1, 0.025})
    {
      const RollResult r = roll(v0, 0.0, fraction);
      const double ke0 = 0.5 * r.mass * v0 * v0;
      std::printf("  dt = %.3f t_crit: friction / (2/7 KE0) - 1 = %.2e, tangential damping / KE0 "
                  "= %.2e, normal damping / KE0 = %.2e, balance error / KE0 = %.2e\n",
                  fraction, r.tally.friction / (ke0 * 2.0 / 7.0) - 1.0,
                  r.tally.tangential_damping / ke0, r.tally.normal_damping / ke0,
                  r.balance_error / ke0);
      EXPECT_NEAR(r.tally.friction, ke0 * 2.0 / 7.0, 2e-3 * ke0 * 2.0 / 7.0);
      EXPECT_LT(r.tally.tangential_damping, 1e-3 * ke0);
      EXPECT_EQ(r.tally.rolling_friction, 0.0);
      EXPECT_EQ(r.tally.work(), 0.0);
      EXPECT_LT(r.balance_error, 1e-3 * ke0);
      EXPECT_LT(r.balance_error, previous_error);
      previous_error = r.balance_error;
    }
}

// A sphere at rest on a belt moving at V: friction μ m g drags it (dv/dt = μg) and spins it
// backwards (dω/dt = −5μg/(2r)) until its contact point moves with the belt, (7/2)μg t* = V, at
// v = 2V/7, ω = −5V/(7r). The belt does the work μ m g · V · t* = ½ m V² · 4/7; the sphere then
// holds ½ m V² · 2/7 (translation 4/49, rotation 10/49) and friction dissipated the other
// ½ m V² · 2/7. Tolerance 0.2 %; balance error below 0.1 % of ½ m V².
TEST(EnergyBalance, ConveyorBeltDoesWork)
{
  const double belt = 1.0;
  for (const double fraction : {0.1, 0.025})
    {
      const RollResult r = roll(0.0, belt, fraction);
      const double w_expected = r.mass * belt * belt * 2.0 / 7.0;
      const double ke_belt = 0.5 * r.mass * belt * belt;
      std::printf("  dt = %.3f t_crit: wall work / (2/7 m V^2) - 1 = %.2e, friction / (2/7 "
                  "KE_V) - 1 = %.2e, balance error / KE_V = %.2e\n",
                  fraction, r.tally.wall_work / w_expected - 1.0,
                  r.tally.friction / (ke_belt * 2.0 / 7.0) - 1.0, r.balance_error / ke_belt);
      EXPECT_NEAR(r.tally.wall_work, w_expected, 2e-3 * w_expected);
      EXPECT_NEAR(r.tally.friction, ke_belt * 2.0 / 7.0, 2e-3 * ke_belt * 2.0 / 7.0);
      EXPECT_EQ(r.tally.mesh_wall_work, 0.0);
      EXPECT_LT(r.balance_error, 1e-3 * ke_belt);
    }
}

namespace
{
  // --- (c) a settling bed ---
  struct BedResult
  {
    dem::EnergyTally tally;
    double balance_error, kinetic_end;
  };

  BedResult bed(const double dt_fraction, const bool hertz = false)
  {
    Scene sc;
    dem::System &s = sc.system;
    const unsigned m = s.add_material({"grain", 1e7, 0.3, 2500.0});
    s.gravity = Vec3(0, 0, -g);
    dem::InteractionParameters card;
    if (hertz)
      {
        s.contact.normal = dem::NormalModel::hertz;
        card.restitution = 0.5;
      }
    card.normk = -2000.0;
    card.ndamp = 0.3;
    card.tdamp = 0.3;
    card.fric = 0.4;
    card.fricr = 0.05;
    s.contact.particle = card;
    const double side = 0.02;
    for (const auto &[origin, normal] :
         {std::pair{Vec3(0, 0, 0), Vec3(0, 0, 1)}, std::pair{Vec3(0, 0, 0), Vec3(1, 0, 0)},
          std::pair{Vec3(side, 0, 0), Vec3(-1, 0, 0)}, std::pair{Vec3(0, 0, 0), Vec3(0, 1, 0)},
          std::pair{Vec3(0, side, 0), Vec3(0, -1, 0)}})
      {
        auto w = dem::PlaneWall::infinite(origin, normal);
        w.coupling = card;
        if (hertz)
          w.material = static_cast<int>(m);
        s.walls.planes.push_back(w);
      }
    std::mt19937_64 rng(3);
    std::uniform_real_distribution<double> jitter(-3e-4, 3e-4), speed(-0.1, 0.1);
    for (int k = 0; k < 3; ++k)
      for (int j = 0; j < 4; ++j)
        for (int i = 0; i < 4; ++i)
          s.add_particle(Vec3(0.0025 + 0.005 * i + jitter(rng), 0.0025 + 0.005 * j + jitter(rng),
                              0.003 + 0.0052 * k),
                         0.002 + jitter(rng), m, Vec3(speed(rng), speed(rng), speed(rng)));
    dem::StepperOptions o = options(0.0);
    o.time_step_fraction = dt_fraction;
    sc.stepper = dem::make_stepper(s, o);
    const double err = run_balance(sc, static_cast<unsigned long>(0.25 / sc.stepper->time_step()));
    return {sc.stepper->energy_tally(), err, s.particles.kinetic_energy()};
  }
} // namespace

// 48 spheres dropped into a box settle in 0.25 s; every dissipation channel is active. Measured
// balance error: 6.1e-3 of the energy dissipated at Δt = 0.1 t_crit, 5.1e-4 at 0.025 t_crit
// (radius lever arm, each sphere's own rolling radius; the bed is chaotic, so the coarse figure
// moves with any change of the trajectory: 2.2e-3 with the contact-point lever and R*). Two parts
// of it are first order: the chatter of the constant-torque rolling model once rolling has
// stopped, and the transitions between sticking and sliding (energy.h). Tolerance: 1 % at the
// coarse step, 0.2 % at the fine one, and smaller at the finer one.
TEST(EnergyBalance, SettlingBedWithFrictionAndRollingFriction)
{
  double previous = 1e300;
  for (const double fraction : {0.1, 0.025})
    {
      const BedResult b = bed(fraction);
      const double d = b.tally.dissipated();
      std::printf("  dt = %.3f t_crit: dissipated %.4e J (normal %.3e, tangential %.3e, friction "
                  "%.3e, rolling %.3e), KE at end %.2e J, balance error / dissipated = %.2e\n",
                  fraction, d, b.tally.normal_damping, b.tally.tangential_damping,
                  b.tally.friction, b.tally.rolling_friction, b.kinetic_end,
                  b.balance_error / d);
      EXPECT_GT(b.tally.normal_damping, 0.0);
      EXPECT_GT(b.tally.tangential_damping, 0.0);
      EXPECT_GT(b.tally.friction, 0.0);
      EXPECT_GT(b.tally.rolling_friction, 0.0);
      EXPECT_LT(b.balance_error, (fraction > 0.05 ? 1e-2 : 2e-3) * d);
      EXPECT_LT(b.balance_error / d, previous);
      previous = b.balance_error / d;
    }
}

// Without tracking the stepper keeps no tally, and energy_balance() says so.
TEST(EnergyBalance, OffByDefault)
{
  dem::System s;
  const unsigned m = s.add_material({"steel", 2e11, 0.3, 7800.0});
  s.add_particle(Vec3::Zero(), 0.01, m, Vec3(1, 0, 0));
  auto stepper = dem::make_stepper(s);
  stepper->step(10);
  EXPECT_EQ(stepper->energy_tracking(), dem::EnergyTracking::off);
  EXPECT_EQ(stepper->energy_tally().dissipated(), 0.0);
  EXPECT_THROW(dem::energy_balance(s, *stepper), dem::InvalidParameter);
}

// Hertz–Mindlin, whose tangential stiffness k_t = 8G*√(R*d) changes with the overlap: the tally
// books ½|ξ|²Δk_t as tangential_stiffness_work (energy.h). Sliding to rolling ends with 5/7 of the
// energy, friction = 2/7 KE0 to 1e-3, and the balance closes to 1e-3 of KE0 (before that term and
// the slider fix, friction read 1.24 KE0 and the balance jumped by +0.97 KE0).
TEST(EnergyBalanceHertz, SlidingToRollingFriction)
{
  const double v0 = 1.0;
  for (const double fraction : {0.1, 0.025})
    {
      const RollResult r = roll(v0, 0.0, fraction, true);
      const double ke0 = 0.5 * r.mass * v0 * v0;
      std::printf("  hertz, dt = %.3f t_crit: friction / (2/7 KE0) - 1 = %.2e, tangential damping "
                  "/ KE0 = %.2e, stiffness work / KE0 = %.2e, balance error / KE0 = %.2e\n",
                  fraction, r.tally.friction / (ke0 * 2.0 / 7.0) - 1.0,
                  r.tally.tangential_damping / ke0, r.tally.tangential_stiffness_work / ke0,
                  r.balance_error / ke0);
      EXPECT_NEAR(r.tally.friction + r.tally.tangential_damping, ke0 * 2.0 / 7.0,
                  1e-3 * ke0 * 2.0 / 7.0);
      EXPECT_LT(r.balance_error, 1e-3 * ke0);
    }
}

// A settling Hertz–Mindlin bed with friction and rolling friction: the balance closes to 2e-3 of
// the energy dissipated at 0.025 t_crit (measured 3.5e-4) and 5e-3 at 0.1 t_crit (3.8e-3), and it
// shrinks with Δt (it drifted +10.7 % before the stiffness-work term).
TEST(EnergyBalanceHertz, SettlingBedWithFriction)
{
  double previous = 1e300;
  for (const double fraction : {0.1, 0.025})
    {
      const BedResult b = bed(fraction, true);
      const double d = b.tally.dissipated();
      std::printf("  hertz bed, dt = %.3f t_crit: dissipated %.4e J, stiffness work %.3e J, "
                  "balance error / dissipated = %.2e\n",
                  fraction, d, b.tally.tangential_stiffness_work, b.balance_error / d);
      EXPECT_GT(b.tally.friction, 0.0);
      EXPECT_LT(b.balance_error, (fraction > 0.05 ? 5e-3 : 2e-3) * d);
      EXPECT_LT(b.balance_error / d, previous);
      previous = b.balance_error / d;
    }
}
