/// @file
/// The batched hexahedral internal-force kernel (see hex_elastic_kernel.h).
///
/// Per batch of four cells, per component c: the reference gradients ∂u_c/∂ξ_e at the Gauss
/// points by sum factorisation (one 1-D contraction per direction, n⁴ multiply-adds each instead
/// of n⁶), then per point H = (∂u/∂ξ) J⁻¹, the stress P(H), and the factor G = JxW P J⁻ᵀ that the
/// transposed contractions turn into f_i = Σ_q G_q : ∇_ξ φ_i(ξ_q) = ∫ P : ∇φ_i dV.
///
/// The four cells sit in the innermost index of every array ([...][lane]), so every loop over a
/// lane is four independent copies of the same arithmetic: the compiler vectorises them, and the
/// sums run in the same order in every lane and every build (no fused multiply-add is enabled),
/// so the AVX2 and the SSE2 versions give the same bits.

#include "hex_elastic_kernel.h"

#include <dem/core/error.h>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <stdexcept>
#include <string>

namespace fem_plugin::internal
{
  namespace
  {
    constexpr unsigned int L = HexElasticKernel::lanes;

    /// The 1-D Lagrange basis of degree n − 1 on the nodes {0, 1} (n = 2) or {0, ½, 1} (n = 3)
    /// — FE_Q's support points for degrees 1 and 2 — at the n Gauss points of [0, 1].
    template <int n>
    struct Basis1d
    {
      double value[n][n];      ///< value[q][i] = ℓ_i(x_q)
      double derivative[n][n]; ///< derivative[q][i] = ℓ_i'(x_q)

      Basis1d()
      {
        double x[n];
        if constexpr (n == 2)
          {
            const double h = 0.5 / std::sqrt(3.0);
            x[0] = 0.5 - h;
            x[1] = 0.5 + h;
          }
        else
          {
            const double h = 0.5 * std::sqrt(0.6);
            x[0] = 0.5 - h;
            x[1] = 0.5;
            x[2] = 0.5 + h;
          }
        for (int q = 0; q < n; ++q)
          {
            const double t = x[q];
            if constexpr (n == 2)
              {
                value[q][0] = 1.0 - t;
                value[q][1] = t;
                derivative[q][0] = -1.0;
                derivative[q][1] = 1.0;
              }
            else
              {
                value[q][0] = 2.0 * (t - 0.5) * (t - 1.0);
                value[q][1] = 4.0 * t * (1.0 - t);
                value[q][2] = 2.0 * t * (t - 0.5);
                derivative[q][0] = 4.0 * t - 3.0;
                derivative[q][1] = 4.0 - 8.0 * t;
                derivative[q][2] = 4.0 * t - 1.0;
              }
          }
      }
    };

    /// out(k, j, i) (+)= Σ_b M(a, b) in(…b…) along direction `dir` (a the output index in that
    /// direction; M(b, a) when `transpose`), for all lanes. Arrays are [k][j][i][lane].
    template <int n, int dir, bool transpose, bool add>
    [[gnu::always_inline]] inline void contract(const double (&M)[n][n], const double *__restrict in,
                         double *__restrict out)
    {
      for (int k = 0; k < n; ++k)
        for (int j = 0; j < n; ++j)
          for (int i = 0; i < n; ++i)
            {
              const int a = dir == 0 ? i : dir == 1 ? j : k;
              double acc[L] = {};
              for (int b = 0; b < n; ++b)
                {
                  const int from = dir == 0 ? (k * n + j) * n + b
                                 : dir == 1 ? (k * n + b) * n + i
                                            : (b * n + j) * n + i;
                  const double m = transpose ? M[b][a] : M[a][b];
                  for (unsigned int l = 0; l < L; ++l)
                    acc[l] += m * in[from * L + l];
                }
              double *o = out + ((k * n + j) * n + i) * L;
              for (unsigned int l = 0; l < L; ++l)
                o[l] = add ? o[l] + acc[l] : acc[l];
            }
    }

    /// The reference gradient of one component: g[e] = ∂u/∂ξ_e at every point.
    template <int n>
    [[gnu::always_inline]] inline void evaluate_gradient(const Basis1d<n> &B, const double *__restrict u,
                                  double *__restrict g0, double *__restrict g1,
                                  double *__restrict g2)
    {
      constexpr int size = n * n * n * L;
      double tv[size], td[size], t[size];
      contract<n, 0, false, false>(B.value, u, tv);
      contract<n, 0, false, false>(B.derivative, u, td);
      contract<n, 1, false, false>(B.value, td, t); // ∂/∂ξ₀
      contract<n, 2, false, false>(B.value, t, g0);
      contract<n, 1, false, false>(B.derivative, tv, t); // ∂/∂ξ₁
      contract<n, 2, false, false>(B.value, t, g1);
      contract<n, 1, false, false>(B.value, tv, t); // ∂/∂ξ₂
      contract<n, 2, false, false>(B.derivative, t, g2);
    }

