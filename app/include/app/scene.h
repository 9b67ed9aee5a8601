#pragma once
/// @file
/// A scene as the user writes it: every value a `.prm`/`.json` scene file or an LS-DYNA keyword
/// deck can set, in plain structs (no deal.II, no Eigen), with the defaults a scene file
/// starts from.
///
/// A Scene is input, not state: app::build_system() turns it into a dem::System and
/// dem::StepperOptions, inserting particles as its InsertionSpecs say. Two scenes compare equal
/// field by field (operator==, or compare() which names the first difference), which is how a
/// test asserts that an imported keyword deck equals a hand-written scene file.
///
/// Units are SI throughout: m, s, kg, Pa, N, rad.

#include <cstdint>
#include <string>
#include <vector>

namespace app
{
  /// A 3-vector of a scene (a position, direction, velocity, ...).
  struct Vector3
  {
    double x = 0.0, y = 0.0, z = 0.0;
    bool operator==(const Vector3 &) const = default;
  };

  /// How a particle's mass and inertia follow from its material (dem::MassConvention).
  enum class MassConvention
  {
    density, ///< `*ELEMENT_DISCRETE_SPHERE`: M = 4/3 π r³ ρ, eq. (2)
    volume   ///< `*ELEMENT_DISCRETE_SPHERE_VOLUME`: unit-density volume scaled by ρ
  };

  /// An elastic material (`*MAT_ELASTIC`) and the mass convention of the spheres made of it.
  struct MaterialSpec
  {
    std::string name;            ///< referenced by insertions and walls; unique
    double young_modulus = 1e9;  ///< E [Pa], E > 0
    double poisson_ratio = 0.25; ///< ν [-], −1 < ν < 0.5
    double density = 2500.0;     ///< ρ [kg/m³], ρ > 0
    MassConvention mass_convention = MassConvention::density;
    bool operator==(const MaterialSpec &) const = default;
  };

  /// The normal force law (dem::NormalModel).
  enum class NormalLaw
  {
    linear_lsdyna, ///< eq. (5), damping eq. (7)
    hertz          ///< Hertz–Mindlin with Tsuji damping from the restitution
  };

  /// Whether the total normal force may pull (dem::NormalForceSign).
  enum class ForceSign
  {
    repulsive_only,
    tensile_allowed
  };

  /// The lever arm of the tangential force (dem::LeverArm).
  enum class LeverArmSpec
  {
    radius,       ///< r (eqs. 8–9, Cundall–Strack)
    contact_point ///< r − d/2 for pairs, r − d against walls
  };

  /// The radius of eq. (9), M_r = r·FRICR·F_n (dem::RollingRadius).
  enum class RollingRadiusSpec
  {
    particle, ///< each sphere's own radius (the paper's)
    effective ///< R* = r₁r₂/(r₁+r₂) for both (LIGGGHTS CDT)
  };

  /// Which rolling resistance FRICR > 0 gives (dem::RollingModel).
  enum class RollingModelSpec
  {
    constant_torque, ///< eq. (9), M_r opposing the rolling rate
    epsd             ///< Ai et al. (2011) elastic–plastic spring–dashpot, capped at eq. (9)
  };

  /// Contact parameters shared by the particle card and the wall coupling
  /// (dem::InteractionParameters; `*DEFINE_DE_TO_SURFACE_COUPLING` for walls).
  struct InteractionSpec
  {
    double ndamp = 0.0;        ///< NDAMP [-], 0 ≤ NDAMP ≤ 1, eq. (7)
    double tdamp = 0.0;        ///< TDAMP [-], 0 ≤ TDAMP ≤ 1
    double fric = 0.0;         ///< FRIC μ [-], μ ≥ 0, eq. (8)
    double fricr = 0.0;        ///< FRICR μ_r [-], μ_r ≥ 0, eq. (9)
    double normk = 0.01;       ///< NORMK: > 0 scale [-] of eq. (5); < 0: |NORMK| = K_n [N/m]
    double sheark = 2.0 / 7.0; ///< SHEARK [-], 0 < SHEARK ≤ 1: K_t = SHEARK·K_n
    double restitution = 0.5;  ///< e [-], 0 < e ≤ 1 (Hertz–Mindlin only)
    bool operator==(const InteractionSpec &) const = default;
  };

