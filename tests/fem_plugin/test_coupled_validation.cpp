/// @file
/// Validation of the staggered DEM–FE scheme (coupling::StaggeredScheme with the deal.II
/// ExplicitSolid) against closed forms and independent results:
///   1. a settled bed of spheres on a simply supported plate: the supports carry the bed's weight,
///      and the plate's centre deflection equals the FE solution of the same plate under the
///      equivalent uniform pressure (found by dynamic relaxation);
///   2. the energy balance of the coupled system (DEM tally + solid energies + interface work);
///   3. the stiff-plate limit: a sphere bouncing on a stiff clamped FE plate rebounds as from the
///      rigid dem::PlaneWall, the difference shrinking with the plate's stiffness;
///   4. sliding to rolling on a conveyor belt (surface velocity U): the centre reaches 2U/7 at
///      t = 2U/(7 μ g), on a deformable FE belt and on the rigid plane.
/// Every test prints its measured figures (ctest -V) and its wall-clock time.

#include "solid_fixtures.h"

#include <coupling/staggered_scheme.h>

#include <dem/contact/restitution.h>
#include <dem/system/energy.h>
#include <dem/system/stepper.h>
#include <dem/system/system.h>
#include <dem/walls/mesh_wall.h>

#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <vector>

using namespace fem_plugin;
using fem_plugin::testing::box;
using fem_plugin::testing::uniform_surface_load;

namespace
{
  constexpr double g = 9.81;
  constexpr double pi = std::numbers::pi;

  /// Wall-clock seconds since construction, for the run-time print.
  struct Clock
  {
    std::chrono::steady_clock::time_point start = std::chrono::steady_clock::now();
    double seconds() const
    {
      return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    }
  };

  double sphere_mass(const double r, const double rho)
  {
    return 4.0 / 3.0 * pi * r * r * r * rho;
  }
} // namespace

