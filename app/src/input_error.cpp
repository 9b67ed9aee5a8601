#include <app/input_error.h>

#include <utility>

namespace app
{
  namespace
  {
    std::string compose(const std::string &file, const std::size_t line,
                        const std::string &parameter, const std::string &value,
                        const std::string &problem, const std::string &valid_range)
    {
      std::string m = file;
      if (line > 0)
        m += ":" + std::to_string(line);
      m += ": ";
      if (!parameter.empty())
        {
          m += parameter;
          if (!value.empty())
            m += " = " + value;
          m += ": ";
        }
      m += problem;
      if (!valid_range.empty())
        m += "; valid: " + valid_range;
      return m;
    }
  } // namespace

  InputError::InputError(std::string file, std::size_t line, std::string parameter,
                         std::string value, std::string problem, std::string valid_range)
    : std::runtime_error(compose(file, line, parameter, value, problem, valid_range))
    , file_(std::move(file))
    , line_(line)
    , parameter_(std::move(parameter))
    , value_(std::move(value))
    , problem_(std::move(problem))
    , valid_range_(std::move(valid_range))
  {}
} // namespace app
