/// @file
/// The conveyor scene file through dealii::ParameterHandler. One table of fields drives the
/// declarations, the reading, the range checks and print_parameters(); ParameterHandler checks
/// the syntax and the types, the table the ranges (open bounds such as E > 0 included), and every
/// message names the file, the line, the entry, the value and the range.

#include "conveyor_parameters.h"

#include <deal.II/base/parameter_handler.h>
#include <deal.II/base/patterns.h>

#include <cmath>
#include <fstream>
#include <functional>
#include <limits>
#include <map>
#include <sstream>

namespace conveyor
{
  namespace
  {
    using dealii::ParameterHandler;
    namespace Patterns = dealii::Patterns;

    constexpr double inf = std::numeric_limits<double>::infinity();

    /// A range lower < x < upper (or ≤ where closed), with its text for messages.
    struct Range
    {
      double lower = -inf, upper = inf;
      bool lower_open = false, upper_open = false;
      bool contains(const double x) const
      {
        return std::isfinite(x) && (lower_open ? x > lower : x >= lower) &&
               (upper_open ? x < upper : x <= upper);
      }
    };

    Range positive() { return {0.0, inf, true, false}; }
    Range non_negative() { return {0.0, inf, false, false}; }
    Range fraction() { return {0.0, 1.0, true, false}; }  // 0 < f <= 1
    Range unit_interval() { return {0.0, 1.0, false, false}; }
    Range anything() { return {}; }

    std::string describe(const std::string &name, const Range &r)
    {
      std::ostringstream s;
      s.precision(6);
      if (std::isfinite(r.lower))
        s << r.lower << (r.lower_open ? " < " : " <= ");
      s << name;
      if (std::isfinite(r.upper))
        s << (r.upper_open ? " < " : " <= ") << r.upper;
      if (!std::isfinite(r.lower) && !std::isfinite(r.upper))
        s << " finite";
      return s.str();
    }

    /// One entry: where it lives, what it means, how it is read and checked.
    struct Field
    {
      std::string section, name, unit, doc;
      std::string default_text;
      dealii::Patterns::PatternBase *pattern; // owned by the table
      Range range;
      /// reads the value text into Parameters; returns the numbers to range-check
      std::function<std::vector<double>(const std::string &)> read;
    };

    std::vector<double> numbers(const std::string &text)
    {
      std::vector<double> v;
      std::string item;
      std::stringstream ss(text);
      while (std::getline(ss, item, ','))
        if (item.find_first_not_of(" \t") != std::string::npos)
          v.push_back(std::stod(item));
      return v;
    }

    std::string text_of(const double x)
    {
      std::ostringstream s;
      s.precision(12);
      s << x;
      return s.str();
    }
    std::string text_of(const dem::Vec3 &x)
    {
      return text_of(x.x()) + ", " + text_of(x.y()) + ", " + text_of(x.z());
    }