  /**
   * `*CONTROL_DISCRETE_ELEMENT`, both cards. The first six fields of card 1 are the
   * particle–particle InteractionSpec; the capillary fields (CAP, GAMMA, CAPVOL, CAPANG) are read
   * and range-checked, but the core has no capillary model yet: a scene with CAP ≠ 0 is refused
   * by build_system() with a "not supported yet" error, never silently run dry.
   */
  struct DiscreteElementControl
  {
    InteractionSpec particle; ///< NDAMP TDAMP FRIC FRICR NORMK SHEARK (+ e for Hertz)
    int cap = 0;              ///< CAP: 0 dry particles, 1 wet (liquid bridges, cohesion/capillary.h)
    int mxnsc = 0; ///< MXNSC: max. neighbours per sphere (LS-DYNA memory hint), ≥ 0; the core sizes
                   ///< its lists itself
    double gamma = 0.0;  ///< GAMMA [N/m]: liquid surface tension, ≥ 0
    /// CAPVOL [-]: liquid volume of one bridge over the volume of the smaller sphere of the pair
    /// (of the particle against a wall); with CAP = 1, 0 < CAPVOL ≤ 0.1
    double capvol = 0.0;
    double capang = 0.0; ///< CAPANG [deg]: contact angle; with CAP = 1, 0 ≤ CAPANG < 90
    bool operator==(const DiscreteElementControl &) const = default;
  };

  /// The scene's contact law.
  struct ContactSpec
  {
    NormalLaw normal = NormalLaw::linear_lsdyna;
    ForceSign sign = ForceSign::repulsive_only;
    LeverArmSpec lever_arm = LeverArmSpec::radius;
    RollingRadiusSpec rolling_radius = RollingRadiusSpec::particle;
    RollingModelSpec rolling_model = RollingModelSpec::constant_torque;
    double rolling_damping = 0.3; ///< η_r [-], 0 ≤ η_r ≤ 1: the EPSD rolling dashpot
    DiscreteElementControl control;
    bool operator==(const ContactSpec &) const = default;
  };

  /// What every wall has: its coupling card, optional material, prescribed motion.
  struct WallCommonSpec
  {
    std::string name;         ///< for messages and output; unique among walls
    InteractionSpec coupling; ///< `*DEFINE_DE_TO_SURFACE_COUPLING`
    std::string material;     ///< material name (Hertz walls); empty: rigid
    Vector3 velocity;         ///< prescribed translation [m/s]
    Vector3 angular_velocity; ///< prescribed rotation [rad/s] about `pivot`
    Vector3 pivot;            ///< centre of rotation and of the reported torque [m]
    Vector3 surface_velocity; ///< conveyor surface velocity [m/s] (planes only)
    bool operator==(const WallCommonSpec &) const = default;
  };

  /// Pressure control of a plane wall (dem::PlaneServo): subsection `Servo` of a `Plane wall N`.
  struct ServoSpec
  {
    double pressure = 0.0; ///< target normal pressure p [Pa], ≥ 0
    double mass = 0.0;     ///< servo mass M [kg]; 0: no servo (the wall's own motion)
    double damping = 0.0;  ///< viscous damping c [N s/m], ≥ 0
    double area = 0.0;     ///< constant loaded area A [m²] (when area_walls is empty)
    /// The current cross-section from four plane walls a, b, c, d (their 1-based `Plane wall N`
    /// numbers): A = |(o_a − o_b)·n_a| |(o_c − o_d)·n_c|; empty: the constant `area`.
    std::vector<unsigned int> area_walls;
    double release_time = 0.0; ///< [s] from which the wall moves at release_velocity; 0: never
    Vector3 release_velocity;  ///< prescribed velocity after the release [m/s]
    double release_ramp = 0.0; ///< [s] over which that velocity is reached linearly; 0: at once
    bool operator==(const ServoSpec &) const = default;
  };

