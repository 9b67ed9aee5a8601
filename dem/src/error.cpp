#include <dem/core/error.h>

#include <sstream>
#include <utility>

namespace dem
{
  std::string BlowUpReport::partner() const
  {
    if (partner_particle)
      return "particle " + std::to_string(*partner_particle);
    if (!partner_wall.empty())
      return "wall '" + partner_wall + "'";
    return "none";
  }

  std::string BlowUpReport::message() const
  {
    std::ostringstream s;
    s.precision(6);
    if (elsewhere)
      {
        s << "blow-up at t = " << time << " s on process " << process
          << " of the decomposition, which holds the particle and its report";
        return s.str();
      }
    s << "blow-up at t = " << time << " s: particle " << particle;
    if (kind == Kind::non_finite)
      s << " has a non-finite position or velocity (NaN/Inf)";
    else if (kind == Kind::excessive_displacement)
      {
        if (!partner_wall.empty())
          s << ": " << partner() << " moves " << radii_per_step
            << " radii of this (the smallest) particle per step";
        else
          s << " moves " << radii_per_step << " radii per step";
        s << "; dt must be below " << time_step_needed << " s";
      }
    else if (kind == Kind::tunnelling)
      s << " passed through " << partner() << " (its centre crossed the surface within one step, "
        << radii_per_step << " radii relative to the wall); dt must be below " << time_step_needed
        << " s";
    else
      s << " and " << partner() << " overlap by " << overlap << " m, " << overlap_fraction
        << " of the smaller radius (limit " << overlap_limit << "), closing at " << approach_speed
        << " m/s";
    s << "; position (" << position.transpose() << ") m, velocity (" << velocity.transpose()
      << ") m/s; dt = " << time_step << " s against the critical step " << critical_time_step
      << " s";
    if (!governing_contact.empty())
      s << " (" << governing_contact << ")";
    if (!cause.empty())
      s << ". Likely cause: " << cause;
    return s.str();
  }

  BlowUp::BlowUp(BlowUpReport report)
    : std::runtime_error(report.message()), report_(std::move(report))
  {}

  const char *CheckpointError::name(const Reason reason)
  {
    switch (reason)
      {
        case Reason::io_error:
          return "input/output error";
        case Reason::not_a_checkpoint:
          return "not a checkpoint";
        case Reason::unsupported_version:
          return "unsupported format version";
        case Reason::truncated:
          return "truncated";
        case Reason::corrupt:
          return "corrupt";
        case Reason::scene_mismatch:
          return "written for another scene";
        case Reason::stepper_mismatch:
          return "written by another stepper configuration";
      }
    return "unknown";
  }

  CheckpointError::CheckpointError(const Reason reason, const std::string &path,
                                   const std::string &detail)
    : std::runtime_error("checkpoint '" + path + "': " + name(reason) + ": " + detail),
      reason_(reason), path_(path)
  {}
} // namespace dem
