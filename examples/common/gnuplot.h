#pragma once
/// @file
/// What the example drivers share to turn their gnuplot scripts into PNGs.

#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <initializer_list>
#include <sstream>
#include <string>

namespace examples
{
  /// True when `program` is an executable file in one of the directories of PATH.
  inline bool on_path(const std::string &program)
  {
    const char *path = std::getenv("PATH");
    if (!path)
      return false;
    std::stringstream ss(path);
    std::string dir;
    while (std::getline(ss, dir, ':'))
      {
        const std::filesystem::path p = std::filesystem::path(dir.empty() ? "." : dir) / program;
        std::error_code ec;
        if (std::filesystem::is_regular_file(p, ec) && ::access(p.c_str(), X_OK) == 0)
          return true;
      }
    return false;
  }

  /// `s` quoted for a POSIX shell.
  inline std::string shell_quote(const std::string &s)
  {
    std::string q = "'";
    for (const char c : s)
      q += c == '\'' ? std::string("'\\''") : std::string(1, c);
    return q + "'";
  }

  enum class PlotResult
  {
    plotted,
    no_gnuplot, ///< gnuplot is not on PATH: the scripts are left for the user
    failed      ///< gnuplot ran and failed
  };

  /// Runs gnuplot on each script, inside `dir` (where the scripts and their data are).
  inline PlotResult run_gnuplot(const std::filesystem::path &dir,
                                std::initializer_list<const char *> scripts)
  {
    if (!on_path("gnuplot"))
      return PlotResult::no_gnuplot;
    std::string cmd = "cd " + shell_quote(dir.string());
    for (const char *script : scripts)
      cmd += std::string(" && gnuplot ") + script;
    return std::system(cmd.c_str()) == 0 ? PlotResult::plotted : PlotResult::failed;
  }
} // namespace examples
