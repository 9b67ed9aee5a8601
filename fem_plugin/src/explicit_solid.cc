/// @file
/// Explicit elastodynamics with deal.II: the implementation behind fem_plugin::ExplicitSolid.
///
/// The program reads like deal.II's tutorials: set up the mesh and the finite element, build the
/// matrix-free operator and the lumped mass, estimate the stable step, then march in time. What
/// is specific to the coupling is the surface (section 4): the boundary faces the particles touch,
/// numbered the same way on any number of MPI ranks, with positions and velocities read from the
/// FE solution and loads written back into the right-hand side.

#include <fem_plugin/explicit_solid.h>

#include "hex_elastic_kernel.h"

#include <dem/system/checkpoint.h>

#include <dem/core/error.h>

#include <deal.II/base/conditional_ostream.h>
#include <deal.II/base/index_set.h>
#include <deal.II/base/mpi.h>
#include <deal.II/base/qprojector.h>
#include <deal.II/base/quadrature_lib.h>
#include <deal.II/base/timer.h>
#include <deal.II/base/utilities.h>
#include <deal.II/distributed/tria.h>
#include <deal.II/dofs/dof_handler.h>
#include <deal.II/dofs/dof_tools.h>
#include <deal.II/fe/fe_q.h>
#include <deal.II/fe/fe_system.h>
#include <deal.II/fe/fe_tools.h>
#include <deal.II/fe/fe_values.h>
#include <deal.II/fe/mapping_q1.h>
#include <deal.II/grid/grid_generator.h>
#include <deal.II/grid/grid_in.h>
#include <deal.II/grid/grid_tools.h>
#include <deal.II/lac/affine_constraints.h>
#include <deal.II/lac/la_parallel_vector.h>
#include <deal.II/lac/trilinos_sparse_matrix.h>
#include <deal.II/lac/trilinos_sparsity_pattern.h>
#include <deal.II/lac/trilinos_vector.h>
#include <deal.II/matrix_free/fe_evaluation.h>
#include <deal.II/matrix_free/matrix_free.h>
#include <deal.II/numerics/data_out.h>

#include <omp.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <fstream>
#include <limits>
#include <map>
#include <numeric>
#include <sstream>

namespace fem_plugin
{
  using namespace dealii;
  constexpr int dim = 3;
  using VectorType = LinearAlgebra::distributed::Vector<double>;

  namespace
  {
    Point<dim> to_point(const dem::Vec3 &x) { return Point<dim>(x[0], x[1], x[2]); }
    dem::Vec3 to_vec3(const Point<dim> &p) { return dem::Vec3(p[0], p[1], p[2]); }

    double lame_lambda(const SolidMaterial &m)
    {
      return m.youngs_modulus * m.poisson_ratio /
             ((1.0 + m.poisson_ratio) * (1.0 - 2.0 * m.poisson_ratio));
    }
    double lame_mu(const SolidMaterial &m)
    {
      return m.youngs_modulus / (2.0 * (1.0 + m.poisson_ratio));
    }

    /// A start vector for the power iteration that depends on the support point, not on the dof
    /// number, so that every partition starts (and ends) alike: a hash of the coordinates' bits.
    double position_hash(const Point<dim> &x, const unsigned int component)
    {
      std::uint64_t h = 1469598103934665603ULL ^ component;
      for (unsigned int d = 0; d < dim; ++d)
        {
          std::uint64_t bits;
          const double c = x[d] + 0.0; // +0.0 folds −0 into 0
          std::memcpy(&bits, &c, sizeof bits);
          h = (h ^ bits) * 1099511628211ULL;
          h ^= h >> 29;
        }
      return double(h >> 11) / double(1ULL << 53) - 0.5;
    }

    /// A number for a cell that does not depend on the partition (deal.II's global active cell
    /// index does): the coarse cell, then the child index at each refinement level, in base 8.
    std::int64_t partition_free_cell_number(const CellId &id)
    {
      std::int64_t n = std::int64_t(id.get_coarse_cell_id());
      for (const std::uint8_t child : id.get_child_indices())
        n = 8 * n + child;
      return n;
    }

    void validate(const SolidParameters &p)
    {
      if (p.degree != 1 && p.degree != 2)
        throw dem::InvalidParameter("degree", p.degree, "1 or 2");
      if (p.materials.empty())
        throw dem::InvalidParameter("materials", "at least one material is needed");
      for (std::size_t k = 0; k < p.materials.size(); ++k)
        {
          const SolidMaterial &m = p.materials[k];
          const std::string prefix = "materials[" + std::to_string(k) + "].";
          if (!(m.youngs_modulus > 0.0) || !std::isfinite(m.youngs_modulus))
            throw dem::InvalidParameter(prefix + "youngs_modulus", m.youngs_modulus, "E > 0");
          if (!(m.poisson_ratio > -1.0 && m.poisson_ratio < 0.5))
            throw dem::InvalidParameter(prefix + "poisson_ratio", m.poisson_ratio,
                                        "-1 < nu < 0.5");
          if (!(m.density > 0.0) || !std::isfinite(m.density))
            throw dem::InvalidParameter(prefix + "density", m.density, "rho > 0");
          const auto &s = m.initial_stress;
          const bool has_initial_stress =
            std::any_of(s.begin(), s.end(), [](const double x) { return x != 0.0; });
          if (has_initial_stress && m.law != ElasticLaw::st_venant_kirchhoff)
            throw dem::InvalidParameter(prefix + "initial_stress",
                                        "an initial stress needs the St. Venant-Kirchhoff law "
                                        "(under the linear law it has no geometric stiffness)");
          if (s[1] != s[3] || s[2] != s[6] || s[5] != s[7])
            throw dem::InvalidParameter(prefix + "initial_stress", "must be symmetric");
        }
      if (p.stiffness_operator == StiffnessOperator::trilinos_matrix)
        for (const SolidMaterial &m : p.materials)
          if (m.law != ElasticLaw::linear)
            throw dem::InvalidParameter("stiffness_operator",
                                        "the assembled Trilinos matrix needs the linear law in "
                                        "every material (St. Venant-Kirchhoff is matrix-free)");
      if (p.rayleigh_mass < 0.0 || !std::isfinite(p.rayleigh_mass))
        throw dem::InvalidParameter("rayleigh_mass", p.rayleigh_mass, "alpha >= 0 [1/s]");
      if (p.rayleigh_stiffness < 0.0 || !std::isfinite(p.rayleigh_stiffness))
        throw dem::InvalidParameter("rayleigh_stiffness", p.rayleigh_stiffness, "beta >= 0 [s]");
      if (!(p.time_step_fraction > 0.0 && p.time_step_fraction <= 1.0))
        throw dem::InvalidParameter("time_step_fraction", p.time_step_fraction,
                                    "0 < fraction <= 1");
      if (p.mesh.kind == MeshSource::Kind::box)
        {
          for (unsigned int d = 0; d < dim; ++d)
            {
              if (!(p.mesh.upper[d] > p.mesh.lower[d]))
                throw dem::InvalidParameter("mesh.upper[" + std::to_string(d) + "]",
                                            p.mesh.upper[d], "upper > lower");
              if (p.mesh.subdivisions[d] == 0)
                throw dem::InvalidParameter("mesh.subdivisions[" + std::to_string(d) + "]", 0.0,
                                            ">= 1");
            }
        }
      if (p.mesh.kind == MeshSource::Kind::belt)
        {
          const BeltGeometry &b = p.mesh.belt;
          const auto positive = [](const char *name, const double v) {
            if (!(v > 0.0) || !std::isfinite(v))
              throw dem::InvalidParameter(std::string("mesh.belt.") + name, v, "> 0 [m]");
          };
          positive("length", b.length);
          positive("width", b.width);
          positive("thickness", b.thickness);
          positive("centre_width", b.centre_width);
          if (b.centre_width > b.width)
            throw dem::InvalidParameter("mesh.belt.centre_width", b.centre_width,
                                        "0 < centre width <= width " + std::to_string(b.width) +
                                          " m");
          if (!(b.trough_angle >= 0.0 && b.trough_angle <= 0.25 * M_PI + 1e-12))
            throw dem::InvalidParameter("mesh.belt.trough_angle", b.trough_angle,
                                        "0 <= angle <= pi/4 rad (45 degrees)");
          if (b.thickness >= b.centre_width)
            throw dem::InvalidParameter("mesh.belt.thickness", b.thickness,
                                        "< the centre width " + std::to_string(b.centre_width) +
                                          " m (a belt is thin)");
          for (const auto &[name, n] :
               {std::pair{"cells_along", b.cells_along}, std::pair{"cells_centre", b.cells_centre},
                std::pair{"cells_thickness", b.cells_thickness}})
            if (n < 1 || n > 100000)
              throw dem::InvalidParameter(std::string("mesh.belt.") + name, double(n),
                                          "1 ... 100000");
          if (b.centre_width < b.width && (b.cells_wing < 1 || b.cells_wing > 100000))
            throw dem::InvalidParameter("mesh.belt.cells_wing", double(b.cells_wing),
                                        "1 ... 100000 (the belt has wings)");
          for (std::size_t k = 0; k < b.idler_positions.size(); ++k)
            {
              const double x = b.idler_positions[k];
              if (!(x > 0.0 && x < b.length) || (k > 0 && !(x > b.idler_positions[k - 1])))
                throw dem::InvalidParameter("mesh.belt.idler_positions[" + std::to_string(k) + "]",
                                            x, "ascending, inside (0, length)");
            }
          if (!b.idler_positions.empty() &&
              (!(b.idler_contact_length > 0.0) || !std::isfinite(b.idler_contact_length)))
            throw dem::InvalidParameter("mesh.belt.idler_contact_length", b.idler_contact_length,
                                        "> 0 [m] when there are idlers");
        }
      for (const RollSupport &r : p.roll_supports)
        {
          if (!(r.stiffness > 0.0) || !std::isfinite(r.stiffness))
            throw dem::InvalidParameter("roll_supports[" + std::to_string(r.boundary_id) +
                                          "].stiffness",
                                        r.stiffness, "k > 0 [Pa/m]");
          for (const DirichletBoundary &b : p.dirichlet)
            if (b.boundary_id == r.boundary_id)
              throw dem::InvalidParameter("roll_supports[" + std::to_string(r.boundary_id) + "]",
                                          "boundary id " + std::to_string(r.boundary_id) +
                                            " also has a Dirichlet condition");
        }
      for (const DirichletBoundary &b : p.dirichlet)
        if (b.kind != DirichletKind::fixed && !b.value)
          throw dem::InvalidParameter("dirichlet[" + std::to_string(b.boundary_id) + "].value",
                                      "a displacement or velocity boundary needs a function");
    }
  } // namespace

  double BeltGeometry::cross_section_area() const
  {
    const bool folded = centre_width < width && trough_angle > 0.0;
    return thickness * (width + (folded ? 2.0 * thickness * std::tan(0.5 * trough_angle) : 0.0));
  }

  // ---------------------------------------------------------------------------------------------
  // The interface every degree implements; ExplicitSolid forwards to it.
  // ---------------------------------------------------------------------------------------------
  class internal::SolidImplementation
  {
  public:
    virtual ~SolidImplementation() = default;
    virtual std::size_t n_nodes() const = 0;
    virtual std::size_t n_faces() const = 0;
    virtual void faces(std::span<coupling::SurfaceFace> faces) const = 0;
    virtual void node_positions(std::span<dem::Vec3> x) const = 0;
    virtual void node_velocities(std::span<dem::Vec3> v) const = 0;
    virtual void node_masses(std::span<double> m) const = 0;
    virtual void set_node_loads(std::span<const dem::Vec3> loads) = 0;
    virtual void advance(const double dt) = 0;
    virtual double time() const = 0;
    virtual const StableStep &stable_step() const = 0;
    virtual double time_step() const = 0;
    virtual SolidEnergies energies() const = 0;
    virtual std::vector<dem::Vec3> node_reference_positions() const = 0;
    virtual dem::Vec3 mean_boundary_displacement(const unsigned int boundary_id) const = 0;
    virtual dem::Vec3 displacement_at(const dem::Vec3 &X) const = 0;
    virtual dem::Vec3 reaction(const unsigned int boundary_id) const = 0;
    virtual dem::Vec3 total_surface_load() const = 0;
    virtual void set_state(const std::function<dem::Vec3(const dem::Vec3 &)> &u,
                           const std::function<dem::Vec3(const dem::Vec3 &)> &v) = 0;
    virtual std::filesystem::path write_output(const std::filesystem::path &directory,
                                               const std::string &basename,
                                               const unsigned int index) = 0;
    virtual OperatorComparison compare_operators(const unsigned int repetitions,
                                                 const bool with_trilinos) = 0;
    virtual std::size_t n_dofs() const = 0;
    virtual std::size_t n_cells() const = 0;
    virtual std::vector<unsigned int> boundary_ids() const = 0;
    virtual std::string save_state() const = 0;
    virtual void load_state(const std::string &blob) = 0;
    virtual unsigned int n_mpi_ranks() const = 0;
    virtual unsigned int polynomial_degree() const = 0;
    virtual StiffnessOperator stiffness_operator() const = 0;
  };

  template <int degree>
  class Solid final : public internal::SolidImplementation
  {
  public:
    Solid(const SolidParameters &parameters, MPI_Comm communicator);

