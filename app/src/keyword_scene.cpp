// The conversion of a read keyword deck into an app::Scene. Each mapping is stated where it is
// made; where LS-DYNA can express something demfem cannot run, the deck is refused with an
// InputError, and where the difference does not change the physics demfem runs, a warning says
// what was not carried over.
#include <app/keyword_deck.h>

#include <dem/system/time_step.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <filesystem>
#include <map>
#include <numbers>
#include <set>
#include <sstream>
#include <string>
#include <utility>

namespace app::keyword
{
  namespace
  {
    /// Relative tolerance for MASS and INERTIA against eq. (2): a 10-column field holds about six
    /// significant digits, so 0.1 % leaves room for rounding while catching a wrong value.
    constexpr double mass_tolerance = 1e-3;

    std::string format_number(const double x)
    {
      std::ostringstream s;
      s.precision(7);
      s << x;
      return s.str();
    }

    Vector3 operator-(const Vector3 &a, const Vector3 &b)
    {
      return {a.x - b.x, a.y - b.y, a.z - b.z};
    }
    Vector3 operator+(const Vector3 &a, const Vector3 &b)
    {
      return {a.x + b.x, a.y + b.y, a.z + b.z};
    }
    Vector3 scaled(const Vector3 &a, const double s)
    {
      return {a.x * s, a.y * s, a.z * s};
    }
    double dot(const Vector3 &a, const Vector3 &b)
    {
      return a.x * b.x + a.y * b.y + a.z * b.z;
    }
    Vector3 cross(const Vector3 &a, const Vector3 &b)
    {
      return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
    }
    double norm(const Vector3 &a)
    {
      return std::sqrt(dot(a, a));
    }

    class SceneBuilder
    {
    public:
      explicit SceneBuilder(const KeywordDeck &deck) : deck_(deck)
      {
        out_.warnings = deck.warnings;
        for (const DeckNode &n : deck.nodes)
          nodes_.emplace(n.id, &n);
        for (const DeckPart &p : deck.parts)
          parts_.emplace(p.id, &p);
        for (const DeckMaterial &m : deck.materials)
          elastic_.emplace(m.id, &m);
        for (const DeckRigidMaterial &m : deck.rigid_materials)
          rigid_.emplace(m.id, &m);
      }

      KeywordImport build()
      {
        Scene &scene = out_.scene;
        scene.title = deck_.title;
        contact();
        spheres();
        walls();
        structure();
        gravity();
        time();
        unused_nodes();
        return std::move(out_);
      }

    private:
      const KeywordDeck &deck_;
      KeywordImport out_;
      std::map<long, const DeckNode *> nodes_;
      std::map<long, const DeckPart *> parts_;
      std::map<long, const DeckMaterial *> elastic_;
      std::map<long, const DeckRigidMaterial *> rigid_;
      std::set<long> sphere_parts_, coupled_sphere_parts_, used_nodes_;

      void warn(const std::size_t line, const std::string &message)
      {
        // line 0: the warning is about the deck as a whole
        out_.warnings.push_back(
            deck_.file + (line > 0 ? ":" + std::to_string(line) : std::string()) + ": " + message);
      }

      Vector3 position(const long node) const
      {
        const DeckNode &n = *nodes_.at(node);
        return {n.x[0], n.x[1], n.x[2]};
      }

      void contact()
      {
        // *CONTROL_DISCRETE_ELEMENT is the linear LS-DYNA law, eqs. (5)-(8), with the sign
        // convention of demfem's default (repulsive only): the paper does not say whether
        // LS-DYNA lets the dashpot pull, so the scene keeps demfem's default.
        const DeckDiscreteElementControl &d = deck_.discrete_element;
        ContactSpec &c = out_.scene.contact;
        c.normal = NormalLaw::linear_lsdyna;
        c.sign = ForceSign::repulsive_only;
        c.control.particle.ndamp = d.ndamp;
        c.control.particle.tdamp = d.tdamp;
        c.control.particle.fric = d.fric;
        c.control.particle.fricr = d.fricr;
        c.control.particle.normk = d.normk;
        c.control.particle.sheark = d.sheark;
        c.control.cap = static_cast<int>(d.cap);
        c.control.mxnsc = static_cast<int>(d.mxnsc);
        c.control.gamma = d.gamma;
        c.control.capvol = d.capvol;
        c.control.capang = d.capang;
        if (d.line == 0)
          warn(0, "no *CONTROL_DISCRETE_ELEMENT: the contact takes the keyword's defaults "
                  "(NORMK = 0.01, SHEARK = 2/7, no damping, no friction)");
        if (d.cap != 0)
          warn(d.line, "*CONTROL_DISCRETE_ELEMENT CAP = 1 (wet particles): CAPVOL is read as "
                       "the bridge volume over the volume of the smaller sphere of a pair (the "
                       "paper does not define it; an absolute volume must be converted) and "
                       "CAPANG in degrees; the bridge also acts against planes and cylinders");
        if (d.mxnsc != 0)
          warn(d.line, "*CONTROL_DISCRETE_ELEMENT MXNSC = " + std::to_string(d.mxnsc) +
                           " is kept in the scene but has no effect: demfem sizes its neighbour "
                           "lists itself");
      }

