#include <coupling/load_mapping.h>
#include <coupling/prescribed_motion_plugin.h>

#include <dem/core/error.h>
#include <dem/walls/mesh_wall.h>

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <string>

namespace coupling
{
  namespace
  {
    template <class T>
    void require_size(const std::span<T> a, const std::size_t n, const char *what)
    {
      if (a.size() != n)
        throw dem::InvalidParameter(std::string("prescribed motion: ") + what + " array size",
                                    double(a.size()), "n = " + std::to_string(n));
    }
  } // namespace

  PrescribedMotionPlugin::PrescribedMotionPlugin(std::vector<dem::Vec3> reference_positions,
                                                 std::vector<SurfaceFace> faces)
      : reference_(std::move(reference_positions)), faces_(std::move(faces))
  {
    if (reference_.empty() || faces_.empty())
      throw dem::InvalidParameter("prescribed motion surface",
                                  "needs at least one node and one face");
    for (const dem::Vec3 &x : reference_)
      if (!x.allFinite())
        throw dem::InvalidParameter("prescribed motion surface", "a node position is not finite");
    for (const SurfaceFace &f : faces_)
      if (!(face_area(f, reference_) > 0.0)) // also checks the node count and indices
        throw dem::InvalidParameter("prescribed motion surface",
                                    "face " + std::to_string(f.id) + " has zero area");
    masses_.assign(reference_.size(), std::numeric_limits<double>::infinity());
    loads_.assign(reference_.size(), dem::Vec3::Zero());
    update();
  }

  PrescribedMotionPlugin PrescribedMotionPlugin::from_mesh(const dem::MeshWall &mesh)
  {
    std::vector<SurfaceFace> faces;
    faces.reserve(mesh.faces.size());
    for (const dem::MeshFace &f : mesh.faces)
      faces.push_back({f.nodes, f.n_nodes, f.id});
    return PrescribedMotionPlugin(mesh.node_position, std::move(faces));
  }

  PrescribedMotionPlugin
  PrescribedMotionPlugin::plane_grid(const dem::Vec3 &corner, const dem::Vec3 &edge_u,
                                     const dem::Vec3 &edge_v, const unsigned int n_u,
                                     const unsigned int n_v, const Meshing meshing)
  {
    if (n_u == 0 || n_v == 0)
      throw dem::InvalidParameter("plane grid: cells", double(std::min(n_u, n_v)),
                                  "n_u >= 1 and n_v >= 1");
    std::vector<dem::Vec3> x;
    x.reserve(std::size_t(n_u + 1) * (n_v + 1));
    for (unsigned int j = 0; j <= n_v; ++j)
      for (unsigned int i = 0; i <= n_u; ++i)
        x.push_back(corner + (double(i) / n_u) * edge_u + (double(j) / n_v) * edge_v);
    auto node = [&](const unsigned int i, const unsigned int j) { return j * (n_u + 1) + i; };
    std::vector<SurfaceFace> faces;
    for (unsigned int j = 0; j < n_v; ++j)
      for (unsigned int i = 0; i < n_u; ++i)
        {
          const std::int64_t cell = std::int64_t(j) * n_u + i;
          const std::uint32_t a = node(i, j), b = node(i + 1, j), c = node(i + 1, j + 1),
                              d = node(i, j + 1);
          if (meshing == Meshing::quads)
            faces.push_back({{a, b, c, d}, 4, cell});
          else
            {
              faces.push_back({{a, b, c, 0}, 3, 2 * cell});
              faces.push_back({{a, c, d, 0}, 3, 2 * cell + 1});
            }
        }
    return PrescribedMotionPlugin(std::move(x), std::move(faces));
  }

  void PrescribedMotionPlugin::set_rigid_motion(const dem::Vec3 &velocity,
                                                const dem::Vec3 &angular_velocity,
                                                const dem::Vec3 &pivot)
  {
    if (!velocity.allFinite() || !angular_velocity.allFinite() || !pivot.allFinite())
      throw dem::InvalidParameter("prescribed rigid motion", "velocity, angular velocity and "
                                                             "pivot must be finite");
    kind_ = Kind::rigid;
    rigid_velocity_ = velocity;
    rigid_omega_ = angular_velocity;
    rigid_pivot_ = pivot;
    update();
  }

  void PrescribedMotionPlugin::set_deformation(NodeFunction position, NodeFunction velocity)
  {
    if (!position)
      throw dem::InvalidParameter("prescribed deformation", "the position function is empty");
    kind_ = Kind::deformation;
    position_function_ = std::move(position);
    velocity_function_ = std::move(velocity);
    update();
  }