// ------------------------------------------------------------------------------------------------
// 1. A settled bed on a simply supported plate.
//
// Plate 0.3 m × 0.3 m × 10 mm (E = 1 GPa, ν = 0.3, ρ = 1100 kg/m³, weightless: no body force, so
// the supports carry only the bed), Q2, 8 × 8 × 1 cells, simply supported on two opposite edges:
// u_z = 0 on the end faces x = 0 and x = L (boundaries 0 and 1, free to rotate, as in
// test_static_limits), and u = 0 on the one end face at x = 0, y < L/8 (boundary patch 12), which
// removes the in-plane rigid motions; the edges y = 0 and y = L are free (one-way bending). (A
// strip of the bottom face held in z, one cell wide, also restrains the rotation there: the
// plate then deflects like a clamped one, a fifth of the simply supported deflection.) The bed:
// 10 × 10 glass spheres, r = 14 mm, on a 30 mm lattice that covers the top face [0, L]²
// uniformly (2 mm gaps, so no sphere–sphere contact is needed to hold the layer), set down at
// their static overlap and left to settle: NDAMP = 0.5, FRIC = 0.5 and a little rolling friction
// FRICR = 0.02 against the plate (without it the spheres roll down the sagging plate, whose slope
// reaches 4e-3 at the supports, towards the centre: 0.5 mm in 0.2 s); the plate has
// mass-proportional damping α = 2 ω₁' (M + m)/m, with ω₁' the first bending mode of the plate
// loaded with the bed's mass M (m the plate's), so that the plate's damping, which the bed does
// not feel, still damps the loaded mode about critically (with only α = 2 ω₁' the bed–plate
// mode rang for 0.2 s at a decay rate of 28 1/s). Run for 12/ω₁' = 0.075 s (measured: the
// reactions are within 0.02 % of the weight from 0.04 s on; centre deflection +0.37 % of the
// uniform-pressure solution).
//
// (a) Σ of the supports' reactions = the bed's weight: tolerance 0.5 % (what remains after the
//     settling is the residual acceleration of plate and bed; measured −3e-6).
// (b) The centre deflection (mid-plane support point at (L/2, L/2, h/2)) against the same solid
//     relaxed statically under the bed's weight spread uniformly over the top face
//     (uniform_surface_load, α = 2ω₁ of the bare plate, for 14/ω₁: residual e^{−14}): tolerance
//     3 %. Both sides use the same solid, so this compares the load transfer, not plate theory
//     (printed for orientation only: the FE plate deflects 22 % less than the thin-plate strip
//     5qL⁴/(384D), mostly from the clamped corner patch 12; not part of the check). What
//     differs is the discreteness of the load: 100 point loads on a lattice (pitch 30 mm) that
//     does not match the surface quads (pitch 18.75 mm), mapped by the face shape functions,
//     against the nodal loads of a uniform pressure; for a one-way strip the central deflection
//     under n equal loads at the centres of n equal bays differs from the uniform load's by
//     O(1/n²), a fraction of a per cent for n = 10; the mismatch with the mesh adds a local part
//     of the same order.
// ------------------------------------------------------------------------------------------------
TEST(CoupledValidation, SettledBedOnSimplySupportedPlate)
{
  const Clock clock;
  constexpr double L = 0.3, h = 0.01, E = 1e9, nu = 0.3, rho = 1100.0;
  constexpr unsigned int n_cells = 8;
  constexpr double cell = L / n_cells;
  constexpr double r = 0.014, pitch = 0.03;
  constexpr int n_side = 10;
  const auto supported_plate = [&]() {
    SolidParameters p = box({L, L, h}, {n_cells, n_cells, 1}, 2, E, nu, rho);
    p.boundary_patches = {{12, {-1, -1, -1}, {1e-9, cell, h + 1}}};
    p.dirichlet = {{0, DirichletKind::fixed, {false, false, true}, {}},
                   {1, DirichletKind::fixed, {false, false, true}, {}},
                   {12, DirichletKind::fixed, {true, true, true}, {}}};
    p.coupled_boundaries = {5};
    return p;
  };
  // first bending mode of the one-way strip, simply supported over L: (π/L)² √(D/(ρh))
  const double D = E * h * h * h / (12 * (1 - nu * nu));
  const double omega_1 = pi * pi / (L * L) * std::sqrt(D / (rho * h));

  // --- the bed ---
  dem::System system;
  const dem::Material glass{"glass", 1e8, 0.3, 2500.0};
  system.add_material(glass);
  system.gravity = dem::Vec3(0, 0, -g);
  system.contact.particle.ndamp = 0.5;
  system.contact.particle.tdamp = 0.3;
  system.contact.particle.fric = 0.5;
  system.contact.particle.fricr = 0.02;
  coupling::StaggeredOptions options;
  options.surface.ndamp = 0.5;
  options.surface.tdamp = 0.3;
  options.surface.fric = 0.5;
  options.surface.fricr = 0.02;
  options.structure_step_fraction = 0.9;
  options.surface_name = "simply supported plate";
  const double m = sphere_mass(r, glass.density);
  const double k_wall = options.surface.normk * glass.bulk_modulus() * r; // eq. (5), wall
  double weight = 0.0;
  for (int i = 0; i < n_side; ++i)
    for (int j = 0; j < n_side; ++j)
      {
        const dem::Index k = system.add_particle(
          dem::Vec3(0.5 * pitch + pitch * i, 0.5 * pitch + pitch * j, h + r - m * g / k_wall), r,
          0);
        weight += g * system.particles.mass[k];
      }
  const double bed_mass = weight / g, plate_mass = rho * L * L * h;
  const double omega_loaded = omega_1 * std::sqrt(plate_mass / (plate_mass + bed_mass));

  // --- coupled run ---
  SolidParameters p = supported_plate();
  p.rayleigh_mass = 2.0 * omega_loaded * (plate_mass + bed_mass) / plate_mass;
  ExplicitSolid plate(p, MPI_COMM_SELF);
  dem::StepperOptions dem_options;
  dem_options.n_threads = 1;
  coupling::StaggeredScheme scheme(system, plate, dem_options, options);
  const double end = 12.0 / omega_loaded;
  const auto n_steps = static_cast<unsigned long>(std::ceil(end / scheme.structure_step()));
  const auto reaction = [&plate]() {
    return (plate.reaction(0) + plate.reaction(1) + plate.reaction(12)).z();
  };
  const dem::Vec3 centre(0.5 * L, 0.5 * L, 0.5 * h);
  std::printf("bed of %u spheres (weight %.5f N) on a %.2f m plate, omega_1 %.1f rad/s (bare), "
              "%.1f rad/s (loaded); structure step %.3e s, %lu sub-steps, %lu steps\n",
              unsigned(system.particles.n_particles()), weight, L, omega_1, omega_loaded,
              scheme.structure_step(), scheme.n_substeps(), n_steps);
  for (int q = 1; q <= 4; ++q)
    {
      scheme.advance(q < 4 ? n_steps / 4 : n_steps - 3 * (n_steps / 4));
      std::printf("  t = %.4f s: reactions %.5f N (%+.3f %% of the weight), centre deflection "
                  "%.5e m\n",
                  scheme.time(), reaction(), 100 * (reaction() / weight - 1),
                  -plate.displacement_at(centre).z());
    }
  const double coupled_reaction = reaction();
  const double coupled_deflection = -plate.displacement_at(centre).z();
  const SolidEnergies ce = plate.energies();
  double max_speed = 0.0, max_shift = 0.0;
  for (dem::Index i = 0; i < system.particles.n_particles(); ++i)
    max_speed = std::max(max_speed, system.particles.velocity[i].norm());
  // how far the spheres moved from their lattice sites (slots are re-sorted, so take the
  // nearest site)
  for (dem::Index k = 0; k < system.particles.n_particles(); ++k)
    {
      const dem::Vec3 &x = system.particles.position[k];
      const double sx = pitch * (std::floor(x.x() / pitch) + 0.5);
      const double sy = pitch * (std::floor(x.y() / pitch) + 0.5);
      max_shift = std::max(max_shift, std::hypot(x.x() - sx, x.y() - sy));
    }

  // --- static reference: the same solid under the uniform pressure ---
  SolidParameters q = supported_plate();
  q.rayleigh_mass = 2.0 * omega_1;
  ExplicitSolid reference(q, MPI_COMM_SELF);
  reference.set_node_loads(uniform_surface_load(reference, dem::Vec3(0, 0, -weight)));
  while (reference.time() < 14.0 / omega_1)
    reference.step();
  const double static_deflection = -reference.displacement_at(centre).z();
  const double static_reaction =
    (reference.reaction(0) + reference.reaction(1) + reference.reaction(12)).z();

  std::printf("coupled: reactions %.5f N vs weight %.5f N (%+.3f %%), surface load %.5f N, "
              "centre deflection %.5e m, E_kin/E_strain %.1e, max sphere speed %.2e m/s, max "
              "horizontal shift %.2e m\n",
              coupled_reaction, weight, 100 * (coupled_reaction / weight - 1),
              -scheme.total_average_load().z(), coupled_deflection, ce.kinetic / ce.strain,
              max_speed, max_shift);
  std::printf("static FE under the uniform pressure %.3f Pa: centre deflection %.5e m "
              "(coupled/static - 1 = %+.3f %%), reactions %.5f N; (thin-plate theory, one-way "
              "strip: 5 q L^4/(384 D) = %.5e m)\n",
              weight / (L * L), static_deflection,
              100 * (coupled_deflection / static_deflection - 1), static_reaction,
              5 * weight / (L * L) * L * L * L * L / (384 * D));
  std::printf("run time %.1f s\n", clock.seconds());

  EXPECT_NEAR(coupled_reaction, weight, 5e-3 * weight);
  EXPECT_NEAR(static_reaction, weight, 1e-4 * weight);
  EXPECT_NEAR(coupled_deflection, static_deflection, 0.03 * static_deflection);
}

