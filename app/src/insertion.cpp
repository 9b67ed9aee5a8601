#include <app/input_error.h>
#include <app/insertion.h>

#include <dem/walls/mesh_wall.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <numbers>
#include <sstream>

#include <unistd.h>

namespace app
{
  namespace
  {
    using dem::Vec3;

    Vec3 eigen(const Vector3 &v)
    {
      return {v.x, v.y, v.z};
    }
    Vector3 plain(const Vec3 &v)
    {
      return {v.x(), v.y(), v.z()};
    }

    std::string format(const double v)
    {
      char b[32];
      std::snprintf(b, sizeof b, "%.6g", v);
      return b;
    }
    std::string format(const Vector3 &v)
    {
      return "(" + format(v.x) + ", " + format(v.y) + ", " + format(v.z) + ")";
    }

    double sphere_volume(const double r)
    {
      return 4.0 / 3.0 * std::numbers::pi * r * r * r;
    }

    /// The largest coordinate [m] at which a particle of radius r keeps its contact geometry:
    /// the round-off of a coordinate, |x|·2^-52, stays below 1e-7 r (overlaps are differences of
    /// coordinates). For r = 1 mm that is 450 km.
    double max_coordinate(const double r)
    {
      return 0x1.0p52 * 1e-7 * r;
    }

    /// Consecutive failed placements after which a random fill gives up.
    constexpr unsigned long max_failed_attempts = 200000;

    std::uint64_t splitmix64(std::uint64_t &x)
    {
      std::uint64_t z = (x += 0x9e3779b97f4a7c15ull);
      z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
      z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
      return z ^ (z >> 31);
    }

    InputError error(const InsertionContext &where, const std::string &entry,
                     const std::string &value, const std::string &problem,
                     const std::string &range = {})
    {
      const std::string path = where.section + "/" + entry;
      return InputError(where.file, where.line_of ? where.line_of(path) : 0, path, value, problem,
                        range);
    }

    /// Memory a particle takes in a run [bytes]: the growth of the peak resident size of
    /// `demfem run` from a lattice of 2e5 to one of 1e6 nearly touching spheres (388 MB to
    /// 1297 MB, /usr/bin/time -f %M), per sphere.
    constexpr double bytes_per_particle = 1160;

    /// The machine's physical memory [bytes] (sysconf), or 0 when it cannot be told.
    double physical_memory()
    {
      const long pages = ::sysconf(_SC_PHYS_PAGES), page = ::sysconf(_SC_PAGESIZE);
      return pages > 0 && page > 0 ? double(pages) * double(page) : 0.0;
    }

    std::string gigabytes(const double bytes)
    {
      char b[32];
      std::snprintf(b, sizeof b, "%.3g GB", bytes / 1e9);
      return b;
    }

    /// Refuses an insertion of `n` particles whose estimated memory exceeds the machine's, before
    /// it is allocated (a lattice of 1e15 spheres ended in std::bad_alloc).
    void check_memory(const InsertionContext &where, const std::string &entry,
                      const std::string &value, const double n)
    {
      const double need = n * bytes_per_particle, have = physical_memory();
      if (have > 0 && need > have)
        throw error(where, entry, value,
                    format(n) + " particles need about " + gigabytes(need) + " of memory (" +
                        format(bytes_per_particle) + " bytes per particle), more than the " +
                        gigabytes(have) + " of this machine",
                    "at most " + format(std::floor(have / bytes_per_particle)) +
                        " particles here");
    }

