#pragma once
/// @file
/// The user-facing contact parameters: LS-DYNA's `*CONTROL_DISCRETE_ELEMENT` card for particle
/// pairs and `*DEFINE_DE_TO_SURFACE_COUPLING` for walls, plus the Hertz–Mindlin restitution.

namespace dem
{
  /// Which normal force law a scene uses. The rest of the composition follows from the parameters.
  enum class NormalModel
  {
    linear_lsdyna, ///< eq. (5): F_n = K_n d_int, K_n from NORMK, damping eq. (7) from NDAMP/TDAMP
    hertz          ///< Hertz F_n = 4/3 E* √R* d^{3/2}, Mindlin tangential, Tsuji damping from e
  };

  /**
   * Whether the total normal force (spring + dashpot, eqs. 5 and 6) may become attractive while the
   * spheres still overlap but separate quickly.
   *
   * Default: repulsive_only. A contact that pulls two dry spheres together is not physical, and
   * with NDAMP near 1 the tensile dashpot glues spheres (restitution → 0), which users then
   * misread as a property of the material. Both have a closed-form restitution; see
   * restitution_linear().
   */
  enum class NormalForceSign
  {
    repulsive_only, ///< F_n = max(K d + D ḋ, 0): contact ends when the force vanishes
    tensile_allowed ///< F_n = K d + D ḋ until d_int = 0: e = exp(−πζ/√(1−ζ²))
  };

  /**
   * Parameters of one kind of interaction: particle–particle (the `*CONTROL_DISCRETE_ELEMENT`
   * card) or particle–wall (`*DEFINE_DE_TO_SURFACE_COUPLING`). Each law reads the fields it
   * needs; fields of the other law are ignored.
   */
  struct InteractionParameters
  {
    double ndamp = 0.0;   ///< NDAMP [-]: fraction of critical normal damping, eq. (7); 0 ≤ NDAMP ≤ 1
    /// TDAMP [-]: fraction of critical tangential damping, eq. (7); 0 ≤ TDAMP ≤ 1. Hertz–Mindlin:
    /// TDAMP > 0 is the fraction of critical damping of the Mindlin spring k_t = 8G*√(R*d),
    /// D_t = 2·TDAMP·√(m* k_t); TDAMP = 0 gives Tsuji's tangential dashpot γ(e)√(m* k_t) with the
    /// normal γ set by the restitution (the usual Hertz–Mindlin default).
    double tdamp = 0.0;
    double fric = 0.0;    ///< FRIC μ [-]: Coulomb friction, eq. (8); μ ≥ 0
    double fricr = 0.0;   ///< FRICR μ_r [-]: rolling friction, eq. (9); μ_r ≥ 0
    double normk = 0.01;  ///< NORMK [-] (> 0: scale of eq. 5) or [N/m] (< 0: |NORMK| is K_n); ≠ 0
    double sheark = 2.0 / 7.0; ///< SHEARK [-]: K_t = SHEARK·K_n; 0 < SHEARK ≤ 1
    double restitution = 0.5;  ///< e [-] (Hertz–Mindlin only): normal restitution; 0 < e ≤ 1

    /// Throws InvalidParameter naming the parameter (prefixed by `context`, e.g. "wall 2") and its
    /// valid range.
    void validate(const NormalModel model, const char *context) const;
  };

  /**
   * The lever arm of the tangential (friction) force: the distance from a sphere's centre at which
   * the force acts, for its torque and for the velocity of the contact point that moves the spring.
   *
   * Default: radius. Eqs. (8)–(9) and the classic Cundall–Strack form use the radius r, and so do
   * the usual benchmarks (a sphere sliding to rolling reaches v = 5/7 v₀ exactly, the rebound spin
   * of an oblique impact is 5 J_t/(2 m r)). The contact point (r − d/2 for a pair, r − d against a
   * wall) is the geometric centre of the overlap; with a soft contact (d/r of 1 %) it shifts
   * rebound spins by about 1 % at every Δt. Either arm conserves energy (the same arm moves the
   * spring and carries the torque), but only the contact point balances a pair's torques exactly:
   * a_i + a_j = |x_i − x_j| there, while the radius leaves an angular-momentum error of d·|F_t| per
   * pair contact (1.4e-5 of the scale over 5000 steps of a colliding polydisperse cluster,
   * tests/dem/test_conservation.cpp).
   */
  enum class LeverArm
  {
    radius,       ///< a = r_i: eqs. (8)–(9) and Cundall–Strack
    contact_point ///< a = r_i − d/2 for a pair, r − d against a wall
  };