// ------------------------------------------------------------------------------------------------
// 2. Energy balance of the coupled system.
//
// Four glass spheres (r = 10 mm) hit a clamped plate (0.2 m × 0.2 m × 10 mm, E = 1 GPa, Q1
// 8 × 8 × 2, Rayleigh α = 50 1/s) at 1 m/s (plus a small tangential velocity) under gravity; the
// contact (K = 1e5 N/m, NDAMP = 0.3, TDAMP = 0.2, FRIC = 0.3) is stiff enough against the plate
// (local stiffness ~4e5 N/m, first mode 2.6e3 rad/s against a 1 ms contact) that a good part of
// the energy goes into the plate (measured: up to 22 % of the impact energy as plate kinetic +
// strain energy). Bookkeeping, without double counting:
//   particles (energy.h): E_p = KE + PE + E_c + D_dem, and E_p − W_mesh is constant up to the
//                    integration error, W_mesh = EnergyTally::mesh_wall_work the work of the
//                    moving faces on the particles (booked with the node velocities v^n the
//                    scheme gives the mesh wall);
//   solid:           E_s = kinetic + strain + damping − body − prescribed work, and E_s − W_ext
//                    is constant, W_ext = SolidEnergies::external_work = Σ L̄·Δu, the work of the
//                    interface loads on the structure (= InterfaceEnergy::work_on_structure);
//   interface:       InterfaceEnergy::work_on_particles is the scheme's own sum of W_mesh (equal
//                    to the tally to round-off), and error() = W_mesh + W_ext.
// The coupled system is closed: E_p + E_s is checked every structure step, to 1 % of the impact
// energy (the initial KE) over the whole run. It is not conserved exactly: the staggered scheme
// is first order in Δt_s, and the second run at Δt_s/2 shows the drift halving.
// Measured (Δt_s = 4.2e-6 s, one DEM sub-step): coupled drift 2.7e-3 of the impact energy, the
// solid's own balance 2e-4, the particles' own balance 2.9e-3, and InterfaceEnergy::error() only
// −1.5e-4. Most of the interface's energy error thus shows up in the particles' balance, not in
// error(): the DEM's sub-step that evaluates at t^{n+1} sees the surface at x^n + Δt_s v^n but
// books its power with v^n, which lags the velocity of the node sequence it actually sees
// (x^n + Δt_s v^n, then x^{n+1} + Δt_s v^{n+1}, ...) by ≈ Δt_s a; error() only counts the jump
// x^{n+1} − (x^n + Δt_s v^n) = ½ Δt_s² a. With NDAMP = 0 (not run here) the particles' residual
// is −2 error() and the coupled drift −error(): error() has the opposite sign of the energy the
// interface created. With 5 or 17 DEM sub-steps per structure step the particles' residual falls
// to 1.7e-3 and 1.5e-3 (part of it goes with Δt_d, part with Δt_s). Also printed: W_disp, the
// work on the particles booked from the node positions the DEM saw (trapezoidal in the loads);
// it differs from W_mesh by about −2 error(), and the particles' residual against it (2.6e-3)
// is mostly the normal dashpot's, which reads the same lagging wall velocity.
// ------------------------------------------------------------------------------------------------
namespace
{
  struct EnergyRun
  {
    double structure_step = 0.0, scale = 0.0;
    double worst_drift = 0.0;        ///< largest |E_p + E_s − (E_p + E_s)(0)| [J]
    double final_drift = 0.0;        ///< the same at the end [J]
    double particle_residual = 0.0;  ///< (E_p − W_mesh) − its initial value [J]
    double solid_residual = 0.0;     ///< (E_s − W_ext) − its initial value [J]
    double max_solid = 0.0;          ///< largest kinetic + strain energy of the plate [J]
    double w_mesh = 0.0, w_particles = 0.0, w_structure = 0.0, w_external = 0.0;
    double interface_error = 0.0;
    /// −Σ ½(L^k + L^{k+1})·(p^{k+1} − p^k): the work on the particles booked with the node
    /// positions p^k the DEM actually saw (one sub-step per structure step) [J]
    double w_displacement = 0.0;
  };