      /// Mass and inertia on the card against eq. (2); demfem always computes them from the
      /// radius and the material, so a deck whose values differ would run a different model.
      void check_mass(const DeckSphere &s, const DeckMaterial &m) const
      {
        const double rho = s.volume ? 1.0 : m.density;
        const double r = s.radius;
        const double mass = 4.0 / 3.0 * std::numbers::pi * r * r * r * rho; // eq. (2)
        const double inertia = 0.4 * mass * r * r;                          // eq. (2)
        const std::string keyword =
            s.volume ? "*ELEMENT_DISCRETE_SPHERE_VOLUME" : "*ELEMENT_DISCRETE_SPHERE";
        const std::string basis = s.volume ? " (normalised density 1, as _VOLUME asks)"
                                           : " with RO = " + format_number(m.density) +
                                                 " of material " + std::to_string(m.id);
        if (s.mass != 0.0 && std::abs(s.mass / mass - 1.0) > mass_tolerance)
          throw InputError(deck_.file, s.line, keyword + " MASS", format_number(s.mass),
                           "demfem takes the mass from eq. (2), M = 4/3 pi r^3 rho = " +
                               format_number(mass) + basis,
                           "blank, 0, or within 0.1 % of " + format_number(mass));
        if (s.inertia != 0.0 && std::abs(s.inertia / inertia - 1.0) > mass_tolerance)
          throw InputError(deck_.file, s.line, keyword + " INERTIA", format_number(s.inertia),
                           "demfem takes the inertia from eq. (2), I = 2/5 M r^2 = " +
                               format_number(inertia) + basis,
                           "blank, 0, or within 0.1 % of " + format_number(inertia));
      }

      void spheres()
      {
        Scene &scene = out_.scene;
        // One material per (MID, _VOLUME or not): the mass convention belongs to the material
        // in a Scene. One list insertion per (PID, _VOLUME or not), in deck order.
        std::set<std::pair<long, bool>> material_kinds;
        for (const DeckSphere &s : deck_.spheres)
          material_kinds.insert({parts_.at(s.part)->material, s.volume});
        std::map<std::pair<long, bool>, std::string> material_name;
        std::map<std::pair<long, bool>, std::size_t> insertion_of;
        for (const DeckSphere &s : deck_.spheres)
          {
            const DeckPart &part = *parts_.at(s.part);
            const auto elastic = elastic_.find(part.material);
            if (elastic == elastic_.end())
              throw InputError(deck_.file, part.line, "*PART MID", std::to_string(part.material),
                               "the part has discrete spheres, whose material must be "
                               "*MAT_ELASTIC (it is *MAT_RIGID)",
                               "the id of a *MAT_ELASTIC");
            const DeckMaterial &m = *elastic->second;
            check_mass(s, m);
            sphere_parts_.insert(part.id);
            used_nodes_.insert(s.node);

            const std::pair<long, bool> mkey{m.id, s.volume};
            if (!material_name.count(mkey))
              {
                MaterialSpec spec;
                spec.name = m.title.empty() ? "material " + std::to_string(m.id) : m.title;
                if (material_kinds.count({m.id, !s.volume}))
                  spec.name += s.volume ? " (volume)" : " (density)";
                spec.young_modulus = m.young_modulus;
                spec.poisson_ratio = m.poisson_ratio;
                spec.density = m.density;
                spec.mass_convention = s.volume ? MassConvention::volume : MassConvention::density;
                for (const MaterialSpec &other : scene.materials)
                  if (other.name == spec.name)
                    throw InputError(deck_.file, m.line, "material title", spec.name,
                                     "two materials have the same name", "unique titles");
                scene.materials.push_back(spec);
                material_name[mkey] = spec.name;
              }

            const std::pair<long, bool> ikey{part.id, s.volume};
            if (!insertion_of.count(ikey))
              {
                InsertionSpec ins;
                ins.kind = InsertionSpec::Kind::list;
                ins.name = part.heading.empty() ? "part " + std::to_string(part.id) : part.heading;
                if (s.volume)
                  ins.name += " (volume)";
                ins.material = material_name[mkey];
                insertion_of[ikey] = scene.insertions.size();
                scene.insertions.push_back(ins);
              }
            ParticleRecord p;
            p.position = position(s.node);
            p.radius = s.radius;
            scene.insertions[insertion_of[ikey]].particles.push_back(p);
          }
        if (deck_.spheres.empty())
          warn(0, "the deck has no *ELEMENT_DISCRETE_SPHERE: the scene has no particles");
      }