    std::size_t n_nodes() const override { return surface_nodes.size(); }
    std::size_t n_faces() const override { return surface_faces.size(); }
    void faces(std::span<coupling::SurfaceFace> out) const override
    {
      std::copy(surface_faces.begin(), surface_faces.end(), out.begin());
    }
    void node_positions(std::span<dem::Vec3> x) const override;
    void node_velocities(std::span<dem::Vec3> v) const override;
    void node_masses(std::span<double> m) const override;
    void set_node_loads(std::span<const dem::Vec3> loads) override;
    void advance(const double dt) override;
    double time() const override { return current_time; }
    const StableStep &stable_step() const override { return stable; }
    double time_step() const override { return prm.time_step_fraction * stable.limit; }
    SolidEnergies energies() const override;
    std::vector<dem::Vec3> node_reference_positions() const override;
    dem::Vec3 mean_boundary_displacement(const unsigned int boundary_id) const override;
    dem::Vec3 displacement_at(const dem::Vec3 &X) const override;
    dem::Vec3 reaction(const unsigned int boundary_id) const override;
    dem::Vec3 total_surface_load() const override { return surface_load_total; }
    void set_state(const std::function<dem::Vec3(const dem::Vec3 &)> &u,
                   const std::function<dem::Vec3(const dem::Vec3 &)> &v) override;
    std::filesystem::path write_output(const std::filesystem::path &directory,
                                       const std::string &basename,
                                       const unsigned int index) override;
    OperatorComparison compare_operators(const unsigned int repetitions,
                                         const bool with_trilinos) override;
    std::size_t n_dofs() const override { return dof_handler.n_dofs(); }
    std::size_t n_cells() const override { return triangulation.n_global_active_cells(); }
    std::vector<unsigned int> boundary_ids() const override
    {
      // the ids of the locally owned cells' boundary faces, gathered from every rank
      std::vector<unsigned int> present(256, 0);
      for (const auto &cell : triangulation.active_cell_iterators())
        if (cell->is_locally_owned())
          for (const unsigned int f : cell->face_indices())
            if (cell->face(f)->at_boundary())
              present[cell->face(f)->boundary_id() % 256] = 1;
      Utilities::MPI::max(present, mpi_communicator, present);
      std::vector<unsigned int> ids;
      for (unsigned int id = 0; id < present.size(); ++id)
        if (present[id])
          ids.push_back(id);
      return ids;
    }
    unsigned int n_mpi_ranks() const override
    {
      return Utilities::MPI::n_mpi_processes(mpi_communicator);
    }
    std::string save_state() const override;
    void load_state(const std::string &blob) override;
    unsigned int polynomial_degree() const override { return degree; }
    StiffnessOperator stiffness_operator() const override
    {
      return use_matrix ? StiffnessOperator::trilinos_matrix
             : prm.stiffness_operator == StiffnessOperator::fe_evaluation ? StiffnessOperator::fe_evaluation
                                                                           : StiffnessOperator::matrix_free;
    }

  private:
    using Evaluation = FEEvaluation<dim, degree, degree + 1, dim, double>;

    void make_grid();
    void make_belt_grid();
    void label_idler_stations();
    void setup_dofs();
    void setup_matrix_free();
    void compute_lumped_mass();
    void build_mass_columns();
    void collect_dirichlet_dofs();
    /// The nodes of the RollSupport faces, with their normal and k A.
    void collect_roll_nodes();
    /// dst += the roll supports' push back for the displacement u, k A (u·n)₊ n per node (as
    /// part of f_int); `engaged`: k A (u·n) n whatever the sign, the linear stiffness of the
    /// stable step.
    void add_roll_forces(const VectorType &u, VectorType &dst, const bool engaged) const;
    /// MeshSource::Kind::belt: the flat coordinates (x, s along the developed width, t through
    /// the thickness) of every locally owned dof's support point.
    std::vector<Point<dim>> belt_flat_support_points() const;
    void build_surface();
    /// ω_max by Lanczos in the inner product of the mass used (M, or M* when `scaled`).
    void estimate_stable_step();
    double lanczos_omega2(const bool scaled, unsigned int &n_products, double &power_omega2);
    /// r = f_ext + M b − f_int − C v at local dof i: the force that accelerates a free dof.
    double residual(const unsigned int i) const
    {
      return external.local_element(i) + body_force.local_element(i) -
             internal.local_element(i) - damping.local_element(i);
    }
    /// a = M⁻¹(r − M_FC a_C) on the free dofs, M the lumped mass or (`scaled`) the mass M* of
    /// ThicknessMassScaling; `r[i]` the force at local dof i, `a` holding the constrained dofs'
    /// accelerations a_C on entry. In place when r is `a`'s own data. With M*, stores each
    /// column's mean acceleration Ā (for the reactions).
    void solve_accelerations(const double *r, VectorType &a, const bool scaled);
    /// xᵀ M y, or xᵀ M* y when `scaled` (summed over ranks).
    double mass_dot(const VectorType &x, const VectorType &y, const bool scaled) const;
    /// The half-kick v += h a of the free dofs with the current forces, after the Dirichlet dofs
    /// get their prescribed velocity at t (and `acceleration` their change over h).
    void kick(const double h, const double t, const double dt, const bool half_step);

    /// dst = f_int(src): ∫ P(∇u) : ∇φ dV with the cell's law (small_strain_only: ∫ σ : ∇φ, the
    /// linear stiffness K₀ applied to src, for damping and the eigenvalue estimate).
    template <bool small_strain_only>
    void local_internal_force(const MatrixFree<dim, double> &data, VectorType &dst,
                              const VectorType &src,
                              const std::pair<unsigned int, unsigned int> &cell_range) const;
    void local_lumped_mass(const MatrixFree<dim, double> &data, VectorType &dst,
                           const VectorType &src,
                           const std::pair<unsigned int, unsigned int> &cell_range) const;
    void assemble_stiffness_matrix(TrilinosWrappers::SparseMatrix &stiffness) const;
    void internal_force(const VectorType &src, VectorType &dst) const;
    void stiffness_times(const VectorType &src, VectorType &dst) const;
    /// The batched kernel's tables: each locally owned cell's local dof indices, inverse
    /// Jacobians and JxW at the Gauss points, and law.
    void setup_hex_kernel();
    /// dst = f_int(src) (small_strain_only: K₀ src) by the batched kernel, ghosts exchanged.
    void apply_hex_kernel(const VectorType &src, VectorType &dst, const bool small_strain_only) const;
    void damping_force(const VectorType &velocity, VectorType &dst) const;
    /// Sets the velocity of the Dirichlet dofs: the full-step value at t, or (`half_step`) the
    /// value v^{n+½} of the step from t − dt to t.
    void set_prescribed_velocity(const double t, const double dt, const bool half_step);
    /// Sets u = g(t) at fixed and displacement dofs (velocity dofs keep their integrated u).
    void set_prescribed_displacement(const double t);
    dem::Vec3 prescribed(const std::size_t k, const double t) const;
    void gather_surface(const VectorType &vector, std::span<dem::Vec3> out,
                        const bool add_reference) const;

    struct BatchMaterial
    {
      double lambda, mu;
      bool finite_strain;
      Tensor<2, dim> initial_stress;
    };

    /// One constrained dof: local index, its component, its support point and its boundary.
    struct ConstrainedDof
    {
      unsigned int local_index;
      unsigned int component;
      Point<dim> X;
      unsigned int condition; ///< index into prm.dirichlet
    };

    /// A node of the coupled surface: its reference position and its three global dofs.
    struct SurfaceNode
    {
      Point<dim> X;
      std::array<types::global_dof_index, dim> dofs;
    };

    MPI_Comm mpi_communicator;
    SolidParameters prm;
    parallel::distributed::Triangulation<dim> triangulation;
    FESystem<dim> fe;
    DoFHandler<dim> dof_handler;
    MappingQ1<dim> mapping;
    AffineConstraints<double> no_constraints;
    MatrixFree<dim, double> matrix_free;
    std::vector<BatchMaterial> batch_material;
    /// f_int and K₀ u of every step: the batched kernel over the locally owned cells (deal.II's
    /// FEEvaluation, above, serves the set-up, the energies and the kernel's cross-check).
    internal::HexElasticKernel hex_kernel{degree};
    unsigned int hex_kernel_threads = 1;
    /// K₀ assembled, when SolidParameters::stiffness_operator chose the matrix (then every
    /// material is linear and f_int = K₀ u); empty otherwise.
    bool use_matrix = false;
    TrilinosWrappers::SparseMatrix stiffness_matrix;

    IndexSet locally_owned_dofs, locally_relevant_dofs;
    std::vector<unsigned int> local_component; ///< per locally owned dof
    std::vector<Point<dim>> local_support_point;

    VectorType displacement, velocity, acceleration;
    VectorType lumped_mass, inverse_mass, body_force;
    VectorType internal, damping, external, surface_area, previous_displacement;
    /// ThicknessMassScaling: the columns' local dofs, column k being column_dofs[column_start[k]
    /// ... column_start[k+1]); its lumped mass S_k; the column of each local dof; Ā_k of the last
    /// solve_accelerations. Empty, and added_mass = 0, without scaling.
    double added_mass = 0.0;
    std::vector<unsigned int> column_start, column_dofs, column_of;
    std::vector<double> column_mass, column_mean_acceleration;
    /// per column, fixed by which of its dofs are held: 1/(1 + β − β S_F/S) and β S_F/S
    std::vector<double> column_free_factor, column_held_coupling;
    std::vector<double> force; ///< the residual of every local dof, for a kick
    std::vector<ConstrainedDof> constrained;
    std::vector<char> is_constrained; ///< per locally owned dof
    std::vector<double> kick_reaction; ///< per constrained dof: its reaction at the last kick
    std::vector<dem::Vec3> reaction_by_condition;

    /// One node of a RollSupport face: its three local dofs, the face's outward normal, k times
    /// the node's share of the face's area [N/m], and the index into prm.roll_supports. A node
    /// on two faces (a kink of a troughed belt) has one entry per face.
    struct RollNode
    {
      std::array<unsigned int, dim> local;
      dem::Vec3 normal;
      double stiffness_area;
      unsigned int support;
    };
    std::vector<RollNode> roll_nodes;
    /// MeshSource::Kind::belt: the coarse mesh's vertices before the trough was folded in.
    std::vector<Point<dim>> belt_flat_vertices;

    std::vector<SurfaceNode> surface_nodes;
    std::vector<coupling::SurfaceFace> surface_faces;
    dem::Vec3 surface_load_total = dem::Vec3::Zero();

    StableStep stable;
    double current_time = 0.0;
    SolidEnergies work; ///< the cumulative works (kinetic and strain are computed on demand)

    std::vector<std::pair<double, std::string>> pvd_records;
  };

  // ---------------------------------------------------------------------------------------------
  // 1. Set-up: mesh, dofs, the matrix-free operator, the lumped mass
  // ---------------------------------------------------------------------------------------------
  template <int degree>
  Solid<degree>::Solid(const SolidParameters &parameters, MPI_Comm communicator)
    : mpi_communicator(communicator)
    , prm(parameters)
    , triangulation(communicator)
    , fe(FE_Q<dim>(degree), dim)
    , dof_handler(triangulation)
  {
    make_grid();
    setup_dofs();
    setup_matrix_free();
    // The batched kernel unless the matrix is asked for: on a belt mesh (bench/fe_operators) it
    // is as fast as the assembled matrix for linear Q1 and 4.5 x faster for Q2, and needs no
    // assembly and no matrix storage.
    use_matrix = prm.stiffness_operator == StiffnessOperator::trilinos_matrix;
    if (use_matrix)
      assemble_stiffness_matrix(stiffness_matrix);
    compute_lumped_mass();
    collect_dirichlet_dofs();
    collect_roll_nodes();
    build_mass_columns();
    build_surface();

    // Initial state: u = 0, v = v₀(X), then f_int(u⁰) = 0 and the damping force of v⁰.
    if (prm.initial_velocity)
      for (unsigned int i = 0; i < local_component.size(); ++i)
        velocity.local_element(i) =
          prm.initial_velocity(to_vec3(local_support_point[i]))[local_component[i]];
    set_prescribed_displacement(0.0);
    set_prescribed_velocity(0.0, 1.0, false);
    internal_force(displacement, internal);
    damping_force(velocity, damping);
    estimate_stable_step();
  }

  template <int degree>
  void Solid<degree>::make_grid()
  {
    const MeshSource &m = prm.mesh;
    if (m.kind == MeshSource::Kind::box)
      GridGenerator::subdivided_hyper_rectangle(
        triangulation, {m.subdivisions[0], m.subdivisions[1], m.subdivisions[2]},
        to_point(m.lower), to_point(m.upper), /*colorize=*/true);
    if (m.kind == MeshSource::Kind::box)
      for (const auto &cell : triangulation.active_cell_iterators())
        cell->set_material_id(0); // colorize also numbers the octants; a box is one material
    else if (m.kind == MeshSource::Kind::belt)
      make_belt_grid();
    else
      {
        std::ifstream in(m.file);
        if (!in)
          throw dem::InvalidParameter("mesh.file", "cannot open '" + m.file.string() + "'");
        GridIn<dim> grid_in(triangulation);
        std::string format = m.format;
        if (format.empty())
          {
            const std::string ext = m.file.extension().string();
            format = ext == ".msh" ? "msh" : ext == ".inp" ? "abaqus" : ext == ".ucd" ? "ucd" : "";
          }
        try
          {
            if (format == "msh")
              grid_in.read_msh(in);
            else if (format == "abaqus")
              grid_in.read_abaqus(in);
            else if (format == "ucd")
              grid_in.read_ucd(in);
            else
              throw dem::InvalidParameter("mesh.format", "'" + format +
                                                           "' is not one of msh, abaqus, ucd");
          }
        catch (const dealii::ExceptionBase &e)
          {
            throw dem::InvalidParameter("mesh.file", "'" + m.file.string() +
                                                       "' could not be read: " + e.what());
          }
      }
    triangulation.refine_global(m.global_refinements);
    if (m.kind == MeshSource::Kind::belt)
      label_idler_stations();
    if (!m.shift.allFinite())
      throw dem::InvalidParameter("mesh.shift", "a finite translation [m]");
    if (m.shift != dem::Vec3::Zero())
      GridTools::shift(to_point(m.shift), triangulation);
    for (const BoundaryPatch &patch : prm.boundary_patches)
      {
        unsigned int n_faces = 0;
        for (const auto &cell : triangulation.active_cell_iterators())
          for (const unsigned int f : cell->face_indices())
            if (cell->face(f)->at_boundary())
              {
                const Point<dim> c = cell->face(f)->center();
                bool inside = true;
                for (unsigned int d = 0; d < dim; ++d)
                  inside = inside && c[d] >= patch.lower[d] && c[d] <= patch.upper[d];
                if (inside)
                  {
                    cell->face(f)->set_boundary_id(patch.boundary_id);
                    ++n_faces;
                  }
              }
        if (Utilities::MPI::sum(n_faces, mpi_communicator) == 0)
          throw dem::InvalidParameter("boundary_patches",
                                      "the patch for boundary id " +
                                        std::to_string(patch.boundary_id) +
                                        " contains no boundary face centre");
      }

    for (const auto &cell : triangulation.active_cell_iterators())
      if (cell->is_locally_owned() && cell->material_id() >= prm.materials.size())
        throw dem::InvalidParameter("materials",
                                    "the mesh has cells of material id " +
                                      std::to_string(cell->material_id()) + " but only " +
                                      std::to_string(prm.materials.size()) +
                                      " material(s) are given (ids 0 ... " +
                                      std::to_string(prm.materials.size() - 1) + ")");
  }

