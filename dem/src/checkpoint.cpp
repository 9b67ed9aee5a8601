#include <dem/system/checkpoint.h>
#include <dem/system/stepper.h>
#include <dem/system/system.h>

#include <array>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string_view>

#include <unistd.h> // fsync

namespace dem
{
  namespace
  {
    using namespace checkpoint_io;

    constexpr std::array<char, 8> magic = {'D', 'E', 'M', 'F', 'E', 'M', 'C', 'P'};
    constexpr std::size_t header_size = 40;
    constexpr std::size_t checksummed_header = 32; ///< the checksum covers these header bytes

    /// Feeds values into an FNV-1a-64 hash.
    struct Hasher
    {
      std::uint64_t h = fnv1a_offset;
      template <class T>
      void add(const T &v)
      {
        static_assert(std::is_trivially_copyable_v<T>);
        h = fnv1a_64(&v, sizeof(T), h);
      }
      void add(const Vec3 &v) { h = fnv1a_64(v.data(), 3 * sizeof(double), h); }
      void add(const std::string &s)
      {
        add<std::uint64_t>(s.size());
        h = fnv1a_64(s.data(), s.size(), h);
      }
      void add(const InteractionParameters &p)
      {
        for (const double x : {p.ndamp, p.tdamp, p.fric, p.fricr, p.normk, p.sheark, p.restitution})
          add(x);
      }
    };

    /// splitmix64's finaliser: spreads a per-particle hash before the order-independent sum.
    std::uint64_t mix(std::uint64_t x)
    {
      x ^= x >> 30;
      x *= 0xbf58476d1ce4e5b9ull;
      x ^= x >> 27;
      x *= 0x94d049bb133111ebull;
      return x ^ (x >> 31);
    }

    void hash_common(Hasher &h, const WallCommon &w)
    {
      h.add(w.name);
      h.add(w.coupling);
      h.add(w.material);
    }

    // --- the System's dynamic state ---

    /// What the payload says first: enough to name the scene it was written for.
    struct SceneSummary
    {
      std::uint64_t n_particles = 0, n_materials = 0, n_planes = 0, n_cylinders = 0, n_meshes = 0;
      double time = 0.0;
    };

    SceneSummary summary_of(const System &s)
    {
      return {s.particles.n_particles(), s.materials.size(), s.walls.planes.size(),
              s.walls.cylinders.size(), s.walls.meshes.size(), s.time};
    }

    std::string describe(const SceneSummary &s)
    {
      return std::to_string(s.n_particles) + " particles, " + std::to_string(s.n_materials) +
             " materials, " + std::to_string(s.n_planes) + " planes, " +
             std::to_string(s.n_cylinders) + " cylinders, " + std::to_string(s.n_meshes) +
             " mesh walls";
    }

    void write_common(std::ostream &out, const WallCommon &w)
    {
      for (const Vec3 *v : {&w.velocity, &w.angular_velocity, &w.pivot, &w.surface_velocity,
                            &w.force, &w.torque})
        write_vec3(out, *v);
    }

    void read_common(std::istream &in, WallCommon &w)
    {
      for (Vec3 *v : {&w.velocity, &w.angular_velocity, &w.pivot, &w.surface_velocity, &w.force,
                      &w.torque})
        *v = read_vec3(in, "the state of a wall");
    }

    void write_system_state(std::ostream &out, const System &s)
    {
      write<SceneSummary>(out, summary_of(s));
      write_vec3(out, s.gravity);
      const ParticleStore &p = s.particles;
      write_array(out, p.position);
      write_array(out, p.velocity);
      write_array(out, p.angular_velocity);
      write_array(out, p.force);
      write_array(out, p.torque);
      write_array(out, p.radius);
      write_array(out, p.mass);
      write_array(out, p.inverse_mass);
      write_array(out, p.inverse_inertia);
      write_array(out, p.material);
      write_array(out, p.id);
      for (const PlaneWall &w : s.walls.planes)
        {
          write_common(out, w);
          for (const Vec3 *v : {&w.origin, &w.normal, &w.u, &w.v})
            write_vec3(out, *v);
        }
      for (const CylinderWall &w : s.walls.cylinders)
        {
          write_common(out, w);
          write_vec3(out, w.axis_point);
          write_vec3(out, w.axis);
        }
      for (const MeshWall &w : s.walls.meshes)
        {
          write_common(out, w);
          write_array(out, w.node_position);
          write_array(out, w.node_velocity);
          write_array(out, w.node_load);
        }
    }

