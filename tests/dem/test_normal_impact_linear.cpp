// Head-on normal impacts with the linear LS-DYNA law (eqs. 5–7), no gravity, no friction:
// sphere–wall (infinite PlaneWall, m* = m) and sphere–sphere (equal and unequal free spheres,
// m* = m₁m₂/(m₁+m₂)) collisions for NDAMP = 0, 0.1, 0.3, 0.5 and both NormalForceSign
// conventions, with K_n = |NORMK| (NORMK < 0) and with eq. (5), K_n = NORMK·κ₁r₁κ₂r₂/(κ₁r₁+κ₂r₂),
// κ = E/(3(1−2ν)) (NORMK > 0; a rigid wall: K_n = NORMK·κ₁r₁). K_n and m* are computed by hand
// here. The measured restitution, contact duration and largest overlap are compared with
// restitution_linear(), contact_duration_linear() and max_overlap_linear() (themselves checked
// against an independent ODE integration in test_restitution_closed_forms.cpp) at two time steps,
// Δt = t_c/50 and t_c/200, and the error must shrink at the smaller step.
//
// How the quantities are measured from outside the stepper (one step at a time):
// - every impact starts at a gap of 0.37·v₀·Δt, so that first touch falls inside a step, as it
//   does in a real scene (an impact aligned exactly with a step is a measure-zero case that rounding
//   decides); durations are counted from the touch time t₀ = gap/v₀;
// - restitution e = |v_out / v_in| of the relative normal velocity once the pair has separated;
// - contact duration: tensile_allowed — the time until the overlap returns to 0, interpolated
//   linearly between the last step with overlap > 0 and the first with overlap ≤ 0 (the drift is
//   linear in between); repulsive_only — the time until the reported normal force (the wall load
//   s.walls.planes[0].force, or stepper->pair_contacts() for two spheres) vanishes, located by
//   extrapolating its last two positive values linearly to zero;
// - largest overlap: the vertex of the parabola through the three samples around the discrete
//   maximum.
//
// Accuracy. Two O(Δt) errors of plain velocity Verlet with a dashpot are removed by the stepper:
// the dashpot reads the predicted full-step velocity, and its impulse at contact onset is weighted
// by the part of the step in contact (ContactLaw::onset_weight). With tensile_allowed a third jump
// happens at separation, from D·ḋ back to 0 at d = 0; its last dashpot force is weighted by the
// part of the step still in contact (the mirror of the onset weight), and that convention
// converges at second order too.
// Measured relative errors of e at t_c/50 → t_c/200 (duration and overlap are smaller; each case
// prints its own), identical for wall, equal and unequal pairs and both NORMK branches:
//   repulsive_only  NDAMP 0.1: 5.0e-4 → 3.1e-5   0.3: 1.2e-3 → 7.2e-5   0.5: 1.6e-3 → 9.6e-5
//   tensile_allowed NDAMP 0.1: 6.0e-4 → 3.8e-5   0.3: 2.2e-3 → 1.4e-4   0.5: 4.7e-3 → 2.8e-4
//   (without the separation weight: 2.4e-3 → 4.6e-4, 7.3e-3 → 1.4e-3, 1.1e-2 → 2.5e-3)
//   NDAMP 0 (either): round-off, ≤ 1e-13 at both steps: the weights of the first and the last
//   spring in contact (ContactLaw::boundary_spring_weight) close velocity Verlet's modified
//   energy exactly for an isolated contact (4.4e-7 → 1.8e-9 with the first form of the weight,
//   whose exit read the predicted |ḋ|; 4.4e-6 → 6.7e-8 before any weight)
// Tolerances: repulsive_only (the default) and NDAMP = 0: 0.5 % at t_c/50 and second-order
// convergence (error at t_c/200 below 0.15 × the error at t_c/50; second order gives 1/16).
// tensile_allowed with damping: 0.6 % at t_c/50 (its second-order constant is about three times
// the repulsive one's), 0.05 % at t_c/200, and the same second-order convergence.
#include <dem/contact/restitution.h>
#include <dem/core/error.h>
#include <dem/system/stepper.h>
#include <dem/system/system.h>

#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <complex>
#include <numbers>
#include <string>
#include <vector>

namespace
{
  using dem::NormalForceSign;
  using dem::Vec3;

  enum class Partner
  {
    wall,          ///< an infinite rigid PlaneWall, m* = m
    equal_sphere,  ///< two equal free spheres, m* = m/2
    unequal_sphere ///< radii 0.01 m and 0.015 m (mass ratio 3.375), m* = m₁m₂/(m₁+m₂)
  };

