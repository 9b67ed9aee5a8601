#include <app/output.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <functional>
#include <numbers>
#include <sstream>
#include <stdexcept>

namespace app
{
  namespace
  {
    using dem::Vec3;

    /// 17 significant digits: a snapshot holds the exact doubles of the run.
    std::string number(const double v)
    {
      char b[32];
      std::snprintf(b, sizeof b, "%.17g", v);
      return b;
    }

    /// Values of a snapshot array, one item per line, through a buffer: std::to_chars gives the
    /// shortest text that reads back as the same double (the exact state, like "%.17g", in about
    /// two thirds of the bytes and a fraction of the time: printf was most of the output cost of a
    /// 1e6-particle snapshot).
    class LineWriter
    {
    public:
      explicit LineWriter(std::ostream &o) : o_(o) {}
      ~LineWriter() { flush(); }
      LineWriter &operator<<(const double v) { return put(v); }
      LineWriter &operator<<(const std::uint64_t v) { return put(v); }
      /// "x y z"
      LineWriter &operator<<(const Vec3 &v)
      {
        (put(v.x()).space() << v.y()).space();
        return put(v.z());
      }
      LineWriter &space() { return put(' '); }
      LineWriter &end_line() { return put('\n'); }
      void flush()
      {
        o_.write(buffer_, static_cast<std::streamsize>(used_));
        used_ = 0;
      }

    private:
      /// Room for the longest item (a double takes at most 24 characters).
      void make_room()
      {
        if (used_ + 32 > sizeof buffer_)
          flush();
      }
      LineWriter &put(const char c)
      {
        make_room();
        buffer_[used_++] = c;
        return *this;
      }
      template <class T> LineWriter &put(const T v)
      {
        make_room();
        const std::to_chars_result r = std::to_chars(buffer_ + used_, buffer_ + sizeof buffer_, v);
        used_ = static_cast<std::size_t>(r.ptr - buffer_);
        return *this;
      }
      std::ostream &o_;
      char buffer_[1 << 16];
      std::size_t used_ = 0;
    };

    /// One ASCII <DataArray> of a snapshot: `n` items, item i written by `item(w, i)` on a line
    /// of its own.
    template <class Item>
    void data_array(std::ostream &o, const char *type, const char *name,
                    const unsigned int components, const std::size_t n, const Item &item)
    {
      o << "        <DataArray type=\"" << type << "\" Name=\"" << name << "\"";
      if (components > 1)
        o << " NumberOfComponents=\"" << components << "\"";
      o << " format=\"ascii\">\n";
      {
        LineWriter w(o);
        for (std::size_t i = 0; i < n; ++i)
          item(w, i).end_line();
      }
      o << "        </DataArray>\n";
    }

    void vec3_array(std::ostream &o, const char *name, const std::vector<Vec3> &values,
                    const std::size_t n = std::size_t(-1))
    {
      data_array(o, "Float64", name, 3, std::min(n, values.size()),
                 [&](LineWriter &w, const std::size_t i) -> LineWriter & {
                   return w << values[i];
                 });
    }

    /// Polygons collected for the walls file.
    struct Polygons
    {
      std::vector<Vec3> points;
      std::vector<std::vector<std::size_t>> cells;
      std::vector<unsigned> wall;

      void add(const std::vector<Vec3> &corners, const unsigned w)
      {
        std::vector<std::size_t> c;
        for (const Vec3 &p : corners)
          {
            c.push_back(points.size());
            points.push_back(p);
          }
        cells.push_back(c);
        wall.push_back(w);
      }
    };
  } // namespace

  void write_file_atomically(const std::filesystem::path &path,
                             const std::function<void(std::ostream &)> &write)
  {
    const std::filesystem::path temporary = path.string() + ".tmp";
    std::error_code ec;
    {
      std::ofstream out(temporary, std::ios::binary | std::ios::trunc);
      if (!out)
        throw std::runtime_error("cannot write '" + temporary.string() + "'");
      try
        {
          write(out);
        }
      catch (...)
        {
          out.close();
          std::filesystem::remove(temporary, ec);
          throw;
        }
      out.flush();
      if (!out)
        {
          out.close();
          std::filesystem::remove(temporary, ec); // a failed write leaves nothing behind
          throw std::runtime_error("writing '" + temporary.string() + "' failed (disk full?)");
        }
    }
    std::filesystem::rename(temporary, path, ec);
    if (ec)
      {
        const std::string why = ec.message();
        std::filesystem::remove(temporary, ec);
        throw std::runtime_error("cannot rename '" + temporary.string() + "' to '" +
                                 path.string() + "': " + why);
      }
  }

