/// @file
/// Scene files through dealii::ParameterHandler.
///
/// <h3>Why a pre-scan</h3>
/// ParameterHandler checks every value against its pattern, but its messages do not say which
/// range a value breaks in the user's terms, and for `.json` it gives no line at all. So the file
/// is first scanned into (entry path → line, value) with the same grammar ParameterHandler uses;
/// every value is checked there against the entry's own range (which can be open, e.g. E > 0,
/// where Patterns::Double is always closed) and the error names file, line, entry, value and
/// range. Only then does ParameterHandler parse the file, with patterns that the checked values
/// always satisfy, and the Scene is filled from it. The pre-scan also finds how many numbered
/// sections ("Material 1", "Material 2", ...) the file has, so exactly those are declared and an
/// unknown section or entry is an error, not a silent default.
///
/// <h3>One table per struct</h3>
/// Each entry is declared once, as a Field: name, unit, range, documentation, and the two
/// conversions (value ↔ text). Reading, writing, the pre-scan check and `--print-parameters` all
/// walk the same tables, so they cannot disagree.

#include <app/input_error.h>
#include <app/prm_text.h>
#include <app/scene_file.h>

#include <deal.II/base/parameter_handler.h>
#include <deal.II/base/patterns.h>

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <climits>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <functional>
#include <limits>
#include <map>
#include <memory>
#include <set>
#include <sstream>

namespace app
{
  namespace
  {
    namespace Patterns = dealii::Patterns;
    using dealii::ParameterHandler;

    constexpr double huge = std::numeric_limits<double>::max();

    // ---------------------------------------------------------------- text ↔ values

    std::string trim(const std::string &s)
    {
      const auto b = s.find_first_not_of(" \t\r\n");
      if (b == std::string::npos)
        return {};
      const auto e = s.find_last_not_of(" \t\r\n");
      return s.substr(b, e - b + 1);
    }

    std::vector<std::string> split(const std::string &s, const char separator)
    {
      std::vector<std::string> parts;
      std::string current;
      for (const char c : s)
        if (c == separator)
          {
            parts.push_back(trim(current));
            current.clear();
          }
        else
          current += c;
      parts.push_back(trim(current));
      return parts;
    }

    /// The shortest text that reads back to the same double (std::to_chars), so that a written
    /// scene reads back equal and defaults print as 0.1, not 0.10000000000000001.
    std::string format(const double v)
    {
      char b[40];
      const auto r = std::to_chars(b, b + sizeof b, v);
      return std::string(b, r.ptr);
    }
    std::string format(const Vector3 &v)
    {
      return format(v.x) + ", " + format(v.y) + ", " + format(v.z);
    }

    /// A finite number taking the whole text.
    bool parse(const std::string &text, double &v)
    {
      const std::string t = trim(text);
      if (t.empty())
        return false;
      char *end = nullptr;
      errno = 0;
      v = std::strtod(t.c_str(), &end);
      return end == t.c_str() + t.size() && errno == 0 && std::isfinite(v);
    }

    bool parse(const std::string &text, long long &v)
    {
      const std::string t = trim(text);
      const auto r = std::from_chars(t.data(), t.data() + t.size(), v);
      return !t.empty() && r.ec == std::errc() && r.ptr == t.data() + t.size();
    }

    bool parse(const std::string &text, Vector3 &v)
    {
      const auto parts = split(text, ',');
      return parts.size() == 3 && parse(parts[0], v.x) && parse(parts[1], v.y) &&
             parse(parts[2], v.z);
    }

    // ---------------------------------------------------------------- fields

    /// One entry of a section, bound to a member of T.
    template <class T> struct Field
    {
      std::string subsection; ///< "" or a nested subsection ("Coupling", "Size distribution")
      std::string name;
      std::string documentation; ///< with unit and valid range
      std::string range;         ///< valid range, for messages
      std::function<std::unique_ptr<Patterns::PatternBase>()> pattern;
      std::function<std::string(const T &)> get;
      /// Sets the member from text; returns "" or what is wrong.
      std::function<std::string(T &, const std::string &)> set;

      std::string path() const { return subsection.empty() ? name : subsection + "/" + name; }
    };

    /// An interval for a real entry; open ends exclude the bound.
    struct Bounds
    {
      double lo = -huge, hi = huge;
      bool lo_open = false, hi_open = false;
    };
    constexpr Bounds any{};
    constexpr Bounds positive{0.0, huge, true, false};
    constexpr Bounds non_negative{0.0, huge, false, false};
    constexpr Bounds unit_interval{0.0, 1.0, false, false};

    std::string range_text(const std::string &name, const Bounds &b)
    {
      const bool has_lo = b.lo > -huge, has_hi = b.hi < huge;
      if (!has_lo && !has_hi)
        return "any finite number";
      std::string r;
      if (has_lo)
        r += format(b.lo) + (b.lo_open ? " < " : " <= ");
      r += name;
      if (has_hi)
        r += (b.hi_open ? " < " : " <= ") + format(b.hi);
      return r;
    }

    std::string document(const std::string &doc, const std::string &unit, const std::string &range)
    {
      std::string d = doc;
      if (!unit.empty())
        d += " [" + unit + "]";
      d += ". Valid: " + range + ".";
      return d;
    }

    /// The member an accessor returns, for const and non-const T alike.
    template <class T, class Access> auto &member(const T &t, Access access)
    {
      return access(const_cast<T &>(t));
    }

    template <class T, class Access>
    Field<T> real(const std::string &sub, const std::string &name, Access access, const Bounds b,
                  const std::string &unit, const std::string &doc)
    {
      const std::string range = range_text(name, b);
      return {sub,
              name,
              document(doc, unit, range),
              range,
              [b] { return std::make_unique<Patterns::Double>(b.lo, b.hi); },
              [access](const T &t) { return format(member(t, access)); },
              [access, b](T &t, const std::string &text) -> std::string {
                double v;
                if (!parse(text, v))
                  return "not a finite number";
                if (v < b.lo || v > b.hi || (b.lo_open && v == b.lo) || (b.hi_open && v == b.hi))
                  return "out of range";
                access(t) = v;
                return {};
              }};
    }

    template <class T, class Access>
    Field<T> integer(const std::string &sub, const std::string &name, Access access,
                     const long long lo, const long long hi, const std::string &doc)
    {
      const std::string range = std::to_string(lo) + " <= " + name +
                                (hi < LLONG_MAX ? " <= " + std::to_string(hi) : std::string());
      return {sub,
              name,
              document(doc, "", range + ", an integer"),
              range + ", an integer",
              [lo, hi] {
                return std::make_unique<Patterns::Integer>(
                    static_cast<int>(std::clamp<long long>(lo, INT_MIN, INT_MAX)),
                    static_cast<int>(std::clamp<long long>(hi, INT_MIN, INT_MAX)));
              },
              [access](const T &t) { return std::to_string(member(t, access)); },
              [access, lo, hi](T &t, const std::string &text) -> std::string {
                long long v;
                if (!parse(text, v))
                  return "not an integer";
                if (v < lo || v > hi)
                  return "out of range";
                access(t) = static_cast<std::remove_reference_t<decltype(access(t))>>(v);
                return {};
              }};
    }

    template <class T, class Access>
    Field<T> vector(const std::string &sub, const std::string &name, Access access,
                    const std::string &unit, const std::string &doc, const bool nonzero = false)
    {
      const std::string range =
          nonzero ? "three finite numbers x, y, z, not all zero" : "three finite numbers x, y, z";
      return {sub,
              name,
              document(doc, unit, range),
              range,
              [] { return std::make_unique<Patterns::List>(Patterns::Anything(), 3, 3, ","); },
              [access](const T &t) { return format(member(t, access)); },
              [access, nonzero](T &t, const std::string &text) -> std::string {
                Vector3 v;
                if (!parse(text, v))
                  return "not a vector of three finite numbers separated by commas";
                if (nonzero && v.x == 0 && v.y == 0 && v.z == 0)
                  return "a zero vector has no direction";
                access(t) = v;
                return {};
              }};
    }

    template <class T, class Access>
    Field<T> text(const std::string &sub, const std::string &name, Access access,
                  const std::string &doc, const bool required = false)
    {
      const std::string range = required ? "a non-empty text" : "any text";
      return {sub,
              name,
              document(doc, "", range),
              range,
              [] { return std::make_unique<Patterns::Anything>(); },
              [access](const T &t) { return member(t, access); },
              [access, required](T &t, const std::string &value) -> std::string {
                if (required && trim(value).empty())
                  return "must not be empty";
                access(t) = trim(value);
                return {};
              }};
    }

    template <class E> using Choices = std::vector<std::pair<std::string, E>>;

    template <class T, class E, class Access>
    Field<T> choice(const std::string &sub, const std::string &name, Access access,
                    const Choices<E> &choices, const std::string &doc)
    {
      std::string options;
      for (const auto &[word, value] : choices)
        options += (options.empty() ? "" : "|") + word;
      return {sub,
              name,
              document(doc, "", "one of " + options),
              "one of " + options,
              [options] { return std::make_unique<Patterns::Selection>(options); },
              [access, choices](const T &t) {
                for (const auto &[word, value] : choices)
                  if (member(t, access) == value)
                    return word;
                return std::string("?");
              },
              [access, choices](T &t, const std::string &text) -> std::string {
                for (const auto &[word, value] : choices)
                  if (trim(text) == word)
                    {
                      access(t) = value;
                      return {};
                    }
                return "not one of the choices";
              }};
    }

    /// A free-form entry with its own conversions (lists, tables).
    template <class T>
    Field<T> custom(const std::string &sub, const std::string &name, const std::string &range,
                    const std::string &doc, std::function<std::string(const T &)> get,
                    std::function<std::string(T &, const std::string &)> set)
    {
      return {sub,
              name,
              document(doc, "", range),
              range,
              [] { return std::make_unique<Patterns::Anything>(); },
              std::move(get),
              std::move(set)};
    }

    // ---------------------------------------------------------------- the tables

    template <class T, class Access>
    void add_interaction(std::vector<Field<T>> &f, const std::string &sub, Access spec,
                         const std::string &what)
    {
      f.push_back(real<T>(
          sub, "NDAMP", [spec](T & t) -> auto & { return spec(t).ndamp; }, unit_interval, "",
          "Normal damping of " + what +
              ", fraction of critical, eq. (7): D = 2 NDAMP sqrt(m* K_n)"));
      f.push_back(real<T>(
          sub, "TDAMP", [spec](T & t) -> auto & { return spec(t).tdamp; }, unit_interval, "",
          "Tangential damping of " + what + ", fraction of critical"));
      f.push_back(real<T>(
          sub, "FRIC", [spec](T & t) -> auto & { return spec(t).fric; }, non_negative, "",
          "Coulomb friction coefficient of " + what + ", eq. (8); 0 switches friction off"));
      f.push_back(real<T>(
          sub, "FRICR", [spec](T & t) -> auto & { return spec(t).fricr; }, non_negative, "",
          "Rolling friction coefficient of " + what +
              ", eq. (9); 0 switches rolling resistance off"));
      Field<T> normk = real<T>(
          sub, "NORMK", [spec](T & t) -> auto & { return spec(t).normk; }, any, "- or N/m",
          "Normal stiffness of " + what +
              ", eq. (5): > 0 scales K_n = NORMK k1 r1 k2 r2/(k1 r1 + k2 r2) [-]; < 0: K_n = "
              "|NORMK| "
              "[N/m]");
      normk.range = "NORMK != 0";
      normk.documentation = document(
          normk.documentation.substr(0, normk.documentation.find(". Valid")), "", "NORMK != 0");
      normk.set = [spec](T &t, const std::string &value) -> std::string {
        double v;
        if (!parse(value, v))
          return "not a finite number";
        if (v == 0)
          return "out of range";
        spec(t).normk = v;
        return {};
      };
      f.push_back(normk);
      f.push_back(real<T>(
          sub, "SHEARK", [spec](T & t) -> auto & { return spec(t).sheark; },
          Bounds{0.0, 1.0, true, false}, "",
          "Tangential stiffness ratio of " + what + ": K_t = SHEARK K_n"));
      f.push_back(real<T>(
          sub, "Restitution", [spec](T & t) -> auto & { return spec(t).restitution; },
          Bounds{0.0, 1.0, true, false}, "",
          "Normal coefficient of restitution of " + what +
              " (Hertz-Mindlin only; the linear law takes NDAMP)"));
    }

    template <class T, class Access> void add_wall_common(std::vector<Field<T>> &f, Access common)
    {
      f.push_back(text<T>(
          "", "Name", [common](T & t) -> auto & { return common(t).name; },
          "Wall name, for messages and output (empty: the section name)"));
      f.push_back(text<T>(
          "", "Material", [common](T & t) -> auto & { return common(t).material; },
          "Material of the wall (Hertz-Mindlin needs it); empty: rigid"));
      f.push_back(vector<T>(
          "", "Velocity", [common](T & t) -> auto & { return common(t).velocity; }, "m/s",
          "Prescribed translation velocity"));
      f.push_back(vector<T>(
          "", "Angular velocity", [common](T & t) -> auto & { return common(t).angular_velocity; },
          "rad/s", "Prescribed angular velocity about the pivot"));
      f.push_back(vector<T>(
          "", "Pivot", [common](T & t) -> auto & { return common(t).pivot; }, "m",
          "Centre of rotation and of the reported torque"));
      f.push_back(vector<T>(
          "", "Surface velocity", [common](T & t) -> auto & { return common(t).surface_velocity; },
          "m/s", "Conveyor surface velocity (planes only; its tangential part acts)"));
      add_interaction<T>(
          f, "Coupling", [common](T & t) -> auto & { return common(t).coupling; },
          "particle-wall contacts (*DEFINE_DE_TO_SURFACE_COUPLING)");
    }