    /// Checks one explicit particle (list or CSV row) and adds it to `placed`.
    void
    place_checked(const ParticleRecord &p, const std::string &what, const dem::WallSet &walls,
                  OverlapGrid &placed, const std::size_t first_of_this_insertion,
                  const std::function<InputError(const std::string &, const std::string &)> &fail)
    {
      if (!(p.radius > 0) || !std::isfinite(p.radius))
        throw fail(what + " has radius " + format(p.radius), "radius > 0");
      if (const double reach = max_coordinate(p.radius);
          !(std::max({std::abs(p.position.x), std::abs(p.position.y), std::abs(p.position.z)}) <=
            reach))
        throw fail(what + " at " + format(p.position) + " with radius " + format(p.radius) +
                       " m: its coordinates cannot resolve its radius (their round-off, " +
                       "|x| 2^-52, exceeds 1e-7 of the radius)",
                   "|x|, |y|, |z| <= 2^52 * 1e-7 * radius = " + format(reach) +
                       " m: a position nearer the origin, or a larger radius");
      if (const long k = placed.overlapping(p.position, p.radius, 1e-9 * p.radius); k >= 0)
        {
          const std::string other =
              std::size_t(k) >= first_of_this_insertion
                  ? "particle " + std::to_string(std::size_t(k) - first_of_this_insertion + 1) +
                        " of this insertion"
                  : "particle id " + std::to_string(k) + " of an earlier insertion";
          throw fail(what + " at " + format(p.position) + " overlaps " + other + " by " +
                         format(placed.overlap_with(k, p.position, p.radius)) + " m",
                     "particles that do not overlap");
        }
      if (const std::string w = overlapping_wall(walls, p.position, p.radius); !w.empty())
        throw fail(what + " at " + format(p.position) + " with radius " + format(p.radius) +
                       " overlaps wall '" + w + "'",
                   "particles clear of the walls");
      placed.add(p.position, p.radius);
    }

    std::vector<ParticleRecord> read_csv(const InsertionSpec &spec, const double scale,
                                         const InsertionContext &where)
    {
      const std::filesystem::path path = where.base_directory / spec.csv_file;
      std::ifstream in(path);
      if (!in)
        throw error(where, "CSV file", spec.csv_file,
                    "cannot open '" + path.string() + "' for reading", "a readable CSV file");
      std::vector<ParticleRecord> out;
      std::string line;
      std::size_t line_no = 0;
      bool seen_content = false;
      while (std::getline(in, line))
        {
          ++line_no;
          if (!line.empty() && line.back() == '\r')
            line.pop_back();
          if (line.find_first_not_of(" \t") == std::string::npos ||
              line[line.find_first_not_of(" \t")] == '#')
            continue;
          std::vector<double> v;
          std::stringstream row(line);
          std::string cell;
          bool numeric = true;
          while (std::getline(row, cell, ','))
            {
              char *end = nullptr;
              const double x = std::strtod(cell.c_str(), &end);
              while (end && (*end == ' ' || *end == '\t'))
                ++end;
              if (end == cell.c_str() || *end != '\0' || !std::isfinite(x))
                {
                  numeric = false;
                  break;
                }
              v.push_back(x);
            }
          if (!numeric)
            {
              if (!seen_content)
                {
                  seen_content = true; // a header
                  continue;
                }
              throw InputError(path.string(), line_no, "row", line, "not a row of numbers",
                               "x,y,z,r or x,y,z,r,vx,vy,vz");
            }
          seen_content = true;
          if (v.size() != 4 && v.size() != 7)
            throw InputError(path.string(), line_no, "row", line,
                             "a row of " + std::to_string(v.size()) + " numbers",
                             "x,y,z,r or x,y,z,r,vx,vy,vz");
          if (!(v[3] > 0))
            throw InputError(path.string(), line_no, "r", format(v[3]), "non-positive radius",
                             "r > 0");
          ParticleRecord p;
          p.position = {v[0], v[1], v[2]};
          p.radius = v[3] * scale;
          if (v.size() == 7)
            p.velocity = {v[4], v[5], v[6]};
          out.push_back(p);
        }
      if (out.empty())
        throw error(where, "CSV file", spec.csv_file, "'" + path.string() + "' has no particles",
                    "at least one row x,y,z,r");
      return out;
    }

