#include <coupling/load_mapping.h>
#include <coupling/staggered_scheme.h>

#include <dem/core/error.h>
#include <dem/system/system.h>
#include <dem/system/time_step.h>
#include <dem/walls/mesh_wall.h>

#include <cmath>
#include <iostream>
#include <limits>
#include <ostream>
#include <sstream>

namespace coupling
{
  namespace
  {
    std::string seconds(const double t)
    {
      std::ostringstream s;
      s.precision(6);
      s << t << " s";
      return s.str();
    }
  } // namespace

  StaggeredScheme::StaggeredScheme(dem::System &system, StructurePlugin &plugin,
                                   const dem::StepperOptions &dem_options,
                                   const StaggeredOptions &options)
      : system_(system), plugin_(plugin), time_(system.time)
  {
    const std::size_t n = plugin.n_nodes();
    if (n == 0 || plugin.n_faces() == 0)
      throw dem::InvalidParameter("structure surface", "the plugin reports no node or no face");
    faces_.resize(plugin.n_faces());
    plugin.faces(faces_);
    x_.resize(n);
    v_.resize(n);
    x_next_.resize(n);
    plugin.node_positions(x_);
    plugin.node_velocities(v_);
    sum_load_.assign(n, dem::Vec3::Zero());
    average_load_.assign(n, dem::Vec3::Zero());

    // the surface becomes a mesh wall of the DEM system
    dem::MeshWall wall;
    wall.name = options.surface_name;
    wall.coupling = options.surface;
    wall.material = options.surface_material;
    wall.node_position = x_;
    wall.node_velocity = v_;
    wall.faces.reserve(faces_.size());
    for (const SurfaceFace &f : faces_)
      wall.faces.push_back({f.nodes, f.n_nodes, f.id});
    wall.node_load.assign(n, dem::Vec3::Zero());
    wall.prescribed_motion = false; // the scheme moves the nodes, not MeshWall::advance()
    wall.validate();

    system.walls.meshes.push_back(std::move(wall));
    mesh_index_ = system.walls.meshes.size() - 1;
    try
      {
        // Δt_d: the DEM's own step, of the scene that now includes the surface
        system.validate();
        const dem::CriticalTimeStep critical = dem::critical_time_step(system);
        double dt_d = dem_options.time_step;
        if (dt_d == 0.0)
          {
            dem::require_in_range("time step fraction", dem_options.time_step_fraction, 1e-12, 1.0,
                                  "0 < fraction <= 1 of the critical step");
            dt_d = dem_options.time_step_fraction * critical.limit;
          }

        // Δt_s: given, or the plugin's, or one DEM step for a surface without a limit of its own
        const double own = plugin.stable_time_step();
        if (options.structure_step > 0.0)
          structure_step_ = options.structure_step;
        else
          {
            dem::require_in_range("structure step fraction", options.structure_step_fraction, 1e-12,
                                  1.0, "0 < fraction <= 1 of the structure's stable step");
            structure_step_ = std::isfinite(own) ? options.structure_step_fraction * own : dt_d;
          }
        if (!(structure_step_ > 0.0) || !std::isfinite(structure_step_))
          throw dem::InvalidParameter("structure time step", structure_step_, "dt_s > 0 [s]");
        if (structure_step_ > own)
          throw dem::InvalidParameter("structure time step", structure_step_,
                                      "0 < dt_s <= " + seconds(own) +
                                          ", the structure's own stable step");

        coupled_ =
            coupling::coupled_stable_step(system, plugin, options.surface, options.surface_material,
                                          options.hertz_reference_overlap);
        if (structure_step_ > coupled_.limit)
          {
            std::ostringstream range;
            range.precision(6);
            range << "0 < dt_s <= " << coupled_.limit << " s, the coupled stable step ("
                  << coupled_.governing << "); dt_s is " << structure_step_ / coupled_.limit
                  << " times the limit";
            if (options.over_limit == OverLimit::refuse)
              throw dem::InvalidParameter("structure time step", structure_step_, range.str());
            const std::string message = "warning: structure time step " + seconds(structure_step_) +
                                        " exceeds " + range.str();
            if (options.warning)
              options.warning(message);
            else
              std::cerr << message << '\n';
          }

        // m = ceil(Δt_s/Δt_d); a ratio within round-off of an integer is that integer
        const double ratio = structure_step_ / dt_d;
        n_substeps_ = static_cast<unsigned long>(std::max(1.0, std::ceil(ratio * (1.0 - 1e-12))));
        dem::StepperOptions o = dem_options;
        o.time_step = structure_step_ / double(n_substeps_);
        stepper_ = dem::make_stepper(system, o);
        stepper_->step(0); // first forces, with the surface at x⁰
      }
    catch (...)
      {
        system.walls.meshes.pop_back();
        throw;
      }
  }

