#pragma once
/// @file
/// The grammar of ParameterHandler's text format, read without deal.II: what a `.prm` file sets
/// and where. The scene reader checks every entry of a scene against it before ParameterHandler
/// reads the file; `demfem calibrate` reads its configuration with it.

#include <cstddef>
#include <filesystem>
#include <map>
#include <set>
#include <string>
#include <vector>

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

  /**
   * A configuration file in the `.prm` grammar whose sections and entries are known up front
   * (`demfem calibrate`, `demfem sweep`): reading it refuses an unknown section or entry with its
   * line and the valid names; the getters refuse a value out of range naming file, line, entry,
   * value and range (InputError). Entries not set give the fallback.
   */
  class PrmConfig
  {
  public:
    PrmConfig(const std::filesystem::path &file, const std::set<std::string> &sections,
              const std::set<std::string> &entries);
    const std::string &file() const { return file_; }
    bool has_section(const std::string &path) const { return text_.sections.count(path) > 0; }
    /// The entry's line; if not set, the line its section opens on; 0 if neither.
    std::size_t line(const std::string &path) const;
    std::string text(const std::string &path, const std::string &fallback = {}) const;
    /// A finite number in [lo, hi] (`range` says so in words).
    double number(const std::string &path, double fallback, double lo, double hi,
                  const std::string &range) const;
    /// A whole number in [lo, hi].
    double integer(const std::string &path, double fallback, double lo, double hi,
                   const std::string &range) const;
    /// Comma-separated finite numbers (at least one).
    std::vector<double> numbers(const std::string &path, const std::string &range) const;

  private:
    std::string file_;
    PrmText text_;
  };
} // namespace app