  void write_file_atomically(const std::filesystem::path &path, const std::string &content)
  {
    write_file_atomically(path, [&content](std::ostream &out) {
      out.write(content.data(), static_cast<std::streamsize>(content.size()));
    });
  }

  void write_particles_vtu(std::ostream &o, const dem::System &system, const std::size_t n_particles)
  {
    const dem::ParticleStore &p = system.particles;
    const std::size_t n = std::min<std::size_t>(n_particles, p.n_particles());
    o << "<?xml version=\"1.0\"?>\n"
         "<VTKFile type=\"UnstructuredGrid\" version=\"1.0\" byte_order=\"LittleEndian\">\n"
         "  <UnstructuredGrid>\n"
      << "    <Piece NumberOfPoints=\"" << n << "\" NumberOfCells=\"" << n << "\">\n"
      << "      <Points>\n";
    vec3_array(o, "position", p.position, n);
    o << "      </Points>\n      <Cells>\n";
    // one VTK_VERTEX (type 1) per particle
    using W = LineWriter;
    const auto integer = [](W &w, const std::uint64_t v) -> W & { return w << v; };
    data_array(o, "Int64", "connectivity", 1, n,
               [&](W &w, const std::size_t i) -> W & { return integer(w, i); });
    data_array(o, "Int64", "offsets", 1, n,
               [&](W &w, const std::size_t i) -> W & { return integer(w, i + 1); });
    data_array(o, "UInt8", "types", 1, n, [&](W &w, std::size_t) -> W & { return integer(w, 1); });
    o << "      </Cells>\n"
         "      <PointData Scalars=\"radius\" Vectors=\"velocity\">\n";
    data_array(o, "Int64", "id", 1, n,
               [&](W &w, const std::size_t i) -> W & { return integer(w, p.id[i]); });
    data_array(o, "Float64", "radius", 1, n,
               [&](W &w, const std::size_t i) -> W & { return w << p.radius[i]; });
    vec3_array(o, "velocity", p.velocity, n);
    vec3_array(o, "angular_velocity", p.angular_velocity, n);
    vec3_array(o, "force", p.force, n);
    vec3_array(o, "torque", p.torque, n);
    data_array(o, "Int32", "material", 1, n,
               [&](W &w, const std::size_t i) -> W & { return integer(w, p.material[i]); });
    o << "      </PointData>\n    </Piece>\n  </UnstructuredGrid>\n"
         "</VTKFile>\n";
  }

  std::string particles_pvtu(const std::vector<std::string> &pieces)
  {
    std::ostringstream o;
    o << "<?xml version=\"1.0\"?>\n"
         "<VTKFile type=\"PUnstructuredGrid\" version=\"1.0\" byte_order=\"LittleEndian\">\n"
         "  <PUnstructuredGrid GhostLevel=\"0\">\n"
         "    <PPoints>\n"
         "      <PDataArray type=\"Float64\" Name=\"position\" NumberOfComponents=\"3\"/>\n"
         "    </PPoints>\n"
         "    <PPointData Scalars=\"radius\" Vectors=\"velocity\">\n"
         "      <PDataArray type=\"Int64\" Name=\"id\"/>\n"
         "      <PDataArray type=\"Float64\" Name=\"radius\"/>\n";
    for (const char *v : {"velocity", "angular_velocity", "force", "torque"})
      o << "      <PDataArray type=\"Float64\" Name=\"" << v << "\" NumberOfComponents=\"3\"/>\n";
    o << "      <PDataArray type=\"Int32\" Name=\"material\"/>\n"
         "    </PPointData>\n";
    for (const std::string &piece : pieces)
      o << "    <Piece Source=\"" << piece << "\"/>\n";
    o << "  </PUnstructuredGrid>\n</VTKFile>\n";
    return o.str();
  }