  // The belt is built flat, as a box in (x, s, t) — s along the developed width, t ∈ [−h, 0]
  // through the thickness — with the cell rows across it ending on the kinks s = ±c/2, then
  // folded: the wings turn up by β about the kinks, each vertex moving to the top polyline's
  // point at s plus t along the part's upward normal (at a kink along the bisector, t / cos(β/2)
  // long, where the offset lines of both parts meet).
  template <int degree>
  void Solid<degree>::make_belt_grid()
  {
    const BeltGeometry &b = prm.mesh.belt;
    const double w = b.width, c = b.centre_width, h = b.thickness, beta = b.trough_angle;
    const double wing = 0.5 * (w - c);
    const bool has_wings = c < w;
    std::vector<std::vector<double>> steps(dim);
    steps[0].assign(b.cells_along, b.length / b.cells_along);
    if (has_wings)
      steps[1].assign(b.cells_wing, wing / b.cells_wing);
    steps[1].insert(steps[1].end(), b.cells_centre, c / b.cells_centre);
    if (has_wings)
      steps[1].insert(steps[1].end(), b.cells_wing, wing / b.cells_wing);
    steps[2].assign(b.cells_thickness, h / b.cells_thickness);
    GridGenerator::subdivided_hyper_rectangle(triangulation, steps, Point<dim>(0.0, -0.5 * w, -h),
                                              Point<dim>(b.length, 0.5 * w, 0.0),
                                              /*colorize=*/true);
    for (const auto &cell : triangulation.active_cell_iterators())
      cell->set_material_id(0);
    belt_flat_vertices = triangulation.get_vertices();
    if (!has_wings || beta == 0.0)
      return;
    const double sb = std::sin(beta), cb = std::cos(beta), half_tan = std::tan(0.5 * beta);
    const double tolerance = 1e-9 * w;
    GridTools::transform(
      [&](const Point<dim> &p) {
        const double s = p[1], t = p[2], side = s < 0.0 ? -1.0 : 1.0;
        const double from_kink = std::abs(s) - 0.5 * c;
        if (from_kink < -tolerance)
          return p; // the centre part
        if (from_kink <= tolerance)
          return Point<dim>(p[0], side * (0.5 * c - t * half_tan), t); // on the kink: bisector
        // a wing: the top point at from_kink along (cos β, sin β), t along (−sin β, cos β)
        return Point<dim>(p[0], side * (0.5 * c + from_kink * cb - t * sb), from_kink * sb + t * cb);
      },
      triangulation);
  }

  // Idler station k: the bottom faces (id 4) whose centre lies within half the contact length
  // of its x get id 6 + 3k under the centre roll (|y| < c/2: the centre part's bottom reaches
  // only h tan(β/2) past the kink), 7 + 3k under the −y wing roll, 8 + 3k under the +y one.
  template <int degree>
  void Solid<degree>::label_idler_stations()
  {
    const BeltGeometry &b = prm.mesh.belt;
    std::vector<unsigned int> n_faces(b.idler_positions.size(), 0);
    for (const auto &cell : triangulation.active_cell_iterators())
      for (const unsigned int f : cell->face_indices())
        if (cell->face(f)->at_boundary() && cell->face(f)->boundary_id() == 4)
          for (std::size_t k = 0; k < b.idler_positions.size(); ++k)
            if (const Point<dim> c = cell->face(f)->center();
                std::abs(c[0] - b.idler_positions[k]) <= 0.5 * b.idler_contact_length)
              {
                const unsigned int roll =
                  std::abs(c[1]) < 0.5 * b.centre_width ? 0 : c[1] < 0.0 ? 1 : 2;
                cell->face(f)->set_boundary_id(static_cast<types::boundary_id>(6 + 3 * k + roll));
                if (cell->is_locally_owned())
                  ++n_faces[k];
                break;
              }
    for (std::size_t k = 0; k < n_faces.size(); ++k)
      if (Utilities::MPI::sum(n_faces[k], mpi_communicator) == 0)
        throw dem::InvalidParameter("mesh.belt.idler_contact_length", b.idler_contact_length,
                                    "a strip that holds the centre of a bottom face at idler " +
                                      std::to_string(k + 1) + " (x = " +
                                      std::to_string(b.idler_positions[k]) +
                                      " m): at least the cell length along x, " +
                                      std::to_string(b.length / b.cells_along /
                                                     (1u << prm.mesh.global_refinements)) +
                                      " m");
  }

  template <int degree>
  void Solid<degree>::setup_dofs()
  {
    dof_handler.distribute_dofs(fe);
    locally_owned_dofs = dof_handler.locally_owned_dofs();
    DoFTools::extract_locally_relevant_dofs(dof_handler, locally_relevant_dofs);
    no_constraints.reinit(locally_relevant_dofs);
    no_constraints.close();

    // Component and support point of every locally owned dof, from the cells that hold it.
    local_component.assign(locally_owned_dofs.n_elements(), 0);
    local_support_point.assign(locally_owned_dofs.n_elements(), Point<dim>());
    const std::vector<Point<dim>> &unit_points = fe.get_unit_support_points();
    std::vector<types::global_dof_index> dofs(fe.n_dofs_per_cell());
    for (const auto &cell : dof_handler.active_cell_iterators())
      if (cell->is_locally_owned())
        {
          cell->get_dof_indices(dofs);
          for (unsigned int i = 0; i < dofs.size(); ++i)
            if (locally_owned_dofs.is_element(dofs[i]))
              {
                const auto local = locally_owned_dofs.index_within_set(dofs[i]);
                local_component[local] = fe.system_to_component_index(i).first;
                local_support_point[local] =
                  mapping.transform_unit_to_real_cell(cell, unit_points[i]);
              }
        }
  }

  template <int degree>
  void Solid<degree>::setup_matrix_free()
  {
    // Cells of one material share a vectorised batch, so the law is chosen once per batch.
    typename MatrixFree<dim, double>::AdditionalData data;
    data.tasks_parallel_scheme = MatrixFree<dim, double>::AdditionalData::none;
    data.mapping_update_flags = update_gradients | update_JxW_values | update_values;
    data.cell_vectorization_category.assign(triangulation.n_active_cells(), 0);
    for (const auto &cell : triangulation.active_cell_iterators())
      if (cell->is_locally_owned())
        data.cell_vectorization_category[cell->active_cell_index()] = cell->material_id();
    data.cell_vectorization_categories_strict = true;
    matrix_free.reinit(mapping, dof_handler, no_constraints, QGauss<1>(degree + 1), data);

    batch_material.resize(matrix_free.n_cell_batches());
    for (unsigned int b = 0; b < matrix_free.n_cell_batches(); ++b)
      {
        const SolidMaterial &m = prm.materials[matrix_free.get_cell_iterator(b, 0)->material_id()];
        BatchMaterial &bm = batch_material[b];
        bm.lambda = lame_lambda(m);
        bm.mu = lame_mu(m);
        bm.finite_strain = m.law == ElasticLaw::st_venant_kirchhoff;
        for (unsigned int i = 0; i < dim; ++i)
          for (unsigned int j = 0; j < dim; ++j)
            bm.initial_stress[i][j] = m.initial_stress[dim * i + j];
      }

    for (VectorType *v : {&displacement, &velocity, &acceleration, &lumped_mass, &inverse_mass,
                          &body_force, &internal, &damping, &external, &surface_area,
                          &previous_displacement})
      matrix_free.initialize_dof_vector(*v);
    setup_hex_kernel();
  }

  template <int degree>
  void Solid<degree>::setup_hex_kernel()
  {
    const unsigned int nodes = Utilities::pow(degree + 1, dim);
    const std::vector<unsigned int> lexicographic =
      FETools::hierarchic_to_lexicographic_numbering<dim>(degree);
    const QGauss<dim> quadrature(degree + 1); // its points in lexicographic order, as the kernel's
    FEValues<dim> fe_values(mapping, fe, quadrature, update_inverse_jacobians | update_JxW_values);
    const Utilities::MPI::Partitioner &partitioner = *displacement.get_partitioner();
    std::vector<types::global_dof_index> global(fe.n_dofs_per_cell());
    std::vector<unsigned int> local(fe.n_dofs_per_cell());
    std::vector<double> inverse_jacobians(9 * quadrature.size()), jxw(quadrature.size());
    for (const auto &cell : dof_handler.active_cell_iterators())
      if (cell->is_locally_owned())
        {
          cell->get_dof_indices(global);
          for (unsigned int i = 0; i < global.size(); ++i)
            {
              if (!partitioner.in_local_range(global[i]) && !partitioner.is_ghost_entry(global[i]))
                throw std::logic_error("fem_plugin: a dof of a locally owned cell is neither owned "
                                       "nor a ghost of the solid's vectors");
              const auto [component, base] = fe.system_to_component_index(i);
              local[component * nodes + lexicographic[base]] = partitioner.global_to_local(global[i]);
            }
          fe_values.reinit(cell);
          for (unsigned int q = 0; q < quadrature.size(); ++q)
            {
              const DerivativeForm<1, dim, dim> inverse = fe_values.inverse_jacobian(q); // ∂ξ/∂x
              for (unsigned int e = 0; e < dim; ++e)
                for (unsigned int d = 0; d < dim; ++d)
                  inverse_jacobians[9 * q + 3 * e + d] = inverse[e][d];
              jxw[q] = fe_values.JxW(q);
            }
          const SolidMaterial &m = prm.materials[cell->material_id()];
          internal::HexCellMaterial law;
          law.lambda = lame_lambda(m);
          law.mu = lame_mu(m);
          law.finite_strain = m.law == ElasticLaw::st_venant_kirchhoff;
          if (law.finite_strain)
            std::copy(m.initial_stress.begin(), m.initial_stress.end(), law.initial_stress.begin());
          hex_kernel.add_cell(local.data(), inverse_jacobians.data(), jxw.data(), law);
        }
    hex_kernel.finalize();
    // Automatic: all cores for a lone rank with enough cells (a thread team costs a few µs per
    // colour), one thread per rank on several ranks (the ranks share the cores); as asked
    // otherwise. The forces are the same bits for any count.
    constexpr std::size_t min_parallel_cells = 128;
    hex_kernel_threads = prm.threads > 0 ? prm.threads
                         : Utilities::MPI::n_mpi_processes(mpi_communicator) == 1 &&
                             hex_kernel.n_cells() >= min_parallel_cells
                           ? static_cast<unsigned int>(omp_get_max_threads())
                           : 1u;
  }

  template <int degree>
  void Solid<degree>::apply_hex_kernel(const VectorType &src, VectorType &dst,
                                       const bool small_strain_only) const
  {
    Assert(src.get_partitioner()->is_compatible(*displacement.get_partitioner()),
           ExcMessage("the kernel's dof indices are those of the solid's vectors"));
    const bool had_ghosts = src.has_ghost_elements();
    if (!had_ghosts)
      src.update_ghost_values();
    dst = 0.0;
    dst.zero_out_ghost_values();
    hex_kernel.apply(src.begin(), dst.begin(), small_strain_only, hex_kernel_threads);
    dst.compress(VectorOperation::add);
    if (!had_ghosts)
      src.zero_out_ghost_values();
  }

  // The internal force: the heart of the explicit step. Each quadrature point turns the
  // displacement gradient H = ∇u into the first Piola–Kirchhoff stress P and submits it as the
  // factor of ∇φ, so dst_i = ∫ P : ∇φ_i dV.
  template <int degree>
  template <bool small_strain_only>
  void Solid<degree>::local_internal_force(
    const MatrixFree<dim, double> &data, VectorType &dst, const VectorType &src,
    const std::pair<unsigned int, unsigned int> &cell_range) const
  {
    Evaluation phi(data);
    const Tensor<2, dim, VectorizedArray<double>> identity = unit_symmetric_tensor<dim, VectorizedArray<double>>();
    for (unsigned int cell = cell_range.first; cell < cell_range.second; ++cell)
      {
        const BatchMaterial &m = batch_material[cell];
        const VectorizedArray<double> lambda = m.lambda, two_mu = 2.0 * m.mu;
        phi.reinit(cell);
        phi.read_dof_values(src);
        phi.evaluate(EvaluationFlags::gradients);
        for (const unsigned int q : phi.quadrature_point_indices())
          {
            const Tensor<2, dim, VectorizedArray<double>> H = phi.get_gradient(q);
            if (small_strain_only || !m.finite_strain)
              {
                // σ = λ tr(ε) I + 2μ ε with ε = sym H
                const SymmetricTensor<2, dim, VectorizedArray<double>> eps = symmetrize(H);
                SymmetricTensor<2, dim, VectorizedArray<double>> sigma = two_mu * eps;
                const VectorizedArray<double> lambda_tr = lambda * trace(eps);
                for (unsigned int d = 0; d < dim; ++d)
                  sigma[d][d] += lambda_tr;
                phi.submit_gradient(Tensor<2, dim, VectorizedArray<double>>(sigma), q);
              }
            else
              {
                // F = I + H, E = ½(FᵀF − I), S = λ tr(E) I + 2μ E + S₀, P = F S
                const Tensor<2, dim, VectorizedArray<double>> F = identity + H;
                Tensor<2, dim, VectorizedArray<double>> E = 0.5 * (transpose(F) * F - identity);
                Tensor<2, dim, VectorizedArray<double>> S = two_mu * E;
                const VectorizedArray<double> lambda_tr = lambda * trace(E);
                for (unsigned int i = 0; i < dim; ++i)
                  {
                    S[i][i] += lambda_tr;
                    for (unsigned int j = 0; j < dim; ++j)
                      S[i][j] += m.initial_stress[i][j];
                  }
                phi.submit_gradient(F * S, q);
              }
          }
        phi.integrate(EvaluationFlags::gradients);
        phi.distribute_local_to_global(dst);
      }
  }

