// Head-on collision of two equal spheres without gravity (linear LS-DYNA law, NDAMP = 0.3,
// repulsive only): checks that momentum is conserved and that the restitution matches
// dem::restitution_linear within 2 %. Returns non-zero on failure.
#include <dem/contact/restitution.h>
#include <dem/system/stepper.h>
#include <dem/system/system.h>

#include <cmath>
#include <cstdio>

int main()
{
  dem::System s;
  const unsigned int m = s.add_material({"glass", 6e10, 0.23, 2500.0});
  s.contact.particle.ndamp = 0.3;
  s.contact.particle.normk = 0.01;
  const double r = 0.01, v0 = 1.0;
  s.add_particle(dem::Vec3(-1.5 * r, 0, 0), r, m, dem::Vec3(v0, 0, 0));
  s.add_particle(dem::Vec3(1.5 * r, 0, 0), r, m, dem::Vec3(-v0, 0, 0));

  dem::StepperOptions options;
  options.time_step_fraction = 0.01;
  options.n_threads = 1;
  const auto stepper = dem::make_stepper(s, options);

  bool touched = false;
  unsigned long steps = 0;
  for (; steps < 10000000; ++steps)
    {
      stepper->step(1);
      const std::size_t n = stepper->n_contacts();
      if (n > 0)
        touched = true;
      else if (touched)
        break;
    }
  const dem::ParticleStore &p = s.particles;
  const double v_rel = (p.velocity[p.slot_of(1)] - p.velocity[p.slot_of(0)]).x();
  const double e = v_rel / (2.0 * v0);
  const double e_ref = dem::restitution_linear(0.3, dem::NormalForceSign::repulsive_only);
  const double momentum = p.linear_momentum().norm();
  std::printf("demfem_consumer: %s, %lu steps of %.3g s, e = %.5f (closed form %.5f), "
              "|momentum| = %.3g kg m/s\n",
              stepper->composition().c_str(), steps, stepper->time_step(), e, e_ref, momentum);

  bool ok = true;
  if (!touched)
    {
      std::fprintf(stderr, "FAIL: the spheres never touched\n");
      ok = false;
    }
  if (!(std::abs(e - e_ref) < 0.02 * e_ref))
    {
      std::fprintf(stderr, "FAIL: restitution %.6f differs from %.6f by more than 2 %%\n", e,
                   e_ref);
      ok = false;
    }
  if (!(momentum < 1e-12 * p.mass[0] * v0))
    {
      std::fprintf(stderr, "FAIL: momentum %.3g is not conserved\n", momentum);
      ok = false;
    }
  return ok ? 0 : 1;
}
