#pragma once
/// @file
/// Advancing a System in time: the run-time interface, and the factory that turns the scene's
/// physics choice into one compile-time contact law, once per scene.

#include <dem/core/types.h>
#include <dem/particles/particle_store.h>
#include <dem/system/decomposition.h>
#include <dem/system/energy.h>
#include <dem/system/time_step.h>

#include <array>
#include <cstdint>
#include <functional>
#include <iosfwd>
#include <memory>
#include <span>
#include <string>
#include <vector>

namespace dem
{
  struct System;
  class DomainDecomposition;

  /// How a stepper runs.
  struct StepperOptions
  {
    /// Δt [s]; if 0, Δt = time_step_fraction × the critical step.
    double time_step = 0.0;
    /// Fraction of the critical step used when time_step is 0; 0 < fraction ≤ 1.
    double time_step_fraction = 0.1;
    /// Verlet skin [m]; if 0, 0.1 × the smallest particle diameter.
    double skin = 0.0;
    /// Threads of the force loop; 0 means all the OpenMP runtime offers for scenes of 4096
    /// particles or more, and 1 below. Results are bitwise identical for any value.
    unsigned int n_threads = 0;
    /// A contact whose overlap exceeds this fraction of the smaller radius stops the run with a
    /// BlowUp error naming the pair, the time and Δt against the critical step; 0 < f < 1 (a
    /// sphere overlaps a two-sided wall by at most its radius: at 1 a passage through it could
    /// not be detected).
    double max_overlap_fraction = 0.5;
    /// Whether the stepper keeps an EnergyTally (energy.h). Off, the force loop it runs is
    /// compiled without any energy code; the choice can be changed later with
    /// Stepper::set_energy_tracking().
    EnergyTracking energy = EnergyTracking::off;
    /**
     * The particles decomposed over processes (not owned; it must outlive the stepper), or
     * nullptr for a stepper that holds them all. Every process makes its stepper from the same
     * whole System; the first step keeps each process's share, and from then on the System's
     * store holds the owned particles in slots [0, n_owned_particles()) and ghosts after them.
     * Results are bitwise those of one process, on any number of processes: each pair force is
     * computed from the same bits whichever process computes it, and each particle's sum runs
     * over its partners in ascending stable id. The energy tally, n_contacts() and
     * contact_elastic_energy() are then totals over the processes (collective calls; sums in rank
     * order, so they differ from one process's in the last bits), pair_contacts() this process's
     * share (the pairs in the rows of its own particles), wall loads totals. Mesh walls are
     * whole on every process (each process moves them as one would, or the code that owns a
     * surface sets it on every process) and each process evaluates its own particles' contacts
     * with them: their force and torque are totals, MeshWall::node_load holds this process's
     * share (a coupling sums it over the processes). Not yet available with a decomposition
     * (refused by make_stepper, naming the feature): pressure-controlled or held plane walls,
     * liquid bridges, insert() and remove_if().
     * write_state() and read_state() are those of one process: a decomposed run checkpoints
     * through resume_state() and resumes through resume_from().
     *
     * A BlowUp is collective too: every process throws it at the same point of the same step.
     * The process whose particle failed throws its own report; the others throw one whose
     * BlowUpReport::process names that process and whose cause says so.
     */
    DomainDecomposition *decomposition = nullptr;
  };

  /**
   * What a stepper carries from one step to the next besides its System's arrays, in a form that
   * depends neither on slots nor on the number of processes or threads: each particle's row
   * (its position at the last neighbour-list build, so that a resumed run rebuilds at the steps
   * the stopped one would have; per wall its last normal force, ξ and EPSD spring; per pair with
   * any state the partner's stable id, the last normal force, ξ and q from the particle's side),
   * and the energy tally's totals. The forces of the last evaluation are in the System (ParticleStore::
   * force and torque). A decomposed run's checkpoint gathers it; a restart on any number of
   * processes starts from it (Stepper::resume_from()). The rows hold the mesh-wall contacts too
   * (per mesh the contact points, ξ, q, Euler weights and normal forces); they hold no liquid
   * bridges: steppers with them refuse it.
   */
  struct ResumeState
  {
    /// False: the stepper has not stepped (no force evaluated yet); nothing else is set.
    bool initialized = false;
    /// One row per particle, in the slot order of the store it was taken from (a decomposed
    /// stepper: its owned particles, slots [0, n_owned_particles())).
    ParticleRows rows;
    EnergyTally tally; ///< the tally (totals over the processes)
    /// The last evaluation's power sums, the first half of the next trapezoid (energy.h), in the
    /// order of the stepper's PowerSums; with power_valid.
    std::array<double, 10> last_power{};
    bool power_valid = false;
    std::uint64_t n_steps = 0;    ///< steps taken
    std::uint64_t n_rebuilds = 0; ///< neighbour-list builds
  };

  /// Wall-clock seconds spent per phase since the stepper was made.
  struct PhaseTimes
  {
    double force = 0.0;     ///< contact forces, walls, gathering
    double neighbor = 0.0;  ///< neighbour list rebuilds, re-sorting and history carry-over
    double integrate = 0.0; ///< velocity-Verlet kicks and drift
    unsigned long n_rebuilds = 0;
  };

  /// One particle–particle contact, for tests and probes (stable ids, not slots).
  struct PairContactRecord
  {
    ParticleId id_i, id_j;
    double overlap;
    Vec3 force_on_i;
    Vec3 tangential_history;
    /// EPSD rolling spring q of the pair [m], M_k = −k_t r q on i (zero for other rolling models)
    Vec3 rolling_history = Vec3::Zero();
  };