      /// The shell of a coupled part as a rectangle wall. demfem's rectangle is one bounded
      /// plane; several shells would meet at seams where a sphere would touch two walls and be
      /// pushed twice, so a coupled part must be a single planar rectangular shell.
      PlaneSpec rectangle_of(const DeckSurfaceCoupling &c)
      {
        const DeckShell *shell = nullptr;
        std::size_t n_shells = 0;
        for (const DeckShell &s : deck_.shells)
          if (s.part == c.master)
            {
              shell = shell ? shell : &s;
              ++n_shells;
            }
        const std::string where = "*DEFINE_DE_TO_SURFACE_COUPLING MASTER";
        if (n_shells != 1)
          throw InputError(deck_.file, c.line, where, std::to_string(c.master),
                           "the surface part has " + std::to_string(n_shells) +
                               " *ELEMENT_SHELL; demfem imports a coupled surface as one "
                               "rectangular shell",
                           "a part of exactly one 4-node planar rectangular shell");
        for (const long n : shell->nodes)
          used_nodes_.insert(n);
        if (shell->nodes[2] == shell->nodes[3])
          throw InputError(
              deck_.file, shell->line, "*ELEMENT_SHELL N4", std::to_string(shell->nodes[3]),
              "a triangular shell cannot be a demfem rectangle wall", "a 4-node planar rectangle");
        const Vector3 x1 = position(shell->nodes[0]), x2 = position(shell->nodes[1]),
                      x3 = position(shell->nodes[2]), x4 = position(shell->nodes[3]);
        const Vector3 e1 = x2 - x1, e2 = x4 - x1;
        const double l1 = norm(e1), l2 = norm(e2);
        const double size = std::max(l1, l2);
        const bool closes = norm(x3 - (x2 + e2)) <= 1e-9 * size; // parallelogram
        const bool square = std::abs(dot(e1, e2)) <= 1e-9 * l1 * l2;
        if (!(l1 > 0.0 && l2 > 0.0 && closes && square))
          throw InputError(deck_.file, shell->line, "*ELEMENT_SHELL N1-N4",
                           std::to_string(shell->nodes[0]) + " " + std::to_string(shell->nodes[1]) +
                               " " + std::to_string(shell->nodes[2]) + " " +
                               std::to_string(shell->nodes[3]),
                           "the shell is not a planar rectangle (edges N1N2 and N1N4 must be "
                           "perpendicular and N3 = N2 + N4 - N1, to 1e-9 of its size)",
                           "a 4-node planar rectangle");
        // Coordinates near the largest double overflow the edge products: refuse rather than
        // carry NaN or Inf into the scene.
        const double area = norm(cross(e1, e2));
        if (!(std::isfinite(area) && area > 0.0))
          throw InputError(deck_.file, shell->line, "*ELEMENT_SHELL N1-N4",
                           std::to_string(shell->nodes[0]) + " " + std::to_string(shell->nodes[1]) +
                               " " + std::to_string(shell->nodes[2]) + " " +
                               std::to_string(shell->nodes[3]),
                           "the shell's area is not a finite positive number",
                           "node coordinates whose products stay finite");
        PlaneSpec plane;
        plane.kind = PlaneSpec::Kind::rectangle;
        plane.origin = scaled(x1 + x2 + x3 + x4, 0.25);
        const Vector3 n = cross(e1, e2);
        plane.normal = scaled(n, 1.0 / norm(n)); // right-hand rule over N1 N2 N3 N4
        plane.u = scaled(e1, 1.0 / l1);
        plane.half_extent_u = 0.5 * l1;
        plane.half_extent_v = 0.5 * l2;
        return plane;
      }

      void walls()
      {
        Scene &scene = out_.scene;
        const DeckDiscreteElementControl &d = deck_.discrete_element;
        std::set<long> masters;
        for (const DeckSurfaceCoupling &c : deck_.surface_couplings)
          {
            if (!sphere_parts_.count(c.slave))
              throw InputError(deck_.file, c.line, "*DEFINE_DE_TO_SURFACE_COUPLING SLAVE",
                               std::to_string(c.slave), "the part has no discrete spheres",
                               "the id of a part of *ELEMENT_DISCRETE_SPHERE");
            if (!masters.insert(c.master).second)
              throw InputError(deck_.file, c.line, "*DEFINE_DE_TO_SURFACE_COUPLING MASTER",
                               std::to_string(c.master),
                               "the surface is coupled twice; demfem couples every sphere to "
                               "every wall with one card",
                               "one coupling per surface part");
            coupled_sphere_parts_.insert(c.slave);
            if (c.master_type == 2)
              continue; // a segment set of solids: the structure's surface (structure())
            if (solid_parts().count(c.master))
              throw InputError(deck_.file, c.line, "*DEFINE_DE_TO_SURFACE_COUPLING MASTER",
                               std::to_string(c.master),
                               "part " + std::to_string(c.master) +
                                   " is a part of *ELEMENT_SOLID; demfem couples the faces of a "
                                   "solid listed in a segment set",
                               "MTYPE = 2 and MASTER the id of a *SET_SEGMENT of the faces the "
                               "spheres touch");
            PlaneSpec plane = rectangle_of(c);
            const DeckPart &part = *parts_.at(c.master);
            plane.common.name = !c.title.empty()        ? c.title
                                : !part.heading.empty() ? part.heading
                                                        : "part " + std::to_string(part.id);
            for (const PlaneSpec &other : scene.planes)
              if (other.common.name == plane.common.name)
                plane.common.name += " (part " + std::to_string(part.id) + ")";
            // The coupling card has friction, rolling friction and damping; stiffness and the
            // tangential spring and damping follow the particle card (LS-DYNA scales the
            // particle stiffness by SFP of card 4, which is not imported: SFP = 1).
            InteractionSpec &w = plane.common.coupling;
            w.ndamp = c.damp;
            w.tdamp = d.tdamp;
            w.fric = c.frics;
            w.fricr = c.fricd;
            w.normk = d.normk;
            w.sheark = d.sheark;
            // rigid wall: WallCommonSpec::material stays empty (eq. 5 in its rigid limit)
            const auto rigid = rigid_.find(part.material);
            if (rigid == rigid_.end())
              warn(part.line, "*PART " + std::to_string(part.id) +
                                  " is a deformable shell in LS-DYNA (its material is not "
                                  "*MAT_RIGID); demfem imports it as a fixed rigid wall");
            else if (!(rigid->second->cmo == 1 && rigid->second->con1 == 7 &&
                       rigid->second->con2 == 7))
              warn(rigid->second->line,
                   "*MAT_RIGID " + std::to_string(rigid->first) +
                       " does not fix the body (CMO = 1, CON1 = 7, CON2 = 7); LS-DYNA would "
                       "move it, demfem's wall is fixed");
            scene.planes.push_back(plane);
          }
        for (const long p : sphere_parts_)
          if (!deck_.surface_couplings.empty() && !coupled_sphere_parts_.count(p))
            warn(parts_.at(p)->line, "*PART " + std::to_string(p) +
                                         " is coupled to no surface in the deck, but demfem "
                                         "couples every sphere to every wall");
        std::set<long> shell_parts;
        for (const DeckShell &s : deck_.shells)
          shell_parts.insert(s.part);
        for (const long p : shell_parts)
          if (!masters.count(p))
            warn(parts_.at(p)->line, "shell *PART " + std::to_string(p) +
                                         " is not coupled to the spheres "
                                         "(*DEFINE_DE_TO_SURFACE_COUPLING) and is not imported");
      }

