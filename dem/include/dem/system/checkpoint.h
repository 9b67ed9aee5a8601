#pragma once
/// @file
/// Checkpoints that restart bitwise: the full dynamic state of a System and of the Stepper that
/// advances it, plus an opaque blob for the driver's own counters.
///
/// <h3>What is stored</h3>
/// The System's dynamic state — time, gravity, every particle array in its current slot order
/// (stable ids included), the pose, prescribed motion and load of every wall, mesh node positions,
/// velocities and loads — and, through Stepper::write_state(), the stepper's internal state:
/// the neighbour list's reference positions (the list itself is rebuilt from them, bit for bit,
/// and verified against a stored hash), the contact history of pairs, walls and mesh contacts,
/// the predicted velocities, the plane culling state, step and rebuild counters and the energy
/// tally. Restoring into a fresh System + Stepper built from the same scene and stepping on gives
/// the same bits as never having stopped, for any thread count.
///
/// <h3>Format (version 6; the header has not changed since version 2)</h3>
/// Little-endian, fixed-width fields:
///
///     offset  size  field
///          0     8  magic "DEMFEMCP"
///          8     4  format version (uint32)
///         12     4  reserved, 0
///         16     8  scene fingerprint (uint64, scene_fingerprint())
///         24     8  payload size in bytes (uint64)
///         32     8  FNV-1a-64 of bytes 0..31 followed by the payload (uint64)
///         40     …  payload: four length-prefixed sections (uint64 size, then the bytes):
///                   system state, stepper state (Stepper::write_state()), user data, scene
///                   entries
///
/// The user data is length-prefixed and comes before anything a reader needs a System for, so
/// read_checkpoint_info() returns it without a System to restore into (a driver that must rebuild
/// its scene from it, e.g. particles a pour added, reads it first). The scene entries are the
/// scene's static data item by item (materials, contact parameters, walls, each as text, named as
/// the scene language names it: "Contact/FRIC", "Plane wall 1 ('floor')/Coupling/NDAMP"), from
/// which the fingerprint is computed: a checkpoint of another scene is refused naming the items
/// that differ, with both values, or the particle (by id) whose radius, mass, fixed state,
/// inertia or material differs.
///
/// Checks on reading, in this order, each refusal a CheckpointError with its Reason: the file
/// opens (io_error); magic (not_a_checkpoint); version (unsupported_version); the file holds the
/// header and the stated payload (truncated); no trailing bytes and the checksum matches
/// (corrupt); the fingerprint matches the scene (scene_mismatch: "Contact/FRIC: checkpoint 0.3,
/// scene 0.5", at most four such items and how many more); the stepper's law composition,
/// Δt, skin and sizes match (stepper_mismatch). Nothing is modified before all header checks
/// have passed; a refusal while parsing a payload that passed its checksum (which only a bug can
/// cause) leaves the System and Stepper in an unspecified state.
///
/// <h3>Atomic writes</h3>
/// write_checkpoint() writes `path` + ".tmp" in the same directory, flushes it, and renames it
/// over `path`, so a run killed while writing leaves the previous checkpoint intact.

#include <dem/core/error.h>
#include <dem/core/types.h>

#include <bit>
#include <cstdint>
#include <cstring>
#include <istream>
#include <ostream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <vector>

namespace dem
{
  struct System;
  class Stepper;

  /// The checkpoint format version this build writes and reads.
  /// 2: EnergyTally::capillary; 3: and tangential_stiffness_work; 4: the EPSD rolling springs
  /// (written only by EPSD laws) and their instantaneous energy terms in the stepper's power
  /// sums, and lever arm, rolling radius, rolling model and rolling damping in the fingerprint;
  /// 5: the scene entries section, and the fingerprint computed from it; 6: the contacts' last
  /// normal forces (pairs and analytic walls), which the normal dashpot reads.
  /// Older versions are refused (unsupported_version), as before.
  inline constexpr std::uint32_t checkpoint_format_version = 6;

  /**
   * 64-bit fingerprint of the scene's static data: particle count and, independent of the slot
   * order, every particle's stable id, radius, mass, inertia, fixed state and material; the
   * materials; the contact model and its parameters; every wall's type, name, coupling
   * parameters, material and fixed geometry (bounded plane extents, cylinder radius and side,
   * mesh faces and node count, prescribed_motion) and, for pressure-controlled planes, the
   * servo's pressure, mass, damping and area (PlaneServo). Positions, velocities, wall poses,
   * prescribed wall velocities and gravity are dynamic state (stored, not fingerprinted), so a
   * driver may change them during a run; a servo plane's state (origin, velocity = v n, the
   * particles' load F) is among them, so its motion restarts bitwise.
   */
  std::uint64_t scene_fingerprint(const System &system);

  /// FNV-1a-64 of `size` bytes, continuing from `hash` (start with fnv1a_offset).
  std::uint64_t fnv1a_64(const void *data, const std::size_t size, std::uint64_t hash);
  /// The FNV-1a-64 offset basis.
  inline constexpr std::uint64_t fnv1a_offset = 14695981039346656037ull;

  /// What a checkpoint header and its first fields say (read_checkpoint_info()).
  struct CheckpointInfo
  {
    std::uint32_t format_version = 0;
    std::uint64_t scene_fingerprint = 0;
    std::uint64_t payload_size = 0; ///< [bytes]
    double time = 0.0;              ///< simulated time of the state [s]
    std::uint64_t n_particles = 0;
    std::string user_data; ///< what write_checkpoint() was given
  };