  /**
   * The radius r of eq. (9), M_r = r·FRICR·F_n.
   *
   * Default: particle. Each sphere of a pair feels a torque with its own radius, M_i = r_i·FRICR·F_n
   * (against a wall: the particle's r), as eq. (9) reads and as an LS-DYNA card means its FRICR.
   * For equal spheres the two torques are equal and opposite. For unequal spheres they are not:
   * the pair's angular momentum then changes by (r_j − r_i)·FRICR·F_n per unit time, and the
   * rolling power −(M_i·ω_i + M_j·ω_j) can be negative when both spin the same way (the energy
   * tally books it exactly, whatever its sign).
   *
   * effective: R* = r₁r₂/(r₁+r₂) for both spheres (equal and opposite torques; LIGGGHTS' CDT
   * convention). For equal spheres R* = r/2, so an FRICR taken from such a code is doubled to use it
   * with `particle`, FRICR_particle = FRICR_effective · R* / r_i (= FRICR_effective / 2).
   */
  enum class RollingRadius
  {
    particle, ///< r_i, eq. (9) as the paper writes it
    effective ///< R* = r₁r₂/(r₁+r₂) for both (a wall: r)
  };

  /**
   * Which rolling resistance a scene with FRICR > 0 uses (a scene with FRICR = 0 everywhere has
   * none, and 3 or 6 DOF as its friction needs).
   *
   * Default: constant_torque, eq. (9) as the paper states it. It chatters with amplitude
   * M_r Δt / I once rolling has stopped; epsd holds a sphere at rest with a spring instead
   * (contact/rolling/epsd.h). Both cap the torque at M_r = FRICR·r·|F_n| with the scene's
   * RollingRadius, so a rolling sphere feels the same resistance under either.
   */
  enum class RollingModel
  {
    constant_torque, ///< eq. (9): M_r opposing the rolling rate (rolling::ConstantTorque)
    epsd ///< Ai et al. (2011) type C: a spring k_r = k_t r² capped at M_r, plus a dashpot
  };

  /**
   * The liquid of wet particles: card 2 of `*CONTROL_DISCRETE_ELEMENT` with CAP = 1 (GAMMA,
   * CAPVOL, CAPANG). Every particle–particle and particle–wall contact (planes and cylinders) then
   * carries a pendular liquid bridge, contact/cohesion/capillary.h. The paper names the card but
   * does not define CAPVOL; demfem reads it as the liquid volume of one bridge as a fraction of the
   * volume of the smaller sphere of the pair (of the particle, against a wall):
   * V = CAPVOL · 4/3 π min(r₁, r₂)³.
   */
  struct CapillaryParameters
  {
    bool wet = false;            ///< CAP = 1
    double surface_tension = 0.0; ///< GAMMA γ [N/m]; > 0 when wet
    double volume_fraction = 0.0; ///< CAPVOL [-]; 0 < CAPVOL <= 0.1 when wet (pendular regime)
    double contact_angle = 0.0;   ///< CAPANG θ [deg]; 0 <= θ < 90 when wet

    /// Throws InvalidParameter naming the entry and its valid range (only checked when wet).
    void validate() const;
  };

  /// The scene's choice of law and the particle–particle parameters.
  struct ContactModel
  {
    NormalModel normal = NormalModel::linear_lsdyna;
    NormalForceSign sign = NormalForceSign::repulsive_only;
    LeverArm lever_arm = LeverArm::radius;             ///< of the tangential force
    RollingRadius rolling_radius = RollingRadius::particle; ///< r of eq. (9)
    RollingModel rolling_model = RollingModel::constant_torque; ///< when FRICR > 0
    /// η_r [-]: the EPSD rolling dashpot as a fraction of critical, C_r = η_r·2√(I_r k_r);
    /// 0 ≤ η_r ≤ 1 (only read with RollingModel::epsd). Default 0.3, demfem's choice (the same
    /// fraction as the common NDAMP/TDAMP = 0.3): the amplitude of a rocking sphere falls to
    /// e^{−2πη/√(1−η²)} = 14 % per period of the stiff rolling spring, so a sphere that stopped
    /// rolling is still within a few periods, while the motion stays well underdamped.
    double rolling_damping = 0.3;
    InteractionParameters particle;  ///< particle–particle parameters
    CapillaryParameters capillary;   ///< liquid bridges (dry by default)
  };
} // namespace dem