  EnergyRun energy_run(const double structure_step_fraction)
  {
    constexpr double L = 0.2, h = 0.01, r = 0.01, v0 = 1.0;
    dem::System system;
    const dem::Material glass{"glass", 1e8, 0.3, 2500.0};
    system.add_material(glass);
    system.gravity = dem::Vec3(0, 0, -g);
    system.contact.particle.normk = -1e5;
    system.contact.particle.ndamp = 0.3;
    for (const auto &[x, y] :
         {std::pair{0.07, 0.07}, {0.13, 0.075}, {0.1, 0.13}, {0.063, 0.137}})
      system.add_particle(dem::Vec3(x, y, h + r + 2e-4), r, 0, dem::Vec3(0.05, -0.03, -v0));

    SolidParameters p = box({L, L, h}, {8, 8, 2}, 1, 1e9, 0.3, 1100.0);
    p.dirichlet = {{0, DirichletKind::fixed, {true, true, true}, {}},
                   {1, DirichletKind::fixed, {true, true, true}, {}},
                   {2, DirichletKind::fixed, {true, true, true}, {}},
                   {3, DirichletKind::fixed, {true, true, true}, {}}};
    p.coupled_boundaries = {5};
    p.rayleigh_mass = 50.0;
    ExplicitSolid plate(p, MPI_COMM_SELF);

    coupling::StaggeredOptions options;
    options.surface.normk = -1e5;
    options.surface.ndamp = 0.3;
    options.surface.tdamp = 0.2;
    options.surface.fric = 0.3;
    options.structure_step_fraction = structure_step_fraction;
    dem::StepperOptions dem_options;
    dem_options.n_threads = 1;
    dem_options.energy = dem::EnergyTracking::on;
    coupling::StaggeredScheme scheme(system, plate, dem_options, options);

    struct Terms
    {
      dem::EnergyBalance dem;
      SolidEnergies solid;
      double particles() const
      {
        return dem.kinetic + dem.potential + dem.elastic + dem.dissipated;
      }
      double structure() const
      {
        return solid.kinetic + solid.strain + solid.initial_stress_work +
               solid.damping_dissipation - solid.body_force_work - solid.prescribed_work;
      }
      double total() const { return particles() + structure(); }
    };
    const auto terms = [&]() {
      return Terms{dem::energy_balance(system, scheme.stepper()), plate.energies()};
    };
    const Terms t0 = terms();
    EnergyRun run;
    run.structure_step = scheme.structure_step();
    run.scale = t0.dem.kinetic; // the impact energy (PE over the 0.2 mm gap adds 0.2 %)
    const double end = 0.012;   // impact at 0.2 ms, contact ~1 ms, then flight
    const dem::MeshWall &wall = scheme.surface();
    std::vector<dem::Vec3> p_last = wall.node_position, l_last = wall.node_load;
    while (scheme.time() < end)
      {
        scheme.advance(1);
        for (std::size_t i = 0; i < p_last.size(); ++i)
          {
            run.w_displacement -=
              0.5 * (l_last[i] + wall.node_load[i]).dot(wall.node_position[i] - p_last[i]);
            p_last[i] = wall.node_position[i];
            l_last[i] = wall.node_load[i];
          }
        const Terms t = terms();
        run.max_solid = std::max(run.max_solid, t.solid.kinetic + t.solid.strain);
        run.worst_drift = std::max(run.worst_drift, std::abs(t.total() - t0.total()));
      }
    const Terms t1 = terms();
    const coupling::InterfaceEnergy &ie = scheme.energy();
    const dem::EnergyTally &tally = scheme.stepper().energy_tally();
    run.final_drift = t1.total() - t0.total();
    run.particle_residual = t1.dem.total() - t0.dem.total();
    run.solid_residual = t1.solid.balance() - t0.solid.balance();
    run.w_mesh = tally.mesh_wall_work;
    run.w_particles = ie.work_on_particles;
    run.w_structure = ie.work_on_structure;
    run.w_external = t1.solid.external_work;
    run.interface_error = ie.error();
    std::printf("structure step %.3e s (%lu sub-steps, %lu steps); impact energy %.6e J\n",
                scheme.structure_step(), scheme.n_substeps(), scheme.n_steps(), run.scale);
    std::printf("  particles: KE %.6e, PE change %+.6e, contact elastic %.3e, dissipated %.6e "
                "(normal %.3e, tangential %.3e, friction %.3e) J\n",
                t1.dem.kinetic, t1.dem.potential - t0.dem.potential, t1.dem.elastic,
                t1.dem.dissipated, tally.normal_damping, tally.tangential_damping,
                tally.friction);
    std::printf("  solid: kinetic %.6e, strain %.6e, damping %.6e J (largest kinetic + strain "
                "%.6e J = %.1f %% of the impact energy); external work %.6e J\n",
                t1.solid.kinetic, t1.solid.strain, t1.solid.damping_dissipation, run.max_solid,
                100 * run.max_solid / run.scale, t1.solid.external_work);
    std::printf("  works: W_mesh (tally) %.6e J, scheme's work on particles %.6e J, on structure "
                "%.6e J; InterfaceEnergy::error() %.3e J = %.3e of the impact energy\n",
                run.w_mesh, run.w_particles, run.w_structure, run.interface_error,
                run.interface_error / run.scale);
    std::printf("  residuals / impact energy: particles (E_p - W_mesh) %.3e, solid (E_s - W_ext) "
                "%.3e; coupled E_p + E_s: %.3e at the end, largest %.3e\n",
                run.particle_residual / run.scale, run.solid_residual / run.scale,
                run.final_drift / run.scale, run.worst_drift / run.scale);
    std::printf("  with the work booked from the surface positions the DEM saw, W_disp %.6e J: "
                "particles (E_p - W_disp) %.3e, interface W_disp + W_ext %.3e of the impact "
                "energy\n",
                run.w_displacement,
                (t1.particles() - t0.particles() - run.w_displacement) / run.scale,
                (run.w_displacement + run.w_external) / run.scale);
    return run;
  }
} // namespace

