#include <coupling/load_mapping.h>
#include <coupling/staggered_scheme.h>

#include <dem/contact/interaction_coefficients.h>
#include <dem/contact/normal/linear_lsdyna.h>
#include <dem/core/error.h>
#include <dem/materials/material.h>
#include <dem/system/system.h>

#include <cmath>
#include <limits>
#include <sstream>

namespace coupling
{
  namespace
  {
    /// ∫_f N_i² dA per face node: A/6 on a triangle; 2×2 Gauss on a quad (exact when planar,
    /// where the integrand is of degree ≤ 3 in each coordinate).
    std::array<double, 4> squared_shape_areas(const SurfaceFace &f, std::span<const dem::Vec3> x)
    {
      if (f.n_nodes == 3)
        {
          const double a = face_area(f, x) / 6.0;
          return {a, a, a, 0.0};
        }
      constexpr double lo = 0.5 - 0.28867513459481288225, hi = 0.5 + 0.28867513459481288225;
      const dem::Vec3 &x0 = x[f.nodes[0]], &x1 = x[f.nodes[1]], &x2 = x[f.nodes[2]],
                      &x3 = x[f.nodes[3]];
      std::array<double, 4> a{0.0, 0.0, 0.0, 0.0};
      for (const double xi : {lo, hi})
        for (const double eta : {lo, hi})
          {
            const dem::Vec3 d_xi = (1.0 - eta) * (x1 - x0) + eta * (x2 - x3);
            const dem::Vec3 d_eta = (1.0 - xi) * (x3 - x0) + xi * (x2 - x1);
            const double w = 0.25 * d_xi.cross(d_eta).norm();
            const std::array<double, 4> n = shape_values(4, xi, eta);
            for (unsigned int i = 0; i < 4; ++i)
              a[i] += w * n[i] * n[i];
          }
      return a;
    }
  } // namespace

  CoupledStableStep coupled_stable_step(const dem::System &system, const StructurePlugin &plugin,
                                        const dem::InteractionParameters &surface,
                                        const int surface_material,
                                        const double hertz_reference_overlap)
  {
    dem::require_in_range("Hertz reference overlap", hertz_reference_overlap, 1e-12, 1.0,
                          "0 < fraction of the radius <= 1");
    const std::size_t n = plugin.n_nodes();
    std::vector<SurfaceFace> faces(plugin.n_faces());
    plugin.faces(faces);
    std::vector<dem::Vec3> x(n);
    plugin.node_positions(x);
    std::vector<double> mass(n);
    plugin.node_masses(mass);
    std::vector<double> a2(n, 0.0); // Σ_f ∫_f N_i² dA
    for (const SurfaceFace &f : faces)
      {
        const std::array<double, 4> a = squared_shape_areas(f, x);
        for (unsigned int i = 0; i < f.n_nodes; ++i)
          a2[f.nodes[i]] += a[i];
      }

    const dem::ParticleStore &p = system.particles;
    const std::size_t n_mat = system.materials.size();
    std::vector<double> r_min(n_mat, std::numeric_limits<double>::infinity()), r_max(n_mat, 0.0);
    for (dem::Index k = 0; k < p.n_particles(); ++k)
      if (p.inverse_mass[k] != 0.0)
        {
          r_min.at(p.material[k]) = std::min(r_min[p.material[k]], p.radius[k]);
          r_max[p.material[k]] = std::max(r_max[p.material[k]], p.radius[k]);
        }
    if (surface_material >= static_cast<int>(n_mat))
      throw dem::InvalidParameter("surface material", surface_material,
                                  "-1 (rigid) or 0 <= material < " + std::to_string(n_mat));
    const dem::Material *wall_material =
        surface_material >= 0 ? &system.materials[surface_material] : nullptr;

    CoupledStableStep result;
    result.limit = std::numeric_limits<double>::infinity();
    const bool linear = system.contact.normal == dem::NormalModel::linear_lsdyna;
    for (std::size_t a = 0; a < n_mat; ++a)
      {
        if (!(r_max[a] > 0.0))
          continue;
        const dem::InteractionCoefficients c =
            dem::make_coefficients(system.contact, surface, system.materials[a], wall_material);
        for (const double r : {r_min[a], r_max[a]})
          {
            // eq. (5) against a wall, or the Hertz tangent stiffness 2E*√(R* d) at R* = r
            const double k = linear ? dem::contact::normal::LinearLsDyna::wall_parameter(c, r, r)
                                    : 2.0 * c.e_star * r * std::sqrt(hertz_reference_overlap);
            const double z = linear ? surface.ndamp : 0.0;
            const double site = 2.0 * std::sqrt(3.0) * r * r; // area per sphere of a dense layer
            for (std::size_t i = 0; i < n; ++i)
              {
                if (!std::isfinite(mass[i]))
                  continue;
                const double n_c = std::max(1.0, a2[i] / site);
                const double omega = std::sqrt(n_c * k / mass[i]);
                const double t = 2.0 / omega * (std::sqrt(1.0 + z * z) - z);
                if (t < result.limit)
                  {
                    result.limit = t;
                    result.node_mass = mass[i];
                    result.contact_stiffness = k;
                    result.n_contacts = n_c;
                    result.node = i;
                    std::ostringstream d;
                    d.precision(6);
                    d << "node " << i << " of mass " << mass[i] << " kg against " << n_c
                      << " effective contacts of K = " << k << " N/m ('" << system.materials[a].name
                      << "', r = " << r << " m, NDAMP = " << z << ")";
                    result.governing = d.str();
                  }
              }
          }
      }
    if (!std::isfinite(result.limit))
      result.governing = "no node of finite mass (kinematic surface) or no movable particle";
    return result;
  }
} // namespace coupling