    /// The transpose: r_i = Σ_q Σ_e G_e(q) ∂φ_i/∂ξ_e(q), for one component.
    template <int n>
    [[gnu::always_inline]] inline void integrate_gradient(const Basis1d<n> &B, const double *__restrict G0,
                                   const double *__restrict G1, const double *__restrict G2,
                                   double *__restrict r)
    {
      constexpr int size = n * n * n * L;
      double a[size], s[size];
      contract<n, 2, true, false>(B.value, G0, a);
      contract<n, 1, true, false>(B.value, a, s); // the ξ₀ part before its last contraction
      contract<n, 0, true, false>(B.derivative, s, r);
      contract<n, 2, true, false>(B.value, G1, a);
      contract<n, 1, true, false>(B.derivative, a, s); // the ξ₁ part
      contract<n, 2, true, false>(B.derivative, G2, a);
      contract<n, 1, true, true>(B.value, a, s); // + the ξ₂ part: both end with ℓ along ξ₀
      contract<n, 0, true, true>(B.value, s, r);
    }

    /// One batch: r = f_int of the lanes' cells. u, r: [3][n³][L]; geometry: [n³][10][L].
    /// `linear`: σ(ε) in place of St. Venant–Kirchhoff (a template argument, so that the lane
    /// loop has no branch and vectorises).
    template <int n, bool linear>
    [[gnu::always_inline]] inline void batch_force(const Basis1d<n> &B, const double *__restrict u,
                            const double *__restrict geometry, const HexCellMaterial &m,
                            double *__restrict r)
    {
      constexpr int points = n * n * n, size = points * L;
      double g[3][3][size]; // g[c][e]: ∂u_c/∂ξ_e, then the factor G[c][e]
      for (int c = 0; c < 3; ++c)
        evaluate_gradient<n>(B, u + c * size, g[c][0], g[c][1], g[c][2]);

      const double lambda = m.lambda, two_mu = 2.0 * m.mu;
      double S0[9];
      for (int i = 0; i < 9; ++i)
        S0[i] = m.initial_stress[i];
      for (int q = 0; q < points; ++q)
        {
          const double *geo = geometry + q * 10 * L;
          for (unsigned int l = 0; l < L; ++l)
            {
              double J[3][3]; // J⁻¹: ∂ξ_e/∂x_d
              for (int e = 0; e < 3; ++e)
                for (int d = 0; d < 3; ++d)
                  J[e][d] = geo[(3 * e + d) * L + l];
              const double jxw = geo[9 * L + l];
              double H[3][3]; // ∇u = (∂u/∂ξ) J⁻¹
              for (int c = 0; c < 3; ++c)
                for (int d = 0; d < 3; ++d)
                  H[c][d] = g[c][0][q * L + l] * J[0][d] + g[c][1][q * L + l] * J[1][d] +
                            g[c][2][q * L + l] * J[2][d];
              double P[3][3];
              if constexpr (linear)
                {
                  // σ = λ tr(ε) I + 2μ ε, ε = ½(H + Hᵀ)
                  const double lambda_tr = lambda * (H[0][0] + H[1][1] + H[2][2]);
                  for (int i = 0; i < 3; ++i)
                    for (int j = 0; j < 3; ++j)
                      P[i][j] = two_mu * 0.5 * (H[i][j] + H[j][i]) + (i == j ? lambda_tr : 0.0);
                }
              else
                {
                  // E = ½(H + Hᵀ + HᵀH) (= ½(FᵀF − I) without its cancellation), S = λ tr(E) I
                  // + 2μ E + S₀, P = F S with F = I + H
                  double E[3][3];
                  for (int i = 0; i < 3; ++i)
                    for (int j = 0; j < 3; ++j)
                      E[i][j] = 0.5 * (H[i][j] + H[j][i] + H[0][i] * H[0][j] + H[1][i] * H[1][j] +
                                       H[2][i] * H[2][j]);
                  const double lambda_tr = lambda * (E[0][0] + E[1][1] + E[2][2]);
                  double S[3][3];
                  for (int i = 0; i < 3; ++i)
                    for (int j = 0; j < 3; ++j)
                      S[i][j] = two_mu * E[i][j] + (i == j ? lambda_tr : 0.0) + S0[3 * i + j];
                  for (int i = 0; i < 3; ++i)
                    for (int j = 0; j < 3; ++j)
                      P[i][j] = S[i][j] + H[i][0] * S[0][j] + H[i][1] * S[1][j] + H[i][2] * S[2][j];
                }
              // G = JxW P J⁻ᵀ: G[c][e] = JxW Σ_d P[c][d] ∂ξ_e/∂x_d
              for (int c = 0; c < 3; ++c)
                for (int e = 0; e < 3; ++e)
                  g[c][e][q * L + l] =
                    jxw * (P[c][0] * J[e][0] + P[c][1] * J[e][1] + P[c][2] * J[e][2]);
            }
        }
      for (int c = 0; c < 3; ++c)
        integrate_gradient<n>(B, g[c][0], g[c][1], g[c][2], r + c * size);
    }

