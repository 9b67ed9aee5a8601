#pragma once
/// @file
/// The whole interface an FEM code implements to exchange contact with the particles.

#include <dem/core/types.h>

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>

namespace coupling
{
  /**
   * One face of the coupled surface: a 3-node triangle or a 4-node bilinear quadrilateral (which
   * may be non-planar when the FE face deforms). Node indices are local to the surface, 0 ≤ index
   * < n_nodes(); a quad lists its nodes around the face (not in deal.II's lexicographic order).
   * Particles may touch a face from either side.
   */
  struct SurfaceFace
  {
    std::array<std::uint32_t, 4>
        nodes{};              ///< surface-local node indices; nodes[3] unused for a triangle
    unsigned int n_nodes = 3; ///< 3 (triangle) or 4 (bilinear quad)
    std::int64_t id = -1;     ///< the FEM's own id of the face (e.g. cell index · 6 + face number)
  };

  /**
   * A structure that particles touch: the narrow read/advance/write interface between an FEM code
   * and the staggered scheme (see StaggeredScheme for the order of the calls).
   *
   * Only arrays cross it: the surface topology once, then per structure step the node positions
   * and velocities out and the nodal loads in. No solver object, vector type or mesh type of the FE
   * code is visible here, so deal.II, a C code (through c_api.h) or a prescribed motion
   * (PrescribedMotionPlugin) implement it alike.
   *
   * All arrays have one entry per surface node, in the plugin's own node order.
   */
  class StructurePlugin
  {
  public:
    virtual ~StructurePlugin() = default;

    /// Number of nodes of the coupled surface. Fixed for the plugin's lifetime.
    virtual std::size_t n_nodes() const = 0;

    /// Number of faces of the coupled surface. Fixed for the plugin's lifetime.
    virtual std::size_t n_faces() const = 0;

    /// Fills `faces` (n_faces() entries) with the topology. Called once, at coupling set-up.
    virtual void faces(std::span<SurfaceFace> faces) const = 0;

    /// Fills `positions` with the current node positions x^n [m].
    virtual void node_positions(std::span<dem::Vec3> positions) const = 0;

    /// Fills `velocities` with the current node velocities v^n [m/s].
    virtual void node_velocities(std::span<dem::Vec3> velocities) const = 0;

    /**
     * Fills `masses` with the lumped mass of each surface node [kg]: the diagonal entry of the
     * lumped mass matrix the structure integrates with. A node whose motion is prescribed (a
     * Dirichlet node, a kinematic surface) reports +∞. Read by the coupled stable-step estimate.
     */
    virtual void node_masses(std::span<double> masses) const = 0;

    /**
     * Receives one load per node [N]: the force the particles exert on the structure, time-averaged
     * over the coming structure step, already mapped onto the nodes with the faces' shape
     * functions. It acts during the next advance().
     */
    virtual void set_node_loads(std::span<const dem::Vec3> loads) = 0;

    /// The structure's own largest stable step [s] (+∞ when it has none, e.g. prescribed motion).
    virtual double stable_time_step() const = 0;

    /// Advances the structure from t^n to t^n + dt under the loads last set.
    virtual void advance(const double dt) = 0;
  };
} // namespace coupling