    std::vector<Field<Scene>> scene_fields()
    {
      using S = Scene;
      std::vector<Field<S>> f;
      f.push_back(text<S>(
          "", "Title", [](S & s) -> auto & { return s.title; }, "Free text describing the scene"));
      f.push_back(vector<S>(
          "", "Gravity", [](S & s) -> auto & { return s.gravity; }, "m/s^2",
          "Body acceleration on every particle"));
      f.push_back(integer<S>(
          "", "Random seed", [](S & s) -> auto & { return s.seed; }, 0, INT_MAX,
          "Seed of the random insertions: the same seed gives the same particles"));

      f.push_back(real<S>(
          "Time", "End time", [](S & s) -> auto & { return s.time.end_time; }, positive, "s",
          "Simulated time at which the run stops"));
      f.push_back(choice<S, TimeSpec::StepKind>(
          "Time", "Time step kind", [](S & s) -> auto & { return s.time.step_kind; },
          {{"critical_fraction", TimeSpec::StepKind::critical_fraction},
           {"absolute", TimeSpec::StepKind::absolute}},
          "How the step is chosen: a fraction of the critical step, or the absolute Time step"));
      f.push_back(real<S>(
          "Time", "Critical fraction", [](S & s) -> auto & { return s.time.fraction; },
          Bounds{0.0, 1.0, true, false}, "",
          "Dt = fraction x the critical step (Time step kind = critical_fraction); above the "
          "accurate range of the measured error map (README, Time step) the run warns with the "
          "measured rebound error, and a fraction that can create energy is refused"));
      f.push_back(choice<S, bool>(
          "Time", "Allow unstable fraction",
          [](S & s) -> auto & { return s.time.allow_unstable_fraction; },
          {{"false", false}, {"true", true}},
          "true: run a Critical fraction (or Time step) that the error map says can create "
          "energy, with a warning, instead of refusing it"));
      f.push_back(real<S>(
          "Time", "Energy drift tolerance",
          [](S & s) -> auto & { return s.time.energy_drift_tolerance; }, positive, "",
          "Energy watchdog: warn once when the energy balance drifts by more than this share "
          "of the energy put in (initial kinetic and elastic, released by gravity, inserted, "
          "wall work)"));
      f.push_back(choice<S, bool>(
          "Time", "Stop on energy drift",
          [](S & s) -> auto & { return s.time.stop_on_energy_drift; },
          {{"false", false}, {"true", true}},
          "true: the energy watchdog ends the run like a blow-up (exit 3, last checkpoint named)"));
      f.push_back(real<S>(
          "Time", "Time step", [](S & s) -> auto & { return s.time.time_step; }, non_negative, "s",
          "Absolute Dt (Time step kind = absolute; must be > 0 then and not above "
          "the critical step)"));
      f.push_back(real<S>(
          "Time", "Verlet skin", [](S & s) -> auto & { return s.time.skin; }, non_negative, "m",
          "Neighbour-list skin; 0: 0.1 x the smallest particle diameter"));
      f.push_back(integer<S>(
          "Time", "Threads", [](S & s) -> auto & { return s.time.n_threads; }, 0, 1024,
          "Threads of the force loop; 0: automatic (results do not depend on it)"));
      f.push_back(real<S>(
          "Time", "Blow-up overlap fraction",
          [](S & s) -> auto & { return s.time.max_overlap_fraction; },
          Bounds{0.0, 1.0, true, true}, "",
          "A contact overlapping more than this fraction of the smaller radius "
          "stops the run as a blow-up (below 1: a sphere never overlaps a two-sided wall by "
          "more than its radius, so at 1 a passage through one could not be detected)"));

      f.push_back(text<S>(
          "Output", "Directory", [](S & s) -> auto & { return s.output.directory; },
          "Where the run writes (relative to the working directory)", true));
      f.push_back(real<S>(
          "Output", "VTU interval", [](S & s) -> auto & { return s.output.vtu_interval; },
          non_negative, "s",
          "Simulated time between PVD/VTU snapshots of particles and walls; 0: none"));
      f.push_back(real<S>(
          "Output", "Diagnostics interval",
          [](S & s) -> auto & { return s.output.diagnostics_interval; }, non_negative, "s",
          "Simulated time between rows of diagnostics.csv; 0: none"));
      f.push_back(real<S>(
          "Output", "Checkpoint interval",
          [](S & s) -> auto & { return s.output.checkpoint_interval; }, non_negative, "s",
          "Simulated time between checkpoints; 0: only at the end and on SIGINT/SIGTERM"));

      f.push_back(choice<S, NormalLaw>(
          "Contact", "Normal law", [](S & s) -> auto & { return s.contact.normal; },
          {{"linear_lsdyna", NormalLaw::linear_lsdyna}, {"hertz", NormalLaw::hertz}},
          "Normal force law: LS-DYNA linear eq. (5) or Hertz-Mindlin"));
      f.push_back(choice<S, ForceSign>(
          "Contact", "Force sign", [](S & s) -> auto & { return s.contact.sign; },
          {{"repulsive_only", ForceSign::repulsive_only},
           {"tensile_allowed", ForceSign::tensile_allowed}},
          "Whether spring + dashpot may pull while the spheres separate"));
      f.push_back(choice<S, LeverArmSpec>(
          "Contact", "Lever arm", [](S & s) -> auto & { return s.contact.lever_arm; },
          {{"radius", LeverArmSpec::radius}, {"contact_point", LeverArmSpec::contact_point}},
          "Lever arm of the friction force about each centre: the radius r (eqs. 8-9, "
          "Cundall-Strack) or the contact point (r - d/2 for pairs, r - d against walls)"));
      f.push_back(choice<S, RollingRadiusSpec>(
          "Contact", "Rolling radius", [](S & s) -> auto & { return s.contact.rolling_radius; },
          {{"particle", RollingRadiusSpec::particle}, {"effective", RollingRadiusSpec::effective}},
          "r of eq. (9), M_r = r FRICR F_n: each sphere's own radius (the paper's, LS-DYNA) or "
          "R* = r1 r2/(r1+r2) for both (LIGGGHTS CDT; FRICR_particle = FRICR_effective R*/r)"));
      f.push_back(choice<S, RollingModelSpec>(
          "Contact", "Rolling model", [](S & s) -> auto & { return s.contact.rolling_model; },
          {{"constant_torque", RollingModelSpec::constant_torque},
           {"epsd", RollingModelSpec::epsd}},
          "Rolling resistance where FRICR > 0: the constant torque of eq. (9) (chatters with "
          "amplitude M_r dt/I at rest), or Ai et al.'s (2011) elastic-plastic spring-dashpot, a "
          "spring k_r = k_t r^2 capped at the same M_r = FRICR r F_n (holds a sphere at rest)"));
      f.push_back(real<S>(
          "Contact", "Rolling damping ratio",
          [](S & s) -> auto & { return s.contact.rolling_damping; }, unit_interval, "",
          "EPSD rolling dashpot as a fraction of critical, C_r = ratio 2 sqrt(I_r k_r), acting "
          "below the cap only (Rolling model = epsd; ignored otherwise)"));
      add_interaction<S>(
          f, "Contact", [](S & s) -> auto & { return s.contact.control.particle; },
          "particle pairs (*CONTROL_DISCRETE_ELEMENT)");
      f.push_back(integer<S>(
          "Contact", "CAP", [](S & s) -> auto & { return s.contact.control.cap; }, 0, 1,
          "Capillary force: 0 dry, 1 wet (a pendular liquid bridge at every particle-particle "
          "and particle-wall contact: forms at touch, Rabinovich et al. 2005 force, ruptures at "
          "(1 + CAPANG/2) V^(1/3), Lian et al. 1993; not with mesh walls)"));
      f.push_back(integer<S>(
          "Contact", "MXNSC", [](S & s) -> auto & { return s.contact.control.mxnsc; }, 0, INT_MAX,
          "LS-DYNA's maximum number of neighbours per sphere; read for "
          "completeness, demfem sizes its lists itself"));
      f.push_back(real<S>(
          "Contact", "GAMMA", [](S & s) -> auto & { return s.contact.control.gamma; }, non_negative,
          "N/m", "Liquid surface tension (CAP = 1: GAMMA > 0)"));
      f.push_back(real<S>(
          "Contact", "CAPVOL", [](S & s) -> auto & { return s.contact.control.capvol; },
          non_negative, "",
          "Liquid volume of one bridge over the volume of the smaller sphere of the pair (of "
          "the particle, against a wall): V = CAPVOL 4/3 pi r_min^3 (CAP = 1: 0 < CAPVOL <= 0.1)"));
      f.push_back(real<S>(
          "Contact", "CAPANG", [](S & s) -> auto & { return s.contact.control.capang; },
          Bounds{0.0, 90.0, false, false}, "deg",
          "Contact angle of the liquid (CAP = 1: 0 <= CAPANG < 90)"));

      f.push_back(real<S>(
          "Coarse graining", "Scale factor",
          [](S & s) -> auto & { return s.coarse_graining.scale_factor; }, positive, "",
          "Factor on the radii of generated and listed particles"));
      f.push_back(text<S>(
          "Coarse graining", "Length name",
          [](S & s) -> auto & { return s.coarse_graining.length_name; },
          "Name of the characteristic length D of eq. (4) (e.g. outlet "
          "diameter); empty: no scale number report"));
      f.push_back(real<S>(
          "Coarse graining", "Length", [](S & s) -> auto & { return s.coarse_graining.length; },
          non_negative, "m", "The characteristic length D: S_n = D/r, eq. (4), warned below 10"));
      return f;
    }

    std::vector<Field<MaterialSpec>> material_fields()
    {
      using M = MaterialSpec;
      std::vector<Field<M>> f;
      f.push_back(text<M>(
          "", "Name", [](M & m) -> auto & { return m.name; },
          "Material name, referenced by insertions and walls", true));
      f.push_back(real<M>(
          "", "Young modulus", [](M & m) -> auto & { return m.young_modulus; }, positive, "Pa",
          "E of *MAT_ELASTIC"));
      f.push_back(real<M>(
          "", "Poisson ratio", [](M & m) -> auto & { return m.poisson_ratio; },
          Bounds{-1.0, 0.5, true, true}, "", "nu of *MAT_ELASTIC"));
      f.push_back(real<M>(
          "", "Density", [](M & m) -> auto & { return m.density; }, positive, "kg/m^3",
          "rho of *MAT_ELASTIC"));
      f.push_back(choice<M, MassConvention>(
          "", "Mass convention", [](M & m) -> auto & { return m.mass_convention; },
          {{"density", MassConvention::density}, {"volume", MassConvention::volume}},
          "density: M = 4/3 pi r^3 rho, eq. (2); volume: *ELEMENT_DISCRETE_SPHERE_VOLUME"));
      return f;
    }

    std::vector<Field<PlaneSpec>> plane_fields()
    {
      using P = PlaneSpec;
      std::vector<Field<P>> f;
      add_wall_common<P>(
          f, [](P & p) -> auto & { return p.common; });
      f.push_back(choice<P, P::Kind>(
          "", "Kind", [](P & p) -> auto & { return p.kind; },
          {{"infinite", P::Kind::infinite}, {"rectangle", P::Kind::rectangle}},
          "An infinite plane, or a bounded rectangle"));
      f.push_back(vector<P>(
          "", "Origin", [](P & p) -> auto & { return p.origin; }, "m",
          "A point of the plane; the centre of a rectangle"));
      f.push_back(vector<P>(
          "", "Normal", [](P & p) -> auto & { return p.normal; }, "",
          "Normal pointing to the particles' side", true));
      f.push_back(vector<P>(
          "", "U", [](P & p) -> auto & { return p.u; }, "",
          "Rectangle: first edge direction (its part along the normal is removed)"));
      f.push_back(real<P>(
          "", "Half extent u", [](P & p) -> auto & { return p.half_extent_u; }, non_negative, "m",
          "Rectangle: half length along U (> 0 for a rectangle)"));
      f.push_back(real<P>(
          "", "Half extent v", [](P & p) -> auto & { return p.half_extent_v; }, non_negative, "m",
          "Rectangle: half length along Normal x U (> 0 for a rectangle)"));
      // pressure control (dem::PlaneServo, eq. S1: M dv/dt = p A + F.n - c v)
      f.push_back(real<P>(
          "Servo", "Pressure", [](P & p) -> auto & { return p.servo.pressure; }, non_negative, "Pa",
          "Target pressure p the wall exerts on the particles along its normal (with Mass > 0)"));
      f.push_back(real<P>(
          "Servo", "Mass", [](P & p) -> auto & { return p.servo.mass; }, non_negative, "kg",
          "Servo mass M: the wall moves along its normal as a rigid body under p A minus the "
          "particles' normal force, M dv/dt = p A + F.n - c v; 0: no servo"));
      f.push_back(real<P>(
          "Servo", "Damping", [](P & p) -> auto & { return p.servo.damping; }, non_negative,
          "N s/m", "Viscous damping c of the servo on the wall's normal velocity"));
      f.push_back(real<P>(
          "Servo", "Area", [](P & p) -> auto & { return p.servo.area; }, non_negative, "m^2",
          "Constant loaded area A (> 0 unless Area walls are given)"));
      f.push_back(custom<P>(
          "Servo", "Area walls",
          "empty, or four Plane wall numbers a, b, c, d (1-based, comma-separated)",
          "A from the current cross-section of a box: |(o_a - o_b).n_a| |(o_c - o_d).n_c| of the "
          "origins of two pairs of opposite plane walls (e.g. a side wall of a biaxial specimen "
          "under a moving top wall); empty: the constant Area",
          [](const P &p) {
            std::string s;
            for (const auto a : p.servo.area_walls)
              s += (s.empty() ? "" : ", ") + std::to_string(a);
            return s;
          },
          [](P &p, const std::string &t) -> std::string {
            p.servo.area_walls.clear();
            if (trim(t).empty())
              return {};
            for (const std::string &part : split(t, ','))
              {
                long long a;
                if (!parse(part, a) || a < 1 || a > INT_MAX)
                  return "'" + part + "' is not a Plane wall number >= 1";
                p.servo.area_walls.push_back(static_cast<unsigned int>(a));
              }
            if (p.servo.area_walls.size() != 4)
              return std::to_string(p.servo.area_walls.size()) +
                     " wall numbers, the cross-section needs four";
            return {};
          }));
      f.push_back(real<P>(
          "Servo", "Release time", [](P & p) -> auto & { return p.servo.release_time; },
          non_negative, "s",
          "From this simulated time on the servo lets go and the wall moves at Release velocity "
          "(a biaxial test's top wall: consolidated, then strain-controlled); 0: never. With "
          "Mass = 0 the wall is held still until then, without pressure control (a shear box's "
          "moving half)"));
      f.push_back(vector<P>(
          "Servo", "Release velocity", [](P & p) -> auto & { return p.servo.release_velocity; },
          "m/s", "Prescribed wall velocity after the Release time"));
      f.push_back(real<P>(
          "Servo", "Release ramp", [](P & p) -> auto & { return p.servo.release_ramp; },
          non_negative, "s",
          "Time over which the wall's velocity rises linearly from 0 to Release velocity (a "
          "loading machine's start, no stress wave from a jump); 0: at once"));
      return f;
    }

