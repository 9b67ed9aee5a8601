// Bad input is refused with dem::InvalidParameter whose what() names the parameter and its valid
// range, before any stepping; and the critical time step of a simple linear scene equals the hand
// computation Δt_crit = (2/ω)(√(1+4ζ²) − 2ζ), ω = √(K_n/m*), of its stiffest contact.
#include <dem/contact/restitution.h>
#include <dem/core/error.h>
#include <dem/system/stepper.h>
#include <dem/system/system.h>
#include <dem/system/time_step.h>

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <initializer_list>
#include <numbers>
#include <regex>
#include <string>
#include <vector>

namespace
{
  using dem::Vec3;

  constexpr double radius = 0.01, density = 2500.0, stiffness = 1000.0;

  /// A valid scene: two equal spheres apart above a floor, linear law with K_n = 1000 N/m.
  dem::System valid_scene()
  {
    dem::System s;
    s.add_material({"glass", 1e7, 0.3, density});
    s.contact.particle.normk = -stiffness;
    s.contact.particle.ndamp = 0.3;
    dem::PlaneWall floor = dem::PlaneWall::infinite(Vec3::Zero(), Vec3::UnitZ());
    floor.name = "floor";
    floor.coupling = s.contact.particle;
    s.walls.planes.push_back(floor);
    s.add_particle(Vec3(0, 0, 2 * radius), radius, 0);
    s.add_particle(Vec3(5 * radius, 0, 2 * radius), radius, 0);
    return s;
  }

  /// what() of the InvalidParameter that f throws (a test failure if it throws nothing or else).
  std::string message_of(const std::function<void()> &f)
  {
    try
      {
        f();
      }
    catch (const dem::InvalidParameter &e)
      {
        return e.what();
      }
    catch (const std::exception &e)
      {
        ADD_FAILURE() << "expected dem::InvalidParameter, got another exception: " << e.what();
        return {};
      }
    ADD_FAILURE() << "expected dem::InvalidParameter, nothing was thrown";
    return {};
  }

  /// The message of make_stepper() on scene s.
  std::string stepper_message(dem::System &s, const dem::StepperOptions &o = {})
  {
    return message_of([&] { dem::make_stepper(s, o); });
  }

  void expect_mentions(const std::string &message, std::initializer_list<const char *> parts)
  {
    for (const char *part : parts)
      EXPECT_NE(message.find(part), std::string::npos)
        << "message \"" << message << "\" does not mention \"" << part << "\"";
  }

  /// Every number written in a message.
  std::vector<double> numbers_in(const std::string &message)
  {
    static const std::regex number(R"([-+]?(\d+\.?\d*|\.\d+)([eE][-+]?\d+)?)");
    std::vector<double> out;
    for (auto it = std::sregex_iterator(message.begin(), message.end(), number);
         it != std::sregex_iterator(); ++it)
      out.push_back(std::stod(it->str()));
    return out;
  }

  bool mentions_number(const std::string &message, const double value, const double rel_tol)
  {
    for (const double x : numbers_in(message))
      if (std::abs(x - value) <= rel_tol * std::abs(value))
        return true;
    return false;
  }

  double sphere_mass() { return 4.0 / 3.0 * std::numbers::pi * std::pow(radius, 3) * density; }

  double hand_limit(const double k, const double m_eff, const double z)
  {
    // a dashpot reading the velocity predicted a whole step ahead has its in-contact map's
    // eigenvalue −1 at ωΔt = 2(√(1+4ζ²) − 2ζ), the limit the critical step keeps as a margin
    // (time_step.h; checked against the eigenvalues and the stepper in
    // tests/dem/test_time_step.cpp)
    const double omega = std::sqrt(k / m_eff);
    return 2.0 / omega * (std::sqrt(1.0 + 4.0 * z * z) - 2.0 * z);
  }
} // namespace

