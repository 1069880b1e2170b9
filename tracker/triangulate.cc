#include "tracker/triangulate.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <limits>

namespace pif {

RayIntersection IntersectRays(const std::vector<Ray3>& rays, const std::vector<double>& weights,
                              double min_eigen_ok) {
  RayIntersection r;
  if (rays.size() < 2) return r;
  Eigen::Matrix3d a = Eigen::Matrix3d::Zero();
  Eigen::Vector3d b = Eigen::Vector3d::Zero();
  double w_sum = 0;
  for (size_t i = 0; i < rays.size(); ++i) {
    const double w = weights.empty() ? 1.0 : weights[i];
    const Eigen::Vector3d u = rays[i].dir.normalized();
    const Eigen::Matrix3d p = Eigen::Matrix3d::Identity() - u * u.transpose();
    a += w * p;
    b += w * p * rays[i].origin;
    w_sum += w;
  }
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(a / w_sum);
  r.min_eigen = eig.eigenvalues()(0);
  if (!(r.min_eigen >= min_eigen_ok)) return r;
  r.point = a.ldlt().solve(b);
  double sq = 0;
  r.min_ray_t = std::numeric_limits<double>::infinity();
  for (const Ray3& ray : rays) {
    const Eigen::Vector3d u = ray.dir.normalized();
    const Eigen::Vector3d d = r.point - ray.origin;
    const double t = d.dot(u);
    sq += (d - t * u).squaredNorm();
    r.min_ray_t = std::min(r.min_ray_t, t);
  }
  r.rms_distance = std::sqrt(sq / rays.size());
  r.ok = true;
  return r;
}

}  // namespace pif