    /// Reads into `s`, whose static data the fingerprint has matched.
    void read_system_state(std::istream &in, System &s)
    {
      const auto summary = read<SceneSummary>(in, "the scene summary");
      s.time = summary.time;
      s.gravity = read_vec3(in, "gravity");
      ParticleStore &p = s.particles;
      const std::int64_t n = p.n_particles();
      read_array(in, p.position, "particle positions", n);
      read_array(in, p.velocity, "particle velocities", n);
      read_array(in, p.angular_velocity, "particle angular velocities", n);
      read_array(in, p.force, "particle forces", n);
      read_array(in, p.torque, "particle torques", n);
      read_array(in, p.radius, "particle radii", n);
      read_array(in, p.mass, "particle masses", n);
      read_array(in, p.inverse_mass, "particle inverse masses", n);
      read_array(in, p.inverse_inertia, "particle inverse inertias", n);
      read_array(in, p.material, "particle materials", n);
      read_array(in, p.id, "particle ids", n);
      for (PlaneWall &w : s.walls.planes)
        {
          read_common(in, w);
          for (Vec3 *v : {&w.origin, &w.normal, &w.u, &w.v})
            *v = read_vec3(in, "the pose of a plane");
        }
      for (CylinderWall &w : s.walls.cylinders)
        {
          read_common(in, w);
          w.axis_point = read_vec3(in, "the pose of a cylinder");
          w.axis = read_vec3(in, "the pose of a cylinder");
        }
      for (MeshWall &w : s.walls.meshes)
        {
          read_common(in, w);
          const std::int64_t n_nodes = static_cast<std::int64_t>(w.node_position.size());
          read_array(in, w.node_position, "mesh node positions", n_nodes);
          read_array(in, w.node_velocity, "mesh node velocities");
          read_array(in, w.node_load, "mesh node loads");
          if (!w.node_velocity.empty() && w.node_velocity.size() != w.node_position.size())
            throw FormatError("mesh node velocities do not match the node count");
        }
    }

    /// The header as it is laid out in the file (see checkpoint.h).
    struct Header
    {
      std::uint32_t version = 0;
      std::uint64_t fingerprint = 0, payload_size = 0, checksum = 0;
    };

    std::string encode_header(const Header &h)
    {
      std::string b(header_size, '\0');
      std::memcpy(b.data(), magic.data(), magic.size());
      std::memcpy(b.data() + 8, &h.version, 4);
      std::memcpy(b.data() + 16, &h.fingerprint, 8);
      std::memcpy(b.data() + 24, &h.payload_size, 8);
      std::memcpy(b.data() + 32, &h.checksum, 8);
      return b;
    }

    std::uint64_t checksum_of(const std::string &header, const std::string_view payload)
    {
      return fnv1a_64(payload.data(), payload.size(),
                      fnv1a_64(header.data(), checksummed_header, fnv1a_offset));
    }