    /// Random sequential insertion into a region: `sample(r, random)` returns a candidate centre
    /// for radius r (or false when r does not fit at all).
    template <class Sample>
    std::vector<ParticleRecord> random_fill(const InsertionSpec &spec, const double scale,
                                            const double region_volume, const dem::WallSet &walls,
                                            Random &random, OverlapGrid &placed,
                                            const InsertionContext &where, Sample sample)
    {
      if (spec.target == InsertionSpec::Target::count)
        check_memory(where, "Count", std::to_string(spec.count), double(spec.count));
      std::vector<ParticleRecord> out;
      double solid_volume = 0.0;
      auto done = [&] {
        return spec.target == InsertionSpec::Target::count
                   ? out.size() >= spec.count
                   : solid_volume >= spec.solid_fraction * region_volume;
      };
      unsigned long failures = 0;
      double radius = 0.0;
      while (!done())
        {
          if (radius == 0.0)
            radius = sample_radius(spec.size, random) * scale;
          Vector3 x;
          if (sample(radius, random, x) && placed.overlapping(x, radius) < 0 &&
              overlapping_wall(walls, x, radius).empty())
            {
              placed.add(x, radius);
              out.push_back({x, radius, spec.velocity});
              solid_volume += sphere_volume(radius);
              radius = 0.0;
              failures = 0;
            }
          else if (++failures >= max_failed_attempts)
            {
              const bool by_count = spec.target == InsertionSpec::Target::count;
              throw error(where, by_count ? "Count" : "Solid fraction",
                          by_count ? std::to_string(spec.count) : format(spec.solid_fraction),
                          "the random fill stopped at " + std::to_string(out.size()) +
                              " particles (solid fraction " + format(solid_volume / region_volume) +
                              ") after " + std::to_string(max_failed_attempts) +
                              " failed placements in a row",
                          "a target the region can hold (random sequential insertion of equal "
                          "spheres jams near a solid fraction of 0.38)");
            }
        }
      return out;
    }
  } // namespace

  // ------------------------------------------------------------------ Random

  Random::Random(const std::uint64_t seed)
  {
    std::uint64_t x = seed;
    for (auto &w : s_)
      w = splitmix64(x);
  }

  std::uint64_t Random::next()
  {
    // xoshiro256** (Blackman and Vigna)
    const std::uint64_t result = std::rotl(s_[1] * 5, 7) * 9;
    const std::uint64_t t = s_[1] << 17;
    s_[2] ^= s_[0];
    s_[3] ^= s_[1];
    s_[1] ^= s_[2];
    s_[0] ^= s_[3];
    s_[2] ^= t;
    s_[3] = std::rotl(s_[3], 45);
    return result;
  }

  double Random::uniform()
  {
    return static_cast<double>(next() >> 11) * 0x1.0p-53;
  }

  double Random::normal()
  {
    if (has_spare_)
      {
        has_spare_ = false;
        return std::bit_cast<double>(spare_bits_);
      }
    const double u1 = 1.0 - uniform(); // (0, 1]: the logarithm is finite
    const double u2 = uniform();
    const double rho = std::sqrt(-2.0 * std::log(u1));
    spare_bits_ = std::bit_cast<std::uint64_t>(rho * std::sin(2.0 * std::numbers::pi * u2));
    has_spare_ = true;
    return rho * std::cos(2.0 * std::numbers::pi * u2);
  }

  std::array<std::uint64_t, 6> Random::state() const
  {
    return {s_[0], s_[1], s_[2], s_[3], spare_bits_, has_spare_ ? 1u : 0u};
  }

  void Random::set_state(const std::array<std::uint64_t, 6> &state)
  {
    for (int i = 0; i < 4; ++i)
      s_[i] = state[i];
    spare_bits_ = state[4];
    has_spare_ = state[5] != 0;
  }

  // ------------------------------------------------------------------ distributions

