#include "calibration/board/table_plane.h"

#include <Eigen/Dense>
#include <cmath>
#include <numbers>
#include <stdexcept>

namespace pif {

namespace {

// Total-least-squares plane through points; the normal faces the camera (origin). nullopt when
// the points are (nearly) collinear.
std::optional<Plane> FitPlaneToPoints(const std::vector<Eigen::Vector3d>& points) {
  constexpr double kCollinearRatio = 1e-9;  // smallest/middle singular value of a degenerate set
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (const auto& p : points) mean += p;
  mean /= static_cast<double>(points.size());
  Eigen::Matrix3d scatter = Eigen::Matrix3d::Zero();
  for (const auto& p : points) scatter += (p - mean) * (p - mean).transpose();
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(scatter);
  if (!(eig.eigenvalues()(1) > kCollinearRatio * eig.eigenvalues()(2))) return std::nullopt;
  Plane plane;
  plane.normal_in_cam = eig.eigenvectors().col(0);
  if (plane.normal_in_cam.dot(mean) > 0) plane.normal_in_cam = -plane.normal_in_cam;
  plane.distance = -plane.normal_in_cam.dot(mean);
  return plane;
}

}  // namespace

std::optional<Plane> FitPlaneToSpheres(const std::vector<Eigen::Vector3d>& centers_in_cam,
                                       const std::vector<double>& radii) {
  constexpr int kIterations = 20;  // the contact points move by O(r * angle change): fast
  if (centers_in_cam.size() < 3 || radii.size() != centers_in_cam.size()) return std::nullopt;
  std::optional<Plane> plane = FitPlaneToPoints(centers_in_cam);
  for (int it = 0; it < kIterations && plane; ++it) {
    std::vector<Eigen::Vector3d> contacts;
    for (size_t i = 0; i < centers_in_cam.size(); ++i) {
      contacts.push_back(centers_in_cam[i] - radii[i] * plane->normal_in_cam);
    }
    plane = FitPlaneToPoints(contacts);
  }
  return plane;
}

Plane PlaneFromBoardPose(const Eigen::Isometry3d& cam_from_board, double board_thickness_m) {
  Plane plane;
  const Eigen::Vector3d origin = cam_from_board.translation();
  plane.normal_in_cam = cam_from_board.linear().col(2).normalized();
  if (plane.normal_in_cam.dot(origin) > 0) plane.normal_in_cam = -plane.normal_in_cam;
  plane.distance = -plane.normal_in_cam.dot(origin) + board_thickness_m;
  return plane;
}

Eigen::Isometry3d CamFromTable(const Plane& plane, const Eigen::Vector3d& origin_hint_in_cam) {
  const Eigen::Vector3d z = plane.normal_in_cam.normalized();
  Eigen::Vector3d x = Eigen::Vector3d::UnitX() - z.x() * z;
  if (x.norm() < 1e-6) x = Eigen::Vector3d::UnitY() - z.y() * z;  // camera x along the normal
  x.normalize();
  Eigen::Isometry3d cam_from_table = Eigen::Isometry3d::Identity();
  cam_from_table.linear() << x, z.cross(x), z;
  cam_from_table.translation() =
      origin_hint_in_cam - (z.dot(origin_hint_in_cam) + plane.distance) * z;
  return cam_from_table;
}

double PlaneNormalAngleDeg(const Plane& a, const Plane& b) {
  const Eigen::Vector3d na = a.normal_in_cam.normalized(), nb = b.normal_in_cam.normalized();
  return std::atan2(na.cross(nb).norm(), na.dot(nb)) * 180.0 / std::numbers::pi;
}

}  // namespace pif
