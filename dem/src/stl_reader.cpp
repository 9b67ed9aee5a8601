#include <dem/core/error.h>
#include <dem/walls/stl_reader.h>

#include <algorithm>
#include <bit>
#include <cctype>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string_view>
#include <vector>

namespace dem
{
  namespace
  {
    /// Little-endian 32-bit word at p (STL is little-endian whatever the host).
    std::uint32_t read_u32(const char *p)
    {
      std::uint32_t v;
      std::memcpy(&v, p, 4);
      if constexpr (std::endian::native == std::endian::big)
        v = ((v & 0xffu) << 24) | ((v & 0xff00u) << 8) | ((v >> 8) & 0xff00u) | (v >> 24);
      return v;
    }

    float read_f32(const char *p) { return std::bit_cast<float>(read_u32(p)); }

    bool is_space(const char c)
    {
      return c == ' ' || c == '\t' || c == '\n' || c == '\r' || c == '\f' || c == '\v';
    }

    bool iequal(const std::string_view a, const std::string_view b)
    {
      if (a.size() != b.size())
        return false;
      for (std::size_t i = 0; i < a.size(); ++i)
        if (std::tolower(static_cast<unsigned char>(a[i])) !=
            std::tolower(static_cast<unsigned char>(b[i])))
          return false;
      return true;
    }

    /// Text files have no NUL and no control characters but white space.
    bool looks_like_text(const std::string &data)
    {
      const std::size_t n = std::min<std::size_t>(data.size(), 4096);
      for (std::size_t i = 0; i < n; ++i)
        {
          const unsigned char c = static_cast<unsigned char>(data[i]);
          if (c == 0 || (c < 32 && !is_space(static_cast<char>(c))))
            return false;
        }
      return true;
    }

    std::string file_name_stem(const std::string &path)
    {
      const std::size_t slash = path.find_last_of("/\\");
      std::string stem = slash == std::string::npos ? path : path.substr(slash + 1);
      const std::size_t dot = stem.find_last_of('.');
      if (dot != std::string::npos && dot > 0)
        stem.resize(dot);
      return stem;
    }

    void read_binary(const std::string &path, const std::string &data, MeshWall &wall)
    {
      const std::uint32_t n = read_u32(data.data() + 80);
      wall.node_position.reserve(3 * std::size_t(n));
      wall.faces.reserve(n);
      for (std::uint32_t t = 0; t < n; ++t)
        {
          const char *p = data.data() + 84 + 50 * std::size_t(t) + 12; // after the normal
          MeshFace face;
          face.n_nodes = 3;
          face.id = t;
          for (unsigned int k = 0; k < 3; ++k)
            {
              const Vec3 x(read_f32(p + 12 * k), read_f32(p + 12 * k + 4),
                           read_f32(p + 12 * k + 8));
              if (!x.allFinite())
                throw InvalidParameter(path, "binary STL, triangle " + std::to_string(t) +
                                               ": non-finite vertex coordinate");
              face.nodes[k] = static_cast<std::uint32_t>(wall.node_position.size());
              wall.node_position.push_back(x);
            }
          wall.faces.push_back(face);
        }
    }

    /// Streaming tokenizer of an ASCII STL file: the current token and its line.
    class Lexer
    {
    public:
      explicit Lexer(const std::string &data) : data_(data) { advance(); }

      bool done() const { return token_.empty(); }
      std::string_view token() const { return token_; }
      std::size_t line() const { return token_line_; }

      void advance()
      {
        while (i_ < data_.size() && is_space(data_[i_]))
          if (data_[i_++] == '\n')
            ++line_;
        const std::size_t start = i_;
        while (i_ < data_.size() && !is_space(data_[i_]))
          ++i_;
        token_ = std::string_view(data_).substr(start, i_ - start);
        token_line_ = line_;
      }

      /// The rest of the current token's line after the token (trimmed), moving past it.
      std::string rest_of_line()
      {
        const std::size_t start = i_;
        while (i_ < data_.size() && data_[i_] != '\n')
          ++i_;
        std::string_view rest = std::string_view(data_).substr(start, i_ - start);
        while (!rest.empty() && is_space(rest.front()))
          rest.remove_prefix(1);
        while (!rest.empty() && is_space(rest.back()))
          rest.remove_suffix(1);
        advance();
        return std::string(rest);
      }

    private:
      const std::string &data_;
      std::size_t i_ = 0, line_ = 1, token_line_ = 1;
      std::string_view token_;
    };

