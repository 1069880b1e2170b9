#include "calibration/spheres/sphere_detect.h"

#include <gtest/gtest.h>

#include <opencv2/core.hpp>

#include "analytic_images.h"
#include "pif/util/random.h"

namespace pif {
namespace {

constexpr float kTable = 0.35f;   // the table's value
constexpr double kNoise = 0.005;  // image noise sigma, fraction of full scale

// Frames of a matte white and a glossy black sphere on a grey table; the black one carries a
// highlight 5 mm across in every frame (a light held still: the median keeps it).
std::vector<cv::Mat> Frames(const Camera& camera, int n) {
  std::vector<cv::Mat> out;
  Rng rng(7);
  for (int f = 0; f < n; ++f) {
    cv::Mat img(camera.height_px, camera.width_px, CV_32FC1, cv::Scalar(kTable));
    testing::PaintSphere(camera, {-0.1, 0.0, 0.6}, 0.025, 0.85f, 4, &img);
    testing::PaintSphere(camera, {0.08, 0.03, 0.62}, 0.025, 0.05f, 4, &img);
    // The highlight: a small bright disc in front of the black sphere, off its centre.
    testing::PaintSphere(camera, {0.085, 0.024, 0.595}, 0.0025, 1.0f, 4, &img);
    testing::AddNoise(kNoise, &rng, &img);
    out.push_back(img);
  }
  return out;
}

TEST(SphereDetect, GlossyBlackWithAStillHighlightIsNotAMirror) {
  const Camera camera = testing::TestCamera();
  std::vector<DetectedSphere> found;
  ASSERT_TRUE(DetectSpheres(Frames(camera, 5), cv::Mat(), SphereDetectOptions(), &found).ok());
  ASSERT_EQ(found.size(), 2u);  // sorted by x: the matte one first
  EXPECT_EQ(found[0].kind, SphereKind::kMatteWhite);
  EXPECT_EQ(found[1].kind, SphereKind::kGlossyBlack);
}

// At most max_spheres are returned, the best ones, and the caller learns how many were left out.
TEST(SphereDetect, KeepsTheBestMaxSpheres) {
  const Camera camera = testing::TestCamera();
  SphereDetectOptions options;
  options.max_spheres = 1;
  std::vector<DetectedSphere> found;
  int dropped = -1;
  ASSERT_TRUE(DetectSpheres(Frames(camera, 5), cv::Mat(), options, &found, &dropped).ok());
  EXPECT_EQ(found.size(), 1u);
  EXPECT_EQ(dropped, 1);
  options.max_spheres = 8;
  ASSERT_TRUE(DetectSpheres(Frames(camera, 5), cv::Mat(), options, &found, &dropped).ok());
  EXPECT_EQ(found.size(), 2u);
  EXPECT_EQ(dropped, 0);
}

}  // namespace
}  // namespace pif