TEST(CoupledValidation, EnergyBalanceOfSpheresHittingAPlate)
{
  const Clock clock;
  const EnergyRun coarse = energy_run(0.9), fine = energy_run(0.45);
  std::printf("coupled drift ratio (dt_s/2 : dt_s) %.3f (first order: 0.5); run time %.1f s\n",
              fine.worst_drift / coarse.worst_drift, clock.seconds());
  for (const EnergyRun *r : {&coarse, &fine})
    {
      EXPECT_GT(r->max_solid, 0.05 * r->scale); // the plate took a real share of the energy
      EXPECT_LT(r->worst_drift, 0.01 * r->scale); // the coupled total: 1 % of the impact energy
      // the solid closes its own balance (central differences, second order): 0.1 %
      EXPECT_LT(std::abs(r->solid_residual), 1e-3 * r->scale);
      // the scheme's work on the particles is the DEM tally's W_mesh, and the solid's external
      // work the scheme's work on the structure (the same sums, booked twice)
      EXPECT_NEAR(r->w_particles, r->w_mesh, 1e-9 * r->scale);
      EXPECT_NEAR(r->w_external, r->w_structure, 1e-9 * r->scale);
    }
  // first order in Δt_s (measured ratio 0.49): below 0.6
  EXPECT_LT(fine.worst_drift, 0.6 * coarse.worst_drift);
}