    /// Reads the whole file and checks magic, version, size and checksum; returns the header and
    /// leaves the payload in `payload`.
    Header read_verified(const std::string &path, std::string &payload)
    {
      using Reason = CheckpointError::Reason;
      std::ifstream file(path, std::ios::binary);
      if (!file)
        throw CheckpointError(Reason::io_error, path,
                              std::string("cannot open it for reading: ") + std::strerror(errno));
      std::string bytes((std::istreambuf_iterator<char>(file)), std::istreambuf_iterator<char>());
      if (file.bad())
        throw CheckpointError(Reason::io_error, path, "reading it failed");
      const std::size_t n_magic = std::min(bytes.size(), magic.size());
      if (std::memcmp(bytes.data(), magic.data(), n_magic) != 0)
        throw CheckpointError(Reason::not_a_checkpoint, path,
                              "it does not begin with the checkpoint magic \"DEMFEMCP\"");
      if (bytes.size() < header_size)
        throw CheckpointError(Reason::truncated, path,
                              "the file has " + std::to_string(bytes.size()) +
                                " bytes, fewer than the " + std::to_string(header_size) +
                                "-byte header");
      Header h;
      std::memcpy(&h.version, bytes.data() + 8, 4);
      std::memcpy(&h.fingerprint, bytes.data() + 16, 8);
      std::memcpy(&h.payload_size, bytes.data() + 24, 8);
      std::memcpy(&h.checksum, bytes.data() + 32, 8);
      if (h.version != checkpoint_format_version)
        throw CheckpointError(Reason::unsupported_version, path,
                              "format version " + std::to_string(h.version) +
                                "; this build reads version " +
                                std::to_string(checkpoint_format_version));
      const std::uint64_t available = bytes.size() - header_size;
      if (available < h.payload_size)
        throw CheckpointError(Reason::truncated, path,
                              "the header states a payload of " +
                                std::to_string(h.payload_size) + " bytes, the file holds " +
                                std::to_string(available));
      if (available > h.payload_size)
        throw CheckpointError(Reason::corrupt, path,
                              std::to_string(available - h.payload_size) +
                                " bytes follow the payload the header states");
      const std::string_view body(bytes.data() + header_size, h.payload_size);
      const std::uint64_t actual = checksum_of(bytes, body);
      if (actual != h.checksum)
        {
          std::ostringstream s;
          s << std::hex << "checksum mismatch (stored 0x" << h.checksum << ", computed 0x"
            << actual << "): the file was altered or damaged";
          throw CheckpointError(Reason::corrupt, path, s.str());
        }
      payload.assign(body);
      return h;
    }
  } // namespace

  std::uint64_t fnv1a_64(const void *data, const std::size_t size, std::uint64_t hash)
  {
    const auto *b = static_cast<const unsigned char *>(data);
    for (std::size_t k = 0; k < size; ++k)
      {
        hash ^= b[k];
        hash *= 1099511628211ull; // the 64-bit FNV prime
      }
    return hash;
  }

  std::uint64_t scene_fingerprint(const System &s)
  {
    Hasher h;
    const ParticleStore &p = s.particles;
    h.add<std::uint64_t>(p.n_particles());
    // particles in any slot order: a sum of mixed per-particle hashes
    std::uint64_t particles = 0;
    for (Index i = 0; i < p.n_particles(); ++i)
      {
        Hasher one;
        one.add(p.id[i]);
        one.add(p.radius[i]);
        one.add(p.mass[i]);
        one.add(p.inverse_mass[i]);
        one.add(p.inverse_inertia[i]);
        one.add(p.material[i]);
        particles += mix(one.h);
      }
    h.add(particles);
    h.add<std::uint64_t>(s.materials.size());
    for (const Material &m : s.materials)
      {
        h.add(m.name);
        h.add(m.young_modulus);
        h.add(m.poisson_ratio);
        h.add(m.density);
      }
    h.add(static_cast<int>(s.contact.normal));
    h.add(static_cast<int>(s.contact.sign));
    h.add(static_cast<int>(s.contact.lever_arm));      // (from version 4 on)
    h.add(static_cast<int>(s.contact.rolling_radius)); // (from version 4 on)
    h.add(static_cast<int>(s.contact.rolling_model));  // (from version 4 on)
    h.add(s.contact.rolling_damping);
    h.add(s.contact.particle);
    h.add<std::uint64_t>(s.walls.planes.size());
    for (const PlaneWall &w : s.walls.planes)
      {
        hash_common(h, w);
        h.add(w.bounded);
        h.add(w.half_extent[0]);
        h.add(w.half_extent[1]);
      }
    h.add<std::uint64_t>(s.walls.cylinders.size());
    for (const CylinderWall &w : s.walls.cylinders)
      {
        hash_common(h, w);
        h.add(w.radius);
        h.add(static_cast<int>(w.side));
      }
    h.add<std::uint64_t>(s.walls.meshes.size());
    for (const MeshWall &w : s.walls.meshes)
      {
        hash_common(h, w);
        h.add(w.prescribed_motion);
        h.add<std::uint64_t>(w.node_position.size());
        h.add<std::uint64_t>(w.faces.size());
        for (const MeshFace &f : w.faces)
          {
            h.add(f.nodes);
            h.add(f.n_nodes);
            h.add(f.id);
          }
      }
    return h.h;
  }

