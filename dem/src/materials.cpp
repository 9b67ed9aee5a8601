#include <dem/core/error.h>
#include <dem/materials/material.h>

#include <cmath>
#include <sstream>

namespace dem
{
  namespace
  {
    std::string format_message(const std::string &parameter, const double value,
                               const std::string &valid_range)
    {
      std::ostringstream s;
      s.precision(17);
      s << parameter << " = " << value << " is outside its valid range " << valid_range;
      return s.str();
    }
  } // namespace

  InvalidParameter::InvalidParameter(const std::string &parameter, const double value,
                                     const std::string &valid_range)
    : std::invalid_argument(format_message(parameter, value, valid_range)), parameter_(parameter)
  {}

  InvalidParameter::InvalidParameter(const std::string &parameter, const std::string &message)
    : std::invalid_argument(parameter + ": " + message), parameter_(parameter)
  {}

  void require_in_range(const std::string &parameter, const double value, const double lo,
                        const double hi, const std::string &valid_range)
  {
    if (!std::isfinite(value) || value < lo || value > hi)
      throw InvalidParameter(parameter, value, valid_range);
  }

  void Material::validate(const bool needs_bulk_modulus) const
  {
    const std::string p = "material '" + name + "': ";
    if (!(young_modulus > 0.0) || !std::isfinite(young_modulus))
      throw InvalidParameter(p + "E", young_modulus, "E > 0 [Pa]");
    if (!(density > 0.0) || !std::isfinite(density))
      throw InvalidParameter(p + "RO", density, "RO > 0 [kg/m^3]");
    if (needs_bulk_modulus)
      {
        if (!(poisson_ratio > -1.0 && poisson_ratio < 0.5))
          throw InvalidParameter(p + "PR", poisson_ratio,
                                 "-1 < PR < 0.5 (the bulk modulus E/(3(1-2 PR)) of eq. (5) needs "
                                 "PR < 0.5 when NORMK > 0)");
      }
    else if (!(poisson_ratio > -1.0 && poisson_ratio <= 0.5))
      throw InvalidParameter(p + "PR", poisson_ratio, "-1 < PR <= 0.5");
  }
} // namespace dem
