// Conservation laws of the integrator and the contact laws:
// (a) an elastic gas (linear law, NDAMP = FRIC = FRICR = 0) in a box of six infinite planes keeps
//     its total energy, kinetic + contact elastic, and runs with 3 DOF, without a systematic
//     drift at the default Critical fraction; an undamped impact, isolated or under gravity,
//     returns its energy to round-off whatever the phase of touch (the boundary spring weight);
// (b) a free cluster with friction, rolling resistance and damping (6 DOF) keeps its linear and
//     angular momentum to round-off.
#include <dem/system/stepper.h>
#include <dem/system/system.h>
#include <dem/system/time_step.h>

#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <random>
#include <string>
#include <vector>

namespace
{
  bool ends_with(const std::string &s, const std::string &tail)
  {
    return s.size() >= tail.size() && s.compare(s.size() - tail.size(), tail.size(), tail) == 0;
  }
} // namespace

namespace
{
  /// 1000 equal spheres, packing fraction 0.2, random velocities (seed fixed), in a closed box of
  /// six inward-facing infinite planes; runs for `duration` [s] at Δt = fraction × t_crit and
  /// returns the largest |E − E0|/E0 of E = KE + contact elastic energy, sampled every 500 steps.
  double elastic_gas_energy_error(const double fraction, const double duration)
  {
    dem::System s;
    const unsigned m = s.add_material({"glass", 1e7, 0.3, 2500.0});
    dem::InteractionParameters law;
    law.normk = -1.0e5; // K_n [N/m]
    law.ndamp = 0.0;
    law.tdamp = 0.0;
    law.fric = 0.0;
    law.fricr = 0.0;
    s.contact.particle = law;

    const int n_side = 10;
    const double r = 0.01;
    const double phi = 0.2;
    const double box = std::cbrt(n_side * n_side * n_side * 4.0 / 3.0 * M_PI * r * r * r / phi);
    const double spacing = box / n_side; // 2.76 d: the lattice starts without contacts
    std::mt19937_64 rng(20240611);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    for (int i = 0; i < n_side; ++i)
      for (int j = 0; j < n_side; ++j)
        for (int k = 0; k < n_side; ++k)
          s.add_particle(dem::Vec3((i + 0.5) * spacing, (j + 0.5) * spacing, (k + 0.5) * spacing),
                         r, m, dem::Vec3(u(rng), u(rng), u(rng)));
    for (int d = 0; d < 3; ++d)
      for (const double side : {0.0, 1.0})
        {
          dem::Vec3 origin = dem::Vec3::Zero(), normal = dem::Vec3::Zero();
          origin[d] = side * box;
          normal[d] = side == 0.0 ? 1.0 : -1.0; // facing inward
          dem::PlaneWall w = dem::PlaneWall::infinite(origin, normal);
          w.name = "box " + std::to_string(2 * d + int(side));
          w.coupling = law;
          s.walls.planes.push_back(w);
        }

    dem::StepperOptions o;
    o.time_step_fraction = fraction;
    o.n_threads = 1;
    auto stepper = dem::make_stepper(s, o);
    // a frictionless scene without rolling resistance is a central force system: 3 DOF
    EXPECT_FALSE(stepper->rotational());
    EXPECT_TRUE(ends_with(stepper->composition(), "3 DOF")) << stepper->composition();

    const double e0 = s.particles.kinetic_energy() + stepper->contact_elastic_energy();
    double worst = 0.0;
    std::size_t contacts_seen = 0;
    const auto t0 = std::chrono::steady_clock::now();
    const unsigned long chunk = 500;
    const unsigned long n_steps =
      chunk * static_cast<unsigned long>(std::ceil(duration / stepper->time_step() / chunk));
    for (unsigned long done = 0; done < n_steps; done += chunk)
      {
        stepper->step(chunk);
        const double e = s.particles.kinetic_energy() + stepper->contact_elastic_energy();
        worst = std::max(worst, std::abs(e - e0) / e0);
        contacts_seen += stepper->n_contacts();
      }
    const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const dem::PhaseTimes &pt = stepper->phase_times();
    std::printf("elastic gas: %lu steps of %.3g s (%.3g t_crit), %.2f s wall clock (force %.2f, "
                "neighbour %.2f, integrate %.2f), %lu rebuilds, mean contacts %.1f, largest "
                "|E - E0|/E0 = %.2e\n",
                n_steps, stepper->time_step(), fraction, seconds, pt.force, pt.neighbor,
                pt.integrate, pt.n_rebuilds, double(contacts_seen) / (n_steps / chunk), worst);
    EXPECT_GT(contacts_seen, 0u); // the gas does collide
    return worst;
  }
} // namespace