// The base scene is valid, so every refusal below is due to the one change it makes.
TEST(BadParameters, BaseSceneIsValid)
{
  dem::System s = valid_scene();
  EXPECT_NO_THROW(dem::make_stepper(s));
}

// Physics/validation: a sphere needs r > 0 (eq. 2 mass); message names the radius and "r > 0".
TEST(BadParameters, NegativeRadius)
{
  dem::System s = valid_scene();
  const std::string m = message_of([&] { s.add_particle(Vec3(0, 0, 1), -0.01, 0); });
  expect_mentions(m, {"radius", "r > 0"});
  EXPECT_TRUE(mentions_number(m, -0.01, 1e-15)) << m;
  expect_mentions(message_of([&] { s.add_particle(Vec3(0, 0, 1), 0.0, 0); }), {"radius", "r > 0"});
}

// Validation: NDAMP is a fraction of critical damping, eq. (7): 0 ≤ NDAMP ≤ 1, for particle pairs
// and for a wall's coupling.
TEST(BadParameters, NdampOutOfRange)
{
  for (const double ndamp : {1.5, -0.1})
    {
      dem::System s = valid_scene();
      s.contact.particle.ndamp = ndamp;
      expect_mentions(stepper_message(s), {"NDAMP", "0 <= NDAMP <= 1", "CONTROL_DISCRETE_ELEMENT"});
      dem::System w = valid_scene();
      w.walls.planes[0].coupling.ndamp = ndamp;
      expect_mentions(stepper_message(w), {"NDAMP", "0 <= NDAMP <= 1", "floor"});
    }
}

// Validation: TDAMP likewise, 0 ≤ TDAMP ≤ 1.
TEST(BadParameters, TdampOutOfRange)
{
  for (const double tdamp : {1.01, -0.5})
    {
      dem::System s = valid_scene();
      s.contact.particle.tdamp = tdamp;
      expect_mentions(stepper_message(s), {"TDAMP", "0 <= TDAMP <= 1"});
    }
}

// Validation: Coulomb friction, eq. (8), needs μ ≥ 0 (FRIC), and rolling friction FRICR ≥ 0.
TEST(BadParameters, NegativeFriction)
{
  dem::System s = valid_scene();
  s.contact.particle.fric = -0.3;
  const std::string m = stepper_message(s);
  expect_mentions(m, {"FRIC", "FRIC >= 0"});
  EXPECT_TRUE(mentions_number(m, -0.3, 1e-15)) << m; // values are printed with 17 digits
  dem::System w = valid_scene();
  w.walls.planes[0].coupling.fric = -0.1;
  expect_mentions(stepper_message(w), {"FRIC", "FRIC >= 0", "floor"});
  dem::System r = valid_scene();
  r.contact.particle.fricr = -0.01;
  expect_mentions(stepper_message(r), {"FRICR", "FRICR >= 0"});
}

// Validation: with NORMK > 0, eq. (5) needs κ = E/(3(1−2ν)), finite only for ν < 0.5: the message
// names PR and 0.5. With NORMK < 0 (κ unused) ν = 0.5 is accepted; ν > 0.5 never is.
TEST(BadParameters, PoissonRatioAtOneHalfWithScaledStiffness)
{
  for (const double nu : {0.5, 0.6})
    {
      dem::System s = valid_scene();
      s.materials[0].poisson_ratio = nu;
      s.contact.particle.normk = 0.01;
      s.walls.planes[0].coupling.normk = 0.01;
      expect_mentions(stepper_message(s), {"PR", "0.5", "glass"});
    }
  dem::System fixed_k = valid_scene();
  fixed_k.materials[0].poisson_ratio = 0.5;
  EXPECT_NO_THROW(dem::make_stepper(fixed_k));
  fixed_k.materials[0].poisson_ratio = 0.6;
  expect_mentions(stepper_message(fixed_k), {"PR", "0.5"});
  // a wall with NORMK > 0 needs κ of the particle material as well
  dem::System wall_k = valid_scene();
  wall_k.materials[0].poisson_ratio = 0.5;
  wall_k.walls.planes[0].coupling.normk = 0.01;
  expect_mentions(stepper_message(wall_k), {"PR", "0.5"});
}

