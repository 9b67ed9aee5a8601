#include <app/input_error.h>
#include <app/scene_builder.h>

#include <dem/contact/interaction_coefficients.h>
#include <dem/contact/normal/hertz.h>
#include <dem/contact/normal/linear_lsdyna.h>
#include <dem/core/error.h>
#include <dem/system/time_step.h>
#include <dem/walls/stl_reader.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <sstream>
#include <numbers>

namespace app
{
  namespace
  {
    using dem::Vec3;
    Vec3 eigen(const Vector3 &v)
    {
      return {v.x, v.y, v.z};
    }

    std::string format(const double v)
    {
      char b[32];
      std::snprintf(b, sizeof b, "%.6g", v);
      return b;
    }

    dem::InteractionParameters interaction(const InteractionSpec &s)
    {
      dem::InteractionParameters p;
      p.ndamp = s.ndamp;
      p.tdamp = s.tdamp;
      p.fric = s.fric;
      p.fricr = s.fricr;
      p.normk = s.normk;
      p.sheark = s.sheark;
      p.restitution = s.restitution;
      return p;
    }

    /// Errors at a scene entry, with its line when the scene came from a file.
    struct Blame
    {
      std::string file;
      const SourceMap *source;
      InputError operator()(const std::string &path, const std::string &value,
                            const std::string &problem, const std::string &range = {}) const
      {
        return InputError(file, source ? source->line_of(path) : 0, path, value, problem, range);
      }
    };

    /**
     * The error map's verdict on the chosen Δt / Δt_crit (dem::fraction_accuracy, README "Time
     * step"), the worst over the damping of the particle contacts and of every wall: refuses a
     * fraction that can create energy unless `Allow unstable fraction = true`, and warns with the
     * measured figures when the rebound error exceeds 1 %.
     */
    void assess_fraction(BuiltScene &built, const Scene &scene, const Blame &blame)
    {
      const dem::System &s = built.system;
      const bool linear = s.contact.normal == dem::NormalModel::linear_lsdyna;
      const double f = built.options.time_step / built.critical.limit;
      auto damping_of = [&](const dem::InteractionParameters &p) {
        return linear ? p.ndamp : p.restitution;
      };
      double worst_damping = damping_of(s.contact.particle);
      dem::FractionAccuracy a = dem::fraction_accuracy(s.contact.normal, worst_damping, f);
      for (unsigned w = 0; w < s.walls.n_walls(); ++w)
        {
          const double d = damping_of(s.walls.common(w).coupling);
          const dem::FractionAccuracy b = dem::fraction_accuracy(s.contact.normal, d, f);
          if (b.restitution_error > a.restitution_error || (b.creates_energy && !a.creates_energy))
            {
              a = b;
              worst_damping = d;
            }
        }
      built.accuracy = a;
      const bool absolute = scene.time.step_kind == TimeSpec::StepKind::absolute;
      const std::string entry = absolute ? "Time/Time step" : "Time/Critical fraction";
      const std::string value = absolute ? format(scene.time.time_step) : format(scene.time.fraction);
      std::ostringstream what;
      what << "Dt = " << format(f) << " x the critical step; the measured error map (README, "
           << "Time step; " << (linear ? "linear law, NDAMP " : "Hertz, e ") << format(worst_damping)
           << ") gives a rebound restitution up to " << format(100.0 * a.restitution_error)
           << " % off";
      if (a.creates_energy)
        {
          if (a.largest_restitution > 1.0 + dem::energy_creation_threshold)
            what << " and rebounds " << format(100.0 * a.restitution_excess)
                 << " % faster than they should";
          if (!std::isfinite(a.gas_drift))
            what << " (an elastic gas at this fraction blows up)";
          else if (a.gas_drift > dem::gas_energy_creation_threshold)
            what << " (an elastic gas at this fraction gains " << format(100.0 * a.gas_drift)
                 << " % of its energy per 1e5 steps)";
          what << ": this step creates energy";
          const std::string range = "Critical fraction <= " +
                                    format(a.largest_accurate_fraction) +
                                    " (rebound error <= 1 %, no energy created), or Allow unstable "
                                    "fraction = true";
          if (!scene.time.allow_unstable_fraction)
            throw blame(entry, value, what.str(), range);
          built.warnings.push_back(what.str() + "; run anyway (Allow unstable fraction = true)");
        }
      else if (a.restitution_error > dem::accurate_restitution_error)
        built.warnings.push_back(what.str() + "; below 1 % needs Critical fraction <= " +
                                 format(a.largest_accurate_fraction));
    }