// Without damping, friction or rolling resistance every force is conservative (the linear
// spring, eq. 5, with energy ½K_n d²), so KE + Σ½K_n d² is constant up to the integrator's
// error, which for velocity Verlet is O((ω Δt)²) of the energy held by the contacts.
// Δt = 0.02 t_crit for 1e5 steps (0.92 s, ~80 collisions per sphere): drift below 1e-4
// (measured 4.1e-5); the same time at 0.04 t_crit: 2.8e-4, i.e. the error shrinks by ~7× when
// Δt halves (second order or better; the chaotic gas follows different trajectories).
TEST(Conservation, ElasticGasInClosedBoxKeepsTotalEnergy)
{
  const double duration = 100000 * 9.15e-6; // 1e5 steps at 0.02 t_crit
  const double coarse = elastic_gas_energy_error(0.04, duration);
  const double fine = elastic_gas_energy_error(0.02, duration);
  // total energy KE + contact elastic energy: conserved to 1e-4 relative over 1e5 steps
  EXPECT_LT(fine, 1e-4);
  EXPECT_LT(coarse, 1e-3);
  // and the error shrinks with Δt (second order would be a factor 4)
  EXPECT_LT(fine, 0.5 * coarse);
}

namespace
{
  /// One undamped linear impact (NDAMP = 0) at Critical fraction `fraction`, first touch at
  /// `phase` of a step: a sphere dropped on a plane (with `gravity` along −z) or two spheres
  /// meeting at `incidence` (the angle between the relative velocity and the line of centres
  /// at touch). Returns the relative change of KE + potential energy from before the touch to
  /// after the separation, both taken with no contact.
  double undamped_impact_energy_change(const bool wall, const double fraction, const double phase,
                                       const double gravity, const double incidence)
  {
    dem::System s;
    const unsigned m = s.add_material({"glass", 1e7, 0.3, 2500.0});
    s.contact.particle.normk = 1.0; // K = κ r (eq. 5), pairs K/2
    s.contact.particle.ndamp = 0.0;
    s.gravity = dem::Vec3(0, 0, -gravity);
    const double r = 0.01, v = 2.0;
    const dem::Vec3 dir(std::sin(incidence), 0.0, -std::cos(incidence));
    if (wall)
      {
        dem::PlaneWall floor = dem::PlaneWall::infinite(dem::Vec3::Zero(), dem::Vec3::UnitZ());
        floor.name = "floor";
        floor.coupling = s.contact.particle;
        s.walls.planes.push_back(floor);
        s.add_particle(dem::Vec3(0, 0, r), r, m, v * dir);
      }
    else
      {
        // j below i, i moving at v·dir relative to j: the line of centres is z at touch
        s.add_particle(dem::Vec3(0, 0, r), r, m, 0.5 * v * dir);
        s.add_particle(dem::Vec3(0, 0, -r), r, m, -0.5 * v * dir);
      }
    dem::StepperOptions o;
    o.time_step_fraction = fraction;
    o.n_threads = 1;
    const double dt = dem::critical_time_step(s).limit * fraction;
    // back along the path so that touch falls at `phase` of a step, two steps from now
    const double back = (2.0 - phase) * dt;
    if (wall)
      s.particles.position[0] -= back * v * dir;
    else
      {
        s.particles.position[0] -= back * 0.5 * v * dir;
        s.particles.position[1] += back * 0.5 * v * dir;
      }
    auto stepper = dem::make_stepper(s, o);
    const double e0 = s.mechanical_energy();
    bool touched = false;
    for (long n = 0; n < 100000; ++n)
      {
        stepper->step(1);
        const bool touching =
          wall ? !s.walls.planes[0].force.isZero(0.0) : stepper->n_contacts() > 0;
        touched = touched || touching;
        if (touched && !touching)
          return s.mechanical_energy() / e0 - 1.0;
      }
    ADD_FAILURE() << "the impact did not end";
    return 1.0;
  }