    std::vector<Field<CylinderSpec>> cylinder_fields()
    {
      using C = CylinderSpec;
      std::vector<Field<C>> f;
      add_wall_common<C>(
          f, [](C & c) -> auto & { return c.common; });
      f.push_back(vector<C>(
          "", "Axis point", [](C & c) -> auto & { return c.axis_point; }, "m",
          "A point of the axis"));
      f.push_back(vector<C>(
          "", "Axis", [](C & c) -> auto & { return c.axis; }, "", "Axis direction", true));
      f.push_back(real<C>(
          "", "Radius", [](C & c) -> auto & { return c.radius; }, positive, "m",
          "Cylinder radius"));
      f.push_back(choice<C, C::Side>(
          "", "Side", [](C & c) -> auto & { return c.side; },
          {{"inside", C::Side::inside}, {"outside", C::Side::outside}},
          "Particles inside (a drum) or outside (a roller)"));
      return f;
    }

    std::vector<Field<MeshWallSpec>> mesh_fields()
    {
      using W = MeshWallSpec;
      std::vector<Field<W>> f;
      add_wall_common<W>(
          f, [](W & w) -> auto & { return w.common; });
      f.push_back(text<W>(
          "", "STL file", [](W & w) -> auto & { return w.stl_file; },
          "STL file (ASCII or binary), relative to the scene file", true));
      f.push_back(real<W>(
          "", "Scale", [](W & w) -> auto & { return w.scale; }, positive, "",
          "Factor on the STL coordinates (1e-3 for a file in mm)"));
      f.push_back(vector<W>(
          "", "Translation", [](W & w) -> auto & { return w.translation; }, "m",
          "Added to the scaled coordinates"));
      f.push_back(real<W>(
          "", "Merge tolerance", [](W & w) -> auto & { return w.merge_tolerance; }, non_negative,
          "m", "Facet vertices closer than this (in metres, after Scale) are one node"));
      return f;
    }

    std::string format_particles(const std::vector<ParticleRecord> &list)
    {
      std::string s;
      for (const ParticleRecord &p : list)
        {
          if (!s.empty())
            s += "; ";
          s += format(p.position.x) + " " + format(p.position.y) + " " + format(p.position.z) +
               " " + format(p.radius) + " " + format(p.velocity.x) + " " + format(p.velocity.y) +
               " " + format(p.velocity.z);
        }
      return s;
    }

    /// The whitespace-separated numbers of `text` into `v`; empty, or the message for the first
    /// word that is not a finite number, starting with `which` ("particle 2: '1e' is not ...").
    std::string parse_numbers(const std::string &text, const std::string &which,
                              std::vector<double> &v)
    {
      v.clear();
      std::istringstream in(text);
      std::string word;
      while (in >> word)
        {
          double x;
          if (!parse(word, x))
            return which + ": '" + word + "' is not a finite number";
          v.push_back(x);
        }
      return {};
    }

    std::string parse_particles(const std::string &text, std::vector<ParticleRecord> &list)
    {
      list.clear();
      if (trim(text).empty())
        return {};
      for (const std::string &row : split(text, ';'))
        {
          std::vector<double> v;
          if (std::string e = parse_numbers(row, "particle " + std::to_string(list.size() + 1), v);
              !e.empty())
            return e;
          if (v.size() != 4 && v.size() != 7)
            return "particle " + std::to_string(list.size() + 1) + " has " +
                   std::to_string(v.size()) + " numbers";
          if (v[3] <= 0)
            return "particle " + std::to_string(list.size() + 1) + " has radius " + format(v[3]) +
                   " (must be > 0)";
          ParticleRecord p;
          p.position = {v[0], v[1], v[2]};
          p.radius = v[3];
          if (v.size() == 7)
            p.velocity = {v[4], v[5], v[6]};
          list.push_back(p);
        }
      return {};
    }

    std::string format_sieve(const std::vector<SieveClass> &table)
    {
      std::string s;
      for (const SieveClass &c : table)
        s += (s.empty() ? "" : "; ") + format(c.min_radius) + " " + format(c.max_radius) + " " +
             format(c.mass_fraction);
      return s;
    }

    std::string parse_sieve(const std::string &text, std::vector<SieveClass> &table)
    {
      table.clear();
      if (trim(text).empty())
        return {};
      for (const std::string &row : split(text, ';'))
        {
          std::istringstream in(row);
          std::string a, b, c, extra;
          SieveClass k;
          const std::string which = "class " + std::to_string(table.size() + 1);
          if (!(in >> a >> b >> c) || (in >> extra) || !parse(a, k.min_radius) ||
              !parse(b, k.max_radius) || !parse(c, k.mass_fraction))
            return which + " is not three numbers 'min_radius max_radius mass_fraction'";
          if (!(k.min_radius > 0 && k.max_radius > k.min_radius && k.mass_fraction > 0))
            return which + " needs 0 < min_radius < max_radius and mass_fraction > 0";
          table.push_back(k);
        }
      return {};
    }

    std::vector<Field<InsertionSpec>> insertion_fields()
    {
      using I = InsertionSpec;
      using D = SizeDistribution;
      std::vector<Field<I>> f;
      f.push_back(text<I>(
          "", "Name", [](I & i) -> auto & { return i.name; },
          "Name, for messages (empty: the section name)"));
      f.push_back(choice<I, I::Kind>(
          "", "Kind", [](I & i) -> auto & { return i.kind; },
          {{"list", I::Kind::list},
           {"csv", I::Kind::csv},
           {"lattice", I::Kind::lattice},
           {"fill_box", I::Kind::fill_box},
           {"fill_cylinder", I::Kind::fill_cylinder},
           {"pour", I::Kind::pour}},
          "How particles are inserted: an inline list, a CSV file, a lattice, a random "
          "non-overlapping fill of a box or a cylinder, or a pour from an inlet during the run"));
      f.push_back(text<I>(
          "", "Material", [](I & i) -> auto & { return i.material; },
          "Material name of the inserted particles", true));
      f.push_back(vector<I>(
          "", "Velocity", [](I & i) -> auto & { return i.velocity; }, "m/s",
          "Initial velocity of generated particles (lattice, fills, pour)"));
      f.push_back(custom<I>(
          "", "Particles", "'x y z r [vx vy vz]' rows separated by ';', r > 0",
          "Kind = list: the particles [m, m/s]",
          [](const I &i) { return format_particles(i.particles); },
          [](I &i, const std::string &t) { return parse_particles(t, i.particles); }));
      f.push_back(text<I>(
          "", "CSV file", [](I & i) -> auto & { return i.csv_file; },
          "Kind = csv: rows x,y,z,r[,vx,vy,vz] [m, m/s], relative to the scene "
          "file; a first line that is not numbers is a header"));
      f.push_back(vector<I>(
          "", "Lattice origin", [](I & i) -> auto & { return i.lattice_origin; }, "m",
          "Kind = lattice: centre of the first sphere"));
      f.push_back(vector<I>(
          "", "Lattice spacing", [](I & i) -> auto & { return i.lattice_spacing; }, "m",
          "Kind = lattice: centre distance along x, y, z (each > 0)"));
      f.push_back(custom<I>(
          "", "Lattice counts", "three integers >= 1 separated by commas",
          "Kind = lattice: number of spheres along x, y, z",
          [](const I &i) {
            return std::to_string(i.n_x) + ", " + std::to_string(i.n_y) + ", " +
                   std::to_string(i.n_z);
          },
          [](I &i, const std::string &t) -> std::string {
            const auto parts = split(t, ',');
            long long n[3];
            if (parts.size() != 3 || !parse(parts[0], n[0]) || !parse(parts[1], n[1]) ||
                !parse(parts[2], n[2]))
              return "not three integers";
            for (const long long k : n)
              if (k < 1 || k > 100000)
                return "out of range";
            i.n_x = unsigned(n[0]), i.n_y = unsigned(n[1]), i.n_z = unsigned(n[2]);
            return {};
          }));
      f.push_back(vector<I>(
          "", "Box min", [](I & i) -> auto & { return i.box_min; }, "m",
          "Kind = fill_box: lower corner"));
      f.push_back(vector<I>(
          "", "Box max", [](I & i) -> auto & { return i.box_max; }, "m",
          "Kind = fill_box: upper corner"));
      f.push_back(vector<I>(
          "", "Cylinder base", [](I & i) -> auto & { return i.cylinder_base; }, "m",
          "Kind = fill_cylinder: centre of the base disc"));
      f.push_back(vector<I>(
          "", "Cylinder axis", [](I & i) -> auto & { return i.cylinder_axis; }, "",
          "Kind = fill_cylinder: axis direction", true));
      f.push_back(real<I>(
          "", "Cylinder radius", [](I & i) -> auto & { return i.cylinder_radius; }, non_negative,
          "m", "Kind = fill_cylinder: radius (> 0 then)"));
      f.push_back(real<I>(
          "", "Cylinder height", [](I & i) -> auto & { return i.cylinder_height; }, non_negative,
          "m", "Kind = fill_cylinder: height (> 0 then)"));
      f.push_back(choice<I, I::Target>(
          "", "Target", [](I & i) -> auto & { return i.target; },
          {{"count", I::Target::count}, {"solid_fraction", I::Target::solid_fraction}},
          "Fills: stop at a particle count or a solid fraction"));
      f.push_back(integer<I>(
          "", "Count", [](I & i) -> auto & { return i.count; }, 0, 100000000,
          "Fills with Target = count: number of particles"));
      f.push_back(real<I>(
          "", "Solid fraction", [](I & i) -> auto & { return i.solid_fraction; },
          Bounds{0.0, 0.5, false, false}, "",
          "Fills with Target = solid_fraction: sphere volume / region volume "
          "(random sequential insertion jams near 0.38)"));
      f.push_back(vector<I>(
          "", "Inlet centre", [](I & i) -> auto & { return i.inlet_centre; }, "m",
          "Kind = pour: centre of the inlet rectangle"));
      f.push_back(vector<I>(
          "", "Inlet u", [](I & i) -> auto & { return i.inlet_u; }, "",
          "Kind = pour: first edge direction of the inlet", true));
      f.push_back(vector<I>(
          "", "Inlet v", [](I & i) -> auto & { return i.inlet_v; }, "",
          "Kind = pour: second edge direction of the inlet", true));
      f.push_back(real<I>(
          "", "Inlet half u", [](I & i) -> auto & { return i.inlet_half_u; }, non_negative, "m",
          "Kind = pour: half length along Inlet u (> 0 then)"));
      f.push_back(real<I>(
          "", "Inlet half v", [](I & i) -> auto & { return i.inlet_half_v; }, non_negative, "m",
          "Kind = pour: half length along Inlet v (> 0 then)"));
      f.push_back(choice<I, I::RateKind>(
          "", "Rate kind", [](I & i) -> auto & { return i.rate_kind; },
          {{"particles", I::RateKind::particles}, {"mass", I::RateKind::mass}},
          "Kind = pour: Rate in particles/s or kg/s"));
      f.push_back(real<I>(
          "", "Rate", [](I & i) -> auto & { return i.rate; }, non_negative, "1/s or kg/s",
          "Kind = pour: insertion rate (> 0 then)"));
      f.push_back(real<I>(
          "", "Start time", [](I & i) -> auto & { return i.start_time; }, non_negative, "s",
          "Kind = pour: when the pour starts"));
      f.push_back(real<I>(
          "", "Stop time", [](I & i) -> auto & { return i.stop_time; }, non_negative, "s",
          "Kind = pour: when it stops (> Start time)"));
      f.push_back(real<I>(
          "", "Insertion interval", [](I & i) -> auto & { return i.insertion_interval; },
          non_negative, "s",
          "Kind = pour: time between batches; 0: the time a particle needs to "
          "leave the inlet by one diameter"));
      f.push_back(integer<I>(
          "", "Max particles", [](I & i) -> auto & { return i.max_particles; }, 0, 100000000,
          "Kind = pour: stop after this many; 0: no limit"));

      const std::string sd = "Size distribution";
      f.push_back(choice<I, D::Kind>(
          sd, "Kind", [](I & i) -> auto & { return i.size.kind; },
          {{"fixed", D::Kind::fixed},
           {"uniform", D::Kind::uniform},
           {"normal", D::Kind::normal},
           {"log_normal", D::Kind::log_normal},
           {"sieve", D::Kind::sieve}},
          "Radius distribution; all but fixed are truncated to "
          "[Min radius, Max radius]"));
      f.push_back(real<I>(
          sd, "Radius", [](I & i) -> auto & { return i.size.radius; }, positive, "m",
          "Kind = fixed: the radius"));
      f.push_back(real<I>(
          sd, "Min radius", [](I & i) -> auto & { return i.size.min_radius; }, non_negative, "m",
          "Lower truncation (> 0 unless fixed)"));
      f.push_back(real<I>(
          sd, "Max radius", [](I & i) -> auto & { return i.size.max_radius; }, non_negative, "m",
          "Upper truncation (> Min radius unless fixed)"));
      f.push_back(real<I>(
          sd, "Mean radius", [](I & i) -> auto & { return i.size.mean_radius; }, non_negative, "m",
          "Kind = normal: mean radius"));
      f.push_back(real<I>(
          sd, "Std dev", [](I & i) -> auto & { return i.size.std_dev; }, non_negative, "m",
          "Kind = normal: standard deviation of the radius"));
      f.push_back(real<I>(
          sd, "Median radius", [](I & i) -> auto & { return i.size.median_radius; }, non_negative,
          "m", "Kind = log_normal: median radius exp(mean of ln r)"));
      f.push_back(real<I>(
          sd, "Log std dev", [](I & i) -> auto & { return i.size.log_std_dev; }, non_negative, "",
          "Kind = log_normal: standard deviation of ln r"));
      f.push_back(custom<I>(
          sd, "Sieve table", "'min_radius max_radius mass_fraction' rows separated by ';'",
          "Kind = sieve: radius classes [m] and their mass fractions (summing to 1); radii are "
          "uniform within a class",
          [](const I &i) { return format_sieve(i.size.sieve); },
          [](I &i, const std::string &t) { return parse_sieve(t, i.size.sieve); }));
      return f;
    }

