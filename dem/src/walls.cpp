#include <dem/core/error.h>
#include <dem/walls/wall_set.h>

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <utility>

namespace dem
{
  namespace
  {
    /// Rotation by angular velocity w over dt (identity for w = 0).
    Eigen::Matrix3d rotation(const Vec3 &w, const double dt)
    {
      const double angle = w.norm() * dt;
      if (angle == 0.0)
        return Eigen::Matrix3d::Identity();
      return Eigen::AngleAxisd(angle, w.normalized()).toRotationMatrix();
    }

    void require_unit(const std::string &what, const Vec3 &v)
    {
      if (!v.allFinite() || std::abs(v.norm() - 1.0) > 1e-9)
        throw InvalidParameter(what, v.norm(), "a unit vector (|n| = 1)");
    }
  } // namespace

  PlaneWall PlaneWall::infinite(const Vec3 &origin, const Vec3 &normal)
  {
    PlaneWall w;
    w.origin = origin;
    w.normal = normal.normalized();
    return w;
  }

  PlaneWall PlaneWall::rectangle(const Vec3 &centre, const Vec3 &u, const Vec3 &v, double a,
                                 double b)
  {
    PlaneWall w;
    w.origin = centre;
    w.u = u.normalized();
    w.v = (v - v.dot(w.u) * w.u).normalized();
    w.normal = w.u.cross(w.v);
    w.bounded = true;
    w.half_extent[0] = a;
    w.half_extent[1] = b;
    return w;
  }

  bool PlaneWall::contact(const Vec3 &x, const double r, WallContact &c) const
  {
    const Vec3 rel = x - origin;
    const double h = rel.dot(normal);
    if (!bounded)
      {
        if (h >= r)
          return false;
        c.normal = normal;
        c.point = x - h * normal;
        c.overlap = r - h;
        c.effective_radius = r;
        return true;
      }
    if (std::abs(h) >= r)
      return false;
    const double s = std::clamp(rel.dot(u), -half_extent[0], half_extent[0]);
    const double t = std::clamp(rel.dot(v), -half_extent[1], half_extent[1]);
    const Vec3 closest = origin + s * u + t * v;
    const Vec3 d = x - closest;
    const double dist2 = d.squaredNorm();
    if (dist2 >= r * r)
      return false;
    const double dist = std::sqrt(dist2);
    c.normal = dist > 1e-14 * r ? Vec3(d / dist) : Vec3(h >= 0.0 ? normal : Vec3(-normal));
    c.point = closest;
    c.overlap = r - dist;
    c.effective_radius = r;
    return true;
  }

  void PlaneWall::advance(const double dt)
  {
    if (!angular_velocity.isZero(0.0))
      {
        const Eigen::Matrix3d q = rotation(angular_velocity, dt);
        origin = pivot + q * (origin - pivot);
        normal = q * normal;
        u = q * u;
        v = q * v;
      }
    origin += dt * velocity;
    pivot += dt * velocity;
  }

  void PlaneWall::validate() const
  {
    require_unit("wall '" + name + "': normal", normal);
    if (bounded)
      {
        require_in_range("wall '" + name + "': half extent a", half_extent[0], 1e-300, 1e300,
                         "a > 0 [m]");
        require_in_range("wall '" + name + "': half extent b", half_extent[1], 1e-300, 1e300,
                         "b > 0 [m]");
      }
    if (servo.held_until_release() && servo.pressure == 0.0 && servo.damping == 0.0 &&
        servo.area == 0.0 && !servo.area_from_planes())
      {
        const std::string ctx = "wall '" + name + "': held until its release, ";
        if (!(servo.release_time >= 0.0))
          throw InvalidParameter(ctx + "release time", servo.release_time, "t >= 0 [s]");
        require_in_range(ctx + "release ramp", servo.release_ramp, 0.0, 1e300, "ramp >= 0 [s]");
        if (!servo.release_velocity.allFinite())
          throw InvalidParameter(ctx + "release velocity", servo.release_velocity.norm(),
                                 "finite [m/s]");
        if (!angular_velocity.isZero(0.0) || !velocity.isZero(0.0))
          throw InvalidParameter(ctx + "with a velocity of its own",
                                 "a held wall rests until its release (velocity 0)");
      }
    else if (servo.mass != 0.0 || servo.pressure != 0.0 || servo.damping != 0.0 ||
             servo.area != 0.0)
      {
        const std::string ctx = "wall '" + name + "': servo ";
        require_in_range(ctx + "mass", servo.mass, 1e-300, 1e300, "M > 0 [kg] (0: no servo)");
        require_in_range(ctx + "pressure", servo.pressure, 0.0, 1e300, "p >= 0 [Pa]");
        require_in_range(ctx + "damping", servo.damping, 0.0, 1e300, "c >= 0 [N s/m]");
        if (!servo.area_from_planes())
          require_in_range(ctx + "area", servo.area, 1e-300, 1e300,
                           "A > 0 [m^2], or four area planes");
        if (!(servo.release_time >= 0.0)) // +inf: never released
          throw InvalidParameter(ctx + "release time", servo.release_time, "t >= 0 [s]");
        require_in_range(ctx + "release ramp", servo.release_ramp, 0.0, 1e300, "ramp >= 0 [s]");
        if (!servo.release_velocity.allFinite())
          throw InvalidParameter(ctx + "release velocity", servo.release_velocity.norm(),
                                 "finite [m/s]");
        if (!angular_velocity.isZero(0.0))
          throw InvalidParameter(ctx + "with an angular velocity",
                                 "a pressure-controlled wall moves along its normal only");
        if (!velocity.allFinite() || (velocity - velocity.dot(normal) * normal).norm() >
                                       1e-12 * std::max(1.0, velocity.norm()))
          throw InvalidParameter(ctx + "velocity", velocity.norm(),
                                 "along the normal (a pressure-controlled wall moves along its "
                                 "normal only)");
      }
  }

