#include <app/scene.h>

#include <cstdio>
#include <optional>

namespace app
{
  namespace
  {
    std::string str(const double v)
    {
      char b[40];
      std::snprintf(b, sizeof b, "%.17g", v);
      return b;
    }
    std::string str(const Vector3 &v)
    {
      return str(v.x) + ", " + str(v.y) + ", " + str(v.z);
    }
    template <class E> std::string str(const E e) requires std::is_enum_v<E>
    {
      return std::to_string(static_cast<int>(e));
    }
    std::string str(const std::string &s)
    {
      return "\"" + s + "\"";
    }
    template <class I> std::string str(const I i) requires std::is_integral_v<I>
    {
      return std::to_string(i);
    }

    /// Collects the first difference found; later checks are skipped once one is found.
    struct Differ
    {
      std::optional<std::string> first;

      template <class V> void field(const std::string &path, const V &a, const V &b)
      {
        if (!first && !(a == b))
          first = path + ": " + str(a) + " vs " + str(b);
      }
      template <class V, class F>
      void list(const std::string &path, const std::vector<V> &a, const std::vector<V> &b, F each)
      {
        if (first)
          return;
        if (a.size() != b.size())
          {
            first = path + ": " + std::to_string(a.size()) + " vs " + std::to_string(b.size()) +
                    " entries";
            return;
          }
        for (std::size_t i = 0; i < a.size() && !first; ++i)
          each(path + "[" + std::to_string(i) + "]", a[i], b[i]);
      }

      void interaction(const std::string &p, const InteractionSpec &a, const InteractionSpec &b)
      {
        field(p + ".ndamp", a.ndamp, b.ndamp);
        field(p + ".tdamp", a.tdamp, b.tdamp);
        field(p + ".fric", a.fric, b.fric);
        field(p + ".fricr", a.fricr, b.fricr);
        field(p + ".normk", a.normk, b.normk);
        field(p + ".sheark", a.sheark, b.sheark);
        field(p + ".restitution", a.restitution, b.restitution);
      }
      void common(const std::string &p, const WallCommonSpec &a, const WallCommonSpec &b)
      {
        field(p + ".name", a.name, b.name);
        interaction(p + ".coupling", a.coupling, b.coupling);
        field(p + ".material", a.material, b.material);
        field(p + ".velocity", a.velocity, b.velocity);
        field(p + ".angular_velocity", a.angular_velocity, b.angular_velocity);
        field(p + ".pivot", a.pivot, b.pivot);
        field(p + ".surface_velocity", a.surface_velocity, b.surface_velocity);
      }
    };
  } // namespace

