/*
 * A structure written in C and coupled through the C API (coupling/c_api.h): a rigid square plate
 * of mass M on a vertical spring k with a dashpot c, carrying a 3 × 3 layer of spheres dropped onto
 * it from 5 mm. The plate is one bilinear quad of 4 nodes that move together; it integrates its
 * own vertical motion with symplectic Euler under the nodal loads the DEM hands it.
 *
 * When everything has settled the spring carries the weight of the plate and of the spheres:
 *   z_plate = −(M + N m) g / k,
 * and the averaged surface load is N m g downwards. The program prints both against these closed
 * forms, the step sizes and the interface energy, and exits with 1 if the plate position is off
 * by more than 0.1 % of the particles' deflection N m g / k, or the load by more than 0.1 %.
 *
 *   c_plugin [--end-time T] [--structure-step DT]
 */
#include <coupling/c_api.h>

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define PI 3.14159265358979323846

/* ---- the structure: everything the FEM side knows, behind one user-data pointer ---- */
typedef struct plate
{
  double half_width; /* [m] */
  double mass;       /* M [kg] */
  double stiffness;  /* k [N/m] */
  double damping;    /* c [N s/m] */
  double gravity;    /* g [m/s²], acting along −z */
  double z, w;       /* vertical position and velocity of the plate [m, m/s] */
  double load_z;     /* Σ of the nodal loads' z components, from the last set_node_loads [N] */
} plate;

static size_t plate_n_nodes(void *user_data)
{
  (void)user_data;
  return 4;
}

static size_t plate_n_faces(void *user_data)
{
  (void)user_data;
  return 1;
}

static int plate_faces(void *user_data, uint32_t *nodes, uint32_t *n_face_nodes, int64_t *ids)
{
  (void)user_data;
  for (uint32_t i = 0; i < 4; ++i)
    nodes[i] = i; /* counter-clockwise seen from +z */
  n_face_nodes[0] = 4;
  ids[0] = 42; /* the FEM's own face id */
  return 0;
}

static int plate_positions(void *user_data, double *xyz)
{
  const plate *p = user_data;
  const double a = p->half_width;
  const double corner[4][2] = {{-a, -a}, {a, -a}, {a, a}, {-a, a}};
  for (int i = 0; i < 4; ++i)
    {
      xyz[3 * i + 0] = corner[i][0];
      xyz[3 * i + 1] = corner[i][1];
      xyz[3 * i + 2] = p->z;
    }
  return 0;
}

static int plate_velocities(void *user_data, double *xyz)
{
  const plate *p = user_data;
  for (int i = 0; i < 4; ++i)
    {
      xyz[3 * i + 0] = 0.0;
      xyz[3 * i + 1] = 0.0;
      xyz[3 * i + 2] = p->w;
    }
  return 0;
}

static int plate_masses(void *user_data, double *masses)
{
  const plate *p = user_data;
  for (int i = 0; i < 4; ++i)
    masses[i] = p->mass / 4.0; /* lumped: the rigid plate's mass shared by its nodes */
  return 0;
}

static int plate_set_loads(void *user_data, const double *xyz)
{
  plate *p = user_data;
  p->load_z = 0.0;
  for (int i = 0; i < 4; ++i)
    p->load_z += xyz[3 * i + 2]; /* the plate is guided: only the vertical resultant acts */
  return 0;
}

static double plate_stable_step(void *user_data)
{
  const plate *p = user_data;
  const double omega = sqrt(p->stiffness / p->mass);
  const double zeta = p->damping / (2.0 * sqrt(p->stiffness * p->mass));
  return 2.0 / omega * (sqrt(1.0 + zeta * zeta) - zeta);
}

static int plate_advance(void *user_data, double dt)
{
  plate *p = user_data;
  /* M ẅ = F − k z − c w − M g, symplectic Euler */
  const double a = (p->load_z - p->stiffness * p->z - p->damping * p->w) / p->mass - p->gravity;
  p->w += dt * a;
  p->z += dt * p->w;
  return isfinite(p->z) ? 0 : 1;
}

/* ---- the driver ---- */
static int check(demfem_status s, const char *what)
{
  if (s != DEMFEM_OK)
    {
      fprintf(stderr, "c_plugin: %s failed (%d): %s\n", what, (int)s, demfem_last_error());
      exit(2);
    }
  return 0;
}

