#pragma once
/// @file
/// Scene files: reading `.prm` and `.json` (deal.II ParameterHandler syntax) into a Scene, writing
/// a Scene back as `.prm`, and the documentation of every entry.
///
/// deal.II stays inside app/src/scene_file.cpp: this header is plain C++.

#include <app/scene.h>

#include <cstddef>
#include <filesystem>
#include <iosfwd>
#include <map>
#include <string>

namespace app
{
  /// Where the entries and sections of a scene file are, for messages about them after reading
  /// (e.g. an inserted particle that overlaps a wall, found when the scene is built).
  struct SourceMap
  {
    std::string file;                         ///< as the user gave it
    std::map<std::string, std::size_t> lines; ///< entry or section path → 1-based line
    /// Line of `path` ("Insertion 2/Particles"); if the entry was not set in the file, the line
    /// of the innermost section around it that was; 0 if none.
    std::size_t line_of(const std::string &path) const;
  };

  /**
   * Reads a scene file: `.prm` (ParameterHandler text) or `.json`.
   *
   * Indexed sections are numbered from 1 in the file order the reader expects:
   * `Material 1`, `Material 2`, ..., likewise `Plane wall N`, `Cylinder wall N`, `Mesh wall N`,
   * `Insertion N`, `Probe N`. Every entry has a default (see print_parameters()).
   *
   * Throws InputError naming the file, the line, the entry (as a path like
   * "Contact/NDAMP"), the value and its valid range, for: a missing or unreadable file, syntax
   * errors, unknown sections or entries, values of the wrong type or out of range, and
   * inconsistent entries (a material name used but not defined, min ≥ max, ...).
   */
  Scene read_scene_file(const std::filesystem::path &file, SourceMap *source = nullptr);

  /// Reads a scene from text (as read_scene_file() reads a file; `name` is used in messages and
  /// its extension chooses the syntax).
  Scene read_scene_text(const std::string &text, const std::string &name,
                        SourceMap *source = nullptr);

  /// Writes `scene` as `.prm` text that read_scene_file() reads back to an equal Scene (numbers
  /// in the shortest form that reads back to the same double). Throws std::invalid_argument for a
  /// text entry a `.prm` file cannot hold (containing '#', a backslash or a line break).
  void write_scene_file(const Scene &scene, std::ostream &out);

  /// Writes the documentation of every entry (default, unit, valid range) as ParameterHandler
  /// text, one instance of each indexed section.
  void print_parameters(std::ostream &out);
} // namespace app
