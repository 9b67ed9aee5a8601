#pragma once
/// @file
/// `demfem shear CONFIG.prm`: the direct shear test (issue 15, item 5). A square box of the
/// spheres of a scene file (its material card, contact card, the size distribution of its first
/// insertion, its coarse-graining factor), split at the shear plane z = Shear plane into a lower
/// and an upper half, under a loading plate that holds the normal stress σ_n (a servo wall,
/// dem::PlaneServo). Once the specimen is consolidated the lower half moves along x at the
/// shear speed while the upper half is held; the shear force T is what the particles exert on the
/// upper half along x. calibration::measure_shear() reads τ/σ against the displacement: the
/// peak and residual stress ratio with their friction angles, and the dilation; over several
/// normal stresses calibration::fit_mohr_coulomb() gives the bulk friction angle and cohesion of
/// the peak and of the residual strength.
///
/// <h3>The configuration</h3>
/// ```
/// subsection Shear
///   set Output directory   = output/shear   # relative to the working directory
///   set Jobs               = 2              # runs at once
///   set Scene              = material.prm   # relative to this file: the material
///   set Normal stresses    = 1000, 2000, 3000 # sigma_n [Pa], one run each (two or more)
///   set Length             = 0.06           # L [m], x: the shear direction
///   set Depth              = 0.06           # D [m], y
///   set Shear plane        = 0.015          # [m]: the lower half's height
///   set Fill height        = 0.06           # [m]: the loose box the fill starts in
///   set Particles          = 2000           # spheres of the fill, >= 50
///   set Consolidation time = 0.3            # [s]: the lower half starts to move then
///   set Shear speed        = 0.005          # [m/s] of the lower half
///   set Shear displacement = 0.006          # [m] the test runs to, <= Length / 4
///   set Ramp time          = 0.02           # [s]: the speed rises linearly to its value
///   set Servo mass factor  = 0.1            # plate mass M = factor x the specimen's mass
///   set Servo speed        = 0              # [m/s]: c = sigma_n A / speed; 0: 40 x Shear speed
///   set Probe interval     = 50             # steps between rows of the record, >= 1
///   set VTU interval       = 0              # [s] snapshots; 0: the last only
///   set Seeds              = 1              # replicates per normal stress
///   set Residual share     = 0.2            # the last share of the displacement range
///   set Smoothing          = 5              # rows of the running mean of tau/sigma
/// end
/// ```
///
/// <h3>The scene template (shear_scene())</h3>
/// With h = Shear plane, F = Shear displacement + 4 r_max (the flanges' width), and H = Fill
/// height + 2 r_max (the upper half's height), plane walls 1..12:
/// - the lower half, held still until the consolidation time and then moving at the shear speed
///   along +x (PlaneServo::held_until_release, with the ramp): 1 `bottom` (the plane z = 0),
///   rectangles 2 `lower left` (x = 0), 3 `lower right` (x = L), 4 `lower front` (y = 0),
///   5 `lower back` (y = D), each 0 ≤ z ≤ h, and 6 `lower flange`, the lower half's rim on the
///   side it leaves behind: −F ≤ x ≤ 0 at z = h, facing up, on which the upper half's spheres
///   that the gap uncovers rest;
/// - the upper half, fixed: rectangles 7 `upper left`, 8 `upper right`, 9 `upper front`,
///   10 `upper back`, each h ≤ z ≤ h + H, and 11 `upper flange`, L ≤ x ≤ L + F at z = h facing
///   down, which keeps the lower half's spheres that pass under it in;
/// - 12 `plate`: the plane z = Fill height, facing down, a servo wall at σ_n on the constant
///   area L D, mass M = factor × N ρ 4/3 π r_max³ and damping c = σ_n L D / speed.
/// All walls take the coupling card (and material) of the scene file's first wall, or its
/// particle card without one: frictionless walls keep the test to the specimen. Gravity is off
/// (an element test: the stress is σ_n throughout). Probes: one per wall (Kind = wall) and
/// `specimen` (a region probe of all particles). T is the sum over walls 7–12 of the x-load
/// the particles exert, σ = the plate's load / (L D), the displacement that of the lower half.
/// Unless the scene sets them, each run has one thread.

#include <app/scene.h>

#include <calibration/shear.h>

#include <cstddef>
#include <filesystem>
#include <iosfwd>
#include <string>
#include <vector>

namespace app
{
  struct ParticleSnapshot;

  /// The shear template's settings.
  struct ShearSpec
  {
    std::vector<double> normal_stresses = {1e3, 2e3, 3e3}; ///< σ_n [Pa], one run each
    double length = 0.06;                                  ///< L [m], x
    double depth = 0.06;                                   ///< D [m], y
    double shear_plane = 0.015;                            ///< h [m]: the lower half's height
    double fill_height = 0.06;                             ///< the loose fill's box height [m]
    unsigned long particles = 2000;                        ///< spheres of the fill
    double consolidation_time = 0.3;                       ///< [s]: the lower half's release
    double shear_speed = 0.005;                            ///< [m/s]
    double shear_displacement = 0.006;                     ///< [m] to shear to
    double ramp_time = 0.02;            ///< [s] over which the lower half reaches its speed
    double servo_mass_factor = 0.1;     ///< M over the specimen's mass
    double servo_speed = 0.0;           ///< [m/s]; 0: 40 × shear_speed
    unsigned long probe_interval = 50;  ///< steps between rows
    double vtu_interval = 0.0;          ///< [s]; 0: the run's last snapshot only
    calibration::ShearSettings measure; ///< how the record is read
    std::string source = "shear";       ///< the configuration file, for messages
  };

