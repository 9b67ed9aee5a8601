#include <coupling/load_mapping.h>
#include <coupling/staggered_scheme.h>

#include <dem/system/decomposition.h>

#include <dem/core/error.h>
#include <dem/system/checkpoint.h>
#include <dem/system/decomposition.h>
#include <dem/system/system.h>
#include <dem/system/time_step.h>
#include <dem/walls/mesh_wall.h>

#include <algorithm>
#include <array>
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
      : StaggeredScheme(system, std::span<StructurePlugin *const>(std::array{&plugin}),
                        dem_options, std::span<const StaggeredOptions>(&options, 1))
  {
  }

  StaggeredScheme::StaggeredScheme(dem::System &system,
                                   const std::span<StructurePlugin *const> plugins,
                                   const dem::StepperOptions &dem_options,
                                   const std::span<const StaggeredOptions> options)
      : system_(system), time_(system.time)
  {
    if (plugins.empty() || plugins.size() != options.size())
      throw dem::InvalidParameter("coupled structures", double(plugins.size()),
                                  "at least one plugin, with one StaggeredOptions each (" +
                                      std::to_string(options.size()) + " given)");
    const std::size_t meshes_before = system.walls.meshes.size();
    // the surfaces become mesh walls of the DEM system (or are ones already)
    try
      {
        for (std::size_t k = 0; k < plugins.size(); ++k)
          {
            StructurePlugin &plugin = *plugins[k];
            const StaggeredOptions &o = options[k];
            const std::size_t n = plugin.n_nodes();
            if (n == 0 || plugin.n_faces() == 0)
              throw dem::InvalidParameter("structure surface",
                                          "the plugin reports no node or no face");
            Coupled c;
            c.plugin = &plugin;
            c.faces.resize(plugin.n_faces());
            plugin.faces(c.faces);
            c.x.resize(n);
            c.v.resize(n);
            c.x_next.resize(n);
            plugin.node_positions(c.x);
            plugin.node_velocities(c.v);
            c.sum_load.assign(n, dem::Vec3::Zero());
            c.average_load.assign(n, dem::Vec3::Zero());
            if (o.existing_wall < 0)
              {
                system.walls.meshes.push_back(surface_wall(plugin, o));
                c.mesh_index = system.walls.meshes.size() - 1;
              }
            else
              {
                c.mesh_index = static_cast<std::size_t>(o.existing_wall);
                if (c.mesh_index >= meshes_before ||
                    system.walls.meshes[c.mesh_index].node_position.size() != n ||
                    system.walls.meshes[c.mesh_index].faces.size() != c.faces.size())
                  throw dem::InvalidParameter("existing surface wall", o.existing_wall,
                                              "the index of a mesh wall with the plugin's " +
                                                  std::to_string(n) + " nodes and " +
                                                  std::to_string(c.faces.size()) + " faces");
                for (const Coupled &other : coupled_)
                  if (other.mesh_index == c.mesh_index)
                    throw dem::InvalidParameter("existing surface wall", o.existing_wall,
                                                "a mesh wall no other structure stands for");
              }
            coupled_.push_back(std::move(c));
          }
        for (Coupled &c : coupled_)
          {
            dem::MeshWall &wall = system.walls.meshes[c.mesh_index];
            wall.prescribed_motion = false;
            wall.node_position = c.x;
            wall.node_velocity = c.v;
            wall.mark_nodes_moved();
          }

        // Δt_d: the DEM's own step, of the scene that now includes the surfaces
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

        // Δt_s: the smallest asked for; each structure's is given, or its fraction of its own
        // stable step, or one DEM step for a surface without a limit of its own
        structure_step_ = std::numeric_limits<double>::infinity();
        for (std::size_t k = 0; k < plugins.size(); ++k)
          {
            const double own = plugins[k]->stable_time_step();
            double asked = options[k].structure_step;
            if (!(asked > 0.0))
              {
                dem::require_in_range("structure step fraction",
                                      options[k].structure_step_fraction, 1e-12, 1.0,
                                      "0 < fraction <= 1 of the structure's stable step");
                asked = std::isfinite(own) ? options[k].structure_step_fraction * own : dt_d;
              }
            if (!(asked > 0.0) || !std::isfinite(asked))
              throw dem::InvalidParameter("structure time step", asked, "dt_s > 0 [s]");
            if (asked > own)
              throw dem::InvalidParameter("structure time step", asked,
                                          "0 < dt_s <= " + seconds(own) +
                                              ", the structure's own stable step");
            structure_step_ = std::min(structure_step_, asked);
          }

        const StaggeredOptions &common = options[0];
        for (std::size_t k = 0; k < plugins.size(); ++k)
          {
            Coupled &c = coupled_[k];
            c.stable_step = coupling::coupled_stable_step(
                common.size_probe ? *common.size_probe : system, *c.plugin, options[k].surface,
                options[k].surface_material, common.hertz_reference_overlap);
            if (structure_step_ <= c.stable_step.limit)
              continue;
            std::ostringstream range;
            range.precision(6);
            range << "0 < dt_s <= " << c.stable_step.limit << " s, the coupled stable step";
            if (plugins.size() > 1)
              range << " of '" << options[k].surface_name << "'";
            range << " (" << c.stable_step.governing << "); dt_s is "
                  << structure_step_ / c.stable_step.limit << " times the limit";
            if (common.over_limit == OverLimit::refuse)
              throw dem::InvalidParameter("structure time step", structure_step_, range.str());
            const std::string message = "warning: structure time step " +
                                        seconds(structure_step_) + " exceeds " + range.str();
            if (options[k].warning)
              options[k].warning(message);
            else
              std::cerr << message << '\n';
          }

        // m = ceil(Δt_s/Δt_d); a ratio within round-off of an integer is that integer
        const double ratio = structure_step_ / dt_d;
        n_substeps_ = static_cast<unsigned long>(std::max(1.0, std::ceil(ratio * (1.0 - 1e-12))));
        stepper_options_ = dem_options;
        stepper_options_.time_step = structure_step_ / double(n_substeps_);
        evaluate_first_forces_ = common.evaluate_first_forces;
        if (!empty)
          make_stepper();
      }
    catch (...)
      {
        while (system.walls.meshes.size() > meshes_before)
          system.walls.meshes.pop_back();
        throw;
      }
  }

  void StaggeredScheme::make_stepper()
  {
    stepper_ = dem::make_stepper(system_, stepper_options_);
    if (evaluate_first_forces_)
      stepper_->step(0); // first forces, with the surface at its current position
    evaluate_first_forces_ = true; // a later stepper (after a pour's first batch) does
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

  dem::MeshWall &StaggeredScheme::surface(const std::size_t k)
  {
    return system_.walls.meshes[coupled_.at(k).mesh_index];
  }

  const dem::MeshWall &StaggeredScheme::surface(const std::size_t k) const
  {
    return system_.walls.meshes[coupled_.at(k).mesh_index];
  }

  dem::Vec3 StaggeredScheme::total_average_load(const std::size_t k) const
  {
    return total_load(coupled_.at(k).average_load);
  }

  void StaggeredScheme::advance(const unsigned long n_steps)
  {
    const double dt_d = structure_step_ / double(n_substeps_);
    for (unsigned long s = 0; s < n_steps; ++s)
      {
        // 1. the surface states x^n, v^n
        for (Coupled &c : coupled_)
          {
            c.plugin->node_positions(c.x);
            c.plugin->node_velocities(c.v);
            for (dem::Vec3 &l : c.sum_load)
              l.setZero();
            c.energy.step_work_on_particles = 0.0;
          }

        // 2. m DEM sub-steps; sub-step k (1 ≤ k ≤ m) evaluates its forces at t^n + kΔt_d, after
        //    the drift, so the surfaces are put there first: x^n + v^n·kΔt_d (the stepper
        //    rebuilds the meshes' broad phase after its drift)
        if (!stepper_)
          {
            // no particles yet: the surfaces follow the structures, the other walls move on
            const double dt = structure_step_;
            for (auto &w : system_.walls.planes)
              w.advance(dt);
            for (auto &w : system_.walls.cylinders)
              w.advance(dt);
            for (std::size_t m = 0; m < system_.walls.meshes.size(); ++m)
              if (std::none_of(coupled_.begin(), coupled_.end(),
                               [m](const Coupled &c) { return c.mesh_index == m; }))
                system_.walls.meshes[m].advance(dt);
            system_.time += dt;
          }
        for (unsigned long k = 1; stepper_ && k <= n_substeps_; ++k)
          {
            const double tau = double(k) * dt_d;
            for (Coupled &c : coupled_)
              {
                dem::MeshWall &wall = system_.walls.meshes[c.mesh_index];
                for (std::size_t i = 0; i < c.x.size(); ++i)
                  {
                    wall.node_position[i] = c.x[i] + tau * c.v[i];
                    wall.node_velocity[i] = c.v[i];
                  }
              }
            stepper_->step(1);
            for (Coupled &c : coupled_)
              {
                const dem::MeshWall &after = system_.walls.meshes[c.mesh_index];
                double power = 0.0; // of the faces on the particles
                for (std::size_t i = 0; i < c.x.size(); ++i)
                  {
                    c.sum_load[i] += after.node_load[i];
                    power -= after.node_load[i].dot(c.v[i]);
                  }
                c.energy.step_work_on_particles += power * dt_d;
              }
          }

        // on a decomposition each process loaded the faces with its own particles' contacts:
        // the loads and the faces' work are summed over the processes (in rank order, the same
        // bits on every one), so that every process hands its structure the same whole load
        if (dem::DomainDecomposition *d = stepper_options_.decomposition; d && stepper_)
          for (Coupled &c : coupled_)
            {
              std::vector<double> sums(3 * c.sum_load.size() + 1);
              for (std::size_t i = 0; i < c.sum_load.size(); ++i)
                for (int q = 0; q < 3; ++q)
                  sums[3 * i + q] = c.sum_load[i][q];
              sums.back() = c.energy.step_work_on_particles;
              d->sum_over_ranks(sums);
              for (std::size_t i = 0; i < c.sum_load.size(); ++i)
                for (int q = 0; q < 3; ++q)
                  c.sum_load[i][q] = sums[3 * i + q];
              c.energy.step_work_on_particles = sums.back();
            }

        // 3. the averaged loads to each structure; 4. it advances
        for (Coupled &c : coupled_)
          {
            const std::size_t n = c.x.size();
            for (std::size_t i = 0; i < n; ++i)
              c.average_load[i] = c.sum_load[i] / double(n_substeps_);
            c.plugin->set_node_loads(c.average_load);
            c.load_impulse += total_load(c.average_load) * structure_step_;
            c.plugin->advance(structure_step_);
            c.plugin->node_positions(c.x_next);
            if (!stepper_)
              {
                dem::MeshWall &wall = system_.walls.meshes[c.mesh_index];
                wall.node_position = c.x_next;
                c.plugin->node_velocities(wall.node_velocity);
                wall.mark_nodes_moved();
              }
            double w_structure = 0.0;
            for (std::size_t i = 0; i < n; ++i)
              w_structure += c.average_load[i].dot(c.x_next[i] - c.x[i]);
            c.energy.step_work_on_structure = w_structure;
            c.energy.work_on_particles += c.energy.step_work_on_particles;
            c.energy.work_on_structure += w_structure;
          }
        ++n_steps_;
        time_ += structure_step_;
      }
  }

  namespace
  {
    constexpr char scheme_state_magic[] = "demfem-staggered-scheme";
    // 2: several structures
    constexpr std::uint32_t scheme_state_version = 2;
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
    io::write<std::uint64_t>(out, coupled_.size());
    for (const Coupled &c : coupled_)
      {
        for (const double w : {c.energy.work_on_particles, c.energy.work_on_structure,
                               c.energy.step_work_on_particles, c.energy.step_work_on_structure})
          io::write(out, w);
        io::write_vec3(out, c.load_impulse);
        io::write_array(out, c.average_load);
      }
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
          throw refuse("version " + std::to_string(v) + ", this build reads " +
                       std::to_string(scheme_state_version));
        const auto n_steps = io::read<std::uint64_t>(in, "step count");
        const double time = io::read<double>(in, "time");
        const double step = io::read<double>(in, "structure step");
        const auto m = io::read<std::uint64_t>(in, "sub-steps");
        if (step != structure_step_ || m != n_substeps_)
          throw refuse("it was written with a structure step of " + std::to_string(step) +
                       " s in " + std::to_string(m) + " sub-steps, this scheme runs " +
                       std::to_string(structure_step_) + " s in " + std::to_string(n_substeps_));
        const auto n = io::read<std::uint64_t>(in, "structure count");
        if (n != coupled_.size())
          throw refuse("it holds " + std::to_string(n) + " structures, this scheme couples " +
                       std::to_string(coupled_.size()));
        std::vector<Coupled> restored = coupled_;
        for (Coupled &c : restored)
          {
            for (double *w : {&c.energy.work_on_particles, &c.energy.work_on_structure,
                              &c.energy.step_work_on_particles, &c.energy.step_work_on_structure})
              *w = io::read<double>(in, "interface works");
            c.load_impulse = io::read_vec3(in, "load impulse");
            io::read_array(in, c.average_load, "averaged loads",
                           static_cast<std::int64_t>(c.x.size()));
          }
        coupled_ = std::move(restored);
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
    dem::Vec3 f = dem::Vec3::Zero();
    InterfaceEnergy e;
    for (const Coupled &c : coupled_)
      {
        f += total_load(c.average_load);
        e.work_on_particles += c.energy.work_on_particles;
        e.work_on_structure += c.energy.work_on_structure;
        e.step_work_on_particles += c.energy.step_work_on_particles;
        e.step_work_on_structure += c.energy.step_work_on_structure;
      }
    const auto precision = out.precision(12);
    out << time_ << ',' << structure_step_ << ',' << n_substeps_ << ',' << f.x() << ',' << f.y()
        << ',' << f.z() << ',' << e.work_on_particles << ',' << e.work_on_structure << ','
        << e.error() << ',' << e.step_error() << '\n';
    out.precision(precision);
  }
} // namespace coupling
