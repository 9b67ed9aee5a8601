#pragma once
/// @file
/// From contact forces at points on faces to loads on the structure's nodes, and back to a
/// traction field (load per unit area) per face for output.
///
/// Local coordinates (ξ, η) of a face follow the convention of dem::MeshWall: a triangle
/// x = (1−ξ−η)x₀ + ξx₁ + ηx₂ with ξ, η ≥ 0, ξ + η ≤ 1; a bilinear quad
/// x = Σ N_i x_i on the square (ξ, η) ∈ [0, 1]², N₀ = (1−ξ)(1−η), N₁ = ξ(1−η), N₂ = ξη,
/// N₃ = (1−ξ)η, nodes numbered around the face. Both sets of N_i sum to 1 (partition of unity),
/// which is what makes the nodal loads of a force sum to that force.

#include <coupling/structure_plugin.h>

#include <dem/core/types.h>

#include <array>
#include <span>
#include <vector>

namespace coupling
{
  /// Shape function values N_i(ξ, η) of a face with 3 or 4 nodes; entries beyond n_nodes are 0.
  std::array<double, 4> shape_values(const unsigned int n_nodes, const double xi, const double eta);

  /// The point x(ξ, η) = Σ N_i x_i of `face`, with node positions `positions` [m].
  dem::Vec3 face_point(const SurfaceFace &face, std::span<const dem::Vec3> positions,
                       const double xi, const double eta);

  /**
   * Adds the nodal loads N_i·f of a force f [N] acting at a point of `face` with shape values
   * `shape` to `loads` (indexed by surface node). Their sum is (Σ N_i)·f = f to round-off, whatever
   * the point: a contact force is neither lost nor created by the mapping.
   */
  void distribute_load(const SurfaceFace &face, const std::array<double, 4> &shape,
                       const dem::Vec3 &force, std::span<dem::Vec3> loads);

  /// Area of a face [m²]: a triangle exactly; a bilinear quad by 2×2 Gauss quadrature of
  /// |∂x/∂ξ × ∂x/∂η|, exact when the quad is planar (the integrand is then linear).
  double face_area(const SurfaceFace &face, std::span<const dem::Vec3> positions);

  /**
   * The integrals ∫_f N_i dA of the face's shape functions [m²], one per face node (a triangle:
   * A/3 each; a quad: 2×2 Gauss). They sum to face_area(): the consistent split of a uniform
   * traction onto the nodes.
   */
  std::array<double, 4> face_node_areas(const SurfaceFace &face,
                                        std::span<const dem::Vec3> positions);

  /// The tributary area A_i = Σ_f ∫_f N_i dA of each node [m²] into `areas` (n_nodes entries).
  void nodal_areas(std::span<const SurfaceFace> faces, std::span<const dem::Vec3> positions,
                   std::span<double> areas);

  /**
   * The traction field per face [Pa = N/m²] that a set of nodal loads stands for: the nodal
   * traction t_i = f_i / A_i (A_i the tributary area, nodal_areas()), averaged over each face with
   * the weights ∫_f N_i dA / A_f. The field carries the total load exactly: Σ_f t_f A_f = Σ_i f_i
   * to round-off. Nodes of zero tributary area (not on any face) carry no traction.
   *
   * This is the output view of the loads (a smoothed pressure and shear on the FE surface), not the
   * pointwise contact stress: a single contact in a face's interior is spread over the faces
   * around the nodes it loads.
   */
  void face_tractions(std::span<const SurfaceFace> faces, std::span<const dem::Vec3> positions,
                      std::span<const dem::Vec3> node_loads, std::span<dem::Vec3> tractions);

  /// Sum of all nodal loads [N].
  dem::Vec3 total_load(std::span<const dem::Vec3> node_loads);
} // namespace coupling