  double min_radius(const SizeDistribution &d)
  {
    using K = SizeDistribution::Kind;
    if (d.kind == K::fixed)
      return d.radius;
    if (d.kind == K::sieve)
      {
        double r = std::numeric_limits<double>::infinity();
        for (const SieveClass &c : d.sieve)
          r = std::min(r, c.min_radius);
        return r;
      }
    return d.min_radius;
  }

  double max_radius(const SizeDistribution &d)
  {
    using K = SizeDistribution::Kind;
    if (d.kind == K::fixed)
      return d.radius;
    if (d.kind == K::sieve)
      {
        double r = 0.0;
        for (const SieveClass &c : d.sieve)
          r = std::max(r, c.max_radius);
        return r;
      }
    return d.max_radius;
  }

  double sample_radius(const SizeDistribution &d, Random &random)
  {
    using K = SizeDistribution::Kind;
    switch (d.kind)
      {
      case K::fixed:
        return d.radius;
      case K::uniform:
        return d.min_radius + (d.max_radius - d.min_radius) * random.uniform();
      case K::normal:
        while (true)
          {
            const double r = d.mean_radius + d.std_dev * random.normal();
            if (r >= d.min_radius && r <= d.max_radius)
              return r;
          }
      case K::log_normal:
        while (true)
          {
            const double r = d.median_radius * std::exp(d.log_std_dev * random.normal());
            if (r >= d.min_radius && r <= d.max_radius)
              return r;
          }
      case K::sieve:
        {
          // A class carries a mass fraction f_k; drawn by number, its weight is f_k divided by
          // the mean sphere mass of the class, ∝ mean r³ over [a, b] = (b⁴ − a⁴)/(4(b − a)).
          double total = 0.0;
          std::vector<double> weight;
          for (const SieveClass &c : d.sieve)
            {
              const double a = c.min_radius, b = c.max_radius;
              const double mean_r3 = (b * b * b * b - a * a * a * a) / (4.0 * (b - a));
              weight.push_back(c.mass_fraction / mean_r3);
              total += weight.back();
            }
          double u = random.uniform() * total;
          std::size_t k = 0;
          while (k + 1 < weight.size() && u >= weight[k])
            u -= weight[k++];
          const SieveClass &c = d.sieve[k];
          return c.min_radius + (c.max_radius - c.min_radius) * random.uniform();
        }
      }
    return d.radius;
  }

  // ------------------------------------------------------------------ OverlapGrid

  OverlapGrid::OverlapGrid(const double cell_size) : cell_(cell_size > 0 ? cell_size : 0.0) {}

  namespace
  {
    /// floor(x / h) as a cell index, clamped to ±2^40 before the conversion (a double beyond the
    /// range of long is undefined behaviour; far cells only share a bucket, the overlap test is
    /// exact). Positions that far out are refused before they get here (place_checked).
    long cell_of(const double x, const double h)
    {
      constexpr double limit = 1099511627776.0; // 2^40
      const double c = std::floor(x / h);
      return c >= -limit ? long(std::min(c, limit)) : long(-limit);
    }
  } // namespace

  std::int64_t OverlapGrid::key(const long i, const long j, const long k) const
  {
    constexpr std::int64_t mask = (std::int64_t(1) << 21) - 1;
    return ((std::int64_t(i) & mask) << 42) | ((std::int64_t(j) & mask) << 21) |
           (std::int64_t(k) & mask);
  }

  void OverlapGrid::add(const Vector3 &x, const double r)
  {
    // the cell follows the spheres: 2 r of the first one when none was given, and twice the
    // largest radius once a sphere exceeds the cell (all re-binned: O(N) per doubling), so that
    // a query scans 3³ cells and not, with a 1 m cell and 1 mm spheres, the whole packing
    if (cell_ <= 0.0 || r > cell_)
      {
        cell_ = std::max(2.0 * r, 2.0 * cell_);
        cells_.clear();
        for (std::size_t k = 0; k < centres_.size(); ++k)
          {
            const Vector3 &c = centres_[k];
            cells_.emplace(key(cell_of(c.x, cell_), cell_of(c.y, cell_), cell_of(c.z, cell_)), k);
          }
      }
    cells_.emplace(key(cell_of(x.x, cell_), cell_of(x.y, cell_), cell_of(x.z, cell_)),
                   centres_.size());
    centres_.push_back(x);
    radii_.push_back(r);
    max_radius_ = std::max(max_radius_, r);
  }

