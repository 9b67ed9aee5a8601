#pragma once
/// @file
/// Internal to the factory: instantiates the stepper of one law composition. Shared by
/// stepper_factory.cpp (dry) and stepper_factory_wet.cpp (liquid bridges), two translation
/// units so that the two sets of instantiations compile in parallel.

#include <dem/system/stepper_impl.h>

namespace dem::detail
{
  /// Arguments every stepper constructor takes.
  struct StepperArguments
  {
    System &system;
    const CriticalTimeStep &critical;
    double dt, skin;
    unsigned int threads;
    double overlap;
    EnergyTracking energy;
    DomainDecomposition *decomposition;
  };

  template <class Normal, class Damping, class Tangential, class Rolling, class Cohesion>
  std::unique_ptr<Stepper> make(const StepperArguments &a)
  {
    using Law = contact::ContactLaw<Normal, Damping, Tangential, Rolling, Cohesion>;
    return std::make_unique<StepperImpl<Law>>(a.system, a.critical, a.dt, a.skin, a.threads,
                                              a.overlap, a.energy, a.decomposition);
  }

  /// Which rolling sub-model a scene gets: none (FRICR = 0 everywhere), or its RollingModel.
  enum class Rolling
  {
    none,
    constant_torque,
    epsd
  };

  /// The three rolling choices with one tangential model.
  template <class Normal, class Damping, class Tangential, class Cohesion>
  std::unique_ptr<Stepper> with_rolling(const Rolling rolling, const StepperArguments &a)
  {
    using namespace contact;
    switch (rolling)
      {
        case Rolling::constant_torque:
          return make<Normal, Damping, Tangential, rolling::ConstantTorque, Cohesion>(a);
        case Rolling::epsd:
          return make<Normal, Damping, Tangential, rolling::Epsd, Cohesion>(a);
        case Rolling::none:
          break;
      }
    return make<Normal, Damping, Tangential, rolling::None, Cohesion>(a);
  }

  /// The six friction/rolling combinations of one normal law, damping and cohesion.
  template <class Normal, class Damping, class Cohesion>
  std::unique_ptr<Stepper> with_friction(const bool friction, const Rolling rolling,
                                         const StepperArguments &a)
  {
    if (friction)
      return with_rolling<Normal, Damping, contact::tangential::Coulomb, Cohesion>(rolling, a);
    return with_rolling<Normal, Damping, contact::tangential::None, Cohesion>(rolling, a);
  }

  /// The wet compositions (cohesion::Capillary), in stepper_factory_wet.cpp.
  std::unique_ptr<Stepper> make_wet(bool hertz, bool friction, Rolling rolling,
                                    const StepperArguments &a);
} // namespace dem::detail