    std::vector<Field<ProbeSpec>> probe_fields()
    {
      using P = ProbeSpec;
      std::vector<Field<P>> f;
      f.push_back(text<P>(
          "", "Name", [](P & p) -> auto & { return p.name; },
          "File stem of the probe's CSV (in the output directory)", true));
      f.push_back(custom<P>(
          "", "Ids", "integers >= 0 separated by commas, at least one",
          "Stable particle ids to record (numbered from 0 in insertion order)",
          [](const P &p) {
            std::string s;
            for (const auto id : p.ids)
              s += (s.empty() ? "" : ", ") + std::to_string(id);
            return s;
          },
          [](P &p, const std::string &t) -> std::string {
            p.ids.clear();
            if (trim(t).empty())
              return {};
            for (const std::string &part : split(t, ','))
              {
                long long id;
                if (!parse(part, id) || id < 0)
                  return "'" + part + "' is not an integer >= 0";
                p.ids.push_back(static_cast<std::uint64_t>(id));
              }
            return {};
          }));
      f.push_back(integer<P>(
          "", "Every n steps", [](P & p) -> auto & { return p.every_n_steps; }, 1, INT_MAX,
          "Steps between two rows"));
      f.insert(
          f.begin() + 1,
          choice<P, P::Kind>(
              "", "Kind", [](P & p) -> auto & { return p.kind; },
              {{"particles", P::Kind::particles},
               {"displacement", P::Kind::displacement},
               {"sag", P::Kind::sag},
               {"mass_flow", P::Kind::mass_flow},
               {"region", P::Kind::region},
               {"surface", P::Kind::surface},
               {"wall", P::Kind::wall}},
              "particles: the state of particles Ids; displacement: a structure's "
              "displacement at Point; sag: its deflection along gravity on the line Point to "
              "End point (mean, largest, smallest); mass_flow: the mass flux through the plane "
              "(Point, Normal), from the particles in a slab of Thickness; region: count and "
              "mass of the particles in the box Point to End point; surface: count and mass "
              "of the particles touching the wall or structure Wall, and the force they "
              "put on it; wall: the origin and velocity of the plane wall Wall and the "
              "force the particles put on it"));
      f.push_back(text<P>(
          "", "Structure", [](P & p) -> auto & { return p.structure; },
          "displacement, sag: the Name of the structure"));
      f.push_back(text<P>(
          "", "Wall", [](P & p) -> auto & { return p.wall; },
          "Kind = surface, wall: the Name of a wall or a structure (a wall without a Name: its "
          "section's, e.g. Plane wall 1); for Kind = wall, of a plane wall"));
      f.push_back(vector<P>(
          "", "Point", [](P & p) -> auto & { return p.point; }, "m",
          "Kind = displacement, sag, mass_flow, region: where (displacement), the line's start "
          "(sag), a point of the plane (mass_flow), a corner of the box (region)"));
      f.push_back(vector<P>(
          "", "End point", [](P & p) -> auto & { return p.end_point; }, "m",
          "Kind = sag, region: the line's end (sag), the opposite corner of the box (region)"));
      f.push_back(vector<P>(
          "", "Normal", [](P & p) -> auto & { return p.normal; }, "",
          "Kind = mass_flow: the plane's normal, the direction counted positive", true));
      f.push_back(real<P>(
          "", "Thickness", [](P & p) -> auto & { return p.thickness; }, non_negative, "m",
          "Kind = mass_flow: slab thickness h of the estimate (1/h) sum m v.n; a few diameters"));
      f.push_back(integer<P>(
          "", "Points", [](P & p) -> auto & { return p.n_points; }, 2, 100000,
          "Kind = sag: points along the line"));
      return f;
    }

    std::vector<Field<OutletSpec>> outlet_fields()
    {
      using O = OutletSpec;
      std::vector<Field<O>> f;
      f.push_back(text<O>(
          "", "Name", [](O & o) -> auto & { return o.name; }, "For messages"));
      f.push_back(vector<O>(
          "", "Point", [](O & o) -> auto & { return o.point; }, "m", "A point of the plane"));
      f.push_back(vector<O>(
          "", "Normal", [](O & o) -> auto & { return o.normal; }, "",
          "Towards the side that is kept; particles whose centre is on the other side are removed",
          true));
      f.push_back(integer<O>(
          "", "Every n steps", [](O & o) -> auto & { return o.every_n_steps; }, 1, INT_MAX,
          "Steps between two checks"));
      return f;
    }

    std::string format_ids(const std::vector<unsigned int> &ids)
    {
      std::string s;
      for (const unsigned int id : ids)
        s += (s.empty() ? "" : ", ") + std::to_string(id);
      return s;
    }

    /// "a, b, c": boundary ids 0 <= id < 256 (deal.II's types::boundary_id).
    std::string parse_ids(const std::string &text, std::vector<unsigned int> &ids)
    {
      ids.clear();
      if (trim(text).empty())
        return {};
      for (const std::string &part : split(text, ','))
        {
          long long id;
          if (!parse(part, id) || id < 0 || id > 254)
            return "'" + trim(part) + "' is not a boundary id 0 ... 254";
          ids.push_back(static_cast<unsigned int>(id));
        }
      return {};
    }

