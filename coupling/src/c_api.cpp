#include <coupling/c_api.h>
#include <coupling/staggered_scheme.h>
#include <coupling/structure_plugin.h>

#include <dem/core/error.h>
#include <dem/system/stepper.h>
#include <dem/system/system.h>

#include <exception>
#include <memory>
#include <new>
#include <stdexcept>
#include <string>
#include <vector>

namespace
{
  thread_local std::string last_error;

  /// A callback of the C structure returned non-zero.
  class CallbackFailed : public std::runtime_error
  {
  public:
    using std::runtime_error::runtime_error;
  };

  /// The C table seen as a StructurePlugin: arrays of dem::Vec3 are contiguous triples of doubles.
  class CallbackPlugin final : public coupling::StructurePlugin
  {
  public:
    explicit CallbackPlugin(const demfem_structure &s) : s_(s)
    {
      if (!s.n_nodes || !s.n_faces || !s.faces || !s.node_positions || !s.node_velocities ||
          !s.node_masses || !s.set_node_loads || !s.stable_time_step || !s.advance)
        throw dem::InvalidParameter("demfem_structure", "every callback must be set (one is NULL)");
    }

    std::size_t n_nodes() const override { return s_.n_nodes(s_.user_data); }
    std::size_t n_faces() const override { return s_.n_faces(s_.user_data); }

    void faces(std::span<coupling::SurfaceFace> faces) const override
    {
      std::vector<std::uint32_t> nodes(4 * faces.size(), 0), count(faces.size(), 0);
      std::vector<std::int64_t> ids(faces.size(), -1);
      check(s_.faces(s_.user_data, nodes.data(), count.data(), ids.data()), "faces");
      for (std::size_t f = 0; f < faces.size(); ++f)
        {
          faces[f].n_nodes = count[f];
          faces[f].id = ids[f];
          for (unsigned int i = 0; i < 4; ++i)
            faces[f].nodes[i] = i < count[f] ? nodes[4 * f + i] : 0;
        }
    }

    void node_positions(std::span<dem::Vec3> x) const override
    {
      check(s_.node_positions(s_.user_data, x.data()->data()), "node_positions");
    }
    void node_velocities(std::span<dem::Vec3> v) const override
    {
      check(s_.node_velocities(s_.user_data, v.data()->data()), "node_velocities");
    }
    void node_masses(std::span<double> m) const override
    {
      check(s_.node_masses(s_.user_data, m.data()), "node_masses");
    }
    void set_node_loads(std::span<const dem::Vec3> f) override
    {
      check(s_.set_node_loads(s_.user_data, f.data()->data()), "set_node_loads");
    }
    double stable_time_step() const override { return s_.stable_time_step(s_.user_data); }
    void advance(const double dt) override { check(s_.advance(s_.user_data, dt), "advance"); }

  private:
    static void check(const int rc, const char *what)
    {
      if (rc != 0)
        throw CallbackFailed(std::string("structure callback ") + what + " returned " +
                             std::to_string(rc));
    }
    demfem_structure s_;
  };

  static_assert(sizeof(dem::Vec3) == 3 * sizeof(double), "Vec3 arrays must be flat triples");

  dem::InteractionParameters to_cpp(const demfem_contact_parameters &p)
  {
    dem::InteractionParameters q;
    q.ndamp = p.ndamp;
    q.tdamp = p.tdamp;
    q.fric = p.fric;
    q.fricr = p.fricr;
    q.normk = p.normk;
    q.sheark = p.sheark;
    q.restitution = p.restitution;
    return q;
  }

  dem::Vec3 vec(const double *a)
  {
    return a ? dem::Vec3(a[0], a[1], a[2]) : dem::Vec3::Zero();
  }

  /// Runs f, turning exceptions into a status and the thread's last error.
  template <class F> demfem_status guarded(F &&f)
  {
    try
      {
        f();
        last_error.clear();
        return DEMFEM_OK;
      }
    catch (const dem::InvalidParameter &e)
      {
        last_error = e.what();
        return DEMFEM_INVALID_PARAMETER;
      }
    catch (const dem::BlowUp &e)
      {
        last_error = e.what();
        return DEMFEM_BLOW_UP;
      }
    catch (const CallbackFailed &e)
      {
        last_error = e.what();
        return DEMFEM_CALLBACK_FAILED;
      }
    catch (const std::exception &e)
      {
        last_error = e.what();
        return DEMFEM_ERROR;
      }
    catch (...)
      {
        last_error = "unknown error";
        return DEMFEM_ERROR;
      }
  }
} // namespace

