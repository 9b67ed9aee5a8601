/// @file
/// The batched hexahedral kernel against closed forms, without deal.II: on affine cells (a
/// sheared, stretched parallelepiped, so J is full and constant) the nodal forces of a
/// displacement u contracted with a test field δu equal ∫ P(∇u) : ∇δu dV, computed here from the
/// analytic gradients with a Gauss rule of more points than the integrand needs.
/// - homogeneous u = A X, δu = B X: f·δu = V P(A) : B for both laws (St. Venant–Kirchhoff with a
///   prestress), Q1 and Q2;
/// - Q2, linear law, quadratic u and δu: ∇u linear, the integrand of degree 2 per direction, so
///   the kernel's 3-point rule is exact and the reference is too;
/// - the forces of every node sum to zero (Σ_i ∇φ_i = 0), and a rigid translation gives none;
/// - six cells of two materials in one kernel (two full batches and a partial one) give each
///   cell's forces exactly as one cell alone does.
/// Tolerance 1e-12 of the largest term: the kernel's sums against the reference's, in doubles.

#include "../../fem_plugin/src/hex_elastic_kernel.h"

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <functional>
#include <stdexcept>
#include <vector>

using fem_plugin::internal::HexCellMaterial;
using fem_plugin::internal::HexElasticKernel;

namespace
{
  using Mat3 = std::array<std::array<double, 3>, 3>;
  using Vec = std::array<double, 3>;

  /// The affine map X = X0 + M ξ of the test cell (ξ ∈ [0, 1]³), and its inverse.
  struct AffineCell
  {
    Vec X0{0.3, -0.2, 0.1};
    Mat3 M{{{0.5, 0.1, 0.05}, {-0.08, 0.4, 0.1}, {0.02, -0.06, 0.2}}};