// ------------------------------------------------------------------------------------------------
// 3. The stiff-plate limit.
//
// A glass sphere (r = 10 mm, m = 10.5 g) hits the centre of a clamped plate (0.1 m × 0.1 m ×
// 20 mm, ρ = 2700, ν = 0.3, Q1 8 × 8 × 2, undamped) at 1 m/s, no gravity, contact K = 1e5 N/m,
// NDAMP = 0.2, no friction. The same sphere on an infinite dem::PlaneWall at the plate's top face,
// same coupling and the same DEM step (Δt_s = Δt_d = 5e-7 s, 1800 steps per contact), is the
// rigid reference; that one agrees with the closed forms restitution_linear /
// contact_duration_linear. The plate's stiffness under the sphere (of order 0.01 E N/m for this
// plate) is ~100 K at E = 1 GPa and ~1000 K at E = 10 GPa: the plate adds its compliance in
// series (duration longer by ≈ ½ K/k, and the dashpot, in series with the plate's compliance,
// dissipates less: a higher rebound) and takes a little energy into vibration. Three plates,
// E = 1, 10 and 100 GPa. Tolerances: restitution and duration within 2 % of the rigid wall at
// 1 GPa and 1 % at 10 and 100 GPa, and both differences shrinking as E grows (measured: e
// +1.4 %, +0.14 %, −0.014 %; duration +0.87 %, +0.31 %, −0.012 %; the duration converges more
// slowly than 1/E at 10 GPa, where the plate's own inertia under the sphere still matters). The contact starts at gap/v0
// exactly (the plate is at rest until touched) and its end is interpolated linearly to the zero
// of the force, so the duration is resolved to well under a step (0.05 %).
// ------------------------------------------------------------------------------------------------
namespace
{
  constexpr double impact_r = 0.01, impact_v = 1.0, impact_gap = 1e-4, impact_k = 1e5,
                   impact_ndamp = 0.2, impact_dt = 5e-7, impact_h = 0.02;

  struct Bounce
  {
    double restitution = 0.0;
    double duration = 0.0;
  };

  dem::InteractionParameters impact_surface()
  {
    dem::InteractionParameters s;
    s.normk = -impact_k;
    s.ndamp = impact_ndamp;
    return s;
  }

  dem::System impact_scene()
  {
    dem::System s;
    s.add_material({"glass", 1e8, 0.3, 2500.0});
    s.add_particle(dem::Vec3(0.05, 0.05, impact_h + impact_r + impact_gap), impact_r, 0,
                   dem::Vec3(0, 0, -impact_v));
    return s;
  }

  /// Steps `step` until the force `force_z` has been on and then off for 50 steps; the contact
  /// ends at the zero of the linear extrapolation of the last two positive forces.
  template <class Step, class Force>
  Bounce bounce(dem::System &s, Step step, Force force_z, const double dt)
  {
    double previous = 0.0, last = 0.0, t_last = 0.0;
    bool touched = false;
    unsigned long after = 0;
    while (after < 50)
      {
        step();
        const double f = std::abs(force_z());
        if (f > 0.0)
          {
            touched = true;
            previous = last;
            last = f;
            t_last = s.time;
          }
        else if (touched)
          ++after;
        if (s.time > 0.01)
          break;
      }
    double t_end = t_last;
    if (previous > last)
      t_end += std::min(1.0, last / (previous - last)) * dt;
    return {s.particles.velocity[0].z() / impact_v, t_end - impact_gap / impact_v};
  }

  Bounce plate_bounce(const double E)
  {
    dem::System s = impact_scene();
    SolidParameters p = box({0.1, 0.1, impact_h}, {8, 8, 2}, 1, E, 0.3, 2700.0);
    p.dirichlet = {{0, DirichletKind::fixed, {true, true, true}, {}},
                   {1, DirichletKind::fixed, {true, true, true}, {}},
                   {2, DirichletKind::fixed, {true, true, true}, {}},
                   {3, DirichletKind::fixed, {true, true, true}, {}}};
    p.coupled_boundaries = {5};
    ExplicitSolid plate(p, MPI_COMM_SELF);
    coupling::StaggeredOptions options;
    options.surface = impact_surface();
    options.structure_step = impact_dt;
    dem::StepperOptions o;
    o.time_step = impact_dt;
    o.n_threads = 1;
    coupling::StaggeredScheme scheme(s, plate, o, options);
    EXPECT_EQ(scheme.n_substeps(), 1u);
    return bounce(
      s, [&scheme]() { scheme.advance(1); }, [&scheme]() { return scheme.surface().force.z(); },
      impact_dt);
  }

  Bounce rigid_bounce()
  {
    dem::System s = impact_scene();
    dem::PlaneWall wall = dem::PlaneWall::infinite(dem::Vec3(0, 0, impact_h), dem::Vec3::UnitZ());
    wall.name = "rigid plate";
    wall.coupling = impact_surface();
    s.walls.planes.push_back(wall);
    dem::StepperOptions o;
    o.time_step = impact_dt;
    o.n_threads = 1;
    auto stepper = dem::make_stepper(s, o);
    return bounce(
      s, [&stepper]() { stepper->step(1); }, [&s]() { return s.walls.planes[0].force.z(); },
      impact_dt);
  }
} // namespace