  /// A particle to add to a running scene (Stepper::insert).
  struct NewParticle
  {
    Vec3 position = Vec3::Zero(); ///< centre [m]
    double radius = 0.0;          ///< [m], > 0
    unsigned int material = 0;    ///< index into System::materials
    Vec3 velocity = Vec3::Zero();         ///< [m/s]
    Vec3 angular_velocity = Vec3::Zero(); ///< [rad/s]
    MassConvention convention = MassConvention::density; ///< how mass and inertia are found
  };

  /**
   * Advances a System with velocity Verlet: half kick, drift, neighbour check (rebuild when the
   * largest displacement since the last build exceeds half the skin, re-sorting particles along a
   * Z-curve and carrying contact history over), contact forces, half kick. Walls move with their
   * prescribed motion and report their load after every step; pressure-controlled planes
   * (PlaneServo) move under eq. (S1) with the same half kicks and drift.
   *
   * While a stepper holds the System, particles are added and removed only through insert()
   * and remove_if(), which keep the contact history of every other particle.
   */
  class Stepper
  {
  public:
    virtual ~Stepper() = default;

    /// Advances by n steps of time_step().
    virtual void step(const unsigned long n_steps = 1) = 0;

    /**
     * Adds particles between steps (an inlet, a hopper being filled) and returns their stable
     * ids. Every existing contact keeps its tangential history; the new particles start without
     * contacts, with the force of gravity alone for their first half kick, so they should be
     * placed free of contact. Mass and inertia follow eq. (2) (ParticleStore::add). Throws
     * InvalidParameter, leaving the System as it was, for a bad radius, position or material,
     * or when the particles lower the critical step below the step in use (the message names
     * both): the step was chosen for the particles present when the stepper was made.
     */
    virtual std::vector<ParticleId> insert(std::span<const NewParticle> particles) = 0;

    /**
     * Removes the particles whose slot `remove` returns true for (e.g. those that left the
     * domain), keeping the history of the contacts between the others; returns how many were
     * removed. Their energy leaves the system: kinetic and potential energy and the elastic
     * energy of their contacts are no longer counted, while the tally keeps what they dissipated.
     */
    virtual std::size_t remove_if(const std::function<bool(Index slot)> &remove) = 0;

    /// Δt in use [s].
    virtual double time_step() const = 0;
    /// The scene's critical step, computed when the stepper was made.
    virtual const CriticalTimeStep &critical_time_step() const = 0;
    /// e.g. "linear-lsdyna / critical-fraction / coulomb / constant-torque / none, 6 DOF".
    virtual std::string composition() const = 0;
    /// True when rotations are integrated (6 DOF).
    virtual bool rotational() const = 0;

    /// Particles this process owns: slots [0, n) of the System's store. Without a
    /// decomposition, all of them.
    virtual Index n_owned_particles() const = 0;

    /// Number of particle–particle pairs currently overlapping.
    virtual std::size_t n_contacts() const = 0;
    /// Elastic energy in all particle–particle and particle–wall contacts [J].
    virtual double contact_elastic_energy() const = 0;
    /// The overlapping particle–particle pairs.
    virtual std::vector<PairContactRecord> pair_contacts() const = 0;
    /// Entries of the neighbour list (overlapping or within the skin).
    virtual std::size_t n_neighbor_entries() const = 0;
    virtual const PhaseTimes &phase_times() const = 0;
    /// Steps taken since the stepper was made (restored from a checkpoint with the state).
    virtual std::uint64_t n_steps() const = 0;

    /// Cumulative dissipation and wall work (energy.h). All zero while tracking is off.
    virtual const EnergyTally &energy_tally() const = 0;
    /// Switches the tally on or off from the next step on; the tally keeps what it has.
    virtual void set_energy_tracking(const EnergyTracking tracking) = 0;
    virtual EnergyTracking energy_tracking() const = 0;

    /**
     * Writes the stepper's internal state (everything besides the System that affects the next
     * step, and the energy tally) in the binary form of checkpoint.h. Use write_checkpoint(),
     * which also stores the System and makes the file atomic and checksummed.
     */
    virtual void write_state(std::ostream &out) const = 0;
    /**
     * Reads what write_state() wrote, after the System it advances has been restored to the
     * state it had then. Throws checkpoint_io::MismatchError if the state was written by a
     * stepper of another law, Δt, skin or scene size, and checkpoint_io::FormatError if it is
     * malformed (read_checkpoint() turns both into CheckpointError).
     */
    virtual void read_state(std::istream &in) = 0;

    /// The state a restart on any number of processes continues from (ResumeState). Throws
    /// InvalidParameter for a stepper with liquid bridges.
    virtual ResumeState resume_state() const = 0;
    /**
     * Continues from `state` instead of starting afresh: call before the first step, with the
     * System restored to the state's step (particles, forces and torques of the last
     * evaluation, walls, time) and `state.rows` in the slot order of the System's store now (one
     * per particle: a decomposed stepper too is given the whole set, as at its first step). The
     * first step then evaluates no forces before its first kick: it integrates from the
     * restored ones, so that the run continues bit for bit. A stepper of one process builds its
     * list now; a decomposed one at its first step, when each process keeps its share with
     * its rows. Throws InvalidParameter when called after a step, with a row count other than
     * the number of particles, or for a stepper with liquid bridges.
     */
    virtual void resume_from(ResumeState state) = 0;
  };

  /// Validates the system, computes the critical step, refuses a Δt above it (the message states
  /// both), and returns the stepper instantiated for the scene's physics: normal model from
  /// ContactModel, tangential = Coulomb when any friction is > 0, rolling = ContactModel::
  /// rolling_model (constant torque or EPSD) when any rolling friction is > 0; with neither, 3 DOF.
  std::unique_ptr<Stepper> make_stepper(System &system, const StepperOptions &options = {});
} // namespace dem
