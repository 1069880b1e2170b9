#include "analytic_images.h"

#include <Eigen/Geometry>
#include <cmath>
#include <opencv2/core.hpp>

namespace pif::testing {

void PaintSphere(const Camera& camera, const Eigen::Vector3d& center_in_cam, double radius,
                 float inside, int ss, cv::Mat* img) {
  const Eigen::Vector3d dir = center_in_cam.normalized();
  const double half_angle = std::asin(radius / center_in_cam.norm());
  const double pixel_rad = 1.5 / camera.fx_px;  // > half a pixel diagonal, in radians
  const Eigen::Vector2d c = ProjectToPixel(camera, center_in_cam);
  const int reach = static_cast<int>(1.3 * camera.fx_px * std::tan(half_angle) * 1.5) + 4;
  for (int y = std::max(0, static_cast<int>(c.y()) - reach);
       y <= std::min(img->rows - 1, static_cast<int>(c.y()) + reach); ++y) {
    float* row = img->ptr<float>(y);
    for (int x = std::max(0, static_cast<int>(c.x()) - reach);
         x <= std::min(img->cols - 1, static_cast<int>(c.x()) + reach); ++x) {
      const Eigen::Vector3d d = PixelToRay(camera, Eigen::Vector2d(x, y)).dir_in_cam;
      const double angle = std::atan2(d.cross(dir).norm(), d.dot(dir));
      double coverage;
      if (angle < half_angle - pixel_rad) {
        coverage = 1;
      } else if (angle > half_angle + pixel_rad) {
        coverage = 0;
      } else {
        int hits = 0;
        for (int j = 0; j < ss; ++j) {
          for (int i = 0; i < ss; ++i) {
            const Eigen::Vector2d p(x - 0.5 + (i + 0.5) / ss, y - 0.5 + (j + 0.5) / ss);
            const Eigen::Vector3d ds = PixelToRay(camera, p).dir_in_cam;
            hits += std::atan2(ds.cross(dir).norm(), ds.dot(dir)) < half_angle;
          }
        }
        coverage = static_cast<double>(hits) / (ss * ss);
      }
      row[x] = static_cast<float>(coverage * inside + (1 - coverage) * row[x]);
    }
  }
}

void AddNoise(double sigma, Rng* rng, cv::Mat* img) {
  for (int y = 0; y < img->rows; ++y) {
    float* row = img->ptr<float>(y);
    for (int x = 0; x < img->cols; ++x) row[x] += static_cast<float>(rng->Normal(0, sigma));
  }
}

Camera TestCamera() {
  Camera c;
  c.width_px = 1280;
  c.height_px = 960;
  c.fx_px = c.fy_px = 1600;
  c.cx_px = 641.3;
  c.cy_px = 478.9;
  c.distortion = {-0.08, 0.05, 0.0005, -0.0003, 0};
  return c;
}

}  // namespace pif::testing