    std::vector<Field<StructureSpec>> structure_fields()
    {
      using T = StructureSpec;
      std::vector<Field<T>> f;
      f.push_back(text<T>(
          "", "Name", [](T & t) -> auto & { return t.name; },
          "Name of the structure: of its mesh wall, its output files <Name>.pvd and its "
          "diagnostics columns", true));
      f.push_back(choice<T, T::Model>(
          "", "Model", [](T & t) -> auto & { return t.model; },
          {{"deformable", T::Model::deformable}, {"rigid", T::Model::rigid}},
          "deformable: the finite-element solid coupled by the staggered scheme; rigid: its "
          "coupled surface as a rigid mesh wall, at rest or in the Rigid motion (with the "
          "surface velocity), the same scene against a rigid wall"));
      f.push_back(choice<T, T::MeshKind>(
          "Mesh", "Kind", [](T & t) -> auto & { return t.mesh_kind; },
          {{"box", T::MeshKind::box}, {"belt", T::MeshKind::belt}, {"file", T::MeshKind::file}},
          "box: Lower, Upper, Cells (boundary ids 0/1 at x = lower/upper, 2/3 at y, 4/5 at z, "
          "material id 0); belt: a flat or troughed conveyor belt along x from x = 0, centred "
          "on y = 0, the top of its centre part at z = 0 (boundary ids 0 tail end, 1 head end, "
          "2/3 the edges at y < 0 / y > 0, 4 bottom, 5 top; under idler station k = 0, 1, ... "
          "of Idler positions the bottom faces get 6 + 3k at its centre roll, 7 + 3k and 8 + 3k "
          "at its wing rolls at y < 0 and y > 0); file: a Gmsh .msh, Abaqus .inp or UCD "
          ".ucd mesh with its own ids"));
      f.push_back(vector<T>(
          "Mesh", "Lower", [](T & t) -> auto & { return t.lower; }, "m",
          "Kind = box: lower corner"));
      f.push_back(vector<T>(
          "Mesh", "Upper", [](T & t) -> auto & { return t.upper; }, "m",
          "Kind = box: upper corner"));
      f.push_back(vector<T>(
          "Mesh", "Shift", [](T & t) -> auto & { return t.mesh_shift; }, "m",
          "Translation of the mesh once built, any Kind (a belt's tail end goes to the shift; "
          "its Idler positions stay measured from the tail end); Patches, probes and walls are "
          "in the scene's coordinates"));
      f.push_back(custom<T>(
          "Mesh", "Cells", "three integers >= 1 separated by commas",
          "Kind = box: cells along x, y, z",
          [](const T &t) {
            return std::to_string(t.n_x) + ", " + std::to_string(t.n_y) + ", " +
                   std::to_string(t.n_z);
          },
          [](T &t, const std::string &text) -> std::string {
            const auto parts = split(text, ',');
            long long n[3];
            if (parts.size() != 3)
              return "not three integers";
            for (int k = 0; k < 3; ++k)
              if (!parse(parts[k], n[k]) || n[k] < 1 || n[k] > 100000)
                return "'" + trim(parts[k]) + "' is not an integer 1 ... 100000";
            t.n_x = unsigned(n[0]), t.n_y = unsigned(n[1]), t.n_z = unsigned(n[2]);
            return {};
          }));
      f.push_back(real<T>(
          "Mesh", "Length", [](T & t) -> auto & { return t.belt_length; }, positive, "m",
          "Kind = belt: length along x, from the tail end (x = 0) to the head end"));
      f.push_back(real<T>(
          "Mesh", "Width", [](T & t) -> auto & { return t.belt_width; }, positive, "m",
          "Kind = belt: developed width across the belt (centre part and both wings)"));
      f.push_back(real<T>(
          "Mesh", "Thickness", [](T & t) -> auto & { return t.belt_thickness; }, positive, "m",
          "Kind = belt: thickness, below the top surface (< Centre width)"));
      f.push_back(real<T>(
          "Mesh", "Trough angle", [](T & t) -> auto & { return t.trough_angle; },
          Bounds{0.0, 45.0, false, false}, "deg",
          "Kind = belt: inclination of the wings (the wing rolls of a three-roll idler set); 0: "
          "a flat belt"));
      f.push_back(real<T>(
          "Mesh", "Centre width", [](T & t) -> auto & { return t.centre_width; }, non_negative,
          "m",
          "Kind = belt: width of the flat centre part (the centre roll), <= Width; the wings are "
          "(Width - Centre width)/2 each; 0: a third of the Width"));
      f.push_back(integer<T>(
          "Mesh", "Cells along", [](T & t) -> auto & { return t.cells_along; }, 1, 100000,
          "Kind = belt: cells along x"));
      f.push_back(integer<T>(
          "Mesh", "Cells across centre", [](T & t) -> auto & { return t.cells_centre; }, 1,
          100000, "Kind = belt: cells across the centre part"));
      f.push_back(integer<T>(
          "Mesh", "Cells across wing", [](T & t) -> auto & { return t.cells_wing; }, 1, 100000,
          "Kind = belt: cells across each wing (one cell through the thickness)"));
      f.push_back(custom<T>(
          "Mesh", "Idler positions",
          "numbers separated by commas, ascending, each inside (0, Length)",
          "Kind = belt: x of each idler station [m]; the bottom faces within Idler contact "
          "length / 2 of station k get boundary id 6 + 3k under its centre roll, 7 + 3k and "
          "8 + 3k under its wing rolls (y < 0, y > 0), to be held with Supports, e.g. "
          "'6-11: roll' for two stations",
          [](const T &t) {
            std::string s;
            for (const double x : t.idler_positions)
              s += (s.empty() ? "" : ", ") + format(x);
            return s;
          },
          [](T &t, const std::string &text) -> std::string {
            t.idler_positions.clear();
            if (trim(text).empty())
              return {};
            for (const std::string &item : split(text, ','))
              {
                double x;
                if (!parse(item, x))
                  return "'" + trim(item) + "' is not a finite number";
                if (!t.idler_positions.empty() && !(x > t.idler_positions.back()))
                  return "'" + trim(item) + "' is not above the station before it";
                t.idler_positions.push_back(x);
              }
            if (t.idler_positions.size() > 83)
              return "more than 83 stations (their boundary ids 6 ... 8 + 3k end at 254)";
            return {};
          }));
      f.push_back(real<T>(
          "Mesh", "Idler contact length",
          [](T & t) -> auto & { return t.idler_contact_length; }, non_negative, "m",
          "Kind = belt: length along x of the belt's underside each idler station holds (at "
          "least one cell length, > 0 with idlers)"));
      f.push_back(text<T>(
          "Mesh", "File", [](T & t) -> auto & { return t.mesh_file; },
          "Kind = file: the mesh file, relative to the scene file"));
      f.push_back(integer<T>(
          "Mesh", "Global refinements", [](T & t) -> auto & { return t.global_refinements; }, 0,
          6, "Times every cell is cut in 8"));
      f.push_back(integer<T>(
          "", "Degree", [](T & t) -> auto & { return t.degree; }, 1, 2,
          "Polynomial degree of the FE_Q elements (Q1 locks in bending: belts need Q2)"));
      f.push_back(choice<T, StructureOperator>(
          "", "Stiffness operator", [](T & t) -> auto & { return t.stiffness_operator; },
          {{"automatic", StructureOperator::automatic},
           {"matrix_free", StructureOperator::matrix_free},
           {"fe_evaluation", StructureOperator::fe_evaluation},
           {"trilinos_matrix", StructureOperator::trilinos_matrix}},
          "How the internal force is applied, all to round-off alike: matrix_free, the batched "
          "kernel (four cells per vector instruction, every law); trilinos_matrix, the stiffness "
          "assembled once (linear law only); fe_evaluation, deal.II's cell loop (slower with "
          "Debian's deal.II, for cross-checks); automatic: matrix_free"));
      f.push_back(real<T>(
          "Material", "Young modulus", [](T & t) -> auto & { return t.young_modulus; },
          non_negative, "Pa", "E of the structure (required, > 0)"));
      f.push_back(real<T>(
          "Material", "Poisson ratio", [](T & t) -> auto & { return t.poisson_ratio; },
          Bounds{-1.0, 0.5, true, true}, "", "nu of the structure"));
      f.push_back(real<T>(
          "Material", "Density", [](T & t) -> auto & { return t.density; }, non_negative,
          "kg/m^3", "rho of the structure (required, > 0)"));
      f.push_back(choice<T, StructureLaw>(
          "Material", "Law", [](T & t) -> auto & { return t.law; },
          {{"linear", StructureLaw::linear},
           {"st_venant_kirchhoff", StructureLaw::st_venant_kirchhoff}},
          "linear: small strain (a rigid rotation strains it); st_venant_kirchhoff: total "
          "Lagrangian, exact under large rotations (belts, and needed for a pretension)"));
      f.push_back(real<T>(
          "Material", "Pretension", [](T & t) -> auto & { return t.pretension; }, non_negative,
          "N",
          "Belt tension T along x, as the initial stress S0_xx = T / (the box's y-z "
          "cross-section, or the belt's: Thickness x (Width + 2 Thickness tan(Trough angle/2))); "
          "box and belt meshes, st_venant_kirchhoff only"));
      f.push_back(custom<T>(
          "Material", "Materials by id",
          "'id: E nu rho' items separated by ';' (ids 1 ... N, each once; E > 0 Pa, "
          "-1 < nu < 0.5, rho > 0 kg/m^3)",
          "The cells of material id 1, 2, ... of a mesh file (id 0 takes the entries above); "
          "each with its Young modulus, Poisson ratio and density, under this Law; a "
          "Pretension stresses the cells of id 0 only",
          [](const T &t) {
            std::string s;
            for (const StructureMaterialSpec &m : t.other_materials)
              s += (s.empty() ? "" : "; ") + std::to_string(m.material_id) + ": " +
                   format(m.young_modulus) + " " + format(m.poisson_ratio) + " " +
                   format(m.density);
            return s;
          },
          [](T &t, const std::string &text) -> std::string {
            t.other_materials.clear();
            if (trim(text).empty())
              return {};
            for (const std::string &item : split(text, ';'))
              {
                const std::string which =
                    "material " + std::to_string(t.other_materials.size() + 1);
                const auto colon = item.find(':');
                if (colon == std::string::npos)
                  return which + " is not 'id: E nu rho'";
                StructureMaterialSpec m;
                long long id;
                if (!parse(item.substr(0, colon), id) || id < 1 || id > 65535)
                  return which + ": '" + trim(item.substr(0, colon)) +
                         "' is not a material id 1 ... 65535 (id 0 is the entries above)";
                m.material_id = unsigned(id);
                for (const StructureMaterialSpec &o : t.other_materials)
                  if (o.material_id == m.material_id)
                    return which + ": material id " + std::to_string(id) + " is listed twice";
                std::vector<double> v;
                if (std::string e = parse_numbers(item.substr(colon + 1), which, v); !e.empty())
                  return e;
                if (v.size() != 3)
                  return which + " has " + std::to_string(v.size()) + " numbers, not 3 (E nu rho)";
                m.young_modulus = v[0];
                m.poisson_ratio = v[1];
                m.density = v[2];
                if (!(m.young_modulus > 0))
                  return which + ": Young modulus " + format(v[0]) + " is not > 0 Pa";
                if (!(m.poisson_ratio > -1 && m.poisson_ratio < 0.5))
                  return which + ": Poisson ratio " + format(v[1]) + " is not in -1 < nu < 0.5";
                if (!(m.density > 0))
                  return which + ": density " + format(v[2]) + " is not > 0 kg/m^3";
                t.other_materials.push_back(m);
              }
            for (unsigned int id = 1; id <= t.other_materials.size(); ++id)
              if (std::none_of(t.other_materials.begin(), t.other_materials.end(),
                               [id](const StructureMaterialSpec &m) { return m.material_id == id; }))
                return "material id " + std::to_string(id) + " is missing: the ids are 1 ... " +
                       std::to_string(t.other_materials.size()) + ", each once";
            return {};
          }));
      f.push_back(real<T>(
          "Damping", "Rayleigh mass", [](T & t) -> auto & { return t.rayleigh_mass; },
          non_negative, "1/s",
          "alpha of C = alpha M + beta K: mode omega gets the damping ratio alpha/(2 omega)"));
      f.push_back(real<T>(
          "Damping", "Rayleigh stiffness", [](T & t) -> auto & { return t.rayleigh_stiffness; },
          non_negative, "s", "beta of C = alpha M + beta K: mode omega gets beta omega / 2"));
      f.push_back(real<T>(
          "Mass scaling", "Added thickness mass",
          [](T & t) -> auto & { return t.added_thickness_mass; }, Bounds{0.0, 1000.0, false, false},
          "",
          "Selective mass scaling of thin structures: beta of M* = M + beta (M - m m^T / S) over "
          "each column of nodes along the Thickness direction, i.e. beta times the mass added to "
          "the motion relative to the column's mean (thickness stretch, transverse shear, rotary "
          "inertia) and none to the mean motion (translation, gravity, span modes). Raises the "
          "stable step of a solid one or a few cells thick by up to sqrt(1 + beta), until the "
          "in-plane modes govern; 0: off. For thin structures only"));
      f.push_back(vector<T>(
          "Mass scaling", "Thickness direction",
          [](T & t) -> auto & { return t.thickness_direction; }, "",
          "The direction through the structure's thickness (nonzero; its length does not "
          "matter); not read with Mesh/Kind = belt, whose columns follow the belt's own "
          "thickness, along the wings' normals too"));
      f.push_back(custom<T>(
          "", "Patches",
          "'id: x0 y0 z0 x1 y1 z1' items separated by ';' (ids 0 ... 254, x0 < x1, ...)",
          "Boundary ids given to the boundary faces whose centre lies in a box (corners "
          "x0 y0 z0, x1 y1 z1 in m), in order after the mesh is made: idler strips, clamps",
          [](const T &t) {
            std::string s;
            for (const PatchSpec &p : t.patches)
              s += (s.empty() ? "" : "; ") + std::to_string(p.boundary_id) + ": " +
                   format(p.lower.x) + " " + format(p.lower.y) + " " + format(p.lower.z) + " " +
                   format(p.upper.x) + " " + format(p.upper.y) + " " + format(p.upper.z);
            return s;
          },
          [](T &t, const std::string &text) -> std::string {
            t.patches.clear();
            if (trim(text).empty())
              return {};
            for (const std::string &item : split(text, ';'))
              {
                const std::string which = "patch " + std::to_string(t.patches.size() + 1);
                const auto colon = item.find(':');
                if (colon == std::string::npos)
                  return which + " is not 'id: x0 y0 z0 x1 y1 z1'";
                PatchSpec p;
                long long id;
                if (!parse(item.substr(0, colon), id) || id < 0 || id > 254)
                  return which + ": '" + trim(item.substr(0, colon)) +
                         "' is not a boundary id 0 ... 254";
                p.boundary_id = unsigned(id);
                std::vector<double> v;
                if (std::string e = parse_numbers(item.substr(colon + 1), which, v); !e.empty())
                  return e;
                if (v.size() != 6)
                  return which + " has " + std::to_string(v.size()) + " coordinates, not 6";
                p.lower = {v[0], v[1], v[2]};
                p.upper = {v[3], v[4], v[5]};
                if (!(p.lower.x < p.upper.x && p.lower.y < p.upper.y && p.lower.z < p.upper.z))
                  return which + " is not a box: needs x0 < x1, y0 < y1, z0 < z1";
                t.patches.push_back(p);
              }
            return {};
          }));
      f.push_back(custom<T>(
          "", "Supports",
          "'id: components' items separated by ';', id a boundary id or a range first-last, "
          "components from x, y, z, or the word roll",
          "Dirichlet conditions: the listed components of the faces of a boundary id are held "
          "fixed, e.g. '0: xyz; 1: xyz; 6: z'; or 'id: roll': idler rolls under those faces, "
          "a compression-only elastic support of Roll stiffness along each face's normal (the "
          "belt rests on them, slides along them and can lift off; inclined wing rolls push "
          "along their own normal)",
          [](const T &t) {
            std::string s;
            for (const SupportSpec &p : t.supports)
              s += (s.empty() ? "" : "; ") + std::to_string(p.boundary_id) + ": " +
                   (p.roll ? "roll" : "") + (p.x ? "x" : "") + (p.y ? "y" : "") +
                   (p.z ? "z" : "");
            return s;
          },
          [](T &t, const std::string &text) -> std::string {
            t.supports.clear();
            if (trim(text).empty())
              return {};
            for (const std::string &item : split(text, ';'))
              {
                const std::string which = "support " + std::to_string(t.supports.size() + 1);
                const auto colon = item.find(':');
                if (colon == std::string::npos)
                  return which + " is not 'id: components'";
                // one id, or a range 'first-last' of them
                const std::string ids = trim(item.substr(0, colon));
                const auto dash = ids.find('-', 1);
                long long first, last;
                if (!parse(ids.substr(0, dash), first) ||
                    (dash != std::string::npos && !parse(ids.substr(dash + 1), last)) ||
                    first < 0 || first > 254)
                  return which + ": '" + ids +
                         "' is not a boundary id 0 ... 254 or a range of them";
                if (dash == std::string::npos)
                  last = first;
                if (last < first || last > 254)
                  return which + ": '" + ids + "' is not a range first-last of ids 0 ... 254";
                SupportSpec p;
                p.boundary_id = unsigned(first);
                p.x = p.y = p.z = false;
                const std::string c = trim(item.substr(colon + 1));
                if (c.empty())
                  return which + " names no component";
                if (c == "roll")
                  p.roll = true;
                else
                  for (const char ch : c)
                    {
                      bool &flag = ch == 'x' ? p.x : ch == 'y' ? p.y : p.z;
                      if (ch != 'x' && ch != 'y' && ch != 'z')
                        return which + ": '" + std::string(1, ch) +
                               "' is not x, y or z (or 'roll' alone)";
                      if (flag)
                        return which + " names '" + std::string(1, ch) + "' twice";
                      flag = true;
                    }
                for (long long id = first; id <= last; ++id)
                  {
                    p.boundary_id = unsigned(id);
                    for (const SupportSpec &q : t.supports)
                      if (q.boundary_id == p.boundary_id)
                        return which + ": boundary id " + std::to_string(id) +
                               " is listed twice";
                    t.supports.push_back(p);
                  }
              }
            return {};
          }));
      f.push_back(real<T>(
          "", "Roll stiffness", [](T & t) -> auto & { return t.roll_stiffness; }, non_negative,
          "Pa/m",
          "k of the 'roll' Supports: their push per area per displacement into them (> 0 with "
          "roll supports). Stiff enough that the press into them (the load per area they carry "
          "over k) is small against the sag, soft enough that sqrt(k / (Density x Thickness)) "
          "stays below the structure's highest mode: the stable step counts them engaged "
          "(demfem check prints it)"));
      f.push_back(custom<T>(
          "", "Prescribed motion",
          "'id kind component = expression' items separated by ';' (id 0 ... 254, kind "
          "displacement or velocity, component x, y or z)",
          "Dirichlet conditions that move: the component of the faces of a boundary id follows "
          "a displacement [m] or a velocity [m/s] given as a function of x, y, z (the reference "
          "position, m) and t (s) in deal.II FunctionParser syntax, e.g. '1: displacement z = "
          "0.002*sin(2*pi*50*t); 1: velocity x = 0.1*t'. A displacement should be 0 at t = 0. "
          "The reaction of the id is written like a support's",
          [](const T &t) {
            std::string s;
            for (const MotionSpec &m : t.motions)
              s += (s.empty() ? "" : "; ") + std::to_string(m.boundary_id) + ": " +
                   (m.kind == MotionSpec::Kind::displacement ? "displacement " : "velocity ") +
                   std::string(1, "xyz"[m.component]) + " = " + m.expression;
            return s;
          },
          [](T &t, const std::string &text) -> std::string {
            t.motions.clear();
            if (trim(text).empty())
              return {};
            for (const std::string &item : split(text, ';'))
              {
                const std::string which = "motion " + std::to_string(t.motions.size() + 1);
                const auto colon = item.find(':'), equals = item.find('=');
                if (colon == std::string::npos || equals == std::string::npos || equals < colon)
                  return which + " is not 'id: kind component = expression'";
                long long id;
                if (!parse(item.substr(0, colon), id) || id < 0 || id > 254)
                  return which + ": '" + trim(item.substr(0, colon)) +
                         "' is not a boundary id 0 ... 254";
                MotionSpec m;
                m.boundary_id = unsigned(id);
                std::istringstream lhs(item.substr(colon + 1, equals - colon - 1));
                std::string kind, component, extra;
                lhs >> kind >> component >> extra;
                if (kind == "displacement")
                  m.kind = MotionSpec::Kind::displacement;
                else if (kind == "velocity")
                  m.kind = MotionSpec::Kind::velocity;
                else
                  return which + ": '" + kind + "' is not displacement or velocity";
                if (component.size() != 1 || std::string("xyz").find(component[0]) == std::string::npos)
                  return which + ": '" + component + "' is not one component x, y or z";
                if (!extra.empty())
                  return which + ": '" + extra + "' after the component";
                m.component = unsigned(std::string("xyz").find(component[0]));
                m.expression = trim(item.substr(equals + 1));
                if (m.expression.empty())
                  return which + " has no expression after '='";
                for (const MotionSpec &q : t.motions)
                  if (q.boundary_id == m.boundary_id && q.component == m.component)
                    return which + ": component " + component + " of boundary id " +
                           std::to_string(id) + " is prescribed twice";
                t.motions.push_back(m);
              }
            return {};
          }));
      f.push_back(custom<T>(
          "", "Coupled boundaries", "boundary ids 0 ... 254 separated by commas, at least one",
          "Boundary ids whose faces form the surface the particles touch",
          [](const T &t) { return format_ids(t.coupled_boundaries); },
          [](T &t, const std::string &text) { return parse_ids(text, t.coupled_boundaries); }));
      f.push_back(vector<T>(
          "Rigid motion", "Velocity", [](T & t) -> auto & { return t.rigid_velocity; }, "m/s",
          "Model = rigid: translation velocity of the rigid surface"));
      f.push_back(vector<T>(
          "Rigid motion", "Angular velocity",
          [](T & t) -> auto & { return t.rigid_angular_velocity; }, "rad/s",
          "Model = rigid: angular velocity of the rigid surface about the Pivot"));
      f.push_back(vector<T>(
          "Rigid motion", "Pivot", [](T & t) -> auto & { return t.rigid_pivot; }, "m",
          "Model = rigid: the centre of rotation at t = 0 (it moves with the Velocity)"));
      f.push_back(vector<T>(
          "", "Surface velocity", [](T & t) -> auto & { return t.surface_velocity; }, "m/s",
          "Conveyor surface velocity of the coupled surface: the contacts see the surface move "
          "at it while the mesh stays in place (its tangential part acts)"));
      f.push_back(text<T>(
          "", "Surface material", [](T & t) -> auto & { return t.material; },
          "The Material (by name) of the coupled surface's contacts under Hertz-Mindlin (E*, "
          "nu); empty: rigid"));
      add_interaction<T>(
          f, "Coupling", [](T & t) -> auto & { return t.coupling; },
          "particle-surface contacts (*DEFINE_DE_TO_SURFACE_COUPLING)");
      f.push_back(real<T>(
          "", "Time step fraction", [](T & t) -> auto & { return t.time_step_fraction; },
          Bounds{0.0, 1.0, true, false}, "",
          "Structure step as a fraction of its stable step (Lanczos estimate)"));
      f.push_back(real<T>(
          "", "Time step", [](T & t) -> auto & { return t.time_step; }, non_negative, "s",
          "Structure step; 0: Time step fraction x its stable step"));
      return f;
    }

    /// A numbered kind of section and where its items live in a Scene.
    template <class T> struct Indexed
    {
      std::string label; ///< "Material" → sections "Material 1", "Material 2", ...
      std::vector<Field<T>> fields;
      std::vector<T> Scene::*items;
    };

    /// Calls f(Indexed<T>&) for each numbered kind.
    template <class F> void for_each_indexed(F &&f)
    {
      static Indexed<MaterialSpec> materials{"Material", material_fields(), &Scene::materials};
      static Indexed<PlaneSpec> planes{"Plane wall", plane_fields(), &Scene::planes};
      static Indexed<CylinderSpec> cylinders{"Cylinder wall", cylinder_fields(), &Scene::cylinders};
      static Indexed<MeshWallSpec> meshes{"Mesh wall", mesh_fields(), &Scene::meshes};
      static Indexed<InsertionSpec> insertions{"Insertion", insertion_fields(), &Scene::insertions};
      static Indexed<ProbeSpec> probes{"Probe", probe_fields(), &Scene::probes};
      static Indexed<OutletSpec> outlets{"Outlet", outlet_fields(), &Scene::outlets};
      static Indexed<StructureSpec> structures{"Structure", structure_fields(),
                                               &Scene::structures};
      f(materials);
      f(planes);
      f(cylinders);
      f(meshes);
      f(insertions);
      f(probes);
      f(outlets);
      f(structures);
    }