struct demfem_scene
{
  dem::System system;
  std::unique_ptr<CallbackPlugin> plugin;
  std::unique_ptr<coupling::StaggeredScheme> scheme;
  std::unique_ptr<dem::Stepper> stepper; ///< when nothing is coupled
};

namespace
{
  void require_scene(const demfem_scene *s)
  {
    if (!s)
      throw dem::InvalidParameter("scene", "the scene handle is NULL");
  }
  void require_not_coupled(const demfem_scene *s)
  {
    require_scene(s);
    if (s->scheme || s->stepper)
      throw dem::InvalidParameter("scene", "the scene is already running; add particles, walls "
                                           "and materials before coupling or advancing");
  }
} // namespace

extern "C"
{
  void demfem_contact_parameters_default(demfem_contact_parameters *p)
  {
    if (!p)
      return;
    const dem::InteractionParameters d;
    *p = {d.ndamp, d.tdamp, d.fric, d.fricr, d.normk, d.sheark, d.restitution};
  }

  void demfem_coupling_options_default(demfem_coupling_options *o)
  {
    if (!o)
      return;
    const coupling::StaggeredOptions d;
    const dem::StepperOptions ds;
    o->structure_step = d.structure_step;
    o->structure_step_fraction = d.structure_step_fraction;
    o->dem_time_step = ds.time_step;
    o->dem_time_step_fraction = ds.time_step_fraction;
    demfem_contact_parameters_default(&o->surface);
    o->surface_material = d.surface_material;
    o->over_limit = DEMFEM_REFUSE;
  }

  const char *demfem_last_error(void)
  {
    return last_error.c_str();
  }

  demfem_scene *demfem_scene_create(void)
  {
    return new (std::nothrow) demfem_scene;
  }

  void demfem_scene_destroy(demfem_scene *scene)
  {
    delete scene;
  }

  demfem_status demfem_scene_add_material(demfem_scene *scene, const char *name,
                                          double young_modulus, double poisson_ratio,
                                          double density, unsigned int *index)
  {
    return guarded([&] {
      require_not_coupled(scene);
      const unsigned int k = scene->system.add_material(
          {name ? name : "material", young_modulus, poisson_ratio, density});
      if (index)
        *index = k;
    });
  }

  demfem_status demfem_scene_set_contact(demfem_scene *scene, demfem_normal_model model,
                                         const demfem_contact_parameters *particle)
  {
    return guarded([&] {
      require_not_coupled(scene);
      if (model != DEMFEM_LINEAR_LSDYNA && model != DEMFEM_HERTZ)
        throw dem::InvalidParameter("normal model", double(model),
                                    "DEMFEM_LINEAR_LSDYNA (0) or DEMFEM_HERTZ (1)");
      scene->system.contact.normal =
          model == DEMFEM_HERTZ ? dem::NormalModel::hertz : dem::NormalModel::linear_lsdyna;
      if (particle)
        scene->system.contact.particle = to_cpp(*particle);
    });
  }

  demfem_status demfem_scene_set_gravity(demfem_scene *scene, const double g[3])
  {
    return guarded([&] {
      require_not_coupled(scene);
      scene->system.gravity = vec(g);
    });
  }

  demfem_status demfem_scene_add_particle(demfem_scene *scene, const double position[3],
                                          double radius, unsigned int material,
                                          const double velocity[3], uint64_t *id)
  {
    return guarded([&] {
      require_not_coupled(scene);
      if (!position)
        throw dem::InvalidParameter("particle position", "NULL");
      const dem::Index slot =
          scene->system.add_particle(vec(position), radius, material, vec(velocity));
      if (id)
        *id = scene->system.particles.id[slot];
    });
  }

  demfem_status demfem_scene_add_plane(demfem_scene *scene, const double origin[3],
                                       const double normal[3],
                                       const demfem_contact_parameters *coupling)
  {
    return guarded([&] {
      require_not_coupled(scene);
      if (!origin || !normal)
        throw dem::InvalidParameter("plane", "origin and normal must not be NULL");
      dem::PlaneWall w = dem::PlaneWall::infinite(vec(origin), vec(normal));
      w.name = "plane " + std::to_string(scene->system.walls.planes.size());
      if (coupling)
        w.coupling = to_cpp(*coupling);
      scene->system.walls.planes.push_back(w);
    });
  }

  demfem_status demfem_scene_couple(demfem_scene *scene, const demfem_structure *structure,
                                    const demfem_coupling_options *options)
  {
    return guarded([&] {
      require_not_coupled(scene);
      if (!structure)
        throw dem::InvalidParameter("structure", "the callback table is NULL");
      demfem_coupling_options o;
      demfem_coupling_options_default(&o);
      if (options)
        o = *options;
      dem::StepperOptions dem_options;
      dem_options.time_step = o.dem_time_step;
      dem_options.time_step_fraction = o.dem_time_step_fraction;
      coupling::StaggeredOptions so;
      so.structure_step = o.structure_step;
      so.structure_step_fraction = o.structure_step_fraction;
      so.surface = to_cpp(o.surface);
      so.surface_material = o.surface_material;
      so.over_limit =
          o.over_limit == DEMFEM_WARN ? coupling::OverLimit::warn : coupling::OverLimit::refuse;
      auto plugin = std::make_unique<CallbackPlugin>(*structure);
      scene->scheme =
          std::make_unique<coupling::StaggeredScheme>(scene->system, *plugin, dem_options, so);
      scene->plugin = std::move(plugin);
    });
  }

  demfem_status demfem_scene_advance(demfem_scene *scene, unsigned long n_steps)
  {
    return guarded([&] {
      require_scene(scene);
      if (scene->scheme)
        scene->scheme->advance(n_steps);
      else
        {
          if (!scene->stepper)
            scene->stepper = dem::make_stepper(scene->system);
          scene->stepper->step(n_steps);
        }
    });
  }

  double demfem_scene_time(const demfem_scene *scene)
  {
    return scene ? scene->system.time : 0.0;
  }

  demfem_status demfem_scene_step_sizes(const demfem_scene *scene, double *structure_step,
                                        unsigned long *n_substeps, double *coupled_limit)
  {
    return guarded([&] {
      require_scene(scene);
      if (!scene->scheme)
        throw dem::InvalidParameter("scene", "no structure is coupled");
      if (structure_step)
        *structure_step = scene->scheme->structure_step();
      if (n_substeps)
        *n_substeps = scene->scheme->n_substeps();
      if (coupled_limit)
        *coupled_limit = scene->scheme->coupled_stable_step().limit;
    });
  }

  demfem_status demfem_scene_particle_state(const demfem_scene *scene, uint64_t id,
                                            double position[3], double velocity[3])
  {
    return guarded([&] {
      require_scene(scene);
      const dem::ParticleStore &p = scene->system.particles;
      const dem::Index slot = p.slot_of(id); // throws for an unknown id
      for (int d = 0; d < 3; ++d)
        {
          if (position)
            position[d] = p.position[slot][d];
          if (velocity)
            velocity[d] = p.velocity[slot][d];
        }
    });
  }

  demfem_status demfem_scene_interface_energy(const demfem_scene *scene,
                                              demfem_interface_energy *energy)
  {
    return guarded([&] {
      require_scene(scene);
      if (!scene->scheme)
        throw dem::InvalidParameter("scene", "no structure is coupled");
      if (!energy)
        throw dem::InvalidParameter("energy", "NULL");
      const coupling::InterfaceEnergy &e = scene->scheme->energy();
      *energy = {e.work_on_particles, e.work_on_structure, e.error()};
    });
  }

  demfem_status demfem_scene_surface_load(const demfem_scene *scene, double load[3])
  {
    return guarded([&] {
      require_scene(scene);
      if (!scene->scheme)
        throw dem::InvalidParameter("scene", "no structure is coupled");
      if (!load)
        throw dem::InvalidParameter("load", "NULL");
      const dem::Vec3 f = scene->scheme->total_average_load();
      for (int d = 0; d < 3; ++d)
        load[d] = f[d];
    });
  }
}