  // Row-sum lumping: M_ii = Σ_j ∫ ρ φ_i·φ_j dV = ∫ ρ φ_i dV for each component (the shape
  // functions sum to one), positive for the tensor-product Lagrange elements of degree 1 and 2.
  template <int degree>
  void Solid<degree>::local_lumped_mass(const MatrixFree<dim, double> &data, VectorType &dst,
                                        const VectorType &src,
                                        const std::pair<unsigned int, unsigned int> &range) const
  {
    Evaluation phi(data);
    for (unsigned int cell = range.first; cell < range.second; ++cell)
      {
        const double rho = prm.materials[data.get_cell_iterator(cell, 0)->material_id()].density;
        phi.reinit(cell);
        phi.read_dof_values(src);
        phi.evaluate(EvaluationFlags::values);
        for (const unsigned int q : phi.quadrature_point_indices())
          phi.submit_value(rho * phi.get_value(q), q);
        phi.integrate(EvaluationFlags::values);
        phi.distribute_local_to_global(dst);
      }
  }

  template <int degree>
  void Solid<degree>::internal_force(const VectorType &src, VectorType &dst) const
  {
    if (use_matrix)
      stiffness_matrix.vmult(dst, src); // every material is linear: f_int = K₀ u
    else if (prm.stiffness_operator == StiffnessOperator::fe_evaluation)
      matrix_free.cell_loop(&Solid::template local_internal_force<false>, this, dst, src, true);
    else
      apply_hex_kernel(src, dst, false);
    add_roll_forces(src, dst, false);
  }

  template <int degree>
  void Solid<degree>::add_roll_forces(const VectorType &u, VectorType &dst,
                                      const bool engaged) const
  {
    for (const RollNode &r : roll_nodes)
      {
        double un = 0.0; // u·n: how far the node has moved into the support
        for (unsigned int d = 0; d < dim; ++d)
          un += r.normal[d] * u.local_element(r.local[d]);
        if (!engaged && !(un > 0.0))
          continue;
        for (unsigned int d = 0; d < dim; ++d)
          dst.local_element(r.local[d]) += r.stiffness_area * un * r.normal[d];
      }
  }

  // The roll supports' nodes: per face of a RollSupport id and per support point on it, the
  // face's outward normal and k ∫ φ dA (Gauss, exact for the face's shape functions), for the
  // nodes this rank owns (all three dofs of a support point have one owner). Ghost cells too:
  // an owned node may sit on a boundary face only a neighbour's cell has.
  template <int degree>
  void Solid<degree>::collect_roll_nodes()
  {
    roll_nodes.clear();
    if (prm.roll_supports.empty())
      return;
    QGauss<dim - 1> quadrature(degree + 1);
    FEFaceValues<dim> fe_face(mapping, fe, quadrature,
                              update_values | update_JxW_values | update_normal_vectors);
    std::vector<types::global_dof_index> cell_dofs(fe.n_dofs_per_cell());
    std::vector<unsigned int> n_faces(prm.roll_supports.size(), 0);
    for (const auto &cell : dof_handler.active_cell_iterators())
      if (cell->is_locally_owned() || cell->is_ghost())
        for (const unsigned int f : cell->face_indices())
          if (cell->face(f)->at_boundary())
            for (unsigned int k = 0; k < prm.roll_supports.size(); ++k)
              if (cell->face(f)->boundary_id() == prm.roll_supports[k].boundary_id)
                {
                  if (cell->is_locally_owned())
                    ++n_faces[k];
                  fe_face.reinit(cell, f);
                  cell->get_dof_indices(cell_dofs);
                  const Tensor<1, dim> n = fe_face.normal_vector(0); // a flat face
                  // the cell's dofs on the face, by support point (the scalar element's index)
                  struct FaceNode
                  {
                    std::array<types::global_dof_index, dim> dofs{};
                    double area = 0.0;
                  };
                  std::map<unsigned int, FaceNode> nodes;
                  for (unsigned int i = 0; i < fe.n_dofs_per_cell(); ++i)
                    if (fe.has_support_on_face(i, f))
                      {
                        const auto [component, point] = fe.system_to_component_index(i);
                        FaceNode &node = nodes[point];
                        node.dofs[component] = cell_dofs[i];
                        if (component == 0)
                          for (unsigned int q = 0; q < quadrature.size(); ++q)
                            node.area += fe_face.shape_value(i, q) * fe_face.JxW(q);
                      }
                  for (const auto &[point, node] : nodes)
                    if (locally_owned_dofs.is_element(node.dofs[0]))
                      {
                        RollNode r;
                        for (unsigned int d = 0; d < dim; ++d)
                          r.local[d] = locally_owned_dofs.index_within_set(node.dofs[d]);
                        r.normal = dem::Vec3(n[0], n[1], n[2]);
                        r.stiffness_area = prm.roll_supports[k].stiffness * node.area;
                        r.support = k;
                        roll_nodes.push_back(r);
                      }
                }
    for (unsigned int k = 0; k < n_faces.size(); ++k)
      if (Utilities::MPI::sum(n_faces[k], mpi_communicator) == 0)
        throw dem::InvalidParameter("roll_supports[" +
                                      std::to_string(prm.roll_supports[k].boundary_id) + "]",
                                    "the mesh has no boundary face of id " +
                                      std::to_string(prm.roll_supports[k].boundary_id));
  }

  template <int degree>
  void Solid<degree>::stiffness_times(const VectorType &src, VectorType &dst) const
  {
    if (use_matrix)
      stiffness_matrix.vmult(dst, src);
    else if (prm.stiffness_operator == StiffnessOperator::fe_evaluation)
      matrix_free.cell_loop(&Solid::template local_internal_force<true>, this, dst, src, true);
    else
      apply_hex_kernel(src, dst, true);
  }

  // Rayleigh damping C v = α M v + β K₀ v; the K₀ product is only paid for when β > 0.
  template <int degree>
  void Solid<degree>::damping_force(const VectorType &v, VectorType &dst) const
  {
    if (prm.rayleigh_stiffness > 0.0)
      {
        stiffness_times(v, dst);
        dst *= prm.rayleigh_stiffness;
      }
    else
      dst = 0.0;
    if (prm.rayleigh_mass > 0.0)
      for (unsigned int i = 0; i < dst.locally_owned_size(); ++i)
        dst.local_element(i) +=
          prm.rayleigh_mass * lumped_mass.local_element(i) * v.local_element(i);
  }

  template <int degree>
  void Solid<degree>::compute_lumped_mass()
  {
    VectorType ones;
    matrix_free.initialize_dof_vector(ones);
    ones = 1.0;
    matrix_free.cell_loop(&Solid::local_lumped_mass, this, lumped_mass, ones, true);
    for (unsigned int i = 0; i < lumped_mass.locally_owned_size(); ++i)
      {
        inverse_mass.local_element(i) = 1.0 / lumped_mass.local_element(i);
        body_force.local_element(i) =
          lumped_mass.local_element(i) * prm.body_acceleration[local_component[i]];
      }
  }

  // The columns of ThicknessMassScaling: the dofs of one component whose support points project
  // onto the same point of the plane normal to the thickness direction (to 1e-6 of the shortest
  // cell edge).
  template <int degree>
  void Solid<degree>::build_mass_columns()
  {
    const ThicknessMassScaling &sms = prm.thickness_mass_scaling;
    if (!(std::isfinite(sms.added_mass) && sms.added_mass >= 0.0))
      throw dem::InvalidParameter("thickness_mass_scaling.added_mass", sms.added_mass,
                                  "a finite added-mass ratio >= 0");
    if (sms.added_mass == 0.0)
      return;
    const bool belt = prm.mesh.kind == MeshSource::Kind::belt;
    if (!belt && !(sms.direction.allFinite() && sms.direction.norm() > 0.0))
      throw dem::InvalidParameter("thickness_mass_scaling.direction",
                                  "the thickness direction must be a finite, nonzero vector");
    const dem::Vec3 d = belt ? dem::Vec3::UnitZ() : sms.direction.normalized();
    double edge = std::numeric_limits<double>::infinity();
    for (const auto &cell : triangulation.active_cell_iterators())
      if (cell->is_locally_owned())
        edge = std::min(edge, cell->minimum_vertex_distance());
    const double tolerance = 1e-6 * Utilities::MPI::min(edge, mpi_communicator);

    // A column's key: its point in the plane normal to the direction, or on a belt its point
    // (x, s) of the flat belt (the folded wings' columns lie along their own normals).
    using Key = std::array<std::int64_t, 4>; // component and the projected point in tolerances
    std::map<Key, std::vector<unsigned int>> columns;
    const std::vector<Point<dim>> flat = belt ? belt_flat_support_points() : std::vector<Point<dim>>{};
    for (unsigned int i = 0; i < local_component.size(); ++i)
      {
        const dem::Vec3 X = belt ? to_vec3(flat[i]) : to_vec3(local_support_point[i]);
        const dem::Vec3 p = X - X.dot(d) * d;
        columns[{local_component[i], std::llround(p[0] / tolerance), std::llround(p[1] / tolerance),
                 std::llround(p[2] / tolerance)}]
          .push_back(i);
      }
    // a column cut by a partition would need its dofs from another rank every step
    if (Utilities::MPI::n_mpi_processes(mpi_communicator) > 1)
      {
        std::vector<std::int64_t> mine;
        for (const auto &[key, dofs] : columns)
          mine.insert(mine.end(), key.begin(), key.end());
        const auto all = Utilities::MPI::all_gather(mpi_communicator, mine);
        std::map<Key, unsigned int> owner;
        for (unsigned int r = 0; r < all.size(); ++r)
          for (std::size_t k = 0; k < all[r].size(); k += 4)
            {
              const Key key{all[r][k], all[r][k + 1], all[r][k + 2], all[r][k + 3]};
              const auto [it, fresh] = owner.emplace(key, r);
              if (!fresh)
                throw dem::InvalidParameter(
                  "thickness_mass_scaling",
                  "a column of nodes along the thickness direction lies on MPI ranks " +
                    std::to_string(it->second) + " and " + std::to_string(r) +
                    " (at " + std::to_string(key[1] * tolerance) + ", " +
                    std::to_string(key[2] * tolerance) + ", " + std::to_string(key[3] * tolerance) +
                    " m); thickness mass scaling needs a mesh one cell thick along the direction, "
                    "or one MPI rank");
            }
      }
    added_mass = sms.added_mass;
    column_of.assign(local_component.size(), 0);
    column_start = {0};
    // in the order of their first dof, so that a pass over the columns walks the vectors
    // forward (the key order would scatter it)
    std::vector<std::vector<unsigned int>> ordered;
    for (auto &[key, dofs] : columns)
      ordered.push_back(std::move(dofs));
    std::sort(ordered.begin(), ordered.end(),
              [](const auto &a, const auto &b) { return a.front() < b.front(); });
    for (const std::vector<unsigned int> &dofs : ordered)
      {
        double mass = 0.0;
        for (const unsigned int i : dofs)
          {
            column_of[i] = column_mass.size();
            column_dofs.push_back(i);
            mass += lumped_mass.local_element(i);
          }
        column_mass.push_back(mass);
        column_start.push_back(column_dofs.size());
        double free = 0.0;
        for (const unsigned int i : dofs)
          if (!is_constrained[i])
            free += lumped_mass.local_element(i);
        column_free_factor.push_back(1.0 / (1.0 + added_mass - added_mass * free / mass));
        column_held_coupling.push_back(added_mass * free / mass);
      }
    column_mean_acceleration.assign(column_mass.size(), 0.0);

    // how thin it is: the longest column (end to end: its points lie on one line) against the
    // smallest side across the columns (of the flat belt for a belt)
    const dem::Vec3 e1 = d.unitOrthogonal(), e2 = d.cross(e1);
    double thickness = 0.0;
    std::array<double, 4> box{-1e300, -1e300, -1e300, -1e300}; // max of ±(X·e1), ±(X·e2)
    for (std::size_t k = 0; k + 1 < column_start.size(); ++k)
      for (unsigned int j = column_start[k]; j < column_start[k + 1]; ++j)
        {
          const Point<dim> &Xj = local_support_point[column_dofs[j]];
          for (unsigned int l = column_start[k]; l < j; ++l)
            thickness = std::max(thickness, Xj.distance(local_support_point[column_dofs[l]]));
          const dem::Vec3 X = belt ? to_vec3(flat[column_dofs[j]]) : to_vec3(Xj);
          box = {std::max(box[0], X.dot(e1)), std::max(box[1], -X.dot(e1)),
                 std::max(box[2], X.dot(e2)), std::max(box[3], -X.dot(e2))};
        }
    stable.scaled_thickness = Utilities::MPI::max(thickness, mpi_communicator);
    for (double &b : box)
      b = Utilities::MPI::max(b, mpi_communicator);
    stable.scaled_span = std::min(box[0] + box[1], box[2] + box[3]);
  }

  // Each owned dof's support point pulled back to the flat belt: through the unit coordinates of
  // the coarse cell that holds it (straight-sided, so its trilinear map is exact) into that
  // cell's flat box.
  template <int degree>
  std::vector<Point<dim>> Solid<degree>::belt_flat_support_points() const
  {
    std::vector<Point<dim>> flat(local_support_point.size());
    std::vector<char> done(flat.size(), 0);
    std::vector<types::global_dof_index> dofs(fe.n_dofs_per_cell());
    for (const auto &cell : dof_handler.active_cell_iterators())
      if (cell->is_locally_owned())
        {
          typename Triangulation<dim>::cell_iterator coarse(&triangulation, cell->level(),
                                                            cell->index());
          while (coarse->level() > 0)
            coarse = coarse->parent();
          const Point<dim> &low = belt_flat_vertices[coarse->vertex_index(0)];
          const Point<dim> &high = belt_flat_vertices[coarse->vertex_index(7)];
          cell->get_dof_indices(dofs);
          for (const types::global_dof_index g : dofs)
            if (locally_owned_dofs.is_element(g))
              {
                const auto i = locally_owned_dofs.index_within_set(g);
                if (done[i])
                  continue;
                const Point<dim> unit =
                  mapping.transform_real_to_unit_cell(coarse, local_support_point[i]);
                for (unsigned int e = 0; e < dim; ++e)
                  flat[i][e] = low[e] + unit[e] * (high[e] - low[e]);
                done[i] = 1;
              }
        }
    return flat;
  }