  std::string walls_vtu(const dem::System &system, const Vec3 &lo, const Vec3 &hi)
  {
    Polygons poly;
    const dem::WallSet &walls = system.walls;
    const Vec3 centre = 0.5 * (lo + hi);
    const double half = 0.5 * (hi - lo).norm();
    unsigned w = 0;
    for (const dem::PlaneWall &p : walls.planes)
      {
        Vec3 c = p.origin, u = p.u, v = p.v;
        double a = p.half_extent[0], b = p.half_extent[1];
        if (!p.bounded)
          {
            // the square of the plane through the box, centred at the box centre's projection
            u = p.normal.unitOrthogonal();
            v = p.normal.cross(u);
            c = centre - (centre - p.origin).dot(p.normal) * p.normal;
            a = b = half;
          }
        poly.add({c - a * u - b * v, c + a * u - b * v, c + a * u + b * v, c - a * u + b * v}, w++);
      }
    for (const dem::CylinderWall &cyl : walls.cylinders)
      {
        const Vec3 axis = cyl.axis.normalized();
        const Vec3 e1 = axis.unitOrthogonal(), e2 = axis.cross(e1);
        const double s0 = (centre - cyl.axis_point).dot(axis) - half;
        const double s1 = s0 + 2.0 * half;
        constexpr int n_facets = 48;
        for (int k = 0; k < n_facets; ++k)
          {
            const double f0 = 2.0 * std::numbers::pi * k / n_facets;
            const double f1 = 2.0 * std::numbers::pi * (k + 1) / n_facets;
            const Vec3 r0 = cyl.radius * (std::cos(f0) * e1 + std::sin(f0) * e2);
            const Vec3 r1 = cyl.radius * (std::cos(f1) * e1 + std::sin(f1) * e2);
            const Vec3 b = cyl.axis_point;
            poly.add(
                {b + s0 * axis + r0, b + s0 * axis + r1, b + s1 * axis + r1, b + s1 * axis + r0},
                w);
          }
        ++w;
      }
    for (const dem::MeshWall &m : walls.meshes)
      {
        for (const dem::MeshFace &f : m.faces)
          {
            std::vector<Vec3> corners;
            for (unsigned k = 0; k < f.n_nodes; ++k)
              corners.push_back(m.node_position[f.nodes[k]]);
            poly.add(corners, w);
          }
        ++w;
      }

    std::ostringstream o;
    o << "<?xml version=\"1.0\"?>\n"
         "<VTKFile type=\"UnstructuredGrid\" version=\"1.0\" byte_order=\"LittleEndian\">\n"
         "  <UnstructuredGrid>\n"
      << "    <Piece NumberOfPoints=\"" << poly.points.size() << "\" NumberOfCells=\""
      << poly.cells.size() << "\">\n      <Points>\n";
    vec3_array(o, "position", poly.points);
    o << "      </Points>\n      <Cells>\n"
         "        <DataArray type=\"Int64\" Name=\"connectivity\" format=\"ascii\">\n";
    std::size_t offset = 0;
    for (const auto &c : poly.cells)
      {
        for (const std::size_t i : c)
          o << i << ' ';
        o << '\n';
      }
    o << "        </DataArray>\n"
         "        <DataArray type=\"Int64\" Name=\"offsets\" format=\"ascii\">\n";
    for (const auto &c : poly.cells)
      o << (offset += c.size()) << '\n';
    o << "        </DataArray>\n"
         "        <DataArray type=\"UInt8\" Name=\"types\" format=\"ascii\">\n";
    for (const auto &c : poly.cells)
      o << (c.size() == 3 ? 5 : c.size() == 4 ? 9 : 7) << '\n'; // triangle, quad, polygon
    o << "        </DataArray>\n      </Cells>\n      <CellData>\n"
         "        <DataArray type=\"Int32\" Name=\"wall\" format=\"ascii\">\n";
    for (const unsigned k : poly.wall)
      o << k << '\n';
    o << "        </DataArray>\n";
    std::vector<Vec3> force, torque;
    for (const unsigned k : poly.wall)
      {
        force.push_back(walls.common(k).force);
        torque.push_back(walls.common(k).torque);
      }
    vec3_array(o, "force", force);
    vec3_array(o, "torque", torque);
    o << "      </CellData>\n    </Piece>\n  </UnstructuredGrid>\n</VTKFile>\n";
    return o.str();
  }

  std::string pvd(const std::vector<std::pair<double, std::string>> &snapshots)
  {
    std::ostringstream o;
    o << "<?xml version=\"1.0\"?>\n"
         "<VTKFile type=\"Collection\" version=\"1.0\" byte_order=\"LittleEndian\">\n"
         "  <Collection>\n";
    for (const auto &[time, file] : snapshots)
      o << "    <DataSet timestep=\"" << number(time) << "\" group=\"\" part=\"0\" file=\"" << file
        << "\"/>\n";
    o << "  </Collection>\n</VTKFile>\n";
    return o.str();
  }