    int material_index(const Scene &scene, const std::string &name, const std::string &path,
                       const Blame &blame)
    {
      if (name.empty())
        return -1;
      for (std::size_t m = 0; m < scene.materials.size(); ++m)
        if (scene.materials[m].name == name)
          return int(m);
      throw blame(path, name, "no material of this name");
    }

    void set_common(dem::WallCommon &w, const WallCommonSpec &s, const std::string &section,
                    const Scene &scene, const Blame &blame)
    {
      w.name = s.name.empty() ? section : s.name;
      w.coupling = interaction(s.coupling);
      w.material = material_index(scene, s.material, section + "/Material", blame);
      w.velocity = eigen(s.velocity);
      w.angular_velocity = eigen(s.angular_velocity);
      w.pivot = eigen(s.pivot);
      w.surface_velocity = eigen(s.surface_velocity);
    }

    /// The entry that sets radius r of material `material` (for messages): the insertion's
    /// particle list, CSV file or size distribution.
    std::string radius_entry(const Scene &scene, const std::string &material, const double r,
                             const double scale)
    {
      for (std::size_t i = 0; i < scene.insertions.size(); ++i)
        {
          const InsertionSpec &in = scene.insertions[i];
          const std::string sec = "Insertion " + std::to_string(i + 1);
          if (in.material != material)
            continue;
          if (in.kind == InsertionSpec::Kind::list)
            {
              for (const ParticleRecord &p : in.particles)
                if (p.radius * scale == r)
                  return sec + "/Particles";
            }
          else if (in.kind == InsertionSpec::Kind::csv)
            return sec + "/CSV file";
          else if (min_radius(in.size) * scale == r || max_radius(in.size) * scale == r)
            return sec + "/Size distribution/" +
                   (in.size.kind == SizeDistribution::Kind::fixed
                        ? "Radius"
                        : min_radius(in.size) * scale == r ? "Min radius" : "Max radius");
        }
      return "";
    }