  // M* a = r on the free dofs F of a column, a_C given (derivation: with X = Σ_F m a and
  // Y = Σ_C m a, row i of M* a is (1+β) m_i a_i − β m_i (X+Y)/S = r_i, so
  // a_i = (r_i/m_i + β Ā)/(1+β) with Ā = (X+Y)/S, and summing m_i a_i over F gives
  // X (1 + β − β S_F/S) = Σ_F r + β S_F Y/S).
  template <int degree>
  void Solid<degree>::solve_accelerations(const double *r, VectorType &a, const bool scaled)
  {
    if (!scaled || added_mass == 0.0)
      {
        for (unsigned int i = 0; i < a.locally_owned_size(); ++i)
          if (!is_constrained[i])
            a.local_element(i) = inverse_mass.local_element(i) * r[i];
        return;
      }
    const double beta = added_mass, scale = 1.0 / (1.0 + beta);
    for (std::size_t k = 0; k + 1 < column_start.size(); ++k)
      {
        const unsigned int begin = column_start[k], end = column_start[k + 1];
        double r_free = 0.0, y = 0.0;
        for (unsigned int j = begin; j < end; ++j)
          {
            const unsigned int i = column_dofs[j];
            if (is_constrained[i])
              y += lumped_mass.local_element(i) * a.local_element(i);
            else
              r_free += r[i];
          }
        const double x = (r_free + column_held_coupling[k] * y) * column_free_factor[k];
        const double mean = (x + y) / column_mass[k];
        column_mean_acceleration[k] = mean;
        for (unsigned int j = begin; j < end; ++j)
          {
            const unsigned int i = column_dofs[j];
            if (!is_constrained[i])
              a.local_element(i) = (inverse_mass.local_element(i) * r[i] + beta * mean) * scale;
          }
      }
  }

  template <int degree>
  double Solid<degree>::mass_dot(const VectorType &x, const VectorType &y, const bool scaled) const
  {
    double sum = 0.0;
    if (!scaled || added_mass == 0.0)
      for (unsigned int i = 0; i < x.locally_owned_size(); ++i)
        sum += x.local_element(i) * lumped_mass.local_element(i) * y.local_element(i);
    else
      // xᵀM*y = (1+β) Σ m x y − β (Σ m x)(Σ m y)/S per column
      for (std::size_t k = 0; k + 1 < column_start.size(); ++k)
        {
          double mxy = 0.0, mx = 0.0, my = 0.0;
          for (unsigned int j = column_start[k]; j < column_start[k + 1]; ++j)
            {
              const unsigned int i = column_dofs[j];
              const double m = lumped_mass.local_element(i);
              mxy += m * x.local_element(i) * y.local_element(i);
              mx += m * x.local_element(i);
              my += m * y.local_element(i);
            }
          sum += (1.0 + added_mass) * mxy - added_mass * mx * my / column_mass[k];
        }
    return Utilities::MPI::sum(sum, mpi_communicator);
  }

  // ---------------------------------------------------------------------------------------------
  // 2. Dirichlet conditions
  // ---------------------------------------------------------------------------------------------
  template <int degree>
  void Solid<degree>::collect_dirichlet_dofs()
  {
    is_constrained.assign(locally_owned_dofs.n_elements(), 0);
    reaction_by_condition.assign(prm.dirichlet.size(), dem::Vec3::Zero());
    std::vector<types::global_dof_index> face_dofs(fe.n_dofs_per_face());
    // Ghost cells too: an owned dof may sit on a boundary face only a neighbour's cell has.
    for (const auto &cell : dof_handler.active_cell_iterators())
      if (cell->is_locally_owned() || cell->is_ghost())
        for (const unsigned int f : cell->face_indices())
          if (cell->face(f)->at_boundary())
            for (unsigned int k = 0; k < prm.dirichlet.size(); ++k)
              if (cell->face(f)->boundary_id() == prm.dirichlet[k].boundary_id)
                {
                  cell->face(f)->get_dof_indices(face_dofs);
                  for (unsigned int i = 0; i < face_dofs.size(); ++i)
                    {
                      const unsigned int c = fe.face_system_to_component_index(i).first;
                      if (!prm.dirichlet[k].components[c] ||
                          !locally_owned_dofs.is_element(face_dofs[i]))
                        continue;
                      const auto local = locally_owned_dofs.index_within_set(face_dofs[i]);
                      if (is_constrained[local])
                        continue; // first condition wins at shared edges
                      is_constrained[local] = 1;
                      constrained.push_back({static_cast<unsigned int>(local), c,
                                             local_support_point[local], k});
                    }
                }
  }

  template <int degree>
  dem::Vec3 Solid<degree>::prescribed(const std::size_t k, const double t) const
  {
    const ConstrainedDof &c = constrained[k];
    const DirichletBoundary &b = prm.dirichlet[c.condition];
    return b.kind == DirichletKind::fixed ? dem::Vec3::Zero() : b.value(to_vec3(c.X), t);
  }

  // Velocities of the Dirichlet dofs. A displacement g(t) gives v^{n+½} = (g(t) − g(t − Δt))/Δt,
  // so that the drift lands on g exactly, and the full-step v = (g(t+h) − g(t−h))/2h with
  // h = 1e-6 Δt; a velocity w(t) gives v^{n+½} = w(t − ½Δt) and v = w(t).
  template <int degree>
  void Solid<degree>::set_prescribed_velocity(const double t, const double dt,
                                              const bool half_step)
  {
    for (std::size_t k = 0; k < constrained.size(); ++k)
      {
        const ConstrainedDof &c = constrained[k];
        double &v = velocity.local_element(c.local_index);
        switch (prm.dirichlet[c.condition].kind)
          {
            case DirichletKind::fixed:
              v = 0.0;
              break;
            case DirichletKind::displacement:
              if (half_step)
                v = (prescribed(k, t)[c.component] - prescribed(k, t - dt)[c.component]) / dt;
              else
                {
                  const double h = std::max(1e-6 * dt, 1e-12);
                  v = (prescribed(k, t + h)[c.component] - prescribed(k, t - h)[c.component]) /
                      (2.0 * h);
                }
              break;
            case DirichletKind::velocity:
              v = prescribed(k, half_step ? t - 0.5 * dt : t)[c.component];
              break;
          }
      }
  }

  template <int degree>
  void Solid<degree>::set_prescribed_displacement(const double t)
  {
    for (std::size_t k = 0; k < constrained.size(); ++k)
      {
        const ConstrainedDof &c = constrained[k];
        const DirichletKind kind = prm.dirichlet[c.condition].kind;
        if (kind == DirichletKind::fixed)
          displacement.local_element(c.local_index) = 0.0;
        else if (kind == DirichletKind::displacement)
          displacement.local_element(c.local_index) = prescribed(k, t)[c.component];
      }
  }

  // ---------------------------------------------------------------------------------------------
  // 3. The stable step
  // ---------------------------------------------------------------------------------------------
  // The largest eigenvalue ω² of M⁻¹K₀ on the free dofs. M⁻¹K₀ is self-adjoint in the M inner
  // product, so Lanczos in that inner product applies: its largest Ritz value approaches ω² from
  // below much faster than the power iteration's Rayleigh quotient, whose convergence stalls on
  // the clustered top of an FE spectrum (both are computed; the power iteration, after the same
  // number of operator products, is kept for comparison). The start vector is a hash of the
  // support points — rough, so rich in the highest modes, and the same on any partition.
  namespace
  {
    /// Number of eigenvalues of the symmetric tridiagonal (α, β) greater than σ (Sturm count).
    unsigned int n_eigenvalues_above(const std::vector<double> &alpha,
                                     const std::vector<double> &beta, const double sigma)
    {
      unsigned int below = 0;
      double d = 1.0;
      for (std::size_t k = 0; k < alpha.size(); ++k)
        {
          const double b2 = k == 0 ? 0.0 : beta[k - 1] * beta[k - 1];
          d = alpha[k] - sigma - (k == 0 ? 0.0 : b2 / d);
          if (d == 0.0)
            d = -1e-300;
          if (d < 0.0)
            ++below;
        }
      return alpha.size() - below;
    }

    /// Largest eigenvalue of the symmetric tridiagonal (α, β), by bisection on the Sturm count.
    double largest_eigenvalue(const std::vector<double> &alpha, const std::vector<double> &beta)
    {
      double lo = std::numeric_limits<double>::max(), hi = -lo;
      for (std::size_t k = 0; k < alpha.size(); ++k)
        {
          const double r = (k > 0 ? std::abs(beta[k - 1]) : 0.0) +
                            (k < beta.size() ? std::abs(beta[k]) : 0.0);
          lo = std::min(lo, alpha[k] - r);
          hi = std::max(hi, alpha[k] + r);
        }
      for (int it = 0; it < 200 && hi - lo > 1e-15 * std::abs(hi); ++it)
        {
          const double mid = 0.5 * (lo + hi);
          (n_eigenvalues_above(alpha, beta, mid) > 0 ? lo : hi) = mid;
        }
      return hi;
    }
  } // namespace

  template <int degree>
  double Solid<degree>::lanczos_omega2(const bool scaled, unsigned int &n_products,
                                       double &power_omega2)
  {
    VectorType q, q_previous, w, power;
    for (VectorType *v : {&q, &q_previous, &w, &power})
      matrix_free.initialize_dof_vector(*v);
    for (unsigned int i = 0; i < q.locally_owned_size(); ++i)
      q.local_element(i) =
        is_constrained[i] ? 0.0 : position_hash(local_support_point[i], local_component[i]);
    power = q;
    const auto m_dot = [&](const VectorType &a, const VectorType &b) {
      return mass_dot(a, b, scaled);
    };
    // w = M⁻¹K₀ x on the free dofs (the constrained ones do not move).
    const auto apply = [&](const VectorType &x, VectorType &out) {
      stiffness_times(x, out);
      add_roll_forces(x, out, true); // the supports as engaged: the stiffest the solid gets
      for (const ConstrainedDof &c : constrained)
        out.local_element(c.local_index) = 0.0;
      solve_accelerations(out.begin(), out, scaled);
    };

    q /= std::sqrt(m_dot(q, q));
    std::vector<double> alpha, beta;
    double omega2 = 0.0;
    constexpr unsigned int max_iterations = 300;
    unsigned int it = 0;
    for (; it < max_iterations; ++it)
      {
        apply(q, w);
        alpha.push_back(m_dot(w, q));
        w.add(-alpha.back(), q);
        if (!beta.empty())
          w.add(-beta.back(), q_previous);
        const double estimate = largest_eigenvalue(alpha, beta);
        const bool converged = it > 10 && std::abs(estimate - omega2) < 1e-10 * estimate;
        omega2 = estimate;
        const double b = std::sqrt(m_dot(w, w));
        if (converged || b < 1e-14 * std::sqrt(estimate))
          break;
        beta.push_back(b);
        q_previous = q;
        q.equ(1.0 / b, w);
      }
    n_products = std::min(it + 1, max_iterations);
    // The power iteration, given the same number of products, for comparison.
    for (unsigned int k = 0; k < n_products; ++k)
      {
        apply(power, w);
        power_omega2 = m_dot(power, w) / m_dot(power, power);
        power.equ(1.0 / std::sqrt(m_dot(w, w)), w);
      }
    return omega2;
  }

  template <int degree>
  void Solid<degree>::estimate_stable_step()
  {
    // Central differences with Rayleigh damping ζ(ω) = ½(α/ω + βω): Δt ≤ (2/ω)(√(1+ζ²) − ζ).
    const auto step_of = [&](const double omega) {
      const double zeta = 0.5 * (prm.rayleigh_mass / omega + prm.rayleigh_stiffness * omega);
      return 2.0 / omega * (std::sqrt(1.0 + zeta * zeta) - zeta);
    };
    double power_omega2 = 0.0;
    const double omega2 = lanczos_omega2(true, stable.n_iterations, power_omega2);
    if (added_mass > 0.0)
      {
        unsigned int n = 0;
        double unused = 0.0;
        stable.unscaled_limit = step_of(std::sqrt(lanczos_omega2(false, n, unused)));
      }
    stable.omega_max = std::sqrt(omega2);
    stable.limit = step_of(stable.omega_max);
    stable.power_iteration = step_of(std::sqrt(power_omega2));

    double wave = std::numeric_limits<double>::infinity();
    for (const auto &cell : triangulation.active_cell_iterators())
      if (cell->is_locally_owned())
        {
          const SolidMaterial &m = prm.materials[cell->material_id()];
          const double c_p = std::sqrt((lame_lambda(m) + 2.0 * lame_mu(m)) / m.density);
          wave = std::min(wave, cell->minimum_vertex_distance() / (degree * c_p));
        }
    stable.wave_speed = Utilities::MPI::min(wave, mpi_communicator);
  }