  namespace
  {
    std::string read_whole(const std::filesystem::path &file)
    {
      std::ifstream in(file, std::ios::binary);
      if (!in)
        throw std::runtime_error(file.string() + ": cannot be read");
      std::ostringstream s;
      s << in.rdbuf();
      return s.str();
    }

    /// The text of the DataArray named `name` (between its opening tag and </DataArray>).
    std::string data_array(const std::string &xml, const std::string &name,
                           const std::filesystem::path &file)
    {
      const std::size_t at = xml.find("Name=\"" + name + "\"");
      const std::size_t open_end = at == std::string::npos ? at : xml.find('>', at);
      const std::size_t close = open_end == std::string::npos ? open_end : xml.find("</DataArray>", open_end);
      if (close == std::string::npos)
        throw std::runtime_error(file.string() + ": no DataArray '" + name +
                                 "' (not a particle snapshot of demfem?)");
      return xml.substr(open_end + 1, close - open_end - 1);
    }

    std::vector<double> numbers(const std::string &text)
    {
      std::vector<double> v;
      const char *p = text.c_str();
      char *end = nullptr;
      for (double x = std::strtod(p, &end); end != p; x = std::strtod(p, &end))
        {
          v.push_back(x);
          p = end;
        }
      return v;
    }
  } // namespace

  ParticleSnapshot read_particles_vtu(const std::filesystem::path &file)
  {
    const std::string xml = read_whole(file);
    if (xml.find("<PUnstructuredGrid") != std::string::npos)
      {
        ParticleSnapshot all;
        for (std::size_t at = xml.find("<Piece Source=\""); at != std::string::npos;
             at = xml.find("<Piece Source=\"", at + 1))
          {
            const std::size_t b = at + std::strlen("<Piece Source=\"");
            const std::size_t e = xml.find('"', b);
            if (e == std::string::npos)
              throw std::runtime_error(file.string() + ": a Piece without its Source");
            const std::filesystem::path piece = file.parent_path() / xml.substr(b, e - b);
            if (piece.extension() == ".pvtu")
              throw std::runtime_error(file.string() + ": a piece that is itself a .pvtu");
            ParticleSnapshot one = read_particles_vtu(piece);
            all.position.insert(all.position.end(), one.position.begin(), one.position.end());
            all.radius.insert(all.radius.end(), one.radius.begin(), one.radius.end());
            all.id.insert(all.id.end(), one.id.begin(), one.id.end());
          }
        return all;
      }
    const std::vector<double> x = numbers(data_array(xml, "position", file));
    ParticleSnapshot s;
    s.radius = numbers(data_array(xml, "radius", file));
    for (const double v : numbers(data_array(xml, "id", file)))
      s.id.push_back(static_cast<std::uint64_t>(v));
    if (s.id.size() != s.radius.size())
      throw std::runtime_error(file.string() + ": " + std::to_string(s.id.size()) + " ids for " +
                               std::to_string(s.radius.size()) + " radii (a torn or foreign file?)");
    if (x.size() != 3 * s.radius.size())
      throw std::runtime_error(file.string() + ": " + std::to_string(x.size()) +
                               " position coordinates for " + std::to_string(s.radius.size()) +
                               " radii (a torn or foreign file?)");
    s.position.resize(s.radius.size());
    for (std::size_t i = 0; i < s.radius.size(); ++i)
      s.position[i] = Vec3(x[3 * i], x[3 * i + 1], x[3 * i + 2]);
    return s;
  }

  std::vector<std::pair<double, std::filesystem::path>> read_pvd(const std::filesystem::path &file)
  {
    const std::string xml = read_whole(file);
    std::vector<std::pair<double, std::filesystem::path>> out;
    for (std::size_t at = xml.find("<DataSet"); at != std::string::npos;
         at = xml.find("<DataSet", at + 1))
      {
        auto attribute = [&](const char *name) -> std::string {
          const std::string key = std::string(name) + "=\"";
          const std::size_t b = xml.find(key, at);
          const std::size_t e = b == std::string::npos ? b : xml.find('"', b + key.size());
          if (e == std::string::npos)
            throw std::runtime_error(file.string() + ": a DataSet without '" + name + "'");
          return xml.substr(b + key.size(), e - b - key.size());
        };
        out.emplace_back(std::stod(attribute("timestep")), file.parent_path() / attribute("file"));
      }
    if (out.empty())
      throw std::runtime_error(file.string() + ": no DataSet (an empty or foreign .pvd)");
    return out;
  }
} // namespace app