    const std::vector<Field<Scene>> &top_fields()
    {
      static const std::vector<Field<Scene>> f = scene_fields();
      return f;
    }

    // ---------------------------------------------------------------- the pre-scan

    using Located = PrmEntry;
    using Prescan = PrmText;

    Prescan prescan_prm(const std::string &text, const std::string &file)
    {
      return scan_prm_text(text, file);
    }

    /// The subset of JSON ParameterHandler reads: nested objects of string, number or literal
    /// values. Tracks lines, which ParameterHandler's JSON reader cannot give.
    class JsonScanner
    {
    public:
      JsonScanner(const std::string &text, const std::string &file) : text_(text), file_(file) {}

      Prescan run()
      {
        skip_space();
        expect('{');
        object("");
        skip_space();
        if (pos_ != text_.size())
          fail("text after the closing '}'");
        return scan_;
      }

    private:
      const std::string &text_;
      const std::string &file_;
      std::size_t pos_ = 0, line_ = 1;
      Prescan scan_;

      [[noreturn]] void fail(const std::string &what) const
      {
        throw InputError(file_, line_, "", "", "JSON syntax error: " + what);
      }
      void skip_space()
      {
        while (pos_ < text_.size() && std::isspace(static_cast<unsigned char>(text_[pos_])))
          {
            if (text_[pos_] == '\n')
              ++line_;
            ++pos_;
          }
      }
      void expect(const char c)
      {
        skip_space();
        if (pos_ >= text_.size() || text_[pos_] != c)
          fail(std::string("expected '") + c + "'" +
               (pos_ < text_.size() ? std::string(", found '") + text_[pos_] + "'"
                                    : ", found the end"));
        ++pos_;
      }
      std::string string()
      {
        expect('"');
        std::string s;
        while (pos_ < text_.size() && text_[pos_] != '"')
          {
            char c = text_[pos_++];
            if (c == '\n')
              fail("line break inside a string");
            if (c == '\\')
              {
                if (pos_ >= text_.size())
                  break;
                const char e = text_[pos_++];
                c = e == 'n' ? '\n' : e == 't' ? '\t' : e;
                if (e == 'u')
                  fail("\\u escapes are not supported");
              }
            s += c;
          }
        if (pos_ >= text_.size())
          fail("unterminated string");
        ++pos_;
        return s;
      }
      void object(const std::string &prefix)
      {
        skip_space();
        if (pos_ < text_.size() && text_[pos_] == '}')
          {
            ++pos_;
            return;
          }
        while (true)
          {
            skip_space();
            const std::size_t key_line = line_;
            const std::string key = string();
            expect(':');
            skip_space();
            const std::string path = prefix.empty() ? key : prefix + "/" + key;
            if (pos_ >= text_.size())
              fail("value missing");
            if (text_[pos_] == '{')
              {
                ++pos_;
                if (scan_.sections.count(path) || scan_.entries.count(path))
                  throw InputError(file_, key_line, path, "", "given a second time", "each once");
                scan_.sections[path] = key_line;
                object(path);
              }
            else
              {
                std::string value;
                if (text_[pos_] == '"')
                  value = string();
                else if (text_[pos_] == '[')
                  fail("arrays are not part of a scene file (write lists as text)");
                else
                  while (pos_ < text_.size() && text_[pos_] != ',' && text_[pos_] != '}' &&
                         !std::isspace(static_cast<unsigned char>(text_[pos_])))
                    value += text_[pos_++];
                if (scan_.entries.count(path) || scan_.sections.count(path))
                  throw InputError(file_, key_line, path, value, "given a second time",
                                   "each entry once");
                scan_.entries[path] = {key_line, value};
              }
            skip_space();
            if (pos_ < text_.size() && text_[pos_] == ',')
              {
                ++pos_;
                continue;
              }
            expect('}');
            return;
          }
      }
    };

    // ---------------------------------------------------------------- declaring and checking

    /// Where every entry of the file lives and what checks it.
    struct Checker
    {
      std::function<std::string(const std::string &)> check; ///< "" or the problem
      std::string range;
      /// The value as the field writes it back after reading it (so "1e-3" and "0.001" are the
      /// same), and the default's; empty functions for top-level fields.
      std::function<std::string(const std::string &)> normalised;
      std::string default_value;
      /// {"normal"} for an entry documented "Kind = normal: ..." (read only with that Kind of
      /// its own subsection; "Kind = sag, region: ..." for several), else empty.
      std::vector<std::string> only_for_kinds;
    };

    /// The Kinds an entry's documentation says it belongs to ("Kind = pour: when it starts" →
    /// {"pour"}, "Kind = sag, region: ..." → {"sag", "region"}), or none for an entry every Kind
    /// reads.
    std::vector<std::string> kinds_of_documentation(const std::string &doc)
    {
      static const std::string prefix = "Kind = ";
      if (!doc.starts_with(prefix))
        return {};
      const std::size_t colon = doc.find(':');
      if (colon == std::string::npos)
        return {};
      std::vector<std::string> kinds;
      for (const std::string &part : split(doc.substr(prefix.size(), colon - prefix.size()), ','))
        {
          const std::string kind = trim(part);
          if (kind.empty() || kind.find_first_of(" |") != std::string::npos)
            return {};
          kinds.push_back(kind);
        }
      return kinds;
    }

    template <class T> void declare(ParameterHandler &prm, const std::vector<Field<T>> &fields)
    {
      const T defaults{};
      std::string current;
      for (const Field<T> &f : fields)
        {
          if (f.subsection != current)
            {
              if (!current.empty())
                prm.leave_subsection();
              if (!f.subsection.empty())
                prm.enter_subsection(f.subsection);
              current = f.subsection;
            }
          prm.declare_entry(f.name, f.get(defaults), *f.pattern(), f.documentation);
        }
      if (!current.empty())
        prm.leave_subsection();
    }

    template <class T>
    void read(ParameterHandler &prm, const std::vector<Field<T>> &fields, T &t,
              const std::string &file, const std::string &prefix)
    {
      for (const Field<T> &f : fields)
        {
          if (!f.subsection.empty())
            prm.enter_subsection(f.subsection);
          const std::string value = prm.get(f.name);
          if (!f.subsection.empty())
            prm.leave_subsection();
          if (const std::string problem = f.set(t, value); !problem.empty())
            throw InputError(file, 0, prefix + f.path(), value, problem, f.range);
        }
    }

    template <class T>
    void write(std::ostream &out, const std::vector<Field<T>> &fields, const T &t,
               const std::string &indent)
    {
      // the Kind of each subsection: an entry documented for another Kind is left out (the
      // reader refuses it when it differs from its default, and the default is what it reads)
      std::map<std::string, std::string> kind_of;
      for (const Field<T> &f : fields)
        if (f.name == "Kind")
          kind_of[f.subsection] = f.get(t);
      std::string current;
      for (const Field<T> &f : fields)
        {
          if (const std::vector<std::string> only = kinds_of_documentation(f.documentation);
              !only.empty() && kind_of.count(f.subsection) &&
              std::find(only.begin(), only.end(), kind_of.at(f.subsection)) == only.end())
            continue;
          if (f.subsection != current)
            {
              if (!current.empty())
                out << indent << "end\n";
              if (!f.subsection.empty())
                out << indent << "subsection " << f.subsection << "\n";
              current = f.subsection;
            }
          const std::string value = f.get(t);
          if (value.find_first_of("#\n\\") != std::string::npos)
            throw std::invalid_argument(
                f.path() + " = '" + value +
                "' cannot be written to a .prm file: '#' starts a comment there, and a line break "
                "or a backslash would split the entry");
          out << indent << (current.empty() ? "" : "  ") << "set " << f.name << " = " << value
              << "\n";
        }
      if (!current.empty())
        out << indent << "end\n";
    }

    /// Semantic checks that span entries, with the line of the entry they blame.
    class Consistency
    {
    public:
      Consistency(const Prescan &scan, const std::string &file) : scan_(scan), file_(file) {}

      [[noreturn]] void fail(const std::string &path, const std::string &value,
                             const std::string &problem, const std::string &range = {}) const
      {
        std::size_t line = 0;
        if (const auto it = scan_.entries.find(path); it != scan_.entries.end())
          line = it->second.line;
        else if (const auto sec = scan_.sections.find(path); sec != scan_.sections.end())
          line = sec->second; // a whole section is at fault
        else
          {
            // not set in the file: blame the section it belongs to
            for (std::string p = path; line == 0 && p.find('/') != std::string::npos;)
              {
                p = p.substr(0, p.rfind('/'));
                if (const auto s = scan_.sections.find(p); s != scan_.sections.end())
                  line = s->second;
              }
          }
        throw InputError(file_, line, path, value, problem, range);
      }