  bool CylinderWall::contact(const Vec3 &x, const double r, WallContact &c) const
  {
    const Vec3 rel = x - axis_point;
    const Vec3 radial = rel - rel.dot(axis) * axis;
    const double rho = radial.norm();
    if (rho < 1e-14 * radius)
      return false; // on the axis: no defined normal; only reachable far from the wall
    const Vec3 e_r = radial / rho;
    if (side == Side::inside)
      {
        const double gap = radius - rho;
        if (gap >= r)
          return false;
        c.normal = -e_r;
        c.overlap = r - gap;
        c.effective_radius = radius > r ? r * radius / (radius - r) : r;
      }
    else
      {
        const double gap = rho - radius;
        if (gap >= r)
          return false;
        c.normal = e_r;
        c.overlap = r - gap;
        c.effective_radius = r * radius / (r + radius);
      }
    c.point = axis_point + rel.dot(axis) * axis + radius * e_r;
    return true;
  }

  void CylinderWall::advance(const double dt)
  {
    // spin about its own axis moves the surface material, not the geometry
    const Vec3 w_off_axis = angular_velocity - angular_velocity.dot(axis) * axis;
    if (!w_off_axis.isZero(0.0))
      {
        const Eigen::Matrix3d q = rotation(angular_velocity, dt);
        axis_point = pivot + q * (axis_point - pivot);
        axis = q * axis;
      }
    axis_point += dt * velocity;
    pivot += dt * velocity;
  }

  void CylinderWall::validate() const
  {
    require_unit("wall '" + name + "': axis", axis);
    require_in_range("wall '" + name + "': radius", radius, 1e-300, 1e300, "radius > 0 [m]");
  }

  double WallSet::servo_area(const unsigned int plane) const
  {
    const PlaneServo &s = planes.at(plane).servo;
    if (!s.area_from_planes())
      return s.area;
    const PlaneWall &a = planes.at(s.area_planes[0]), &b = planes.at(s.area_planes[1]);
    const PlaneWall &c = planes.at(s.area_planes[2]), &d = planes.at(s.area_planes[3]);
    return std::abs((a.origin - b.origin).dot(a.normal)) *
           std::abs((c.origin - d.origin).dot(c.normal));
  }

  double WallSet::servo_force(const unsigned int plane) const
  {
    const PlaneWall &w = planes.at(plane);
    // (S1): p A + F·n − c v
    return w.servo.pressure * servo_area(plane) + w.force.dot(w.normal) -
           w.servo.damping * w.velocity.dot(w.normal);
  }

  WallCommon &WallSet::common(const unsigned int w)
  {
    return const_cast<WallCommon &>(std::as_const(*this).common(w));
  }

  const WallCommon &WallSet::common(const unsigned int w) const
  {
    if (w < planes.size())
      return planes[w];
    if (w < planes.size() + cylinders.size())
      return cylinders[w - planes.size()];
    return meshes.at(w - planes.size() - cylinders.size());
  }
} // namespace dem
