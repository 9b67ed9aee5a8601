#include <dem/core/error.h>
#include "stepper_compositions.h"

#include <omp.h>

#include <algorithm>
#include <sstream>

namespace dem
{
  std::unique_ptr<Stepper> make_stepper(System &system, const StepperOptions &o)
  {
    system.validate();
    const CriticalTimeStep critical = critical_time_step(system);

    double dt = o.time_step;
    if (dt == 0.0)
      {
        require_in_range("time step fraction", o.time_step_fraction, 1e-12, 1.0,
                         "0 < fraction <= 1 of the critical step");
        dt = o.time_step_fraction * critical.limit;
      }
    if (!(dt > 0.0) || !std::isfinite(dt))
      throw InvalidParameter("time step", dt, "dt > 0 [s]");
    if (dt > critical.limit)
      {
        std::ostringstream range;
        range.precision(6);
        range << "0 < dt <= " << critical.limit << " s, the critical step (" << critical.governing
              << "); dt is " << dt / critical.limit << " times the limit";
        throw InvalidParameter("time step", dt, range.str());
      }
    // f = 1 is refused: a sphere can never overlap a two-sided wall (a mesh, a rectangle) by
    // more than its radius, so at 1 no passage through such a wall could ever be detected
    if (!(o.max_overlap_fraction < 1.0))
      throw InvalidParameter("max overlap fraction", o.max_overlap_fraction,
                             "0 < max overlap fraction < 1 (at 1 a sphere passing through a "
                             "two-sided wall, which it overlaps by at most its radius, could "
                             "never be detected)");
    require_in_range("max overlap fraction", o.max_overlap_fraction, 1e-12, 1.0,
                     "0 < max overlap fraction < 1");
    const auto &r = system.particles.radius;
    const double r_min = *std::min_element(r.begin(), r.end());
    const double skin = o.skin > 0.0 ? o.skin : 0.2 * r_min;
    require_in_range("skin", o.skin, 0.0, 1e300, "skin >= 0 [m] (0: 0.1 x smallest diameter)");
    // All cores by default, but a small scene runs serially: a thread team costs a few µs per
    // parallel region, more than a step of a few thousand particles gains. An explicit count is
    // honoured as given.
    constexpr Index min_parallel_particles = 4096;
    const unsigned int threads =
      o.n_threads > 0 ? o.n_threads
      : system.particles.n_particles() >= min_parallel_particles
        ? static_cast<unsigned int>(omp_get_max_threads())
        : 1u;

    require_in_range("rolling damping ratio", system.contact.rolling_damping, 0.0, 1.0,
                     "0 <= rolling damping ratio <= 1 (fraction of critical, EPSD rolling model)");
    bool friction = system.contact.particle.fric > 0.0;
    bool any_rolling = system.contact.particle.fricr > 0.0;
    for (unsigned int w = 0; w < system.walls.n_walls(); ++w)
      {
        friction = friction || system.walls.common(w).coupling.fric > 0.0;
        any_rolling = any_rolling || system.walls.common(w).coupling.fricr > 0.0;
      }
    using detail::Rolling;
    const Rolling rolling = !any_rolling ? Rolling::none
                            : system.contact.rolling_model == RollingModel::epsd
                              ? Rolling::epsd
                              : Rolling::constant_torque;
    using namespace contact;
    const detail::StepperArguments a{system, critical, dt, skin, threads, o.max_overlap_fraction,
                                     o.energy, o.decomposition};
    const bool hertz = system.contact.normal == NormalModel::hertz;
    if (system.contact.capillary.wet)
      return detail::make_wet(hertz, friction, rolling, a);
    if (!hertz)
      return detail::with_friction<normal::LinearLsDyna, damping::CriticalFraction,
                                   cohesion::None>(friction, rolling, a);
    return detail::with_friction<normal::Hertz, damping::Tsuji, cohesion::None>(friction, rolling,
                                                                                a);
  }
} // namespace dem
