#pragma once
/// @file
/// Shared set-up of the plugin tests: box solids and area-weighted surface loads.

#include <fem_plugin/explicit_solid.h>

#include <vector>

namespace fem_plugin::testing
{
  /// A box [0, L] × [0, b] × [0, h] of one linear material, `n` cells along each axis.
  inline SolidParameters box(const dem::Vec3 &size, const std::array<unsigned int, 3> &n,
                             const unsigned int degree, const double E, const double nu,
                             const double rho)
  {
    SolidParameters p;
    p.mesh.kind = MeshSource::Kind::box;
    p.mesh.lower = dem::Vec3::Zero();
    p.mesh.upper = size;
    p.mesh.subdivisions = n;
    p.degree = degree;
    SolidMaterial m;
    m.youngs_modulus = E;
    m.poisson_ratio = nu;
    m.density = rho;
    p.materials = {m};
    return p;
  }

  /// Nodal loads of a uniform traction of total force `total` over the coupled surface: each
  /// face gives a quarter of its area to each of its nodes (exact for the bilinear faces).
  inline std::vector<dem::Vec3> uniform_surface_load(const coupling::StructurePlugin &solid,
                                                     const dem::Vec3 &total)
  {
    std::vector<coupling::SurfaceFace> faces(solid.n_faces());
    solid.faces(faces);
    std::vector<dem::Vec3> x(solid.n_nodes());
    solid.node_positions(x);
    std::vector<double> area(solid.n_nodes(), 0.0);
    double total_area = 0.0;
    for (const coupling::SurfaceFace &f : faces)
      {
        const dem::Vec3 d1 = x[f.nodes[2]] - x[f.nodes[0]], d2 = x[f.nodes[3]] - x[f.nodes[1]];
        const double a = 0.5 * d1.cross(d2).norm();
        for (unsigned int k = 0; k < 4; ++k)
          area[f.nodes[k]] += 0.25 * a;
        total_area += a;
      }
    std::vector<dem::Vec3> loads(solid.n_nodes());
    for (std::size_t i = 0; i < loads.size(); ++i)
      loads[i] = total * (area[i] / total_area);
    return loads;
  }
} // namespace fem_plugin::testing