TEST(CoupledValidation, StiffPlateReproducesRigidWallBounce)
{
  const Clock clock;
  const double m = sphere_mass(impact_r, 2500.0);
  const double e_closed =
    dem::restitution_linear(impact_ndamp, dem::NormalForceSign::repulsive_only);
  const double t_closed = dem::contact_duration_linear(impact_k, m, impact_ndamp,
                                                       dem::NormalForceSign::repulsive_only);
  const Bounce rigid = rigid_bounce();
  std::printf("rigid plane: e = %.6f (closed form %.6f, %+.2e), duration %.6e s (closed form "
              "%.6e s, %+.2e)\n",
              rigid.restitution, e_closed, rigid.restitution / e_closed - 1, rigid.duration,
              t_closed, rigid.duration / t_closed - 1);
  EXPECT_NEAR(rigid.restitution, e_closed, 1e-3 * e_closed);
  EXPECT_NEAR(rigid.duration, t_closed, 1e-3 * t_closed);

  double previous_e = 1.0, previous_t = 1.0;
  for (const double E : {1e9, 1e10, 1e11})
    {
      const Bounce b = plate_bounce(E);
      const double de = b.restitution / rigid.restitution - 1;
      const double dt = b.duration / rigid.duration - 1;
      std::printf("FE plate E = %.0e Pa: e = %.6f (vs rigid %+.3f %%), duration %.6e s (vs rigid "
                  "%+.3f %%)\n",
                  E, b.restitution, 100 * de, b.duration, 100 * dt);
      const double tolerance = E < 5e9 ? 0.02 : 0.01;
      EXPECT_LT(std::abs(de), tolerance);
      EXPECT_LT(std::abs(dt), tolerance);
      EXPECT_LT(std::abs(de), previous_e);
      EXPECT_LT(std::abs(dt), previous_t);
      previous_e = std::abs(de);
      previous_t = std::abs(dt);
    }
  std::printf("run time %.1f s\n", clock.seconds());
}

// ------------------------------------------------------------------------------------------------
// 4. Sliding to rolling on a conveyor belt.
//
// A glass sphere (r = 10 mm) set at rest, at its static overlap (K = 1e5 N/m: δ = m g/K = 1e-4 r),
// on a belt whose surface moves at U = 0.5 m/s along x, FRIC μ = 0.4, no rolling friction
// (NDAMP = 0.5, TDAMP = 0.3). Friction μ m g accelerates the centre and spins it backwards until
// the contact point moves with the belt; angular momentum about the contact point is conserved,
// so then v = 2U/7, ω_y = −5U/(7r), after t = 2U/(7 μ g) (see tests/dem/test_walls.cpp).
// Deformable belt: an FE strip 0.1 × 0.04 × 0.01 m (E = 1 GPa, ρ = 1100, Q1 20 × 8 × 2, α = 100
// 1/s), fully supported underneath (bottom face fixed), its top face coupled with
// MeshWall::surface_velocity = (U, 0, 0). Rigid belt: an infinite dem::PlaneWall with the same
// surface velocity, the same coupling and the same DEM step.
// The slip s = U − (v_x − a ω_y), a = z − h the lever arm, falls linearly while sliding; the time
// it vanishes is extrapolated from its crossings of U/2 and U/10 (each interpolated between
// steps). Tolerances 1 % for both the time and the final centre speed (after 3 × the sliding
// time); the rigid runs in tests/dem measure 1e-3, the lever arm a = r − δ alone giving +1.5e-4.
// Measured: time +0.021 % (FE belt) and +0.015 % (plane), final speed +0.014 % and +0.015 %.
// ------------------------------------------------------------------------------------------------
namespace
{
  constexpr double belt_U = 0.5, belt_mu = 0.4, belt_r = 0.01, belt_k = 1e5, belt_h = 0.01;

  struct BeltResult
  {
    double t_stick = 0.0;       ///< extrapolated zero of the slip [s]
    double t_first_below = 0.0; ///< first time slip < 1e-3 U [s]
    double v = 0.0, w = 0.0;    ///< final centre speed and spin
    double dt = 0.0;
  };

  dem::InteractionParameters belt_surface()
  {
    dem::InteractionParameters s;
    s.normk = -belt_k;
    s.ndamp = 0.5;
    s.tdamp = 0.3;
    s.fric = belt_mu;
    return s;
  }

  dem::System belt_scene()
  {
    dem::System s;
    s.add_material({"glass", 1e8, 0.3, 2500.0});
    s.gravity = dem::Vec3(0, 0, -g);
    s.contact.particle = belt_surface();
    const double m = sphere_mass(belt_r, 2500.0);
    s.add_particle(dem::Vec3(0.03, 0.02, belt_h + belt_r - m * g / belt_k), belt_r, 0);
    return s;
  }

