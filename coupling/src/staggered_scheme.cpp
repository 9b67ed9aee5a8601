#include <coupling/load_mapping.h>
#include <coupling/staggered_scheme.h>

#include <dem/core/error.h>
#include <dem/system/checkpoint.h>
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

  dem::MeshWall surface_wall(const StructurePlugin &plugin, const StaggeredOptions &options)
  {
    const std::size_t n = plugin.n_nodes();
    if (n == 0 || plugin.n_faces() == 0)
      throw dem::InvalidParameter("structure surface", "the plugin reports no node or no face");
    std::vector<SurfaceFace> faces(plugin.n_faces());
    plugin.faces(faces);
    dem::MeshWall wall;
    wall.name = options.surface_name;
    wall.coupling = options.surface;
    wall.material = options.surface_material;
    wall.node_position.resize(n);
    wall.node_velocity.resize(n);
    plugin.node_positions(wall.node_position);
    plugin.node_velocities(wall.node_velocity);
    wall.faces.reserve(faces.size());
    for (const SurfaceFace &f : faces)
      wall.faces.push_back({f.nodes, f.n_nodes, f.id});
    wall.node_load.assign(n, dem::Vec3::Zero());
    wall.prescribed_motion = false; // the scheme moves the nodes, not MeshWall::advance()
    wall.validate();
    return wall;
  }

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

    // the surface becomes a mesh wall of the DEM system (or is one already)
    const bool appended = options.existing_wall < 0;
    if (appended)
      {
        system.walls.meshes.push_back(surface_wall(plugin, options));
        mesh_index_ = system.walls.meshes.size() - 1;
      }
    else
      {
        mesh_index_ = static_cast<std::size_t>(options.existing_wall);
        if (mesh_index_ >= system.walls.meshes.size() ||
            system.walls.meshes[mesh_index_].node_position.size() != n ||
            system.walls.meshes[mesh_index_].faces.size() != faces_.size())
          throw dem::InvalidParameter("existing surface wall", options.existing_wall,
                                      "the index of a mesh wall with the plugin's " +
                                          std::to_string(n) + " nodes and " +
                                          std::to_string(faces_.size()) + " faces");
        dem::MeshWall &wall = system.walls.meshes[mesh_index_];
        wall.prescribed_motion = false;
        wall.node_position = x_;
        wall.node_velocity = v_;
        wall.mark_nodes_moved();
      }
    try
      {
        // Δt_d: the DEM's own step, of the scene that now includes the surface
        system.validate();
        const bool empty = system.particles.n_particles() == 0;
        double dt_d = dem_options.time_step;
        if (dt_d == 0.0)
          {
            if (empty)
              throw dem::InvalidParameter("DEM time step", 0.0,
                                          "> 0 [s], given: a scheme made before the first "
                                          "particle cannot estimate the critical step");
            const dem::CriticalTimeStep critical = dem::critical_time_step(system);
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

        coupled_ = coupling::coupled_stable_step(options.size_probe ? *options.size_probe : system,
                                                 plugin, options.surface, options.surface_material,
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
        stepper_options_ = dem_options;
        stepper_options_.time_step = structure_step_ / double(n_substeps_);
        if (!empty)
          make_stepper();
      }
    catch (...)
      {
        if (appended)
          system.walls.meshes.pop_back();
        throw;
      }
  }

  void StaggeredScheme::make_stepper()
  {
    stepper_ = dem::make_stepper(system_, stepper_options_);
    stepper_->step(0); // first forces, with the surface at its current position
  }

  std::vector<dem::ParticleId> StaggeredScheme::insert(std::span<const dem::NewParticle> particles)
  {
    if (stepper_)
      return stepper_->insert(particles);
    std::vector<dem::ParticleId> ids;
    for (const dem::NewParticle &q : particles)
      ids.push_back(system_.particles.id[system_.add_particle(q.position, q.radius, q.material,
                                                              q.velocity, q.convention)]);
    if (system_.particles.n_particles() > 0)
      make_stepper();
    return ids;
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
        if (!stepper_)
          {
            // no particles yet: the surface follows the structure, the other walls move on
            const double dt = structure_step_;
            for (auto &w : system_.walls.planes)
              w.advance(dt);
            for (auto &w : system_.walls.cylinders)
              w.advance(dt);
            for (std::size_t m = 0; m < system_.walls.meshes.size(); ++m)
              if (m != mesh_index_)
                system_.walls.meshes[m].advance(dt);
            system_.time += dt;
          }
        for (unsigned long k = 1; stepper_ && k <= n_substeps_; ++k)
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
        load_impulse_ += total_load(average_load_) * structure_step_;
        plugin_.advance(structure_step_);
        plugin_.node_positions(x_next_);
        if (!stepper_)
          {
            dem::MeshWall &wall = surface();
            wall.node_position = x_next_;
            plugin_.node_velocities(wall.node_velocity);
            wall.mark_nodes_moved();
          }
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

  namespace
  {
    constexpr char scheme_state_magic[] = "demfem-staggered-scheme";
    constexpr std::uint32_t scheme_state_version = 1;
  } // namespace

  std::string StaggeredScheme::save_state() const
  {
    namespace io = dem::checkpoint_io;
    std::ostringstream out;
    io::write_string(out, scheme_state_magic);
    io::write(out, scheme_state_version);
    io::write<std::uint64_t>(out, n_steps_);
    io::write(out, time_);
    io::write(out, structure_step_);
    io::write<std::uint64_t>(out, n_substeps_);
    for (const double w : {energy_.work_on_particles, energy_.work_on_structure,
                           energy_.step_work_on_particles, energy_.step_work_on_structure})
      io::write(out, w);
    io::write_vec3(out, load_impulse_);
    io::write_array(out, average_load_);
    return out.str();
  }

  void StaggeredScheme::load_state(const std::string &blob)
  {
    namespace io = dem::checkpoint_io;
    std::istringstream in(blob);
    const auto refuse = [](const std::string &why) {
      return dem::InvalidParameter("staggered scheme state", "unusable: " + why);
    };
    try
      {
        if (io::read_string(in, "magic") != scheme_state_magic)
          throw refuse("it was not written by StaggeredScheme::save_state()");
        if (const auto v = io::read<std::uint32_t>(in, "version"); v != scheme_state_version)
          throw refuse("version " + std::to_string(v));
        const auto n_steps = io::read<std::uint64_t>(in, "step count");
        const double time = io::read<double>(in, "time");
        const double step = io::read<double>(in, "structure step");
        const auto m = io::read<std::uint64_t>(in, "sub-steps");
        if (step != structure_step_ || m != n_substeps_)
          throw refuse("it was written with a structure step of " + std::to_string(step) +
                       " s in " + std::to_string(m) + " sub-steps, this scheme runs " +
                       std::to_string(structure_step_) + " s in " + std::to_string(n_substeps_));
        for (double *w : {&energy_.work_on_particles, &energy_.work_on_structure,
                          &energy_.step_work_on_particles, &energy_.step_work_on_structure})
          *w = io::read<double>(in, "interface works");
        load_impulse_ = io::read_vec3(in, "load impulse");
        io::read_array(in, average_load_, "averaged loads",
                       static_cast<std::int64_t>(x_.size()));
        n_steps_ = n_steps;
        time_ = time;
      }
    catch (const io::FormatError &e)
      {
        throw refuse(e.what());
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