  std::string compare(const Scene &a, const Scene &b)
  {
    Differ d;
    d.field("title", a.title, b.title);
    d.list("materials", a.materials, b.materials,
           [&](const std::string &p, const MaterialSpec &x, const MaterialSpec &y) {
             d.field(p + ".name", x.name, y.name);
             d.field(p + ".young_modulus", x.young_modulus, y.young_modulus);
             d.field(p + ".poisson_ratio", x.poisson_ratio, y.poisson_ratio);
             d.field(p + ".density", x.density, y.density);
             d.field(p + ".mass_convention", x.mass_convention, y.mass_convention);
           });
    d.field("contact.normal", a.contact.normal, b.contact.normal);
    d.field("contact.sign", a.contact.sign, b.contact.sign);
    d.field("contact.lever_arm", a.contact.lever_arm, b.contact.lever_arm);
    d.field("contact.rolling_radius", a.contact.rolling_radius, b.contact.rolling_radius);
    d.field("contact.rolling_model", a.contact.rolling_model, b.contact.rolling_model);
    d.field("contact.rolling_damping", a.contact.rolling_damping, b.contact.rolling_damping);
    d.interaction("contact.control.particle", a.contact.control.particle,
                  b.contact.control.particle);
    d.field("contact.control.cap", a.contact.control.cap, b.contact.control.cap);
    d.field("contact.control.mxnsc", a.contact.control.mxnsc, b.contact.control.mxnsc);
    d.field("contact.control.gamma", a.contact.control.gamma, b.contact.control.gamma);
    d.field("contact.control.capvol", a.contact.control.capvol, b.contact.control.capvol);
    d.field("contact.control.capang", a.contact.control.capang, b.contact.control.capang);
    d.list("planes", a.planes, b.planes,
           [&](const std::string &p, const PlaneSpec &x, const PlaneSpec &y) {
             d.common(p, x.common, y.common);
             d.field(p + ".kind", x.kind, y.kind);
             d.field(p + ".origin", x.origin, y.origin);
             d.field(p + ".normal", x.normal, y.normal);
             d.field(p + ".u", x.u, y.u);
             d.field(p + ".half_extent_u", x.half_extent_u, y.half_extent_u);
             d.field(p + ".half_extent_v", x.half_extent_v, y.half_extent_v);
             d.field(p + ".servo.pressure", x.servo.pressure, y.servo.pressure);
             d.field(p + ".servo.mass", x.servo.mass, y.servo.mass);
             d.field(p + ".servo.damping", x.servo.damping, y.servo.damping);
             d.field(p + ".servo.area", x.servo.area, y.servo.area);
             d.list(p + ".servo.area_walls", x.servo.area_walls, y.servo.area_walls,
                    [&](const std::string &q, const unsigned a, const unsigned b) {
                      d.field(q, a, b);
                    });
             d.field(p + ".servo.release_time", x.servo.release_time, y.servo.release_time);
             d.field(p + ".servo.release_velocity", x.servo.release_velocity,
                     y.servo.release_velocity);
             d.field(p + ".servo.release_ramp", x.servo.release_ramp, y.servo.release_ramp);
           });
    d.list("cylinders", a.cylinders, b.cylinders,
           [&](const std::string &p, const CylinderSpec &x, const CylinderSpec &y) {
             d.common(p, x.common, y.common);
             d.field(p + ".axis_point", x.axis_point, y.axis_point);
             d.field(p + ".axis", x.axis, y.axis);
             d.field(p + ".radius", x.radius, y.radius);
             d.field(p + ".side", x.side, y.side);
           });
    d.list("meshes", a.meshes, b.meshes,
           [&](const std::string &p, const MeshWallSpec &x, const MeshWallSpec &y) {
             d.common(p, x.common, y.common);
             d.field(p + ".stl_file", x.stl_file, y.stl_file);
             d.field(p + ".scale", x.scale, y.scale);
             d.field(p + ".translation", x.translation, y.translation);
             d.field(p + ".merge_tolerance", x.merge_tolerance, y.merge_tolerance);
           });
    d.field("gravity", a.gravity, b.gravity);
    d.field("time.end_time", a.time.end_time, b.time.end_time);
    d.field("time.step_kind", a.time.step_kind, b.time.step_kind);
    d.field("time.fraction", a.time.fraction, b.time.fraction);
    d.field("time.time_step", a.time.time_step, b.time.time_step);
    d.field("time.skin", a.time.skin, b.time.skin);
    d.field("time.n_threads", a.time.n_threads, b.time.n_threads);
    d.field("time.max_overlap_fraction", a.time.max_overlap_fraction, b.time.max_overlap_fraction);
    d.field("output.directory", a.output.directory, b.output.directory);
    d.field("output.vtu_interval", a.output.vtu_interval, b.output.vtu_interval);
    d.field("output.diagnostics_interval", a.output.diagnostics_interval,
            b.output.diagnostics_interval);
    d.field("output.checkpoint_interval", a.output.checkpoint_interval,
            b.output.checkpoint_interval);
    d.field("seed", a.seed, b.seed);
    d.list("insertions", a.insertions, b.insertions,
           [&](const std::string &p, const InsertionSpec &x, const InsertionSpec &y) {
             d.field(p + ".name", x.name, y.name);
             d.field(p + ".kind", x.kind, y.kind);
             d.field(p + ".material", x.material, y.material);
             const SizeDistribution &s = x.size, &t = y.size;
             d.field(p + ".size.kind", s.kind, t.kind);
             d.field(p + ".size.radius", s.radius, t.radius);
             d.field(p + ".size.min_radius", s.min_radius, t.min_radius);
             d.field(p + ".size.max_radius", s.max_radius, t.max_radius);
             d.field(p + ".size.mean_radius", s.mean_radius, t.mean_radius);
             d.field(p + ".size.std_dev", s.std_dev, t.std_dev);
             d.field(p + ".size.median_radius", s.median_radius, t.median_radius);
             d.field(p + ".size.log_std_dev", s.log_std_dev, t.log_std_dev);
             d.list(p + ".size.sieve", s.sieve, t.sieve,
                    [&](const std::string &q, const SieveClass &u, const SieveClass &v) {
                      d.field(q + ".min_radius", u.min_radius, v.min_radius);
                      d.field(q + ".max_radius", u.max_radius, v.max_radius);
                      d.field(q + ".mass_fraction", u.mass_fraction, v.mass_fraction);
                    });
             d.field(p + ".velocity", x.velocity, y.velocity);
             d.list(p + ".particles", x.particles, y.particles,
                    [&](const std::string &q, const ParticleRecord &u, const ParticleRecord &v) {
                      d.field(q + ".position", u.position, v.position);
                      d.field(q + ".radius", u.radius, v.radius);
                      d.field(q + ".velocity", u.velocity, v.velocity);
                    });
             d.field(p + ".csv_file", x.csv_file, y.csv_file);
             d.field(p + ".lattice_origin", x.lattice_origin, y.lattice_origin);
             d.field(p + ".lattice_spacing", x.lattice_spacing, y.lattice_spacing);
             d.field(p + ".n_x", x.n_x, y.n_x);
             d.field(p + ".n_y", x.n_y, y.n_y);
             d.field(p + ".n_z", x.n_z, y.n_z);
             d.field(p + ".box_min", x.box_min, y.box_min);
             d.field(p + ".box_max", x.box_max, y.box_max);
             d.field(p + ".cylinder_base", x.cylinder_base, y.cylinder_base);
             d.field(p + ".cylinder_axis", x.cylinder_axis, y.cylinder_axis);
             d.field(p + ".cylinder_radius", x.cylinder_radius, y.cylinder_radius);
             d.field(p + ".cylinder_height", x.cylinder_height, y.cylinder_height);
             d.field(p + ".target", x.target, y.target);
             d.field(p + ".count", x.count, y.count);
             d.field(p + ".solid_fraction", x.solid_fraction, y.solid_fraction);
             d.field(p + ".inlet_centre", x.inlet_centre, y.inlet_centre);
             d.field(p + ".inlet_u", x.inlet_u, y.inlet_u);
             d.field(p + ".inlet_v", x.inlet_v, y.inlet_v);
             d.field(p + ".inlet_half_u", x.inlet_half_u, y.inlet_half_u);
             d.field(p + ".inlet_half_v", x.inlet_half_v, y.inlet_half_v);
             d.field(p + ".rate_kind", x.rate_kind, y.rate_kind);
             d.field(p + ".rate", x.rate, y.rate);
             d.field(p + ".start_time", x.start_time, y.start_time);
             d.field(p + ".stop_time", x.stop_time, y.stop_time);
             d.field(p + ".insertion_interval", x.insertion_interval, y.insertion_interval);
             d.field(p + ".max_particles", x.max_particles, y.max_particles);
           });
    d.field("coarse_graining.scale_factor", a.coarse_graining.scale_factor,
            b.coarse_graining.scale_factor);
    d.field("coarse_graining.length_name", a.coarse_graining.length_name,
            b.coarse_graining.length_name);
    d.field("coarse_graining.length", a.coarse_graining.length, b.coarse_graining.length);
    d.list("probes", a.probes, b.probes,
           [&](const std::string &p, const ProbeSpec &x, const ProbeSpec &y) {
             d.field(p + ".name", x.name, y.name);
             d.field(p + ".every_n_steps", x.every_n_steps, y.every_n_steps);
             if (!d.first && x.ids != y.ids)
               d.first = p + ".ids differ";
           });
    d.list("probes", a.probes, b.probes,
           [&](const std::string &p, const ProbeSpec &x, const ProbeSpec &y) {
             d.field(p + ".kind", x.kind, y.kind);
             d.field(p + ".structure", x.structure, y.structure);
             d.field(p + ".point", x.point, y.point);
             d.field(p + ".end_point", x.end_point, y.end_point);
             d.field(p + ".normal", x.normal, y.normal);
             d.field(p + ".thickness", x.thickness, y.thickness);
             d.field(p + ".n_points", x.n_points, y.n_points);
           });
    d.list("outlets", a.outlets, b.outlets,
           [&](const std::string &p, const OutletSpec &x, const OutletSpec &y) {
             d.field(p + ".name", x.name, y.name);
             d.field(p + ".point", x.point, y.point);
             d.field(p + ".normal", x.normal, y.normal);
             d.field(p + ".every_n_steps", x.every_n_steps, y.every_n_steps);
           });
    d.list("structures", a.structures, b.structures,
           [&](const std::string &p, const StructureSpec &x, const StructureSpec &y) {
             d.field(p + ".name", x.name, y.name);
             if (!d.first && !(x == y))
               d.first = p + " differ (an entry other than the name)";
           });
    if (!d.first && !(a == b))
      d.first = "scenes differ in a field compare() does not name (a bug in compare())";
    return d.first.value_or("");
  }
} // namespace app
