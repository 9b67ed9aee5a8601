#pragma once
/// @file
/// Shared set-up of the plugin tests: box solids and area-weighted surface loads.

#include <fem_plugin/explicit_solid.h>

#include <gtest/gtest.h>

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

  /// A troughed belt from the generator: 1 m long, 0.5 m wide, 20 mm thick, a 0.2 m centre and
  /// 30° wings (the cells at the kinks are not parallelepipeds), 12 × (2 + 2 + 2) cells, one
  /// material (E = 1e8 Pa, ν = 0.33, ρ = 2700 kg/m³) of the given law, both ends held.
  inline SolidParameters troughed_belt(const unsigned int degree, const ElasticLaw law)
  {
    SolidParameters p;
    p.mesh.kind = MeshSource::Kind::belt;
    p.mesh.belt.length = 1.0;
    p.mesh.belt.width = 0.5;
    p.mesh.belt.thickness = 0.02;
    p.mesh.belt.centre_width = 0.2;
    p.mesh.belt.trough_angle = 30.0 * M_PI / 180.0;
    p.mesh.belt.cells_along = 12;
    p.mesh.belt.cells_centre = 2;
    p.mesh.belt.cells_wing = 2;
    p.degree = degree;
    SolidMaterial m;
    m.youngs_modulus = 1e8;
    m.poisson_ratio = 0.33;
    m.density = 2700.0;
    m.law = law;
    p.materials = {m};
    p.dirichlet = {{0, DirichletKind::fixed, {true, true, true}, {}},
                   {1, DirichletKind::fixed, {true, true, true}, {}}};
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

  /// ω of a free vibration: steps `solid` until `duration` and returns π (n − 1)/(t_n − t_1)
  /// over the n zero crossings of `reading(solid)` (each placed by linear interpolation between
  /// its two steps). Fails the calling test below `min_crossings` crossings; `n_steps` (if
  /// given) receives the number of steps taken.
  template <class Reading>
  double frequency_from_zero_crossings(ExplicitSolid &solid, const double duration,
                                       const Reading &reading, const std::size_t min_crossings,
                                       unsigned int *n_steps = nullptr)
  {
    std::vector<double> crossings;
    double w_old = 0.0, t_old = 0.0;
    unsigned int steps = 0;
    while (solid.time() < duration)
      {
        solid.step();
        ++steps;
        const double w = reading(solid);
        if (t_old > 0.0 && (w_old > 0.0) != (w > 0.0))
          crossings.push_back(t_old + (solid.time() - t_old) * w_old / (w_old - w));
        w_old = w;
        t_old = solid.time();
      }
    if (n_steps)
      *n_steps = steps;
    EXPECT_GE(crossings.size(), min_crossings);
    if (crossings.size() < 2)
      return 0.0;
    return 3.14159265358979323846 * double(crossings.size() - 1) /
           (crossings.back() - crossings.front());
  }
} // namespace fem_plugin::testing