  /// The 1000-sphere gas of elastic_gas_energy_error() (packing fraction 0.2), run for `steps`
  /// at `fraction`: the change of the mean of KE + contact elastic energy from the first fifth of
  /// the run to the last, per 1e5 steps, over the initial energy (the mean smooths the O((ωΔt)²)
  /// oscillation of the contacts that are open at the sample).
  double elastic_gas_drift(const double fraction, const long steps)
  {
    dem::System s;
    const unsigned m = s.add_material({"glass", 1e7, 0.3, 2500.0});
    dem::InteractionParameters law;
    law.normk = -1.0e5;
    law.ndamp = law.tdamp = law.fric = law.fricr = 0.0;
    s.contact.particle = law;
    const int n_side = 10;
    const double r = 0.01, phi = 0.2;
    const double box = std::cbrt(n_side * n_side * n_side * 4.0 / 3.0 * M_PI * r * r * r / phi);
    const double spacing = box / n_side;
    std::mt19937_64 rng(20240611);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    for (int i = 0; i < n_side; ++i)
      for (int j = 0; j < n_side; ++j)
        for (int k = 0; k < n_side; ++k)
          s.add_particle(dem::Vec3((i + 0.5) * spacing, (j + 0.5) * spacing, (k + 0.5) * spacing),
                         r, m, dem::Vec3(u(rng), u(rng), u(rng)));
    for (int d = 0; d < 3; ++d)
      for (const double side : {0.0, 1.0})
        {
          dem::Vec3 origin = dem::Vec3::Zero(), normal = dem::Vec3::Zero();
          origin[d] = side * box;
          normal[d] = side == 0.0 ? 1.0 : -1.0;
          dem::PlaneWall w = dem::PlaneWall::infinite(origin, normal);
          w.name = "box " + std::to_string(2 * d + int(side));
          w.coupling = law;
          s.walls.planes.push_back(w);
        }
    dem::StepperOptions o;
    o.time_step_fraction = fraction;
    o.n_threads = 1;
    auto stepper = dem::make_stepper(s, o);
    const double e0 = s.particles.kinetic_energy();
    const long every = 10, samples = steps / every, window = samples / 5;
    double first = 0.0, last = 0.0;
    for (long k = 0; k < samples; ++k)
      {
        stepper->step(every);
        const double e = s.particles.kinetic_energy() + stepper->contact_elastic_energy();
        if (k < window)
          first += e / window;
        if (k >= samples - window)
          last += e / window;
      }
    return (last - first) / e0 * (1e5 / (static_cast<double>(every) * (samples - window)));
  }
} // namespace

