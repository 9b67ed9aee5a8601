#pragma once
/// @file
/// Basic numeric types shared by the whole DEM library.

#include <Eigen/Core>
#include <Eigen/Geometry> // cross products

#include <cstdint>

namespace dem
{
  /// A vector in 3-D space [m, m/s, N, ... as the context says].
  using Vec3 = Eigen::Vector3d;

  /// Index of a particle in the (re-sortable) particle store.
  using Index = std::uint32_t;

  /// Stable particle id: survives re-sorting, insertion order by default.
  using ParticleId = std::uint64_t;
} // namespace dem
