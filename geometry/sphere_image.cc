#include "geometry/sphere_image.h"

#include <Eigen/Dense>
#include <cmath>
#include <numbers>
#include <stdexcept>

namespace pif {

Eigen::Vector2d Ellipse::PointAt(double t) const {
  const Eigen::Vector2d major(std::cos(angle_rad), std::sin(angle_rad));
  const Eigen::Vector2d minor(-major.y(), major.x());
  return center_px + semi_major_px * std::cos(t) * major + semi_minor_px * std::sin(t) * minor;
}

Eigen::Matrix3d Ellipse::Conic() const {
  Eigen::Matrix2d r;
  r << std::cos(angle_rad), -std::sin(angle_rad), std::sin(angle_rad), std::cos(angle_rad);
  const Eigen::Matrix2d m =
      r *
      Eigen::Vector2d(1 / (semi_major_px * semi_major_px), 1 / (semi_minor_px * semi_minor_px))
          .asDiagonal() *
      r.transpose();
  Eigen::Matrix3d a;
  a.topLeftCorner<2, 2>() = m;
  a.topRightCorner<2, 1>() = -m * center_px;
  a.bottomLeftCorner<1, 2>() = (-m * center_px).transpose();
  a(2, 2) = center_px.dot(m * center_px) - 1;
  return a;
}

std::optional<Ellipse> EllipseFromConic(const Eigen::Matrix3d& conic) {
  const Eigen::Matrix3d a = 0.5 * (conic + conic.transpose());
  const Eigen::Matrix2d m = a.topLeftCorner<2, 2>();
  if (!(m.determinant() > 0)) return std::nullopt;
  const Eigen::Vector2d c = -m.ldlt().solve(a.topRightCorner<2, 1>());
  const double s = c.dot(m * c) - a(2, 2);
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> eig(m / s);
  if (!(eig.eigenvalues()(0) > 0)) return std::nullopt;
  Ellipse e;
  e.center_px = c;
  e.semi_major_px = 1 / std::sqrt(eig.eigenvalues()(0));
  e.semi_minor_px = 1 / std::sqrt(eig.eigenvalues()(1));
  const Eigen::Vector2d v = eig.eigenvectors().col(0);
  e.angle_rad = std::atan2(v.y(), v.x());
  if (e.angle_rad < 0) e.angle_rad += std::numbers::pi;
  if (e.angle_rad >= std::numbers::pi) e.angle_rad -= std::numbers::pi;
  return e;
}

Eigen::Matrix3d SphereImageConic(const Eigen::Matrix3d& K, const Eigen::Vector3d& center_in_cam,
                                 double radius) {
  const double k = center_in_cam.squaredNorm() - radius * radius;
  if (!(k > 0)) throw std::invalid_argument("SphereImageConic: the camera is inside the sphere");
  const Eigen::Matrix3d q =
      center_in_cam * center_in_cam.transpose() - k * Eigen::Matrix3d::Identity();
  const Eigen::Matrix3d k_inv = K.inverse();
  const Eigen::Matrix3d a = k_inv.transpose() * q * k_inv;
  return a / a.norm();
}

std::optional<Ellipse> SphereImageEllipse(const Eigen::Matrix3d& K,
                                          const Eigen::Vector3d& center_in_cam, double radius) {
  return EllipseFromConic(SphereImageConic(K, center_in_cam, radius));
}

std::optional<SphereCone> SphereConeFromConic(const Eigen::Matrix3d& K,
                                              const Eigen::Matrix3d& conic) {
  Eigen::Matrix3d q = K.transpose() * conic * K;
  q = 0.5 * (q + q.transpose());
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(q);
  const Eigen::Vector3d l = eig.eigenvalues();  // ascending
  int distinct;
  double other;
  if (l(0) < 0 && l(1) < 0 && l(2) > 0) {
    distinct = 2;
    other = 0.5 * (l(0) + l(1));
  } else if (l(0) < 0 && l(1) > 0 && l(2) > 0) {
    distinct = 0;
    other = 0.5 * (l(1) + l(2));
  } else {
    return std::nullopt;
  }
  const double rho = -l(distinct) / other;  // r^2 / (|C|^2 - r^2)
  if (!(rho > 0)) return std::nullopt;
  SphereCone cone;
  cone.dir_in_cam = eig.eigenvectors().col(distinct).normalized();
  if (cone.dir_in_cam.z() < 0) cone.dir_in_cam = -cone.dir_in_cam;
  cone.sin_half_angle = std::sqrt(rho / (1 + rho));
  return cone;
}

Eigen::Vector3d SphereCenterFromCone(const SphereCone& cone, double radius) {
  return cone.dir_in_cam * (radius / cone.sin_half_angle);
}

std::optional<double> SphereRadiusOnPlane(const SphereCone& cone, const Plane& plane) {
  // Centre C = t u with t = r / sin(a) and n . C = -h + r  =>  r (1 - n.u / sin(a)) = h.
  const double denom = 1 - plane.normal_in_cam.dot(cone.dir_in_cam) / cone.sin_half_angle;
  if (!(denom > 0) || !(plane.distance > 0)) return std::nullopt;
  return plane.distance / denom;
}

std::optional<Ellipse> FitEllipseDirect(const std::vector<Eigen::Vector2d>& points_px) {
  const int n = static_cast<int>(points_px.size());
  if (n < 5) return std::nullopt;
  Eigen::Vector2d mean = Eigen::Vector2d::Zero();
  for (const auto& p : points_px) mean += p;
  mean /= n;
  double scale = 0;
  for (const auto& p : points_px) scale += (p - mean).squaredNorm();
  scale = std::sqrt(scale / n);
  if (!(scale > 0)) return std::nullopt;
  Eigen::MatrixXd d1(n, 3), d2(n, 3);
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector2d q = (points_px[i] - mean) / scale;
    d1.row(i) << q.x() * q.x(), q.x() * q.y(), q.y() * q.y();
    d2.row(i) << q.x(), q.y(), 1;
  }
  const Eigen::Matrix3d s1 = d1.transpose() * d1, s2 = d1.transpose() * d2,
                        s3 = d2.transpose() * d2;
  const Eigen::Matrix3d t = -s3.ldlt().solve(s2.transpose());
  const Eigen::Matrix3d m0 = s1 + s2 * t;
  Eigen::Matrix3d m;
  m.row(0) = m0.row(2) / 2;
  m.row(1) = -m0.row(1);
  m.row(2) = m0.row(0) / 2;
  Eigen::EigenSolver<Eigen::Matrix3d> eig(m);
  std::optional<Eigen::Vector3d> a1;
  for (int i = 0; i < 3; ++i) {
    const Eigen::Vector3d v = eig.eigenvectors().col(i).real();
    if (4 * v(0) * v(2) - v(1) * v(1) > 0) a1 = v;
  }
  if (!a1) return std::nullopt;
  const Eigen::Vector3d a2 = t * *a1;
  Eigen::Matrix3d an;  // conic in normalised coordinates
  an << (*a1)(0), (*a1)(1) / 2, a2(0) / 2, (*a1)(1) / 2, (*a1)(2), a2(1) / 2, a2(0) / 2, a2(1) / 2,
      a2(2);
  Eigen::Matrix3d tn;  // normalised from pixel
  tn << 1 / scale, 0, -mean.x() / scale, 0, 1 / scale, -mean.y() / scale, 0, 0, 1;
  return EllipseFromConic(tn.transpose() * an * tn);
}

double EllipseSampsonDistance(const Ellipse& e, const Eigen::Vector2d& point_px) {
  const Eigen::Matrix3d a = e.Conic();
  const Eigen::Vector3d p(point_px.x(), point_px.y(), 1);
  const Eigen::Vector3d ap = a * p;
  return std::abs(p.dot(ap)) / (2 * ap.head<2>().norm());
}

}  // namespace pif