  template <class Step>
  BeltResult belt_run(dem::System &s, Step step, const double dt)
  {
    const double t_slide = 2.0 * belt_U / (7.0 * belt_mu * g);
    BeltResult r;
    r.dt = dt;
    double previous_slip = belt_U, previous_t = s.time, t_half = -1.0, t_tenth = -1.0;
    const auto crossing = [&](const double slip, const double level) {
      return previous_t + (previous_slip - level) / (previous_slip - slip) * (s.time - previous_t);
    };
    while (s.time < 3.0 * t_slide)
      {
        step();
        const dem::ParticleStore &p = s.particles;
        const double a = p.position[0].z() - belt_h;
        const double slip = belt_U - (p.velocity[0].x() - a * p.angular_velocity[0].y());
        if (t_half < 0.0 && slip <= 0.5 * belt_U)
          t_half = crossing(slip, 0.5 * belt_U);
        if (t_tenth < 0.0 && slip <= 0.1 * belt_U)
          t_tenth = crossing(slip, 0.1 * belt_U);
        if (r.t_first_below == 0.0 && slip < 1e-3 * belt_U)
          r.t_first_below = s.time;
        previous_slip = slip;
        previous_t = s.time;
      }
    r.t_stick = t_tenth + (t_tenth - t_half) * 0.1 / 0.4;
    r.v = s.particles.velocity[0].x();
    r.w = s.particles.angular_velocity[0].y();
    return r;
  }
} // namespace

TEST(CoupledValidation, SphereOnBeltGoesFromSlidingToRollingAtTwoSeventhsU)
{
  const Clock clock;
  const double t_slide = 2.0 * belt_U / (7.0 * belt_mu * g), v_roll = 2.0 / 7.0 * belt_U;

  // deformable belt
  BeltResult deformable;
  {
    dem::System s = belt_scene();
    SolidParameters p = box({0.1, 0.04, belt_h}, {20, 8, 2}, 1, 1e9, 0.3, 1100.0);
    p.dirichlet = {{4, DirichletKind::fixed, {true, true, true}, {}}};
    p.coupled_boundaries = {5};
    p.rayleigh_mass = 100.0;
    ExplicitSolid belt(p, MPI_COMM_SELF);
    coupling::StaggeredOptions options;
    options.surface = belt_surface();
    options.structure_step_fraction = 0.9;
    options.surface_name = "FE belt";
    dem::StepperOptions o;
    o.n_threads = 1;
    coupling::StaggeredScheme scheme(s, belt, o, options);
    scheme.surface().surface_velocity = dem::Vec3(belt_U, 0, 0);
    deformable = belt_run(s, [&scheme]() { scheme.advance(1); }, scheme.substep());
    std::printf("FE belt: structure step %.3e s, %lu sub-steps; surface load at the end (%.3e, "
                "%.3e, %.3e) N (weight %.3e N)\n",
                scheme.structure_step(), scheme.n_substeps(), scheme.total_average_load().x(),
                scheme.total_average_load().y(), scheme.total_average_load().z(),
                s.particles.mass[0] * g);
  }
  // rigid belt, same step
  BeltResult rigid;
  {
    dem::System s = belt_scene();
    dem::PlaneWall floor = dem::PlaneWall::infinite(dem::Vec3(0, 0, belt_h), dem::Vec3::UnitZ());
    floor.name = "rigid belt";
    floor.coupling = belt_surface();
    floor.surface_velocity = dem::Vec3(belt_U, 0, 0);
    s.walls.planes.push_back(floor);
    dem::StepperOptions o;
    o.time_step = deformable.dt;
    o.n_threads = 1;
    auto stepper = dem::make_stepper(s, o);
    rigid = belt_run(s, [&stepper]() { stepper->step(1); }, deformable.dt);
  }
  for (const auto &[name, r] : {std::pair{"FE belt   ", deformable}, {"rigid belt", rigid}})
    {
      std::printf("%s (dt %.3e s): slip vanishes at %.6f s (extrapolated; first below 1e-3 U at "
                  "%.6f s), 2U/(7 mu g) = %.6f s (%+.3f %%); final v %.6f m/s vs 2U/7 = %.6f "
                  "(%+.3f %%), w r/U = %.6f (-5/7 = %.6f)\n",
                  name, r.dt, r.t_stick, r.t_first_below, t_slide, 100 * (r.t_stick / t_slide - 1),
                  r.v, v_roll, 100 * (r.v / v_roll - 1), r.w * belt_r / belt_U, -5.0 / 7.0);
      EXPECT_NEAR(r.t_stick, t_slide, 0.01 * t_slide) << name;
      EXPECT_NEAR(r.v, v_roll, 0.01 * v_roll) << name;
    }
  std::printf("run time %.1f s\n", clock.seconds());
}