      void run(const Scene &s) const
      {
        std::set<std::string> materials;
        for (std::size_t i = 0; i < s.materials.size(); ++i)
          if (!materials.insert(s.materials[i].name).second)
            fail(section("Material", i) + "/Name", s.materials[i].name,
                 "a second material of this name", "unique names");

        if (s.contact.control.cap == 1)
          {
            const auto &c = s.contact.control;
            if (!(c.gamma > 0.0))
              fail("Contact/GAMMA", format(c.gamma), "CAP = 1 needs a surface tension",
                   "GAMMA > 0 [N/m]");
            if (!(c.capvol > 0.0 && c.capvol <= 0.1))
              fail("Contact/CAPVOL", format(c.capvol),
                   "CAP = 1 needs a bridge volume within the pendular regime of the closed form",
                   "0 < CAPVOL <= 0.1 (bridge volume over the smaller sphere's volume)");
            if (!(c.capang < 90.0))
              fail("Contact/CAPANG", format(c.capang),
                   "a contact angle of 90 degrees gives no capillary force", "0 <= CAPANG < 90");
            if (!s.meshes.empty())
              fail("Contact/CAP", "1",
                   "liquid bridges are not implemented for mesh walls, and this scene has " +
                     std::to_string(s.meshes.size()) + " ([Mesh wall 0] ...)",
                   "CAP = 0 with mesh walls");
          }
        if (s.time.step_kind == TimeSpec::StepKind::absolute && !(s.time.time_step > 0))
          fail("Time/Time step", format(s.time.time_step), "Time step kind = absolute needs a step",
               "Time step > 0");

        auto check_material = [&](const std::string &path, const std::string &name,
                                  const bool required) {
          if ((required || !name.empty()) && !materials.count(name))
            {
              std::string known;
              for (const auto &m : materials)
                known += (known.empty() ? "" : ", ") + m;
              fail(path, name, "no material of this name",
                   known.empty() ? "no materials are defined" : known);
            }
        };
        std::set<std::string> walls;
        auto check_wall = [&](const std::string &sec, const WallCommonSpec &w) {
          check_material(sec + "/Material", w.material, false);
          if (s.contact.normal == NormalLaw::hertz && w.material.empty())
            fail(sec + "/Material", "", "a Hertz-Mindlin wall needs a material (for E* and nu)",
                 "a material name");
          if (!w.name.empty() && !walls.insert(w.name).second)
            fail(sec + "/Name", w.name, "a second wall of this name", "unique names");
        };
        for (std::size_t i = 0; i < s.planes.size(); ++i)
          {
            const PlaneSpec &p = s.planes[i];
            const std::string sec = section("Plane wall", i);
            check_wall(sec, p.common);
            if (p.kind == PlaneSpec::Kind::rectangle)
              {
                if (!(p.half_extent_u > 0))
                  fail(sec + "/Half extent u", format(p.half_extent_u), "a rectangle needs a size",
                       "Half extent u > 0");
                if (!(p.half_extent_v > 0))
                  fail(sec + "/Half extent v", format(p.half_extent_v), "a rectangle needs a size",
                       "Half extent v > 0");
                const double n2 =
                    p.normal.x * p.normal.x + p.normal.y * p.normal.y + p.normal.z * p.normal.z;
                const double un = p.u.x * p.normal.x + p.u.y * p.normal.y + p.u.z * p.normal.z;
                const double u2 = p.u.x * p.u.x + p.u.y * p.u.y + p.u.z * p.u.z;
                if (u2 - un * un / n2 <= 1e-12 * u2)
                  fail(sec + "/U", format(p.u), "parallel to the normal: no edge direction",
                       "a direction not parallel to Normal");
              }
            const ServoSpec &v = p.servo;
            const bool control_set = v.pressure != 0 || v.damping != 0 || v.area != 0 ||
                                     !v.area_walls.empty();
            const bool release_set = v.release_time != 0 ||
                                     !(v.release_velocity == Vector3{}) || v.release_ramp != 0;
            if (control_set && !(v.mass > 0))
              fail(sec + "/Servo/Mass", format(v.mass), "a servo entry is set but no servo mass",
                   "Mass > 0 [kg] (or only the Release entries: a wall held until its release)");
            if (release_set && !(v.mass > 0)) // held still until the release (dem::PlaneServo)
              {
                if (!(v.release_time > 0))
                  fail(sec + "/Servo/Release time", format(v.release_time),
                       "a wall held until its release needs the release time",
                       "Release time > 0 [s] (with Mass = 0: held still until then)");
                if (!(p.common.velocity == Vector3{}) || !(p.common.angular_velocity == Vector3{}))
                  fail(sec + "/Velocity", format(p.common.velocity),
                       "a wall held until its release rests until then",
                       "0, 0, 0 and no Angular velocity (its motion is Servo/Release velocity)");
              }
            if (v.mass > 0)
              {
                if (v.area_walls.empty() && !(v.area > 0))
                  fail(sec + "/Servo/Area", format(v.area), "a servo wall needs its area",
                       "Area > 0 [m^2], or four Area walls");
                if (!v.area_walls.empty() && v.area != 0)
                  fail(sec + "/Servo/Area", format(v.area), "given with Area walls",
                       "Area = 0 when Area walls are given (the area is the cross-section)");
                for (const unsigned a : v.area_walls)
                  if (a > s.planes.size())
                    fail(sec + "/Servo/Area walls", std::to_string(a),
                         "no Plane wall of this number",
                         "1 <= wall <= " + std::to_string(s.planes.size()));
                if (!(p.common.angular_velocity == Vector3{}))
                  fail(sec + "/Angular velocity", format(p.common.angular_velocity),
                       "a servo wall moves along its normal only", "0, 0, 0 with Servo/Mass > 0");
                const double n2 =
                    p.normal.x * p.normal.x + p.normal.y * p.normal.y + p.normal.z * p.normal.z;
                const Vector3 &u = p.common.velocity;
                const double un = u.x * p.normal.x + u.y * p.normal.y + u.z * p.normal.z;
                const double u2 = u.x * u.x + u.y * u.y + u.z * u.z;
                if (u2 - un * un / n2 > 1e-20 * std::max(1.0, u2))
                  fail(sec + "/Velocity", format(u), "a servo wall moves along its normal only",
                       "a velocity along Normal (its initial servo velocity)");
              }
          }
        for (std::size_t i = 0; i < s.cylinders.size(); ++i)
          check_wall(section("Cylinder wall", i), s.cylinders[i].common);
        for (std::size_t i = 0; i < s.meshes.size(); ++i)
          check_wall(section("Mesh wall", i), s.meshes[i].common);

        for (std::size_t i = 0; i < s.insertions.size(); ++i)
          insertion(s.insertions[i], section("Insertion", i), check_material);

        std::set<std::string> probes;
        for (std::size_t i = 0; i < s.probes.size(); ++i)
          {
            const std::string sec = section("Probe", i);
            const ProbeSpec &q = s.probes[i];
            using K = ProbeSpec::Kind;
            if (q.kind == K::particles && q.ids.empty())
              fail(sec + "/Ids", "", "a probe of particles needs particle ids", "at least one id");
            if (q.kind != K::particles && !q.ids.empty())
              fail(sec + "/Ids", "", "only a probe of Kind = particles records particle ids",
                   "no Ids, or Kind = particles");
            if (!probes.insert(q.name).second)
              fail(sec + "/Name", q.name, "a second probe of this name", "unique names");
            if (q.kind == K::displacement || q.kind == K::sag)
              {
                bool known = false;
                std::string names;
                for (const StructureSpec &t : s.structures)
                  {
                    known = known || t.name == q.structure;
                    names += (names.empty() ? "" : ", ") + t.name;
                  }
                if (!known)
                  fail(sec + "/Structure", q.structure, "no structure of this name",
                       names.empty() ? "this scene has no Structure section" : names);
              }
            else if (!q.structure.empty())
              fail(sec + "/Structure", q.structure,
                   "only displacement and sag probes read a structure",
                   "empty, or Kind = displacement or sag");
            if (q.kind == K::surface && q.wall.empty())
              fail(sec + "/Wall", "", "a surface probe needs the wall or structure it watches",
                   "the Name of a wall or structure");
            if (q.kind == K::wall && q.wall.empty())
              fail(sec + "/Wall", "", "a wall probe needs the plane wall it watches",
                   "the Name of a plane wall");
            if (q.kind == K::mass_flow && !(q.thickness > 0))
              fail(sec + "/Thickness", format(q.thickness),
                   "a mass flow probe needs a slab to count particles in", "Thickness > 0 [m]");
            if (q.kind == K::sag && q.point == q.end_point)
              fail(sec + "/End point", format(q.end_point), "the line has no length",
                   "an End point other than Point");
            if (q.kind == K::region &&
                !(q.point.x < q.end_point.x && q.point.y < q.end_point.y &&
                  q.point.z < q.end_point.z))
              fail(sec + "/End point", format(q.end_point),
                   "the region is not a box above Point = " + format(q.point),
                   "End point > Point in x, y and z");
          }

        std::set<std::string> structures;
        for (std::size_t i = 0; i < s.structures.size(); ++i)
          {
            const StructureSpec &t = s.structures[i];
            const std::string sec = section("Structure", i);
            if (!structures.insert(t.name).second || walls.count(t.name))
              fail(sec + "/Name", t.name, "a second wall or structure of this name",
                   "unique names");
            check_material(sec + "/Surface material", t.material, false);
            if (t.model == StructureSpec::Model::deformable)
              for (const auto &[entry, v] :
                   {std::pair<const char *, const Vector3 *>{"Velocity", &t.rigid_velocity},
                    {"Angular velocity", &t.rigid_angular_velocity}})
                if (v->x != 0 || v->y != 0 || v->z != 0)
                  fail(sec + "/Rigid motion/" + entry, format(*v),
                       "a deformable structure moves by its Supports and Prescribed motion",
                       "0, 0, 0, or Model = rigid");
            if (s.contact.normal == NormalLaw::hertz && t.material.empty())
              fail(sec + "/Surface material", "",
                   "a Hertz-Mindlin surface needs a material (for E* and nu)", "a material name");
            if (t.mesh_kind == StructureSpec::MeshKind::file && t.mesh_file.empty())
              fail(sec + "/Mesh/File", "", "Kind = file needs a mesh file",
                   "a .msh, .inp or .ucd file");
            if (t.mesh_kind == StructureSpec::MeshKind::box &&
                !(t.lower.x < t.upper.x && t.lower.y < t.upper.y && t.lower.z < t.upper.z))
              fail(sec + "/Mesh/Upper", format(t.upper),
                   "not above Lower = " + format(t.lower) + ": the box is empty",
                   "Upper > Lower in x, y and z");
            if (!(t.young_modulus > 0))
              fail(sec + "/Material/Young modulus", format(t.young_modulus),
                   "a structure needs a stiffness", "Young modulus > 0 [Pa]");
            if (!(t.density > 0))
              fail(sec + "/Material/Density", format(t.density), "a structure needs a mass",
                   "Density > 0 [kg/m^3]");
            if (t.pretension > 0 && t.law != StructureLaw::st_venant_kirchhoff)
              fail(sec + "/Material/Pretension", format(t.pretension),
                   "under the linear law a constant stress has no geometric stiffness and only "
                   "loads the supports",
                   "Pretension = 0, or Law = st_venant_kirchhoff");
            if (t.stiffness_operator == StructureOperator::trilinos_matrix &&
                (t.law != StructureLaw::linear || t.pretension > 0))
              fail(sec + "/Stiffness operator", "trilinos_matrix",
                   "the assembled matrix is the linear stiffness K0; St. Venant-Kirchhoff's "
                   "stiffness changes with the deformation",
                   "Stiffness operator = automatic, matrix_free or fe_evaluation, or Material/Law "
                   "= linear");
            if (t.pretension > 0 && t.mesh_kind == StructureSpec::MeshKind::file)
              fail(sec + "/Material/Pretension", format(t.pretension),
                   "the tension is turned into a stress over the box's or the belt's "
                   "cross-section, and a mesh file has neither",
                   "Pretension = 0 with Mesh/Kind = file");
            if (t.mesh_kind == StructureSpec::MeshKind::belt)
              {
                const double centre = t.centre_width > 0 ? t.centre_width : t.belt_width / 3;
                if (t.centre_width > t.belt_width)
                  fail(sec + "/Mesh/Centre width", format(t.centre_width),
                       "wider than the belt (Width = " + format(t.belt_width) + ")",
                       "0 < Centre width <= Width, or 0 for a third of it");
                if (!(t.belt_thickness < centre))
                  fail(sec + "/Mesh/Thickness", format(t.belt_thickness),
                       "not below the centre width " + format(centre) + " m: not a belt",
                       "Thickness < Centre width");
                for (const double x : t.idler_positions)
                  if (!(x > 0 && x < t.belt_length))
                    fail(sec + "/Mesh/Idler positions", format(x),
                         "outside the belt (Length = " + format(t.belt_length) + ")",
                         "0 < x < Length");
                if (!t.idler_positions.empty() && !(t.idler_contact_length > 0))
                  fail(sec + "/Mesh/Idler contact length", format(t.idler_contact_length),
                       "idler stations need a strip of the belt's underside to hold",
                       "> 0 [m], at least one cell length along x");
                // the bottom faces' centres lie at (j + ½) dx along x
                const double dx =
                    t.belt_length / (double(t.cells_along) * double(1u << t.global_refinements));
                for (std::size_t k = 0; k < t.idler_positions.size(); ++k)
                  {
                    const double x = t.idler_positions[k], half = 0.5 * t.idler_contact_length;
                    const double j = std::ceil((x - half) / dx - 0.5);
                    if ((j + 0.5) * dx > x + half)
                      fail(sec + "/Mesh/Idler contact length", format(t.idler_contact_length),
                           "the strip of idler station " + std::to_string(k + 1) + " (x = " +
                               format(x) + " m) holds no bottom face centre (they lie every " +
                               format(dx) + " m along x, from " + format(0.5 * dx) + " m)",
                           "Idler contact length >= " + format(dx) +
                               " m (a cell length) holds at least one");
                  }
                if (!(t.thickness_direction == Vector3{0, 0, 1}))
                  fail(sec + "/Mass scaling/Thickness direction", format(t.thickness_direction),
                       "a belt's mass scaling follows its own thickness (the wings' normals "
                       "too): this entry would be ignored",
                       "remove it with Mesh/Kind = belt");
              }
            const bool has_rolls =
                std::any_of(t.supports.begin(), t.supports.end(),
                            [](const SupportSpec &q) { return q.roll; });
            if (has_rolls && !(t.roll_stiffness > 0))
              fail(sec + "/Roll stiffness", format(t.roll_stiffness),
                   "roll Supports need a stiffness", "Roll stiffness > 0 [Pa/m]");
            if (!has_rolls && t.roll_stiffness > 0)
              fail(sec + "/Roll stiffness", format(t.roll_stiffness),
                   "no Supports item is 'roll': it would be ignored",
                   "Roll stiffness = 0, or a support 'id: roll'");
            if (t.coupled_boundaries.empty())
              fail(sec + "/Coupled boundaries", "", "a structure needs a surface to touch",
                   "at least one boundary id");
          }

        for (std::size_t i = 0; i < s.outlets.size(); ++i)
          if (s.outlets[i].name.empty())
            fail(section("Outlet", i) + "/Name", "", "an outlet needs a name", "a non-empty name");
      }

    private:
      const Prescan &scan_;
      const std::string &file_;

      static std::string section(const std::string &label, const std::size_t i)
      {
        return label + " " + std::to_string(i + 1);
      }

      template <class CheckMaterial>
      void insertion(const InsertionSpec &in, const std::string &sec,
                     CheckMaterial &check_material) const
      {
        using K = InsertionSpec::Kind;
        check_material(sec + "/Material", in.material, true);
        switch (in.kind)
          {
          case K::list:
            if (in.particles.empty())
              fail(sec + "/Particles", "", "Kind = list needs particles", "at least one row");
            break;
          case K::csv:
            if (in.csv_file.empty())
              fail(sec + "/CSV file", "", "Kind = csv needs a file", "a file name");
            break;
          case K::lattice:
            if (!(in.lattice_spacing.x > 0 && in.lattice_spacing.y > 0 && in.lattice_spacing.z > 0))
              fail(sec + "/Lattice spacing", format(in.lattice_spacing),
                   "spacings must be positive", "each > 0");
            break;
          case K::fill_box:
            if (!(in.box_min.x < in.box_max.x && in.box_min.y < in.box_max.y &&
                  in.box_min.z < in.box_max.z))
              fail(sec + "/Box max", format(in.box_max),
                   "not above Box min = " + format(in.box_min), "Box max > Box min in x, y and z");
            break;
          case K::fill_cylinder:
            if (!(in.cylinder_radius > 0))
              fail(sec + "/Cylinder radius", format(in.cylinder_radius),
                   "the cylinder needs a size", "Cylinder radius > 0");
            if (!(in.cylinder_height > 0))
              fail(sec + "/Cylinder height", format(in.cylinder_height),
                   "the cylinder needs a size", "Cylinder height > 0");
            break;
          case K::pour:
            if (!(in.inlet_half_u > 0))
              fail(sec + "/Inlet half u", format(in.inlet_half_u), "the inlet needs a size",
                   "Inlet half u > 0");
            if (!(in.inlet_half_v > 0))
              fail(sec + "/Inlet half v", format(in.inlet_half_v), "the inlet needs a size",
                   "Inlet half v > 0");
            if (!(in.rate > 0))
              fail(sec + "/Rate", format(in.rate), "a pour needs a rate", "Rate > 0");
            if (!(in.stop_time > in.start_time))
              fail(sec + "/Stop time", format(in.stop_time),
                   "not after Start time = " + format(in.start_time), "Stop time > Start time");
            {
              const Vector3 &a = in.inlet_u, &b = in.inlet_v;
              const Vector3 c{a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
              if (c.x * c.x + c.y * c.y + c.z * c.z <=
                  1e-12 * (a.x * a.x + a.y * a.y + a.z * a.z) * (b.x * b.x + b.y * b.y + b.z * b.z))
                fail(sec + "/Inlet v", format(b), "parallel to Inlet u: the inlet has no area",
                     "a direction not parallel to Inlet u");
            }
            break;
          }
        if ((in.kind == K::fill_box || in.kind == K::fill_cylinder))
          {
            if (in.target == InsertionSpec::Target::count && in.count == 0)
              fail(sec + "/Count", "0", "Target = count needs a count", "Count >= 1");
            if (in.target == InsertionSpec::Target::solid_fraction && !(in.solid_fraction > 0))
              fail(sec + "/Solid fraction", format(in.solid_fraction),
                   "Target = solid_fraction needs a fraction", "0 < Solid fraction <= 0.5");
          }
        if (in.kind == K::list || in.kind == K::csv)
          return;
        const SizeDistribution &d = in.size;
        const std::string sd = sec + "/Size distribution";
        using D = SizeDistribution::Kind;
        if (d.kind != D::fixed && d.kind != D::sieve)
          {
            if (!(d.min_radius > 0))
              fail(sd + "/Min radius", format(d.min_radius),
                   "a truncated distribution needs bounds", "Min radius > 0");
            if (!(d.max_radius > d.min_radius))
              fail(sd + "/Max radius", format(d.max_radius),
                   "not above Min radius = " + format(d.min_radius), "Max radius > Min radius");
          }
        if (d.kind == D::normal)
          {
            if (!(d.std_dev > 0))
              fail(sd + "/Std dev", format(d.std_dev), "a normal distribution needs a spread",
                   "Std dev > 0");
            if (!(d.mean_radius >= d.min_radius && d.mean_radius <= d.max_radius))
              fail(sd + "/Mean radius", format(d.mean_radius), "outside the truncation bounds",
                   format(d.min_radius) + " <= Mean radius <= " + format(d.max_radius));
          }
        if (d.kind == D::log_normal)
          {
            if (!(d.log_std_dev > 0))
              fail(sd + "/Log std dev", format(d.log_std_dev),
                   "a log-normal distribution needs a spread", "Log std dev > 0");
            if (!(d.median_radius >= d.min_radius && d.median_radius <= d.max_radius))
              fail(sd + "/Median radius", format(d.median_radius), "outside the truncation bounds",
                   format(d.min_radius) + " <= Median radius <= " + format(d.max_radius));
          }
        if (d.kind == D::sieve)
          {
            if (d.sieve.empty())
              fail(sd + "/Sieve table", "", "Kind = sieve needs a table", "at least one class");
            double sum = 0;
            for (const SieveClass &c : d.sieve)
              sum += c.mass_fraction;
            if (std::abs(sum - 1.0) > 1e-6)
              fail(sd + "/Sieve table", format_sieve(d.sieve),
                   "the mass fractions sum to " + format(sum), "a sum of 1 (within 1e-6)");
          }
      }
    };