    void read_ascii(const std::string &path, const std::string &data, MeshWall &wall)
    {
      Lexer lex(data);
      auto where = [&]() { return path + ":" + std::to_string(lex.line()); };
      auto fail = [&](const std::string &expected) {
        if (!lex.done())
          throw InvalidParameter(where(), "ASCII STL syntax error: expected " + expected +
                                            ", found '" + std::string(lex.token()) + "'");
        throw InvalidParameter(where(), "ASCII STL: unexpected end of file, expected " + expected);
      };
      auto is = [&](const char *keyword) { return !lex.done() && iequal(lex.token(), keyword); };
      auto expect = [&](const char *keyword) {
        if (!is(keyword))
          fail(std::string("'") + keyword + "'");
        lex.advance();
      };
      auto number = [&](const char *what) {
        if (lex.done())
          fail(what);
        std::string_view t = lex.token();
        if (!t.empty() && t.front() == '+')
          t.remove_prefix(1);
        double v = 0.0;
        const auto [end, ec] = std::from_chars(t.data(), t.data() + t.size(), v);
        if (ec != std::errc() || end != t.data() + t.size() || !std::isfinite(v))
          fail(std::string(what) + " (a finite number)");
        lex.advance();
        return v;
      };

      bool any_solid = false;
      while (!lex.done())
        {
          if (!is("solid"))
            fail("'solid'");
          const std::string name = lex.rest_of_line(); // the name runs to the end of its line
          if (!any_solid)
            wall.name = name;
          any_solid = true;
          while (!lex.done() && !is("endsolid"))
            {
              if (!is("facet"))
                fail("'facet' or 'endsolid'");
              const std::size_t facet_line = lex.line();
              lex.advance();
              if (is("normal"))
                {
                  lex.advance();
                  for (unsigned int k = 0; k < 3; ++k)
                    number("a normal component");
                }
              expect("outer");
              expect("loop");
              MeshFace face;
              face.n_nodes = 3;
              face.id = static_cast<std::int64_t>(wall.faces.size());
              for (unsigned int k = 0; k < 3; ++k)
                {
                  expect("vertex");
                  Vec3 x;
                  for (unsigned int c = 0; c < 3; ++c)
                    x[c] = number("a vertex coordinate");
                  face.nodes[k] = static_cast<std::uint32_t>(wall.node_position.size());
                  wall.node_position.push_back(x);
                }
              if (is("vertex"))
                throw InvalidParameter(where(), "ASCII STL: the facet of line " +
                                                  std::to_string(facet_line) +
                                                  " has more than 3 vertices; STL facets are "
                                                  "triangles");
              expect("endloop");
              expect("endfacet");
              wall.faces.push_back(face);
            }
          if (!lex.done())
            lex.rest_of_line(); // endsolid [name]
        }
      if (!any_solid)
        throw InvalidParameter(path, "ASCII STL: empty file");
    }
  } // namespace

  MeshWall read_stl(const std::string &path, const double merge_tolerance)
  {
    require_in_range("STL file '" + path + "': merge tolerance", merge_tolerance, 0.0, 1e300,
                     "0 <= merge tolerance [m]");
    std::string data;
    {
      std::error_code ec;
      if (std::filesystem::is_directory(path, ec))
        throw InvalidParameter(path, "cannot read the STL file: it is a directory");
      std::ifstream in(path, std::ios::binary | std::ios::ate);
      if (!in)
        throw InvalidParameter(path, std::string("cannot open the STL file: ") +
                                       std::strerror(errno));
      const std::streamoff size = in.tellg();
      in.seekg(0);
      if (size < 0 || !in)
        throw InvalidParameter(path, "cannot read the STL file");
      data.resize(static_cast<std::size_t>(size));
      if (!in.read(data.data(), size))
        throw InvalidParameter(path, "cannot read the STL file");
    }
    MeshWall wall;
    const std::size_t size = data.size();
    // binary if the size matches the triangle count exactly: a binary header may well begin
    // with "solid", an ASCII file practically never has this size
    // (or a file that is not text and has trailing bytes after the announced triangles)
    const std::uint64_t binary_size =
      size >= 84 ? 84 + 50 * std::uint64_t(read_u32(data.data() + 80)) : 0;
    const bool binary = size >= 84 && (binary_size == size ||
                                       (binary_size < size && !looks_like_text(data)));
    if (binary)
      read_binary(path, data, wall);
    else
      {
        std::size_t first = 0;
        while (first < size && is_space(data[first]))
          ++first;
        const bool solid = size - first >= 5 && iequal(std::string_view(data).substr(first, 5),
                                                       "solid");
        if (solid && looks_like_text(data))
          read_ascii(path, data, wall);
        else if (size >= 84)
          {
            const std::uint64_t n = read_u32(data.data() + 80);
            throw InvalidParameter(path, "binary STL truncated or corrupt: the header announces " +
                                           std::to_string(n) + " triangles (" +
                                           std::to_string(84 + 50 * n) +
                                           " bytes), the file has " + std::to_string(size) +
                                           " bytes");
          }
        else
          throw InvalidParameter(path, "not an STL file: " + std::to_string(size) +
                                         " bytes, shorter than a binary header (84) and not "
                                         "starting with 'solid'");
      }
    if (wall.name.empty())
      wall.name = file_name_stem(path);
    if (wall.faces.empty())
      throw InvalidParameter(path, "the STL file has no facets");

    merge_coincident_nodes(wall, merge_tolerance);
    // drop facets without area (three collinear nodes): same criterion as MeshWall::validate()
    std::erase_if(wall.faces, [&wall](const MeshFace &f) {
      const Vec3 &a = wall.node_position[f.nodes[0]], &b = wall.node_position[f.nodes[1]],
                 &c = wall.node_position[f.nodes[2]];
      const double longest2 =
        std::max({(b - a).squaredNorm(), (c - b).squaredNorm(), (a - c).squaredNorm()});
      return !((b - a).cross(c - a).norm() > 1e-14 * longest2);
    });
    if (wall.faces.empty())
      throw InvalidParameter(path, "every facet of the STL file is degenerate (no area)");
    wall.validate();
    return wall;
  }
} // namespace dem
