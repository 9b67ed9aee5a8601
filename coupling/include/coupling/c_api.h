/**
 * @file
 * The C mirror of coupling::StructurePlugin and a small scene API, for FEM codes written in C or
 * Fortran (through `bind(C)` and `c_funloc`).
 *
 * A C code describes its coupled surface by filling a table of callbacks (demfem_structure) with a
 * user-data pointer that every callback receives back; the library never looks inside it. It builds
 * a DEM scene through an opaque handle (demfem_scene), couples the two (demfem_scene_couple) and
 * advances by structure steps. Arrays cross as flat doubles, x₀ y₀ z₀ x₁ y₁ z₁ ..., one triple per
 * surface node; no C++ type is visible.
 *
 * Every function that can fail returns a demfem_status; the message of the last failure on the
 * calling thread is demfem_last_error(). Units are SI throughout.
 */
#ifndef DEMFEM_COUPLING_C_API_H
#define DEMFEM_COUPLING_C_API_H

#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C"
{
#endif

  /** Result of a call. */
  typedef enum demfem_status
  {
    DEMFEM_OK = 0,
    DEMFEM_INVALID_PARAMETER = 1, /**< a value outside its range; the message names it */
    DEMFEM_BLOW_UP = 2,           /**< the simulation became unphysical; the message says where */
    DEMFEM_CALLBACK_FAILED = 3,   /**< a structure callback returned non-zero */
    DEMFEM_ERROR = 4              /**< anything else (out of memory, misuse of a handle) */
  } demfem_status;

  /** Normal contact law of a scene. */
  typedef enum demfem_normal_model
  {
    DEMFEM_LINEAR_LSDYNA = 0, /**< LS-DYNA's linear spring, eq. (5), damping NDAMP */
    DEMFEM_HERTZ = 1          /**< Hertz–Mindlin with Tsuji damping from the restitution */
  } demfem_normal_model;

  /** Structure step above the coupled stable step: refuse (DEMFEM_INVALID_PARAMETER) or warn. */
  typedef enum demfem_over_limit
  {
    DEMFEM_REFUSE = 0,
    DEMFEM_WARN = 1
  } demfem_over_limit;

  /**
   * The structure a C code implements: the mirror of coupling::StructurePlugin. Every callback
   * receives `user_data` first. Callbacks returning int return 0 on success; anything else stops
   * the run with DEMFEM_CALLBACK_FAILED. All pointers passed in are valid for the duration of the
   * call.
   */
  typedef struct demfem_structure
  {
    void *user_data;
    /** Number of surface nodes, and of faces; fixed. */
    size_t (*n_nodes)(void *user_data);
    size_t (*n_faces)(void *user_data);
    /**
     * The topology, called once: for face f, nodes[4f .. 4f+3] (surface-local indices, around the
     * face; the fourth is ignored for a triangle), n_face_nodes[f] = 3 or 4, ids[f] = the FEM's own
     * face id.
     */
    int (*faces)(void *user_data, uint32_t *nodes, uint32_t *n_face_nodes, int64_t *ids);
    /** Current node positions [m] and velocities [m/s] into xyz (3 × n_nodes). */
    int (*node_positions)(void *user_data, double *xyz);
    int (*node_velocities)(void *user_data, double *xyz);
    /** Lumped node masses [kg] (n_nodes); INFINITY for a prescribed node. */
    int (*node_masses)(void *user_data, double *masses);
    /** The nodal loads [N] (3 × n_nodes): the particles' force on the structure, averaged over the
     *  coming step. */
    int (*set_node_loads)(void *user_data, const double *xyz);
    /** The structure's own stable step [s]; INFINITY for none. */
    double (*stable_time_step)(void *user_data);
    /** Advances the structure by dt [s] under the loads last set. */
    int (*advance)(void *user_data, double dt);
  } demfem_structure;

  /** Particle–particle or particle–surface contact parameters (the LS-DYNA cards). */
  typedef struct demfem_contact_parameters
  {
    double ndamp;       /**< NDAMP, fraction of critical normal damping, 0 ≤ NDAMP ≤ 1 */
    double tdamp;       /**< TDAMP, fraction of critical tangential damping */
    double fric;        /**< FRIC, Coulomb friction μ ≥ 0 */
    double fricr;       /**< FRICR, rolling friction μ_r ≥ 0 */
    double normk;       /**< NORMK: > 0 scale of eq. (5), < 0: |NORMK| = K_n [N/m] */
    double sheark;      /**< SHEARK = K_t / K_n, 0 < SHEARK ≤ 1 */
    double restitution; /**< e (Hertz only), 0 < e ≤ 1 */
  } demfem_contact_parameters;

  /** How a coupled scene runs. */
  typedef struct demfem_coupling_options
  {
    double structure_step;             /**< Δt_s [s]; 0: fraction × the structure's stable step */
    double structure_step_fraction;    /**< used when structure_step is 0; 0 < f ≤ 1 */
    double dem_time_step;              /**< Δt_d [s]; 0: fraction × the DEM critical step */
    double dem_time_step_fraction;     /**< used when dem_time_step is 0; 0 < f ≤ 1 */
    demfem_contact_parameters surface; /**< particle–surface contact parameters */
    int surface_material;              /**< material index of the surface (Hertz); −1 rigid */
    demfem_over_limit over_limit;
  } demfem_coupling_options;

  /** The interface energy bookkeeping [J] (coupling::InterfaceEnergy). */
  typedef struct demfem_interface_energy
  {
    double work_on_particles; /**< work of the faces on the particles, cumulative */
    double work_on_structure; /**< work of the loads on the structure, cumulative */
    double error;             /**< their sum: energy the interface created */
  } demfem_interface_energy;

  /** Opaque handle: a DEM scene, coupled to at most one structure. */
  typedef struct demfem_scene demfem_scene;

  /** The defaults of the C++ API (the LS-DYNA card defaults). */
  void demfem_contact_parameters_default(demfem_contact_parameters *p);
  void demfem_coupling_options_default(demfem_coupling_options *o);

  /** Message of the last failed call on this thread ("" if none). */
  const char *demfem_last_error(void);

  /** A new, empty scene (NULL when out of memory); free it with demfem_scene_destroy(). */
  demfem_scene *demfem_scene_create(void);
  void demfem_scene_destroy(demfem_scene *scene);

  /** Adds an elastic material (E [Pa], ν, ρ [kg/m³]); its index into *index. */
  demfem_status demfem_scene_add_material(demfem_scene *scene, const char *name,
                                          double young_modulus, double poisson_ratio,
                                          double density, unsigned int *index);
  demfem_status demfem_scene_set_contact(demfem_scene *scene, demfem_normal_model model,
                                         const demfem_contact_parameters *particle);
  demfem_status demfem_scene_set_gravity(demfem_scene *scene, const double g[3]);
  /** Adds a sphere (centre [m], radius [m], material index, velocity [m/s]); its stable id into
   *  *id (may be NULL). */
  demfem_status demfem_scene_add_particle(demfem_scene *scene, const double position[3],
                                          double radius, unsigned int material,
                                          const double velocity[3], uint64_t *id);
  /** Adds an infinite analytic plane through origin with the particles on the side of normal. */
  demfem_status demfem_scene_add_plane(demfem_scene *scene, const double origin[3],
                                       const double normal[3],
                                       const demfem_contact_parameters *coupling);

  /**
   * Couples the structure to the scene: its surface becomes a mesh wall, the DEM stepper is made
   * and the step sizes fixed. The table is copied; user_data must outlive the scene. Call once,
   * after every particle and wall has been added.
   */
  demfem_status demfem_scene_couple(demfem_scene *scene, const demfem_structure *structure,
                                    const demfem_coupling_options *options);

  /** Advances by n structure steps (or n DEM steps when nothing is coupled). */
  demfem_status demfem_scene_advance(demfem_scene *scene, unsigned long n_steps);

  /** Current time [s]. */
  double demfem_scene_time(const demfem_scene *scene);
  /** Structure step Δt_s [s], DEM sub-steps per structure step m, and the coupled stable step. */
  demfem_status demfem_scene_step_sizes(const demfem_scene *scene, double *structure_step,
                                        unsigned long *n_substeps, double *coupled_limit);
  /** Position [m] and velocity [m/s] of the particle with stable id `id` (either may be NULL). */
  demfem_status demfem_scene_particle_state(const demfem_scene *scene, uint64_t id,
                                            double position[3], double velocity[3]);
  demfem_status demfem_scene_interface_energy(const demfem_scene *scene,
                                              demfem_interface_energy *energy);
  /** Total averaged load of the last structure step on the surface [N]. */
  demfem_status demfem_scene_surface_load(const demfem_scene *scene, double load[3]);

#ifdef __cplusplus
}
#endif

#endif
