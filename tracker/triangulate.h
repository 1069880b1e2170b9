#pragma once
// Least-squares intersection of rays (the closest point to several lines), as in Relight's
// Dome::fromSpheres, plus the conditioning and residuals that Relight does not report.

#include <Eigen/Core>
#include <vector>

namespace pif {

// A ray: an origin and a direction (need not be unit), camera frame, metres.
struct Ray3 {
  Eigen::Vector3d origin = Eigen::Vector3d::Zero();
  Eigen::Vector3d dir = Eigen::Vector3d::UnitZ();
};

// The result of IntersectRays.
struct RayIntersection {
  bool ok = false;  // false: fewer than 2 rays, or (nearly) parallel/collinear rays
  Eigen::Vector3d point = Eigen::Vector3d::Zero();  // minimises the sum of squared distances
  double min_eigen = 0;     // smallest eigenvalue of sum(I - u u^T) (0: parallel rays)
  double rms_distance = 0;  // RMS distance of the point to the lines, metres
  double min_ray_t = 0;     // smallest signed distance along a ray to the point's foot, metres
};

// Closest point to the lines: sum_i (I - u_i u_i^T) x = sum_i (I - u_i u_i^T) o_i, with weights
// (one per ray, empty for all 1). `min_eigen` below `min_eigen_ok` makes ok false (the position is
// not determined along some axis; a directional light is the right model then).
RayIntersection IntersectRays(const std::vector<Ray3>& rays,
                              const std::vector<double>& weights = {}, double min_eigen_ok = 1e-6);

}  // namespace pif