  /// A plane wall: infinite (`half_extent_u` = `half_extent_v` = 0) or a rectangle.
  struct PlaneSpec
  {
    enum class Kind
    {
      infinite,
      rectangle
    };
    WallCommonSpec common;
    Kind kind = Kind::infinite;
    Vector3 origin;             ///< a point of the plane; the centre of a rectangle [m]
    Vector3 normal{0, 0, 1};    ///< towards the particles; need not be unit
    Vector3 u{1, 0, 0};         ///< rectangle edge direction (made orthogonal to the normal)
    double half_extent_u = 0.0; ///< rectangle half length along u [m], > 0
    double half_extent_v = 0.0; ///< rectangle half length along normal × u [m], > 0
    ServoSpec servo;            ///< pressure control (off while servo.mass = 0)
    bool operator==(const PlaneSpec &) const = default;
  };

  /// A cylinder wall (a drum with particles inside, a roller with them outside).
  struct CylinderSpec
  {
    enum class Side
    {
      inside,
      outside
    };
    WallCommonSpec common;
    Vector3 axis_point;    ///< a point of the axis [m]
    Vector3 axis{0, 0, 1}; ///< axis direction; need not be unit
    double radius = 1.0;   ///< [m], > 0
    Side side = Side::inside;
    bool operator==(const CylinderSpec &) const = default;
  };

  /// A rigid mesh wall read from an STL file, scaled then translated.
  struct MeshWallSpec
  {
    WallCommonSpec common;
    std::string stl_file;         ///< relative paths are relative to the scene file
    double scale = 1.0;           ///< factor applied to the STL coordinates (e.g. 1e-3 for mm), > 0
    Vector3 translation;          ///< added after scaling [m]
    double merge_tolerance = 0.0; ///< node merging distance [m] (dem::read_stl), ≥ 0
    bool operator==(const MeshWallSpec &) const = default;
  };

  /// One sphere of an explicit list (`*NODE` + `*ELEMENT_DISCRETE_SPHERE`, or a CSV row).
  struct ParticleRecord
  {
    Vector3 position;    ///< [m]
    double radius = 0.0; ///< [m], > 0
    Vector3 velocity;    ///< [m/s]
    bool operator==(const ParticleRecord &) const = default;
  };

  /// One class of a sieve table: radii in [min_radius, max_radius) carrying `mass_fraction` of
  /// the mass.
  struct SieveClass
  {
    double min_radius = 0.0;    ///< [m], > 0
    double max_radius = 0.0;    ///< [m], > min_radius
    double mass_fraction = 0.0; ///< [-], > 0; the fractions of a table sum to 1
    bool operator==(const SieveClass &) const = default;
  };

  /// The radius distribution of generated particles. Every kind but `fixed` is truncated to
  /// [min_radius, max_radius] (by rejection, so the shape inside the bounds is kept).
  struct SizeDistribution
  {
    enum class Kind
    {
      fixed,      ///< every radius = `radius`
      uniform,    ///< radius uniform in [min_radius, max_radius]
      normal,     ///< radius ~ N(mean_radius, std_dev²), truncated
      log_normal, ///< ln radius ~ N(ln median_radius, log_std_dev²), truncated
      sieve       ///< classes by mass fraction, radius uniform within a class
    };
    Kind kind = Kind::fixed;
    double radius = 0.005;         ///< fixed radius [m]
    double min_radius = 0.0;       ///< lower truncation [m]
    double max_radius = 0.0;       ///< upper truncation [m]
    double mean_radius = 0.0;      ///< normal: mean [m]
    double std_dev = 0.0;          ///< normal: standard deviation [m]
    double median_radius = 0.0;    ///< log-normal: median = exp(mean of ln r) [m]
    double log_std_dev = 0.0;      ///< log-normal: standard deviation of ln r [-]
    std::vector<SieveClass> sieve; ///< sieve table
    bool operator==(const SizeDistribution &) const = default;
  };