  /**
   * Writes a checkpoint of `system` advanced by `stepper` to `path`, atomically (see the file
   * comment). `user_data` is stored as it is (any bytes; e.g. the driver's output counters) and
   * returned by read_checkpoint(). Throws CheckpointError(io_error) naming the file if it cannot
   * be written.
   */
  void write_checkpoint(const std::string &path, const System &system, const Stepper &stepper,
                        const std::string &user_data = {});

  /**
   * Restores `system` and `stepper` from the checkpoint at `path`. `system` must be the scene the
   * checkpoint was written for, built afresh (same particles, materials, contact model, walls),
   * and `stepper` a stepper made for it by make_stepper() with the same law, Δt and skin (any
   * thread count); it may or may not have stepped already. Returns the user data.
   * Throws CheckpointError naming the file and the reason (see the file comment).
   */
  std::string read_checkpoint(const std::string &path, System &system, Stepper &stepper);

  /// Reads and verifies (magic, version, size, checksum) the checkpoint at `path` without
  /// restoring it, and returns its header, time, particle count and user data. Throws
  /// CheckpointError like read_checkpoint() (no fingerprint or stepper checks: it has no scene).
  CheckpointInfo read_checkpoint_info(const std::string &path);

  /// Binary serialisation used by checkpoints and by Stepper::write_state(): fixed-width
  /// little-endian values and length-prefixed arrays of trivially copyable elements.
  namespace checkpoint_io
  {
    static_assert(std::endian::native == std::endian::little,
                  "checkpoints are written in the host byte order, which must be little-endian");

    /// Writes one trivially copyable value.
    template <class T>
    void write(std::ostream &out, const T &value)
    {
      static_assert(std::is_trivially_copyable_v<T>);
      out.write(reinterpret_cast<const char *>(&value), sizeof(T));
    }

    /// Writes a uint64 element count, then the elements (Vec3 as three doubles).
    template <class T>
    void write_array(std::ostream &out, const std::vector<T> &values)
    {
      write<std::uint64_t>(out, values.size());
      if constexpr (std::is_same_v<T, Vec3>)
        for (const Vec3 &v : values)
          out.write(reinterpret_cast<const char *>(v.data()), 3 * sizeof(double));
      else
        {
          static_assert(std::is_trivially_copyable_v<T>);
          out.write(reinterpret_cast<const char *>(values.data()),
                    static_cast<std::streamsize>(values.size() * sizeof(T)));
        }
    }

    inline void write_vec3(std::ostream &out, const Vec3 &v)
    {
      out.write(reinterpret_cast<const char *>(v.data()), 3 * sizeof(double));
    }

    inline void write_string(std::ostream &out, const std::string &s)
    {
      write<std::uint64_t>(out, s.size());
      out.write(s.data(), static_cast<std::streamsize>(s.size()));
    }

    /// Thrown by the readers when the stream ends early or a stored size is implausible; the
    /// checkpoint reader turns it into CheckpointError with the file name.
    struct FormatError : std::runtime_error
    {
      using std::runtime_error::runtime_error;
    };

    /// Thrown when stored state belongs to another stepper configuration (law, Δt, skin, sizes);
    /// becomes CheckpointError(stepper_mismatch).
    struct MismatchError : FormatError
    {
      using FormatError::FormatError;
    };

    /// Reads exactly `size` bytes or throws FormatError naming `what`.
    inline void read_bytes(std::istream &in, void *data, const std::size_t size, const char *what)
    {
      in.read(static_cast<char *>(data), static_cast<std::streamsize>(size));
      if (static_cast<std::size_t>(in.gcount()) != size)
        throw FormatError(std::string("the data ends inside ") + what);
    }

    template <class T>
    T read(std::istream &in, const char *what)
    {
      static_assert(std::is_trivially_copyable_v<T>);
      T value;
      read_bytes(in, &value, sizeof(T), what);
      return value;
    }

    inline Vec3 read_vec3(std::istream &in, const char *what)
    {
      Vec3 v;
      read_bytes(in, v.data(), 3 * sizeof(double), what);
      return v;
    }

    /// Reads an array written by write_array(). With `expected_size` ≥ 0 the stored count must
    /// equal it (FormatError otherwise); a count beyond 2^40 elements is refused as corrupt.
    template <class T>
    void read_array(std::istream &in, std::vector<T> &values, const char *what,
                    const std::int64_t expected_size = -1)
    {
      const auto n = read<std::uint64_t>(in, what);
      if (expected_size >= 0 && n != static_cast<std::uint64_t>(expected_size))
        throw FormatError(std::string(what) + " holds " + std::to_string(n) +
                          " entries where this scene has " + std::to_string(expected_size));
      if (n > (std::uint64_t(1) << 40))
        throw FormatError(std::string(what) + " states an implausible size " + std::to_string(n));
      values.resize(n);
      if constexpr (std::is_same_v<T, Vec3>)
        for (Vec3 &v : values)
          read_bytes(in, v.data(), 3 * sizeof(double), what);
      else
        read_bytes(in, values.data(), n * sizeof(T), what);
    }

    inline std::string read_string(std::istream &in, const char *what)
    {
      const auto n = read<std::uint64_t>(in, what);
      if (n > (std::uint64_t(1) << 40))
        throw FormatError(std::string(what) + " states an implausible size " + std::to_string(n));
      std::string s(n, '\0');
      read_bytes(in, s.data(), n, what);
      return s;
    }

    /// Throws MismatchError "<what>: the checkpoint has <stored>, this one has <actual>" unless
    /// the two are equal.
    template <class T>
    void expect_equal(const T &stored, const T &actual, const char *what)
    {
      if (!(stored == actual))
        {
          std::ostringstream s;
          s.precision(17);
          s << what << ": the checkpoint has " << stored << ", this one has " << actual;
          throw MismatchError(s.str());
        }
    }
  } // namespace checkpoint_io
} // namespace dem