  double OverlapGrid::overlap_with(const long k, const Vector3 &x, const double r) const
  {
    const Vector3 &c = centres_[std::size_t(k)];
    const double d = std::sqrt((c.x - x.x) * (c.x - x.x) + (c.y - x.y) * (c.y - x.y) +
                               (c.z - x.z) * (c.z - x.z));
    return radii_[std::size_t(k)] + r - d;
  }

  long OverlapGrid::overlapping(const Vector3 &x, const double r, const double tolerance) const
  {
    if (centres_.empty())
      return -1;
    const long reach = cell_of(r + max_radius_, cell_) + 1;
    const long ci = cell_of(x.x, cell_), cj = cell_of(x.y, cell_), ck = cell_of(x.z, cell_);
    long found = -1;
    for (long i = ci - reach; i <= ci + reach; ++i)
      for (long j = cj - reach; j <= cj + reach; ++j)
        for (long k = ck - reach; k <= ck + reach; ++k)
          {
            const auto range = cells_.equal_range(key(i, j, k));
            for (auto it = range.first; it != range.second; ++it)
              if (overlap_with(long(it->second), x, r) > tolerance &&
                  (found < 0 || long(it->second) < found))
                found = long(it->second); // the lowest index, so messages do not depend on hashing
          }
    return found;
  }

  // ------------------------------------------------------------------ walls

  std::string overlapping_wall(const dem::WallSet &walls, const Vector3 &x, const double r)
  {
    const Vec3 p = eigen(x);
    dem::WallContact c;
    const double tolerance = 1e-9 * r;
    for (std::size_t w = 0; w < walls.planes.size(); ++w)
      if (walls.planes[w].contact(p, r, c) && c.overlap > tolerance)
        return walls.planes[w].name;
    for (std::size_t w = 0; w < walls.cylinders.size(); ++w)
      if (walls.cylinders[w].contact(p, r, c) && c.overlap > tolerance)
        return walls.cylinders[w].name;
    std::vector<dem::MeshContact> mesh_contacts;
    for (std::size_t w = 0; w < walls.meshes.size(); ++w)
      {
        mesh_contacts.clear();
        walls.meshes[w].contacts(p, r, mesh_contacts);
        for (const dem::MeshContact &m : mesh_contacts)
          if (m.overlap > tolerance)
            return walls.meshes[w].name;
      }
    return {};
  }

  // ------------------------------------------------------------------ initial insertions