  /**
   * A way of putting particles into the scene. Every kind but `pour` inserts at t = 0; a pour
   * adds particles during the run. Radii are multiplied by the scene's coarse-graining scale
   * factor after sampling.
   */
  struct InsertionSpec
  {
    enum class Kind
    {
      list,          ///< `particles` as given (keyword import, or inline)
      csv,           ///< rows x,y,z,r[,vx,vy,vz] of `csv_file`
      lattice,       ///< a simple cubic lattice of n_x × n_y × n_z spheres
      fill_box,      ///< random non-overlapping spheres in [box_min, box_max]
      fill_cylinder, ///< random non-overlapping spheres in a cylinder
      pour           ///< particles created on an inlet rectangle during the run
    };
    /// What a random fill aims at.
    enum class Target
    {
      count,         ///< `count` particles
      solid_fraction ///< sphere volume / region volume ≥ `solid_fraction`
    };
    /// How a pour's rate is given.
    enum class RateKind
    {
      particles, ///< particles per second
      mass       ///< kg per second
    };

    std::string name; ///< for messages
    Kind kind = Kind::lattice;
    std::string material;  ///< material name
    SizeDistribution size; ///< lattice, fills, pour
    Vector3 velocity;      ///< initial velocity of generated particles [m/s]

    std::vector<ParticleRecord> particles; ///< list
    std::string csv_file;                  ///< csv; relative to the scene file

    Vector3 lattice_origin;                    ///< centre of the first sphere [m]
    Vector3 lattice_spacing{0.01, 0.01, 0.01}; ///< centre distance per axis [m], > 0
    unsigned int n_x = 1, n_y = 1, n_z = 1;    ///< lattice counts, ≥ 1

    Vector3 box_min, box_max;       ///< fill_box region [m]
    Vector3 cylinder_base;          ///< fill_cylinder: centre of the base disc [m]
    Vector3 cylinder_axis{0, 0, 1}; ///< fill_cylinder axis direction
    double cylinder_radius = 0.0;   ///< [m], > 0
    double cylinder_height = 0.0;   ///< [m], > 0
    Target target = Target::count;
    unsigned long count = 0;     ///< fills: target count
    double solid_fraction = 0.0; ///< fills: target solid fraction, 0 < φ ≤ 0.6

    Vector3 inlet_centre;      ///< pour: centre of the inlet rectangle [m]
    Vector3 inlet_u{1, 0, 0};  ///< pour: first edge direction of the inlet
    Vector3 inlet_v{0, 1, 0};  ///< pour: second edge direction of the inlet
    double inlet_half_u = 0.0; ///< [m], > 0
    double inlet_half_v = 0.0; ///< [m], > 0
    RateKind rate_kind = RateKind::particles;
    double rate = 0.0;       ///< particles/s or kg/s, > 0
    double start_time = 0.0; ///< pour starts [s]
    double stop_time = 0.0;  ///< pour stops [s], > start_time
    double insertion_interval =
        0.0; ///< batch period [s]; 0: chosen from the free-fall time through one diameter
    unsigned long max_particles = 0; ///< pour: stop after this many (0: no limit)

    bool operator==(const InsertionSpec &) const = default;
  };

  /// Coarse graining: radii of generated particles are multiplied by `scale_factor`; the scale
  /// number S_n = D/r of eq. (4) is reported for the named length D, with a warning below 10.
  struct CoarseGraining
  {
    double scale_factor = 1.0; ///< [-], > 0
    std::string length_name;   ///< e.g. "hopper outlet diameter"; empty: no S_n report
    double length = 0.0;       ///< D [m], ≥ 0
    bool operator==(const CoarseGraining &) const = default;
  };

