#include "geometry/camera.h"

#include <Eigen/Dense>
#include <cmath>
#include <stdexcept>

namespace pif {

const char* ProjectionName(Projection p) {
  return p == Projection::kPerspective ? "perspective" : "orthographic";
}

bool ParseProjection(const std::string& name, Projection* p) {
  if (name == "perspective") {
    *p = Projection::kPerspective;
  } else if (name == "orthographic") {
    *p = Projection::kOrthographic;
  } else {
    return false;
  }
  return true;
}

Eigen::Matrix3d Camera::K() const {
  Eigen::Matrix3d k;
  k << fx_px, 0, cx_px, 0, fy_px, cy_px, 0, 0, 1;
  return k;
}

bool Camera::undistorted() const {
  for (double c : distortion) {
    if (c != 0.0) return false;
  }
  return true;
}

Eigen::Vector2d Distort(const std::array<double, 5>& d, const Eigen::Vector2d& xy) {
  const double x = xy.x(), y = xy.y();
  const double r2 = x * x + y * y;
  const double radial = 1 + r2 * (d[0] + r2 * (d[1] + r2 * d[4]));
  return {x * radial + 2 * d[2] * x * y + d[3] * (r2 + 2 * x * x),
          y * radial + d[2] * (r2 + 2 * y * y) + 2 * d[3] * x * y};
}

namespace {

// Jacobian of Distort with respect to (x, y).
Eigen::Matrix2d DistortJacobian(const std::array<double, 5>& d, const Eigen::Vector2d& xy) {
  const double x = xy.x(), y = xy.y();
  const double r2 = x * x + y * y;
  const double radial = 1 + r2 * (d[0] + r2 * (d[1] + r2 * d[4]));
  const double dradial = d[0] + 2 * d[1] * r2 + 3 * d[4] * r2 * r2;  // d radial / d r2
  Eigen::Matrix2d j;
  j << radial + 2 * x * x * dradial + 2 * d[2] * y + 6 * d[3] * x,
      2 * x * y * dradial + 2 * d[2] * x + 2 * d[3] * y,
      2 * x * y * dradial + 2 * d[2] * x + 2 * d[3] * y,
      radial + 2 * y * y * dradial + 6 * d[2] * y + 2 * d[3] * x;
  return j;
}

}  // namespace

Eigen::Vector2d Undistort(const std::array<double, 5>& d, const Eigen::Vector2d& xy_distorted) {
  constexpr int kMaxIterations = 20;
  constexpr double kStepTol = 1e-14;                      // normalised units; far below any pixel
  if (d == std::array<double, 5>{}) return xy_distorted;  // no lens distortion
  Eigen::Vector2d xy = xy_distorted;
  for (int i = 0; i < kMaxIterations; ++i) {
    const Eigen::Vector2d r = Distort(d, xy) - xy_distorted;
    const Eigen::Vector2d step = DistortJacobian(d, xy).partialPivLu().solve(r);
    xy -= step;
    if (step.norm() < kStepTol) break;
  }
  return xy;
}

Eigen::Vector2d ProjectToPixel(const Camera& camera, const Eigen::Vector3d& x_in_cam) {
  Eigen::Vector2d xy;
  if (camera.projection == Projection::kOrthographic) {
    xy = x_in_cam.head<2>();
  } else {
    if (!(x_in_cam.z() > 0)) throw std::invalid_argument("ProjectToPixel: point behind the camera");
    xy = Distort(camera.distortion, x_in_cam.head<2>() / x_in_cam.z());
  }
  return {camera.fx_px * xy.x() + camera.cx_px, camera.fy_px * xy.y() + camera.cy_px};
}

Eigen::Vector2d PixelToNormalized(const Camera& camera, const Eigen::Vector2d& pixel) {
  const Eigen::Vector2d xy_d((pixel.x() - camera.cx_px) / camera.fx_px,
                             (pixel.y() - camera.cy_px) / camera.fy_px);
  if (camera.projection == Projection::kOrthographic) return xy_d;
  return Undistort(camera.distortion, xy_d);
}

ViewRay PixelToRay(const Camera& camera, const Eigen::Vector2d& pixel) {
  const Eigen::Vector2d xy = PixelToNormalized(camera, pixel);
  ViewRay ray;
  if (camera.projection == Projection::kOrthographic) {
    ray.origin_in_cam = Eigen::Vector3d(xy.x(), xy.y(), 0);
  } else {
    ray.dir_in_cam = Eigen::Vector3d(xy.x(), xy.y(), 1).normalized();
  }
  return ray;
}

Eigen::Vector2d UndistortPixel(const Camera& camera, const Eigen::Vector2d& pixel) {
  const Eigen::Vector2d xy = PixelToNormalized(camera, pixel);
  return {camera.fx_px * xy.x() + camera.cx_px, camera.fy_px * xy.y() + camera.cy_px};
}

Eigen::Vector2d ProjectPinhole(const Camera& camera, const Eigen::Vector3d& x_in_cam) {
  return {camera.fx_px * x_in_cam.x() / x_in_cam.z() + camera.cx_px,
          camera.fy_px * x_in_cam.y() / x_in_cam.z() + camera.cy_px};
}

Camera PinholeCamera(int width_px, int height_px, double focal_px) {
  Camera c;
  c.width_px = width_px;
  c.height_px = height_px;
  c.fx_px = c.fy_px = focal_px;
  c.cx_px = (width_px - 1) / 2.0;
  c.cy_px = (height_px - 1) / 2.0;
  return c;
}

Camera CameraFromFocalLength(double focal_mm, double sensor_width_mm, double sensor_height_mm,
                             int width_px, int height_px) {
  if (!(focal_mm > 0) || !(sensor_width_mm > 0) || !(sensor_height_mm > 0) || width_px <= 0 ||
      height_px <= 0) {
    throw std::invalid_argument("CameraFromFocalLength: focal, sensor and image sizes must be > 0");
  }
  Camera c = PinholeCamera(width_px, height_px, focal_mm * width_px / sensor_width_mm);
  c.fy_px = focal_mm * height_px / sensor_height_mm;
  return c;
}

Camera OrthographicCamera(int width_px, int height_px, double px_per_metre) {
  if (width_px <= 0 || height_px <= 0 || !(px_per_metre > 0)) {
    throw std::invalid_argument("OrthographicCamera: sizes and scale must be > 0");
  }
  Camera c = PinholeCamera(width_px, height_px, px_per_metre);
  c.projection = Projection::kOrthographic;
  return c;
}

}  // namespace pif