// Velocity Verlet keeps Σ ½m|v^{n+1/2}|² + Σ ½K xⁿxⁿ⁺¹ (x the overlap) exactly while the force of
// each contact is −Kx; only a contact's first and last step break it, by up to (ωΔt)²/4 of the
// impact energy each, and ContactLaw::boundary_spring_weight closes both. Before this test the
// exit used the entry's root with the predicted |ḋ| of t^{n+1}, which exceeds the rate that
// carries the contact out by ½(ωΔt)²(1+σ)|ḋ|: every rebound lost (ωΔt)⁴σ²(1−σ²)/2 of its normal
// energy (σ the part of the last step in contact): measured before, worst over 16 phases 1.9e-4
// at f = 0.1 and 1.8e-2 at f = 0.3 head-on (plane or pair), 4.8e-5 and 4.5e-3 at 60°; with
// gravity the entry is off by O((ωΔt)² g Δt/v) unless the weight accounts for the other forces
// (it does: 9e-4 on average at f = 0.1 without, in a 1-D model with g = 0.3 v ω). Now: a
// sphere on a plane, head-on, with and without gravity, and at 60° incidence, returns its
// energy to 1e-12 at f = 0.1 and f = 0.3 for every phase (measured ≤ 1e-14); a pair head-on to
// 1e-12 too; a pair at 60°, whose overlap is the distance of the centres and so not linear in
// their positions (the weight reads the rate v_mid·n, not the chord), to 2e-4 at f = 0.1 and
// 5e-3 at f = 0.3 (measured 4.6e-5 and 1.8e-3).
TEST(Conservation, UndampedImpactReturnsItsEnergyAtAnyPhase)
{
  const double pi = std::acos(-1.0);
  for (const double fraction : {0.1, 0.3})
    for (const bool wall : {true, false})
      for (const double gravity : {0.0, 9.81})
        for (const double incidence : {0.0, pi / 3.0})
          {
            if (!wall && gravity != 0.0)
              continue; // a free pair under gravity falls together: the same impact
            double worst = 0.0;
            for (int k = 0; k < 16; ++k)
              worst = std::max(worst, std::abs(undamped_impact_energy_change(
                                        wall, fraction, (k + 0.5) / 16.0, gravity, incidence)));
            const double tol = wall || incidence == 0.0 ? 1e-12 : fraction < 0.2 ? 2e-4 : 5e-3;
            std::printf("undamped %s, f = %.1f, g = %.2f, incidence %2.0f deg: worst |dE/E| over 16 "
                        "phases %.2e (tolerance %.0e)\n",
                        wall ? "sphere-plane" : "sphere-sphere", fraction, gravity,
                        incidence * 180.0 / pi, worst, tol);
            EXPECT_LT(worst, tol);
          }
}

// The gas of ElasticGasInClosedBoxKeepsTotalEnergy at the default Critical fraction 0.1 and at
// 0.05, 2e4 steps each (most spheres collide about 10 times): the drift of the mean energy per
// 1e5 steps. What remains with the boundary weight exact for an isolated contact comes from
// contacts that overlap in time on one sphere (the estimate of the other forces in
// boundary_spring_weight is one step old): it scales with the square of the density (a gas 8×
// thinner drifts 60× less) and falls by 22× from f = 0.1 to 0.05. Measured −1.6e-3 and −7.2e-5
// (before: −2.2e-2 and −7.3e-4, with the exit weight of the predicted |ḋ|; the code before the
// weight: +8.5e-3 at 0.1). Tolerances: 3e-3 at f = 0.1, 2.5e-4 at 0.05, and a factor 8 between
// them (an O(Δt²) error per collision at twice the collisions per 1e5 steps).
TEST(Conservation, UndampedGasHasNoSystematicDrift)
{
  const double coarse = elastic_gas_drift(0.1, 20000), fine = elastic_gas_drift(0.05, 20000);
  std::printf("undamped gas (1000 spheres): energy drift per 1e5 steps %+.2e at f = 0.1, %+.2e at "
              "f = 0.05 (ratio %.1f, order %.1f in the step per 1e5 steps)\n",
              coarse, fine, coarse / fine, std::log2(std::abs(coarse / fine)));
  EXPECT_LT(std::abs(coarse), 3e-3);
  EXPECT_LT(std::abs(fine), 2.5e-4);
  EXPECT_LT(std::abs(fine), std::abs(coarse) / 8.0);
}