// Validation: NORMK = 0 selects neither branch of eq. (5).
TEST(BadParameters, NormkZero)
{
  dem::System s = valid_scene();
  s.contact.particle.normk = 0.0;
  expect_mentions(stepper_message(s), {"NORMK", "NORMK != 0"});
  dem::System w = valid_scene();
  w.walls.planes[0].coupling.normk = 0.0;
  expect_mentions(stepper_message(w), {"NORMK", "NORMK != 0", "floor"});
}

// Validation: K_t = SHEARK·K_n with 0 < SHEARK ≤ 1.
TEST(BadParameters, ShearkOutOfRange)
{
  for (const double sheark : {0.0, -0.2, 1.5})
    {
      dem::System s = valid_scene();
      s.contact.particle.sheark = sheark;
      expect_mentions(stepper_message(s), {"SHEARK", "0 < SHEARK <= 1"});
    }
}

// Validation: Hertz restitution 0 < e ≤ 1.
TEST(BadParameters, HertzRestitutionOutOfRange)
{
  for (const double e : {0.0, 1.2})
    {
      dem::System s = valid_scene();
      s.contact.normal = dem::NormalModel::hertz;
      s.contact.particle.restitution = e;
      expect_mentions(stepper_message(s), {"restitution", "0 < e <= 1"});
    }
}

// Stability: a Δt above the critical step is refused and the message states both the chosen Δt
// (printed with 17 digits: matched to 1e-12) and the critical step (6 digits: matched to 1e-5);
// Δt exactly at the limit is accepted; Δt ≤ 0 is refused.
TEST(BadParameters, TimeStepAboveCriticalLimit)
{
  dem::System s = valid_scene();
  const double limit = dem::critical_time_step(s).limit;
  const double dt = 1.5 * limit;
  dem::StepperOptions o;
  o.time_step = dt;
  const std::string m = stepper_message(s, o);
  expect_mentions(m, {"time step", "critical"});
  EXPECT_TRUE(mentions_number(m, dt, 1e-12)) << m << " does not state dt = " << dt;
  EXPECT_TRUE(mentions_number(m, limit, 1e-5)) << m << " does not state the limit " << limit;
  EXPECT_TRUE(mentions_number(m, 1.5, 1e-5)) << m << " does not state the ratio 1.5";

  o.time_step = limit;
  EXPECT_NO_THROW(dem::make_stepper(s, o));
  o.time_step = -1e-6;
  expect_mentions(stepper_message(s, o), {"time step", "dt > 0"});
}

// Validation: the fraction of the critical step (used when time_step = 0) is in (0, 1].
TEST(BadParameters, TimeStepFractionAboveOne)
{
  dem::System s = valid_scene();
  dem::StepperOptions o;
  o.time_step_fraction = 1.5;
  expect_mentions(stepper_message(s, o), {"time step fraction", "1.5", "0 < fraction <= 1"});
  o.time_step_fraction = 0.0;
  expect_mentions(stepper_message(s, o), {"time step fraction", "0 < fraction <= 1"});
  o.time_step_fraction = 1.0;
  EXPECT_NO_THROW(dem::make_stepper(s, o));
}

// Validation: a plane's normal must be a unit vector (the overlap r − (x − o)·n assumes it).
TEST(BadParameters, WallWithNonUnitNormal)
{
  dem::System s = valid_scene();
  s.walls.planes[0].normal = Vec3(0, 0, 2);
  expect_mentions(stepper_message(s), {"floor", "normal", "unit"});
  s.walls.planes[0].normal = Vec3(0, 0, 0);
  expect_mentions(stepper_message(s), {"floor", "normal", "unit"});
}

