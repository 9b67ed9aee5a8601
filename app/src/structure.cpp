#include "structure.h"

#include <app/input_error.h>
#include <dem/core/error.h>

#include <deal.II/base/function_parser.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <map>
#include <memory>
#include <sstream>

namespace app
{
  namespace
  {
    std::string text(const double v)
    {
      char b[32];
      std::snprintf(b, sizeof b, "%.6g", v);
      return b;
    }

    std::string ids_text(const std::vector<unsigned int> &ids)
    {
      std::string s;
      for (const unsigned int id : ids)
        s += (s.empty() ? "" : ", ") + std::to_string(id);
      return s.empty() ? "none" : s;
    }

    dem::InteractionParameters card(const InteractionSpec &c)
    {
      dem::InteractionParameters p;
      p.ndamp = c.ndamp;
      p.tdamp = c.tdamp;
      p.fric = c.fric;
      p.fricr = c.fricr;
      p.normk = c.normk;
      p.sheark = c.sheark;
      p.restitution = c.restitution;
      return p;
    }
    /// The Prescribed motion items as Dirichlet conditions: one per boundary id and kind, with
    /// the components it names, each evaluated by its own FunctionParser of (x, y, z, t).
    template <class Blame>
    void add_motions(const StructureSpec &spec, fem_plugin::SolidParameters &p, const Blame &blame)
    {
      if (spec.motions.empty())
        return;
      if (spec.model == StructureSpec::Model::rigid)
        throw blame("Prescribed motion", "",
                    "a rigid structure is a rigid mesh wall: it moves as a whole, by its Rigid "
                    "motion",
                    "no Prescribed motion with Model = rigid (Rigid motion instead), or Model = "
                    "deformable");
      using Kind = MotionSpec::Kind;
      for (const Kind kind : {Kind::displacement, Kind::velocity})
        {
          std::map<unsigned int, std::array<std::shared_ptr<dealii::FunctionParser<3>>, 3>> by_id;
          for (const MotionSpec &m : spec.motions)
            {
              if (m.kind != kind)
                continue;
              for (const SupportSpec &s : spec.supports)
                if (s.boundary_id == m.boundary_id && s.roll)
                  throw blame("Prescribed motion", m.expression,
                              "boundary id " + std::to_string(m.boundary_id) +
                                  " rests on rolls (Supports)",
                              "a boundary id either on rolls or moved");
                else if (s.boundary_id == m.boundary_id &&
                    (m.component == 0 ? s.x : m.component == 1 ? s.y : s.z))
                  throw blame("Prescribed motion", m.expression,
                              std::string("component ") + "xyz"[m.component] + " of boundary id " +
                                  std::to_string(m.boundary_id) + " is also held by Supports",
                              "each component of a boundary id either fixed or moved");
              auto parser = std::make_shared<dealii::FunctionParser<3>>(1, 0.0);
              try
                {
                  parser->initialize("x,y,z,t", m.expression, {{"pi", M_PI}}, true);
                  parser->set_time(0.0);
                  const double v = parser->value(dealii::Point<3>(spec.lower.x, spec.lower.y,
                                                                  spec.lower.z));
                  if (!std::isfinite(v))
                    throw blame("Prescribed motion", m.expression,
                                "not finite at t = 0 at the structure's lower corner",
                                "a function finite on the structure");
                }
              catch (const dealii::ExceptionBase &)
                {
                  throw blame("Prescribed motion", m.expression,
                              "not an expression of x, y, z, t deal.II's FunctionParser reads",
                              "a muParser expression of x, y, z (m), t (s) and pi, e.g. "
                              "0.002*sin(2*pi*50*t)");
                }
              by_id[m.boundary_id][m.component] = parser;
            }
          for (const auto &[id, parsers] : by_id)
            {
              fem_plugin::DirichletBoundary b;
              b.boundary_id = id;
              b.kind = kind == Kind::displacement ? fem_plugin::DirichletKind::displacement
                                                  : fem_plugin::DirichletKind::velocity;
              for (unsigned int c = 0; c < 3; ++c)
                b.components[c] = parsers[c] != nullptr;
              b.value = [parsers](const dem::Vec3 &X, const double t) {
                dem::Vec3 v = dem::Vec3::Zero();
                const dealii::Point<3> point(X[0], X[1], X[2]);
                for (unsigned int c = 0; c < 3; ++c)
                  if (parsers[c])
                    {
                      parsers[c]->set_time(t);
                      v[c] = parsers[c]->value(point);
                    }
                return v;
              };
              p.dirichlet.push_back(std::move(b));
            }
        }
    }

