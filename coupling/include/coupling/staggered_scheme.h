#pragma once
/// @file
/// The staggered explicit scheme that couples a DEM system to a structure: DEM sub-cycling within
/// each structure step, nodal loads averaged over the step, interface energy bookkeeping and the
/// coupled stable-step estimate.

#include <coupling/structure_plugin.h>

#include <dem/contact/interaction_parameters.h>
#include <dem/core/types.h>
#include <dem/system/stepper.h>

#include <functional>
#include <iosfwd>
#include <memory>
#include <span>
#include <string>
#include <vector>

namespace dem
{
  struct System;
  struct MeshWall;
} // namespace dem

namespace coupling
{
  /// What to do when the structure step exceeds the coupled stable-step estimate.
  enum class OverLimit
  {
    refuse, ///< throw dem::InvalidParameter with both numbers
    warn    ///< call StaggeredOptions::warning with both numbers and run
  };

  /// How a coupled scene runs, beyond the DEM stepper's own options.
  struct StaggeredOptions
  {
    /// Δt_s [s]; if 0, structure_step_fraction × the plugin's stable step, or one DEM step when
    /// the plugin reports none (+∞, e.g. prescribed motion).
    double structure_step = 0.0;
    /// Fraction of the plugin's stable step used when structure_step is 0; 0 < fraction ≤ 1.
    double structure_step_fraction = 1.0;
    /// `*DEFINE_DE_TO_SURFACE_COUPLING` of the coupled surface (friction, damping, stiffness).
    dem::InteractionParameters surface;
    /// Material of the surface for the Hertz law (index into System::materials); −1: rigid.
    int surface_material = -1;
    /// Name of the mesh wall the surface becomes (messages, output).
    std::string surface_name = "structure";
    /// Δt_s above the coupled stable step: refuse or warn.
    OverLimit over_limit = OverLimit::refuse;
    /// Hertz only: the tangent stiffness 2E*√(R* d) of the estimate is taken at d = this fraction
    /// of the particle radius (the Hertz stiffness has no value without an overlap); 0 < f ≤ 1.
    double hertz_reference_overlap = 0.01;
    /// Receives the warning of OverLimit::warn; empty: written to std::cerr.
    std::function<void(const std::string &)> warning;
    /// The index in `system.walls.meshes` of a mesh wall that already stands for the surface
    /// (made with surface_wall() before the scheme, so that the scene's time step, validation
    /// and outputs saw it); −1: the scheme appends its own.
    long existing_wall = -1;
    /// A System whose particles stand for every size the run will hold (e.g. the extreme radii
    /// of a pour, placed far away): the coupled stable step is estimated for them too. Null: the
    /// particles present when the scheme is made.
    const dem::System *size_probe = nullptr;
    /// Scheme-wide: the stepper the scheme makes evaluates its first forces at once (step(0)).
    /// False for a restart, which restores them (dem::read_checkpoint() or, on a decomposition,
    /// dem::Stepper::resume_from(), which needs a stepper that has not stepped).
    bool evaluate_first_forces = true;
  };

  /**
   * The coupled stable step: the particle–surface contact springs against the lumped node masses.
   *
   * Node i, of mass m_i, is held by the contacts on the faces around it; a contact of stiffness K
   * at shape value N_i adds N_i²·K to the node's stiffness (the load N_i·K·δ of a contact whose
   * overlap the node's displacement u changes by N_i·u). Particles of the smallest radius r packed
   * in a dense layer (one per 2√3 r²) over the faces around the node give the effective count
   * n_i = max(1, Σ_f ∫_f N_i² dA / (2√3 r²)) — exactly 1 for a single contact at the node.
   * With ω_i² = n_i K / m_i the central-difference limit of the damped oscillator is
   * Δt_i = (2/ω_i)(√(1+ζ²) − ζ), ζ = NDAMP of the surface (as for the DEM's own critical step).
   * The estimate is the smallest Δt_i over the nodes, and over the smallest and largest radius of
   * every particle material. One side of the surface is counted: a thin structure touched from
   * both sides sees up to twice the stiffness.
   */
  struct CoupledStableStep
  {
    double limit = 0.0;             ///< [s]; +∞ when every node mass is infinite
    double node_mass = 0.0;         ///< m_i of the governing node [kg]
    double contact_stiffness = 0.0; ///< K of the governing particle–surface contact [N/m]
    double n_contacts = 0.0;        ///< its effective contact count n_i [-]
    std::size_t node = 0;           ///< the governing node
    std::string governing;          ///< all of the above in words, for messages
  };

  /// Work exchanged across the interface [J], cumulative since the scheme was made and for the
  /// last structure step.
  struct InterfaceEnergy
  {
    /// Work of the faces on the particles: Σ over DEM sub-steps of −Σ_i L_i·v_i Δt_d, with L_i the
    /// nodal load the particles exert on the surface and v_i the node velocity.
    double work_on_particles = 0.0;
    /// Work of the averaged loads on the structure: Σ over structure steps of Σ_i L̄_i·(x_i^{n+1} −
    /// x_i^n).
    double work_on_structure = 0.0;
    double step_work_on_particles = 0.0; ///< the same, last structure step only
    double step_work_on_structure = 0.0;