// A free cluster (no walls, no gravity) of polydisperse spheres with Coulomb friction, rolling
// resistance and normal/tangential damping, random velocities and spins. Every pair force acts
// equal and opposite (linear momentum), and the torques balance: the tangential force on i acts
// at a_i = r_i − δ/2 from x_i, the one on j at a_j = r_j − δ/2 from x_j, and
// a_i + a_j = r_i + r_j − δ = |x_i − x_j|, so x_i×F + x_j×(−F) − a_i n×F_t − a_j n×F_t = 0;
// the rolling torques are ±M_r. Velocity Verlet keeps Σ m x×v + I ω exactly (the kick adds
// Δt/2 Σ (x×F + τ) = 0, the drift adds Δt Σ m v×v = 0), so both momenta are conserved to
// round-off even though energy is dissipated. That holds for the conventions LeverArm::
// contact_point and RollingRadius::effective, which this test sets; the defaults (the radius as
// lever arm, each sphere's own radius in eq. 9) do not balance the torques exactly, by O(δ/r) and
// (r_j − r_i)·FRICR·F_n per contact (dem/contact/interaction_parameters.h): measured 1.4e-5 here.
TEST(Conservation, FrictionalClusterKeepsLinearAndAngularMomentum)
{
  dem::System s;
  const unsigned m = s.add_material({"sand", 1e7, 0.3, 2600.0});
  s.contact.particle.normk = -2.0e4;
  s.contact.particle.ndamp = 0.3;
  s.contact.particle.tdamp = 0.2;
  s.contact.particle.fric = 0.5;
  s.contact.particle.fricr = 0.05;
  s.contact.lever_arm = dem::LeverArm::contact_point;
  s.contact.rolling_radius = dem::RollingRadius::effective;
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0), ur(0.7, 1.3);
  const double r0 = 0.005, spacing = 2.0 * 1.3 * r0 * 1.02;
  const int n_side = 6; // 216 spheres, gaps of at most 2 % of the largest diameter
  const dem::Vec3 offset(0.2, -0.1, 0.05);
  const dem::Vec3 centre = offset + 0.5 * (n_side - 1) * spacing * dem::Vec3::Ones();
  for (int i = 0; i < n_side; ++i)
    for (int j = 0; j < n_side; ++j)
      for (int k = 0; k < n_side; ++k)
        {
          const dem::Vec3 x = spacing * dem::Vec3(i, j, k) + offset;
          // converging on the centre (an implosion, so that most spheres collide) plus noise
          const dem::Vec3 v = -20.0 * (x - centre) + 0.3 * dem::Vec3(u(rng), u(rng), u(rng));
          const dem::Index slot = s.add_particle(x, ur(rng) * r0, m, v);
          s.particles.angular_velocity[slot] = 200.0 * dem::Vec3(u(rng), u(rng), u(rng));
        }
  dem::StepperOptions o;
  o.time_step_fraction = 0.1;
  o.n_threads = 1;
  auto stepper = dem::make_stepper(s, o);
  EXPECT_TRUE(stepper->rotational());
  EXPECT_TRUE(ends_with(stepper->composition(), "6 DOF")) << stepper->composition();

  const dem::ParticleStore &p = s.particles;
  auto momenta = [&](dem::Vec3 &linear, dem::Vec3 &angular, double &linear_scale,
                     double &angular_scale) {
    linear = angular = dem::Vec3::Zero();
    linear_scale = angular_scale = 0.0;
    for (dem::Index i = 0; i < p.n_particles(); ++i)
      {
        const dem::Vec3 mv = p.mass[i] * p.velocity[i];
        const dem::Vec3 iw = p.angular_velocity[i] / p.inverse_inertia[i];
        linear += mv;
        angular += p.position[i].cross(mv) + iw;
        linear_scale += mv.norm();
        angular_scale += p.position[i].norm() * mv.norm() + iw.norm();
      }
  };
  dem::Vec3 p0, l0;
  double p_scale0, l_scale0;
  momenta(p0, l0, p_scale0, l_scale0);
  const double ke0 = p.kinetic_energy();
  std::size_t contacts_seen = 0;
  for (int chunk = 0; chunk < 20; ++chunk)
    {
      stepper->step(250);
      contacts_seen += stepper->n_contacts();
    }
  dem::Vec3 p1, l1;
  double p_scale1, l_scale1;
  momenta(p1, l1, p_scale1, l_scale1);
  const double dp = (p1 - p0).norm() / p_scale0, dl = (l1 - l0).norm() / l_scale0;
  std::printf("frictional cluster: 5000 steps, mean contacts %.1f, KE %.3g -> %.3g J, "
              "|dP|/sum m|v| = %.2e, |dL|/sum(|x| m|v| + I|w|) = %.2e\n",
              contacts_seen / 20.0, ke0, p.kinetic_energy(), dp, dl);
  EXPECT_GT(contacts_seen, 100u);                // many collisions took place
  EXPECT_LT(p.kinetic_energy(), 0.9 * ke0);      // and dissipated energy
  // linear momentum Σ m v: conserved to round-off, 1e-12 of Σ m|v|
  EXPECT_LT(dp, 1e-12);
  // angular momentum Σ m x×v + I ω about the origin: conserved to round-off, 1e-12 of its scale
  EXPECT_LT(dl, 1e-12);
}