  const char *name(const Partner p)
  {
    return p == Partner::wall ? "wall" : p == Partner::equal_sphere ? "equal pair" : "unequal pair";
  }

  const char *name(const NormalForceSign s)
  {
    return s == NormalForceSign::repulsive_only ? "repulsive_only" : "tensile_allowed";
  }

  struct Case
  {
    Partner partner;
    double ndamp;
    NormalForceSign sign;
    double normk; ///< < 0: K_n = |NORMK|; > 0: eq. (5) with κ = E/(3(1−2ν))
  };

  /// Measured and closed-form values of one impact.
  struct Impact
  {
    double e, duration, max_overlap;             ///< measured
    double e_ref, duration_ref, max_overlap_ref; ///< closed form
    double kinetic_in, kinetic_out;              ///< total kinetic energy before / after [J]
    double rel_err_e() const { return std::abs(e - e_ref) / e_ref; }
    double rel_err_duration() const { return std::abs(duration - duration_ref) / duration_ref; }
    double rel_err_overlap() const
    {
      return std::abs(max_overlap - max_overlap_ref) / max_overlap_ref;
    }
  };

  constexpr double young = 1e7, poisson = 0.3, density = 2500.0;
  constexpr double r1 = 0.01;  // [m]
  constexpr double v0 = 0.1;   // impact speed (relative normal velocity) [m/s]

  double bulk_modulus() { return young / (3.0 * (1.0 - 2.0 * poisson)); } // κ of eq. (5)
  double sphere_mass(const double r) { return 4.0 / 3.0 * std::numbers::pi * r * r * r * density; }

