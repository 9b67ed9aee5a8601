// Head-on normal impacts with the Hertz law F_n = 4/3 E* √R* d^{3/2} and Tsuji-form damping, no
// gravity, no friction: sphere–rigid wall (material −1: E* = E/(1−ν²), R* = r, m* = m),
// sphere–elastic wall (E* = 1/((1−ν₁²)/E₁ + (1−ν₂²)/E₂), R* = r) and two unequal spheres of
// different materials (R* = r₁r₂/(r₁+r₂), m* = m₁m₂/(m₁+m₂)). E*, R* and m* are computed by hand.
//
// Measured from outside the stepper, one step at a time, each impact starting at first touch:
// - contact duration: the time until the overlap returns to 0, interpolated linearly between the
//   last step with overlap > 0 and the first with overlap ≤ 0;
// - largest overlap: the vertex of the parabola through the samples around the discrete maximum;
// - restitution e = |v_out / v_in| of the relative normal velocity after separation.
#include <dem/contact/restitution.h>
#include <dem/system/stepper.h>
#include <dem/system/system.h>

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <numbers>
#include <vector>

namespace
{
  using dem::NormalForceSign;
  using dem::Vec3;

  enum class Partner
  {
    rigid_wall,   ///< PlaneWall with material −1
    elastic_wall, ///< PlaneWall made of the second material
    sphere_pair   ///< r₁ = 0.01 m of material 1 against r₂ = 0.015 m of material 2
  };

  const char *name(const Partner p)
  {
    return p == Partner::rigid_wall ? "rigid wall" : p == Partner::elastic_wall ? "elastic wall" : "sphere pair";
  }

  // material 1: the impacting sphere; material 2: the wall or the second sphere
  const dem::Material soft{"soft", 1e7, 0.3, 2500.0};
  const dem::Material hard{"hard", 3e7, 0.2, 7800.0};
  constexpr double r1 = 0.01, r2 = 0.015; // [m]

  double sphere_mass(const double r, const double rho)
  {
    return 4.0 / 3.0 * std::numbers::pi * r * r * r * rho;
  }

  struct Impact
  {
    double e, duration, max_overlap; ///< measured
    double e_star, r_eff, m_eff;     ///< by hand
    double duration_ref, max_overlap_ref; ///< undamped closed forms
  };