    class Table
    {
    public:
      explicit Table(Parameters &p)
      {
        auto num = [&](const std::string &section, const std::string &name, double &target,
                       const std::string &unit, const Range &range, const std::string &doc) {
          fields_.push_back({section, name, unit, doc, text_of(target),
                             keep(std::make_unique<Patterns::Double>()), range,
                             [&target](const std::string &t) {
                               target = std::stod(t);
                               return std::vector<double>{target};
                             }});
        };
        auto count = [&](const std::string &section, const std::string &name,
                         unsigned int &target, const int lo, const int hi, const std::string &doc) {
          fields_.push_back({section, name, "", doc, std::to_string(target),
                             keep(std::make_unique<Patterns::Integer>(lo, hi)),
                             Range{double(lo), double(hi)}, [&target](const std::string &t) {
                               target = static_cast<unsigned int>(std::stoul(t));
                               return std::vector<double>{double(target)};
                             }});
        };
        auto vec = [&](const std::string &section, const std::string &name, dem::Vec3 &target,
                       const std::string &unit, const std::string &doc) {
          fields_.push_back({section, name, unit, doc, text_of(target),
                             keep(std::make_unique<Patterns::List>(Patterns::Double(), 3, 3)),
                             anything(), [&target](const std::string &t) {
                               const std::vector<double> v = numbers(t);
                               target = dem::Vec3(v[0], v[1], v[2]);
                               return v;
                             }});
        };

        Belt &b = p.belt;
        num("Belt", "Length", b.length, "m", positive(), "tail pulley (x = 0) to head pulley");
        num("Belt", "Width", b.width, "m", positive(), "the belt is centred on y = 0");
        num("Belt", "Thickness", b.thickness, "m", positive(), "its top surface is z = 0");
        num("Belt", "Young's modulus", b.youngs_modulus, "Pa", positive(),
            "effective modulus of carcass and covers");
        num("Belt", "Poisson's ratio", b.poisson_ratio, "-", Range{-1.0, 0.5, true, true}, "");
        num("Belt", "Density", b.density, "kg/m^3", positive(), "");
        num("Belt", "Pretension", b.pretension, "N", non_negative(),
            "total belt tension T; initial stress S0_xx = T/(width*thickness)");
        num("Belt", "Speed", b.speed, "m/s", anything(), "belt speed along +x");
        count("Belt", "Cells along length", b.cells_along, 1, 2000, "FE cells along x");
        count("Belt", "Cells across width", b.cells_across, 1, 400,
              "FE cells along y (one through the thickness)");
        count("Belt", "Degree", b.degree, 1, 2, "FE_Q degree");
        num("Belt", "Damping ratio", b.damping_ratio, "-", unit_interval(),
            "of the first span mode, by mass-proportional Rayleigh damping");

        fields_.push_back({"Idlers", "Positions", "m",
                           "x of each carrying idler, inside (0, Length), increasing",
                           "1, 2", keep(std::make_unique<Patterns::List>(Patterns::Double(), 0)),
                           positive(), [&p](const std::string &t) {
                             p.idlers.positions = numbers(t);
                             return p.idlers.positions;
                           }});
        num("Idlers", "Contact width", p.idlers.contact_width, "m", positive(),
            "strip of the bottom face each idler holds in z");

        Feed &f = p.feed;
        vec("Feed", "Inlet centre", f.inlet_centre, "m", "centre of the inlet rectangle");
        num("Feed", "Inlet length", f.inlet_length, "m", positive(), "along x");
        num("Feed", "Inlet width", f.inlet_width, "m", positive(), "along y");
        num("Feed", "Mass rate", f.mass_rate, "kg/s", positive(), "");
        vec("Feed", "Velocity", f.velocity, "m/s", "of the particles leaving the inlet");
        num("Feed", "Start", f.start, "s", positive(),
            "the belt settles under its own weight until then");
        num("Feed", "Stop", f.stop, "s", positive(), "");

        num("Skirts", "Length", p.skirts.length, "m", positive(), "from the tail along x");
        num("Skirts", "Gap", p.skirts.gap, "m", positive(), "between the two boards");
        num("Skirts", "Height", p.skirts.height, "m", positive(), "above the belt");

        Gravel &g = p.gravel;
        num("Gravel", "Grain radius", g.grain_radius, "m", positive(),
            "of the real grains, for the coarse-graining report");
        num("Gravel", "Radius", g.radius, "m", positive(), "mean radius of the coarse spheres");
        num("Gravel", "Radius spread", g.radius_spread, "-", Range{0.0, 1.0, false, true},
            "radii uniform in Radius*(1 +- spread)");
        num("Gravel", "Density", g.density, "kg/m^3", positive(),
            "bulk density of the coarse spheres");
        num("Gravel", "Young's modulus", g.youngs_modulus, "Pa", positive(), "");
        num("Gravel", "Poisson's ratio", g.poisson_ratio, "-", Range{-1.0, 0.5, true, true}, "");

        Contact &c = p.contact;
        num("Contact", "NDAMP", c.ndamp, "-", unit_interval(), "eq. (7)");
        num("Contact", "TDAMP", c.tdamp, "-", unit_interval(), "");
        num("Contact", "FRIC", c.fric, "-", non_negative(), "eq. (8), gravel on gravel");
        num("Contact", "FRICR", c.fricr, "-", non_negative(), "eq. (9)");
        num("Contact", "NORMK", c.normk, "-", positive(), "eq. (5)");
        num("Contact", "SHEARK", c.sheark, "-", fraction(), "K_t = SHEARK K_n");
        num("Contact", "Belt FRIC", c.belt_fric, "-", non_negative(), "gravel on the belt");
        num("Contact", "Skirt FRIC", c.skirt_fric, "-", non_negative(),
            "gravel on the skirts and the back plate");

        Run &r = p.run;
        num("Run", "End time", r.end_time, "s", positive(), "");
        num("Run", "DEM time step fraction", r.dem_time_step_fraction, "-", fraction(),
            "of the DEM critical step");
        num("Run", "Structure time step fraction", r.structure_step_fraction, "-", fraction(),
            "of the belt's stable step");
        num("Run", "Flow section", r.flow_section, "m", positive(),
            "x where the mass flow is counted");
        num("Run", "Outlet depth", r.outlet_depth, "m", positive(),
            "particles this far below the belt are removed");

        fields_.push_back({"Output", "Directory", "", "relative to the working directory",
                           p.output.directory.string(), keep(std::make_unique<Patterns::Anything>()),
                           anything(), [&p](const std::string &t) {
                             p.output.directory = t;
                             return std::vector<double>{};
                           }});
        num("Output", "VTU interval", p.output.vtu_interval, "s", positive(), "");
        num("Output", "CSV interval", p.output.csv_interval, "s", positive(), "");
      }