    /// Refuses a contact whose numbers degenerate, naming the entry at fault: a critical step
    /// that is zero or not finite (a stiffness or mass that over- or underflows: E = 1e308,
    /// r = 1e-300), or a contact too soft to carry one particle's weight within the blow-up
    /// overlap (E = 1e-300 ran with a step of 1e151 s). Probes each material at its smallest and
    /// largest radius with the scene's contact law; a radius is blamed when the same material is
    /// sound at r = 1 m, else the material's Young modulus (or density).
    void check_contacts(const Scene &scene, const dem::System &probe, const Blame &blame)
    {
      const std::size_t n_mat = probe.materials.size();
      std::vector<double> lo(n_mat, std::numeric_limits<double>::infinity()), hi(n_mat, 0.0);
      for (dem::Index i = 0; i < probe.particles.n_particles(); ++i)
        {
          const unsigned m = probe.particles.material[i];
          lo[m] = std::min(lo[m], probe.particles.radius[i]);
          hi[m] = std::max(hi[m], probe.particles.radius[i]);
        }
      const auto step_of = [&](const dem::Material &m, const double r) {
        dem::System one;
        one.contact = probe.contact;
        one.add_material(m);
        one.add_particle(Vec3::Zero(), r, 0);
        one.add_particle(Vec3(4 * r, 0, 0), r, 0);
        try
          {
            one.validate();
            return dem::critical_time_step(one).limit;
          }
        catch (const std::exception &)
          {
            return std::numeric_limits<double>::quiet_NaN(); // cannot be computed
          }
      };
      const double g = probe.gravity.norm(), f = scene.time.max_overlap_fraction;
      for (std::size_t a = 0; a < n_mat; ++a)
        for (const double r : {lo[a], hi[a]})
          {
            if (!(r > 0) || !std::isfinite(r))
              continue;
            const dem::Material &m = probe.materials[a];
            const std::string sec = "Material " + std::to_string(a + 1);
            const double t = step_of(m, r);
            if (!(t > 0) || !std::isfinite(t))
              {
                const double t1 = step_of(m, 1.0);
                const bool radius_at_fault = t1 > 0 && std::isfinite(t1);
                const std::string entry = radius_at_fault
                                              ? radius_entry(scene, m.name, r,
                                                             scene.coarse_graining.scale_factor)
                                              : sec + "/Young modulus";
                throw blame(entry, radius_at_fault ? format(r) : format(m.young_modulus),
                            "makes the contact degenerate: the critical time step of material '" +
                                m.name + "' at r = " + format(r) + " m " +
                                (std::isnan(t) ? std::string("cannot be computed")
                                               : "is " + format(t) + " s") +
                                " (its stiffness or mass over- or underflows a double)",
                            radius_at_fault
                                ? "a radius whose mass 4/3 pi r^3 RO and stiffness are finite "
                                  "and non-zero"
                                : "a Young modulus and density whose contact stiffness and mass "
                                  "are finite and non-zero");
              }
            if (!(g > 0) || !(f > 0))
              continue;
            // the heaviest sphere of the material resting on a rigid wall: the elastic force at
            // the blow-up overlap f·r must at least carry its weight m g
            if (r != hi[a])
              continue;
            const auto c = dem::make_coefficients(probe.contact, probe.contact.particle, m, nullptr);
            const double weight = 4.0 / 3.0 * std::numbers::pi * r * r * r * m.density * g;
            const bool hertz = probe.contact.normal == dem::NormalModel::hertz;
            const double carried =
                hertz ? dem::contact::normal::Hertz::response(c, r, f * r).elastic_force
                      : dem::contact::normal::LinearLsDyna::response(
                            c, dem::contact::normal::LinearLsDyna::wall_parameter(c, r, r), f * r)
                            .elastic_force;
            if (carried >= weight)
              continue;
            const double factor = weight / carried;
            const double normk = probe.contact.particle.normk;
            throw blame(sec + "/Young modulus", format(m.young_modulus),
                        "too soft to carry the particles' own weight: a sphere of r = " +
                            format(r) + " m weighs " + format(weight) +
                            " N, its contact with a wall holds " + format(carried) +
                            " N at the blow-up overlap " + format(f) + " r",
                        "Young modulus >= " + format(factor * m.young_modulus) + " Pa" +
                            (hertz || normk < 0
                                 ? std::string()
                                 : ", or Contact/NORMK >= " + format(factor * normk)));
          }
    }
  } // namespace

  dem::ContactModel contact_model(const Scene &scene)
  {
    dem::ContactModel c;
    c.normal = scene.contact.normal == NormalLaw::hertz ? dem::NormalModel::hertz
                                                        : dem::NormalModel::linear_lsdyna;
    c.sign = scene.contact.sign == ForceSign::tensile_allowed
                 ? dem::NormalForceSign::tensile_allowed
                 : dem::NormalForceSign::repulsive_only;
    c.lever_arm = scene.contact.lever_arm == LeverArmSpec::contact_point
                    ? dem::LeverArm::contact_point
                    : dem::LeverArm::radius;
    c.rolling_radius = scene.contact.rolling_radius == RollingRadiusSpec::effective
                         ? dem::RollingRadius::effective
                         : dem::RollingRadius::particle;
    c.rolling_model = scene.contact.rolling_model == RollingModelSpec::epsd
                        ? dem::RollingModel::epsd
                        : dem::RollingModel::constant_torque;
    c.rolling_damping = scene.contact.rolling_damping;
    c.particle = interaction(scene.contact.control.particle);
    c.capillary.wet = scene.contact.control.cap == 1;
    c.capillary.surface_tension = scene.contact.control.gamma;
    c.capillary.volume_fraction = scene.contact.control.capvol;
    c.capillary.contact_angle = scene.contact.control.capang;
    return c;
  }

