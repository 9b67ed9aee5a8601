#include <dem/system/checkpoint.h>
#include <dem/system/stepper.h>
#include <dem/system/system.h>

#include <array>
#include <cerrno>
#include <charconv>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string_view>
#include <unordered_map>

#include <unistd.h> // fsync

namespace dem
{
  namespace
  {
    /// An input stream over bytes held elsewhere: the checkpoint's sections are read in place,
    /// never copied (a restart holds the file once, not once per section).
    class MemoryStream : private std::streambuf, public std::istream
    {
    public:
      explicit MemoryStream(const std::string_view bytes) : std::istream(this)
      {
        char *b = const_cast<char *>(bytes.data()); // read only: the get area is never written
        setg(b, b, b + bytes.size());
      }

      /// The next section written by write_string(): its bytes in place, skipped here.
      std::string_view section(const char *what)
      {
        const auto n = checkpoint_io::read<std::uint64_t>(*this, what);
        if (n > std::uint64_t(egptr() - gptr()))
          throw checkpoint_io::FormatError(std::string("the data ends inside ") + what);
        const std::string_view view(gptr(), n);
        setg(eback(), gptr() + n, egptr());
        return view;
      }
    };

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

    // --- the scene's static data, entry by entry ---

    /// One fingerprinted item of the scene, named as the scene language names it where it can:
    /// `key` identifies it across scenes (section by index), `label` is what a refusal prints.
    struct SceneEntry
    {
      std::string key, label, value;
    };
    using SceneEntries = std::vector<SceneEntry>;

    /// Shortest text that reads back as the same double: any difference of bits shows.
    std::string exact(const double v)
    {
      char b[32];
      const auto r = std::to_chars(b, b + sizeof b, v);
      return std::string(b, r.ptr);
    }

    std::string hex(const std::uint64_t v)
    {
      std::ostringstream s;
      s << "0x" << std::hex << v;
      return s.str();
    }