    Vec point(const Vec &xi) const
    {
      Vec X = X0;
      for (int a = 0; a < 3; ++a)
        for (int b = 0; b < 3; ++b)
          X[a] += M[a][b] * xi[b];
      return X;
    }
    double det() const
    {
      return M[0][0] * (M[1][1] * M[2][2] - M[1][2] * M[2][1]) -
             M[0][1] * (M[1][0] * M[2][2] - M[1][2] * M[2][0]) +
             M[0][2] * (M[1][0] * M[2][1] - M[1][1] * M[2][0]);
    }
    Mat3 inverse() const // ∂ξ/∂X
    {
      const double d = det();
      Mat3 I;
      for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j)
          {
            const int i1 = (j + 1) % 3, i2 = (j + 2) % 3, j1 = (i + 1) % 3, j2 = (i + 2) % 3;
            I[i][j] = (M[i1][j1] * M[i2][j2] - M[i1][j2] * M[i2][j1]) / d;
          }
      return I;
    }
  };

  std::vector<double> gauss_weights(const int n)
  {
    if (n == 2)
      return {0.5, 0.5};
    return {5.0 / 18.0, 8.0 / 18.0, 5.0 / 18.0};
  }

  /// Adds `cell` with the given dofs ([component][lexicographic node]) to the kernel: its J⁻¹
  /// and JxW at the kernel's Gauss points.
  void add(HexElasticKernel &kernel, const AffineCell &cell, const std::vector<unsigned int> &dofs,
           const HexCellMaterial &material)
  {
    const int n = int(kernel.degree()) + 1;
    const Mat3 inv = cell.inverse();
    const std::vector<double> w = gauss_weights(n);
    std::vector<double> inverse_jacobians, jxw;
    for (int k = 0; k < n; ++k)
      for (int j = 0; j < n; ++j)
        for (int i = 0; i < n; ++i)
          {
            for (int e = 0; e < 3; ++e)
              for (int d = 0; d < 3; ++d)
                inverse_jacobians.push_back(inv[e][d]);
            jxw.push_back(cell.det() * w[i] * w[j] * w[k]);
          }
    kernel.add_cell(dofs.data(), inverse_jacobians.data(), jxw.data(), material);
  }

  /// Adds `cell` with the dofs first_dof, first_dof + 1, ... of its own.
  void add(HexElasticKernel &kernel, const AffineCell &cell, const unsigned int first_dof,
           const HexCellMaterial &material)
  {
    std::vector<unsigned int> dofs(3 * kernel.nodes_per_cell());
    for (unsigned int i = 0; i < dofs.size(); ++i)
      dofs[i] = first_dof + i;
    add(kernel, cell, dofs, material);
  }

  /// The nodal values of a field at the cell's nodes, [component][lexicographic node].
  std::vector<double> interpolate(const int degree, const AffineCell &cell,
                                  const std::function<Vec(const Vec &)> &u)
  {
    const int n = degree + 1, nodes = n * n * n;
    std::vector<double> values(3 * nodes);
    for (int k = 0; k < n; ++k)
      for (int j = 0; j < n; ++j)
        for (int i = 0; i < n; ++i)
          {
            const Vec X = cell.point({double(i) / degree, double(j) / degree, double(k) / degree});
            const Vec v = u(X);
            for (int c = 0; c < 3; ++c)
              values[c * nodes + (k * n + j) * n + i] = v[c];
          }
    return values;
  }

  /// The first Piola–Kirchhoff stress of the kernel's laws.
  Mat3 stress(const Mat3 &H, const HexCellMaterial &m)
  {
    Mat3 P{};
    if (!m.finite_strain)
      {
        const double tr = H[0][0] + H[1][1] + H[2][2];
        for (int i = 0; i < 3; ++i)
          for (int j = 0; j < 3; ++j)
            P[i][j] = m.mu * (H[i][j] + H[j][i]) + (i == j ? m.lambda * tr : 0.0);
        return P;
      }
    Mat3 F = H, E{}, S{};
    for (int i = 0; i < 3; ++i)
      F[i][i] += 1.0;
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j)
        {
          for (int k = 0; k < 3; ++k)
            E[i][j] += 0.5 * F[k][i] * F[k][j];
          E[i][j] -= i == j ? 0.5 : 0.0;
        }
    const double trE = E[0][0] + E[1][1] + E[2][2];
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j)
        S[i][j] = 2.0 * m.mu * E[i][j] + (i == j ? m.lambda * trE : 0.0) + m.initial_stress[3 * i + j];
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j)
        for (int k = 0; k < 3; ++k)
          P[i][j] += F[i][k] * S[k][j];
    return P;
  }

  /// ∫ P(∇u) : ∇δu dV over the cell by a 4-point Gauss rule per direction (exact for the
  /// integrands used here: at most degree 3 per direction).
  double reference_work(const AffineCell &cell, const HexCellMaterial &m,
                        const std::function<Mat3(const Vec &)> &grad_u,
                        const std::function<Mat3(const Vec &)> &grad_du)
  {
    const double a = std::sqrt(3.0 / 7.0 - 2.0 / 7.0 * std::sqrt(1.2)),
                 b = std::sqrt(3.0 / 7.0 + 2.0 / 7.0 * std::sqrt(1.2));
    const double x[4] = {-b, -a, a, b};
    const double w[4] = {(18 - std::sqrt(30.0)) / 36, (18 + std::sqrt(30.0)) / 36,
                         (18 + std::sqrt(30.0)) / 36, (18 - std::sqrt(30.0)) / 36};
    double work = 0.0;
    for (int k = 0; k < 4; ++k)
      for (int j = 0; j < 4; ++j)
        for (int i = 0; i < 4; ++i)
          {
            const Vec X = cell.point({0.5 + 0.5 * x[i], 0.5 + 0.5 * x[j], 0.5 + 0.5 * x[k]});
            const Mat3 P = stress(grad_u(X), m), G = grad_du(X);
            double contraction = 0.0;
            for (int r = 0; r < 3; ++r)
              for (int s = 0; s < 3; ++s)
                contraction += P[r][s] * G[r][s];
            work += contraction * 0.125 * w[i] * w[j] * w[k] * cell.det();
          }
    return work;
  }

  double dot(const std::vector<double> &a, const std::vector<double> &b)
  {
    double s = 0.0;
    for (std::size_t i = 0; i < a.size(); ++i)
      s += a[i] * b[i];
    return s;
  }

  const HexCellMaterial linear{2.0e7, 1.5e7, false, {}};
  const HexCellMaterial svk{2.0e7, 1.5e7, true, {3e5, 1e4, -2e4, 1e4, -1e5, 5e4, -2e4, 5e4, 2e5}};

  const Mat3 A{{{2e-2, -1e-2, 3e-2}, {1.5e-2, -2e-2, 1e-2}, {-1e-2, 2.5e-2, 1e-2}}};
  const Mat3 B{{{0.3, 0.7, -0.2}, {-0.5, 0.1, 0.4}, {0.6, -0.3, 0.9}}};
  Vec times(const Mat3 &T, const Vec &X)
  {
    return {T[0][0] * X[0] + T[0][1] * X[1] + T[0][2] * X[2],
            T[1][0] * X[0] + T[1][1] * X[1] + T[1][2] * X[2],
            T[2][0] * X[0] + T[2][1] * X[1] + T[2][2] * X[2]};
  }
} // namespace

