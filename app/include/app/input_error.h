#pragma once
/// @file
/// The one error type for bad user input in scene files and keyword decks: where it is (file,
/// line), what is wrong (parameter, value, valid range), in one message a user can act on.

#include <cstddef>
#include <stdexcept>
#include <string>

namespace app
{
  /**
   * Bad input in a file the user wrote. what() reads
   *   "<file>:<line>: <parameter> = <value>: <problem>; valid: <range>"
   * with the parts that do not apply left out (line 0 means "no line", e.g. a missing file;
   * an empty range means none applies, e.g. a syntax error). The command prints what() and exits
   * with a non-zero status, before writing any output.
   */
  class InputError : public std::runtime_error
  {
  public:
    /// @param file path as the user gave it
    /// @param line 1-based line number, 0 when the error has no line
    /// @param parameter the entry or card field as the user wrote it (e.g. "Contact/NDAMP")
    /// @param value the offending value as written
    /// @param problem what is wrong, in words
    /// @param valid_range the valid range or choices, empty when none applies
    InputError(std::string file, std::size_t line, std::string parameter, std::string value,
               std::string problem, std::string valid_range = {});

    const std::string &file() const { return file_; }
    std::size_t line() const { return line_; }
    const std::string &parameter() const { return parameter_; }
    const std::string &value() const { return value_; }
    const std::string &problem() const { return problem_; }
    const std::string &valid_range() const { return valid_range_; }

  private:
    std::string file_;
    std::size_t line_;
    std::string parameter_, value_, problem_, valid_range_;
  };
} // namespace app
