#pragma once
/// @file
/// Errors raised by the DEM library. Every message names the parameter, the value and the valid
/// range, so that a scene reader can prefix file and line and pass it on unchanged.

#include <dem/core/types.h>

#include <limits>
#include <optional>
#include <stdexcept>
#include <string>

namespace dem
{
  /// A parameter given by the user is outside its valid range.
  class InvalidParameter : public std::invalid_argument
  {
  public:
    /// @param parameter name as the user wrote it (e.g. "NDAMP")
    /// @param value the offending value
    /// @param valid_range human-readable range, e.g. "0 <= NDAMP <= 1"
    InvalidParameter(const std::string &parameter, double value, const std::string &valid_range);

    /// For non-numeric problems (a missing material, an empty scene).
    InvalidParameter(const std::string &parameter, const std::string &message);

    const std::string &parameter() const { return parameter_; }

  private:
    std::string parameter_;
  };

  /**
   * What a blow-up looked like where it was detected, field by field, so that a driver can print
   * or log it in its own format (BlowUp::what() gives all of it in one sentence).
   */
  struct BlowUpReport
  {
    /// What was detected.
    enum class Kind
    {
      non_finite,        ///< a position or velocity became NaN or infinite
      excessive_overlap, ///< an overlap exceeded StepperOptions::max_overlap_fraction
      /// a particle, or a two-sided wall, moved more than Stepper::max_step_fraction of the
      /// (smallest) particle radius in one step: it can pass through a wall or another sphere
      excessive_displacement,
      /// the centre of a particle crossed a face of a two-sided wall (a mesh wall or a
      /// rectangle) within one step: it passed through the wall
      tunnelling
    };
    Kind kind = Kind::excessive_overlap;
    double time = 0.0;          ///< simulated time of the step that failed [s]
    ParticleId particle = 0;    ///< stable id of the particle concerned
    /// Stable id of the other particle of the contact, if the partner is a particle.
    std::optional<ParticleId> partner_particle;
    /// Name of the wall of the contact, if the partner is a wall (empty otherwise).
    std::string partner_wall;
    Vec3 position = Vec3::Zero(); ///< position of `particle` [m] (may be non-finite)
    Vec3 velocity = Vec3::Zero(); ///< velocity of `particle` [m/s] (may be non-finite)
    /// Overlap / the smaller radius of the contact (excessive_overlap; NaN for non_finite).
    double overlap_fraction = 0.0;
    double overlap = 0.0;       ///< overlap [m] (excessive_overlap; NaN for non_finite)
    double overlap_limit = 0.0; ///< StepperOptions::max_overlap_fraction in use
    /// Normal approach speed of the contact, −ḋ_int > 0 when closing [m/s] (excessive_overlap).
    double approach_speed = 0.0;
    /// Displacement in the step / the particle radius (excessive_displacement: of the particle
    /// or, with partner_wall, of the wall's fastest node against the smallest radius;
    /// tunnelling: relative to the wall). NaN where it does not apply.
    double radii_per_step = std::numeric_limits<double>::quiet_NaN();
    /// Largest Δt at which that displacement stays within the limit [s] (NaN where it does not
    /// apply).
    double time_step_needed = std::numeric_limits<double>::quiet_NaN();
    double time_step = 0.0;          ///< Δt in use [s]
    double critical_time_step = 0.0; ///< the scene's stability limit [s]
    std::string governing_contact;   ///< which contact sets the critical step
    std::string cause;               ///< the likely cause, in words
    /// On a decomposition (StepperOptions::decomposition): the process that found the failure,
    /// which alone has its particle. 0 without a decomposition.
    int process = 0;
    /// True on every other process of a decomposition: only `time` and `process` are set, the
    /// particle and the cause are in that process's report.
    bool elsewhere = false;

    /// "particle 7", "wall 'floor'", or "none".
    std::string partner() const;
    /// One sentence with every field; what BlowUp::what() returns.
    std::string message() const;
  };

  /// The simulation became unphysical (NaN, overlap beyond a fraction of the radius). Carries the
  /// structured BlowUpReport; what() is its message().
  class BlowUp : public std::runtime_error
  {
  public:
    explicit BlowUp(BlowUpReport report);

    /// The fields of the failure.
    const BlowUpReport &report() const { return report_; }

  private:
    BlowUpReport report_;
  };

  /**
   * A checkpoint could not be written or was refused on reading. The message names the file and
   * says why; reason() says it for a program.
   */
  class CheckpointError : public std::runtime_error
  {
  public:
    /// Why a checkpoint failed.
    enum class Reason
    {
      io_error,            ///< the file cannot be opened, read, written or renamed
      not_a_checkpoint,    ///< the file does not start with the checkpoint magic
      unsupported_version, ///< written by a format version this build does not read
      truncated,           ///< the file ends before the size its header states
      corrupt,             ///< checksum mismatch, trailing bytes, or inconsistent contents
      scene_mismatch,      ///< written for a scene with other static data (fingerprint)
      stepper_mismatch     ///< written by a stepper of another law, Δt or skin
    };

    CheckpointError(const Reason reason, const std::string &path, const std::string &detail);

    Reason reason() const { return reason_; }
    const std::string &path() const { return path_; }
    /// Short name of a reason, e.g. "truncated".
    static const char *name(const Reason reason);

  private:
    Reason reason_;
    std::string path_;
  };

  /// Throws InvalidParameter unless lo <= value <= hi (and value is finite).
  void require_in_range(const std::string &parameter, double value, double lo, double hi,
                        const std::string &valid_range);
} // namespace dem