    /// The mismatch of the two works, which are by equal and opposite forces: 0 for a perfect
    /// interface. It sees only the jump of the surface between what the particles saw at the end
    /// of a step, x^n + v^n Δt_s, and x^{n+1} (½ a Δt_s² per step). It is *not* the whole energy
    /// error of the staggering: the DEM books the faces' power with v^n while the faces it sees
    /// follow x^n + v^n τ, and that error lands in the particles' own balance. Measured on
    /// spheres hitting a plate (CoupledValidation.EnergyBalanceOfSpheresHittingAPlate): coupled
    /// drift 2.7e-3 of the impact energy, error() −1.5e-4; without contact damping the drift
    /// was −error(). Check the coupled total (particles + structure) instead; it is first order
    /// in Δt_s.
    double error() const { return work_on_particles + work_on_structure; }
    double step_error() const { return step_work_on_particles + step_work_on_structure; }
  };

  /**
   * The staggered explicit scheme of ARCHITECTURE.md. The plugin's surface becomes a dem::MeshWall
   * appended to `system.walls.meshes`; then each structure step n of Δt_s
   * 1. reads x^n, v^n from the plugin;
   * 2. runs m = ceil(Δt_s / Δt_d) DEM sub-steps of Δt_s/m, each node moved with its v^n within
   *    the step (x^n + v^n τ, τ the time since t^n at which the sub-step evaluates its forces),
   *    accumulating the nodal loads L^k the DEM reports after each sub-step
   *    (MeshWall::node_load) and the work −Σ_i L_i^k·v_i^n Δt_d;
   * 3. hands the average L̄ = (1/m) Σ_k L^k to plugin.set_node_loads();
   * 4. calls plugin.advance(Δt_s) and reads x^{n+1}, adding L̄·(x^{n+1} − x^n) to the work on the
   *    structure.
   *
   * Δt_d is the DEM's step from `dem_options` (the fraction of the scene's critical step, which
   * now includes the surface); the sub-step used is Δt_s/m ≤ Δt_d. The scheme owns the stepper;
   * while it holds the System, particles come and go only through stepper().insert() and
   * stepper().remove_if() (an inlet, an outlet), between structure steps, and walls not at all.
   * The coupled stable step is estimated for the particle sizes present when the scheme is made.
   *
   * A scheme may start without particles (a pour that has not begun): it then needs an absolute
   * DEM step (`dem_options.time_step` > 0) and, for the coupled estimate, a `size_probe`; until
   * the first insert() it advances the structure alone, with no load, and the other walls.
   *
   * Throws dem::InvalidParameter when Δt_s exceeds the plugin's own stable step, or (with
   * OverLimit::refuse) the coupled stable step; messages carry both numbers. A refused scheme
   * leaves the System as it was; a scheme that was made leaves its mesh wall in the System when
   * it is destroyed.
   *
   * Step 2 is first order: the structure moves by x^{n+1} − x^n, the surface the particles saw
   * by v^n Δt_s. InterfaceEnergy::error() measures that jump (for a prescribed motion of constant
   * acceleration a, exactly ½ a Δt_s × the impulse; it halves with Δt_s) but not the whole energy
   * error of the scheme, see InterfaceEnergy::error(). write_csv_row() reports it with the loads,
   * one row per call.
   */
  class StaggeredScheme
  {
  public:
    /// One structure: its plugin and how its surface couples.
    StaggeredScheme(dem::System &system, StructurePlugin &plugin,
                    const dem::StepperOptions &dem_options = {},
                    const StaggeredOptions &options = {});
    /**
     * Several structures on one DEM (two belts at a transfer point, a hopper above a plate):
     * plugins[k] couples through its surface wall as options[k] says. All of them advance with
     * one structure step, the smallest of the steps each one asks for (its structure_step, or
     * its fraction of its own stable step); a structure that would allow a longer step runs at
     * that common step, which only lowers its error. Each is checked against its own stable
     * step and its own coupled stable step at the common step. Every entry of options must agree
     * on the scheme-wide fields (over_limit, hertz_reference_overlap, size_probe); the first
     * one's are used. The structures' loads and works are kept apart; their surfaces are mesh
     * walls of the one System and the one Stepper.
     *
     * With `dem_options.decomposition` the DEM is decomposed over processes (every process
     * makes the scheme from the same whole System, and every process's plugin gives the whole
     * surface): each process loads the faces with its own particles' contacts, and after the
     * sub-steps the summed loads and the faces' work are reduced over the processes (one sum
     * per structure step, in rank order), so every plugin is handed the same whole load.
     */
    StaggeredScheme(dem::System &system, std::span<StructurePlugin *const> plugins,
                    const dem::StepperOptions &dem_options,
                    std::span<const StaggeredOptions> options);
    ~StaggeredScheme();
    StaggeredScheme(const StaggeredScheme &) = delete;
    StaggeredScheme &operator=(const StaggeredScheme &) = delete;