    /// Every static item of the scene the fingerprint covers but the particles (whose radii,
    /// masses, inertias and materials the system state stores by slot and id).
    SceneEntries scene_entries(const System &s)
    {
      SceneEntries e;
      auto add = [&e](const std::string &key, const std::string &label, std::string value) {
        e.push_back({key, label, std::move(value)});
      };
      auto add_interaction = [&add](const std::string &key, const std::string &label,
                                    const InteractionParameters &p) {
        const std::pair<const char *, double> items[] = {
          {"NDAMP", p.ndamp},   {"TDAMP", p.tdamp},   {"FRIC", p.fric},
          {"FRICR", p.fricr},   {"NORMK", p.normk},   {"SHEARK", p.sheark},
          {"Restitution", p.restitution}};
        for (const auto &[name, value] : items)
          add(key + name, label + name, exact(value));
      };
      add("particles", "number of particles", std::to_string(s.particles.n_particles()));
      add("materials", "number of materials", std::to_string(s.materials.size()));
      for (std::size_t m = 0; m < s.materials.size(); ++m)
        {
          const Material &mat = s.materials[m];
          const std::string key = "Material " + std::to_string(m + 1) + "/";
          const std::string label = "Material " + std::to_string(m + 1) + " ('" + mat.name + "')/";
          add(key + "Name", label + "Name", mat.name);
          add(key + "Young modulus", label + "Young modulus", exact(mat.young_modulus));
          add(key + "Poisson ratio", label + "Poisson ratio", exact(mat.poisson_ratio));
          add(key + "Density", label + "Density", exact(mat.density));
        }
      const ContactModel &c = s.contact;
      add("Contact/Normal law", "Contact/Normal law",
          c.normal == NormalModel::linear_lsdyna ? "linear_lsdyna" : "hertz");
      add("Contact/Force sign", "Contact/Force sign",
          c.sign == NormalForceSign::repulsive_only ? "repulsive_only" : "tensile_allowed");
      add("Contact/Lever arm", "Contact/Lever arm",
          c.lever_arm == LeverArm::radius ? "radius" : "contact_point");
      add("Contact/Rolling radius", "Contact/Rolling radius",
          c.rolling_radius == RollingRadius::particle ? "particle" : "effective");
      add("Contact/Rolling model", "Contact/Rolling model",
          c.rolling_model == RollingModel::constant_torque ? "constant_torque" : "epsd");
      add("Contact/Rolling damping ratio", "Contact/Rolling damping ratio",
          exact(c.rolling_damping));
      add_interaction("Contact/", "Contact/", c.particle);

      auto add_wall = [&](const std::string &kind, const std::size_t index, const WallCommon &w) {
        const std::string key = kind + " " + std::to_string(index + 1) + "/";
        const std::string label = kind + " " + std::to_string(index + 1) + " ('" + w.name + "')/";
        add(key + "Name", label + "Name", w.name);
        add(key + "Material", label + "Material",
            w.material < 0 ? std::string("rigid")
            : static_cast<std::size_t>(w.material) < s.materials.size()
              ? s.materials[static_cast<std::size_t>(w.material)].name
              : "index " + std::to_string(w.material));
        add_interaction(key + "Coupling/", label + "Coupling/", w.coupling);
        return std::make_pair(key, label);
      };
      add("plane walls", "number of plane walls", std::to_string(s.walls.planes.size()));
      for (std::size_t k = 0; k < s.walls.planes.size(); ++k)
        {
          const PlaneWall &w = s.walls.planes[k];
          const auto [key, label] = add_wall("Plane wall", k, w);
          add(key + "Bounded", label + "Bounded", w.bounded ? "true" : "false");
          add(key + "Half extents", label + "Half extents",
              exact(w.half_extent[0]) + ", " + exact(w.half_extent[1]));
          if (w.servo.scheduled()) // only then: the fingerprints of other scenes stay as they were
            {
              const PlaneServo &sv = w.servo;
              add(key + "Servo/Pressure", label + "Servo/Pressure", exact(sv.pressure));
              add(key + "Servo/Mass", label + "Servo/Mass", exact(sv.mass));
              add(key + "Servo/Damping", label + "Servo/Damping", exact(sv.damping));
              add(key + "Servo/Area", label + "Servo/Area", exact(sv.area));
              std::string planes;
              for (const int a : sv.area_planes)
                planes += (planes.empty() ? "" : ", ") + std::to_string(a);
              add(key + "Servo/Area planes", label + "Servo/Area planes", planes);
              add(key + "Servo/Release time", label + "Servo/Release time",
                  exact(sv.release_time));
              add(key + "Servo/Release velocity", label + "Servo/Release velocity",
                  exact(sv.release_velocity.x()) + ", " + exact(sv.release_velocity.y()) + ", " +
                    exact(sv.release_velocity.z()));
              add(key + "Servo/Release ramp", label + "Servo/Release ramp",
                  exact(sv.release_ramp));
            }
        }
      add("cylinder walls", "number of cylinder walls", std::to_string(s.walls.cylinders.size()));
      for (std::size_t k = 0; k < s.walls.cylinders.size(); ++k)
        {
          const CylinderWall &w = s.walls.cylinders[k];
          const auto [key, label] = add_wall("Cylinder wall", k, w);
          add(key + "Radius", label + "Radius", exact(w.radius));
          add(key + "Side", label + "Side",
              w.side == CylinderWall::Side::inside ? "inside" : "outside");
        }
      add("mesh walls", "number of mesh walls", std::to_string(s.walls.meshes.size()));
      for (std::size_t k = 0; k < s.walls.meshes.size(); ++k)
        {
          const MeshWall &w = s.walls.meshes[k];
          const auto [key, label] = add_wall("Mesh wall", k, w);
          add(key + "Prescribed motion", label + "Prescribed motion",
              w.prescribed_motion ? "true" : "false");
          add(key + "Nodes", label + "Nodes", std::to_string(w.node_position.size()));
          add(key + "Faces", label + "Faces", std::to_string(w.faces.size()));
          Hasher faces;
          for (const MeshFace &f : w.faces)
            {
              faces.add(f.nodes);
              faces.add(f.n_nodes);
              faces.add(f.id);
            }
          add(key + "Face connectivity", label + "Face connectivity (hash)", hex(faces.h));
        }
      return e;
    }

    void write_entries(std::ostream &out, const SceneEntries &entries)
    {
      write<std::uint64_t>(out, entries.size());
      for (const SceneEntry &e : entries)
        {
          write_string(out, e.key);
          write_string(out, e.label);
          write_string(out, e.value);
        }
    }

