#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include "geometry/camera.h"
#include "geometry/sphere_image.h"

namespace pif {
namespace {

constexpr double kUndistortTol = 1e-12;  // Newton converges to machine precision
constexpr double kConicTol = 1e-9;       // relative residual of points on the exact conic

// The synthetic scene's default camera: 640 x 480, its lens distortion.
Camera SceneCamera() {
  Camera cam = PinholeCamera(640, 480, 560.0);
  cam.distortion = {-0.12, 0.05, 0.0005, -0.0003, 0.0};
  return cam;
}

TEST(Pinhole, UndistortInvertsDistort) {
  const Camera cam = SceneCamera();
  for (double x = -0.6; x <= 0.6; x += 0.1) {
    for (double y = -0.45; y <= 0.45; y += 0.15) {
      const Eigen::Vector2d p(x, y);
      EXPECT_LT((Undistort(cam.distortion, Distort(cam.distortion, p)) - p).norm(), kUndistortTol);
    }
  }
}

TEST(Pinhole, PixelRayProjectsBack) {
  const Camera cam = SceneCamera();
  const Eigen::Vector2d px(13.25, 470.5);
  EXPECT_LT((ProjectToPixel(cam, 2.0 * PixelToRay(cam, px).dir_in_cam) - px).norm(), 1e-9);
}

// Points of the tangent circle project onto the ellipse; the centre is inside it.
TEST(SphereImageEllipse, TangentCircleLiesOnConic) {
  const Camera cam = PinholeCamera(640, 480, 560.0);
  const Eigen::Vector3d c(0.12, -0.05, 0.6);
  const double r = 0.03;
  const Ellipse e = *SphereImageEllipse(cam.K(), c, r);
  EXPECT_GT(e.semi_major_px, e.semi_minor_px);
  const double d2 = c.squaredNorm();
  const Eigen::Vector3d center = c - (r * r / d2) * c;  // eye at the origin
  const double rho = r * std::sqrt(d2 - r * r) / std::sqrt(d2);
  const Eigen::Vector3d a = c.unitOrthogonal(), b = c.normalized().cross(a);
  for (int k = 0; k < 16; ++k) {
    const double phi = 2 * M_PI * k / 16;
    const Eigen::Vector3d x = center + rho * (std::cos(phi) * a + std::sin(phi) * b);
    const Eigen::Vector2d px = ProjectPinhole(cam, x);
    // Parametric ellipse distance: ((p-c) rotated) / axes has unit norm.
    const Eigen::Vector2d q = px - e.center_px;
    const double u = std::cos(e.angle_rad) * q.x() + std::sin(e.angle_rad) * q.y();
    const double v = -std::sin(e.angle_rad) * q.x() + std::cos(e.angle_rad) * q.y();
    EXPECT_NEAR(
        u * u / (e.semi_major_px * e.semi_major_px) + v * v / (e.semi_minor_px * e.semi_minor_px),
        1.0, kConicTol);
  }
  EXPECT_LT((ProjectPinhole(cam, c) - e.center_px).norm(), e.semi_major_px - e.semi_minor_px + 1.0);
}

}  // namespace
}  // namespace pif