  /// Runs one impact at Δt = t_c / steps_per_contact, first touch at `phase` of the first step,
  /// and measures it (printing the result unless `quiet`).
  Impact run(const Case &c, const double steps_per_contact, const double phase = 0.37,
             const bool quiet = false)
  {
    dem::System s;
    const unsigned mat = s.add_material({"glass", young, poisson, density});
    s.contact.normal = dem::NormalModel::linear_lsdyna;
    s.contact.sign = c.sign;
    s.contact.particle.ndamp = c.ndamp;
    s.contact.particle.normk = c.normk;

    // stiffness and effective mass, by hand from eq. (5) and m* = m₁m₂/(m₁+m₂)
    double k = 0.0, m_eff = 0.0;
    const double kr1 = bulk_modulus() * r1;
    if (c.partner == Partner::wall)
      {
        dem::PlaneWall floor = dem::PlaneWall::infinite(Vec3::Zero(), Vec3::UnitZ());
        floor.name = "floor";
        floor.coupling = s.contact.particle;
        s.walls.planes.push_back(floor);
        s.add_particle(Vec3(0, 0, r1), r1, mat, Vec3(0, 0, -v0));
        k = c.normk < 0 ? -c.normk : c.normk * kr1;                 // rigid wall: κ₂r₂ → ∞
        m_eff = sphere_mass(r1);
      }
    else
      {
        const double r2 = c.partner == Partner::equal_sphere ? r1 : 1.5 * r1;
        const double m1 = sphere_mass(r1), m2 = sphere_mass(r2);
        // relative velocity v0 with zero total momentum; the spheres touch at x = 0
        s.add_particle(Vec3(-r1, 0, 0), r1, mat, Vec3(v0 * m2 / (m1 + m2), 0, 0));
        s.add_particle(Vec3(r2, 0, 0), r2, mat, Vec3(-v0 * m1 / (m1 + m2), 0, 0));
        const double kr2 = bulk_modulus() * r2;
        k = c.normk < 0 ? -c.normk : c.normk * kr1 * kr2 / (kr1 + kr2);
        m_eff = m1 * m2 / (m1 + m2);
      }

    Impact out;
    out.e_ref = dem::restitution_linear(c.ndamp, c.sign);
    out.duration_ref = dem::contact_duration_linear(k, m_eff, c.ndamp, c.sign);
    out.max_overlap_ref = dem::max_overlap_linear(k, m_eff, c.ndamp, v0);

    dem::StepperOptions options;
    options.time_step = out.duration_ref / steps_per_contact;
    options.n_threads = 1;
    // open a gap that closes at t₀ = 0.37 Δt (`phase`), inside the first step
    const double t0 = phase * options.time_step;
    if (c.partner == Partner::wall)
      s.particles.position[0].z() += v0 * t0;
    else
      s.particles.position[1].x() += v0 * t0;
    auto stepper = dem::make_stepper(s, options);
    const double dt = stepper->time_step();
    auto &p = s.particles;
    out.kinetic_in = p.kinetic_energy();

    // overlap, normal force (> 0 repulsive) and approach speed of the impact, as seen from outside
    auto overlap = [&] {
      if (c.partner == Partner::wall)
        return r1 - p.position[0].z();
      const auto a = p.slot_of(0), b = p.slot_of(1);
      return p.radius[a] + p.radius[b] - (p.position[b] - p.position[a]).norm();
    };
    auto normal_force = [&] {
      if (c.partner == Partner::wall)
        return -s.walls.planes[0].force.z(); // the load the sphere puts on the wall
      const auto contacts = stepper->pair_contacts();
      if (contacts.empty())
        return 0.0;
      const auto &pc = contacts.front();
      const Vec3 n = p.position[p.slot_of(pc.id_i)] - p.position[p.slot_of(pc.id_j)];
      return pc.force_on_i.dot(n.normalized());
    };
    auto approach_speed = [&] {
      if (c.partner == Partner::wall)
        return -p.velocity[0].z();
      return p.velocity[p.slot_of(0)].x() - p.velocity[p.slot_of(1)].x();
    };

    std::vector<double> d{overlap()}, f{0.0};
    EXPECT_LT(d[0], 0.0);
    const long max_steps = static_cast<long>(20 * steps_per_contact);
    bool touched = false;
    for (long n = 1; n <= max_steps; ++n)
      {
        stepper->step(1);
        d.push_back(overlap());
        f.push_back(normal_force());
        touched = touched || d.back() > 0.0;
        if (touched && d.back() < 0.0 && f.back() == 0.0)
          break;
      }
    EXPECT_TRUE(touched && d.back() < 0.0) << "the impact did not end within " << max_steps
                                           << " steps";
    // one step more: the force of the step that ended the contact (the tensile dashpot's tail,
    // which pair_contacts() does not list, the contact being open) gives its second half-kick
    stepper->step(1);
    out.e = std::abs(approach_speed()) / v0;
    out.kinetic_out = p.kinetic_energy();

    // largest overlap: parabola through the samples around the discrete maximum
    std::size_t km = 1;
    for (std::size_t n = 1; n + 1 < d.size(); ++n)
      if (d[n] > d[km])
        km = n;
    const double curv = d[km + 1] - 2.0 * d[km] + d[km - 1];
    const double slope = d[km + 1] - d[km - 1];
    out.max_overlap = d[km] - slope * slope / (8.0 * curv);

    // without a dashpot the force vanishes with the overlap under either sign convention; the
    // force of the last step in contact is then the weighted spring of
    // ContactLaw::boundary_spring_weight and must not be extrapolated
    if (c.sign == NormalForceSign::tensile_allowed || c.ndamp == 0.0)
      {
        std::size_t n = 1; // first step after the start with overlap <= 0
        while (n < d.size() && d[n] > 0.0)
          ++n;
        out.duration = dt * (static_cast<double>(n - 1) + d[n - 1] / (d[n - 1] - d[n])) - t0;
      }
    else
      {
        std::size_t n = 1; // first step after the start without repulsive force
        while (n < f.size() && f[n] > 0.0)
          ++n;
        EXPECT_GE(n, 3u);
        const std::size_t last = n - 1;
        out.duration = dt * (static_cast<double>(last) + f[last] / (f[last - 1] - f[last])) - t0;
      }
    // signed relative errors, for the record
    if (!quiet)
      std::printf("%-12s NDAMP=%.1f %-15s NORMK=%-6g dt=t_c/%-3g e=%.6f (closed form %.6f): "
                "error e %+.2e, duration %+.2e, max overlap %+.2e\n",
                name(c.partner), c.ndamp, name(c.sign), c.normk, steps_per_contact, out.e,
                out.e_ref, (out.e - out.e_ref) / out.e_ref,
                (out.duration - out.duration_ref) / out.duration_ref,
                (out.max_overlap - out.max_overlap_ref) / out.max_overlap_ref);
    return out;
  }

