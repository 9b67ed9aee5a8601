#pragma once
/// @file
/// An explicit elastodynamics solver for belts, plates and walls, written with deal.II and
/// Trilinos, that implements the coupling's StructurePlugin.
///
/// This header is deliberately free of deal.II: the solver lives behind a pointer to its
/// implementation (fem_plugin/src/explicit_solid.cc), so code that drives a solid — the app, the
/// examples, the tests — compiles in seconds and never sees a deal.II type.

#include <coupling/structure_plugin.h>

#include <dem/core/types.h>

#include <mpi.h>

#include <array>
#include <cstddef>
#include <filesystem>
#include <functional>
#include <memory>
#include <string>
#include <vector>

namespace fem_plugin
{
  namespace internal
  {
    class SolidImplementation; // the deal.II program, one instantiation per degree
  }

  /// The constitutive law of a material.
  enum class ElasticLaw
  {
    /// small strain: σ = λ tr(ε) I + 2μ ε, ε = sym ∇u (not frame-invariant: a rigid rotation
    /// strains it)
    linear,
    /// total Lagrangian St. Venant–Kirchhoff: S = λ tr(E) I + 2μ E + S₀, E = ½(FᵀF − I),
    /// P = F S — exact under rigid rotations, for the large rotations of belts
    st_venant_kirchhoff
  };

  /// One material of the solid; SolidParameters::materials[k] applies to cells of material id k.
  struct SolidMaterial
  {
    double youngs_modulus = 0.0; ///< E [Pa], > 0
    double poisson_ratio = 0.0;  ///< ν [-], −1 < ν < 0.5
    double density = 0.0;        ///< ρ [kg/m³], > 0
    ElasticLaw law = ElasticLaw::linear;
    /// S₀ [Pa]: an initial (pre-)stress in the reference configuration, symmetric, row-major
    /// (xx xy xz, yx yy yz, zx zy zz). A belt's pretension T per unit width of a belt of
    /// thickness h along x is S₀_xx = T/h. St. Venant–Kirchhoff only: under the linear law a
    /// constant stress has no geometric stiffness and only loads the supports, so it is refused.
    std::array<double, 9> initial_stress{};
  };

  /// What a Dirichlet boundary prescribes on the components it constrains.
  enum class DirichletKind
  {
    fixed,        ///< u = 0, v = 0
    displacement, ///< u = g(X, t) [m]; v by the central difference of g
    velocity      ///< v = w(X, t) [m/s]; u integrated with it
  };

  /// A Dirichlet condition on the boundary faces of one boundary id.
  struct DirichletBoundary
  {
    unsigned int boundary_id = 0;
    DirichletKind kind = DirichletKind::fixed;
    std::array<bool, 3> components{{true, true, true}}; ///< which of x, y, z are constrained
    /// g [m] or w [m/s] at reference position X and time t; ignored for `fixed`.
    std::function<dem::Vec3(const dem::Vec3 &X, const double t)> value;
  };