int main(int argc, char **argv)
{
  double end_time = 1.0;        /* [s] */
  double structure_step = 1e-3; /* Δt_s [s] */
  for (int k = 1; k < argc; ++k)
    {
      if (strcmp(argv[k], "--end-time") == 0 && k + 1 < argc)
        end_time = atof(argv[++k]);
      else if (strcmp(argv[k], "--structure-step") == 0 && k + 1 < argc)
        structure_step = atof(argv[++k]);
      else
        {
          fprintf(stderr, "usage: c_plugin [--end-time T] [--structure-step DT]\n");
          return 2;
        }
    }

  const double g = 9.81;
  plate p = {0.05, 1.0, 1e4, 0.0, g, 0.0, 0.0, 0.0};
  p.damping = 2.0 * 0.3 * sqrt(p.stiffness * p.mass); /* damping ratio 0.3 */
  p.z = -p.mass * g / p.stiffness;                    /* at rest under its own weight */

  demfem_scene *scene = demfem_scene_create();
  if (!scene)
    return 2;
  unsigned int material = 0;
  const double radius = 0.01, density = 2500.0;
  check(demfem_scene_add_material(scene, "glass", 2e8, 0.3, density, &material), "add_material");
  demfem_contact_parameters contact;
  demfem_contact_parameters_default(&contact);
  contact.ndamp = 0.3;
  check(demfem_scene_set_contact(scene, DEMFEM_LINEAR_LSDYNA, &contact), "set_contact");
  const double gravity[3] = {0.0, 0.0, -g};
  check(demfem_scene_set_gravity(scene, gravity), "set_gravity");
  int n = 0;
  for (int i = -1; i <= 1; ++i)
    for (int j = -1; j <= 1; ++j, ++n)
      {
        const double x[3] = {0.03 * i, 0.03 * j, p.z + radius + 0.005};
        check(demfem_scene_add_particle(scene, x, radius, material, NULL, NULL), "add_particle");
      }

  demfem_structure structure = {&p,           plate_n_nodes,   plate_n_faces,
                                plate_faces,  plate_positions, plate_velocities,
                                plate_masses, plate_set_loads, plate_stable_step,
                                plate_advance};
  demfem_coupling_options options;
  demfem_coupling_options_default(&options);
  options.structure_step = structure_step;
  options.surface = contact;
  check(demfem_scene_couple(scene, &structure, &options), "couple");

  double dt_s = 0.0, limit = 0.0;
  unsigned long m = 0;
  check(demfem_scene_step_sizes(scene, &dt_s, &m, &limit), "step_sizes");
  printf("structure step %.3e s (plate's own limit %.3e s, coupled limit %.3e s), %lu DEM "
         "sub-steps of %.3e s\n",
         dt_s, plate_stable_step(&p), limit, m, dt_s / (double)m);

  const unsigned long n_steps = (unsigned long)ceil(end_time / dt_s);
  for (unsigned long s = 0; s < n_steps; ++s)
    {
      check(demfem_scene_advance(scene, 1), "advance");
      if ((s + 1) % (n_steps / 10) == 0)
        printf("t = %.3f s  plate z = %.6e m  w = %+.3e m/s  load on plate %+.5f N\n",
               demfem_scene_time(scene), p.z, p.w, p.load_z);
    }

  const double m_particle = 4.0 / 3.0 * PI * radius * radius * radius * density;
  const double weight = n * m_particle * g;
  const double z_ref = -(p.mass * g + weight) / p.stiffness;
  double load[3];
  check(demfem_scene_surface_load(scene, load), "surface_load");
  demfem_interface_energy e;
  check(demfem_scene_interface_energy(scene, &e), "interface_energy");
  const double z_err = fabs(p.z - z_ref) / (weight / p.stiffness);
  const double load_err = fabs(load[2] + weight) / weight;
  printf("plate z = %.9e m, closed form -(M + N m) g / k = %.9e m: error %.2e of N m g / k\n", p.z,
         z_ref, z_err);
  printf("surface load %.9f N, closed form -N m g = %.9f N: relative error %.2e\n", load[2],
         -weight, load_err);
  printf("interface work on particles %.6e J, on structure %.6e J, difference %.3e J\n",
         e.work_on_particles, e.work_on_structure, e.error);
  demfem_scene_destroy(scene);
  if (z_err > 1e-3 || load_err > 1e-3)
    {
      printf("FAILED: the settled plate does not carry the particles' weight\n");
      return 1;
    }
  printf("OK\n");
  return 0;
}