  std::vector<Case> all_cases()
  {
    std::vector<Case> cases;
    for (const Partner partner : {Partner::wall, Partner::equal_sphere, Partner::unequal_sphere})
      for (const NormalForceSign sign :
           {NormalForceSign::repulsive_only, NormalForceSign::tensile_allowed})
        for (const double z : {0.0, 0.1, 0.3, 0.5})
          cases.push_back({partner, z, sign, -1000.0});
    // eq. (5) with NORMK > 0: K_n = NORMK·κ₁r₁κ₂r₂/(κ₁r₁+κ₂r₂), wall K_n = NORMK·κ₁r₁
    for (const Partner partner : {Partner::wall, Partner::equal_sphere, Partner::unequal_sphere})
      cases.push_back({partner, 0.3, NormalForceSign::repulsive_only, 0.01});
    return cases;
  }
} // namespace


class LinearImpact : public ::testing::TestWithParam<Case>
{};

// Physics: restitution, contact duration and largest overlap of a damped linear spring–dashpot
// impact (eqs. 5–7) converge to the closed forms; tolerances as in the file comment.
TEST_P(LinearImpact, MatchesClosedFormsAndConverges)
{
  const Case c = GetParam();
  const Impact coarse = run(c, 50.0), fine = run(c, 200.0);
  const bool tensile_damped = c.sign == NormalForceSign::tensile_allowed && c.ndamp > 0.0;
  const double tol_coarse = tensile_damped ? 6e-3 : 5e-3, tol_fine = tensile_damped ? 5e-4 : 5e-3;
  const double convergence = 0.15; // second order gives 1/16

  EXPECT_NEAR(coarse.e, coarse.e_ref, tol_coarse * coarse.e_ref);
  EXPECT_NEAR(fine.e, fine.e_ref, tol_fine * fine.e_ref);
  EXPECT_NEAR(coarse.duration, coarse.duration_ref, tol_coarse * coarse.duration_ref);
  EXPECT_NEAR(fine.duration, fine.duration_ref, tol_fine * fine.duration_ref);
  EXPECT_NEAR(coarse.max_overlap, coarse.max_overlap_ref, tol_coarse * coarse.max_overlap_ref);
  EXPECT_NEAR(fine.max_overlap, fine.max_overlap_ref, tol_fine * fine.max_overlap_ref);

  if (c.sign == NormalForceSign::tensile_allowed)
    {
      // the textbook form, independently of restitution_linear()
      const double z = c.ndamp;
      EXPECT_NEAR(fine.e, std::exp(-std::numbers::pi * z / std::sqrt(1 - z * z)),
                  tol_fine * fine.e_ref);
    }

  // convergence: the smaller step is closer, by the factor of the scheme's order (an undamped
  // rebound is exact to round-off at both steps, see the file comment)
  if (c.ndamp == 0.0)
    {
      EXPECT_LT(coarse.rel_err_e(), 1e-12);
      EXPECT_LT(fine.rel_err_e(), 1e-12);
    }
  else
    EXPECT_LT(fine.rel_err_e(), convergence * coarse.rel_err_e());
  EXPECT_LT(fine.rel_err_duration(), convergence * coarse.rel_err_duration());
  EXPECT_LT(fine.rel_err_overlap(), convergence * coarse.rel_err_overlap());
}

std::string case_name(const ::testing::TestParamInfo<Case> &info)
{
  const Case &c = info.param;
  std::string n = c.partner == Partner::wall           ? "Wall"
                  : c.partner == Partner::equal_sphere ? "EqualPair"
                                                       : "UnequalPair";
  n += c.sign == NormalForceSign::repulsive_only ? "_Repulsive" : "_Tensile";
  n += "_Ndamp" + std::to_string(static_cast<int>(std::lround(100 * c.ndamp)));
  n += c.normk < 0 ? "_FixedK" : "_Eq5K";
  return n;
}

INSTANTIATE_TEST_SUITE_P(AllCases, LinearImpact, ::testing::ValuesIn(all_cases()), case_name);