  /// How Δt is chosen and when the run ends.
  struct TimeSpec
  {
    enum class StepKind
    {
      critical_fraction, ///< Δt = `fraction` × the critical step
      absolute           ///< Δt = `time_step`, refused above the critical step
    };
    double end_time = 1.0; ///< [s], > 0
    StepKind step_kind = StepKind::critical_fraction;
    double fraction = 0.1;             ///< 0 < fraction ≤ 1
    double time_step = 0.0;            ///< [s], > 0 when absolute
    double skin = 0.0;                 ///< Verlet skin [m]; 0: 0.1 × smallest diameter
    unsigned int n_threads = 0;        ///< 0: automatic
    double max_overlap_fraction = 0.5; ///< blow-up threshold overlap / radius, 0 < f ≤ 1
    /// Runs a fraction the error map says can create energy (README "Time step"), with a warning.
    bool allow_unstable_fraction = false;
    /// Energy watchdog: share of the energy put in that the energy balance may drift by before
    /// the run warns (once); 0 < tolerance.
    double energy_drift_tolerance = 0.02;
    bool stop_on_energy_drift = false; ///< the watchdog ends the run like a blow-up (exit 3)
    bool operator==(const TimeSpec &) const = default;
  };

  /// What a run writes and how often (intervals in simulated time; 0 switches a stream off).
  struct OutputSpec
  {
    std::string directory = "output";  ///< relative to the working directory
    double vtu_interval = 0.0;         ///< particles and walls as PVD + VTU [s]
    double diagnostics_interval = 0.0; ///< diagnostics.csv row [s]
    double checkpoint_interval = 0.0;  ///< checkpoint file [s]
    bool operator==(const OutputSpec &) const = default;
  };

  /**
   * A probe: one row of `<name>.csv` every `every_n_steps` steps.
   * - `particles`: the full state of chosen particles (`ids`);
   * - `displacement`: the displacement of a structure at `point` (its support point nearest to
   *   it) [m];
   * - `sag`: the deflection along gravity, −u·ĝ, of a structure at `n_points` points evenly spaced
   *   from `point` to `end_point`: its mean (trapezoidal), largest and smallest [m];
   * - `mass_flow`: the mass flux through the plane through `point` with normal `normal`,
   *   estimated from the particles whose centres lie in a slab of `thickness` around it,
   *   (1/h) Σ m v·n [kg/s] (unbiased; average rows over time for a steady rate);
   * - `region`: the count, mass and momentum of the particles whose centres lie in the box
   *   [`point`, `end_point`];
   * - `surface`: the count and mass of the particles touching the wall (or structure) `wall`,
   *   and the force they put on it;
   * - `wall`: the pose of the plane wall `wall` — its origin and velocity — and the force the
   *   particles put on it (a servo wall's motion, a biaxial specimen's size).
   */
  struct ProbeSpec
  {
    enum class Kind
    {
      particles,
      displacement,
      sag,
      mass_flow,
      region,
      surface,
      wall
    };
    std::string name;                ///< file stem; unique
    Kind kind = Kind::particles;
    std::vector<std::uint64_t> ids;  ///< particles: stable particle ids (insertion order, from 0)
    unsigned long every_n_steps = 1; ///< ≥ 1
    std::string structure;           ///< displacement, sag: the structure's name
    std::string wall;                ///< surface: the name of a wall or structure
    Vector3 point;                   ///< see the kinds [m]
    Vector3 end_point;               ///< sag: the line's end; region: the box's other corner [m]
    Vector3 normal{1, 0, 0};         ///< mass_flow: the plane's normal (the positive direction)
    double thickness = 0.0;          ///< mass_flow: slab thickness h [m], > 0
    unsigned int n_points = 11;      ///< sag: points along the line, ≥ 2
    bool operator==(const ProbeSpec &) const = default;
  };

  /// An outlet: particles whose centre lies on the negative side of a plane are removed, checked
  /// every `every_n_steps` steps (their energy leaves the balance as `removed` energy).
  struct OutletSpec
  {
    std::string name;        ///< for messages
    Vector3 point;           ///< a point of the plane [m]
    Vector3 normal{0, 0, 1}; ///< towards the side that is kept
    unsigned long every_n_steps = 100; ///< ≥ 1
    bool operator==(const OutletSpec &) const = default;
  };