  /**
   * The shear scene at normal stress `normal_stress` (see the file comment): the material
   * scene's materials, contact card, time-step settings, seed and coarse graining, its first
   * insertion's material and size distribution, and the template's walls, fill and probes.
   * Throws InputError (file `spec.source`, naming the entry) for a material scene without an
   * insertion, a box less than four particle diameters wide, or a shear plane that leaves less
   * than two diameters above or below it in the fill.
   */
  Scene shear_scene(const Scene &material, const ShearSpec &spec, double normal_stress);

  /// The record of one run and what it measured.
  struct ShearRun
  {
    double normal_stress = 0.0;                   ///< the target σ_n [Pa]
    std::vector<calibration::ShearSample> record; ///< from the release on
    std::vector<double> time;                     ///< of each row [s]
    std::vector<double> lower_shear_stress;       ///< −(x-load on the lower half)/A [Pa]
    calibration::ShearMeasurement measurement;
    double height_at_release = 0.0; ///< the specimen's height when shearing starts [m]
    double solid_fraction = 0.0;    ///< particle volume over the box's at the release
    double particle_diameter = 0.0; ///< mass-equivalent mean diameter [m]
    double inertial_number = 0.0;   ///< I = (v / 10 d) d sqrt(ρ/σ_n), a shear band of 10 d
    double balance = 0.0; ///< |mean of (τ_upper − τ_lower)/τ| over the residual window
    double stiffness_number = 0.0; ///< κ of contact_stiffness_number() at σ_n and d
    std::size_t outside_box = 0;   ///< spheres outside the box at the end (spheres_outside_box())
  };

  /**
   * The stiffness number κ of the contacts between two spheres of diameter `diameter` of the
   * material of `scene`'s first insertion under the normal stress `normal_stress` [Pa]: how soft
   * the contacts are relative to the load, the mean overlap being of the order of d/κ (Agnolin &
   * Roux 2007). For the linear LS-DYNA law κ = K_n / (σ_n d), K_n of eq. (5) for the pair
   * (dem::contact::normal::LinearLsDyna::pair_parameter() with r₁ = r₂ = d/2: NORMK κ_b d/4 with
   * the bulk modulus κ_b = E/(3(1−2ν)) for NORMK > 0, |NORMK| for NORMK < 0); for Hertz
   * κ = (E* / σ_n)^(2/3) with the pair's effective modulus E* = E/(2(1−ν²)) of
   * dem::make_coefficients() (Agnolin & Roux write Ẽ = E/(1−ν²) = 2E*: their κ is 2^(2/3) times
   * this one). Throws std::runtime_error for a scene without an insertion or whose insertion's
   * material is not one of its materials.
   */
  double contact_stiffness_number(const Scene &scene, double diameter, double normal_stress);

  /**
   * The spheres of `snapshot` whose centre lies outside the shear box of `spec` (see the file
   * comment): neither in the lower half [d, L + d] × [0, D] × [0, h], moved by the lower half's
   * displacement `displacement` = d, nor in the upper half [0, L] × [0, D] × [h, plate_height]
   * under the plate at `plate_height` (the faces included). No sphere leaves a box that holds:
   * the gap the displacement opens behind the lower half is closed by its flange (x < d at z = h),
   * the one ahead by the upper flange (x > L at z = h).
   */
  std::size_t spheres_outside_box(const ParticleSnapshot &snapshot, const ShearSpec &spec,
                                  double displacement, double plate_height);

  /**
   * Reads a finished run of `scene` (made by shear_scene()) from its probe CSVs in `directory`
   * and measures it, from the last row before the release on, with its contacts' stiffness
   * number (contact_stiffness_number() at σ_n and the mean diameter) and the spheres of its last
   * particle snapshot that left the box (spheres_outside_box() with the lower half's
   * displacement and the plate's height of the record's row at the snapshot's time). Warns
   * (ShearMeasurement::warnings) when a sphere left the box, κ < 1e3 (soft contacts: the strength
   * depends on the stiffness), the halves' loads do not balance, σ is not held, the inertial
   * number is above 1e-3 or the shear plane is far from the specimen's middle. Throws
   * std::runtime_error naming the file for a missing or malformed CSV or snapshot or a run that
   * ended before the release, dem::InvalidParameter from measure_shear().
   */
  ShearRun measure_shear_run(const std::filesystem::path &directory, const Scene &scene,
                             const ShearSpec &spec, double normal_stress);

  /**
   * Runs the experiment of `config`: each normal stress (and seed) as `demfem_executable run
   * ...`; `log` gets the progress and what was measured. Writes report.md, shear.csv (the
   * records) and shear.png (τ/σ and the height change against the displacement, and the
   * Mohr–Coulomb lines) to the output directory. Returns 0 when at least two normal stresses
   * were measured, 1 otherwise. Throws InputError for a bad configuration or scene (before any
   * run).
   */
  int shear(const std::filesystem::path &config, const std::filesystem::path &demfem_executable,
            std::ostream &log);
} // namespace app