  /// One impact at relative normal speed v0 and absolute step dt (dt ≤ 0: dt = t_c,undamped / -dt).
  Impact run(const Partner partner, const double restitution, const NormalForceSign sign,
             const double v0, double dt)
  {
    dem::System s;
    const unsigned m1 = s.add_material(soft);
    const unsigned m2 = s.add_material(hard);
    s.contact.normal = dem::NormalModel::hertz;
    s.contact.sign = sign;
    s.contact.particle.restitution = restitution;

    Impact out;
    const double c1 = (1 - soft.poisson_ratio * soft.poisson_ratio) / soft.young_modulus;
    const double c2 = (1 - hard.poisson_ratio * hard.poisson_ratio) / hard.young_modulus;
    const double mass1 = sphere_mass(r1, soft.density);
    if (partner == Partner::sphere_pair)
      {
        const double mass2 = sphere_mass(r2, hard.density);
        s.add_particle(Vec3(-r1, 0, 0), r1, m1, Vec3(v0 * mass2 / (mass1 + mass2), 0, 0));
        s.add_particle(Vec3(r2, 0, 0), r2, m2, Vec3(-v0 * mass1 / (mass1 + mass2), 0, 0));
        out.e_star = 1.0 / (c1 + c2);
        out.r_eff = r1 * r2 / (r1 + r2);
        out.m_eff = mass1 * mass2 / (mass1 + mass2);
      }
    else
      {
        dem::PlaneWall floor = dem::PlaneWall::infinite(Vec3::Zero(), Vec3::UnitZ());
        floor.name = "floor";
        floor.coupling = s.contact.particle;
        floor.material = partner == Partner::rigid_wall ? -1 : static_cast<int>(m2);
        s.walls.planes.push_back(floor);
        s.add_particle(Vec3(0, 0, r1), r1, m1, Vec3(0, 0, -v0));
        out.e_star = partner == Partner::rigid_wall ? 1.0 / c1 : 1.0 / (c1 + c2);
        out.r_eff = r1;
        out.m_eff = mass1;
      }
    out.duration_ref = dem::contact_duration_hertz(out.e_star, out.r_eff, out.m_eff, v0);
    out.max_overlap_ref = dem::max_overlap_hertz(out.e_star, out.r_eff, out.m_eff, v0);
    if (dt <= 0.0)
      dt = out.duration_ref / -dt;

    dem::StepperOptions options;
    options.time_step = dt;
    options.n_threads = 1;
    auto stepper = dem::make_stepper(s, options);
    auto &p = s.particles;
    auto overlap = [&] {
      if (partner != Partner::sphere_pair)
        return r1 - p.position[0].z();
      const auto a = p.slot_of(0), b = p.slot_of(1);
      return p.radius[a] + p.radius[b] - (p.position[b] - p.position[a]).norm();
    };
    auto approach_speed = [&] {
      if (partner != Partner::sphere_pair)
        return -p.velocity[0].z();
      return p.velocity[p.slot_of(0)].x() - p.velocity[p.slot_of(1)].x();
    };

    std::vector<double> d{overlap()};
    EXPECT_EQ(d[0], 0.0);
    const long max_steps = static_cast<long>(50 * out.duration_ref / dt);
    for (long n = 1; n <= max_steps; ++n)
      {
        stepper->step(1);
        d.push_back(overlap());
        if (d.back() < 0.0)
          break;
      }
    EXPECT_LT(d.back(), 0.0) << "the impact did not end within " << max_steps << " steps";
    // once the overlap is gone no force acts any more: the velocity is the outgoing one
    out.e = std::abs(approach_speed()) / v0;

    std::size_t km = 1;
    for (std::size_t n = 1; n + 1 < d.size(); ++n)
      if (d[n] > d[km])
        km = n;
    const double curv = d[km + 1] - 2.0 * d[km] + d[km - 1];
    const double slope = d[km + 1] - d[km - 1];
    out.max_overlap = d[km] - slope * slope / (8.0 * curv);
    const std::size_t n = d.size() - 1; // first step with overlap <= 0
    out.duration = dt * (static_cast<double>(n - 1) + d[n - 1] / (d[n - 1] - d[n]));
    return out;
  }

  double rel(const double a, const double b) { return std::abs(a - b) / std::abs(b); }
} // namespace

// Physics: undamped Hertz impact (e = 1): contact duration 2·1.4716·d_max/v₀ and largest overlap
// (15 m* v₀²/(16 E* √R*))^{2/5}; tolerance 1 % relative at Δt = t_c/50 and t_c/200, the error at
// t_c/200 smaller, and the kinetic energy returned (e = 1 within 1e-4 and 1e-5).
// Measured relative errors (t_c/50 → t_c/200), the same for every partner and speed (the impact
// is self-similar, so the scheme depends on Δt/t_c only): duration 2.1e-4 → 1.3e-5, largest
// overlap 2.0e-4 → 1.2e-5, e − 1 = 3.4e-6 → 2.6e-8.
TEST(HertzImpact, UndampedDurationAndOverlapConverge)
{
  for (const Partner partner : {Partner::rigid_wall, Partner::elastic_wall, Partner::sphere_pair})
    for (const double v0 : {0.1, 1.0})
      {
        const Impact coarse = run(partner, 1.0, NormalForceSign::repulsive_only, v0, -50.0);
        const Impact fine = run(partner, 1.0, NormalForceSign::repulsive_only, v0, -200.0);
        std::printf("%-12s v0=%-4g E*=%.5g R*=%.4g m*=%.4g: t_c=%.6g s (closed form %.6g), "
                    "rel. error %.2e -> %.2e; d_max=%.6g m (closed form %.6g), rel. error "
                    "%.2e -> %.2e; e-1 %.1e -> %.1e\n",
                    name(partner), v0, coarse.e_star, coarse.r_eff, coarse.m_eff, fine.duration,
                    fine.duration_ref, rel(coarse.duration, coarse.duration_ref),
                    rel(fine.duration, fine.duration_ref), fine.max_overlap,
                    fine.max_overlap_ref, rel(coarse.max_overlap, coarse.max_overlap_ref),
                    rel(fine.max_overlap, fine.max_overlap_ref), coarse.e - 1, fine.e - 1);
        for (const Impact *i : {&coarse, &fine})
          {
            EXPECT_NEAR(i->duration, i->duration_ref, 1e-2 * i->duration_ref) << name(partner);
            EXPECT_NEAR(i->max_overlap, i->max_overlap_ref, 1e-2 * i->max_overlap_ref)
              << name(partner);
          }
        EXPECT_NEAR(coarse.e, 1.0, 1e-4);
        EXPECT_NEAR(fine.e, 1.0, 1e-5);
        EXPECT_LT(rel(fine.duration, fine.duration_ref), rel(coarse.duration, coarse.duration_ref));
        EXPECT_LT(rel(fine.max_overlap, fine.max_overlap_ref),
                  rel(coarse.max_overlap, coarse.max_overlap_ref));
        EXPECT_LT(std::abs(fine.e - 1.0), std::abs(coarse.e - 1.0));
      }
}

