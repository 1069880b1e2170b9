#include "calibration/radiometry/radiometry.h"

#include <gtest/gtest.h>

#include <cmath>
#include <opencv2/core.hpp>

#include "analytic_images.h"
#include "pif/srgb.h"
#include "pif/util/random.h"

namespace pif {
namespace {

constexpr double kCurveTol = 0.01;  // of full scale; a 5th-degree fit of a 2.2 gamma curve

// A bracket of a static scene with irradiance spread over two decades, through code = E^(1/2.2).
std::vector<cv::Mat> Bracket(const std::vector<double>& times, int depth, uint64_t seed) {
  Rng rng(seed);
  cv::Mat irradiance(120, 160, CV_64FC1);
  for (int i = 0; i < irradiance.rows * irradiance.cols; ++i) {
    irradiance.at<double>(i) = std::pow(10.0, rng.Uniform(-2, 0));
  }
  std::vector<cv::Mat> out;
  const double full = depth == CV_8U ? 255 : 65535;
  for (double t : times) {
    cv::Mat img(irradiance.size(), depth == CV_8U ? CV_8UC1 : CV_16UC1);
    for (int i = 0; i < img.rows * img.cols; ++i) {
      const double code = std::pow(std::min(1.0, irradiance.at<double>(i) * t), 1 / 2.2);
      const double q = std::round(std::clamp(code + rng.Normal(0, 0.001), 0.0, 1.0) * full);
      if (depth == CV_8U) {
        img.at<uint8_t>(i) = static_cast<uint8_t>(q);
      } else {
        img.at<uint16_t>(i) = static_cast<uint16_t>(q);
      }
    }
    out.push_back(img);
  }
  return out;
}

TEST(Radiometry, AnalyticCurves) {
  Response r;
  r.kind = ResponseKind::kSrgb;
  EXPECT_NEAR(r.ToLinear(LinearToSrgb(0.2)), 0.2, 1e-12);
  EXPECT_NEAR(r.ToLinear(1.0), 1.0, 1e-12);
  r.kind = ResponseKind::kGamma;
  r.gamma = 2.0;
  EXPECT_NEAR(r.ToLinear(0.5), 0.25, 1e-12);
  r.kind = ResponseKind::kLinear;
  r.black_level = {0.1};
  EXPECT_NEAR(r.ToLinear(0.55), 0.5, 1e-12);
  EXPECT_EQ(r.ToLinear(0.05), 0.0);
}

TEST(Radiometry, CeresFitOf16BitBracket) {
  const std::vector<double> times = {1, 2, 4, 8, 16};
  Response r;
  const Status st = CalibrateResponse(Bracket(times, CV_16U, 1), times, {}, &r);
  ASSERT_TRUE(st.ok()) << st.message();
  EXPECT_EQ(r.kind, ResponseKind::kPolynomial);
  for (double code = 0.1; code <= 1.0; code += 0.1) {
    EXPECT_NEAR(r.ToLinear(code), std::pow(code, 2.2), kCurveTol) << code;
  }
}

TEST(Radiometry, DebevecOf8BitBracket) {
  const std::vector<double> times = {1.0 / 8, 1.0 / 4, 1.0 / 2, 1, 2, 4, 8, 16};
  Response r;
  const Status st = CalibrateResponse(Bracket(times, CV_8U, 2), times, {}, &r);
  ASSERT_TRUE(st.ok()) << st.message();
  EXPECT_EQ(r.kind, ResponseKind::kTable);
  constexpr double kDebevecRelTol = 0.15;  // Debevec's smoothed log curve, relative, mid-range
  for (double code = 0.3; code <= 0.9; code += 0.2) {
    EXPECT_NEAR(r.ToLinear(code) / std::pow(code, 2.2), 1, kDebevecRelTol) << code;
  }
}

TEST(Radiometry, BadBrackets) {
  Response r;
  const auto imgs = Bracket({1, 2}, CV_16U, 3);
  EXPECT_EQ(CalibrateResponse({imgs[0]}, {1}, {}, &r).code(), StatusCode::kInvalidInput);
  EXPECT_EQ(CalibrateResponse(imgs, {1, 1}, {}, &r).code(), StatusCode::kInvalidInput);
  const std::vector<cv::Mat> mixed = {imgs[0], cv::Mat(10, 10, CV_16UC1, cv::Scalar(0))};
  EXPECT_EQ(CalibrateResponse(mixed, {1, 2}, {}, &r).code(), StatusCode::kInvalidInput);
  const std::vector<cv::Mat> black = {cv::Mat(50, 50, CV_16UC1, cv::Scalar(0)),
                                      cv::Mat(50, 50, CV_16UC1, cv::Scalar(0))};
  const Status st = CalibrateResponse(black, {1, 2}, {}, &r);
  EXPECT_NE(st.message().find("well-exposed"), std::string::npos) << st.message();
}

TEST(Radiometry, BlackLevel) {
  Rng rng(4);
  std::vector<cv::Mat> dark;
  for (int f = 0; f < 3; ++f) {
    cv::Mat m(40, 40, CV_16UC1);
    for (int i = 0; i < 1600; ++i)
      m.at<uint16_t>(i) = static_cast<uint16_t>(2048 + rng.Normal(0, 30));
    dark.push_back(m);
  }
  Response r;
  ASSERT_TRUE(BlackLevelFromDarkFrames(dark, &r).ok());
  EXPECT_NEAR(r.black_level[0], 2048.0 / 65535, 2e-4);
  EXPECT_NEAR(r.black_level_std[0], 30.0 / 65535, 5e-5);
  const std::vector<cv::Mat> bright = {cv::Mat(10, 10, CV_8UC1, cv::Scalar(200))};
  const Status st = BlackLevelFromDarkFrames(bright, &r);
  EXPECT_NE(st.message().find("not dark"), std::string::npos);
}

// A Lambertian sphere under a point light, rendered analytically: the estimate scales with the
// light intensity and does not change with the light's distance.
TEST(Radiometry, MatteIntensityReference) {
  Camera cam = testing::TestCamera();
  cam.distortion = {};
  const Eigen::Vector3d c(0.02, 0.01, 0.6);
  const double radius = 0.03, albedo = 0.7;
  const auto render = [&](const Eigen::Vector3d& light, double intensity) {
    cv::Mat img(cam.height_px, cam.width_px, CV_32FC1, cv::Scalar(0));
    for (int y = 0; y < img.rows; ++y) {
      for (int x = 0; x < img.cols; ++x) {
        const Eigen::Vector3d d = PixelToRay(cam, Eigen::Vector2d(x, y)).dir_in_cam;
        const double b = d.dot(c), disc = b * b - c.squaredNorm() + radius * radius;
        if (disc <= 0) continue;
        const Eigen::Vector3d p = (b - std::sqrt(disc)) * d, n = (p - c) / radius;
        const Eigen::Vector3d l = light - p;
        img.at<float>(y, x) = static_cast<float>(
            albedo * intensity * std::max(0.0, n.dot(l.normalized())) / l.squaredNorm());
      }
    }
    return img;
  };
  const Eigen::Vector3d near_light(0.3, -0.3, 0.2), far_light(0.6, -0.6, -0.1);
  const double a = MatteLightIntensity(render(near_light, 1.0), cam, c, radius, near_light);
  const double b = MatteLightIntensity(render(far_light, 2.0), cam, c, radius, far_light);
  EXPECT_NEAR(a, albedo, 1e-4);
  EXPECT_NEAR(b / a, 2.0, 1e-4);
}

}  // namespace
}  // namespace pif