    /// Every batch, gathered from src and added into dst. One function per degree, compiled
    /// twice: for AVX2 and for the baseline, the loader picking one at run time (everything it
    /// calls is inlined, so that it is compiled for the clone's instruction set too).
    template <int n>
    [[gnu::always_inline]] inline void all_batches(const unsigned int *dofs, const double *geometry,
                            const HexCellMaterial *const *materials, const unsigned int *sizes,
                            const std::size_t n_batches, const double *src, double *dst,
                            const bool small_strain_only)
    {
      static const Basis1d<n> basis;
      constexpr int per_lane = 3 * n * n * n, size = n * n * n * L;
      alignas(64) double u[3 * size], r[3 * size];
      for (std::size_t b = 0; b < n_batches; ++b)
        {
          const unsigned int *batch_dofs = dofs + b * L * per_lane;
          const unsigned int active = sizes[b];
          for (int i = 0; i < per_lane; ++i)
            for (unsigned int l = 0; l < L; ++l)
              u[i * L + l] = l < active ? src[batch_dofs[l * per_lane + i]] : 0.0;
          const HexCellMaterial &m = *materials[b];
          const double *batch_geometry = geometry + b * (n * n * n) * 10 * L;
          if (small_strain_only || !m.finite_strain)
            batch_force<n, true>(basis, u, batch_geometry, m, r);
          else
            batch_force<n, false>(basis, u, batch_geometry, m, r);
          for (unsigned int l = 0; l < active; ++l)
            for (int i = 0; i < per_lane; ++i)
              dst[batch_dofs[l * per_lane + i]] += r[i * L + l];
        }
    }

    __attribute__((target_clones("avx2", "default"))) void
    all_batches_q1(const unsigned int *dofs, const double *geometry,
                   const HexCellMaterial *const *materials, const unsigned int *sizes,
                   const std::size_t n_batches, const double *src, double *dst,
                   const bool small_strain_only)
    {
      all_batches<2>(dofs, geometry, materials, sizes, n_batches, src, dst, small_strain_only);
    }

    __attribute__((target_clones("avx2", "default"))) void
    all_batches_q2(const unsigned int *dofs, const double *geometry,
                   const HexCellMaterial *const *materials, const unsigned int *sizes,
                   const std::size_t n_batches, const double *src, double *dst,
                   const bool small_strain_only)
    {
      all_batches<3>(dofs, geometry, materials, sizes, n_batches, src, dst, small_strain_only);
    }
  } // namespace

  HexElasticKernel::HexElasticKernel(const unsigned int degree) : degree_(degree), n_(degree + 1)
  {
    if (degree != 1 && degree != 2)
      throw dem::InvalidParameter("degree", double(degree), "1 or 2 (Q1 or Q2 hexahedra)");
  }

  void HexElasticKernel::add_cell(const unsigned int *dofs, const double *inverse_jacobians,
                                  const double *jxw, const HexCellMaterial &material)
  {
    const unsigned int nodes = nodes_per_cell(), points = points_per_cell();
    auto found = std::find(materials_.begin(), materials_.end(), material);
    if (found == materials_.end())
      found = materials_.insert(materials_.end(), material);
    cells_.push_back({static_cast<unsigned int>(found - materials_.begin()), dofs_.size(),
                      jxw_.size()});
    dofs_.insert(dofs_.end(), dofs, dofs + 3 * nodes);
    inverse_jacobians_.insert(inverse_jacobians_.end(), inverse_jacobians,
                              inverse_jacobians + 9 * points);
    jxw_.insert(jxw_.end(), jxw, jxw + points);
  }