  /**
   * A conveyor belt along x, flat or troughed, one material (id 0).
   *
   * The cross-section is the developed width w laid over a three-roll idler set: a flat centre
   * part of width c (the centre roll) and two wings of width (w − c)/2 inclined by the trough
   * angle β (the wing rolls). The top surface of the centre part is z = 0, the belt is centred
   * on y = 0, the tail end is x = 0 and the head end x = length; the thickness h lies below the
   * top surface, along each part's normal (at the two kinks along the bisector, so that top and
   * bottom are both exact polylines: the top is w wide, the bottom w + 4 h tan(β/2), the
   * cross-section's area h (w + 2 h tan(β/2))). With β = 0, or c = w, the belt is a flat strip.
   *
   * Cells: `cells_along` along x, `cells_centre` across the centre, `cells_wing` across each
   * wing and `cells_thickness` through the thickness; every cell lies in one flat part, so the
   * geometry is exact with straight-sided cells (and stays exact under global refinement).
   *
   * Boundary ids: 0 the tail end (x = 0), 1 the head end (x = length), 2 and 3 the belt's edges
   * (y < 0 and y > 0), 4 the bottom (running side), 5 the top (carrying side), and for idler
   * station k the bottom faces whose centre lies within idler_contact_length / 2 of
   * idler_positions[k] along x: 6 + 3k under its centre roll, 7 + 3k under the wing roll at
   * y < 0, 8 + 3k under the one at y > 0 (a belt whose centre part is its whole width has only
   * the centre ids).
   */
  struct BeltGeometry
  {
    double length = 1.0;       ///< along x [m], > 0
    double width = 0.5;        ///< developed width across the belt [m], > 0
    double thickness = 0.01;   ///< [m], > 0, < the centre width
    double trough_angle = 0.0; ///< β, the wings' inclination [rad], 0 ≤ β ≤ π/4; 0: flat wings
    double centre_width = 0.5; ///< c, the flat centre part [m], 0 < c ≤ width
    unsigned int cells_along = 1;     ///< ≥ 1
    unsigned int cells_centre = 1;    ///< ≥ 1
    unsigned int cells_wing = 1;      ///< ≥ 1 when c < width (unused when c = width)
    unsigned int cells_thickness = 1; ///< ≥ 1
    std::vector<double> idler_positions; ///< x of each idler station [m], ascending, inside (0, length)
    double idler_contact_length = 0.0;   ///< the strip of each station along x [m], > 0 with idlers
    /// The area of the cross-section, h (w + 2 h tan(β/2)) (h w for a flat belt) [m²]: what a
    /// belt tension T is spread over (S₀ₓₓ = T / area).
    double cross_section_area() const;
  };

  /**
   * Where the mesh comes from.
   *
   * A box is deal.II's subdivided hyper-rectangle with `colorize`: its boundary ids are
   * 0 (x = lower.x), 1 (x = upper.x), 2 (y = lower.y), 3 (y = upper.y), 4 (z = lower.z),
   * 5 (z = upper.z); every cell has material id 0. A belt is built by BeltGeometry (its ids
   * there). A file is read with deal.II's GridIn by its
   * extension: Gmsh `.msh`, Abaqus `.inp`, UCD `.ucd`/`.inp` (`format` overrides the guess);
   * boundary and material ids are the file's own. All are then refined `global_refinements`
   * times.
   */
  struct MeshSource
  {
    enum class Kind
    {
      box,
      belt,
      file
    };
    Kind kind = Kind::box;
    BeltGeometry belt;                   ///< for Kind::belt
    dem::Vec3 lower = dem::Vec3::Zero(); ///< box corner [m]
    dem::Vec3 upper = dem::Vec3::Ones(); ///< opposite box corner [m]
    std::array<unsigned int, 3> subdivisions{{1, 1, 1}}; ///< cells along x, y, z
    std::filesystem::path file;                         ///< mesh file, for Kind::file
    std::string format;                                 ///< "msh", "abaqus", "ucd"; empty: guess
    unsigned int global_refinements = 0;
    /// Translation of the mesh once built and refined [m] (after a belt's idler stations are
    /// labelled, before the boundary patches, which are in the shifted coordinates).
    dem::Vec3 shift = dem::Vec3::Zero();
  };

  /**
   * A boundary id given to the boundary faces whose centre lies inside an axis-aligned box,
   * applied after the mesh is made and refined, in order (a later patch wins): the supports of a
   * belt on its idlers (strips of the bottom face), a clamped region, a loaded patch.
   */
  struct BoundaryPatch
  {
    unsigned int boundary_id = 0;
    dem::Vec3 lower = dem::Vec3::Zero(); ///< box corner [m]
    dem::Vec3 upper = dem::Vec3::Zero(); ///< opposite corner [m]
  };

  /**
   * A compression-only elastic foundation under the boundary faces of one boundary id: the rolls
   * of an idler set, which a belt rests on and can lift off. Where a node of such a face moves
   * into the support, u·n > 0 with n the face's outward normal in the reference configuration,
   * the support pushes back with the force −k A (u·n) n, A the node's share of the face's area
   * (∫ φ dA); nothing acts along the face (the rolls turn freely) and nothing once it lifts off.
   * Each face pushes along its own normal, so the inclined wing rolls of a troughed belt carry
   * it as they do. The force is part of the internal force, its energy ½ k A (u·n)² part of the
   * strain energy, and the stable step counts the supports as engaged.
   */
  struct RollSupport
  {
    unsigned int boundary_id = 0;
    double stiffness = 0.0; ///< k, force per area per displacement [Pa/m], > 0
  };