// Validation: a particle's (or wall's) material index must name an existing material.
TEST(BadParameters, MaterialIndexOutOfRange)
{
  dem::System s = valid_scene();
  expect_mentions(message_of([&] { s.add_particle(Vec3(0, 0, 1), radius, 3); }),
                  {"material index", "3", "0 <= index < 1"});
  // bypassing System::add_particle: caught when the stepper is made
  s.particles.add(Vec3(0, 0, 1), radius, 7, s.materials[0]);
  expect_mentions(stepper_message(s), {"material of particle 2", "7", "0 <= material < 1"});
  dem::System w = valid_scene();
  w.walls.planes[0].material = 4;
  expect_mentions(stepper_message(w), {"material", "floor", "4"});
}

// Physics: the critical step of the linear law is the stability limit of the stepper's scheme for
// the damped oscillator, (2/ω)(√(1+4ζ²) − 2ζ), ω = √(K_n/m*), of the stiffest contact; 1e-12.
// Two equal free spheres, K_n = 1000 N/m, NDAMP = 0.3: m* = m/2 governs. A wall with the same
// K_n (m* = m) is softer in ω and does not change the limit; a wall with K_n = 8000 N/m
// (ω = √(8K/m) > √(2K/m)) and NDAMP 0.1 then governs, with its own NDAMP.
TEST(CriticalTimeStep, LinearLawMatchesHandComputation)
{
  const double m = sphere_mass(), z = 0.3;
  dem::System s;
  s.add_material({"glass", 1e7, 0.3, density});
  s.contact.particle.normk = -stiffness;
  s.contact.particle.ndamp = z;
  s.add_particle(Vec3(0, 0, 0.1), radius, 0);
  s.add_particle(Vec3(0.1, 0, 0.1), radius, 0);
  const double pair_limit = hand_limit(stiffness, 0.5 * m, z);
  dem::CriticalTimeStep c = dem::critical_time_step(s);
  EXPECT_NEAR(c.limit, pair_limit, 1e-12 * pair_limit);
  EXPECT_NEAR(c.contact_duration,
              dem::contact_duration_linear(stiffness, 0.5 * m, z, s.contact.sign),
              1e-12 * c.contact_duration);
  EXPECT_NE(c.governing.find("particle pair"), std::string::npos) << c.governing;

  dem::PlaneWall floor = dem::PlaneWall::infinite(Vec3::Zero(), Vec3::UnitZ());
  floor.name = "floor";
  floor.coupling = s.contact.particle;
  s.walls.planes.push_back(floor);
  c = dem::critical_time_step(s);
  EXPECT_NEAR(c.limit, pair_limit, 1e-12 * pair_limit) << c.governing;
  EXPECT_GT(hand_limit(stiffness, m, z), pair_limit); // the same-K wall is √2 slower

  const double zw = 0.1;
  s.walls.planes[0].coupling.normk = -8.0 * stiffness;
  s.walls.planes[0].coupling.ndamp = zw;
  const double wall_limit = hand_limit(8.0 * stiffness, m, zw);
  ASSERT_LT(wall_limit, pair_limit);
  c = dem::critical_time_step(s);
  EXPECT_NEAR(c.limit, wall_limit, 1e-12 * wall_limit);
  EXPECT_NEAR(c.contact_duration,
              dem::contact_duration_linear(8.0 * stiffness, m, zw, s.contact.sign),
              1e-12 * c.contact_duration);
  EXPECT_NE(c.governing.find("floor"), std::string::npos) << c.governing;

  // the stepper uses the same limit and refuses anything above it
  dem::StepperOptions o;
  o.time_step_fraction = 1.0;
  auto stepper = dem::make_stepper(s, o);
  EXPECT_NEAR(stepper->time_step(), wall_limit, 1e-12 * wall_limit);
  o.time_step = 1.001 * wall_limit;
  EXPECT_THROW(dem::make_stepper(s, o), dem::InvalidParameter);
}
