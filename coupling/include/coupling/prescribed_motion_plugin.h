#pragma once
/// @file
/// A structure whose surface moves as prescribed: the plugin for kinematic surfaces (a moving
/// plate, a shaken box, a breathing membrane) and the rigid limit of the coupled scheme.

#include <coupling/structure_plugin.h>

#include <dem/core/types.h>

#include <functional>
#include <limits>
#include <vector>

namespace dem
{
  struct MeshWall;
}

namespace coupling
{
  /**
   * A surface of triangles and bilinear quads whose nodes follow a prescribed motion in time and
   * which records the loads the particles put on it. A real StructurePlugin: the staggered scheme
   * drives it exactly like an FE code (read positions and velocities, hand over loads, advance),
   * only its advance() evaluates the motion instead of solving for it.
   *
   * The motion is one of
   * - none: the nodes stay at their reference positions x₀;
   * - rigid: constant translation velocity V and angular velocity ω about a pivot p that moves
   *   with V, x(t) = p + V t + R(ω t)(x₀ − p), v = V + ω × (x − p − V t);
   * - a node-wise deformation x(x₀, t) given as a function, with the velocity ∂x/∂t given as a
   *   second function, or, when that is omitted, by the central difference
   *   (x(x₀, t+h) − x(x₀, t−h)) / 2h with h = derivative_step.
   *
   * Node masses default to +∞ (a kinematic surface does not yield), so the coupled stable-step
   * estimate does not limit the step; set_node_masses() gives them a value for scenes that
   * study the estimate.
   */
  class PrescribedMotionPlugin final : public StructurePlugin
  {
  public:
    /// x(x₀, t) [m] or ∂x/∂t(x₀, t) [m/s] of the node with reference position x₀.
    using NodeFunction = std::function<dem::Vec3(const dem::Vec3 &x0, const double t)>;

    /// How a rectangular grid of nodes is cut into faces.
    enum class Meshing
    {
      /// each cell split along its diagonal from node (i, j) to (i+1, j+1): an interior vertex is
      /// shared by 6 triangles
      triangles,
      quads ///< one bilinear quad per cell
    };

    /// A record of the loads received for one structure step.
    struct LoadRecord
    {
      double time;      ///< start of the step [s]
      double dt;        ///< its length [s]
      dem::Vec3 force;  ///< Σ_i f_i: total force of the particles on the surface [N]
      dem::Vec3 torque; ///< Σ_i x_i × f_i about the origin, at the step's start positions [N m]
    };

    /// A surface with reference node positions x₀ [m] and faces; validated here.
    PrescribedMotionPlugin(std::vector<dem::Vec3> reference_positions,
                           std::vector<SurfaceFace> faces);

    /// The nodes and faces of a mesh wall (e.g. read from STL), as reference geometry.
    static PrescribedMotionPlugin from_mesh(const dem::MeshWall &mesh);

    /**
     * The parallelogram corner + s·edge_u + t·edge_v, 0 ≤ s, t ≤ 1, cut into n_u × n_v cells.
     * Node (i, j) is number j·(n_u+1) + i, at corner + (i/n_u)·edge_u + (j/n_v)·edge_v; faces run
     * counter-clockwise seen from the side edge_u × edge_v points to; face ids are the cell index
     * j·n_u + i (triangles: 2·cell and 2·cell + 1).
     */
    static PrescribedMotionPlugin plane_grid(const dem::Vec3 &corner, const dem::Vec3 &edge_u,
                                             const dem::Vec3 &edge_v, const unsigned int n_u,
                                             const unsigned int n_v, const Meshing meshing);

    /// Rigid motion with constant velocity V [m/s] and angular velocity ω [rad/s] about `pivot`
    /// [m] (its position at t = 0), from the current time on evaluated as a function of t.
    void set_rigid_motion(const dem::Vec3 &velocity, const dem::Vec3 &angular_velocity,
                          const dem::Vec3 &pivot);

    /// Node-wise deformation x(x₀, t); `velocity` = ∂x/∂t, or empty for the central difference.
    void set_deformation(NodeFunction position, NodeFunction velocity = {});

    /// Lumped node masses [kg] reported to the coupled stable-step estimate, one per node.
    void set_node_masses(std::vector<double> masses);
    /// The same mass m [kg] for every node.
    void set_node_masses(const double mass);

    /// The stable step reported to the scheme [s]; +∞ by default (no limit of its own).
    void set_stable_time_step(const double dt);

    /// h [s] of the central difference for ∂x/∂t when no velocity function is given.
    double derivative_step = 1e-7;

    /// Sets the current time [s] and moves the nodes there (the motion is a function of t).
    void set_time(const double t);
    double time() const { return time_; }

    // --- StructurePlugin ---
    std::size_t n_nodes() const override { return reference_.size(); }
    std::size_t n_faces() const override { return faces_.size(); }
    void faces(std::span<SurfaceFace> faces) const override;
    void node_positions(std::span<dem::Vec3> positions) const override;
    void node_velocities(std::span<dem::Vec3> velocities) const override;
    void node_masses(std::span<double> masses) const override;
    void set_node_loads(std::span<const dem::Vec3> loads) override;
    double stable_time_step() const override { return stable_step_; }
    /// Records the loads over [t, t + dt], then moves the nodes to x(x₀, t + dt).
    void advance(const double dt) override;

    // --- what it recorded ---
    /// The nodal loads last received [N].
    const std::vector<dem::Vec3> &loads() const { return loads_; }
    /// One record per advance() [loads of that step].
    const std::vector<LoadRecord> &load_history() const { return history_; }
    /// Σ over steps of the total force times dt [N s]: the momentum the particles gave the surface.
    const dem::Vec3 &impulse() const { return impulse_; }

    const std::vector<dem::Vec3> &reference_positions() const { return reference_; }
    const std::vector<dem::Vec3> &positions() const { return position_; }
    const std::vector<dem::Vec3> &velocities() const { return velocity_; }
    const std::vector<SurfaceFace> &face_list() const { return faces_; }

  private:
    enum class Kind
    {
      none,
      rigid,
      deformation
    };
    void update();

    std::vector<dem::Vec3> reference_, position_, velocity_, loads_;
    std::vector<SurfaceFace> faces_;
    std::vector<double> masses_;
    double stable_step_ = std::numeric_limits<double>::infinity();
    double time_ = 0.0;
    Kind kind_ = Kind::none;
    dem::Vec3 rigid_velocity_ = dem::Vec3::Zero(), rigid_omega_ = dem::Vec3::Zero(),
              rigid_pivot_ = dem::Vec3::Zero();
    NodeFunction position_function_, velocity_function_;
    std::vector<LoadRecord> history_;
    dem::Vec3 impulse_ = dem::Vec3::Zero();
  };
} // namespace coupling