// Physics: an undamped linear contact is conservative, so the impact returns all kinetic energy:
// e = 1 within 1e-12 at t_c/50 and t_c/200 (measured ≤ 7e-14: the boundary spring weight closes
// Verlet's modified energy exactly; 1.6e-5 and 2.5e-7 with the first form of the weight, whose
// exit read the predicted |ḋ|), and the kinetic energy after the impact equals the one before
// within twice that.
TEST(LinearImpactElastic, ConservesKineticEnergy)
{
  for (const Partner partner : {Partner::wall, Partner::equal_sphere, Partner::unequal_sphere})
    for (const NormalForceSign sign :
         {NormalForceSign::repulsive_only, NormalForceSign::tensile_allowed})
      {
        const Case c{partner, 0.0, sign, -1000.0};
        const Impact coarse = run(c, 50.0), fine = run(c, 200.0);
        EXPECT_NEAR(coarse.e, 1.0, 1e-12) << name(partner) << ", " << name(sign);
        EXPECT_NEAR(fine.e, 1.0, 1e-12) << name(partner) << ", " << name(sign);
        EXPECT_NEAR(coarse.kinetic_out / coarse.kinetic_in, 1.0, 2e-12);
        EXPECT_NEAR(fine.kinetic_out / fine.kinetic_in, 1.0, 2e-12);
      }
}

namespace
{
  /// Restitution of the stepper's in-contact map alone (no onset, no separation): the map on
  /// (x, v, a) of one step for ω = 1 (stepper_impl.h: v^{n+1/2} = vⁿ + ½Δt aⁿ, x' = x + Δt v^{n+1/2},
  /// the dashpot's v' = v^{n+1/2} + ½Δt a' solved with a' = −x' − 2ζ v', v^{n+1} = v') has the
  /// complex pair ρe^{±iθ}; the overlap x_n ∝ ρⁿ sin(nθ + φ) returns to zero after π/θ steps with
  /// its velocity scaled by ρ^{π/θ}, so e_interior = exp(π ln ρ / θ), against the exact
  /// exp(−πζ/√(1−ζ²)).
  double interior_restitution(const double omega_dt, const double z)
  {
    Eigen::Matrix3d m;
    const double h = 0.5 * omega_dt;
    for (int c = 0; c < 3; ++c)
      {
        Eigen::Vector3d s = Eigen::Vector3d::Zero();
        s[c] = 1.0;
        // the dashpot's velocity solved with its own force: v' = v^{n+1/2} + ½Δt a'
        const double vh = s[1] + h * s[2], x = s[0] + omega_dt * vh;
        const double vp = (vh - h * x) / (1.0 + 2.0 * z * h);
        const double a = -x - 2.0 * z * vp;
        m.col(c) << x, vh + h * a, a;
      }
    const Eigen::Vector3cd ev = Eigen::EigenSolver<Eigen::Matrix3d>(m).eigenvalues();
    std::complex<double> lambda = ev[0];
    for (int k = 1; k < 3; ++k)
      if (std::abs(ev[k].imag()) > std::abs(lambda.imag()))
        lambda = ev[k];
    return std::exp(std::numbers::pi * std::log(std::abs(lambda)) / std::abs(std::arg(lambda)));
  }
} // namespace