// Physics: with Tsuji-form damping D = γ·sqrt(m* S_n), S_n = 2E*√(R* d) ∝ d^{1/2}, the Hertz
// impact is self-similar, so the restitution does not depend on the impact speed: speeds 0.1 and
// 1 m/s (10x) at the same absolute Δt = t_c(1 m/s)/200 give the same e within 1e-3 (measured
// differences 3.5e-5 (e = 0.5) and 7.9e-5 (0.8) repulsive_only, 3.0e-5 and 1.6e-4 tensile).
// Distance from the nominal e (measured at 1 m/s, Δt = t_c/200; identical for wall and pair):
// - tensile_allowed: 0.49980 for 0.5, 0.80028 for 0.8. Here the Tsuji coefficient
//   γ = 2√(5/6)·|β(e)|, β = ln e/√(ln²e + π²), is exact for the model (an RK4 integration of the
//   scaled ODE x'' = −x^{3/2} − γ√(3/2)·x^{1/4}x' gives 0.5000001 and 0.8000001), so the check is
//   1 % relative.
// - repulsive_only: 0.50001 for 0.5, 0.80017 for 0.8, with the library's γ calibrated for the
//   clipped force (tsuji_damping_coefficient). With the bare closed-form γ the clipped force would
//   give 0.5503 and 0.8081 (+10.1 %, +1.0 %; same RK4), so the documented check here is the loose
//   12 % of the brief's "β formula is an approximation" rather than a tight one.
TEST(HertzImpact, TsujiRestitutionIsSpeedIndependent)
{
  for (const NormalForceSign sign :
       {NormalForceSign::repulsive_only, NormalForceSign::tensile_allowed})
    for (const double e : {0.5, 0.8})
      for (const Partner partner : {Partner::rigid_wall, Partner::sphere_pair})
        {
          // the shorter (faster) impact sets the step for both speeds
          const double dt = run(partner, 1.0, sign, 1.0, -200.0).duration_ref / 200.0;
          const Impact slow = run(partner, e, sign, 0.1, dt);
          const Impact fast = run(partner, e, sign, 1.0, dt);
          std::printf("%-12s %-15s nominal e = %.2f: measured e = %.6f at 0.1 m/s, %.6f at 1 m/s "
                      "(difference %+.2e, %+.3f %% from nominal)\n",
                      name(partner),
                      sign == NormalForceSign::repulsive_only ? "repulsive_only" : "tensile_allowed",
                      e, slow.e, fast.e, slow.e - fast.e, 100.0 * (fast.e - e) / e);
          EXPECT_NEAR(slow.e, fast.e, 1e-3) << name(partner) << ", e = " << e;
          const double tol = sign == NormalForceSign::tensile_allowed ? 1e-2 : 0.12;
          EXPECT_NEAR(fast.e, e, tol * e) << name(partner) << ", e = " << e;
          EXPECT_NEAR(slow.e, e, tol * e) << name(partner) << ", e = " << e;
        }
}