  // ---------------------------------------------------------------------------------------------
  // 4. The coupled surface
  // ---------------------------------------------------------------------------------------------
  // Each rank lists the coupled faces of its own cells as (degree+1)² support points in the
  // face's lexicographic order, with their global dofs; all ranks gather all lists, number the
  // nodes by reference position and cut each face into degree² bilinear quads.
  template <int degree>
  void Solid<degree>::build_surface()
  {
    constexpr unsigned int n_side = degree + 1, n_face_points = n_side * n_side;
    const std::vector<Point<dim - 1>> &unit_face_points =
      fe.base_element(0).get_unit_face_support_points();
    std::vector<types::global_dof_index> face_dofs(fe.n_dofs_per_face());

    std::vector<double> my_points;               // 3 per point
    std::vector<types::global_dof_index> my_dofs; // 3 per point
    std::vector<std::int64_t> my_face_ids;
    // ∫_Γ φ_i dA over the coupled faces: the area each surface dof stands for (traction output).
    QGauss<dim - 1> face_quadrature(degree + 1);
    FEFaceValues<dim> fe_face(mapping, fe, face_quadrature, update_values | update_JxW_values);
    std::vector<types::global_dof_index> cell_dofs(fe.n_dofs_per_cell());

    for (const auto &cell : dof_handler.active_cell_iterators())
      if (cell->is_locally_owned())
        for (const unsigned int f : cell->face_indices())
          if (cell->face(f)->at_boundary() &&
              std::find(prm.coupled_boundaries.begin(), prm.coupled_boundaries.end(),
                        cell->face(f)->boundary_id()) != prm.coupled_boundaries.end())
            {
              cell->face(f)->get_dof_indices(face_dofs);
              std::vector<std::array<types::global_dof_index, dim>> grid_dofs(n_face_points);
              for (unsigned int i = 0; i < face_dofs.size(); ++i)
                {
                  const auto [component, base] = fe.face_system_to_component_index(i);
                  const Point<dim - 1> &p = unit_face_points[base];
                  const unsigned int a = std::lround(p[0] * degree), b = std::lround(p[1] * degree);
                  grid_dofs[a + n_side * b][component] = face_dofs[i];
                }
              for (unsigned int b = 0; b < n_side; ++b)
                for (unsigned int a = 0; a < n_side; ++a)
                  {
                    const Point<dim - 1> unit(double(a) / degree, double(b) / degree);
                    const Point<dim> X = mapping.transform_unit_to_real_cell(
                      cell, QProjector<dim>::project_to_face(ReferenceCells::Hexahedron,
                                                             Quadrature<dim - 1>(unit), f)
                              .point(0));
                    for (unsigned int d = 0; d < dim; ++d)
                      {
                        my_points.push_back(X[d]);
                        my_dofs.push_back(grid_dofs[a + n_side * b][d]);
                      }
                  }
              my_face_ids.push_back(partition_free_cell_number(cell->id()) *
                                      GeometryInfo<dim>::faces_per_cell + f);

              fe_face.reinit(cell, f);
              cell->get_dof_indices(cell_dofs);
              for (unsigned int i = 0; i < fe.n_dofs_per_cell(); ++i)
                if (fe.has_support_on_face(i, f))
                  {
                    double a = 0.0;
                    for (unsigned int q = 0; q < face_quadrature.size(); ++q)
                      a += fe_face.shape_value(i, q) * fe_face.JxW(q);
                    surface_area(cell_dofs[i]) += a;
                  }
            }
    surface_area.compress(VectorOperation::add);

    const auto all_points = Utilities::MPI::all_gather(mpi_communicator, my_points);
    const auto all_dofs = Utilities::MPI::all_gather(mpi_communicator, my_dofs);
    const auto all_ids = Utilities::MPI::all_gather(mpi_communicator, my_face_ids);

    // Nodes in the order of their reference position (lexicographic x, y, z): partition-free.
    std::map<std::array<double, dim>, unsigned int> node_index;
    for (unsigned int r = 0; r < all_points.size(); ++r)
      for (std::size_t k = 0; k < all_points[r].size(); k += dim)
        node_index[{all_points[r][k], all_points[r][k + 1], all_points[r][k + 2]}] = 0;
    surface_nodes.resize(node_index.size());
    unsigned int next = 0;
    for (auto &[X, index] : node_index)
      {
        index = next++;
        surface_nodes[index].X = Point<dim>(X[0], X[1], X[2]);
      }

    std::vector<std::pair<std::array<std::uint32_t, 4>, std::int64_t>> quads;
    for (unsigned int r = 0; r < all_points.size(); ++r)
      for (std::size_t face = 0; face < all_ids[r].size(); ++face)
        {
          std::vector<std::uint32_t> grid(n_face_points);
          for (unsigned int p = 0; p < n_face_points; ++p)
            {
              const std::size_t k = (face * n_face_points + p) * dim;
              const unsigned int node =
                node_index.at({all_points[r][k], all_points[r][k + 1], all_points[r][k + 2]});
              grid[p] = node;
              for (unsigned int d = 0; d < dim; ++d)
                surface_nodes[node].dofs[d] = all_dofs[r][k + d];
            }
          for (unsigned int b = 0; b < degree; ++b)
            for (unsigned int a = 0; a < degree; ++a)
              // around the sub-quad: (a,b), (a+1,b), (a+1,b+1), (a,b+1)
              quads.push_back({{grid[a + n_side * b], grid[a + 1 + n_side * b],
                                grid[a + 1 + n_side * (b + 1)], grid[a + n_side * (b + 1)]},
                               all_ids[r][face] * degree * degree + a + degree * b});
        }
    std::sort(quads.begin(), quads.end());
    surface_faces.resize(quads.size());
    for (std::size_t k = 0; k < quads.size(); ++k)
      {
        surface_faces[k].nodes = quads[k].first;
        surface_faces[k].n_nodes = 4;
        surface_faces[k].id = quads[k].second;
      }
  }

  // Values of a dof vector at the surface nodes on every rank: each rank fills the entries it
  // owns, the sum over ranks completes them (exactly: one rank contributes to each entry).
  template <int degree>
  void Solid<degree>::gather_surface(const VectorType &vector, std::span<dem::Vec3> out,
                                     const bool add_reference) const
  {
    std::vector<double> values(dim * surface_nodes.size(), 0.0);
    for (std::size_t n = 0; n < surface_nodes.size(); ++n)
      for (unsigned int d = 0; d < dim; ++d)
        if (locally_owned_dofs.is_element(surface_nodes[n].dofs[d]))
          values[dim * n + d] = vector(surface_nodes[n].dofs[d]);
    Utilities::MPI::sum(values, mpi_communicator, values);
    for (std::size_t n = 0; n < surface_nodes.size(); ++n)
      for (unsigned int d = 0; d < dim; ++d)
        out[n][d] = values[dim * n + d] + (add_reference ? surface_nodes[n].X[d] : 0.0);
  }

  template <int degree>
  void Solid<degree>::node_positions(std::span<dem::Vec3> x) const
  {
    gather_surface(displacement, x, true);
  }

  template <int degree>
  void Solid<degree>::node_velocities(std::span<dem::Vec3> v) const
  {
    gather_surface(velocity, v, false);
  }

  template <int degree>
  void Solid<degree>::node_masses(std::span<double> m) const
  {
    // A node whose three components are all prescribed does not yield: +∞.
    VectorType mass = lumped_mass;
    for (const ConstrainedDof &c : constrained)
      mass.local_element(c.local_index) = std::numeric_limits<double>::infinity();
    std::vector<dem::Vec3> per_component(surface_nodes.size());
    gather_surface(mass, per_component, false);
    for (std::size_t n = 0; n < surface_nodes.size(); ++n)
      m[n] = per_component[n].minCoeff();
  }

  template <int degree>
  void Solid<degree>::set_node_loads(std::span<const dem::Vec3> loads)
  {
    external = 0.0;
    surface_load_total.setZero();
    for (std::size_t n = 0; n < surface_nodes.size(); ++n)
      {
        surface_load_total += loads[n];
        for (unsigned int d = 0; d < dim; ++d)
          if (locally_owned_dofs.is_element(surface_nodes[n].dofs[d]))
            external(surface_nodes[n].dofs[d]) += loads[n][d];
      }
  }

  // ---------------------------------------------------------------------------------------------
  // 5. The time step
  // ---------------------------------------------------------------------------------------------
  template <int degree>
  void Solid<degree>::kick(const double h, const double t, const double dt, const bool half_step)
  {
    for (const ConstrainedDof &c : constrained)
      acceleration.local_element(c.local_index) = velocity.local_element(c.local_index);
    set_prescribed_velocity(t, dt, half_step);
    for (const ConstrainedDof &c : constrained)
      acceleration.local_element(c.local_index) =
        (velocity.local_element(c.local_index) - acceleration.local_element(c.local_index)) / h;
    force.resize(velocity.locally_owned_size());
    for (unsigned int i = 0; i < force.size(); ++i)
      force[i] = residual(i);
    solve_accelerations(force.data(), acceleration, true);
    for (unsigned int i = 0; i < velocity.locally_owned_size(); ++i)
      if (!is_constrained[i])
        velocity.local_element(i) += h * acceleration.local_element(i);
    // The reaction of the supports: what they add so that their dofs move as prescribed,
    // R = (M a)_C − r_C (with M*: (1+β) m a_C − β m Ā − r_C).
    kick_reaction.resize(constrained.size());
    for (std::size_t k = 0; k < constrained.size(); ++k)
      {
        const unsigned int i = constrained[k].local_index;
        const double m = lumped_mass.local_element(i), a = acceleration.local_element(i);
        const double inertia =
          added_mass > 0.0 ? (1.0 + added_mass) * m * a -
                               added_mass * m * column_mean_acceleration[column_of[i]]
                           : m * a;
        kick_reaction[k] = inertia - residual(i);
      }
  }

  template <int degree>
  void Solid<degree>::advance(const double dt)
  {
    if (!(dt > 0.0) || dt > stable.limit * (1.0 + 1e-12))
      throw dem::InvalidParameter("structure time step", dt,
                                  "0 < dt <= the stable step " +
                                    std::to_string(stable.limit) + " s");
    const unsigned int n = displacement.locally_owned_size();
    const double half = 0.5 * dt;

    // a^n with the loads just set; v^{n+½} = v^n + ½Δt a^n; u^{n+1} = u^n + Δt v^{n+½}.
    kick(half, current_time + dt, dt, true);
    const std::vector<double> first_reaction = kick_reaction;
    previous_displacement = displacement;
    for (unsigned int i = 0; i < n; ++i)
      displacement.local_element(i) += dt * velocity.local_element(i);
    set_prescribed_displacement(current_time + dt);

    // f_int(u^{n+1}) and C v^{n+½}; a^{n+1}; v^{n+1} = v^{n+½} + ½Δt a^{n+1}.
    internal_force(displacement, internal);
    damping_force(velocity, damping);
    double ext_work = 0.0, body_work = 0.0, damp_work = 0.0;
    for (unsigned int i = 0; i < n; ++i)
      {
        const double du = displacement.local_element(i) - previous_displacement.local_element(i);
        ext_work += external.local_element(i) * du;
        body_work += body_force.local_element(i) * du;
        damp_work += damping.local_element(i) * velocity.local_element(i) * dt;
      }
    kick(half, current_time + dt, dt, false);
    current_time += dt;

    // The reactions at t^{n+1}; their work over the step is that of the mean of the two
    // half-kicks' reactions, as the kinetic energy of a held dof changes by ½(F₁ + F₂)·Δu.
    double prescribed_work = 0.0;
    for (dem::Vec3 &r : reaction_by_condition)
      r.setZero();
    for (std::size_t k = 0; k < constrained.size(); ++k)
      {
        const unsigned int i = constrained[k].local_index;
        reaction_by_condition[constrained[k].condition][constrained[k].component] +=
          kick_reaction[k];
        prescribed_work += 0.5 * (first_reaction[k] + kick_reaction[k]) *
                           (displacement.local_element(i) - previous_displacement.local_element(i));
      }
    work.external_work += Utilities::MPI::sum(ext_work, mpi_communicator);
    work.body_force_work += Utilities::MPI::sum(body_work, mpi_communicator);
    work.damping_dissipation += Utilities::MPI::sum(damp_work, mpi_communicator);
    work.prescribed_work += Utilities::MPI::sum(prescribed_work, mpi_communicator);
  }

  // ---------------------------------------------------------------------------------------------
  // 5b. The state, for checkpoints
  // ---------------------------------------------------------------------------------------------
  namespace
  {
    constexpr char solid_state_magic[] = "demfem-solid-state";
    constexpr std::uint32_t solid_state_version = 1;
  } // namespace

  template <int degree>
  std::string Solid<degree>::save_state() const
  {
    namespace io = dem::checkpoint_io;
    // Every vector the next step reads, by global dof: each rank fills the dofs it owns and the
    // sum over ranks (x + 0 + ... = x exactly) gives every rank the whole state, in an order that
    // does not depend on the partition.
    const std::vector<const VectorType *> vectors{&displacement, &velocity, &internal, &damping,
                                                  &external};
    const std::size_t N = dof_handler.n_dofs();
    std::vector<double> all(vectors.size() * N, 0.0);
    for (std::size_t k = 0; k < vectors.size(); ++k)
      for (unsigned int i = 0; i < vectors[k]->locally_owned_size(); ++i)
        all[k * N + locally_owned_dofs.nth_index_in_set(i)] = vectors[k]->local_element(i);
    Utilities::MPI::sum(all, mpi_communicator, all);
    std::vector<double> reactions(3 * reaction_by_condition.size());
    for (std::size_t c = 0; c < reaction_by_condition.size(); ++c)
      for (unsigned int d = 0; d < dim; ++d)
        reactions[3 * c + d] = reaction_by_condition[c][d];
    Utilities::MPI::sum(reactions, mpi_communicator, reactions);

    std::ostringstream out;
    io::write_string(out, solid_state_magic);
    io::write(out, solid_state_version);
    io::write<std::uint64_t>(out, N);
    io::write<std::uint32_t>(out, degree);
    io::write_array(out, all);
    io::write_array(out, reactions);
    io::write_vec3(out, surface_load_total);
    io::write(out, current_time);
    for (const double w : {work.initial_stress_work, work.body_force_work, work.external_work,
                           work.damping_dissipation, work.prescribed_work})
      io::write(out, w);
    io::write<std::uint64_t>(out, pvd_records.size());
    for (const auto &[t, file] : pvd_records)
      {
        io::write(out, t);
        io::write_string(out, file);
      }
    return out.str();
  }

