#include "stepper_compositions.h"

namespace dem::detail
{
  std::unique_ptr<Stepper> make_wet(const bool hertz, const bool friction, const Rolling rolling,
                                    const StepperArguments &a)
  {
    using namespace contact;
    if (!hertz)
      return with_friction<normal::LinearLsDyna, damping::CriticalFraction, cohesion::Capillary>(
        friction, rolling, a);
    return with_friction<normal::Hertz, damping::Tsuji, cohesion::Capillary>(friction, rolling, a);
  }
} // namespace dem::detail