    /// The scene's belt entries as the plugin's geometry (a Centre width of 0: a third).
    fem_plugin::BeltGeometry belt_geometry(const StructureSpec &spec)
    {
      fem_plugin::BeltGeometry b;
      b.length = spec.belt_length;
      b.width = spec.belt_width;
      b.thickness = spec.belt_thickness;
      b.trough_angle = spec.trough_angle * M_PI / 180.0;
      b.centre_width = spec.centre_width > 0 ? spec.centre_width : spec.belt_width / 3.0;
      b.cells_along = spec.cells_along;
      b.cells_centre = spec.cells_centre;
      b.cells_wing = spec.cells_wing;
      b.idler_positions = spec.idler_positions;
      b.idler_contact_length = spec.idler_contact_length;
      return b;
    }

    /// The box that holds a box or belt structure (for a belt: its wings' outer corners).
    std::pair<Vector3, Vector3> bounding_box(const StructureSpec &spec,
                                             const fem_plugin::BeltGeometry &b)
    {
      const Vector3 &d = spec.mesh_shift;
      auto shifted = [&](const Vector3 &x) { return Vector3{x.x + d.x, x.y + d.y, x.z + d.z}; };
      if (spec.mesh_kind != StructureSpec::MeshKind::belt)
        return {shifted(spec.lower), shifted(spec.upper)};
      const double wing = 0.5 * (b.width - b.centre_width);
      const double sb = std::sin(b.trough_angle), cb = std::cos(b.trough_angle);
      const double y = 0.5 * b.centre_width + wing * cb + b.thickness * sb;
      return {shifted({0.0, -y, -b.thickness}), shifted({b.length, y, wing * sb})};
    }
  } // namespace

  std::vector<std::string> mass_scaling_warnings(const BuiltStructure &b,
                                                 const double dem_critical_step)
  {
    const StructureSpec &spec = *b.spec;
    const fem_plugin::StableStep &st = b.solid->stable_step();
    if (spec.model != StructureSpec::Model::deformable || !(spec.added_thickness_mass > 0) ||
        !(st.unscaled_limit > 0))
      return {};
    const std::string entry =
        b.section + "/Mass scaling/Added thickness mass = " + text(spec.added_thickness_mass);
    std::vector<std::string> warnings;
    if (st.scaled_thickness > 0.1 * st.scaled_span)
      warnings.push_back(entry + ": the structure is " + text(st.scaled_thickness) +
                         " m thick along the Thickness direction and " + text(st.scaled_span) +
                         " m across it, not thin: the motion through its thickness that the "
                         "scaling slows is part of its real dynamics; use it for thickness <= "
                         "a tenth of the span");
    const double contact = 2.0 / dem_critical_step, margin = 3.0;
    if (dem_critical_step > 0 && st.omega_max < margin * contact)
      {
        // while the thickness modes govern, ω_max = ω₀/√(1+β), ω₀ the unscaled one (≈ 2/Δt₀)
        const double omega_0 = 2.0 / st.unscaled_limit;
        const double largest = std::max(0.0, std::pow(omega_0 / (margin * contact), 2) - 1.0);
        warnings.push_back(entry + ": the structure's highest mode, " + text(st.omega_max) +
                           " rad/s with the scaling, is within " + text(margin) +
                           " times the stiffest particle contact (" + text(contact) +
                           " rad/s = 2 / the DEM critical step), so the surface no longer answers "
                           "a contact quasi-statically and the particles feel the added mass; an "
                           "Added thickness mass <= " +
                           text(largest) + " keeps it " + text(margin) + " times above");
      }
    return warnings;
  }