// Issue 11 §4, the tensile convention at t_c/50 (target ≤ 0.2 % for NDAMP ≤ 0.5), here for
// every one of 64 phases of touch, for a wall and for equal and unequal pairs. The error is
// second order (the order printed from t_c/50, /100, /200 is 2.0) and splits into the in-contact
// map's own error — computed above from its eigenvalues, no simulation — and what the onset and
// the separation add. Three steps took it there (worst phase at t_c/50, NDAMP 0.5):
//  - the separation weight ½ + g, up to 3/2, relied on the predicted end of the contact; in a
//    band of phases where the contact did not end the next step added its own, a first-order
//    error (4.3e-2). The last touching step now weights its dashpot up to t^{n+1/2} at most and
//    the first step out of contact applies the rest, from the overlaps actually reached
//    (ContactLaw::separation_tail_force()): 5.9e-3, second order.
//  - the dashpot read the predicted velocity vⁿ + Δt aⁿ, half a step behind its own force: the
//    map alone lost 3.4e-3 (1.9e-3 at NDAMP 0.3). It now reads the velocity the kick will give,
//    solved with its own force from the contact's last one (ContactInput::self_kick): the map's
//    error is 1.4e-7 (1.3e-4 at NDAMP 0.3, 5.1e-5 at 0.1): 2.6e-3.
//  - the onset's position lag (ContactLaw::onset_lag_force()): the overlap of a contact's first
//    step is deeper than its own by ½(D/m*)v(fΔt)², worth up to +3.1e-3 of e as f → 1: 6.4e-4.
TEST(LinearImpactTensile, SecondOrderAndTheSchemesFloor)
{
  const std::vector<double> steps = {50.0, 100.0, 200.0};
  for (const double z : {0.1, 0.3, 0.5})
    {
      const Case c{Partner::wall, z, NormalForceSign::tensile_allowed, -1000.0};
      std::vector<double> err, interior, worst_phase;
      for (const double n : steps)
        {
          const Impact r = run(c, n);
          err.push_back(r.e / r.e_ref - 1.0);
          const double omega_dt = std::numbers::pi / (n * std::sqrt(1.0 - z * z));
          interior.push_back(interior_restitution(omega_dt, z) / r.e_ref - 1.0);
          double worst = 0.0;
          for (const Partner partner :
               {Partner::wall, Partner::equal_sphere, Partner::unequal_sphere})
            for (int k = 0; k < 64; ++k)
              {
                Case cp = c;
                cp.partner = partner;
                const Impact p = run(cp, n, (k + 0.5) / 64.0, true);
                worst = std::max(worst, std::abs(p.e / p.e_ref - 1.0));
              }
          worst_phase.push_back(worst);
        }
      std::printf("tensile NDAMP %.1f: e error at t_c/50, /100, /200: %+.3e %+.3e %+.3e, order "
                  "%.2f %.2f; in-contact map alone %+.3e %+.3e %+.3e; onset + separation "
                  "%+.3e %+.3e %+.3e\n",
                  z, err[0], err[1], err[2], std::log2(err[0] / err[1]),
                  std::log2(err[1] / err[2]), interior[0], interior[1], interior[2],
                  err[0] - interior[0], err[1] - interior[1], err[2] - interior[2]);
      std::printf("  worst over 64 phases of touch, wall and pairs: %.3e %.3e %.3e, order %.2f "
                  "%.2f\n",
                  worst_phase[0], worst_phase[1], worst_phase[2],
                  std::log2(worst_phase[0] / worst_phase[1]),
                  std::log2(worst_phase[1] / worst_phase[2]));
      EXPECT_GT(std::log2(err[0] / err[1]), 1.8);
      EXPECT_GT(std::log2(err[1] / err[2]), 1.8);
      // the map is no longer the floor, and the boundary part shrinks at second order
      EXPECT_LT(std::abs(interior[0]), 2e-4);
      EXPECT_LT(std::abs(err[2] - interior[2]), std::abs(err[0] - interior[0]) / 8.0);
      EXPECT_GT(std::log2(worst_phase[0] / worst_phase[1]), 1.8);
      EXPECT_GT(std::log2(worst_phase[1] / worst_phase[2]), 1.8);
      // the target, for every phase of touch: ≤ 0.2 % at t_c/50 (measured ≤ 6.4e-4)
      EXPECT_LT(worst_phase[0], 2e-3);
    }
}

// The repulsive-only default over every phase of touch: the worst over 64 phases, for a wall and
// for equal and unequal pairs, at t_c/50, /100, /200, NDAMP 0.1 to 0.7, converges at second
// order and stays within 0.2 % at t_c/50 (the closed form: restitution_linear()). At NDAMP 0.5
// the onset's position lag alone was worth 3.0e-3 of the worst phase before
// ContactLaw::onset_lag_force().
TEST(LinearImpactRepulsive, EveryPhaseOfTouchIsSecondOrder)
{
  for (const double z : {0.1, 0.3, 0.5, 0.7})
    {
      std::vector<double> worst;
      for (const double n : {50.0, 100.0, 200.0})
        {
          double w = 0.0;
          for (const Partner partner :
               {Partner::wall, Partner::equal_sphere, Partner::unequal_sphere})
            for (int k = 0; k < 64; ++k)
              {
                const Case c{partner, z, NormalForceSign::repulsive_only, -1000.0};
                const Impact p = run(c, n, (k + 0.5) / 64.0, true);
                w = std::max(w, std::abs(p.e / p.e_ref - 1.0));
              }
          worst.push_back(w);
        }
      std::printf("repulsive NDAMP %.1f: worst over 64 phases of touch, wall and pairs, at t_c/50, "
                  "/100, /200: %.3e %.3e %.3e, order %.2f %.2f\n",
                  z, worst[0], worst[1], worst[2], std::log2(worst[0] / worst[1]),
                  std::log2(worst[1] / worst[2]));
      EXPECT_LT(worst[0], 2e-3) << "NDAMP " << z;
      EXPECT_GT(std::log2(worst[0] / worst[1]), 1.7) << "NDAMP " << z;
      EXPECT_GT(std::log2(worst[1] / worst[2]), 1.7) << "NDAMP " << z;
    }
}
