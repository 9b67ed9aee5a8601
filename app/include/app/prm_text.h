#pragma once
/// @file
/// The grammar of ParameterHandler's text format, read without deal.II: what a `.prm` file sets
/// and where. The scene reader checks every entry of a scene against it before ParameterHandler
/// reads the file; `demfem calibrate` reads its configuration with it.

#include <cstddef>
#include <map>
#include <string>

namespace app
{
  /// An entry's value as written, and its line.
  struct PrmEntry
  {
    std::size_t line = 0;
    std::string value;
  };

  /// What a `.prm` text sets: every entry by its path ("Contact/NDAMP") and the line each
  /// section ("Material 1") opens on.
  struct PrmText
  {
    std::map<std::string, PrmEntry> entries;
    std::map<std::string, std::size_t> sections;
  };

  /**
   * Reads `subsection NAME`, `end`, `set NAME = VALUE`, `#` comments and `\` continuation
   * lines. Throws InputError (file, line, what is wrong) for a syntax error, an `end` without a
   * section, a section never closed, and a section or entry given twice.
   */
  PrmText scan_prm_text(const std::string &text, const std::string &file);
} // namespace app