      void declare(ParameterHandler &prm) const
      {
        std::string current;
        for (const Field &f : fields_)
          {
            if (f.section != current)
              {
                if (!current.empty())
                  prm.leave_subsection();
                prm.enter_subsection(f.section);
                current = f.section;
              }
            std::string doc = f.doc;
            if (!f.unit.empty())
              doc = "[" + f.unit + "] " + doc;
            prm.declare_entry(f.name, f.default_text, *f.pattern, doc);
          }
        if (!current.empty())
          prm.leave_subsection();
      }

      const std::vector<Field> &fields() const { return fields_; }

    private:
      Patterns::PatternBase *keep(std::unique_ptr<Patterns::PatternBase> p)
      {
        patterns_.push_back(std::move(p));
        return patterns_.back().get();
      }
      std::vector<std::unique_ptr<Patterns::PatternBase>> patterns_;
      std::vector<Field> fields_;
    };

    /// Line of every "Section/Entry" set in the file (1-based).
    std::map<std::string, std::size_t> entry_lines(const std::filesystem::path &file)
    {
      std::map<std::string, std::size_t> lines;
      std::ifstream in(file);
      std::vector<std::string> stack;
      std::string line;
      for (std::size_t n = 1; std::getline(in, line); ++n)
        {
          line = line.substr(0, line.find('#'));
          std::istringstream words(line);
          std::string first;
          words >> first;
          auto rest = [&]() {
            std::string r;
            std::getline(words, r);
            const auto a = r.find_first_not_of(" \t"), b = r.find_last_not_of(" \t\r");
            return a == std::string::npos ? std::string() : r.substr(a, b - a + 1);
          };
          if (first == "subsection")
            stack.push_back(rest());
          else if (first == "end" && !stack.empty())
            stack.pop_back();
          else if (first == "set")
            {
              std::string entry = rest();
              entry = entry.substr(0, entry.find('='));
              entry = entry.substr(0, entry.find_last_not_of(" \t") + 1);
              std::string path;
              for (const std::string &s : stack)
                path += s + "/";
              lines[path + entry] = n;
            }
        }
      return lines;
    }
  } // namespace