  /// How the internal force of the small-strain law is applied.
  enum class StiffnessOperator
  {
    /// the batched matrix-free kernel (bench/fe_operators: on a belt mesh as fast as the
    /// assembled matrix for linear Q1, faster for Q2, and without assembly or storage)
    automatic,
    /// the batched matrix-free kernel (four cells per vector instruction): no matrix stored,
    /// serves every law
    matrix_free,
    /// deal.II's matrix-free cell loop (FEEvaluation), the same forces to round-off: one cell at
    /// a time with Debian's deal.II (built without SIMD); kept to cross-check and to measure
    fe_evaluation,
    /// K₀ assembled once into a TrilinosWrappers::SparseMatrix (Epetra), f_int = K₀ u: linear
    /// materials only
    trilinos_matrix
  };

  /// Everything that defines a solid. Validated by the ExplicitSolid constructor (InvalidParameter).
  /**
   * Selective mass scaling for thin solids: the dofs of one component whose support points lie
   * on one line along `direction` form a column (the nodes through the thickness of a belt or a
   * plate), and the mass matrix of each column becomes
   *
   *     M* = M + β (M − m mᵀ / S),   m the column's lumped masses, S = Σ m,
   *
   * which adds the mass β·m only to the motion relative to the column's mass-weighted mean. A
   * uniform motion of the column (translation, gravity) keeps its mass exactly: total mass,
   * momentum and the static response are unchanged. What is slowed down by √(1+β) is the relative
   * motion: the thickness stretch and the through-thickness shear modes that set the stable step
   * of a thin solid meshed with solid elements, and the rotary inertia of its bending (a share of
   * about (k h)²/12 of the translational inertia for a bending wave number k and thickness h, so
   * negligible for a belt's span modes). M* is inverted exactly per column (Sherman–Morrison):
   * a_i = (r_i/m_i + β Ā)/(1+β), Ā the column's mean acceleration, so a step costs one more pass
   * over the dofs. Meant for structures thin along `direction`; on a thick solid it distorts
   * the dynamics. Each column must lie on one MPI rank (true for meshes one cell thick). On a
   * MeshSource::Kind::belt mesh the columns follow the belt's own thickness (along each part's
   * normal, so the wings of a troughed belt too) and `direction` is not read.
   */
  struct ThicknessMassScaling
  {
    dem::Vec3 direction = dem::Vec3::Zero(); ///< the thickness direction; zero: off
    double added_mass = 0.0;                 ///< β ≥ 0; 0: off
    /// On (for a belt mesh `direction` need not be set).
    bool active() const { return added_mass > 0.0; }
  };

  struct SolidParameters
  {
    MeshSource mesh;
    std::vector<BoundaryPatch> boundary_patches; ///< re-labelled boundary faces, see BoundaryPatch
    unsigned int degree = 1; ///< polynomial degree of FE_Q: 1 or 2
    std::vector<SolidMaterial> materials; ///< indexed by the cells' material id
    /// Rayleigh damping C = α M + β K₀ (K₀: the small-strain stiffness): α [1/s] damps every mode
    /// at the rate α/2; β [s] gives mode ω the damping ratio βω/2.
    double rayleigh_mass = 0.0;
    double rayleigh_stiffness = 0.0;
    dem::Vec3 body_acceleration = dem::Vec3::Zero(); ///< e.g. gravity [m/s²]
    std::vector<DirichletBoundary> dirichlet;
    /// Compression-only elastic supports (idler rolls), on boundary ids no Dirichlet condition uses.
    std::vector<RollSupport> roll_supports;
    /// Boundary ids whose faces form the coupled surface that particles touch.
    std::vector<unsigned int> coupled_boundaries;
    /// Initial velocity v(X) [m/s]; empty: at rest.
    std::function<dem::Vec3(const dem::Vec3 &X)> initial_velocity;
    /// Step of step() as a fraction of the stable step, 0 < f ≤ 1 (advance(dt) takes the dt given).
    double time_step_fraction = 0.9;
    StiffnessOperator stiffness_operator = StiffnessOperator::automatic;
    /// Threads of the batched internal force (OpenMP); 0: all cores when a lone rank owns at
    /// least 128 cells, else one (on several ranks, one per rank). The forces do not depend on
    /// it, bit for bit.
    unsigned int threads = 0;
    /// Selective mass scaling of the motion through the thickness of a thin structure; off by
    /// default. See ThicknessMassScaling.
    ThicknessMassScaling thickness_mass_scaling;
  };