  void HexElasticKernel::finalize()
  {
    // Greedy colouring in the order the cells were added: each cell takes the smallest colour
    // that no cell sharing one of its dofs has (a structured hex mesh needs 8; one cell thick, 4).
    const unsigned int per_cell = 3 * nodes_per_cell();
    const unsigned int n_dofs =
      dofs_.empty() ? 0u : *std::max_element(dofs_.begin(), dofs_.end()) + 1u;
    std::vector<std::vector<unsigned int>> cells_of_dof(n_dofs);
    for (unsigned int c = 0; c < cells_.size(); ++c)
      for (unsigned int i = 0; i < per_cell; ++i)
        {
          std::vector<unsigned int> &list = cells_of_dof[dofs_[cells_[c].first_dof + i]];
          if (list.empty() || list.back() != c)
            list.push_back(c);
        }
    std::vector<unsigned int> colour(cells_.size(), 0);
    std::vector<char> taken;
    for (unsigned int c = 0; c < cells_.size(); ++c)
      {
        taken.assign(taken.size(), 0);
        for (unsigned int i = 0; i < per_cell; ++i)
          for (const unsigned int other : cells_of_dof[dofs_[cells_[c].first_dof + i]])
            if (other < c)
              {
                if (colour[other] >= taken.size())
                  taken.resize(colour[other] + 1, 0);
                taken[colour[other]] = 1;
              }
        colour[c] = static_cast<unsigned int>(std::find(taken.begin(), taken.end(), 0) - taken.begin());
      }

    order_.resize(cells_.size());
    std::iota(order_.begin(), order_.end(), 0u);
    std::stable_sort(order_.begin(), order_.end(), [&](unsigned int a, unsigned int b) {
      if (colour[a] != colour[b])
        return colour[a] < colour[b];
      return cells_[a].material < cells_[b].material;
    });
    batch_first_cell_.clear();
    batch_size_.clear();
    colour_first_batch_.clear();
    for (std::size_t c = 0; c < order_.size();)
      {
        if (c == 0 || colour[order_[c]] != colour[order_[c - 1]])
          colour_first_batch_.push_back(batch_first_cell_.size());
        std::size_t end = c + 1;
        while (end < order_.size() && end - c < lanes &&
               cells_[order_[end]].material == cells_[order_[c]].material &&
               colour[order_[end]] == colour[order_[c]])
          ++end;
        batch_first_cell_.push_back(c);
        batch_size_.push_back(static_cast<unsigned int>(end - c));
        c = end;
      }
    colour_first_batch_.push_back(batch_first_cell_.size());

    // The batched tables: dofs [batch][lane][3 n³] (unused lanes repeat lane 0's, never
    // written), geometry [batch][point][10][lane] (zeros in unused lanes).
    const unsigned int per_lane = per_cell, points = points_per_cell();
    batched_dofs_.assign(n_batches() * lanes * per_lane, 0u);
    batch_geometry_.assign(n_batches() * points * 10 * lanes, 0.0);
    batch_material_.resize(n_batches());
    for (std::size_t b = 0; b < n_batches(); ++b)
      {
        batch_material_[b] = &materials_[cells_[order_[batch_first_cell_[b]]].material];
        for (unsigned int l = 0; l < lanes; ++l)
          {
            const Cell &cell =
              cells_[order_[batch_first_cell_[b] + std::min(l, batch_size_[b] - 1)]];
            std::copy_n(dofs_.begin() + cell.first_dof, per_lane,
                        batched_dofs_.begin() + (b * lanes + l) * per_lane);
            if (l >= batch_size_[b])
              continue;
            for (unsigned int q = 0; q < points; ++q)
              {
                double *geo = batch_geometry_.data() + ((b * points + q) * 10) * lanes + l;
                for (unsigned int k = 0; k < 9; ++k)
                  geo[k * lanes] = inverse_jacobians_[(cell.first_point + q) * 9 + k];
                geo[9 * lanes] = jxw_[cell.first_point + q];
              }
          }
      }
  }

  void HexElasticKernel::apply(const double *src, double *dst, const bool small_strain_only,
                               const unsigned int threads) const
  {
    if (order_.size() != cells_.size())
      throw std::logic_error("HexElasticKernel::apply: cells were added after finalize()");
    const auto run = [&](const std::size_t first, const std::size_t last) {
      const std::size_t per_batch = std::size_t(lanes) * 3 * nodes_per_cell();
      const std::size_t geometry_per_batch = std::size_t(points_per_cell()) * 10 * lanes;
      (degree_ == 1 ? all_batches_q1 : all_batches_q2)(
        batched_dofs_.data() + first * per_batch, batch_geometry_.data() + first * geometry_per_batch,
        batch_material_.data() + first, batch_size_.data() + first, last - first, src, dst,
        small_strain_only);
    };
    const int n_threads = static_cast<int>(std::max(1u, threads));
    if (n_threads == 1)
      {
        run(0, n_batches());
        return;
      }
    // One team; per colour, each thread takes a contiguous share of the colour's batches (they
    // write disjoint dofs), and the implicit barrier of the loop ends the colour.
#pragma omp parallel num_threads(n_threads)
    for (std::size_t c = 0; c + 1 < colour_first_batch_.size(); ++c)
      {
        const std::size_t first = colour_first_batch_[c], count = colour_first_batch_[c + 1] - first;
#pragma omp for schedule(static)
        for (int t = 0; t < n_threads; ++t)
          run(first + count * std::size_t(t) / std::size_t(n_threads),
              first + count * std::size_t(t + 1) / std::size_t(n_threads));
      }
  }
} // namespace fem_plugin::internal