      void gravity()
      {
        Scene &scene = out_.scene;
        // LS-DYNA has no gravity unless a body load says so (a Scene defaults to -9.81 m/s²).
        scene.gravity = {0.0, 0.0, 0.0};
        std::set<long> used_curves;
        if (deck_.body_load_z)
          {
            const DeckBodyLoad &load = *deck_.body_load_z;
            used_curves.insert(load.curve);
            const DeckCurve *curve = nullptr;
            for (const DeckCurve &c : deck_.curves)
              if (c.id == load.curve)
                curve = &c;
            // A Scene has a constant gravity: the curve must be flat.
            const double value = curve->value(0);
            if (!std::isfinite(value))
              throw InputError(deck_.file, curve->line, "*DEFINE_CURVE SFO",
                               format_number(curve->sfo),
                               "SFO x (O + OFFO) overflows for the first point",
                               "scale and offset whose product is a finite number");
            for (std::size_t k = 1; k < curve->points.size(); ++k)
              if (!(std::abs(curve->value(k) - value) <= 1e-12 * std::abs(value)))
                throw InputError(deck_.file, curve->point_lines[k], "*DEFINE_CURVE O",
                                 format_number(curve->points[k][1]),
                                 "curve " + std::to_string(curve->id) +
                                     " of *LOAD_BODY_Z varies in time; demfem's gravity is "
                                     "constant",
                                 "every ordinate equal to the first, " +
                                     format_number(curve->points[0][1]));
            // *LOAD_BODY_Z prescribes a base acceleration a_z = SF·curve(t); the body force it
            // produces points the other way, so a positive value is gravity along -z.
            scene.gravity.z = -load.scale * value;
            if (!std::isfinite(scene.gravity.z))
              throw InputError(deck_.file, load.line, "*LOAD_BODY_Z SF", format_number(load.scale),
                               "SF x the curve value overflows (curve value " +
                                   format_number(value) + ")",
                               "a product that is a finite number");
          }
        for (const DeckCurve &c : deck_.curves)
          if (!used_curves.count(c.id))
            warn(c.line, "*DEFINE_CURVE " + std::to_string(c.id) +
                             " is used by no imported "
                             "keyword");
      }

      void time()
      {
        Scene &scene = out_.scene;
        if (!deck_.termination)
          throw InputError(deck_.file, 0, "*CONTROL_TERMINATION ENDTIM", "",
                           "the deck has no *CONTROL_TERMINATION, so the run has no end time",
                           "ENDTIM > 0");
        scene.time.end_time = deck_.termination->end_time;
        // TSSFAC scales LS-DYNA's critical step, which LS-DYNA computes for the DES itself; the
        // paper does not give its formula, so nothing says it equals demfem's. demfem's critical
        // step (dem::critical_time_step) is the stability limit of its own scheme for the stiffest
        // contact, and what a fraction of it costs in accuracy is measured (the error map,
        // dem::fraction_accuracy, README "Time step"). So TSSFAC is carried over as
        // `Critical fraction` only when the deck sets it, with the map's verdict as a warning;
        // without *CONTROL_TIMESTEP the fraction is the largest the map calls accurate (rebound
        // error <= 1 %) for the deck's NDAMP, at most demfem's default 0.1, never LS-DYNA's 0.9.
        scene.time.step_kind = TimeSpec::StepKind::critical_fraction;
        const double ndamp = deck_.discrete_element.ndamp;
        if (deck_.time_step)
          {
            scene.time.fraction = deck_.time_step->tssfac;
            const dem::FractionAccuracy a =
                dem::fraction_accuracy(dem::NormalModel::linear_lsdyna, ndamp, scene.time.fraction);
            std::ostringstream m;
            m << "*CONTROL_TIMESTEP TSSFAC = " << scene.time.fraction
              << " becomes Critical fraction = " << scene.time.fraction
              << " of demfem's critical step; the measured error map (NDAMP " << ndamp
              << ") gives a rebound restitution up to " << 100.0 * a.restitution_error << " % off";
            if (a.creates_energy)
              m << " and rebounds that gain energy, so `demfem run` refuses it unless "
                   "Allow unstable fraction = true";
            m << "; within 1 % needs TSSFAC <= " << a.largest_accurate_fraction;
            if (a.restitution_error > dem::accurate_restitution_error || a.creates_energy)
              warn(deck_.time_step->line, m.str());
          }
        else
          {
            const dem::FractionAccuracy a =
                dem::fraction_accuracy(dem::NormalModel::linear_lsdyna, ndamp, 0.1);
            scene.time.fraction = std::min(0.1, a.largest_accurate_fraction);
            std::ostringstream m;
            m << "the deck has no *CONTROL_TIMESTEP: LS-DYNA would take TSSFAC = 0.9 of its own "
                 "critical step, which in demfem's measured error map (NDAMP "
              << ndamp << ") gives rebounds up to "
              << 100.0 * dem::fraction_accuracy(dem::NormalModel::linear_lsdyna, ndamp, 0.9)
                             .restitution_error
              << " % off; the scene uses Critical fraction = " << scene.time.fraction
              << " (rebound error <= "
              << 100.0 * dem::fraction_accuracy(dem::NormalModel::linear_lsdyna, ndamp,
                                                scene.time.fraction)
                             .restitution_error
              << " %)";
            warn(0, m.str());
          }
        // LS-DYNA's d3plot states and glstat energies are demfem's VTU snapshots and
        // diagnostics rows; the output directory is the scene's default (`--output-dir` sets it).
        if (deck_.d3plot)
          scene.output.vtu_interval = deck_.d3plot->dt;
        if (deck_.glstat)
          scene.output.diagnostics_interval = deck_.glstat->dt;
      }