TEST(HexElasticKernel, HomogeneousDeformationGivesVolumeTimesStressContractedWithTheTestField)
{
  for (const unsigned int degree : {1u, 2u})
    for (const HexCellMaterial *m : {&linear, &svk})
      {
        const AffineCell cell;
        HexElasticKernel kernel(degree);
        add(kernel, cell, 0, *m);
        kernel.finalize();
        const std::vector<double> u = interpolate(int(degree), cell, [](const Vec &X) { return times(A, X); });
        std::vector<double> f(u.size(), 0.0);
        kernel.apply(u.data(), f.data(), false);

        const Mat3 P = stress(A, *m);
        double expected = 0.0;
        for (int r = 0; r < 3; ++r)
          for (int s = 0; s < 3; ++s)
            expected += P[r][s] * B[r][s] * cell.det();
        const std::vector<double> du = interpolate(int(degree), cell, [](const Vec &X) { return times(B, X); });
        EXPECT_NEAR(dot(f, du), expected, 1e-12 * std::abs(expected))
          << "Q" << degree << (m->finite_strain ? " SVK" : " linear");

        // Σ_i f_i = 0 per component: a translation does no work
        const int nodes = int(kernel.nodes_per_cell());
        double largest = 0.0;
        for (const double v : f)
          largest = std::max(largest, std::abs(v));
        for (int c = 0; c < 3; ++c)
          {
            double sum = 0.0;
            for (int i = 0; i < nodes; ++i)
              sum += f[c * nodes + i];
            EXPECT_NEAR(sum, 0.0, 1e-12 * largest);
          }
      }
}

TEST(HexElasticKernel, SmallStrainOnlyUsesTheLinearLawForEveryCell)
{
  const AffineCell cell;
  HexElasticKernel a(2), b(2);
  add(a, cell, 0, svk);
  add(b, cell, 0, linear);
  a.finalize();
  b.finalize();
  const std::vector<double> u = interpolate(2, cell, [](const Vec &X) { return times(A, X); });
  std::vector<double> fa(u.size(), 0.0), fb(u.size(), 0.0);
  a.apply(u.data(), fa.data(), true);
  b.apply(u.data(), fb.data(), false);
  for (std::size_t i = 0; i < u.size(); ++i)
    EXPECT_EQ(fa[i], fb[i]);
}

TEST(HexElasticKernel, QuadraticFieldsOnQ2AreIntegratedExactly)
{
  // u = A X + (a X₀X₁, b X₁X₂, c X₂²)-like terms; δu likewise with other coefficients
  const auto u_of = [](const Vec &X) {
    Vec v = times(A, X);
    v[0] += 3e-2 * X[0] * X[1];
    v[1] += -2e-2 * X[1] * X[2] + 1e-2 * X[0] * X[0];
    v[2] += 4e-2 * X[2] * X[2];
    return v;
  };
  const auto grad_u = [](const Vec &X) {
    Mat3 G = A;
    G[0][0] += 3e-2 * X[1];
    G[0][1] += 3e-2 * X[0];
    G[1][1] += -2e-2 * X[2];
    G[1][2] += -2e-2 * X[1];
    G[1][0] += 2e-2 * X[0];
    G[2][2] += 8e-2 * X[2];
    return G;
  };
  const auto du_of = [](const Vec &X) {
    Vec v = times(B, X);
    v[0] += 0.4 * X[2] * X[2];
    v[1] += -0.3 * X[0] * X[2];
    v[2] += 0.2 * X[0] * X[1];
    return v;
  };
  const auto grad_du = [](const Vec &X) {
    Mat3 G = B;
    G[0][2] += 0.8 * X[2];
    G[1][0] += -0.3 * X[2];
    G[1][2] += -0.3 * X[0];
    G[2][0] += 0.2 * X[1];
    G[2][1] += 0.2 * X[0];
    return G;
  };
  const AffineCell cell;
  HexElasticKernel kernel(2);
  add(kernel, cell, 0, linear);
  kernel.finalize();
  const std::vector<double> u = interpolate(2, cell, u_of), du = interpolate(2, cell, du_of);
  std::vector<double> f(u.size(), 0.0);
  kernel.apply(u.data(), f.data(), false);
  const double expected = reference_work(cell, linear, grad_u, grad_du);
  EXPECT_NEAR(dot(f, du), expected, 1e-12 * std::abs(expected));
}

