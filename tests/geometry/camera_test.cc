#include "geometry/camera.h"

#include <gtest/gtest.h>

#include <opencv2/calib3d.hpp>
#include <opencv2/core/eigen.hpp>

#include "analytic_images.h"
#include "pif/util/random.h"

namespace pif {
namespace {

constexpr double kProjectTol = 1e-9;    // px; double rounding only
constexpr double kRoundTripTol = 1e-8;  // px; Gauss-Newton converges far below this

TEST(Camera, ProjectMatchesOpenCv) {
  const Camera cam = testing::TestCamera();
  Rng rng(1);
  std::vector<cv::Point3d> pts;
  for (int i = 0; i < 50; ++i) {
    pts.emplace_back(rng.Uniform(-0.3, 0.3), rng.Uniform(-0.2, 0.2), rng.Uniform(0.4, 1.0));
  }
  cv::Mat k;
  cv::eigen2cv(cam.K(), k);
  const cv::Mat d(1, 5, CV_64F, const_cast<double*>(cam.distortion.data()));
  std::vector<cv::Point2d> cv_px;
  cv::projectPoints(pts, cv::Vec3d(0, 0, 0), cv::Vec3d(0, 0, 0), k, d, cv_px);
  for (size_t i = 0; i < pts.size(); ++i) {
    const Eigen::Vector2d p = ProjectToPixel(cam, Eigen::Vector3d(pts[i].x, pts[i].y, pts[i].z));
    EXPECT_NEAR(p.x(), cv_px[i].x, kProjectTol);
    EXPECT_NEAR(p.y(), cv_px[i].y, kProjectTol);
  }
}

TEST(Camera, RayRoundTrip) {
  const Camera cam = testing::TestCamera();
  for (int y = 0; y < cam.height_px; y += 97) {
    for (int x = 0; x < cam.width_px; x += 101) {
      const ViewRay ray = PixelToRay(cam, Eigen::Vector2d(x, y));
      EXPECT_NEAR(ray.dir_in_cam.norm(), 1.0, 1e-12);
      const Eigen::Vector2d back = ProjectToPixel(cam, 0.7 * ray.dir_in_cam);
      EXPECT_NEAR(back.x(), x, kRoundTripTol);
      EXPECT_NEAR(back.y(), y, kRoundTripTol);
    }
  }
}

TEST(Camera, UndistortMatchesOpenCv) {
  const Camera cam = testing::TestCamera();
  cv::Mat k;
  cv::eigen2cv(cam.K(), k);
  const cv::Mat d(1, 5, CV_64F, const_cast<double*>(cam.distortion.data()));
  std::vector<cv::Point2d> px = {{10, 10}, {640, 480}, {1200, 900}, {300, 700}}, out;
  cv::undistortPoints(px, out, k, d, cv::noArray(), k,
                      cv::TermCriteria(cv::TermCriteria::COUNT, 100, 0));
  for (size_t i = 0; i < px.size(); ++i) {
    const Eigen::Vector2d u = UndistortPixel(cam, Eigen::Vector2d(px[i].x, px[i].y));
    EXPECT_NEAR(u.x(), out[i].x, 1e-3);  // OpenCV's fixed-point iteration stops early
    EXPECT_NEAR(u.y(), out[i].y, 1e-3);
  }
}

TEST(Camera, FromFocalLength) {
  const Camera c = CameraFromFocalLength(35, 36, 24, 6000, 4000);
  EXPECT_NEAR(c.fx_px, 35.0 * 6000 / 36, 1e-9);
  EXPECT_NEAR(c.fy_px, 35.0 * 4000 / 24, 1e-9);
  EXPECT_NEAR(c.cx_px, 2999.5, 1e-12);
  EXPECT_THROW(CameraFromFocalLength(0, 36, 24, 10, 10), std::invalid_argument);
}

TEST(Camera, Orthographic) {
  const Camera c = OrthographicCamera(100, 80, 1000);
  const ViewRay r = PixelToRay(c, Eigen::Vector2d(59.5, 39.5));
  EXPECT_NEAR(r.origin_in_cam.x(), 0.01, 1e-12);
  EXPECT_EQ(r.dir_in_cam, Eigen::Vector3d::UnitZ());
  const Eigen::Vector2d p = ProjectToPixel(c, Eigen::Vector3d(0.01, 0, 5));
  EXPECT_NEAR(p.x(), 59.5, 1e-12);
}

TEST(Camera, BehindCameraThrows) {
  EXPECT_THROW(ProjectToPixel(testing::TestCamera(), Eigen::Vector3d(0, 0, -1)),
               std::invalid_argument);
}

}  // namespace
}  // namespace pif