      /// The ids of the parts that have *ELEMENT_SOLID.
      std::set<long> solid_parts() const
      {
        std::set<long> ids;
        for (const DeckSolid &e : deck_.solids)
          ids.insert(e.part);
        return ids;
      }

      /// The 6 faces of a hexahedron N1..N8 (0-based), each counter-clockwise seen from outside
      /// for a positive Jacobian.
      static constexpr std::array<std::array<std::size_t, 4>, 6> hex_faces{
          {{0, 3, 2, 1}, {4, 5, 6, 7}, {0, 1, 5, 4}, {1, 2, 6, 5}, {2, 3, 7, 6}, {3, 0, 4, 7}}};

      using FaceKey = std::array<long, 4>; ///< the node ids of a face, sorted
      static FaceKey face_key(std::array<long, 4> nodes)
      {
        std::sort(nodes.begin(), nodes.end());
        return nodes;
      }

      /// The Jacobian determinant of the trilinear map of a hexahedron at the reference point
      /// (xi, eta, zeta) in [-1, 1]^3, with the corner signs of N1..N8.
      static double jacobian(const std::array<Vector3, 8> &x, const double xi, const double eta,
                             const double zeta)
      {
        static constexpr double sx[8] = {-1, 1, 1, -1, -1, 1, 1, -1};
        static constexpr double sy[8] = {-1, -1, 1, 1, -1, -1, 1, 1};
        static constexpr double sz[8] = {-1, -1, -1, -1, 1, 1, 1, 1};
        Vector3 d_xi, d_eta, d_zeta;
        for (std::size_t a = 0; a < 8; ++a)
          {
            // dN_a/dxi etc. of N_a = (1 + xi xi_a)(1 + eta eta_a)(1 + zeta zeta_a) / 8
            const double gx = sx[a] * (1 + eta * sy[a]) * (1 + zeta * sz[a]) / 8;
            const double gy = sy[a] * (1 + xi * sx[a]) * (1 + zeta * sz[a]) / 8;
            const double gz = sz[a] * (1 + xi * sx[a]) * (1 + eta * sy[a]) / 8;
            d_xi = d_xi + scaled(x[a], gx);
            d_eta = d_eta + scaled(x[a], gy);
            d_zeta = d_zeta + scaled(x[a], gz);
          }
        return dot(d_xi, cross(d_eta, d_zeta));
      }

      /// Refuses a hexahedron with a repeated node (a tetrahedron, pyramid or pentahedron written
      /// as a degenerate hex) or a non-positive Jacobian at a corner or the centre.
      void check_hexahedron(const DeckSolid &e) const
      {
        for (std::size_t k = 1; k < 8; ++k)
          for (std::size_t j = 0; j < k; ++j)
            if (e.nodes[k] == e.nodes[j])
              throw InputError(deck_.file, e.line, "*ELEMENT_SOLID N" + std::to_string(k + 1),
                               std::to_string(e.nodes[k]),
                               "element " + std::to_string(e.id) + " repeats node " +
                                   std::to_string(e.nodes[k]) + " (N" + std::to_string(j + 1) +
                                   " = N" + std::to_string(k + 1) +
                                   "): a degenerate hexahedron (tetrahedron, pyramid or "
                                   "pentahedron) is not supported",
                               "8 distinct nodes (an 8-node hexahedron)");
        std::array<Vector3, 8> x;
        for (std::size_t a = 0; a < 8; ++a)
          x[a] = position(e.nodes[a]);
        static constexpr double cx[9] = {-1, 1, 1, -1, -1, 1, 1, -1, 0};
        static constexpr double cy[9] = {-1, -1, 1, 1, -1, -1, 1, 1, 0};
        static constexpr double cz[9] = {-1, -1, -1, -1, 1, 1, 1, 1, 0};
        double size = 0;
        for (std::size_t a = 1; a < 8; ++a)
          size = std::max(size, norm(x[a] - x[0]));
        for (std::size_t c = 0; c < 9; ++c)
          {
            const double j = jacobian(x, cx[c], cy[c], cz[c]);
            if (!(j > 1e-12 * size * size * size))
              {
                const std::string where = c < 8 ? "at corner N" + std::to_string(c + 1) +
                                                      " (node " + std::to_string(e.nodes[c]) + ")"
                                                : "at its centre";
                throw InputError(
                    deck_.file, e.line, "*ELEMENT_SOLID N1-N8",
                    [&] {
                      std::string t;
                      for (const long n : e.nodes)
                        t += (t.empty() ? "" : " ") + std::to_string(n);
                      return t;
                    }(),
                    "element " + std::to_string(e.id) + " is inverted or flat: its Jacobian " +
                        where + " is " + format_number(j) + " m^3 per unit reference volume",
                    "a hexahedron with a positive Jacobian everywhere: N1-N4 counter-clockwise "
                    "seen from N5-N8, and a convex shape");
              }
          }
      }

      /// A boundary face of the mesh: its cell, its local face, its vertex ids in outward order.
      struct BoundaryFace
      {
        std::size_t cell;
        std::array<long, 4> nodes;
      };

      /// The node ids of SPC card `spc` (its set, or its one node).
      std::set<long> spc_nodes(const DeckSpc &spc) const
      {
        if (!spc.is_set)
          return {spc.id};
        for (const DeckNodeSet &set : deck_.node_sets)
          if (set.id == spc.id)
            return std::set<long>(set.nodes.begin(), set.nodes.end());
        return {};
      }