  BuiltStructure build_structure(const StructureSpec &spec, const std::string &section,
                                 const Scene &scene, const std::filesystem::path &scene_file,
                                 const SourceMap *source)
  {
    const std::string file = scene_file.string();
    auto blame = [&](const std::string &entry, const std::string &value,
                     const std::string &problem, const std::string &range) {
      const std::string path = section + "/" + entry;
      return InputError(file, source ? source->line_of(path) : 0, path, value, problem, range);
    };

    fem_plugin::SolidParameters p;
    if (spec.mesh_kind == StructureSpec::MeshKind::box)
      {
        p.mesh.kind = fem_plugin::MeshSource::Kind::box;
        p.mesh.lower = dem::Vec3(spec.lower.x, spec.lower.y, spec.lower.z);
        p.mesh.upper = dem::Vec3(spec.upper.x, spec.upper.y, spec.upper.z);
        p.mesh.subdivisions = {spec.n_x, spec.n_y, spec.n_z};
      }
    else if (spec.mesh_kind == StructureSpec::MeshKind::belt)
      {
        p.mesh.kind = fem_plugin::MeshSource::Kind::belt;
        p.mesh.belt = belt_geometry(spec);
      }
    else
      {
        p.mesh.kind = fem_plugin::MeshSource::Kind::file;
        std::filesystem::path mesh = spec.mesh_file;
        if (mesh.is_relative())
          mesh = scene_file.parent_path() / mesh;
        std::error_code ec;
        if (!std::filesystem::is_regular_file(mesh, ec))
          throw blame("Mesh/File", spec.mesh_file, "no such file (looked for " + mesh.string() + ")",
                      "a Gmsh .msh, Abaqus .inp or UCD .ucd file, relative to the scene file");
        const std::string ext = mesh.extension().string();
        if (ext != ".msh" && ext != ".inp" && ext != ".ucd")
          throw blame("Mesh/File", spec.mesh_file, "not a mesh file extension deal.II reads",
                      ".msh (Gmsh), .inp (Abaqus), .ucd (UCD)");
        p.mesh.file = mesh;
      }
    p.mesh.global_refinements = spec.global_refinements;
    p.mesh.shift = dem::Vec3(spec.mesh_shift.x, spec.mesh_shift.y, spec.mesh_shift.z);
    for (const PatchSpec &q : spec.patches)
      p.boundary_patches.push_back({q.boundary_id, dem::Vec3(q.lower.x, q.lower.y, q.lower.z),
                                    dem::Vec3(q.upper.x, q.upper.y, q.upper.z)});
    p.degree = spec.degree;
    fem_plugin::SolidMaterial m;
    m.youngs_modulus = spec.young_modulus;
    m.poisson_ratio = spec.poisson_ratio;
    m.density = spec.density;
    m.law = spec.law == StructureLaw::st_venant_kirchhoff
                ? fem_plugin::ElasticLaw::st_venant_kirchhoff
                : fem_plugin::ElasticLaw::linear;
    if (spec.pretension > 0)
      {
        // S₀ₓₓ = T / A over the box's y-z cross-section, or the belt's
        const double area = spec.mesh_kind == StructureSpec::MeshKind::belt
                                ? p.mesh.belt.cross_section_area()
                                : (spec.upper.y - spec.lower.y) * (spec.upper.z - spec.lower.z);
        m.initial_stress[0] = spec.pretension / area;
      }
    p.materials = {m};
    for (const StructureMaterialSpec &o : spec.other_materials)
      {
        if (p.materials.size() <= o.material_id)
          p.materials.resize(o.material_id + 1);
        fem_plugin::SolidMaterial &k = p.materials[o.material_id];
        k = m;
        k.youngs_modulus = o.young_modulus;
        k.poisson_ratio = o.poisson_ratio;
        k.density = o.density;
        k.initial_stress = {}; // the pretension is material 0's
      }
    p.stiffness_operator = spec.stiffness_operator == StructureOperator::matrix_free
                             ? fem_plugin::StiffnessOperator::matrix_free
                           : spec.stiffness_operator == StructureOperator::fe_evaluation
                             ? fem_plugin::StiffnessOperator::fe_evaluation
                           : spec.stiffness_operator == StructureOperator::trilinos_matrix
                             ? fem_plugin::StiffnessOperator::trilinos_matrix
                             : fem_plugin::StiffnessOperator::automatic;
    p.threads = scene.time.n_threads; // 0: automatic, as the DEM's
    p.rayleigh_mass = spec.rayleigh_mass;
    p.rayleigh_stiffness = spec.rayleigh_stiffness;
    if (spec.added_thickness_mass > 0 && spec.mesh_kind == StructureSpec::MeshKind::belt)
      p.thickness_mass_scaling = {dem::Vec3::Zero(), spec.added_thickness_mass}; // the belt's own
    else if (spec.added_thickness_mass > 0)
      {
        const dem::Vec3 d(spec.thickness_direction.x, spec.thickness_direction.y,
                          spec.thickness_direction.z);
        if (!(d.norm() > 0))
          throw blame("Mass scaling/Thickness direction", "0, 0, 0", "not a direction",
                      "a nonzero vector through the structure's thickness");
        p.thickness_mass_scaling = {d, spec.added_thickness_mass};
      }
    p.body_acceleration = dem::Vec3(scene.gravity.x, scene.gravity.y, scene.gravity.z);
    for (const SupportSpec &s : spec.supports)
      if (s.roll)
        p.roll_supports.push_back({s.boundary_id, spec.roll_stiffness});
      else
        p.dirichlet.push_back(
            {s.boundary_id, fem_plugin::DirichletKind::fixed, {s.x, s.y, s.z}, {}});
    add_motions(spec, p, blame);
    p.coupled_boundaries = spec.coupled_boundaries;
    p.time_step_fraction = spec.time_step_fraction;

    BuiltStructure b;
    b.spec = &spec;
    b.section = section;
    try
      {
        b.solid = std::make_unique<fem_plugin::ExplicitSolid>(p);
      }
    catch (const dem::InvalidParameter &e)
      {
        const std::string what = e.parameter();
        if (what == "boundary_patches")
          throw blame("Patches", "", e.what(), "boxes that hold boundary face centres");
        if (what.rfind("mesh.file", 0) == 0 || what == "mesh.format")
          throw blame("Mesh/File", spec.mesh_file, e.what(), "a mesh file deal.II's GridIn reads");
        if (what == "mesh.belt.idler_contact_length")
          throw blame("Mesh/Idler contact length", text(spec.idler_contact_length), e.what(),
                      "a strip that holds a bottom face centre at every idler station");
        if (what.rfind("mesh.belt.", 0) == 0)
          throw blame("Mesh/Kind", "belt", e.what(), "a belt the generator can build");
        if (what.rfind("roll_supports", 0) == 0)
          throw blame("Supports", "", e.what(), "roll supports on boundary ids of the mesh");
        if (what.rfind("thickness_mass_scaling", 0) == 0)
          throw blame("Mass scaling/Added thickness mass", text(spec.added_thickness_mass), e.what(),
                      "a structure whose columns of nodes along the thickness direction lie on "
                      "one rank each");
        if (what.rfind("materials", 0) == 0)
          throw blame(spec.other_materials.empty() ? "Mesh/File" : "Material/Materials by id",
                      spec.mesh_file, e.what(),
                      "a material for every material id of the mesh: 0 from Material, the "
                      "others from Material/Materials by id");
        throw blame("", "", e.what(), "");
      }

    // a displacement or sag probe reads the support point nearest to its point: outside a box
    // structure that is a node far away, a wrong answer, so such a point is refused
    if (spec.mesh_kind != StructureSpec::MeshKind::file)
      for (std::size_t k = 0; k < scene.probes.size(); ++k)
        {
          const ProbeSpec &q = scene.probes[k];
          if (q.structure != spec.name ||
              (q.kind != ProbeSpec::Kind::displacement && q.kind != ProbeSpec::Kind::sag))
            continue;
          const auto [lower, upper] = bounding_box(spec, p.mesh.belt);
          const double slack =
              1e-9 * std::hypot(upper.x - lower.x, upper.y - lower.y, upper.z - lower.z);
          auto inside = [&](const Vector3 &x) {
            return x.x >= lower.x - slack && x.x <= upper.x + slack && x.y >= lower.y - slack &&
                   x.y <= upper.y + slack && x.z >= lower.z - slack && x.z <= upper.z + slack;
          };
          const std::string range = std::string("a point of the structure's ") +
                                    (spec.mesh_kind == StructureSpec::MeshKind::box
                                         ? "box "
                                         : "bounding box ") +
                                    text(lower.x) +
                                    ", " + text(lower.y) + ", " + text(lower.z) + " ... " +
                                    text(upper.x) + ", " + text(upper.y) + ", " + text(upper.z);
          const std::string probe = "Probe " + std::to_string(k + 1);
          for (const auto &[entry, x] :
               {std::pair{std::string("Point"), q.point}, std::pair{std::string("End point"), q.end_point}})
            if ((entry == "Point" || q.kind == ProbeSpec::Kind::sag) && !inside(x))
              {
                const std::string path = probe + "/" + entry;
                throw InputError(file, source ? source->line_of(path) : 0, path,
                                 text(x.x) + ", " + text(x.y) + ", " + text(x.z),
                                 "outside structure '" + spec.name +
                                     "': the probe would read the displacement of the nearest "
                                     "node instead",
                                 range);
              }
        }

    // what only the mesh can tell
    const std::vector<unsigned int> ids = b.solid->boundary_ids();
    const auto has = [&](const unsigned int id) {
      return std::find(ids.begin(), ids.end(), id) != ids.end();
    };
    for (const SupportSpec &s : spec.supports)
      if (!has(s.boundary_id))
        throw blame("Supports", std::to_string(s.boundary_id),
                    "the mesh has no boundary face of this id",
                    "boundary ids of this mesh: " + ids_text(ids));
    for (const unsigned int id : spec.coupled_boundaries)
      if (!has(id))
        throw blame("Coupled boundaries", std::to_string(id),
                    "the mesh has no boundary face of this id",
                    "boundary ids of this mesh: " + ids_text(ids));
    for (const SupportSpec &s : spec.supports)
      b.support_ids.push_back(s.boundary_id);
    for (const MotionSpec &m : spec.motions)
      {
        if (!has(m.boundary_id))
          throw blame("Prescribed motion", std::to_string(m.boundary_id),
                      "the mesh has no boundary face of this id",
                      "boundary ids of this mesh: " + ids_text(ids));
        if (std::find(b.support_ids.begin(), b.support_ids.end(), m.boundary_id) ==
            b.support_ids.end())
          b.support_ids.push_back(m.boundary_id);
      }

    // the scheme's options: card, name, material, step
    b.options.surface = card(spec.coupling);
    b.options.surface_name = spec.name;
    b.options.surface_material = -1;
    for (std::size_t k = 0; k < scene.materials.size(); ++k)
      if (scene.materials[k].name == spec.material)
        b.options.surface_material = static_cast<int>(k);
    const double stable = b.solid->stable_time_step();
    if (spec.time_step > 0)
      {
        if (spec.time_step > stable)
          throw blame("Time step", text(spec.time_step),
                      "above the structure's stable step " + text(stable) +
                          " s (Lanczos estimate of its highest mode): central differences "
                          "would blow up",
                      "0 < Time step <= " + text(stable) + " s, or 0 for Time step fraction");
        b.options.structure_step = spec.time_step;
      }
    else
      b.options.structure_step = spec.time_step_fraction * stable;

    b.surface = coupling::surface_wall(*b.solid, b.options);
    b.surface.surface_velocity =
        dem::Vec3(spec.surface_velocity.x, spec.surface_velocity.y, spec.surface_velocity.z);
    if (spec.model == StructureSpec::Model::rigid)
      {
        // a rigid mesh wall like an STL wall, at rest or in its rigid motion
        b.surface.prescribed_motion = true;
        const auto vec = [](const Vector3 &v) { return dem::Vec3(v.x, v.y, v.z); };
        b.surface.velocity = vec(spec.rigid_velocity);
        b.surface.angular_velocity = vec(spec.rigid_angular_velocity);
        b.surface.pivot = vec(spec.rigid_pivot);
        b.surface.validate();
      }
    return b;
  }
} // namespace app