  std::vector<ParticleRecord> insert_initial(const InsertionSpec &spec, const double scale,
                                             const dem::WallSet &walls, Random &random,
                                             OverlapGrid &placed, const InsertionContext &where)
  {
    using K = InsertionSpec::Kind;
    const std::size_t first = placed.size();
    switch (spec.kind)
      {
      case K::list:
      case K::csv:
        {
          std::vector<ParticleRecord> list;
          if (spec.kind == K::csv)
            list = read_csv(spec, scale, where);
          else
            for (ParticleRecord p : spec.particles)
              {
                p.radius *= scale;
                list.push_back(p);
              }
          const std::string entry = spec.kind == K::csv ? "CSV file" : "Particles";
          const std::string value = spec.kind == K::csv ? spec.csv_file : "";
          for (std::size_t i = 0; i < list.size(); ++i)
            place_checked(list[i], "particle " + std::to_string(i + 1), walls, placed, first,
                          [&](const std::string &problem, const std::string &range) {
                            return error(where, entry, value, problem, range);
                          });
          return list;
        }
      case K::lattice:
        {
          check_memory(where, "Lattice counts",
                       std::to_string(spec.n_x) + ", " + std::to_string(spec.n_y) + ", " +
                           std::to_string(spec.n_z),
                       double(spec.n_x) * double(spec.n_y) * double(spec.n_z));
          std::vector<ParticleRecord> out;
          const Vector3 &a = spec.lattice_spacing;
          const double diameter = 2.0 * max_radius(spec.size) * scale;
          if (std::min({a.x, a.y, a.z}) < diameter)
            throw error(where, "Lattice spacing", format(a),
                        "below the largest diameter " + format(diameter) +
                            ": neighbouring spheres would overlap",
                        "each spacing >= " + format(diameter));
          for (unsigned k = 0; k < spec.n_z; ++k)
            for (unsigned j = 0; j < spec.n_y; ++j)
              for (unsigned i = 0; i < spec.n_x; ++i)
                {
                  ParticleRecord p;
                  p.position = {spec.lattice_origin.x + i * a.x, spec.lattice_origin.y + j * a.y,
                                spec.lattice_origin.z + k * a.z};
                  p.radius = sample_radius(spec.size, random) * scale;
                  p.velocity = spec.velocity;
                  place_checked(p,
                                "lattice sphere (" + std::to_string(i) + ", " + std::to_string(j) +
                                    ", " + std::to_string(k) + ")",
                                walls, placed, first,
                                [&](const std::string &problem, const std::string &range) {
                                  return error(where, "Lattice origin", format(spec.lattice_origin),
                                               problem, range);
                                });
                  out.push_back(p);
                }
          return out;
        }
      case K::fill_box:
        {
          const Vector3 lo = spec.box_min, hi = spec.box_max;
          const double volume = (hi.x - lo.x) * (hi.y - lo.y) * (hi.z - lo.z);
          return random_fill(spec, scale, volume, walls, random, placed, where,
                             [lo, hi](const double r, Random &rnd, Vector3 &x) {
                               if (2 * r > std::min({hi.x - lo.x, hi.y - lo.y, hi.z - lo.z}))
                                 return false;
                               x.x = lo.x + r + (hi.x - lo.x - 2 * r) * rnd.uniform();
                               x.y = lo.y + r + (hi.y - lo.y - 2 * r) * rnd.uniform();
                               x.z = lo.z + r + (hi.z - lo.z - 2 * r) * rnd.uniform();
                               return true;
                             });
        }
      case K::fill_cylinder:
        {
          const Vec3 axis = eigen(spec.cylinder_axis).normalized();
          const Vec3 e1 = axis.unitOrthogonal(), e2 = axis.cross(e1);
          const Vec3 base = eigen(spec.cylinder_base);
          const double R = spec.cylinder_radius, H = spec.cylinder_height;
          const double volume = std::numbers::pi * R * R * H;
          return random_fill(spec, scale, volume, walls, random, placed, where,
                             [=](const double r, Random &rnd, Vector3 &x) {
                               if (r >= R || 2 * r > H)
                                 return false;
                               const double rho = (R - r) * std::sqrt(rnd.uniform());
                               const double phi = 2.0 * std::numbers::pi * rnd.uniform();
                               const double h = r + (H - 2 * r) * rnd.uniform();
                               x = plain(base + h * axis + rho * std::cos(phi) * e1 +
                                         rho * std::sin(phi) * e2);
                               return true;
                             });
        }
      case K::pour:
        break;
      }
    return {};
  }

  // ------------------------------------------------------------------ Pour

  namespace
  {
    /// Where a particle emitted from inlet point p a time τ ago is now, and its velocity, in
    /// free flight: x = p + v0 τ + g τ²/2, v = v0 + g τ.
    void free_flight(const Vec3 &p, const Vec3 &v0, const Vec3 &g, const double tau, Vec3 &x,
                     Vec3 &v)
    {
      x = p + tau * v0 + 0.5 * tau * tau * g;
      v = v0 + tau * g;
    }
  } // namespace