TEST(HexElasticKernel, CellsInBatchesOfMixedMaterialsGiveEachCellsOwnForces)
{
  // six cells, alternately linear and SVK (two partial batches of three, one per material), each
  // shifted and with its own dofs, against each cell in a kernel of its own
  for (const unsigned int degree : {1u, 2u})
    {
      const int nodes = int(degree + 1) * int(degree + 1) * int(degree + 1), per_cell = 3 * nodes;
      HexElasticKernel all(degree);
      std::vector<AffineCell> cells(6);
      std::vector<double> u(6 * per_cell);
      for (unsigned int c = 0; c < 6; ++c)
        {
          cells[c].X0[0] += 0.7 * c;
          cells[c].M[0][0] *= 1.0 + 0.1 * c;
          add(all, cells[c], c * per_cell, c % 2 ? svk : linear);
          const std::vector<double> uc = interpolate(int(degree), cells[c], [c](const Vec &X) {
            Vec v = times(A, X);
            v[2] += 1e-2 * c * X[0] * X[0];
            return v;
          });
          std::copy(uc.begin(), uc.end(), u.begin() + c * per_cell);
        }
      all.finalize();
      EXPECT_EQ(all.n_batches(), 2u);
      std::vector<double> f(u.size(), 0.0);
      all.apply(u.data(), f.data(), false);
      for (unsigned int c = 0; c < 6; ++c)
        {
          HexElasticKernel one(degree);
          add(one, cells[c], 0, c % 2 ? svk : linear);
          one.finalize();
          std::vector<double> fc(per_cell, 0.0);
          one.apply(u.data() + c * per_cell, fc.data(), false);
          for (int i = 0; i < per_cell; ++i)
            EXPECT_EQ(f[c * per_cell + i], fc[i]) << "cell " << c << " entry " << i;
        }
    }
}

TEST(HexElasticKernel, FiveCellsOfOneMaterialFillOneBatchAndStartAnother)
{
  const AffineCell cell;
  HexElasticKernel kernel(1);
  for (unsigned int c = 0; c < 5; ++c)
    add(kernel, cell, 24 * c, linear);
  kernel.finalize();
  EXPECT_EQ(kernel.n_batches(), 2u);
  std::vector<double> u(5 * 24), f(5 * 24, 0.0);
  for (unsigned int c = 0; c < 5; ++c)
    {
      const std::vector<double> uc = interpolate(1, cell, [](const Vec &X) { return times(A, X); });
      std::copy(uc.begin(), uc.end(), u.begin() + 24 * c);
    }
  kernel.apply(u.data(), f.data(), false);
  for (unsigned int c = 1; c < 5; ++c)
    for (int i = 0; i < 24; ++i)
      EXPECT_EQ(f[24 * c + i], f[i]);
}

namespace
{
  /// nx × ny × nz copies of the test cell's shape, translated to tile space (cell (a, b, c) at
  /// X0 + M (a, b, c)), sharing the dofs of their common nodes: node (I, J, K) of the grid of
  /// (nx p + 1) × (ny p + 1) × (nz p + 1) nodes has dofs component × n_nodes + its index.
  struct Grid
  {
    unsigned int degree, nx, ny, nz;
    unsigned int nodes_x() const { return nx * degree + 1; }
    unsigned int nodes_y() const { return ny * degree + 1; }
    unsigned int nodes_z() const { return nz * degree + 1; }
    unsigned int n_nodes() const { return nodes_x() * nodes_y() * nodes_z(); }
    unsigned int node(unsigned int I, unsigned int J, unsigned int K) const
    {
      return (K * nodes_y() + J) * nodes_x() + I;
    }
    AffineCell cell(unsigned int a, unsigned int b, unsigned int c) const
    {
      AffineCell cell;
      const Vec shift = AffineCell{}.point({double(a), double(b), double(c)});
      cell.X0 = shift;
      return cell;
    }
    /// Adds every cell to `kernel` with material `m`.
    void add_to(HexElasticKernel &kernel, const HexCellMaterial &m) const
    {
      const int n = int(degree) + 1, nodes = n * n * n;
      for (unsigned int c = 0; c < nz; ++c)
        for (unsigned int b = 0; b < ny; ++b)
          for (unsigned int a = 0; a < nx; ++a)
            {
              std::vector<unsigned int> dofs(3 * nodes);
              for (int k = 0; k < n; ++k)
                for (int j = 0; j < n; ++j)
                  for (int i = 0; i < n; ++i)
                    for (unsigned int comp = 0; comp < 3; ++comp)
                      dofs[comp * nodes + (k * n + j) * n + i] =
                        comp * n_nodes() + node(a * degree + i, b * degree + j, c * degree + k);
              add(kernel, cell(a, b, c), dofs, m);
            }
    }
    /// The nodal values of a field, [component][node].
    std::vector<double> interpolate(const std::function<Vec(const Vec &)> &u) const
    {
      std::vector<double> v(3 * n_nodes());
      for (unsigned int K = 0; K < nodes_z(); ++K)
        for (unsigned int J = 0; J < nodes_y(); ++J)
          for (unsigned int I = 0; I < nodes_x(); ++I)
            {
              const Vec X = AffineCell{}.point({double(I) / degree, double(J) / degree, double(K) / degree});
              const Vec value = u(X);
              for (unsigned int c = 0; c < 3; ++c)
                v[c * n_nodes() + node(I, J, K)] = value[c];
            }
      return v;
    }
  };
} // namespace

