#include "calibration/image_io.h"

#include <gtest/gtest.h>

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "calibration/internal/limb_edge.h"

namespace pif {
namespace {

constexpr int kBits = 12;            // the synthetic sensor's bit depth
constexpr int kSize = 80;            // test frame side, pixels
constexpr double kRadiusPx = 27.2;   // the disc: the bench's glossy sphere at 0.6 m
constexpr int kRimSupersample = 32;  // sub-pixel samples per side of a pixel near the rim
constexpr double kInside = 0.03;     // the disc's radiance, full scale 1 (a black sphere)
const Eigen::Vector2d kCentre(40.3, 39.8);

// A 3-channel frame of a dark disc over a background of radiance `bg` per channel (full scale 1,
// above 1 clips), each pixel's coverage supersampled near the rim.
Frame DiscFrame(const Eigen::Vector3d& bg) {
  Frame f;
  f.width = f.height = kSize, f.channels = 3, f.bit_depth = kBits;
  f.pixels.resize(3 * f.plane_size());
  for (int y = 0; y < kSize; ++y) {
    for (int x = 0; x < kSize; ++x) {
      const bool near = std::abs((Eigen::Vector2d(x, y) - kCentre).norm() - kRadiusPx) < 1.5;
      const int ss = near ? kRimSupersample : 1;
      int in = 0;
      for (int j = 0; j < ss; ++j) {
        for (int i = 0; i < ss; ++i) {
          const Eigen::Vector2d p(x - 0.5 + (i + 0.5) / ss, y - 0.5 + (j + 0.5) / ss);
          in += (p - kCentre).norm() < kRadiusPx;
        }
      }
      const double cover = static_cast<double>(in) / (ss * ss);
      for (int c = 0; c < 3; ++c) {
        const double v = std::clamp(cover * kInside + (1 - cover) * bg[c], 0.0, 1.0);
        f.pixels[c * f.plane_size() + y * kSize + x] =
            static_cast<uint16_t>(std::lround(v * f.max_value()));
      }
    }
  }
  return f;
}

// The mean signed distance of the limb points from the true rim (outward positive), pixels; with
// `flagged`, how many points were seen only in frames clipping beyond the rim.
double MeanRimOffset(const std::vector<cv::Mat>& frames, const std::vector<cv::Mat>* clipped,
                     size_t* points, size_t* flagged = nullptr) {
  Ellipse guess;
  guess.center_px = kCentre + Eigen::Vector2d(0.3, -0.2);
  guess.semi_major_px = guess.semi_minor_px = kRadiusPx + 0.4;
  const std::vector<LimbEdgePoint> pts = FindLimbEdges(frames, guess, LimbEdgeOptions(), clipped);
  double sum = 0;
  for (const LimbEdgePoint& p : pts) sum += (p.point_px - kCentre).norm() - kRadiusPx;
  *points = pts.size();
  if (flagged)
    *flagged = std::count_if(pts.begin(), pts.end(),
                             [](const LimbEdgePoint& p) { return p.clipped_beyond; });
  return pts.empty() ? 0.0 : sum / pts.size();
}

TEST(ImageIo, AFrameMarksItsClippedChannels) {
  Frame f;
  f.width = 2, f.height = 1, f.channels = 3, f.bit_depth = kBits;
  f.pixels = {4095, 1000, 600, 300, 200, 100};  // R plane, G plane, B plane; pixel 0's R clips
  cv::Mat clipped;
  const cv::Mat g = FrameToGray(f, &clipped);
  EXPECT_NEAR(g.at<float>(0, 0), (4095 + 600 + 200) / (3.0 * 4095), 1e-6);  // the plain mean
  EXPECT_NEAR(g.at<float>(0, 1), (1000 + 300 + 100) / (3.0 * 4095), 1e-6);
  ASSERT_EQ(clipped.type(), CV_8UC1);
  EXPECT_NE(clipped.at<uint8_t>(0, 0), 0);
  EXPECT_EQ(clipped.at<uint8_t>(0, 1), 0);
}

TEST(ImageIo, AnImageFileMarksItsClippedChannels) {
  const std::string dir = ::testing::TempDir();
  cv::Mat bgr8(1, 2, CV_8UC3), bgr16(1, 2, CV_16UC3);
  bgr8.at<cv::Vec3b>(0, 0) = {10, 20, 255}, bgr8.at<cv::Vec3b>(0, 1) = {30, 60, 90};
  // 16 bits: 4095 << 4, a 12-bit maximum as `pif render` and cameras store it.
  bgr16.at<cv::Vec3w>(0, 0) = {100, 65520, 300}, bgr16.at<cv::Vec3w>(0, 1) = {300, 600, 65000};
  ASSERT_TRUE(cv::imwrite(dir + "/clip8.png", bgr8));
  ASSERT_TRUE(cv::imwrite(dir + "/clip16.png", bgr16));
  for (const std::string name : {"clip8.png", "clip16.png"}) {
    cv::Mat g, clipped;
    ASSERT_TRUE(ReadGrayImage(dir + "/" + name, &g, &clipped).ok()) << name;
    ASSERT_EQ(clipped.size(), g.size()) << name;
    EXPECT_NE(clipped.at<uint8_t>(0, 0), 0) << name;
    EXPECT_EQ(clipped.at<uint8_t>(0, 1), 0) << name;
    EXPECT_LT(g.at<float>(0, 0), 0.5f) << name;  // the plain mean, not marked in the grey
    std::filesystem::remove(dir + "/" + name);
  }
}

TEST(ImageIo, AClippedChannelBeyondTheRimIsKeptOutOfTheLimbFit) {
  // A dark sphere before a table lit near its limit: the red channel clips beyond the rim while
  // the channels' mean stays below the limb fit's clip level. The rim pixels mixing the sphere
  // with that table read too bright for their coverage, so the rim seemed to lie inside the true
  // one (bench seed 20: 0.04-0.07 px over a glossy sphere's far side, 0.8 mm of depth). A dim
  // frame of the same rim is not clipped; with the masks, the limb fit uses it alone.
  constexpr double kTol = 0.01;         // px: the model's tabulation and the rim's curvature
  constexpr double kErosionMin = 0.04;  // px: the clipped frame's erosion (0.058 measured)
  const Frame dim = DiscFrame({0.5, 0.4, 0.3}), bright = DiscFrame({1.3, 0.8, 0.6});
  std::vector<cv::Mat> grey(2), clipped(2);
  grey[0] = FrameToGray(dim, &clipped[0]);
  grey[1] = FrameToGray(bright, &clipped[1]);
  size_t n = 0, n_eroded = 0;
  const std::vector<cv::Mat> bright_only = {grey[1]};
  const double eroded = MeanRimOffset(bright_only, nullptr, &n_eroded);
  ASSERT_GT(n_eroded, 300u);
  EXPECT_LT(eroded, -kErosionMin);
  size_t flagged = 0;
  const double marked = MeanRimOffset(grey, &clipped, &n, &flagged);
  ASSERT_GT(n, 300u);
  EXPECT_NEAR(marked, 0.0, kTol);
  EXPECT_EQ(flagged, 0u);  // every line had the dim frame
  // A rim seen only against the clipped table is still found (no cleaner frame to prefer).
  const std::vector<cv::Mat> bright_mask = {clipped[1]};
  size_t n_bright = 0;
  EXPECT_NEAR(MeanRimOffset(bright_only, &bright_mask, &n_bright, &flagged), eroded, 1e-9);
  EXPECT_EQ(n_bright, n_eroded);
  EXPECT_EQ(flagged, n_bright);  // ...and flagged, for the user's note
  std::printf(
      "rim offset with red clipped beyond it: alone %+.4f px, with a dim frame and the "
      "masks %+.4f px\n",
      eroded, marked);
}

}  // namespace
}  // namespace pif