  namespace
  {
    /// Counts what is written to it and keeps nothing: the sizes of the sections, before they are
    /// written for real.
    class CountingBuffer : public std::streambuf
    {
    public:
      std::uint64_t count = 0;

    protected:
      int_type overflow(const int_type c) override
      {
        if (!traits_type::eq_int_type(c, traits_type::eof()))
          ++count;
        return traits_type::not_eof(c);
      }
      std::streamsize xsputn(const char *, const std::streamsize n) override
      {
        count += static_cast<std::uint64_t>(n);
        return n;
      }
    };

    /// Writes through to a FILE in 1 MiB blocks and keeps the running FNV-1a hash of every byte.
    class HashingFileBuffer : public std::streambuf
    {
    public:
      HashingFileBuffer(std::FILE *file, const std::uint64_t hash) : file_(file), hash(hash)
      {
        setp(block_.data(), block_.data() + block_.size());
      }
      std::uint64_t hash;
      bool failed = false;

    protected:
      int_type overflow(const int_type c) override
      {
        if (!drain())
          return traits_type::eof();
        if (!traits_type::eq_int_type(c, traits_type::eof()))
          {
            *pptr() = traits_type::to_char_type(c);
            pbump(1);
          }
        return traits_type::not_eof(c);
      }
      int sync() override { return drain() ? 0 : -1; }

    private:
      bool drain()
      {
        const std::size_t n = static_cast<std::size_t>(pptr() - pbase());
        hash = fnv1a_64(pbase(), n, hash);
        if (n > 0 && std::fwrite(pbase(), 1, n, file_) != n)
          failed = true;
        setp(block_.data(), block_.data() + block_.size());
        return !failed;
      }
      std::FILE *file_;
      std::array<char, 1 << 20> block_{};
    };
  } // namespace

  void write_checkpoint(const std::string &path, const System &system, const Stepper &stepper,
                        const std::string &user_data)
  {
    using Reason = CheckpointError::Reason;
    // Streamed, never held whole in memory (a 1e6-particle checkpoint is ≈ 270 MB): a first pass
    // counts each section (the layout puts its length before it, and the header the payload's),
    // the second writes them through a buffer that hashes as it goes, and the checksum is put
    // into the header last. Serialisation is deterministic, so both passes give the same bytes.
    std::uint64_t system_size = 0, stepper_size = 0;
    {
      CountingBuffer counter;
      std::ostream counted(&counter);
      write_system_state(counted, system);
      system_size = counter.count;
      counter.count = 0;
      stepper.write_state(counted);
      stepper_size = counter.count;
    }
    Header h;
    h.version = checkpoint_format_version;
    h.fingerprint = scene_fingerprint(system);
    h.payload_size = 3 * sizeof(std::uint64_t) + system_size + stepper_size + user_data.size();
    const std::string header = encode_header(h); // checksum 0 until the end

    // write beside the target and rename over it: a reader sees the old file or the new one
    const std::string tmp = path + ".tmp";
    std::FILE *f = std::fopen(tmp.c_str(), "wb");
    if (!f)
      throw CheckpointError(Reason::io_error, path,
                            "cannot create '" + tmp + "': " + std::strerror(errno));
    bool written = std::fwrite(header.data(), 1, header.size(), f) == header.size();
    int write_errno = errno;
    if (written)
      {
        HashingFileBuffer buffer(f, fnv1a_64(header.data(), checksummed_header, fnv1a_offset));
        std::ostream out(&buffer);
        write<std::uint64_t>(out, system_size);
        write_system_state(out, system);
        write<std::uint64_t>(out, stepper_size);
        stepper.write_state(out);
        write_string(out, user_data);
        out.flush();
        written = out.good() && !buffer.failed;
        write_errno = errno;
        h.checksum = buffer.hash;
        const std::string final_header = encode_header(h);
        written = written && std::fseek(f, 0, SEEK_SET) == 0 &&
                  std::fwrite(final_header.data(), 1, final_header.size(), f) ==
                    final_header.size() &&
                  std::fflush(f) == 0 && ::fsync(fileno(f)) == 0;
        if (!written && write_errno == 0)
          write_errno = errno;
      }
    if (std::fclose(f) != 0 || !written)
      {
        std::remove(tmp.c_str());
        throw CheckpointError(Reason::io_error, path,
                              "writing '" + tmp + "' failed: " + std::strerror(write_errno));
      }
    std::error_code ec;
    std::filesystem::rename(tmp, path, ec);
    if (ec)
      {
        std::remove(tmp.c_str());
        throw CheckpointError(Reason::io_error, path,
                              "cannot rename '" + tmp + "' to it: " + ec.message());
      }
  }