  Pour::Pour(const InsertionSpec &spec, const double scale, const double density,
             const dem::WallSet &walls, const Vector3 &gravity, const InsertionContext &where)
      : spec_(spec), scale_(scale), density_(density), gravity_(gravity)
  {
    const double r_max = max_radius(spec.size) * scale;
    const Vec3 u = eigen(spec.inlet_u).normalized();
    const Vec3 v = (eigen(spec.inlet_v) - eigen(spec.inlet_v).dot(u) * u).normalized();
    const Vec3 c = eigen(spec.inlet_centre);
    const Vec3 v0 = eigen(spec.velocity), g = eigen(gravity);
    const double a = spec.inlet_half_u, b = spec.inlet_half_v;
    if (a < r_max || b < r_max)
      throw error(where, a < r_max ? "Inlet half u" : "Inlet half v", format(std::min(a, b)),
                  "the inlet is narrower than the largest particle (radius " + format(r_max) + ")",
                  ">= " + format(r_max));
    const Vec3 points[5] = {c, c + a * u + b * v, c + a * u - b * v, c - a * u + b * v,
                            c - a * u - b * v};
    for (const Vec3 &p : points)
      if (const std::string w = overlapping_wall(walls, plain(p), r_max); !w.empty())
        throw error(where, "Inlet centre", format(spec.inlet_centre),
                    "the inlet point " + format(plain(p)) + " lies inside wall '" + w +
                        "' or closer to it than the largest radius " + format(r_max),
                    "an inlet inside the walls, clear of each by the largest radius");
    if (v0.squaredNorm() == 0.0 && g.squaredNorm() == 0.0)
      throw error(where, "Velocity", format(spec.velocity),
                  "with no gravity and no initial velocity the particles never leave the inlet",
                  "a non-zero Velocity, or gravity");

    // The time a particle needs to travel a distance s from the inlet: |v0| t + |g| t²/2 = s.
    auto time_to_travel = [&](const double s) {
      const double speed = v0.norm(), accel = g.norm();
      return accel > 0 ? (-speed + std::sqrt(speed * speed + 2.0 * accel * s)) / accel : s / speed;
    };
    // Every stream of one batch interval must stay clear of the walls.
    auto clear = [&](const double interval) -> std::string {
      for (const Vec3 &p : points)
        {
          Vec3 x, vel;
          free_flight(p, v0, g, interval, x, vel);
          if (const std::string w = overlapping_wall(walls, plain(x), r_max); !w.empty())
            return w;
        }
      return {};
    };
    interval_ = spec.insertion_interval;
    if (interval_ == 0.0)
      {
        // A batch is the stream one interval of a continuous inlet would have produced: the
        // longer the interval, the fewer times the stepper is re-made. Aim at a stream of ten
        // diameters, shortened while it would reach a wall, but never below the 1.1 diameters
        // a particle needs to clear its own place.
        const double shortest = time_to_travel(2.2 * r_max);
        interval_ = time_to_travel(20.0 * r_max);
        while (interval_ > shortest && !clear(interval_).empty())
          interval_ = std::max(shortest, 0.5 * interval_);
      }
    if (const std::string w = clear(interval_); !w.empty())
      throw error(where, "Insertion interval", format(interval_),
                  "the stream of one batch interval would reach wall '" + w +
                      "': the inlet is too close to it",
                  "an inlet farther from the walls, or a shorter Insertion interval");
  }

  double Pour::next_time() const
  {
    // batch b holds what the inlet emits in [start + b T, start + (b + 1) T), at its end
    const double emitted_from = spec_.start_time + double(batch_index_) * interval_;
    if (emitted_from >= spec_.stop_time ||
        (spec_.max_particles > 0 && n_inserted_ >= spec_.max_particles))
      return std::numeric_limits<double>::infinity();
    return emitted_from + interval_;
  }