  template <int degree>
  void Solid<degree>::load_state(const std::string &blob)
  {
    namespace io = dem::checkpoint_io;
    std::istringstream in(blob);
    const auto refuse = [](const std::string &why) {
      return dem::InvalidParameter("structure state", "unusable: " + why);
    };
    try
      {
        if (io::read_string(in, "magic") != solid_state_magic)
          throw refuse("it was not written by ExplicitSolid::save_state()");
        if (const auto v = io::read<std::uint32_t>(in, "version"); v != solid_state_version)
          throw refuse("version " + std::to_string(v) + ", this build reads " +
                       std::to_string(solid_state_version));
        const auto N = io::read<std::uint64_t>(in, "dof count");
        const auto p = io::read<std::uint32_t>(in, "degree");
        if (N != dof_handler.n_dofs() || p != degree)
          throw refuse("it holds " + std::to_string(N) + " dofs of degree " + std::to_string(p) +
                       ", this solid has " + std::to_string(dof_handler.n_dofs()) +
                       " of degree " + std::to_string(degree));
        std::vector<double> all, reactions;
        const std::vector<VectorType *> vectors{&displacement, &velocity, &internal, &damping,
                                                &external};
        io::read_array(in, all, "vectors", static_cast<std::int64_t>(vectors.size() * N));
        io::read_array(in, reactions, "reactions",
                       static_cast<std::int64_t>(3 * reaction_by_condition.size()));
        for (std::size_t k = 0; k < vectors.size(); ++k)
          for (unsigned int i = 0; i < vectors[k]->locally_owned_size(); ++i)
            vectors[k]->local_element(i) = all[k * N + locally_owned_dofs.nth_index_in_set(i)];
        // the reactions are summed over ranks when read: rank 0 holds them all
        const bool first = Utilities::MPI::this_mpi_process(mpi_communicator) == 0;
        for (std::size_t c = 0; c < reaction_by_condition.size(); ++c)
          for (unsigned int d = 0; d < dim; ++d)
            reaction_by_condition[c][d] = first ? reactions[3 * c + d] : 0.0;
        surface_load_total = io::read_vec3(in, "surface load");
        current_time = io::read<double>(in, "time");
        for (double *w : {&work.initial_stress_work, &work.body_force_work, &work.external_work,
                          &work.damping_dissipation, &work.prescribed_work})
          *w = io::read<double>(in, "works");
        const auto n_records = io::read<std::uint64_t>(in, "output records");
        if (n_records > (1u << 30))
          throw refuse("implausible output record count");
        pvd_records.clear();
        for (std::uint64_t k = 0; k < n_records; ++k)
          {
            const double t = io::read<double>(in, "output record time");
            pvd_records.emplace_back(t, io::read_string(in, "output record file"));
          }
      }
    catch (const io::FormatError &e)
      {
        throw refuse(e.what());
      }
  }

  // ---------------------------------------------------------------------------------------------
  // 6. What a user reads: energies, reactions, displacements
  // ---------------------------------------------------------------------------------------------
  template <int degree>
  SolidEnergies Solid<degree>::energies() const
  {
    SolidEnergies e = work;
    const double kinetic = 0.5 * mass_dot(velocity, velocity, true); // summed over ranks

    // ψ = λ/2 (tr E)² + μ E:E (E = ε under the linear law), and S₀ : E.
    double strain = 0.0, prestress = 0.0;
    displacement.update_ghost_values();
    Evaluation phi(matrix_free);
    for (unsigned int cell = 0; cell < matrix_free.n_cell_batches(); ++cell)
      {
        const BatchMaterial &m = batch_material[cell];
        phi.reinit(cell);
        phi.read_dof_values_plain(displacement);
        phi.evaluate(EvaluationFlags::gradients);
        VectorizedArray<double> psi_sum = 0.0, s0_sum = 0.0;
        for (const unsigned int q : phi.quadrature_point_indices())
          {
            const Tensor<2, dim, VectorizedArray<double>> H = phi.get_gradient(q);
            Tensor<2, dim, VectorizedArray<double>> E =
              m.finite_strain ? 0.5 * (H + transpose(H) + transpose(H) * H)
                              : Tensor<2, dim, VectorizedArray<double>>(symmetrize(H));
            const VectorizedArray<double> tr = trace(E);
            psi_sum += (0.5 * m.lambda * tr * tr + m.mu * scalar_product(E, E)) * phi.JxW(q);
            if (m.finite_strain)
              s0_sum += scalar_product(Tensor<2, dim, VectorizedArray<double>>(m.initial_stress), E) *
                        phi.JxW(q);
          }
        for (unsigned int lane = 0; lane < matrix_free.n_active_entries_per_cell_batch(cell); ++lane)
          {
            strain += psi_sum[lane];
            prestress += s0_sum[lane];
          }
      }
    displacement.zero_out_ghost_values();
    for (const RollNode &r : roll_nodes) // ½ k A (u·n)² where the support is pressed
      {
        double un = 0.0;
        for (unsigned int d = 0; d < dim; ++d)
          un += r.normal[d] * displacement.local_element(r.local[d]);
        if (un > 0.0)
          strain += 0.5 * r.stiffness_area * un * un;
      }
    e.kinetic = kinetic;
    e.strain = Utilities::MPI::sum(strain, mpi_communicator);
    e.initial_stress_work = Utilities::MPI::sum(prestress, mpi_communicator);
    return e;
  }

  template <int degree>
  std::vector<dem::Vec3> Solid<degree>::node_reference_positions() const
  {
    std::vector<dem::Vec3> x(surface_nodes.size());
    for (std::size_t n = 0; n < x.size(); ++n)
      x[n] = to_vec3(surface_nodes[n].X);
    return x;
  }

  template <int degree>
  dem::Vec3 Solid<degree>::mean_boundary_displacement(const unsigned int boundary_id) const
  {
    displacement.update_ghost_values();
    QGauss<dim - 1> quadrature(degree + 1);
    FEFaceValues<dim> fe_face(mapping, fe, quadrature, update_values | update_JxW_values);
    std::vector<Vector<double>> values(quadrature.size(), Vector<double>(dim));
    std::vector<double> sums(dim + 1, 0.0);
    for (const auto &cell : dof_handler.active_cell_iterators())
      if (cell->is_locally_owned())
        for (const unsigned int f : cell->face_indices())
          if (cell->face(f)->at_boundary() && cell->face(f)->boundary_id() == boundary_id)
            {
              fe_face.reinit(cell, f);
              fe_face.get_function_values(displacement, values);
              for (unsigned int q = 0; q < quadrature.size(); ++q)
                {
                  for (unsigned int d = 0; d < dim; ++d)
                    sums[d] += values[q][d] * fe_face.JxW(q);
                  sums[dim] += fe_face.JxW(q);
                }
            }
    displacement.zero_out_ghost_values();
    Utilities::MPI::sum(sums, mpi_communicator, sums);
    if (!(sums[dim] > 0.0))
      throw dem::InvalidParameter("boundary_id", boundary_id, "a boundary id of the mesh");
    return dem::Vec3(sums[0], sums[1], sums[2]) / sums[dim];
  }

  template <int degree>
  dem::Vec3 Solid<degree>::displacement_at(const dem::Vec3 &X) const
  {
    // The nearest support point: each rank its own candidate, then the global minimum (ties go
    // to the lower rank, so that the answer does not depend on the partition).
    double best = std::numeric_limits<double>::infinity();
    Point<dim> best_point;
    for (unsigned int i = 0; i < local_support_point.size(); ++i)
      {
        const double d = local_support_point[i].distance(to_point(X));
        if (d < best)
          {
            best = d;
            best_point = local_support_point[i];
          }
      }
    const double global_best = Utilities::MPI::min(best, mpi_communicator);
    const unsigned int me = Utilities::MPI::this_mpi_process(mpi_communicator);
    const unsigned int owner =
      Utilities::MPI::min(best == global_best ? me : std::numeric_limits<unsigned int>::max(),
                          mpi_communicator);
    std::vector<double> u(dim, 0.0);
    if (me == owner)
      for (unsigned int i = 0; i < local_support_point.size(); ++i)
        if (local_support_point[i].distance(best_point) == 0.0)
          u[local_component[i]] = displacement.local_element(i);
    Utilities::MPI::sum(u, mpi_communicator, u);
    return dem::Vec3(u[0], u[1], u[2]);
  }

  template <int degree>
  dem::Vec3 Solid<degree>::reaction(const unsigned int boundary_id) const
  {
    std::vector<double> r(dim, 0.0);
    bool found = false;
    for (unsigned int k = 0; k < prm.dirichlet.size(); ++k)
      if (prm.dirichlet[k].boundary_id == boundary_id)
        {
          found = true;
          for (unsigned int d = 0; d < dim; ++d)
            r[d] += reaction_by_condition[k][d];
        }
    for (const RollNode &n : roll_nodes)
      if (prm.roll_supports[n.support].boundary_id == boundary_id)
        {
          double un = 0.0;
          for (unsigned int d = 0; d < dim; ++d)
            un += n.normal[d] * displacement.local_element(n.local[d]);
          if (un > 0.0)
            for (unsigned int d = 0; d < dim; ++d)
              r[d] -= n.stiffness_area * un * n.normal[d];
        }
    for (const RollSupport &s : prm.roll_supports)
      found = found || s.boundary_id == boundary_id;
    if (!found)
      throw dem::InvalidParameter("boundary_id", boundary_id,
                                  "the boundary id of a Dirichlet condition or a roll support");
    Utilities::MPI::sum(r, mpi_communicator, r);
    return dem::Vec3(r[0], r[1], r[2]);
  }

  template <int degree>
  void Solid<degree>::set_state(const std::function<dem::Vec3(const dem::Vec3 &)> &u,
                                const std::function<dem::Vec3(const dem::Vec3 &)> &v)
  {
    for (unsigned int i = 0; i < local_component.size(); ++i)
      {
        const dem::Vec3 X = to_vec3(local_support_point[i]);
        displacement.local_element(i) = u ? u(X)[local_component[i]] : 0.0;
        if (v)
          velocity.local_element(i) = v(X)[local_component[i]];
      }
    internal_force(displacement, internal);
    damping_force(velocity, damping);
  }

  // ---------------------------------------------------------------------------------------------
  // 7. Output
  // ---------------------------------------------------------------------------------------------
  namespace
  {
    /// deal.II's PVTU and PVD records open with a comment holding the wall-clock date and time;
    /// without it a restarted run writes the bytes of an uninterrupted one.
    std::string without_date_comment(std::string text)
    {
      const auto open = text.find("<!--"), close = text.find("-->");
      if (open != std::string::npos && close != std::string::npos && close > open)
        {
          std::size_t end = close + 3;
          if (end < text.size() && text[end] == '\n')
            ++end;
          text.erase(open, end - open);
        }
      return text;
    }
  } // namespace

  template <int degree>
  std::filesystem::path Solid<degree>::write_output(const std::filesystem::path &directory,
                                                    const std::string &basename,
                                                    const unsigned int index)
  {
    // The interface traction: the nodal surface load over the area the node stands for.
    VectorType traction;
    matrix_free.initialize_dof_vector(traction);
    for (unsigned int i = 0; i < traction.locally_owned_size(); ++i)
      if (surface_area.local_element(i) > 0.0)
        traction.local_element(i) = external.local_element(i) / surface_area.local_element(i);

    // The matrix-free vectors' ghosts cover every dof of the locally owned cells: all DataOut reads.
    displacement.update_ghost_values();
    velocity.update_ghost_values();
    traction.update_ghost_values();
    const VectorType &u_ghosted = displacement, &v_ghosted = velocity, &t_ghosted = traction;

    // Cell average of the von Mises stress of the Cauchy stress σ = J⁻¹ F S Fᵀ (σ itself under
    // the linear law).
    Vector<float> von_mises(triangulation.n_active_cells());
    Vector<float> material(triangulation.n_active_cells()), rank(triangulation.n_active_cells());
    QGauss<dim> quadrature(degree + 1);
    FEValues<dim> fe_values(mapping, fe, quadrature, update_gradients | update_JxW_values);
    std::vector<Tensor<2, dim>> grads(quadrature.size());
    const FEValuesExtractors::Vector u_extract(0);
    for (const auto &cell : dof_handler.active_cell_iterators())
      if (cell->is_locally_owned())
        {
          fe_values.reinit(cell);
          fe_values[u_extract].get_function_gradients(u_ghosted, grads);
          const SolidMaterial &m = prm.materials[cell->material_id()];
          const double lambda = lame_lambda(m), mu = lame_mu(m);
          double sum = 0.0, volume = 0.0;
          for (unsigned int q = 0; q < quadrature.size(); ++q)
            {
              Tensor<2, dim> sigma;
              if (m.law == ElasticLaw::linear)
                {
                  const SymmetricTensor<2, dim> eps = symmetrize(grads[q]);
                  sigma = Tensor<2, dim>(2.0 * mu * eps + lambda * trace(eps) * unit_symmetric_tensor<dim>());
                }
              else
                {
                  const Tensor<2, dim> F = Tensor<2, dim>(unit_symmetric_tensor<dim>()) + grads[q];
                  const Tensor<2, dim> E = 0.5 * (transpose(F) * F - Tensor<2, dim>(unit_symmetric_tensor<dim>()));
                  Tensor<2, dim> S = 2.0 * mu * E + lambda * trace(E) * Tensor<2, dim>(unit_symmetric_tensor<dim>());
                  for (unsigned int i = 0; i < dim; ++i)
                    for (unsigned int j = 0; j < dim; ++j)
                      S[i][j] += m.initial_stress[dim * i + j];
                  sigma = F * S * transpose(F) / determinant(F);
                }
              const SymmetricTensor<2, dim> s = symmetrize(sigma);
              const SymmetricTensor<2, dim> dev = deviator(s);
              sum += std::sqrt(1.5 * scalar_product(dev, dev)) * fe_values.JxW(q);
              volume += fe_values.JxW(q);
            }
          von_mises[cell->active_cell_index()] = sum / volume;
          material[cell->active_cell_index()] = cell->material_id();
          rank[cell->active_cell_index()] = triangulation.locally_owned_subdomain();
        }

    DataOut<dim> data_out;
    data_out.attach_dof_handler(dof_handler);
    const std::vector<DataComponentInterpretation::DataComponentInterpretation> vector_field(
      dim, DataComponentInterpretation::component_is_part_of_vector);
    data_out.add_data_vector(u_ghosted, std::vector<std::string>(dim, "displacement"),
                             DataOut<dim>::type_dof_data, vector_field);
    data_out.add_data_vector(v_ghosted, std::vector<std::string>(dim, "velocity"),
                             DataOut<dim>::type_dof_data, vector_field);
    data_out.add_data_vector(t_ghosted, std::vector<std::string>(dim, "interface_traction"),
                             DataOut<dim>::type_dof_data, vector_field);
    data_out.add_data_vector(von_mises, "von_mises");
    data_out.add_data_vector(material, "material_id");
    data_out.add_data_vector(rank, "mpi_rank");
    data_out.build_patches(mapping, degree);
    // No date and time in the files: a restarted run writes the same bytes as an uninterrupted
    // one, and the time and snapshot index go in as VTK field data for ParaView.
    // zlib's fastest level: best_compression (deal.II's default) took 4 % of a conveyor run, for
    // files 6 % smaller.
    DataOutBase::VtkFlags flags(current_time, index, /*print_date_and_time=*/false,
                                DataOutBase::VtkFlags::best_speed);
    data_out.set_flags(flags);
    displacement.zero_out_ghost_values();
    velocity.zero_out_ghost_values();

    std::filesystem::create_directories(directory);
    // One .vtu per rank and a .pvtu over them (the layout of write_vtu_with_pvtu_record, whose
    // record would carry the wall-clock date: written here without it).
    const unsigned int this_rank = Utilities::MPI::this_mpi_process(mpi_communicator);
    const unsigned int n_ranks = Utilities::MPI::n_mpi_processes(mpi_communicator);
    const std::string stem = basename + "_" + Utilities::int_to_string(index, 4);
    const auto piece = [&](const unsigned int r) { return stem + "." + std::to_string(r) + ".vtu"; };
    const auto write_atomically = [](const std::filesystem::path &path, const auto &writer) {
      const std::filesystem::path tmp = path.string() + ".tmp";
      {
        std::ofstream out(tmp, std::ios::binary);
        writer(out);
        out.flush();
        if (!out)
          throw dem::InvalidParameter("output", "cannot write " + tmp.string());
      }
      std::filesystem::rename(tmp, path);
    };
    write_atomically(directory / piece(this_rank),
                     [&](std::ostream &out) { data_out.write_vtu(out); });
    const std::string name = stem + ".pvtu";
    if (this_rank == 0)
      {
        std::vector<std::string> pieces;
        for (unsigned int r = 0; r < n_ranks; ++r)
          pieces.push_back(piece(r));
        std::ostringstream record;
        data_out.write_pvtu_record(record, pieces);
        write_atomically(directory / name,
                         [&](std::ostream &out) { out << without_date_comment(record.str()); });
      }
    MPI_Barrier(mpi_communicator);
    pvd_records.emplace_back(current_time, name);
    if (this_rank == 0)
      {
        // temporary file + rename: a killed run never leaves a half-written record
        std::ostringstream record;
        DataOutBase::write_pvd_record(record, pvd_records);
        write_atomically(directory / (basename + ".pvd"),
                         [&](std::ostream &out) { out << without_date_comment(record.str()); });
      }
    return directory / name;
  }