    SceneEntries read_entries(std::istream &in)
    {
      const auto n = read<std::uint64_t>(in, "the scene entries");
      if (n > (std::uint64_t(1) << 32))
        throw FormatError("the scene entries state an implausible count " + std::to_string(n));
      SceneEntries entries(n);
      for (SceneEntry &e : entries)
        {
          e.key = read_string(in, "the scene entries");
          e.label = read_string(in, "the scene entries");
          e.value = read_string(in, "the scene entries");
        }
      return entries;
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

    /// What differs between a checkpoint's scene and `s`: its entries (scene_entries()), then,
    /// with the same particle count, the static data of each particle by stable id, as
    /// "<entry>: checkpoint <value>, scene <value>", at most four, and how many more.
    std::string scene_differences(const SceneEntries &stored, const std::string_view system_section,
                                  const System &s)
    {
      std::vector<std::string> found;
      const SceneEntries current = scene_entries(s);
      std::map<std::string, const SceneEntry *> now;
      for (const SceneEntry &e : current)
        now[e.key] = &e;
      std::map<std::string, bool> seen;
      for (const SceneEntry &e : stored)
        {
          seen[e.key] = true;
          const auto it = now.find(e.key);
          if (it == now.end())
            found.push_back(e.label + ": checkpoint " + e.value + ", not in this scene");
          else if (it->second->value != e.value)
            found.push_back(it->second->label + ": checkpoint " + e.value + ", scene " +
                            it->second->value);
        }
      for (const SceneEntry &e : current)
        if (!seen.count(e.key))
          found.push_back(e.label + ": not in the checkpoint, scene " + e.value);

      const ParticleStore &p = s.particles;
      MemoryStream in(system_section);
      const auto summary = read<SceneSummary>(in, "the scene summary");
      if (found.empty() && summary.n_particles == p.n_particles())
        {
          read_vec3(in, "gravity");
          std::vector<Vec3> skip;
          for (const char *what : {"particle positions", "particle velocities",
                                   "particle angular velocities", "particle forces",
                                   "particle torques"})
            read_array(in, skip, what);
          const std::int64_t n = p.n_particles();
          std::vector<double> radius, mass, inverse_mass, inverse_inertia;
          std::vector<unsigned int> material;
          std::vector<ParticleId> id;
          read_array(in, radius, "particle radii", n);
          read_array(in, mass, "particle masses", n);
          read_array(in, inverse_mass, "particle inverse masses", n);
          read_array(in, inverse_inertia, "particle inverse inertias", n);
          read_array(in, material, "particle materials", n);
          read_array(in, id, "particle ids", n);
          std::unordered_map<ParticleId, Index> slot;
          for (Index i = 0; i < p.n_particles(); ++i)
            slot[p.id[i]] = i;
          for (std::size_t k = 0; k < id.size(); ++k)
            {
              const std::string who = "particle id " + std::to_string(id[k]);
              const auto it = slot.find(id[k]);
              if (it == slot.end())
                {
                  found.push_back(who + ": in the checkpoint, not in this scene");
                  continue;
                }
              const Index i = it->second;
              auto compare = [&](const char *what, const double stored_value,
                                 const double scene_value) {
                if (!(stored_value == scene_value))
                  found.push_back(who + "/" + what + ": checkpoint " + exact(stored_value) +
                                  ", scene " + exact(scene_value));
              };
              compare("radius", radius[k], p.radius[i]);
              compare("mass", mass[k], p.mass[i]);
              if ((inverse_mass[k] == 0.0) != (p.inverse_mass[i] == 0.0))
                found.push_back(who + "/fixed: checkpoint " +
                                (inverse_mass[k] == 0.0 ? "true" : "false") + ", scene " +
                                (p.inverse_mass[i] == 0.0 ? "true" : "false"));
              else
                compare("inverse mass", inverse_mass[k], p.inverse_mass[i]);
              compare("inverse inertia", inverse_inertia[k], p.inverse_inertia[i]);
              if (material[k] != p.material[i])
                found.push_back(who + "/material: checkpoint " + std::to_string(material[k] + 1) +
                                ", scene " + std::to_string(p.material[i] + 1));
            }
        }
      if (found.empty()) // only a hash collision of the fingerprint's inputs could come here
        return "its scene fingerprint differs from this scene's, but no entry and no particle "
               "does";
      constexpr std::size_t shown = 4;
      std::string d = found[0];
      for (std::size_t k = 1; k < std::min(shown, found.size()); ++k)
        d += "; " + found[k];
      if (found.size() > shown)
        d += "; and " + std::to_string(found.size() - shown) + " more";
      return d;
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

    /// Reads the whole file into `bytes` and checks magic, version, size and checksum; returns
    /// the header and the payload as a view into `bytes`.
    Header read_verified(const std::string &path, std::string &bytes, std::string_view &payload)
    {
      using Reason = CheckpointError::Reason;
      std::ifstream file(path, std::ios::binary);
      if (!file)
        throw CheckpointError(Reason::io_error, path,
                              std::string("cannot open it for reading: ") + std::strerror(errno));
      {
        std::error_code ec;
        const auto size = std::filesystem::file_size(path, ec);
        if (!ec)
          bytes.reserve(size);
      }
      bytes.assign(std::istreambuf_iterator<char>(file), std::istreambuf_iterator<char>());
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
      payload = body;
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
    // the rest from the entries a refusal names, so that a differing fingerprint has an entry
    // (or a particle) to name (from format version 5 on)
    for (const SceneEntry &e : scene_entries(s))
      {
        h.add(e.key);
        h.add(e.value);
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
      HashingFileBuffer(std::FILE *file, const std::uint64_t hash) : hash(hash), file_(file)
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
    // Sections, each length-prefixed so that a reader can skip to the one it wants: system,
    // stepper, user data, scene entries.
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
    std::ostringstream entries_section(std::ios::binary); // small: one record per setting
    write_entries(entries_section, scene_entries(system));
    const std::string entries = std::move(entries_section).str();
    Header h;
    h.version = checkpoint_format_version;
    h.fingerprint = scene_fingerprint(system);
    h.payload_size = 4 * sizeof(std::uint64_t) + system_size + stepper_size + user_data.size() +
                     entries.size();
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
        write_string(out, entries);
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
    std::string bytes;
    std::string_view payload;
    const Header h = read_verified(path, bytes, payload);
    MemoryStream in(payload);
    CheckpointInfo info;
    info.format_version = h.version;
    info.scene_fingerprint = h.fingerprint;
    info.payload_size = h.payload_size;
    try
      {
        MemoryStream system_section(in.section("the system state"));
        const auto summary = read<SceneSummary>(system_section, "the scene summary");
        info.time = summary.time;
        info.n_particles = summary.n_particles;
        in.section("the stepper state");
        info.user_data = std::string(in.section("the user data"));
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
    std::string bytes;
    std::string_view payload;
    const Header h = read_verified(path, bytes, payload);
    MemoryStream in(payload);
    if (h.fingerprint != scene_fingerprint(system))
      {
        std::string detail;
        try
          {
            const std::string_view system_section = in.section("the system state");
            in.section("the stepper state");
            in.section("the user data");
            MemoryStream entries(in.section("the scene entries"));
            detail = scene_differences(read_entries(entries), system_section, system);
          }
        catch (const FormatError &e)
          {
            detail = std::string("its scene fingerprint differs from this scene's, and its "
                                 "scene entries cannot be read: ") +
                     e.what();
          }
        throw CheckpointError(Reason::scene_mismatch, path, detail);
      }
    // On a refusal past this point the System is put back as it was.
    System backup = system;
    try
      {
        MemoryStream system_section(in.section("the system state"));
        read_system_state(system_section, system);
        if (system_section.peek() != std::char_traits<char>::eof())
          throw FormatError("bytes follow the system state");
        MemoryStream stepper_section(in.section("the stepper state"));
        stepper.read_state(stepper_section);
        if (stepper_section.peek() != std::char_traits<char>::eof())
          throw FormatError("bytes follow the stepper state");
        std::string user_data(in.section("the user data"));
        in.section("the scene entries"); // matched: the fingerprint covers them
        if (in.peek() != std::char_traits<char>::eof())
          throw FormatError("bytes follow the scene entries");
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