  std::vector<ParticleRecord> Pour::batch(const std::vector<Vector3> &existing_centres,
                                          const std::vector<double> &existing_radii, Random &random)
  {
    const double r_max = max_radius(spec_.size) * scale_;
    const Vec3 u = eigen(spec_.inlet_u).normalized();
    const Vec3 v = (eigen(spec_.inlet_v) - eigen(spec_.inlet_v).dot(u) * u).normalized();
    const Vec3 c = eigen(spec_.inlet_centre);
    const Vec3 v0 = eigen(spec_.velocity), g = eigen(gravity_);
    const double emitted_from = spec_.start_time + double(batch_index_) * interval_;
    const double window = std::min(interval_, spec_.stop_time - emitted_from);

    // only particles in the box the stream sweeps can be in the way
    Vec3 lo = c, hi = c;
    for (const double su : {-1.0, 1.0})
      for (const double sv : {-1.0, 1.0})
        for (const double tau : {0.0, 0.5 * interval_, interval_})
          {
            Vec3 x, vel;
            free_flight(c + su * spec_.inlet_half_u * u + sv * spec_.inlet_half_v * v, v0, g, tau,
                        x, vel);
            lo = lo.cwiseMin(x);
            hi = hi.cwiseMax(x);
          }
    lo -= Vec3::Constant(2.0 * r_max);
    hi += Vec3::Constant(2.0 * r_max);
    OverlapGrid near(2.0 * r_max);
    for (std::size_t i = 0; i < existing_centres.size(); ++i)
      {
        const Vec3 x = eigen(existing_centres[i]);
        if ((x.array() >= lo.array()).all() && (x.array() <= hi.array()).all())
          near.add(existing_centres[i], existing_radii[i]);
      }

    const bool by_mass = spec_.rate_kind == InsertionSpec::RateKind::mass;
    backlog_ += spec_.rate * window;
    std::vector<ParticleRecord> out;
    constexpr int attempts_per_particle = 50;
    while (spec_.max_particles == 0 || n_inserted_ < spec_.max_particles)
      {
        if (next_radius_ == 0.0)
          next_radius_ = sample_radius(spec_.size, random) * scale_;
        const double owed = by_mass ? density_ * sphere_volume(next_radius_) : 1.0;
        if (backlog_ < owed)
          break;
        bool placed = false;
        for (int attempt = 0; attempt < attempts_per_particle && !placed; ++attempt)
          {
            const double s = (spec_.inlet_half_u - next_radius_) * (2.0 * random.uniform() - 1.0);
            const double t = (spec_.inlet_half_v - next_radius_) * (2.0 * random.uniform() - 1.0);
            // emitted a time τ before the end of the batch, uniform over the window: a constant
            // flux through the inlet
            const double tau = (interval_ - window) + window * random.uniform();
            Vec3 x, vel;
            free_flight(c + s * u + t * v, v0, g, tau, x, vel);
            if (near.overlapping(plain(x), next_radius_) < 0)
              {
                near.add(plain(x), next_radius_);
                out.push_back({plain(x), next_radius_, plain(vel)});
                placed = true;
              }
          }
        if (!placed)
          break; // the stream is full: what is owed waits for the next batch
        backlog_ -= owed;
        ++n_inserted_;
        next_radius_ = 0.0;
      }
    ++batch_index_;
    return out;
  }

  double Pour::backlog_particles() const
  {
    if (spec_.rate_kind == InsertionSpec::RateKind::particles)
      return backlog_;
    return backlog_ / (density_ * sphere_volume(min_radius(spec_.size) * scale_));
  }

  Pour::State Pour::state() const
  {
    return {batch_index_, backlog_, n_inserted_, next_radius_};
  }

  void Pour::set_state(const State &s)
  {
    batch_index_ = s.batch_index;
    backlog_ = s.backlog;
    n_inserted_ = s.n_inserted;
    next_radius_ = s.next_radius;
  }
} // namespace app
