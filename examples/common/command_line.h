#pragma once
/// @file
/// The command lines of the example drivers: `--name value` options and flags, with a clear
/// message for a missing or malformed value (std::invalid_argument, naming the option).

#include <cerrno>
#include <cstdlib>
#include <stdexcept>
#include <string>

namespace examples
{
  /// Walks argv[1..]: `while (line.next()) { if (line.is("--end-time")) x = line.number(); ... }`.
  class CommandLine
  {
  public:
    CommandLine(const int argc, char **argv) : argc_(argc), argv_(argv) {}

    /// Moves to the next argument; false after the last.
    bool next() { return ++i_ < argc_; }
    /// The current argument.
    std::string current() const { return argv_[i_]; }
    bool is(const char *option) const { return current() == option; }

    /// The argument after the current option, which it consumes.
    std::string text()
    {
      const std::string option = current();
      if (i_ + 1 >= argc_)
        throw std::invalid_argument(option + " needs a value");
      return argv_[++i_];
    }

    /// text() as a finite number.
    double number()
    {
      const std::string option = current(), t = text();
      char *end = nullptr;
      errno = 0;
      const double x = std::strtod(t.c_str(), &end);
      if (t.empty() || *end != '\0' || errno == ERANGE || !(x - x == 0.0))
        throw std::invalid_argument(option + " " + t + ": not a number");
      return x;
    }

    /// text() as a count, a whole number ≥ 0.
    unsigned long count()
    {
      const std::string option = current(), t = text();
      char *end = nullptr;
      errno = 0;
      const unsigned long n = std::strtoul(t.c_str(), &end, 10);
      if (t.empty() || t[0] == '-' || *end != '\0' || errno == ERANGE)
        throw std::invalid_argument(option + " " + t + ": not a whole number >= 0");
      return n;
    }

  private:
    int argc_;
    char **argv_;
    int i_ = 0;
  };
} // namespace examples