      /// *ELEMENT_SOLID with its parts, sections, materials, constraints and coupled segments as
      /// the scene's Structure 1 and its mesh (see read_keyword_deck()).
      void structure()
      {
        const std::string f = deck_.file;
        if (deck_.solids.empty())
          {
            for (const DeckSpc &spc : deck_.spcs)
              throw InputError(f, spc.line,
                               spc.is_set ? "*BOUNDARY_SPC_SET NSID" : "*BOUNDARY_SPC_NODE NID",
                               std::to_string(spc.id),
                               "the deck has no *ELEMENT_SOLID: demfem's constraints hold the "
                               "faces of a solid structure (spheres are free, walls fixed)",
                               "a node set of *ELEMENT_SOLID nodes");
            for (const DeckSurfaceCoupling &c : deck_.surface_couplings)
              if (c.master_type == 2)
                throw InputError(f, c.line, "*DEFINE_DE_TO_SURFACE_COUPLING MASTER",
                                 std::to_string(c.master),
                                 "the deck has no *ELEMENT_SOLID whose faces the segment set "
                                 "could be",
                                 "MTYPE = 2 with a *SET_SEGMENT of *ELEMENT_SOLID faces");
            return;
          }

        // ---- parts, material, sections
        const DeckMaterial *material = nullptr;
        const DeckPart *first_part = nullptr;
        std::set<long> warned_sections;
        for (const long pid : solid_parts())
          {
            const DeckPart &part = *parts_.at(pid);
            if (sphere_parts_.count(pid))
              throw InputError(f, part.line, "*PART PID", std::to_string(pid),
                               "the part has both discrete spheres and solid elements",
                               "one part for the spheres, another for the solids");
            const auto elastic = elastic_.find(part.material);
            if (elastic == elastic_.end())
              throw InputError(f, part.line, "*PART MID", std::to_string(part.material),
                               "part " + std::to_string(pid) +
                                   " has *ELEMENT_SOLID, whose material must be *MAT_ELASTIC (it "
                                   "is *MAT_RIGID; a rigid solid is not imported)",
                               "the id of a *MAT_ELASTIC");
            const DeckMaterial &m = *elastic->second;
            if (!material)
              {
                material = &m;
                first_part = &part;
              }
            else if (m.density != material->density || m.young_modulus != material->young_modulus ||
                     m.poisson_ratio != material->poisson_ratio)
              throw InputError(f, part.line, "*PART MID", std::to_string(part.material),
                               "the solid parts " + std::to_string(first_part->id) + " and " +
                                   std::to_string(pid) +
                                   " have different materials; demfem's structure has one "
                                   "material (RO E PR of material " +
                                   std::to_string(material->id) + ": " +
                                   format_number(material->density) + " " +
                                   format_number(material->young_modulus) + " " +
                                   format_number(material->poisson_ratio) + ")",
                               "one *MAT_ELASTIC (or equal RO, E, PR) for every solid part");
            if (part.section == 0)
              continue;
            const DeckSection *section = nullptr;
            for (const DeckSection &sec : deck_.sections)
              if (sec.id == part.section)
                section = &sec;
            if (!section)
              continue; // check_references() warned
            if (section->elform == 0)
              throw InputError(f, part.line, "*PART SECID", std::to_string(part.section),
                               "part " + std::to_string(pid) + " has *ELEMENT_SOLID but section " +
                                   std::to_string(part.section) + " is a " + section->keyword,
                               "the id of a *SECTION_SOLID");
            if (section->elform != 1 && section->elform != 2 && section->elform != -1 &&
                section->elform != -2)
              throw InputError(f, section->line, section->keyword + " ELFORM",
                               std::to_string(section->elform),
                               "not an 8-node hexahedron formulation demfem imports",
                               "1 (constant stress), 2, -1 or -2 (fully integrated)");
            if (warned_sections.insert(section->id).second)
              warn(section->line,
                   section->keyword + " " + std::to_string(section->id) +
                       " ELFORM = " + std::to_string(section->elform) +
                       " is not carried over: demfem's structure uses its own finite elements, "
                       "FE_Q of the scene's Degree (imported as Degree = 1: trilinear on the "
                       "deck's 8 nodes, full Gauss integration, no hourglass control); a plate "
                       "one or two elements thick is then too stiff in bending (shear locking): "
                       "set Degree = 2 in the written scene for such a plate");
          }

        // ---- cells and vertices
        StructureMesh mesh;
        std::map<long, std::size_t> vertex_of;
        for (const DeckSolid &e : deck_.solids)
          {
            check_hexahedron(e);
            for (const long n : e.nodes)
              {
                used_nodes_.insert(n);
                vertex_of.emplace(n, 0);
              }
          }
        for (auto &[node, index] : vertex_of)
          {
            index = mesh.vertices.size();
            const DeckNode &n = *nodes_.at(node);
            mesh.vertices.push_back(n.x);
            mesh.vertex_node_ids.push_back(node);
          }
        for (const DeckSolid &e : deck_.solids)
          {
            std::array<std::size_t, 8> cell{};
            for (std::size_t a = 0; a < 8; ++a)
              cell[a] = vertex_of.at(e.nodes[a]);
            mesh.cells.push_back(cell);
            mesh.cell_element_ids.push_back(e.id);
            mesh.cell_material_ids.push_back(0);
          }

        // ---- faces: a face of one hexahedron is a boundary face, of two an interior one
        std::map<FaceKey, std::vector<BoundaryFace>> faces;
        for (std::size_t c = 0; c < deck_.solids.size(); ++c)
          for (const auto &local : hex_faces)
            {
              const DeckSolid &e = deck_.solids[c];
              const std::array<long, 4> nodes{e.nodes[local[0]], e.nodes[local[1]],
                                              e.nodes[local[2]], e.nodes[local[3]]};
              std::vector<BoundaryFace> &on = faces[face_key(nodes)];
              on.push_back({c, nodes});
              if (on.size() > 2)
                throw InputError(f, e.line, "*ELEMENT_SOLID N1-N8", std::to_string(e.id),
                                 "element " + std::to_string(e.id) + " shares its face " +
                                     std::to_string(nodes[0]) + " " + std::to_string(nodes[1]) +
                                     " " + std::to_string(nodes[2]) + " " +
                                     std::to_string(nodes[3]) + " with two other elements",
                                 "a conforming mesh: a face belongs to one or two hexahedra");
            }
        std::map<FaceKey, unsigned int> boundary_id; // boundary faces with a nonzero id

        // ---- supports: a node's constrained components are the union over its SPC cards; a
        // boundary face is held in the components all four of its nodes have
        std::map<long, unsigned> node_mask;
        for (const DeckSpc &spc : deck_.spcs)
          {
            const unsigned mask =
                (spc.fixed[0] ? 1u : 0u) | (spc.fixed[1] ? 2u : 0u) | (spc.fixed[2] ? 4u : 0u);
            for (const long n : spc_nodes(spc))
              node_mask[n] |= mask;
          }
        auto mask_of = [&](const long n) {
          const auto it = node_mask.find(n);
          return it == node_mask.end() ? 0u : it->second;
        };
        // each SPC_SET card, and the SPC_NODE cards of one mask together, must hold a face
        std::vector<std::pair<std::set<long>, const DeckSpc *>> groups;
        {
          std::map<unsigned, std::size_t> node_group;
          for (const DeckSpc &spc : deck_.spcs)
            {
              const unsigned mask =
                  (spc.fixed[0] ? 1u : 0u) | (spc.fixed[1] ? 2u : 0u) | (spc.fixed[2] ? 4u : 0u);
              if (mask == 0)
                continue;
              if (spc.is_set)
                groups.push_back({spc_nodes(spc), &spc});
              else
                {
                  const auto [it, fresh] = node_group.emplace(mask, groups.size());
                  if (fresh)
                    groups.push_back({{}, &spc});
                  groups[it->second].first.insert(spc.id);
                }
            }
        }
        std::map<unsigned, unsigned int> support_id; // mask -> boundary id
        std::vector<unsigned> support_masks;
        for (const auto &[set, spc] : groups)
          {
            std::size_t n_faces = 0;
            std::set<long> on_faces;
            for (const auto &[key, on] : faces)
              {
                if (on.size() != 1)
                  continue;
                bool inside = true;
                for (const long n : key)
                  inside = inside && set.count(n);
                if (!inside)
                  continue;
                ++n_faces;
                on_faces.insert(key.begin(), key.end());
                unsigned mask = 7;
                for (const long n : key)
                  mask &= mask_of(n);
                const auto [it, fresh] =
                    support_id.emplace(mask, static_cast<unsigned int>(support_id.size() + 1));
                if (fresh)
                  support_masks.push_back(mask);
                boundary_id[key] = it->second;
              }
            const std::string field =
                spc->is_set ? "*BOUNDARY_SPC_SET NSID" : "*BOUNDARY_SPC_NODE NID";
            const std::string what = spc->is_set
                                         ? "node set " + std::to_string(spc->id) + " (" +
                                               std::to_string(set.size()) + " nodes)"
                                         : "the " + std::to_string(set.size()) +
                                               " nodes of *BOUNDARY_SPC_NODE with these DOFs";
            if (n_faces == 0)
              throw InputError(f, spc->line, field, std::to_string(spc->id),
                               what + " holds all four nodes of no boundary face of the "
                                      "*ELEMENT_SOLID mesh; demfem's supports hold boundary "
                                      "faces",
                               "a node set that contains every node of at least one boundary "
                               "face of the solid");
            const std::size_t n_off = set.size() - on_faces.size();
            if (n_off > 0)
              warn(spc->line, field + " " + std::to_string(spc->id) + ": " + std::to_string(n_off) +
                                  " of the " + std::to_string(set.size()) +
                                  " constrained nodes lie on no boundary face whose four nodes "
                                  "are all constrained, and are left free (demfem holds faces, "
                                  "not nodes)");
          }

        // ---- coupled segment sets
        StructureSpec spec;
        const DeckSurfaceCoupling *coupling = nullptr;
        std::set<long> coupled_sets;
        unsigned int next_id = static_cast<unsigned int>(support_id.size() + 1);
        for (const DeckSurfaceCoupling &c : deck_.surface_couplings)
          {
            if (c.master_type != 2)
              continue;
            if (!coupled_sets.insert(c.master).second)
              throw InputError(f, c.line, "*DEFINE_DE_TO_SURFACE_COUPLING MASTER",
                               std::to_string(c.master),
                               "the segment set is coupled twice; demfem couples every sphere "
                               "to the structure with one card",
                               "one coupling per segment set");
            if (!coupling)
              coupling = &c;
            else if (c.frics != coupling->frics || c.fricd != coupling->fricd ||
                     c.damp != coupling->damp)
              throw InputError(
                  f, c.line, "*DEFINE_DE_TO_SURFACE_COUPLING FRICS FRICD DAMP",
                  format_number(c.frics) + " " + format_number(c.fricd) + " " +
                      format_number(c.damp),
                  "the structure has one coupling card; the coupling of line " +
                      std::to_string(coupling->line) + " has " + format_number(coupling->frics) +
                      " " + format_number(coupling->fricd) + " " + format_number(coupling->damp),
                  "the same FRICS, FRICD and DAMP on every segment set of the "
                  "structure");
            const DeckSegmentSet *set = nullptr;
            for (const DeckSegmentSet &s : deck_.segment_sets)
              if (s.id == c.master)
                set = &s;
            const unsigned int id = next_id++;
            for (std::size_t k = 0; k < set->segments.size(); ++k)
              {
                const std::array<long, 4> &seg = set->segments[k];
                const std::string nodes = std::to_string(seg[0]) + " " + std::to_string(seg[1]) +
                                          " " + std::to_string(seg[2]) + " " +
                                          std::to_string(seg[3]);
                const auto it = faces.find(face_key(seg));
                std::string problem;
                if (seg[2] == seg[3])
                  problem = "a triangular segment is no face of a hexahedron";
                else if (it == faces.end())
                  problem = "the segment is no face of any *ELEMENT_SOLID";
                else if (it->second.size() == 2)
                  problem = "the segment is an inner face, between elements " +
                            std::to_string(deck_.solids[it->second[0].cell].id) + " and " +
                            std::to_string(deck_.solids[it->second[1].cell].id) +
                            "; spheres cannot touch it";
                if (!problem.empty())
                  throw InputError(f, set->segment_lines[k], "*SET_SEGMENT N1-N4", nodes,
                                   problem + " (segment set " + std::to_string(set->id) + ")",
                                   "the four nodes of a boundary face of a hexahedron");
                const auto [b, fresh] = boundary_id.emplace(it->first, id);
                if (!fresh)
                  throw InputError(f, set->segment_lines[k], "*SET_SEGMENT N1-N4", nodes,
                                   b->second < support_id.size() + 1
                                       ? "the face is also held by a support (*BOUNDARY_SPC); "
                                         "in demfem a boundary face has one boundary id"
                                       : "the face is in two coupled segment sets (or twice in "
                                         "one)",
                                   "a free boundary face, in one coupled segment set once");
              }
            spec.coupled_boundaries.push_back(id);
          }
        for (const DeckSegmentSet &s : deck_.segment_sets)
          if (!coupled_sets.count(s.id))
            warn(s.line, "*SET_SEGMENT " + std::to_string(s.id) +
                             " is used by no *DEFINE_DE_TO_SURFACE_COUPLING and is not imported");
        {
          std::set<long> spc_sets;
          for (const DeckSpc &spc : deck_.spcs)
            if (spc.is_set)
              spc_sets.insert(spc.id);
          for (const DeckNodeSet &s : deck_.node_sets)
            if (!spc_sets.count(s.id))
              warn(s.line, "*SET_NODE_LIST " + std::to_string(s.id) +
                               " is used by no *BOUNDARY_SPC_SET and is not imported");
        }
        if (!coupling)
          warn(first_part->line, "the solid structure has no *DEFINE_DE_TO_SURFACE_COUPLING "
                                 "(MTYPE = 2, a segment set): no sphere touches it");

        for (const auto &[key, on] : faces)
          if (on.size() == 1)
            if (const auto b = boundary_id.find(key); b != boundary_id.end())
              {
                std::array<std::size_t, 4> face{};
                for (std::size_t a = 0; a < 4; ++a)
                  face[a] = vertex_of.at(on[0].nodes[a]);
                mesh.faces.push_back(face);
                mesh.face_boundary_ids.push_back(b->second);
              }

        // ---- the Structure section
        spec.name = first_part->heading.empty() ? "part " + std::to_string(first_part->id)
                                                : first_part->heading;
        for (const PlaneSpec &p : out_.scene.planes)
          if (p.common.name == spec.name)
            spec.name += " (part " + std::to_string(first_part->id) + ")";
        spec.model = StructureSpec::Model::deformable;
        spec.mesh_kind = StructureSpec::MeshKind::file;
        spec.mesh_file = std::filesystem::path(deck_.file).stem().string() + ".structure.msh";
        spec.degree = 1;
        spec.young_modulus = material->young_modulus;
        spec.poisson_ratio = material->poisson_ratio;
        spec.density = material->density;
        spec.law = StructureLaw::linear;
        for (const unsigned mask : support_masks)
          {
            SupportSpec support;
            support.boundary_id = support_id.at(mask);
            support.x = mask & 1u;
            support.y = mask & 2u;
            support.z = mask & 4u;
            spec.supports.push_back(support);
          }
        if (coupling)
          {
            // as for a rigid wall (walls()): the card's friction, rolling friction and damping,
            // the particle card's TDAMP, NORMK and SHEARK
            const DeckDiscreteElementControl &d = deck_.discrete_element;
            spec.coupling.ndamp = coupling->damp;
            spec.coupling.tdamp = d.tdamp;
            spec.coupling.fric = coupling->frics;
            spec.coupling.fricr = coupling->fricd;
            spec.coupling.normk = d.normk;
            spec.coupling.sheark = d.sheark;
          }
        out_.scene.structures.push_back(spec);
        out_.structure_mesh = std::move(mesh);
      }

      void unused_nodes()
      {
        std::size_t n_unused = 0, first_line = 0;
        for (const DeckNode &n : deck_.nodes)
          if (!used_nodes_.count(n.id))
            {
              if (n_unused++ == 0)
                first_line = n.line;
            }
        if (n_unused > 0)
          warn(first_line, std::to_string(n_unused) +
                               " *NODE(s) carry no sphere, no coupled shell and no solid "
                               "element and are not imported (the first is here)");
      }
    };
  } // namespace

  KeywordImport to_scene(const KeywordDeck &deck)
  {
    return SceneBuilder(deck).build();
  }
} // namespace app::keyword