  BuiltScene build_scene(const Scene &scene, const std::filesystem::path &scene_file,
                         const SourceMap *source, std::vector<dem::MeshWall> structure_surfaces)
  {
    const Blame blame{scene_file.string(), source};
    const std::filesystem::path base = scene_file.parent_path();
    BuiltScene built;
    dem::System &s = built.system;


    for (const MaterialSpec &m : scene.materials)
      {
        s.add_material({m.name, m.young_modulus, m.poisson_ratio, m.density});
        built.conventions.push_back(m.mass_convention == MassConvention::volume
                                        ? dem::MassConvention::volume
                                        : dem::MassConvention::density);
      }
    s.contact = contact_model(scene);
    s.gravity = eigen(scene.gravity);

    // largest radius anything can insert, for grids and the mesh broad phase
    const double scale = scene.coarse_graining.scale_factor;
    double r_max = 0.0, r_min = std::numeric_limits<double>::infinity();
    for (const InsertionSpec &in : scene.insertions)
      if (in.kind == InsertionSpec::Kind::list)
        for (const ParticleRecord &p : in.particles)
          r_max = std::max(r_max, p.radius * scale);
      else if (in.kind != InsertionSpec::Kind::csv)
        {
          r_max = std::max(r_max, max_radius(in.size) * scale);
          r_min = std::min(r_min, min_radius(in.size) * scale);
        }

    try
      {
        for (std::size_t i = 0; i < scene.planes.size(); ++i)
          {
            const PlaneSpec &p = scene.planes[i];
            const std::string sec = "Plane wall " + std::to_string(i + 1);
            const Vec3 n = eigen(p.normal).normalized();
            dem::PlaneWall w;
            if (p.kind == PlaneSpec::Kind::infinite)
              w = dem::PlaneWall::infinite(eigen(p.origin), n);
            else
              {
                const Vec3 u = (eigen(p.u) - eigen(p.u).dot(n) * n).normalized();
                w = dem::PlaneWall::rectangle(eigen(p.origin), u, n.cross(u), p.half_extent_u,
                                              p.half_extent_v);
              }
            set_common(w, p.common, sec, scene, blame);
            // dem::PlaneServo, or a wall held until its release; the scene file checked them
            if (p.servo.mass > 0 || p.servo.release_time > 0)
              {
                w.servo.pressure = p.servo.pressure;
                w.servo.mass = p.servo.mass;
                w.servo.damping = p.servo.damping;
                w.servo.area = p.servo.area;
                for (std::size_t k = 0; k < p.servo.area_walls.size() && k < 4; ++k)
                  w.servo.area_planes[k] = int(p.servo.area_walls[k]) - 1;
                if (p.servo.release_time > 0)
                  w.servo.release_time = p.servo.release_time;
                w.servo.release_velocity = eigen(p.servo.release_velocity);
                w.servo.release_ramp = p.servo.release_ramp;
              }
            s.walls.planes.push_back(w);
          }
        for (std::size_t i = 0; i < scene.cylinders.size(); ++i)
          {
            const CylinderSpec &c = scene.cylinders[i];
            dem::CylinderWall w;
            set_common(w, c.common, "Cylinder wall " + std::to_string(i + 1), scene, blame);
            w.axis_point = eigen(c.axis_point);
            w.axis = eigen(c.axis).normalized();
            w.radius = c.radius;
            w.side = c.side == CylinderSpec::Side::inside ? dem::CylinderWall::Side::inside
                                                          : dem::CylinderWall::Side::outside;
            s.walls.cylinders.push_back(w);
          }
        for (std::size_t i = 0; i < scene.meshes.size(); ++i)
          {
            const MeshWallSpec &m = scene.meshes[i];
            const std::string sec = "Mesh wall " + std::to_string(i + 1);
            const std::filesystem::path stl = base / m.stl_file;
            dem::MeshWall w;
            try
              {
                // the tolerance is in metres, read_stl merges in the file's units (before Scale)
                w = dem::read_stl(stl.string(), m.merge_tolerance / m.scale);
              }
            catch (const dem::InvalidParameter &e)
              {
                throw blame(sec + "/STL file", m.stl_file, e.what(), "a readable STL file");
              }
            for (Vec3 &x : w.node_position)
              x = m.scale * x + eigen(m.translation);
            const std::string stl_name = w.name;
            set_common(w, m.common, sec, scene, blame);
            if (m.common.name.empty() && !stl_name.empty())
              w.name = stl_name;
            w.update_broad_phase(r_max > 0 ? r_max : 1.0);
            s.walls.meshes.push_back(std::move(w));
          }
        // the structures' coupled surfaces, after the scene's own walls (diagnostics columns)
        for (dem::MeshWall &w : structure_surfaces)
          {
            w.update_broad_phase(r_max > 0 ? r_max : 1.0);
            s.walls.meshes.push_back(std::move(w));
          }
        // surface probes watch a wall or structure by name: the names now known
        for (std::size_t k = 0; k < scene.probes.size(); ++k)
          {
            const ProbeSpec &q = scene.probes[k];
            if (q.kind != ProbeSpec::Kind::surface && q.kind != ProbeSpec::Kind::wall)
              continue;
            std::string names;
            bool known = false;
            const unsigned n_watched = q.kind == ProbeSpec::Kind::wall
                                           ? unsigned(s.walls.planes.size())
                                           : s.walls.n_walls(); // a wall probe: planes only
            for (unsigned w = 0; w < n_watched; ++w)
              {
                known = known || s.walls.common(w).name == q.wall;
                names += (names.empty() ? "" : ", ") + s.walls.common(w).name;
              }
            if (!known)
              throw blame("Probe " + std::to_string(k + 1) + "/Wall", q.wall,
                          q.kind == ProbeSpec::Kind::wall ? "no plane wall of this name"
                                                          : "no wall or structure of this name",
                          names.empty() ? "this scene has no such walls" : names);
          }
      }
    catch (const dem::InvalidParameter &e)
      {
        throw blame("", "", e.what());
      }

    // the initial insertions
    built.random = Random(scene.seed);
    OverlapGrid placed(2.0 * r_max); // 0 (CSV radii unknown yet): the grid takes them as they come
    for (std::size_t i = 0; i < scene.insertions.size(); ++i)
      {
        const InsertionSpec &in = scene.insertions[i];
        const std::string sec = "Insertion " + std::to_string(i + 1);
        const int material = material_index(scene, in.material, sec + "/Material", blame);
        if (material < 0)
          throw blame(sec + "/Material", "", "an insertion needs a material", "a material name");
        const InsertionContext where{blame.file, sec, base, [source](const std::string &path) {
                                       return source ? source->line_of(path) : std::size_t(0);
                                     }};
        if (in.kind == InsertionSpec::Kind::pour)
          {
            built.pours.push_back(
                {Pour(in, scale, scene.materials[material].density, s.walls, scene.gravity, where),
                 unsigned(material), built.conventions[material]});
            continue;
          }
        for (const ParticleRecord &p :
             insert_initial(in, scale, s.walls, built.random, placed, where))
          {
            s.add_particle(eigen(p.position), p.radius, unsigned(material), eigen(p.velocity),
                           built.conventions[material]);
            r_min = std::min(r_min, p.radius);
            r_max = std::max(r_max, p.radius);
          }
      }
    if (s.particles.n_particles() == 0 && built.pours.empty())
      throw blame("", "", "the scene has no particles", "at least one 'Insertion N' section");

    // a probe of an id no particle has would write an empty CSV; ids are given in insertion
    // order from 0, so without pours every id must be below the initial count
    if (built.pours.empty())
      for (std::size_t k = 0; k < scene.probes.size(); ++k)
        for (const std::uint64_t id : scene.probes[k].ids)
          if (id >= s.particles.n_particles())
            throw blame("Probe " + std::to_string(k + 1) + "/Ids", std::to_string(id),
                        "no particle has this id: the scene inserts " +
                            std::to_string(s.particles.n_particles()) +
                            " particles and no pour",
                        "ids 0 ... " + std::to_string(s.particles.n_particles() - 1));

    // coarse graining: the scale number of eq. (4) for the largest particle (the smallest S_n)
    if (!scene.coarse_graining.length_name.empty() && scene.coarse_graining.length > 0)
      {
        built.scale_number = scene.coarse_graining.length / r_max;
        if (built.scale_number < 10.0)
          built.warnings.push_back("scale number S_n = D/r = " + format(built.scale_number) +
                                   " for " + scene.coarse_graining.length_name +
                                   " D = " + format(scene.coarse_graining.length) +
                                   " m and the largest radius r = " + format(r_max) +
                                   " m is below 10 (eq. 4): fewer than 5 particles fit across D");
      }

    // Δt and skin for the whole run: the initial particles plus the extreme radii of every pour
    dem::System probe = s;
    for (const ScheduledPour &p : built.pours)
      for (const InsertionSpec &in : scene.insertions)
        if (in.kind == InsertionSpec::Kind::pour && in.material == scene.materials[p.material].name)
          for (const double r : {min_radius(in.size) * scale, max_radius(in.size) * scale})
            {
              // far apart and away from every wall: only their sizes matter here
              probe.add_particle(Vec3(1e9 + 10 * probe.particles.n_particles(), 1e9, 1e9) * 1.0, r,
                                 p.material, Vec3::Zero(), p.convention);
              built.pour_radii.push_back({r, p.material, p.convention});
              r_min = std::min(r_min, r);
            }
    try
      {
        probe.validate();
      }
    catch (const dem::InvalidParameter &e)
      {
        throw blame(e.parameter(), "", e.what());
      }
    check_contacts(scene, probe, blame);
    try
      {
        built.critical = dem::critical_time_step(probe);
      }
    catch (const dem::InvalidParameter &e)
      {
        throw blame(e.parameter(), "", e.what());
      }
    const double limit = built.critical.limit;
    if (scene.time.step_kind == TimeSpec::StepKind::absolute)
      {
        if (scene.time.time_step > limit)
          throw blame("Time/Time step", format(scene.time.time_step),
                      "above the critical time step " + format(limit) + " s (set by " +
                          built.critical.governing + "): the run would be unstable",
                      "Time step <= " + format(limit) +
                          " s, or Time step kind = critical_fraction");
        built.options.time_step = scene.time.time_step;
      }
    else
      built.options.time_step = scene.time.fraction * limit;
    assess_fraction(built, scene, blame);
    // the run counts its steps in 64-bit integers and t = n Δt in doubles: both stay exact up to
    // 2^53 steps, beyond that the count overflows (an End time of 1e15 s ran 0 steps, exit 0)
    if (const double n = scene.time.end_time / built.options.time_step; !(n < max_step_count))
      throw blame("Time/End time", format(scene.time.end_time),
                  "is " + format(n) + " steps of " + format(built.options.time_step) +
                      " s, more than 2^53 = " + format(max_step_count) +
                      " (the most a run counts exactly)",
                  "0 < End time <= " + format(max_step_count * built.options.time_step) + " s");
    built.options.skin = scene.time.skin > 0 ? scene.time.skin : 0.2 * r_min;
    built.options.n_threads = scene.time.n_threads;
    built.options.max_overlap_fraction = scene.time.max_overlap_fraction;
    return built;
  }
} // namespace app