  void PrescribedMotionPlugin::set_node_masses(std::vector<double> masses)
  {
    require_size(std::span<const double>(masses), reference_.size(), "node mass");
    for (const double m : masses)
      if (!(m > 0.0))
        throw dem::InvalidParameter("prescribed motion: node mass", m,
                                    "m > 0 [kg] (+inf: kinematic)");
    masses_ = std::move(masses);
  }

  void PrescribedMotionPlugin::set_node_masses(const double mass)
  {
    set_node_masses(std::vector<double>(reference_.size(), mass));
  }

  void PrescribedMotionPlugin::set_stable_time_step(const double dt)
  {
    if (!(dt > 0.0))
      throw dem::InvalidParameter("prescribed motion: stable time step", dt, "dt > 0 [s]");
    stable_step_ = dt;
  }

  void PrescribedMotionPlugin::set_time(const double t)
  {
    time_ = t;
    update();
  }

  void PrescribedMotionPlugin::faces(std::span<SurfaceFace> faces) const
  {
    require_size(faces, faces_.size(), "face");
    std::copy(faces_.begin(), faces_.end(), faces.begin());
  }

  void PrescribedMotionPlugin::node_positions(std::span<dem::Vec3> positions) const
  {
    require_size(positions, position_.size(), "position");
    std::copy(position_.begin(), position_.end(), positions.begin());
  }

  void PrescribedMotionPlugin::node_velocities(std::span<dem::Vec3> velocities) const
  {
    require_size(velocities, velocity_.size(), "velocity");
    std::copy(velocity_.begin(), velocity_.end(), velocities.begin());
  }

  void PrescribedMotionPlugin::node_masses(std::span<double> masses) const
  {
    require_size(masses, masses_.size(), "mass");
    std::copy(masses_.begin(), masses_.end(), masses.begin());
  }

  void PrescribedMotionPlugin::set_node_loads(std::span<const dem::Vec3> loads)
  {
    require_size(loads, loads_.size(), "load");
    std::copy(loads.begin(), loads.end(), loads_.begin());
  }

  void PrescribedMotionPlugin::advance(const double dt)
  {
    if (!(dt > 0.0) || !std::isfinite(dt))
      throw dem::InvalidParameter("prescribed motion: dt", dt, "dt > 0 [s]");
    LoadRecord r{time_, dt, dem::Vec3::Zero(), dem::Vec3::Zero()};
    for (std::size_t i = 0; i < loads_.size(); ++i)
      {
        r.force += loads_[i];
        r.torque += position_[i].cross(loads_[i]);
      }
    history_.push_back(r);
    impulse_ += dt * r.force;
    time_ += dt;
    update();
  }

  void PrescribedMotionPlugin::update()
  {
    const std::size_t n = reference_.size();
    position_.resize(n);
    velocity_.resize(n);
    switch (kind_)
      {
      case Kind::none:
        position_ = reference_;
        std::fill(velocity_.begin(), velocity_.end(), dem::Vec3::Zero());
        break;
      case Kind::rigid:
        {
          const double angle = rigid_omega_.norm() * time_;
          const Eigen::Matrix3d q =
              angle == 0.0 ? Eigen::Matrix3d::Identity()
                           : Eigen::AngleAxisd(angle, rigid_omega_.normalized()).toRotationMatrix();
          const dem::Vec3 c = rigid_pivot_ + time_ * rigid_velocity_; // the pivot at t
          for (std::size_t i = 0; i < n; ++i)
            {
              position_[i] = c + q * (reference_[i] - rigid_pivot_);
              velocity_[i] = rigid_velocity_ + rigid_omega_.cross(position_[i] - c);
            }
          break;
        }
      case Kind::deformation:
        for (std::size_t i = 0; i < n; ++i)
          {
            position_[i] = position_function_(reference_[i], time_);
            if (velocity_function_)
              velocity_[i] = velocity_function_(reference_[i], time_);
            else
              {
                const double h = derivative_step;
                velocity_[i] = (position_function_(reference_[i], time_ + h) -
                                position_function_(reference_[i], time_ - h)) /
                               (2.0 * h);
              }
            if (!position_[i].allFinite() || !velocity_[i].allFinite())
              throw dem::InvalidParameter("prescribed deformation",
                                          "non-finite position or velocity of node " +
                                              std::to_string(i) +
                                              " at t = " + std::to_string(time_));
          }
        break;
      }
  }
} // namespace coupling