  /// The constitutive law of a structure (fem_plugin::ElasticLaw).
  enum class StructureLaw
  {
    linear,             ///< small strain
    st_venant_kirchhoff ///< total Lagrangian, exact under rigid rotations (belts)
  };

  /// How a structure applies its internal force (fem_plugin::StiffnessOperator).
  enum class StructureOperator
  {
    automatic,      ///< the batched kernel
    matrix_free,    ///< the batched matrix-free kernel (every law)
    fe_evaluation,  ///< deal.II's FEEvaluation cell loop: the same forces, slower here
    trilinos_matrix ///< K₀ assembled once (linear law only)
  };

  /// A Dirichlet condition: the components of the boundary faces of one boundary id that are
  /// held fixed.
  struct SupportSpec
  {
    unsigned int boundary_id = 0;
    bool x = true, y = true, z = true;
    /// An idler roll instead: a compression-only elastic support along each face's normal
    /// (fem_plugin::RollSupport, StructureSpec::roll_stiffness); x, y, z are then false.
    bool roll = false;
    bool operator==(const SupportSpec &) const = default;
  };

  /// A prescribed motion of one component of the faces of a boundary id: its displacement or its
  /// velocity as a function of the reference position x, y, z [m] and the time t [s], written as
  /// a deal.II FunctionParser (muParser) expression; `pi` is known.
  struct MotionSpec
  {
    enum class Kind
    {
      displacement, ///< u_c(X, t) [m]; at t = 0 it should be 0 (the solid starts undeformed)
      velocity      ///< v_c(X, t) [m/s]
    };
    unsigned int boundary_id = 0;
    Kind kind = Kind::displacement;
    unsigned int component = 0; ///< 0, 1, 2: x, y, z
    std::string expression;
    bool operator==(const MotionSpec &) const = default;
  };

  /// The elastic constants of the cells of one material id ≥ 1 of a structure (id 0 is the
  /// Structure's Material subsection; the law is that subsection's).
  struct StructureMaterialSpec
  {
    unsigned int material_id = 1;
    double young_modulus = 0.0; ///< E [Pa], > 0
    double poisson_ratio = 0.0; ///< ν [-], −1 < ν < 0.5
    double density = 0.0;       ///< ρ [kg/m³], > 0
    bool operator==(const StructureMaterialSpec &) const = default;
  };

  /// A boundary id given to the boundary faces whose centre lies in the box [lower, upper].
  struct PatchSpec
  {
    unsigned int boundary_id = 0;
    Vector3 lower, upper;
    bool operator==(const PatchSpec &) const = default;
  };

