#pragma once
/// @file
/// What a run writes: ParaView files (VTU XML, ASCII, and the PVD collections that index them)
/// for particles and walls, and the atomic file write every output goes through.

#include <dem/core/types.h>
#include <dem/system/system.h>

#include <filesystem>
#include <functional>
#include <ostream>
#include <string>
#include <utility>
#include <vector>

namespace app
{
  /// Writes `content` to `path` + ".tmp", flushes and closes it, then renames it over `path`, so
  /// that a run killed at any moment leaves either the old file or the new one, never a torn one.
  /// Throws std::runtime_error naming the file when it cannot be written.
  void write_file_atomically(const std::filesystem::path &path, const std::string &content);

  /// The same with the content streamed by `write` into the temporary file, never held in memory
  /// whole (a 1e6-particle snapshot is ≈ 0.5 GB of text); an exception from `write` removes the
  /// temporary file and propagates.
  void write_file_atomically(const std::filesystem::path &path,
                             const std::function<void(std::ostream &)> &write);

  /// Particles as a VTK UnstructuredGrid of vertices, with point data id, radius, velocity,
  /// angular_velocity, force, torque and material, written to `out`: the first `n_particles`
  /// slots of the store (a decomposed run's piece: the particles this rank owns), all by default.
  void write_particles_vtu(std::ostream &out, const dem::System &system,
                           std::size_t n_particles = std::size_t(-1));

  /// A parallel VTU (.pvtu) of particle pieces that write_particles_vtu() wrote (file names
  /// relative to the .pvtu), one per rank of a decomposed run.
  std::string particles_pvtu(const std::vector<std::string> &pieces);

  /**
   * Walls as a VTK UnstructuredGrid of polygons, with cell data wall (index), force and torque
   * (the wall's total load). Rectangles and mesh walls are drawn as they are; an infinite plane
   * and a cylinder (which has no length) are drawn over the box [lo, hi] that the caller chooses
   * (e.g. the particles' bounding box, enlarged): planes as the square of the plane through the
   * box, cylinders as 48 facets around the axis between the box's extreme axial positions.
   */
  std::string walls_vtu(const dem::System &system, const dem::Vec3 &lo, const dem::Vec3 &hi);

  /// A PVD collection: (time, file name relative to the .pvd) per snapshot.
  std::string pvd(const std::vector<std::pair<double, std::string>> &snapshots);

  /// Positions and radii of a particle snapshot read back (read_particles_vtu()).
  struct ParticleSnapshot
  {
    std::vector<dem::Vec3> position;
    std::vector<double> radius;
    std::vector<std::uint64_t> id; ///< stable ids
  };

  /// Reads the positions, radii and ids of a VTU that write_particles_vtu() wrote (the exact
  /// doubles: it writes the shortest text that reads back the same), or of a .pvtu that
  /// particles_pvtu() wrote (its pieces, in order, concatenated). Throws std::runtime_error
  /// naming the file for a missing file or one without those arrays or with mismatched counts.
  ParticleSnapshot read_particles_vtu(const std::filesystem::path &file);

  /// Reads a PVD collection that pvd() wrote: (time, file) per snapshot, each file as the path
  /// of the snapshot (the .pvd's directory joined with its name). Throws std::runtime_error
  /// naming the file when it cannot be read or holds no data set.
  std::vector<std::pair<double, std::filesystem::path>> read_pvd(const std::filesystem::path &file);
} // namespace app
