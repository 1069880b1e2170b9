#pragma once
// The angle between two directions, as every stage reports its errors and separations.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cmath>

namespace pif {

// Angle between a and b in degrees (need not be unit; atan2 of |a x b| and a.b, so it stays exact
// near 0 and 180 degrees where acos of a dot product loses digits).
inline double AngleDeg(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::atan2(a.cross(b).norm(), a.dot(b)) * (180.0 / 3.14159265358979323846);
}

}  // namespace pif
