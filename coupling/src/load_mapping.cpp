#include <coupling/load_mapping.h>

#include <dem/core/error.h>

#include <cmath>
#include <string>

namespace coupling
{
  namespace
  {
    void require_face(const SurfaceFace &face, const std::size_t n_positions)
    {
      if (face.n_nodes != 3 && face.n_nodes != 4)
        throw dem::InvalidParameter("face " + std::to_string(face.id) + ": number of nodes",
                                    face.n_nodes, "3 (triangle) or 4 (bilinear quad)");
      for (unsigned int i = 0; i < face.n_nodes; ++i)
        if (face.nodes[i] >= n_positions)
          throw dem::InvalidParameter("face " + std::to_string(face.id) + ": node index",
                                      face.nodes[i], "0 <= index < " + std::to_string(n_positions));
    }

    /// The two-point Gauss rule on [0, 1]: abscissae ½ ∓ 1/(2√3), weights ½.
    constexpr double gauss_lo = 0.5 - 0.28867513459481288225;
    constexpr double gauss_hi = 0.5 + 0.28867513459481288225;

    /// |∂x/∂ξ × ∂x/∂η| of a bilinear quad at (ξ, η).
    double quad_jacobian(const dem::Vec3 &x0, const dem::Vec3 &x1, const dem::Vec3 &x2,
                         const dem::Vec3 &x3, const double xi, const double eta)
    {
      const dem::Vec3 d_xi = (1.0 - eta) * (x1 - x0) + eta * (x2 - x3);
      const dem::Vec3 d_eta = (1.0 - xi) * (x3 - x0) + xi * (x2 - x1);
      return d_xi.cross(d_eta).norm();
    }
  } // namespace

  std::array<double, 4> shape_values(const unsigned int n_nodes, const double xi, const double eta)
  {
    if (n_nodes == 3)
      return {1.0 - xi - eta, xi, eta, 0.0};
    return {(1.0 - xi) * (1.0 - eta), xi * (1.0 - eta), xi * eta, (1.0 - xi) * eta};
  }

  dem::Vec3 face_point(const SurfaceFace &face, std::span<const dem::Vec3> positions,
                       const double xi, const double eta)
  {
    require_face(face, positions.size());
    const std::array<double, 4> n = shape_values(face.n_nodes, xi, eta);
    dem::Vec3 x = dem::Vec3::Zero();
    for (unsigned int i = 0; i < face.n_nodes; ++i)
      x += n[i] * positions[face.nodes[i]];
    return x;
  }

  void distribute_load(const SurfaceFace &face, const std::array<double, 4> &shape,
                       const dem::Vec3 &force, std::span<dem::Vec3> loads)
  {
    require_face(face, loads.size());
    for (unsigned int i = 0; i < face.n_nodes; ++i)
      loads[face.nodes[i]] += shape[i] * force; // N_i·f
  }

  double face_area(const SurfaceFace &face, std::span<const dem::Vec3> positions)
  {
    require_face(face, positions.size());
    const dem::Vec3 &x0 = positions[face.nodes[0]], &x1 = positions[face.nodes[1]],
                    &x2 = positions[face.nodes[2]];
    if (face.n_nodes == 3)
      return 0.5 * (x1 - x0).cross(x2 - x0).norm();
    const dem::Vec3 &x3 = positions[face.nodes[3]];
    double a = 0.0;
    for (const double xi : {gauss_lo, gauss_hi})
      for (const double eta : {gauss_lo, gauss_hi})
        a += 0.25 * quad_jacobian(x0, x1, x2, x3, xi, eta);
    return a;
  }

  std::array<double, 4> face_node_areas(const SurfaceFace &face,
                                        std::span<const dem::Vec3> positions)
  {
    require_face(face, positions.size());
    if (face.n_nodes == 3)
      {
        const double third = face_area(face, positions) / 3.0; // ∫ N_i dA = A/3 on a triangle
        return {third, third, third, 0.0};
      }
    const dem::Vec3 &x0 = positions[face.nodes[0]], &x1 = positions[face.nodes[1]],
                    &x2 = positions[face.nodes[2]], &x3 = positions[face.nodes[3]];
    std::array<double, 4> a{0.0, 0.0, 0.0, 0.0};
    for (const double xi : {gauss_lo, gauss_hi})
      for (const double eta : {gauss_lo, gauss_hi})
        {
          const double w = 0.25 * quad_jacobian(x0, x1, x2, x3, xi, eta);
          const std::array<double, 4> n = shape_values(4, xi, eta);
          for (unsigned int i = 0; i < 4; ++i)
            a[i] += w * n[i];
        }
    return a;
  }

  void nodal_areas(std::span<const SurfaceFace> faces, std::span<const dem::Vec3> positions,
                   std::span<double> areas)
  {
    if (areas.size() != positions.size())
      throw dem::InvalidParameter("nodal areas: array size", double(areas.size()),
                                  "one entry per node (" + std::to_string(positions.size()) + ")");
    for (double &a : areas)
      a = 0.0;
    for (const SurfaceFace &f : faces)
      {
        const std::array<double, 4> a = face_node_areas(f, positions);
        for (unsigned int i = 0; i < f.n_nodes; ++i)
          areas[f.nodes[i]] += a[i];
      }
  }

  void face_tractions(std::span<const SurfaceFace> faces, std::span<const dem::Vec3> positions,
                      std::span<const dem::Vec3> node_loads, std::span<dem::Vec3> tractions)
  {
    if (node_loads.size() != positions.size() || tractions.size() != faces.size())
      throw dem::InvalidParameter("face tractions: array size", double(node_loads.size()),
                                  "one load per node and one traction per face");
    std::vector<double> area(positions.size());
    nodal_areas(faces, positions, area);
    for (std::size_t k = 0; k < faces.size(); ++k)
      {
        const SurfaceFace &f = faces[k];
        const std::array<double, 4> a = face_node_areas(f, positions);
        const double a_face = a[0] + a[1] + a[2] + a[3];
        dem::Vec3 t = dem::Vec3::Zero();
        // t_f = Σ_i (∫_f N_i dA / A_f)·(f_i / A_i), so that Σ_f t_f A_f = Σ_i f_i
        for (unsigned int i = 0; i < f.n_nodes; ++i)
          if (area[f.nodes[i]] > 0.0)
            t += (a[i] / area[f.nodes[i]]) * node_loads[f.nodes[i]];
        tractions[k] = a_face > 0.0 ? dem::Vec3(t / a_face) : dem::Vec3::Zero();
      }
  }

  dem::Vec3 total_load(std::span<const dem::Vec3> node_loads)
  {
    dem::Vec3 s = dem::Vec3::Zero();
    for (const dem::Vec3 &f : node_loads)
      s += f;
    return s;
  }
} // namespace coupling