  // ---------------------------------------------------------------------------------------------
  // 8. Trilinos against matrix-free
  // ---------------------------------------------------------------------------------------------
  // The small-strain stiffness K₀ as a Trilinos (Epetra) matrix:
  // K_ij = ∫ 2μ ε(φ_i) : ε(φ_j) + λ div φ_i div φ_j dV.
  template <int degree>
  void Solid<degree>::assemble_stiffness_matrix(TrilinosWrappers::SparseMatrix &stiffness) const
  {
    TrilinosWrappers::SparsityPattern sparsity(locally_owned_dofs, locally_owned_dofs,
                                               locally_relevant_dofs, mpi_communicator);
    DoFTools::make_sparsity_pattern(dof_handler, sparsity, no_constraints, false,
                                    Utilities::MPI::this_mpi_process(mpi_communicator));
    sparsity.compress();
    stiffness.reinit(sparsity);

    QGauss<dim> quadrature(degree + 1);
    FEValues<dim> fe_values(mapping, fe, quadrature, update_gradients | update_JxW_values);
    const unsigned int n = fe.n_dofs_per_cell();
    FullMatrix<double> cell_matrix(n, n);
    std::vector<types::global_dof_index> dofs(n);
    const FEValuesExtractors::Vector u_extract(0);
    for (const auto &cell : dof_handler.active_cell_iterators())
      if (cell->is_locally_owned())
        {
          fe_values.reinit(cell);
          const SolidMaterial &m = prm.materials[cell->material_id()];
          const double lambda = lame_lambda(m), mu = lame_mu(m);
          cell_matrix = 0.0;
          for (unsigned int q = 0; q < quadrature.size(); ++q)
            for (unsigned int i = 0; i < n; ++i)
              {
                const SymmetricTensor<2, dim> eps_i = fe_values[u_extract].symmetric_gradient(i, q);
                const double div_i = fe_values[u_extract].divergence(i, q);
                for (unsigned int j = 0; j < n; ++j)
                  cell_matrix(i, j) += (2.0 * mu * scalar_product(eps_i, fe_values[u_extract].symmetric_gradient(j, q)) +
                                        lambda * div_i * fe_values[u_extract].divergence(j, q)) *
                                       fe_values.JxW(q);
              }
          cell->get_dof_indices(dofs);
          no_constraints.distribute_local_to_global(cell_matrix, dofs, stiffness);
        }
    stiffness.compress(VectorOperation::add);
  }

  template <int degree>
  OperatorComparison Solid<degree>::compare_operators(const unsigned int repetitions,
                                                      const bool with_trilinos)
  {
    OperatorComparison result;
    result.n_dofs = dof_handler.n_dofs();
    const auto largest = [&](const VectorType &a, const VectorType *b) {
      double m = 0.0;
      for (unsigned int i = 0; i < a.locally_owned_size(); ++i)
        m = std::max(m, std::abs(a.local_element(i) - (b ? b->local_element(i) : 0.0)));
      return Utilities::MPI::max(m, mpi_communicator);
    };
    const auto smooth = [&](VectorType &u, const double amplitude) { // a bending-like field
      for (unsigned int i = 0; i < u.locally_owned_size(); ++i)
        {
          const Point<dim> &X = local_support_point[i];
          u.local_element(i) = amplitude * std::sin(1.3 * X[0] + 0.7 * X[1]) *
                               std::cos(0.9 * X[2] + local_component[i]);
        }
    };
    VectorType u, f_batched, f_dealii;
    for (VectorType *v : {&u, &f_batched, &f_dealii})
      matrix_free.initialize_dof_vector(*v);
    Timer timer(mpi_communicator, true);

    // The batched kernel against deal.II's FEEvaluation, the full law at a displacement whose
    // strains reach a few per cent (so that St. Venant–Kirchhoff's quadratic terms count).
    smooth(u, with_trilinos ? 1e-3 : 3e-2);
    timer.restart();
    for (unsigned int r = 0; r < repetitions; ++r)
      matrix_free.cell_loop(&Solid::template local_internal_force<false>, this, f_dealii, u, true);
    result.fe_evaluation_apply_seconds = timer.wall_time() / repetitions;
    timer.restart();
    for (unsigned int r = 0; r < repetitions; ++r)
      apply_hex_kernel(u, f_batched, false);
    result.matrix_free_apply_seconds = timer.wall_time() / repetitions;
    result.fe_evaluation_relative_difference = largest(f_batched, &f_dealii) / largest(f_dealii, nullptr);
    if (!with_trilinos)
      return result;

    timer.restart();
    TrilinosWrappers::SparseMatrix stiffness;
    assemble_stiffness_matrix(stiffness);
    result.trilinos_assembly_seconds = timer.wall_time();
    result.matrix_nonzeros = stiffness.n_nonzero_elements();
    TrilinosWrappers::MPI::Vector u_tr(locally_owned_dofs, mpi_communicator), f_tr(u_tr);
    for (unsigned int i = 0; i < u.locally_owned_size(); ++i)
      u_tr[locally_owned_dofs.nth_index_in_set(i)] = u.local_element(i);
    u_tr.compress(VectorOperation::insert);
    timer.restart();
    for (unsigned int r = 0; r < repetitions; ++r)
      stiffness.vmult(f_tr, u_tr);
    result.trilinos_apply_seconds = timer.wall_time() / repetitions;
    apply_hex_kernel(u, f_batched, true);
    VectorType f_matrix(f_batched);
    for (unsigned int i = 0; i < f_matrix.locally_owned_size(); ++i)
      f_matrix.local_element(i) = f_tr[locally_owned_dofs.nth_index_in_set(i)];
    result.max_relative_difference = largest(f_batched, &f_matrix) / largest(f_matrix, nullptr);
    return result;
  }

  // ---------------------------------------------------------------------------------------------
  // The public class forwards to the implementation of its degree.
  // ---------------------------------------------------------------------------------------------
  namespace
  {
    std::unique_ptr<internal::SolidImplementation> make_impl(const SolidParameters &p, MPI_Comm comm)
    {
      validate(p);
      if (p.degree == 1)
        return std::make_unique<Solid<1>>(p, comm);
      return std::make_unique<Solid<2>>(p, comm);
    }
  } // namespace

  struct MpiSession::Impl
  {
    Impl(int &argc, char **&argv)
      : mpi(argc, argv, 1)
    {}
    Utilities::MPI::MPI_InitFinalize mpi;
  };

  MpiSession::MpiSession(int &argc, char **&argv)
    : impl_(std::make_unique<Impl>(argc, argv))
  {}
  MpiSession::~MpiSession() = default;

  ExplicitSolid::ExplicitSolid(const SolidParameters &parameters, MPI_Comm communicator)
    : impl_(make_impl(parameters, communicator))
  {}
  ExplicitSolid::~ExplicitSolid() = default;

  std::size_t ExplicitSolid::n_nodes() const { return impl_->n_nodes(); }
  std::size_t ExplicitSolid::n_faces() const { return impl_->n_faces(); }
  void ExplicitSolid::faces(std::span<coupling::SurfaceFace> f) const { impl_->faces(f); }
  void ExplicitSolid::node_positions(std::span<dem::Vec3> x) const { impl_->node_positions(x); }
  void ExplicitSolid::node_velocities(std::span<dem::Vec3> v) const { impl_->node_velocities(v); }
  void ExplicitSolid::node_masses(std::span<double> m) const { impl_->node_masses(m); }
  void ExplicitSolid::set_node_loads(std::span<const dem::Vec3> l) { impl_->set_node_loads(l); }
  double ExplicitSolid::stable_time_step() const { return impl_->stable_step().limit; }
  void ExplicitSolid::advance(const double dt) { impl_->advance(dt); }
  void ExplicitSolid::step(const unsigned long n_steps)
  {
    for (unsigned long s = 0; s < n_steps; ++s)
      impl_->advance(impl_->time_step());
  }
  double ExplicitSolid::time_step() const { return impl_->time_step(); }
  double ExplicitSolid::time() const { return impl_->time(); }
  const StableStep &ExplicitSolid::stable_step() const { return impl_->stable_step(); }
  SolidEnergies ExplicitSolid::energies() const { return impl_->energies(); }
  std::vector<dem::Vec3> ExplicitSolid::node_reference_positions() const
  {
    return impl_->node_reference_positions();
  }
  dem::Vec3 ExplicitSolid::mean_boundary_displacement(const unsigned int id) const
  {
    return impl_->mean_boundary_displacement(id);
  }
  dem::Vec3 ExplicitSolid::displacement_at(const dem::Vec3 &X) const
  {
    return impl_->displacement_at(X);
  }
  dem::Vec3 ExplicitSolid::reaction(const unsigned int id) const { return impl_->reaction(id); }
  dem::Vec3 ExplicitSolid::total_surface_load() const { return impl_->total_surface_load(); }
  void ExplicitSolid::set_state(const std::function<dem::Vec3(const dem::Vec3 &)> &u,
                                const std::function<dem::Vec3(const dem::Vec3 &)> &v)
  {
    impl_->set_state(u, v);
  }
  std::filesystem::path ExplicitSolid::write_output(const std::filesystem::path &directory,
                                                    const std::string &basename,
                                                    const unsigned int index)
  {
    return impl_->write_output(directory, basename, index);
  }
  std::size_t ExplicitSolid::n_dofs() const { return impl_->n_dofs(); }
  std::size_t ExplicitSolid::n_cells() const { return impl_->n_cells(); }
  std::vector<unsigned int> ExplicitSolid::boundary_ids() const { return impl_->boundary_ids(); }
  std::string ExplicitSolid::save_state() const { return impl_->save_state(); }
  void ExplicitSolid::load_state(const std::string &blob) { impl_->load_state(blob); }
  unsigned int ExplicitSolid::n_mpi_ranks() const { return impl_->n_mpi_ranks(); }
  unsigned int ExplicitSolid::degree() const { return impl_->polynomial_degree(); }
  StiffnessOperator ExplicitSolid::stiffness_operator() const { return impl_->stiffness_operator(); }

  OperatorComparison compare_trilinos_and_matrix_free(const SolidParameters &parameters,
                                                      const unsigned int repetitions,
                                                      MPI_Comm communicator)
  {
    for (const SolidMaterial &m : parameters.materials)
      if (m.law != ElasticLaw::linear)
        throw dem::InvalidParameter("materials.law",
                                    "the operator comparison needs the linear law");
    auto impl = make_impl(parameters, communicator);
    return impl->compare_operators(std::max(1u, repetitions), true);
  }

  OperatorComparison compare_batched_and_fe_evaluation(const SolidParameters &parameters,
                                                       const unsigned int repetitions,
                                                       MPI_Comm communicator)
  {
    auto impl = make_impl(parameters, communicator);
    return impl->compare_operators(std::max(1u, repetitions), false);
  }
} // namespace fem_plugin