  /**
   * The stable step of central differences, Δt = (2/ω)(√(1+ζ²) − ζ), with ω² the largest
   * eigenvalue of M⁻¹K₀ (K₀: the small-strain stiffness, free dofs only) and ζ = ½(α/ω + βω) the
   * Rayleigh damping ratio at ω, by three estimates of ω.
   */
  struct StableStep
  {
    /// From Lanczos in the M inner product [s]: what the solver uses. The largest Ritz value
    /// approaches ω² from below; iterated until it changes by < 1e-10 (at most 300 products).
    double limit = 0.0;
    double omega_max = 0.0;        ///< ω from Lanczos [rad/s]
    unsigned int n_iterations = 0; ///< operator products Lanczos took
    /// From the power iteration's Rayleigh quotient after the same number of products [s]: an
    /// overestimate of the step while the power iteration has not converged (it converges slowly
    /// on the clustered top of an FE spectrum), kept for comparison.
    double power_iteration = 0.0;
    /// min over cells of h / (p c_p), c_p = √((λ+2μ)/ρ), h the shortest edge, p the degree: the
    /// textbook element-size estimate [s], for comparison.
    double wave_speed = 0.0;
    /// With ThicknessMassScaling: the Lanczos step of the same solid with the lumped mass M [s],
    /// for comparison (0 without scaling).
    double unscaled_limit = 0.0;
    /// With ThicknessMassScaling: the longest column along the thickness direction and the
    /// smallest side of the support points' bounding box across it [m], to tell a thin
    /// structure (thickness ≪ span) from a thick one (0 without scaling).
    double scaled_thickness = 0.0;
    double scaled_span = 0.0;
  };

  /// Energies of the solid [J], cumulative quantities since construction.
  struct SolidEnergies
  {
    double kinetic = 0.0;            ///< ½ vᵀ M v (M* with ThicknessMassScaling)
    /// ∫ ψ(E) dV (linear: ∫ ½ σ:ε dV), without the S₀ term, plus the roll supports' ½ k A (u·n)²
    double strain = 0.0;
    double initial_stress_work = 0.0; ///< ∫ S₀ : E dV: the work against the pretension
    double body_force_work = 0.0;    ///< Σ steps of M b · Δu
    double external_work = 0.0;      ///< Σ steps of f_ext · Δu (coupling and nodal loads)
    double damping_dissipation = 0.0; ///< Σ steps of v^{n+½} · C v^{n+½} Δt
    double prescribed_work = 0.0;    ///< Σ steps of the reaction at Dirichlet dofs · Δu
    /// kinetic + strain + initial-stress work − works + dissipation: constant for a conserving
    /// scheme (its drift measures the time integration error).
    double balance() const
    {
      return kinetic + strain + initial_stress_work - body_force_work - external_work -
             prescribed_work + damping_dissipation;
    }
  };

  /// The MPI session a program with a solid needs: constructs MPI (and deal.II's MPI, p4est and
  /// thread set-up) once, before any ExplicitSolid, and finalises it at the end of main().
  class MpiSession
  {
  public:
    MpiSession(int &argc, char **&argv);
    ~MpiSession();
    MpiSession(const MpiSession &) = delete;
    MpiSession &operator=(const MpiSession &) = delete;

  private:
    struct Impl;
    std::unique_ptr<Impl> impl_;
  };