  StaggeredScheme::~StaggeredScheme() = default;

  dem::MeshWall &StaggeredScheme::surface()
  {
    return system_.walls.meshes[mesh_index_];
  }

  const dem::MeshWall &StaggeredScheme::surface() const
  {
    return system_.walls.meshes[mesh_index_];
  }

  dem::Vec3 StaggeredScheme::total_average_load() const
  {
    return total_load(average_load_);
  }

  void StaggeredScheme::advance(const unsigned long n_steps)
  {
    const std::size_t n = x_.size();
    const double dt_d = structure_step_ / double(n_substeps_);
    for (unsigned long s = 0; s < n_steps; ++s)
      {
        // 1. the surface state x^n, v^n
        plugin_.node_positions(x_);
        plugin_.node_velocities(v_);
        for (std::size_t i = 0; i < n; ++i)
          sum_load_[i].setZero();

        // 2. m DEM sub-steps; sub-step k (1 ≤ k ≤ m) evaluates its forces at t^n + kΔt_d, after
        //    the drift, so the surface is put there first: x^n + v^n·kΔt_d (the stepper rebuilds
        //    the mesh's broad phase after its drift)
        double w_particles = 0.0;
        for (unsigned long k = 1; k <= n_substeps_; ++k)
          {
            dem::MeshWall &wall = surface();
            const double tau = double(k) * dt_d;
            for (std::size_t i = 0; i < n; ++i)
              {
                wall.node_position[i] = x_[i] + tau * v_[i];
                wall.node_velocity[i] = v_[i];
              }
            stepper_->step(1);
            const dem::MeshWall &after = surface();
            double power = 0.0; // of the faces on the particles
            for (std::size_t i = 0; i < n; ++i)
              {
                sum_load_[i] += after.node_load[i];
                power -= after.node_load[i].dot(v_[i]);
              }
            w_particles += power * dt_d;
          }

        // 3. the averaged loads to the structure; 4. it advances
        for (std::size_t i = 0; i < n; ++i)
          average_load_[i] = sum_load_[i] / double(n_substeps_);
        plugin_.set_node_loads(average_load_);
        plugin_.advance(structure_step_);
        plugin_.node_positions(x_next_);
        double w_structure = 0.0;
        for (std::size_t i = 0; i < n; ++i)
          w_structure += average_load_[i].dot(x_next_[i] - x_[i]);

        energy_.step_work_on_particles = w_particles;
        energy_.step_work_on_structure = w_structure;
        energy_.work_on_particles += w_particles;
        energy_.work_on_structure += w_structure;
        ++n_steps_;
        time_ += structure_step_;
      }
  }

  void StaggeredScheme::write_csv_header(std::ostream &out)
  {
    out << "time,structure_step,n_substeps,load_x,load_y,load_z,work_on_particles,"
           "work_on_structure,interface_energy_error,step_interface_energy_error\n";
  }

  void StaggeredScheme::write_csv_row(std::ostream &out) const
  {
    const dem::Vec3 f = total_average_load();
    const auto precision = out.precision(12);
    out << time_ << ',' << structure_step_ << ',' << n_substeps_ << ',' << f.x() << ',' << f.y()
        << ',' << f.z() << ',' << energy_.work_on_particles << ',' << energy_.work_on_structure
        << ',' << energy_.error() << ',' << energy_.step_error() << '\n';
    out.precision(precision);
  }
} // namespace coupling
