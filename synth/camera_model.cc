#include "synth/camera_model.h"

#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <cmath>
#include <stdexcept>
#include <string>

namespace pif {

bool CameraModel::Check(std::string* why) const {
  if (width < 8 || height < 8 || width > 8192 || height > 8192) {
    *why = "camera.width and camera.height must be in [8, 8192] pixels";
    return false;
  }
  if (!(fx > 0) || !(fy > 0)) {
    *why = "camera.fx and camera.fy must be positive (pixels)";
    return false;
  }
  if (!std::isfinite(cx) || !std::isfinite(cy) || !std::isfinite(k1) || !std::isfinite(k2) ||
      !std::isfinite(p1) || !std::isfinite(p2) || !std::isfinite(k3)) {
    *why = "camera.cx, cy and distortion coefficients must be finite";
    return false;
  }
  return true;
}

Eigen::Vector2d CameraModel::Distort(const Eigen::Vector2d& p) const {
  const double x = p.x(), y = p.y();
  const double r2 = x * x + y * y;
  const double radial = 1.0 + r2 * (k1 + r2 * (k2 + r2 * k3));
  return {x * radial + 2.0 * p1 * x * y + p2 * (r2 + 2.0 * x * x),
          y * radial + p1 * (r2 + 2.0 * y * y) + 2.0 * p2 * x * y};
}

Eigen::Vector2d CameraModel::Undistort(const Eigen::Vector2d& target) const {
  if (!distorted()) return target;
  Eigen::Vector2d p = target;
  for (int it = 0; it < 30; ++it) {
    const double x = p.x(), y = p.y();
    const double r2 = x * x + y * y;
    const double radial = 1.0 + r2 * (k1 + r2 * (k2 + r2 * k3));
    const double dradial = k1 + r2 * (2.0 * k2 + 3.0 * r2 * k3);  // d radial / d r2
    Eigen::Matrix2d j;
    j(0, 0) = radial + 2.0 * x * x * dradial + 2.0 * p1 * y + 6.0 * p2 * x;
    j(0, 1) = 2.0 * x * y * dradial + 2.0 * p1 * x + 2.0 * p2 * y;
    j(1, 0) = 2.0 * x * y * dradial + 2.0 * p1 * x + 2.0 * p2 * y;
    j(1, 1) = radial + 2.0 * y * y * dradial + 6.0 * p1 * y + 2.0 * p2 * x;
    const Eigen::Vector2d step = j.inverse() * (Distort(p) - target);
    p -= step;
    if (step.squaredNorm() < 1e-28) break;
  }
  return p;
}

Eigen::Vector2d CameraModel::Project(const Eigen::Vector3d& x_in_cam) const {
  const Eigen::Vector2d d = Distort(x_in_cam.head<2>() / x_in_cam.z());
  return {fx * d.x() + cx, fy * d.y() + cy};
}

Eigen::Vector2d CameraModel::ProjectPinhole(const Eigen::Vector3d& x_in_cam) const {
  return {fx * x_in_cam.x() / x_in_cam.z() + cx, fy * x_in_cam.y() / x_in_cam.z() + cy};
}

Eigen::Vector3d CameraModel::PixelRay(const Eigen::Vector2d& pixel) const {
  const Eigen::Vector2d u = Undistort({(pixel.x() - cx) / fx, (pixel.y() - cy) / fy});
  return Eigen::Vector3d(u.x(), u.y(), 1.0).normalized();
}

ImageEllipse SphereImageEllipse(const CameraModel& camera, const Eigen::Vector3d& c, double r) {
  if (!(c.z() > r)) throw std::invalid_argument("sphere must lie entirely in front of the camera");
  // Rays x on the tangent cone satisfy (x.c)^2 = |x|^2 (|c|^2 - r^2).
  const Eigen::Matrix3d q =
      c * c.transpose() - (c.squaredNorm() - r * r) * Eigen::Matrix3d::Identity();
  Eigen::Matrix3d k;
  k << camera.fx, 0, camera.cx, 0, camera.fy, camera.cy, 0, 0, 1;
  const Eigen::Matrix3d kinv = k.inverse();
  Eigen::Matrix3d conic = kinv.transpose() * q * kinv;
  conic = 0.5 * (conic + conic.transpose());
  ImageEllipse e;
  e.conic = conic;
  const Eigen::Matrix2d a = conic.topLeftCorner<2, 2>();
  const Eigen::Vector2d b = conic.topRightCorner<2, 1>();
  e.center_px = -a.inverse() * b;
  // At the centre the conic reads (p - c)^T A (p - c) = -f0.
  const double f0 = conic(2, 2) + b.dot(e.center_px);
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> eig(a);
  const Eigen::Vector2d lambda = eig.eigenvalues() / (-f0);  // both positive for an ellipse
  // The smaller of lambda belongs to the long axis.
  const int major_index = lambda(0) <= lambda(1) ? 0 : 1;
  e.semi_major_px = 1.0 / std::sqrt(lambda(major_index));
  e.semi_minor_px = 1.0 / std::sqrt(lambda(1 - major_index));
  const Eigen::Vector2d major = eig.eigenvectors().col(major_index);
  e.angle_rad = std::atan2(major.y(), major.x());
  if (e.angle_rad > M_PI / 2) e.angle_rad -= M_PI;
  if (e.angle_rad <= -M_PI / 2) e.angle_rad += M_PI;
  return e;
}

}  // namespace pif
