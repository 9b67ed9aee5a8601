#pragma once
/// @file
/// All walls of a scene, grouped by type so that kernels loop over each type without virtual calls.

#include <dem/walls/mesh_wall.h>
#include <dem/walls/walls.h>

#include <vector>

namespace dem
{
  /// Every wall of a scene. Walls are numbered planes first, then cylinders, then meshes.
  struct WallSet
  {
    std::vector<PlaneWall> planes;
    std::vector<CylinderWall> cylinders;
    std::vector<MeshWall> meshes;

    unsigned int n_walls() const
    {
      return static_cast<unsigned int>(planes.size() + cylinders.size() + meshes.size());
    }
    /// The area A of servo plane `plane` (PlaneServo): its constant area, or the current
    /// cross-section |(o_a − o_b)·n_a| · |(o_c − o_d)·n_c| of its four area planes [m²].
    double servo_area(const unsigned int plane) const;
    /// The net normal force on servo plane `plane`, p A + F·n − c v·n of (S1) [N], with its
    /// current pose, velocity and particle load.
    double servo_force(const unsigned int plane) const;
    /// Common part of wall w (planes first, then cylinders, then meshes).
    WallCommon &common(const unsigned int w);
    const WallCommon &common(const unsigned int w) const;
  };
} // namespace dem
