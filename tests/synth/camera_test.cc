#include <gtest/gtest.h>

#include "synth/camera_model.h"
#include "synth/scene.h"

namespace pif {
namespace {

constexpr double kUndistortTol = 1e-12;  // Newton converges to machine precision
constexpr double kConicTol = 1e-9;       // relative residual of points on the exact conic

TEST(CameraModel, UndistortInvertsDistort) {
  const CameraModel cam = DefaultScene().camera;
  for (double x = -0.6; x <= 0.6; x += 0.1) {
    for (double y = -0.45; y <= 0.45; y += 0.15) {
      const Eigen::Vector2d p(x, y);
      EXPECT_LT((cam.Undistort(cam.Distort(p)) - p).norm(), kUndistortTol);
    }
  }
}

TEST(CameraModel, PixelRayProjectsBack) {
  const CameraModel cam = DefaultScene().camera;
  const Eigen::Vector2d px(13.25, 470.5);
  EXPECT_LT((cam.Project(2.0 * cam.PixelRay(px)) - px).norm(), 1e-9);
}

// Points of the tangent circle project onto the ellipse; the centre is inside it.
TEST(SphereImageEllipse, TangentCircleLiesOnConic) {
  const CameraModel cam;
  const Eigen::Vector3d c(0.12, -0.05, 0.6);
  const double r = 0.03;
  const ImageEllipse e = SphereImageEllipse(cam, c, r);
  EXPECT_GT(e.semi_major_px, e.semi_minor_px);
  const double d2 = c.squaredNorm();
  const Eigen::Vector3d center = c - (r * r / d2) * c;  // eye at the origin
  const double rho = r * std::sqrt(d2 - r * r) / std::sqrt(d2);
  const Eigen::Vector3d a = c.unitOrthogonal(), b = c.normalized().cross(a);
  for (int k = 0; k < 16; ++k) {
    const double phi = 2 * M_PI * k / 16;
    const Eigen::Vector3d x = center + rho * (std::cos(phi) * a + std::sin(phi) * b);
    const Eigen::Vector2d px = cam.ProjectPinhole(x);
    // Parametric ellipse distance: ((p-c) rotated) / axes has unit norm.
    const Eigen::Vector2d q = px - e.center_px;
    const double u = std::cos(e.angle_rad) * q.x() + std::sin(e.angle_rad) * q.y();
    const double v = -std::sin(e.angle_rad) * q.x() + std::cos(e.angle_rad) * q.y();
    EXPECT_NEAR(
        u * u / (e.semi_major_px * e.semi_major_px) + v * v / (e.semi_minor_px * e.semi_minor_px),
        1.0, kConicTol);
  }
  EXPECT_LT((cam.ProjectPinhole(c) - e.center_px).norm(), e.semi_major_px - e.semi_minor_px + 1.0);
}

}  // namespace
}  // namespace pif