  Parameters read_parameters(const std::filesystem::path &file)
  {
    if (!std::filesystem::is_regular_file(file))
      throw InputError(file.string() + ": cannot read the scene file (no such file)");
    Parameters p;
    Table table(p);
    ParameterHandler prm;
    table.declare(prm);
    try
      {
        prm.parse_input(file.string()); // an unknown section or entry is an error
      }
    catch (const std::exception &e)
      {
        // ParameterHandler's message names the line, the entry and the pattern; keep that, on
        // one line, without deal.II's stack trace
        std::string what = e.what();
        if (const auto at = what.find("Line <"); at != std::string::npos)
          what = what.substr(at);
        what = what.substr(0, what.find("Stacktrace:"));
        std::string one_line;
        bool space = false;
        for (const char ch : what)
          if (ch == '\n' || ch == ' ' || ch == '\t')
            space = !one_line.empty();
          else
            {
              if (space)
                one_line += ' ';
              one_line += ch;
              space = false;
            }
        throw InputError(file.string() + ": " + one_line);
      }
    const std::map<std::string, std::size_t> lines = entry_lines(file);
    std::string current;
    for (const Field &f : table.fields())
      {
        if (f.section != current)
          {
            if (!current.empty())
              prm.leave_subsection();
            prm.enter_subsection(f.section);
            current = f.section;
          }
        const std::string text = prm.get(f.name);
        const std::string path = f.section + "/" + f.name;
        const auto line = lines.find(path);
        const std::string where =
          file.string() + (line == lines.end() ? "" : ":" + std::to_string(line->second));
        for (const double x : f.read(text))
          if (!f.range.contains(x))
            throw InputError(where + ": " + path + " = " + text + ": out of range; valid: " +
                             describe(f.name, f.range) + (f.unit.empty() ? "" : " [" + f.unit + "]"));
      }
    prm.leave_subsection();

    // consistency between entries
    auto fail = [&](const std::string &path, const std::string &message) {
      const auto line = lines.find(path);
      throw InputError(file.string() +
                       (line == lines.end() ? "" : ":" + std::to_string(line->second)) + ": " +
                       path + ": " + message);
    };
    const std::vector<double> &x = p.idlers.positions;
    for (std::size_t k = 0; k < x.size(); ++k)
      if (x[k] - 0.5 * p.idlers.contact_width <= 0.0 ||
          x[k] + 0.5 * p.idlers.contact_width >= p.belt.length ||
          (k > 0 && x[k] - x[k - 1] <= p.idlers.contact_width))
        fail("Idlers/Positions",
             "idler " + std::to_string(k + 1) + " at x = " + text_of(x[k]) +
               " m: valid: increasing positions, Contact width apart, with their strips inside "
               "0 < x < Belt/Length = " +
               text_of(p.belt.length) + " m");
    if (!(p.feed.stop > p.feed.start))
      fail("Feed/Stop", "must be after Feed/Start = " + text_of(p.feed.start) + " s");
    if (p.feed.inlet_centre.z() - 2.0 * p.gravel.radius <= 0.0)
      fail("Feed/Inlet centre", "z = " + text_of(p.feed.inlet_centre.z()) +
                                  " m: valid: z > 2 x Gravel/Radius above the belt (z = 0)");
    if (std::abs(p.feed.inlet_centre.y()) + 0.5 * p.feed.inlet_width >= 0.5 * p.skirts.gap ||
        p.feed.inlet_centre.x() - 0.5 * p.feed.inlet_length <= 0.0 ||
        p.feed.inlet_centre.x() + 0.5 * p.feed.inlet_length >= p.skirts.length)
      fail("Feed/Inlet centre", "the inlet must lie between the skirts: 0 < x < Skirts/Length, "
                                "|y| < Skirts/Gap/2");
    if (p.skirts.gap >= p.belt.width || p.skirts.length >= p.belt.length)
      fail("Skirts/Gap", "the skirts must stand on the belt: Gap < Belt/Width, Length < "
                         "Belt/Length");
    if (p.run.flow_section >= p.belt.length)
      fail("Run/Flow section", "valid: 0 < x < Belt/Length = " + text_of(p.belt.length) + " m");
    if (p.feed.start >= p.run.end_time)
      fail("Feed/Start", "must be before Run/End time = " + text_of(p.run.end_time) + " s");
    return p;
  }

  void print_parameters(std::ostream &out)
  {
    Parameters p;
    Table table(p);
    ParameterHandler prm;
    table.declare(prm);
    prm.print_parameters(out, ParameterHandler::PRM);
  }
} // namespace conveyor