    /// Number of consecutive sections "label 1", "label 2", ... at the top level; a gap is an
    /// error.
    std::size_t count_sections(const Prescan &scan, const std::string &label,
                               const std::string &file)
    {
      std::set<std::size_t> found;
      for (const auto &[path, line] : scan.sections)
        {
          if (path.find('/') != std::string::npos || path.size() <= label.size() + 1 ||
              path.compare(0, label.size() + 1, label + " ") != 0)
            continue;
          const std::string number = path.substr(label.size() + 1);
          long long n;
          if (!parse(number, n) || n < 1 || number[0] == '0' || number[0] == '+')
            throw InputError(file, line, path, "", "sections of this kind are numbered",
                             "'" + label + " 1', '" + label + " 2', ...");
          found.insert(static_cast<std::size_t>(n));
        }
      if (!found.empty() && *found.rbegin() != found.size())
        {
          std::size_t missing = 1;
          while (found.count(missing))
            ++missing;
          const std::string after = label + " " + std::to_string(*found.rbegin());
          throw InputError(file, scan.sections.at(after), after, "",
                           "'" + label + " " + std::to_string(missing) + "' is missing",
                           "sections numbered 1, 2, ... without gaps");
        }
      return found.size();
    }

    template <class K> struct ItemOf;
    template <class T> struct ItemOf<Indexed<T>>
    {
      using type = T;
    };

    /// Lists the names in `names` for a message, e.g. "Time, Output, Contact".
    std::string join(const std::set<std::string> &names)
    {
      std::string s;
      for (const std::string &n : names)
        s += (s.empty() ? "" : ", ") + n;
      return s;
    }

    std::string parent_of(const std::string &path)
    {
      const auto slash = path.rfind('/');
      return slash == std::string::npos ? std::string() : path.substr(0, slash);
    }
    std::string leaf_of(const std::string &path)
    {
      const auto slash = path.rfind('/');
      return slash == std::string::npos ? path : path.substr(slash + 1);
    }

    /// Reads a scene from text already in memory.
    Scene read_text(const std::string &with_bom, const std::string &file, const bool json,
                    SourceMap *source)
    {
      // a UTF-8 byte-order mark (editors on Windows write one) is skipped, not a syntax error
      const std::string text =
          with_bom.starts_with("\xEF\xBB\xBF") ? with_bom.substr(3) : with_bom;
      const Prescan scan = json ? JsonScanner(text, file).run() : prescan_prm(text, file);
      if (source)
        {
          source->file = file;
          source->lines.clear();
          for (const auto &[path, line] : scan.sections)
            source->lines[path] = line;
          for (const auto &[path, where] : scan.entries)
            source->lines[path] = where.line;
        }

      // The valid sections and entries of this file, each entry with its own check.
      std::map<std::string, Checker> entries;
      std::set<std::string> sections;
      std::set<std::string> top_level_kinds;
      for (const Field<Scene> &f : top_fields())
        {
          entries[f.path()] = {[&f](const std::string &v) {
                                 Scene scratch;
                                 return f.set(scratch, v);
                               },
                               f.range, {}, {}, {}};
          if (!f.subsection.empty())
            {
              sections.insert(f.subsection);
              top_level_kinds.insert(f.subsection);
            }
        }
      std::map<std::string, std::size_t> counts;
      for_each_indexed([&](auto &kind) {
        using T = typename ItemOf<std::remove_cvref_t<decltype(kind)>>::type;
        top_level_kinds.insert(kind.label + " N");
        const std::size_t n = count_sections(scan, kind.label, file);
        counts[kind.label] = n;
        for (std::size_t i = 1; i <= n; ++i)
          {
            const std::string sec = kind.label + " " + std::to_string(i);
            sections.insert(sec);
            for (const Field<T> &f : kind.fields)
              {
                if (!f.subsection.empty())
                  sections.insert(sec + "/" + f.subsection);
                entries[sec + "/" + f.path()] = {[&f](const std::string &v) {
                                                   T scratch{};
                                                   return f.set(scratch, v);
                                                 },
                                                 f.range,
                                                 [&f](const std::string &v) {
                                                   T scratch{};
                                                   f.set(scratch, v);
                                                   return f.get(scratch);
                                                 },
                                                 f.get(T{}), kinds_of_documentation(f.documentation)};
              }
          }
      });

      for (const auto &[path, line] : scan.sections)
        if (!sections.count(path))
          {
            std::set<std::string> siblings;
            const std::string parent = parent_of(path);
            if (parent.empty())
              siblings = top_level_kinds;
            else
              for (const std::string &s : sections)
                if (parent_of(s) == parent)
                  siblings.insert(leaf_of(s));
            throw InputError(file, line, path, "", "unknown section",
                             siblings.empty() ? "no subsections here" : join(siblings));
          }
      for (const auto &[path, where] : scan.entries)
        {
          const auto it = entries.find(path);
          if (it == entries.end())
            {
              std::set<std::string> siblings;
              const std::string parent = parent_of(path);
              for (const auto &[known, checker] : entries)
                if (parent_of(known) == parent)
                  siblings.insert(leaf_of(known));
              throw InputError(file, where.line, path, where.value,
                               parent.empty() ? "unknown entry" : "unknown entry in this section",
                               siblings.empty() ? "no entries here" : join(siblings));
            }
          if (const std::string problem = it->second.check(where.value); !problem.empty())
            throw InputError(file, where.line, path, where.value, problem, it->second.range);
        }
      // An entry of one Kind given a value in a section of another Kind would be ignored without
      // a word (a "Mean radius" under Kind = fixed: the run takes the default Radius). Refused
      // when it differs from its default, so that the full template of --print-parameters,
      // which lists every entry at its default, still reads.
      for (const auto &[path, where] : scan.entries)
        {
          const Checker &entry = entries.at(path);
          const std::vector<std::string> &only = entry.only_for_kinds;
          if (only.empty() || entry.normalised(where.value) == entry.default_value)
            continue;
          const std::string kind_path = parent_of(path).empty() ? "Kind" : parent_of(path) + "/Kind";
          const auto kind_entry = entries.find(kind_path);
          if (kind_entry == entries.end())
            continue;
          const auto given = scan.entries.find(kind_path);
          const std::string kind = given != scan.entries.end()
                                     ? kind_entry->second.normalised(given->second.value)
                                     : kind_entry->second.default_value;
          if (std::find(only.begin(), only.end(), kind) == only.end())
            {
              std::string kinds = only.front(); // "sag", "sag or region", "a, b or c"
              for (std::size_t k = 1; k < only.size(); ++k)
                kinds += (k + 1 == only.size() ? " or " : ", ") + only[k];
              throw InputError(file, where.line, path, where.value,
                               "only Kind = " + kinds + " reads this entry, and " + kind_path +
                                 " is " + kind + " (given" +
                                 (given != scan.entries.end()
                                    ? " on line " + std::to_string(given->second.line)
                                    : std::string(" by default")) +
                                 "): it would be ignored",
                               "remove it, or " + kind_path + " = " + kinds);
            }
        }

      // Every value is valid now: let ParameterHandler read the file.
      ParameterHandler prm;
      declare(prm, top_fields());
      for_each_indexed([&](auto &kind) {
        for (std::size_t i = 1; i <= counts[kind.label]; ++i)
          {
            prm.enter_subsection(kind.label + " " + std::to_string(i));
            declare(prm, kind.fields);
            prm.leave_subsection();
          }
      });
      try
        {
          if (json)
            {
              std::istringstream in(text);
              prm.parse_input_from_json(in, false);
            }
          else
            prm.parse_input_from_string(text, "", false);
        }
      catch (const std::exception &e)
        {
          // The pre-scan accepts only what ParameterHandler accepts; this is a safety net.
          throw InputError(file, 0, "", "",
                           std::string("ParameterHandler refused the file: ") + e.what());
        }

      Scene scene;
      read(prm, top_fields(), scene, file, "");
      for_each_indexed([&](auto &kind) {
        auto &items = scene.*(kind.items);
        items.resize(counts[kind.label]);
        for (std::size_t i = 0; i < items.size(); ++i)
          {
            const std::string sec = kind.label + " " + std::to_string(i + 1);
            prm.enter_subsection(sec);
            read(prm, kind.fields, items[i], file, sec + "/");
            prm.leave_subsection();
          }
      });
      Consistency(scan, file).run(scene);
      return scene;
    }
  } // namespace

  PrmText scan_prm_text(const std::string &text, const std::string &file)
  {
    PrmText scan;
    std::vector<std::pair<std::string, std::size_t>> open; // section, line
    std::istringstream in(text);
    std::string raw;
    std::size_t line_no = 0;
    auto path_of = [&](const std::string &name) {
      std::string p;
      for (const auto &s : open)
        p += s.first + "/";
      return p + name;
    };
    while (std::getline(in, raw))
      {
        ++line_no;
        const std::size_t first_line = line_no;
        std::string line = raw;
        if (const auto hash = line.find('#'); hash != std::string::npos)
          line.erase(hash);
        while (!trim(line).empty() && trim(line).back() == '\\' && std::getline(in, raw))
          {
            ++line_no;
            line = trim(line);
            line.pop_back();
            std::string next = raw;
            if (const auto hash = next.find('#'); hash != std::string::npos)
              next.erase(hash);
            line += ' ';
            line += trim(next);
          }
        line = trim(line);
        if (line.empty())
          continue;
        auto starts = [&](const char *lower, const char *upper) {
          const std::size_t n = std::char_traits<char>::length(lower);
          return line.size() > n &&
                 (line.compare(0, n, lower) == 0 || line.compare(0, n, upper) == 0) &&
                 (line[n] == ' ' || line[n] == '\t');
        };
        if (starts("subsection", "SUBSECTION"))
          {
            const std::string name = trim(line.substr(10));
            const std::string path = path_of(name);
            if (scan.sections.count(path))
              throw InputError(file, first_line, path, "",
                               "section opened a second time (first on line " +
                                   std::to_string(scan.sections[path]) + ")",
                               "each section once");
            scan.sections[path] = first_line;
            open.emplace_back(name, first_line);
          }
        else if (line == "end" || line == "END")
          {
            if (open.empty())
              throw InputError(file, first_line, "", "", "'end' without an open subsection");
            open.pop_back();
          }
        else if (starts("set", "SET"))
          {
            const auto eq = line.find('=');
            if (eq == std::string::npos)
              throw InputError(file, first_line, "", "",
                               "syntax error: '" + line + "' has no '='",
                               "set <entry> = <value>");
            const std::string name = trim(line.substr(3, eq - 3));
            if (name.empty())
              throw InputError(file, first_line, "", "",
                               "syntax error: 'set' without an entry name",
                               "set <entry> = <value>");
            const std::string path = path_of(name);
            if (const auto it = scan.entries.find(path); it != scan.entries.end())
              throw InputError(file, first_line, path, trim(line.substr(eq + 1)),
                               "set a second time (first on line " +
                                   std::to_string(it->second.line) + ")",
                               "each entry once");
            scan.entries[path] = {first_line, trim(line.substr(eq + 1))};
          }
        else
          throw InputError(file, first_line, "", "",
                           "syntax error: '" + line + "' is not a statement",
                           "'set <entry> = <value>', 'subsection <name>', 'end', or a # comment");
      }
    if (!open.empty())
      throw InputError(file, open.back().second, open.back().first, "",
                       "subsection is never closed with 'end'");
    return scan;
  }

  std::size_t SourceMap::line_of(const std::string &path) const
  {
    for (std::string p = path; !p.empty(); p = parent_of(p))
      if (const auto it = lines.find(p); it != lines.end())
        return it->second;
    return 0;
  }

  Scene read_scene_text(const std::string &text, const std::string &name, SourceMap *source)
  {
    const std::filesystem::path p(name);
    return read_text(text, name, p.extension() == ".json", source);
  }

  Scene read_scene_file(const std::filesystem::path &file, SourceMap *source)
  {
    const std::string name = file.string();
    const std::string ext = file.extension().string();
    if (ext != ".prm" && ext != ".json")
      throw InputError(name, 0, "", "",
                       "a scene file must end in .prm or .json (a keyword deck: .k, .key, .dyn)",
                       ".prm, .json");
    std::error_code ec;
    if (!std::filesystem::exists(file, ec))
      throw InputError(name, 0, "", "", "no such file");
    if (std::filesystem::is_directory(file, ec))
      throw InputError(name, 0, "", "", "is a directory, not a scene file");
    std::ifstream in(file, std::ios::binary);
    if (!in)
      throw InputError(name, 0, "", "", "cannot be opened for reading");
    std::ostringstream text;
    text << in.rdbuf();
    return read_text(text.str(), name, ext == ".json", source);
  }

  void write_scene_file(const Scene &scene, std::ostream &out)
  {
    out << "# demfem scene (read with `demfem run <file>.prm`; every entry is documented by\n"
           "# `demfem --print-parameters`).\n";
    write(out, top_fields(), scene, "");
    for_each_indexed([&](auto &kind) {
      const auto &items = scene.*(kind.items);
      for (std::size_t i = 0; i < items.size(); ++i)
        {
          out << "subsection " << kind.label << " " << i + 1 << "\n";
          write(out, kind.fields, items[i], "  ");
          out << "end\n";
        }
    });
  }

  void print_parameters(std::ostream &out)
  {
    ParameterHandler prm;
    declare(prm, top_fields());
    for_each_indexed([&](auto &kind) {
      prm.enter_subsection(kind.label + " 1");
      declare(prm, kind.fields);
      prm.leave_subsection();
    });
    out << "# Every entry of a demfem scene file, with its default, unit and valid range.\n"
           "# Numbered sections (Material, Plane wall, Cylinder wall, Mesh wall, Insertion, "
           "Probe,\n# Outlet, Structure)\n"
           "# may appear any number of times as 'Material 1', 'Material 2', ...; one of each is\n"
           "# shown. Entries left out keep their default.\n";
    prm.print_parameters(out, ParameterHandler::OutputStyle(
                                  ParameterHandler::PRM | ParameterHandler::KeepDeclarationOrder));
  }
} // namespace app