  /**
   * Explicit elastodynamics of a 3-D solid: FE_Q (degree 1 or 2) vector elements on a
   * parallel::distributed::Triangulation, lumped (row-sum) mass, central differences in
   * velocity-Verlet form, Rayleigh damping, body force, Dirichlet conditions by boundary id. The
   * internal force comes from a matrix-free cell loop (deal.II MatrixFree / FEEvaluation), which
   * serves both the linear and the St. Venant–Kirchhoff law, or, for linear Q1 solids where it
   * is faster, from the stiffness assembled into a Trilinos matrix (see StiffnessOperator).
   *
   * As a coupling::StructurePlugin its surface is the boundary faces of
   * SolidParameters::coupled_boundaries. A degree-1 face is one bilinear quad through its four
   * vertices, so the coupling's shape functions are exactly the face's FE shape functions; a
   * degree-2 face is cut into 2×2 bilinear quads through its 9 support points (the loads are then
   * consistent with the piecewise-bilinear interpolant of the face, not with the quadratic one).
   * Surface nodes are numbered by their reference position and faces by their nodes, so the
   * surface is the same for any number of MPI ranks. A face's id is ((c·6 + f)·p² + s), with c
   * the cell's coarse-cell number followed by its child indices in base 8 (so, like the rest,
   * independent of the partition), f the face number of the cell and s the sub-quad (0 for
   * p = 1). Every rank sees the whole surface (its values are summed across ranks), and each rank
   * applies the loads of the dofs it owns.
   *
   * The step in velocity-Verlet form (equal to central differences for a constant step):
   *   a^n = M⁻¹(f_ext + M b − f_int(u^n) − C v^{n−½}),  v^{n+½} = v^n + ½Δt a^n,
   *   u^{n+1} = u^n + Δt v^{n+½},  a^{n+1} = M⁻¹(f_ext + M b − f_int(u^{n+1}) − C v^{n+½}),
   *   v^{n+1} = v^{n+½} + ½Δt a^{n+1},
   * with the Dirichlet dofs set to their prescribed values after each update. The surface
   * velocity v^n is thus a full-step velocity, as the coupling expects.
   */
  class ExplicitSolid final : public coupling::StructurePlugin
  {
  public:
    /// Builds mesh, dofs, mass and the stable step. Throws dem::InvalidParameter for bad
    /// parameters (naming the parameter and its range).
    explicit ExplicitSolid(const SolidParameters &parameters, MPI_Comm communicator = MPI_COMM_WORLD);
    ~ExplicitSolid() override;
    ExplicitSolid(const ExplicitSolid &) = delete;
    ExplicitSolid &operator=(const ExplicitSolid &) = delete;

    // --- coupling::StructurePlugin ---
    std::size_t n_nodes() const override;
    std::size_t n_faces() const override;
    void faces(std::span<coupling::SurfaceFace> faces) const override;
    void node_positions(std::span<dem::Vec3> positions) const override;
    void node_velocities(std::span<dem::Vec3> velocities) const override;
    void node_masses(std::span<double> masses) const override;
    void set_node_loads(std::span<const dem::Vec3> loads) override;
    /// StableStep::limit.
    double stable_time_step() const override;
    /// One step of dt (any dt up to the stable step: the step is refused above it).
    void advance(const double dt) override;

    // --- standalone use ---
    /// Advances by n steps of time_step().
    void step(const unsigned long n_steps = 1);
    /// time_step_fraction × the stable step [s].
    double time_step() const;
    double time() const;
    const StableStep &stable_step() const;
    SolidEnergies energies() const;

    /// Reference positions of the surface nodes [m], in node order.
    std::vector<dem::Vec3> node_reference_positions() const;
    /// ∫ u dA / ∫ dA over the faces of `boundary_id` [m].
    dem::Vec3 mean_boundary_displacement(const unsigned int boundary_id) const;
    /// The displacement of the support point nearest to X [m].
    dem::Vec3 displacement_at(const dem::Vec3 &X) const;
    /// The force the Dirichlet boundary `boundary_id` exerts on the solid [N]: the sum over its
    /// constrained dofs of M a − f_ext − M b + f_int + C v (the residual the constraint absorbs);
    /// for a RollSupport, the sum of its pushes −k A (u·n) n.
    dem::Vec3 reaction(const unsigned int boundary_id) const;
    /// Total external load last set on the surface nodes [N].
    dem::Vec3 total_surface_load() const;

