/// @file
/// The internal force of Lagrange hexahedra (Q1 and Q2, Gauss rule of degree + 1 points per
/// direction) for the explicit solid: f_i = ∫ P(∇u) : ∇φ_i dV, evaluated by sum factorisation over
/// batches of four cells at once, the cells of a batch in the lanes of fixed-size arrays that the
/// compiler turns into AVX2 vector instructions (chosen at run time; SSE2 elsewhere).
///
/// Why not deal.II's FEEvaluation: Debian's deal.II is built without SIMD
/// (DEAL_II_VECTORIZATION_WIDTH_IN_BITS 0), so its cell batches hold one cell, and the explicit
/// belt spends most of its step there. This file has no deal.II in it; the solid fills its tables
/// (dof indices, inverse Jacobians, JxW, materials) from deal.II once, and the step calls apply().
#pragma once

#include <array>
#include <cstddef>
#include <vector>

namespace fem_plugin::internal
{
  /// The elastic law of one cell, as the kernel needs it.
  struct HexCellMaterial
  {
    double lambda = 0.0;             ///< Lamé λ [Pa]
    double mu = 0.0;                 ///< shear modulus μ [Pa]
    bool finite_strain = false;      ///< St. Venant–Kirchhoff (true) or linear (false)
    std::array<double, 9> initial_stress{}; ///< S₀, row-major (finite strain only)

    bool operator==(const HexCellMaterial &) const = default;
  };

  /**
   * Batched internal-force kernel of Q1 or Q2 hexahedra with a trilinear (or any) mapping whose
   * inverse Jacobians and JxW at the Gauss points are given per cell.
   *
   * Conventions: a cell's dofs are given as local indices into the vectors' local storage (owned
   * entries then ghosts), in the order [component][lexicographic node], node = (k n + j) n + i
   * with i along the first reference direction; Gauss points are lexicographic too.
   *
   * Batches: the cells are coloured so that no two cells of one colour share a dof, and a batch
   * holds cells of one colour and one material. The colours run one after the other and the
   * batches of a colour write disjoint dofs, so they can run on several threads while every
   * dof still receives its cells' contributions in one fixed order: the forces are the same bits
   * for any thread count.
   */
  class HexElasticKernel
  {
  public:
    static constexpr unsigned int lanes = 4;

    /// @param degree 1 or 2.
    explicit HexElasticKernel(unsigned int degree = 2);

    unsigned int degree() const { return degree_; }
    unsigned int nodes_per_cell() const { return n_ * n_ * n_; }
    unsigned int points_per_cell() const { return n_ * n_ * n_; }
    std::size_t n_cells() const { return cells_.size(); }
    std::size_t n_batches() const { return batch_first_cell_.size(); }
    std::size_t n_colours() const { return colour_first_batch_.empty() ? 0 : colour_first_batch_.size() - 1; }

    /**
     * Adds one cell.
     * @param dofs 3 × nodes_per_cell() local indices, [component][lexicographic node].
     * @param inverse_jacobians points_per_cell() × 9 values ∂ξ_e/∂x_d at [point][e][d].
     * @param jxw points_per_cell() values: |J| times the Gauss weight.
     */
    void add_cell(const unsigned int *dofs, const double *inverse_jacobians, const double *jxw,
                  const HexCellMaterial &material);

    /// Colours the cells and forms the batches (per colour, cells of one material together, in
    /// the order they were added). Called after the last add_cell() and before apply().
    void finalize();

    /**
     * dst[i] += f_int(src)_i over all cells, with the local dof indices given to add_cell.
     * @param small_strain_only use the linear law σ = λ tr ε I + 2μ ε for every cell (the
     *   stiffness K₀ at rest, for damping and eigenvalue estimates).
     * @param threads OpenMP threads (1: serial); the result does not depend on it.
     */
    void apply(const double *src, double *dst, bool small_strain_only,
               unsigned int threads = 1) const;

  private:
    struct Cell
    {
      unsigned int material;
      std::size_t first_dof, first_point;
    };

    unsigned int degree_, n_;
    std::vector<unsigned int> dofs_;          ///< per cell, 3 n³ indices
    std::vector<double> inverse_jacobians_;   ///< per cell, n³ × 9
    std::vector<double> jxw_;                 ///< per cell, n³
    std::vector<HexCellMaterial> materials_;  ///< distinct materials
    std::vector<Cell> cells_;
    std::vector<unsigned int> order_;         ///< cells sorted by material (batches in order)
    std::vector<std::size_t> batch_first_cell_; ///< index into order_
    std::vector<unsigned int> batch_size_;    ///< cells in the batch, 1..lanes
    /// batches of colour c: [colour_first_batch_[c], colour_first_batch_[c + 1])
    std::vector<std::size_t> colour_first_batch_;

    /// The batched tables that apply() reads: dofs [batch][lane][3 n³] (an unused lane repeats
    /// the batch's last cell and is never written back); geometry [batch][point][10][lane], the
    /// 9 inverse Jacobian entries then JxW (zeros in unused lanes); each batch's material.
    std::vector<unsigned int> batched_dofs_;
    std::vector<double> batch_geometry_;
    std::vector<const HexCellMaterial *> batch_material_;
  };
} // namespace fem_plugin::internal
