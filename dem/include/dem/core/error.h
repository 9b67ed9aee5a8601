#pragma once
/// @file
/// Errors raised by the DEM library. Every message names the parameter, the value and the valid
/// range, so that a scene reader can prefix file and line and pass it on unchanged.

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

  /// The simulation became unphysical (NaN, overlap beyond the radius): names particle, time, cause.
  class BlowUp : public std::runtime_error
  {
  public:
    using std::runtime_error::runtime_error;
  };

  /// Throws InvalidParameter unless lo <= value <= hi (and value is finite).
  void require_in_range(const std::string &parameter, double value, double lo, double hi,
                        const std::string &valid_range);
} // namespace dem