    /// Replaces the displacement by u(X) (and the velocity by v(X) when given), e.g. to start
    /// from a deformed or rotated state; the internal force is recomputed.
    void set_state(const std::function<dem::Vec3(const dem::Vec3 &X)> &displacement,
                   const std::function<dem::Vec3(const dem::Vec3 &X)> &velocity = {});

    /**
     * Writes `<directory>/<basename>_<index>.vtu` (rank 0 writes a `.pvtu` over one `.vtu` per
     * rank when run on several ranks) with displacement, velocity, von Mises stress (cell
     * average), material id, MPI rank and the interface traction (nodal surface load over the
     * node's share of the coupled area, on the surface nodes), and appends the record to
     * `<directory>/<basename>.pvd`. Returns the path of the file the PVD points to.
     */
    std::filesystem::path write_output(const std::filesystem::path &directory,
                                       const std::string &basename, const unsigned int index);

    std::size_t n_dofs() const;
    std::size_t n_cells() const;
    /// The state the next step depends on — displacement, velocity, internal, damping and
    /// external force by global dof, the support reactions, time, the cumulative works and the
    /// output records — as bytes that any number of ranks writes identically, for checkpoints.
    std::string save_state() const;
    /// Restores a state of save_state() on a solid built from the same parameters (on any
    /// number of ranks); the steps that follow are bitwise those of the solid that saved it.
    /// Throws dem::InvalidParameter for a state of another solid.
    void load_state(const std::string &blob);
    /// The boundary ids the mesh's boundary faces carry (after the patches), ascending.
    std::vector<unsigned int> boundary_ids() const;
    unsigned int n_mpi_ranks() const;
    unsigned int degree() const;
    /// The operator in use (never `automatic`).
    StiffnessOperator stiffness_operator() const;

  private:
    std::unique_ptr<internal::SolidImplementation> impl_;
  };

  /// The internal force applied several ways on one solid, for the choice between them and as
  /// the cross-check of the batched kernel.
  struct OperatorComparison
  {
    /// ‖K u − K_mf u‖∞ / ‖K u‖∞ for a smooth u: the assembled matrix against the solver's
    /// matrix-free (batched) operator
    double max_relative_difference = 0.0;
    /// ‖f_mf − f_FEEvaluation‖∞ / ‖f_FEEvaluation‖∞: the solver's batched kernel against deal.II's
    /// FEEvaluation cell loop, with each cell's law (strains of a few per cent when compared alone)
    double fe_evaluation_relative_difference = 0.0;
    double trilinos_assembly_seconds = 0.0; ///< assembling K into a TrilinosWrappers::SparseMatrix
    double trilinos_apply_seconds = 0.0;    ///< one K·u by Trilinos (Epetra) [s]
    double matrix_free_apply_seconds = 0.0; ///< one f_int by the solver's batched kernel [s]
    double fe_evaluation_apply_seconds = 0.0; ///< one f_int by deal.II's FEEvaluation cell loop [s]
    std::size_t n_dofs = 0;
    std::size_t matrix_nonzeros = 0;
  };

  /**
   * Builds the solid of `parameters` (linear law required), assembles its stiffness K into a
   * Trilinos sparse matrix and compares K·u with the matrix-free internal force (the solver's
   * batched kernel, and deal.II's FEEvaluation) for a smooth displacement: equal to round-off,
   * and timed over `repetitions` applications each.
   */
  OperatorComparison compare_trilinos_and_matrix_free(const SolidParameters &parameters,
                                                      const unsigned int repetitions,
                                                      MPI_Comm communicator = MPI_COMM_WORLD);

  /**
   * Builds the solid of `parameters` (any laws) and compares the solver's batched internal force
   * with deal.II's FEEvaluation cell loop at a smooth displacement of strains up to a few per cent
   * (fills fe_evaluation_relative_difference and both apply times; the Trilinos fields stay 0).
   */
  OperatorComparison compare_batched_and_fe_evaluation(const SolidParameters &parameters,
                                                       const unsigned int repetitions,
                                                       MPI_Comm communicator = MPI_COMM_WORLD);
} // namespace fem_plugin
