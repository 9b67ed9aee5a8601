#pragma once
/// @file
/// Analytic walls: planes (infinite or bounded rectangles) and cylinders (inside or outside).
/// Walls are ordinary contact partners with their own `*DEFINE_DE_TO_SURFACE_COUPLING` parameters.

#include <dem/contact/interaction_parameters.h>
#include <dem/core/types.h>

#include <limits>
#include <string>

namespace dem
{
  /// Where a sphere touches a wall.
  struct WallContact
  {
    Vec3 normal;           ///< unit, from the wall towards the sphere centre
    Vec3 point;            ///< contact point on the wall surface [m]
    double overlap;        ///< r − distance(centre, surface) [m]
    double effective_radius; ///< R* of the sphere against the surface's curvature [m]
  };

  /// What all walls share: coupling parameters, prescribed rigid motion and the reported load.
  struct WallCommon
  {
    std::string name;                 ///< for messages and output
    InteractionParameters coupling;   ///< `*DEFINE_DE_TO_SURFACE_COUPLING` (friction, rolling friction, damping, stiffness)
    int material = -1;                ///< index of the wall material (Hertz); −1: rigid
    Vec3 velocity = Vec3::Zero();     ///< prescribed translation velocity [m/s]
    Vec3 angular_velocity = Vec3::Zero(); ///< prescribed rotation [rad/s] about `pivot`
    Vec3 pivot = Vec3::Zero();        ///< point the rotation is about; moves with `velocity` [m]
    /// Conveyor surface velocity [m/s]: the surface material moves in its own plane while the
    /// geometry stays; only its tangential part acts. Planes and mesh walls (on a mesh wall it
    /// adds to the faces' own motion, MeshWall::velocity_at: a deformable conveyor belt); a
    /// cylinder ignores it (its surface speed is its spin, angular_velocity).
    Vec3 surface_velocity = Vec3::Zero();

    // reported each step
    Vec3 force = Vec3::Zero();   ///< total force the particles exert on the wall [N]
    Vec3 torque = Vec3::Zero();  ///< total torque about `pivot` the particles exert [N m]

    /// Velocity of the wall material at a surface point [m/s].
    Vec3 velocity_at(const Vec3 &point) const
    {
      return velocity + angular_velocity.cross(point - pivot);
    }
  };

  /**
   * Pressure control of a plane wall (a "servo" wall, as in PFC and LIGGGHTS' servo walls): the
   * plane is a rigid body of mass M that moves along its own normal n under
   *
   *     M dv/dt = p A + F·n − c v,                                         (S1)
   *
   * v its normal velocity (positive towards the particles), p the target pressure, A the loaded
   * area, F the force the particles exert on it (WallCommon::force, so F·n ≤ 0 for repulsive
   * contacts) and c a viscous damping. At rest the particles' normal load balances p A. The area
   * is either the constant `area`, or, with all four `area_planes` set, the current cross-section
   * of a box, A = |(o_a − o_b)·n_a| · |(o_c − o_d)·n_c|, from the origins of two pairs of
   * opposite planes (a, b), (c, d) (indices into WallSet::planes): a side wall of a biaxial
   * specimen then holds the stress p while the top wall shortens it. Inactive while mass = 0.
   * From `release_time` on the servo lets go and the wall moves at the prescribed
   * `release_velocity` (a biaxial test's top wall: consolidated at p, then strain-controlled),
   * reached linearly over `release_ramp`: v = release_velocity · min(1, (t − t_r)/ramp), t the
   * time at the start of the step.
   * The stepper integrates (S1) with the particles' velocity Verlet (Stepper); the wall's state
   * is its origin, WallCommon::velocity (= v n) and WallCommon::force, all in the checkpoint.
   *
   * With mass = 0 and a finite `release_time` (pressure, damping and area 0) there is no pressure
   * control: the wall is held at rest until the release and then moves at `release_velocity`,
   * in any direction, after the same ramp (a direct shear box's lower half, which starts to move
   * once the specimen is consolidated).
   */
  struct PlaneServo
  {
    double pressure = 0.0; ///< p [Pa], pushing the wall along its normal, towards the particles
    double mass = 0.0;     ///< M [kg], > 0 to switch the servo on; 0: no servo
    double damping = 0.0;  ///< c [N s/m], ≥ 0, on the wall's normal velocity
    double area = 0.0;     ///< A [m²] when area_planes are not set (area_planes[0] < 0)
    int area_planes[4] = {-1, -1, -1, -1}; ///< planes a, b, c, d of the current cross-section
    /// Simulated time [s] from which the wall follows `release_velocity` instead of (S1).
    double release_time = std::numeric_limits<double>::infinity();
    Vec3 release_velocity = Vec3::Zero(); ///< prescribed velocity after release_time [m/s]
    /// [s] over which the velocity after the release rises linearly from 0 to release_velocity
    /// (a loading machine's start: no stress wave from a jump); 0: at once.
    double release_ramp = 0.0;
    /// True when the wall is pressure-controlled.
    bool active() const { return mass > 0.0; }
    /// True when the wall is held still until release_time and then moves at release_velocity,
    /// without pressure control (mass 0, a finite release time).
    bool held_until_release() const
    {
      return !active() && release_time < std::numeric_limits<double>::infinity();
    }
    /// True when the stepper schedules the wall's motion: pressure control or a held release.
    bool scheduled() const { return active() || held_until_release(); }
    /// True when the area is the current cross-section of the four area_planes.
    bool area_from_planes() const { return area_planes[0] >= 0; }
  };

  /**
   * A plane through `origin` with unit `normal`; particles live on the side the normal points to.
   * Infinite planes push back any sphere whose centre is closer than its radius to the plane,
   * or behind it. A bounded plane is the rectangle origin + s·u + t·v, |s| ≤ half_extent[0],
   * |t| ≤ half_extent[1] (u, v unit, orthogonal to the normal), touched from either side, with
   * its edges and corners as contact points.
   */
  struct PlaneWall : WallCommon
  {
    Vec3 origin = Vec3::Zero();
    Vec3 normal = Vec3::UnitZ();
    bool bounded = false;
    Vec3 u = Vec3::UnitX(), v = Vec3::UnitY();
    double half_extent[2] = {0.0, 0.0};
    /// Pressure control (PlaneServo); while active, `velocity` is the servo's state v n and the
    /// wall takes no prescribed rotation.
    PlaneServo servo;

    /// Infinite plane.
    static PlaneWall infinite(const Vec3 &origin, const Vec3 &normal);
    /// Rectangle centred at `centre`, with edge directions u, v and half extents a, b.
    static PlaneWall rectangle(const Vec3 &centre, const Vec3 &u, const Vec3 &v, double a,
                               double b);

    /// True (and `c` filled) when the sphere overlaps the wall.
    bool contact(const Vec3 &x, const double r, WallContact &c) const;
    /// Moves the plane rigidly by its prescribed motion over dt.
    void advance(const double dt);
    /// Throws InvalidParameter for a degenerate geometry.
    void validate() const;
  };

  /// A cylinder of `radius` around the axis through `axis_point` along unit `axis`; particles are
  /// inside (a drum) or outside (a roller). Its spin about its own axis is `angular_velocity`
  /// with `pivot` on the axis.
  struct CylinderWall : WallCommon
  {
    enum class Side
    {
      inside,
      outside
    };
    Vec3 axis_point = Vec3::Zero();
    Vec3 axis = Vec3::UnitZ();
    double radius = 1.0;
    Side side = Side::inside;

    bool contact(const Vec3 &x, const double r, WallContact &c) const;
    void advance(const double dt);
    void validate() const;
  };

} // namespace dem