// A 5 x 4 x 3 grid of cells that share their nodes: 8 colours (a node is shared by up to 8
// cells); under a homogeneous deformation the interior nodes carry no force (equilibrium, to
// 1e-9 of the largest nodal force) and f·δu = V P : B over the whole grid; 1, 2 and 3 threads
// give the same bits.
TEST(HexElasticKernel, SharedNodesOfAGridAreSummedAlikeOnAnyThreadCount)
{
  for (const unsigned int degree : {1u, 2u})
    {
      const Grid grid{degree, 5, 4, 3};
      HexElasticKernel kernel(degree);
      grid.add_to(kernel, svk);
      kernel.finalize();
      EXPECT_EQ(kernel.n_colours(), 8u);
      const std::vector<double> u = grid.interpolate([](const Vec &X) { return times(A, X); });
      std::vector<double> f1(u.size(), 0.0), f2(u.size(), 0.0), f3(u.size(), 0.0);
      kernel.apply(u.data(), f1.data(), false, 1);
      kernel.apply(u.data(), f2.data(), false, 2);
      kernel.apply(u.data(), f3.data(), false, 3);
      for (std::size_t i = 0; i < u.size(); ++i)
        {
          ASSERT_EQ(f1[i], f2[i]) << "Q" << degree << " entry " << i;
          ASSERT_EQ(f1[i], f3[i]) << "Q" << degree << " entry " << i;
        }
      double largest = 0.0;
      for (const double v : f1)
        largest = std::max(largest, std::abs(v));
      for (unsigned int K = 1; K + 1 < grid.nodes_z(); ++K)
        for (unsigned int J = 1; J + 1 < grid.nodes_y(); ++J)
          for (unsigned int I = 1; I + 1 < grid.nodes_x(); ++I)
            for (unsigned int c = 0; c < 3; ++c)
              ASSERT_NEAR(f1[c * grid.n_nodes() + grid.node(I, J, K)], 0.0, 1e-9 * largest);
      const Mat3 P = stress(A, svk);
      double expected = 0.0;
      for (int r = 0; r < 3; ++r)
        for (int q = 0; q < 3; ++q)
          expected += P[r][q] * B[r][q] * AffineCell{}.det() * 60.0;
      const std::vector<double> du = grid.interpolate([](const Vec &X) { return times(B, X); });
      EXPECT_NEAR(dot(f1, du), expected, 1e-12 * std::abs(expected));
    }
}

TEST(HexElasticKernel, RefusesToApplyCellsAddedAfterFinalize)
{
  const AffineCell cell;
  HexElasticKernel kernel(1);
  add(kernel, cell, 0, linear);
  std::vector<double> u(48, 0.0), f(48, 0.0);
  EXPECT_THROW(kernel.apply(u.data(), f.data(), false), std::logic_error);
  kernel.finalize();
  add(kernel, cell, 24, linear);
  EXPECT_THROW(kernel.apply(u.data(), f.data(), false), std::logic_error);
  kernel.finalize();
  EXPECT_NO_THROW(kernel.apply(u.data(), f.data(), false));
}

TEST(HexElasticKernel, RefusesOtherDegrees)
{
  EXPECT_THROW(HexElasticKernel(3), std::exception);
  EXPECT_THROW(HexElasticKernel(0), std::exception);
}