  CheckpointInfo read_checkpoint_info(const std::string &path)
  {
    std::string payload;
    const Header h = read_verified(path, payload);
    std::istringstream in(payload, std::ios::binary);
    CheckpointInfo info;
    info.format_version = h.version;
    info.scene_fingerprint = h.fingerprint;
    info.payload_size = h.payload_size;
    try
      {
        std::istringstream system_section(read_string(in, "the system state"));
        const auto summary = read<SceneSummary>(system_section, "the scene summary");
        info.time = summary.time;
        info.n_particles = summary.n_particles;
        read_string(in, "the stepper state");
        info.user_data = read_string(in, "the user data");
      }
    catch (const FormatError &e)
      {
        throw CheckpointError(CheckpointError::Reason::corrupt, path, e.what());
      }
    return info;
  }

  std::string read_checkpoint(const std::string &path, System &system, Stepper &stepper)
  {
    using Reason = CheckpointError::Reason;
    std::string payload;
    const Header h = read_verified(path, payload);
    std::istringstream in(payload, std::ios::binary);
    if (h.fingerprint != scene_fingerprint(system))
      {
        std::string detail = "its scene fingerprint differs from this scene's (particles, "
                             "materials, contact parameters or walls differ)";
        try
          {
            std::istringstream system_section(read_string(in, "the system state"));
            const auto stored = read<SceneSummary>(system_section, "the scene summary");
            detail += "; it was written for " + describe(stored) + ", this scene has " +
                      describe(summary_of(system));
          }
        catch (const FormatError &)
          {}
        throw CheckpointError(Reason::scene_mismatch, path, detail);
      }
    // On a refusal past this point the System is put back as it was.
    System backup = system;
    try
      {
        std::istringstream system_section(read_string(in, "the system state"));
        read_system_state(system_section, system);
        if (system_section.peek() != std::char_traits<char>::eof())
          throw FormatError("bytes follow the system state");
        std::istringstream stepper_section(read_string(in, "the stepper state"));
        stepper.read_state(stepper_section);
        if (stepper_section.peek() != std::char_traits<char>::eof())
          throw FormatError("bytes follow the stepper state");
        std::string user_data = read_string(in, "the user data");
        if (in.peek() != std::char_traits<char>::eof())
          throw FormatError("bytes follow the user data");
        return user_data;
      }
    catch (const MismatchError &e)
      {
        system = std::move(backup);
        throw CheckpointError(Reason::stepper_mismatch, path, e.what());
      }
    catch (const FormatError &e)
      {
        system = std::move(backup);
        throw CheckpointError(Reason::corrupt, path, e.what());
      }
  }
} // namespace dem