    /// Advances by n structure steps.
    void advance(const unsigned long n_steps = 1);

    /// The structures coupled, in the order given.
    std::size_t n_structures() const { return coupled_.size(); }
    double structure_step() const { return structure_step_; }
    /// m: DEM sub-steps per structure step.
    unsigned long n_substeps() const { return n_substeps_; }
    /// Δt_s / m [s].
    double substep() const { return structure_step_ / double(n_substeps_); }
    /// Number of structure steps taken.
    unsigned long n_steps() const { return n_steps_; }
    /// Structure time t^n = t⁰ + n Δt_s [s] (the DEM system's time agrees to round-off).
    double time() const { return time_; }

    /// The coupled stable step of structure k.
    const CoupledStableStep &coupled_stable_step(const std::size_t k = 0) const
    {
      return coupled_[k].stable_step;
    }
    /// The interface works of structure k.
    const InterfaceEnergy &energy(const std::size_t k = 0) const { return coupled_[k].energy; }
    /// L̄ of the last structure step on structure k [N], one per surface node.
    const std::vector<dem::Vec3> &average_loads(const std::size_t k = 0) const
    {
      return coupled_[k].average_load;
    }
    /// Σ_i L̄_i of the last structure step on structure k [N].
    dem::Vec3 total_average_load(const std::size_t k = 0) const;
    /// Σ over the structure steps taken of Σ_i L̄_i Δt_s on structure k [N s]: the impulse the
    /// particles handed to it, equal and opposite to the momentum they lost to it.
    const dem::Vec3 &load_impulse(const std::size_t k = 0) const
    {
      return coupled_[k].load_impulse;
    }

    /// Whether there are particles, hence a stepper (see the class comment).
    bool has_stepper() const { return stepper_ != nullptr; }
    dem::Stepper &stepper() { return *stepper_; }
    const dem::Stepper &stepper() const { return *stepper_; }
    /// Adds particles between structure steps (Stepper::insert; the first batch of a scheme
    /// made without particles makes the stepper). Returns their stable ids.
    std::vector<dem::ParticleId> insert(std::span<const dem::NewParticle> particles);
    /// The mesh wall standing for the surface of structure k (in system.walls.meshes).
    dem::MeshWall &surface(const std::size_t k = 0);
    const dem::MeshWall &surface(const std::size_t k = 0) const;
    std::size_t surface_index(const std::size_t k = 0) const { return coupled_[k].mesh_index; }
    const std::vector<SurfaceFace> &faces(const std::size_t k = 0) const
    {
      return coupled_[k].faces;
    }

    /// The scheme's own state (step count, time, and per structure the interface works, load
    /// impulse and last averaged loads) as bytes, for checkpoints; the stepper, the System and
    /// the plugins save theirs separately.
    std::string save_state() const;
    /// Restores save_state() of a scheme of the same surfaces; throws dem::InvalidParameter for
    /// a state of another.
    void load_state(const std::string &blob);
    /// The diagnostics CSV: header line and one row for the current state (after advance());
    /// loads and works are summed over the structures.
    static void write_csv_header(std::ostream &out);
    void write_csv_row(std::ostream &out) const;

  private:
    /// What the scheme keeps of one structure.
    struct Coupled
    {
      StructurePlugin *plugin = nullptr;
      std::size_t mesh_index = 0;
      std::vector<SurfaceFace> faces;
      CoupledStableStep stable_step;
      InterfaceEnergy energy;
      std::vector<dem::Vec3> x, v, x_next, sum_load, average_load;
      dem::Vec3 load_impulse = dem::Vec3::Zero();
    };
    void make_stepper();

    dem::System &system_;
    std::vector<Coupled> coupled_;
    std::unique_ptr<dem::Stepper> stepper_;
    dem::StepperOptions stepper_options_; ///< with the sub-step as its absolute time step
    double structure_step_ = 0.0;
    unsigned long n_substeps_ = 1;
    bool evaluate_first_forces_ = true; ///< StaggeredOptions::evaluate_first_forces
    unsigned long n_steps_ = 0;
    double time_ = 0.0;
  };

  /**
   * The coupled stable step of `plugin`'s surface against the particles of `system` (see
   * CoupledStableStep), for a surface with coupling parameters `surface` and material
   * `surface_material`; `hertz_reference_overlap` as in StaggeredOptions.
   */
  CoupledStableStep coupled_stable_step(const dem::System &system, const StructurePlugin &plugin,
                                        const dem::InteractionParameters &surface,
                                        const int surface_material,
                                        const double hertz_reference_overlap = 0.01);

  /// The plugin's surface as a dem::MeshWall at its current positions and velocities, moved by
  /// the scheme (`prescribed_motion` off), with `options`' name, coupling card and material.
  dem::MeshWall surface_wall(const StructurePlugin &plugin, const StaggeredOptions &options);
} // namespace coupling