  /**
   * A finite-element structure (the deal.II solid of fem_plugin) whose coupled boundary faces
   * the particles touch, coupled by the staggered scheme; or, with `Model = rigid`, the same
   * surface as a rigid mesh wall at rest (with its conveyor surface velocity): the rigid-wall
   * comparison and the stiff limit of the same scene.
   */
  struct StructureSpec
  {
    enum class Model
    {
      deformable,
      rigid
    };
    enum class MeshKind
    {
      box,  ///< lower, upper, cells: boundary ids 0/1 at x = lower/upper, 2/3 in y, 4/5 in z
      belt, ///< fem_plugin::BeltGeometry: a flat or troughed belt with its idler stations
      file  ///< Gmsh .msh, Abaqus .inp, UCD .ucd through deal.II's GridIn
    };
    std::string name = "structure"; ///< unique; the wall's and the output files' name
    Model model = Model::deformable;
    MeshKind mesh_kind = MeshKind::box;
    Vector3 lower, upper{1, 1, 1};     ///< box corners [m]
    unsigned int n_x = 1, n_y = 1, n_z = 1; ///< box cells, ≥ 1
    std::string mesh_file;             ///< file; relative to the scene file
    /// belt (fem_plugin::BeltGeometry): length, developed width, thickness [m], trough angle
    /// [deg], centre width [m], cells, idler stations [m]
    double belt_length = 1.0, belt_width = 0.5, belt_thickness = 0.01;
    double trough_angle = 0.0, centre_width = 0.0; ///< centre width 0: a third of the width
    unsigned int cells_along = 1, cells_centre = 1, cells_wing = 1;
    std::vector<double> idler_positions;
    double idler_contact_length = 0.0;
    unsigned int global_refinements = 0;
    /// Translation of the built mesh, any kind [m] (a belt's tail end goes there; its idler
    /// positions stay measured from the tail end)
    Vector3 mesh_shift{0, 0, 0};
    /// Model = rigid: the rigid surface's constant velocity [m/s] and angular velocity [rad/s]
    /// about the pivot [m] (its position at t = 0)
    Vector3 rigid_velocity{0, 0, 0}, rigid_angular_velocity{0, 0, 0}, rigid_pivot{0, 0, 0};
    unsigned int degree = 1;           ///< FE_Q degree, 1 or 2
    StructureOperator stiffness_operator = StructureOperator::automatic;
    double young_modulus = 0.0;        ///< E [Pa], > 0
    double poisson_ratio = 0.3;        ///< ν [-], −1 < ν < 0.5
    double density = 0.0;              ///< ρ [kg/m³], > 0
    StructureLaw law = StructureLaw::linear;
    /// Belt tension T [N] along x: the initial stress S₀ₓₓ = T / (the box's y-z cross-section,
    /// or the belt's); St. Venant–Kirchhoff and box or belt meshes only.
    double pretension = 0.0;
    /// The materials of the cells of material id 1, 2, ... (a mesh file's own ids)
    std::vector<StructureMaterialSpec> other_materials;
    double rayleigh_mass = 0.0;      ///< α [1/s] of C = αM + βK₀
    double rayleigh_stiffness = 0.0; ///< β [s]
    /// Selective mass scaling of the motion through the thickness (fem_plugin's
    /// ThicknessMassScaling): the added-mass ratio β ≥ 0 (0: off) along the thickness direction.
    double added_thickness_mass = 0.0;
    Vector3 thickness_direction{0, 0, 1};
    std::vector<PatchSpec> patches;  ///< applied in order after the mesh is made
    std::vector<SupportSpec> supports;
    /// k of the roll supports (SupportSpec::roll) [Pa/m]: force per area per displacement
    double roll_stiffness = 0.0;
    std::vector<MotionSpec> motions; ///< prescribed displacements and velocities
    std::vector<unsigned int> coupled_boundaries; ///< the faces particles touch
    Vector3 surface_velocity;        ///< conveyor surface velocity of the coupled surface [m/s]
    InteractionSpec coupling;        ///< `*DEFINE_DE_TO_SURFACE_COUPLING` of the surface
    std::string material;            ///< Hertz: the DEM material of the surface; empty: rigid
    double time_step_fraction = 0.9; ///< of the structure's stable step, 0 < f ≤ 1
    double time_step = 0.0;          ///< [s]; > 0 overrides the fraction
    bool operator==(const StructureSpec &) const = default;
  };

  /// Everything a scene sets.
  struct Scene
  {
    std::string title; ///< free text, echoed in outputs
    std::vector<MaterialSpec> materials;
    ContactSpec contact;
    std::vector<PlaneSpec> planes;
    std::vector<CylinderSpec> cylinders;
    std::vector<MeshWallSpec> meshes;
    Vector3 gravity{0, 0, -9.81}; ///< [m/s²]
    TimeSpec time;
    OutputSpec output;
    std::uint64_t seed = 1; ///< random insertion; same seed, same particles
    std::vector<InsertionSpec> insertions;
    CoarseGraining coarse_graining;
    std::vector<ProbeSpec> probes;
    std::vector<OutletSpec> outlets;
    std::vector<StructureSpec> structures; ///< at most one for now

    bool operator==(const Scene &) const = default;
  };

  /// Empty when a == b; otherwise the path of the first field that differs with both values,
  /// e.g. "contact.control.particle.ndamp: 0.7 vs 0.5".
  std::string compare(const Scene &a, const Scene &b);
} // namespace app
