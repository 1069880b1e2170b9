// Highlight detection on analytic blobs: Gaussian, clipped, noisy, with a spurious second blob.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "pif/util/random.h"
#include "tracker/highlight.h"
#include "tracker/room_mask.h"

namespace pif {
namespace {

constexpr double kDiscRadiusPx = 40;

// A disc ROI of background `bg` with a Gaussian blob of `amp` and `sigma_px` at `c`, pixel values
// averaged over 4x4 sub-samples (a pixel integrates light), clipped at 1, plus Gaussian noise.
GreyRoi Blob(const Eigen::Vector2d& c, double amp, double sigma_px, double bg, double noise,
             Rng* rng) {
  GreyRoi roi;
  roi.x0 = 100, roi.y0 = 50, roi.width = 90, roi.height = 90;
  roi.v.resize(roi.width * roi.height);
  for (int y = 0; y < roi.height; ++y) {
    for (int x = 0; x < roi.width; ++x) {
      double s = 0;
      for (int sy = 0; sy < 4; ++sy)
        for (int sx = 0; sx < 4; ++sx) {
          const double dx = roi.x0 + x + (sx + 0.5) / 4 - 0.5 - c.x();
          const double dy = roi.y0 + y + (sy + 0.5) / 4 - 0.5 - c.y();
          s += std::exp(-(dx * dx + dy * dy) / (2 * sigma_px * sigma_px));
        }
      double v = bg + amp * s / 16 + (rng ? noise * rng->Normal() : 0.0);
      roi.v[y * roi.width + x] = static_cast<float>(std::min(v, 1.0));
    }
  }
  return roi;
}

const Eigen::Vector2d kDisc(145, 95);

TEST(Highlight, GaussianBlobSubPixel) {
  constexpr double kTolPx = 0.05;  // noise-free, a 1.5 px blob: the fit's model error only
  const Eigen::Vector2d c(141.3, 97.8);
  const GreyRoi roi = Blob(c, 0.6, 1.5, 0.05, 0, nullptr);
  const HighlightDetection d = DetectHighlight(roi, kDisc, kDiscRadiusPx, HighlightOptions());
  ASSERT_EQ(d.status, HighlightStatus::kFound);
  EXPECT_TRUE(d.candidates[0].fitted);
  EXPECT_LT((d.candidates[0].center_px - c).norm(), kTolPx);
  EXPECT_EQ(d.candidates[0].clipped_px, 0);
}

TEST(Highlight, ClippedCoreUsesTheRim) {
  constexpr double kTolPx = 0.05;  // the half-level contour of a clipped symmetric blob
  const Eigen::Vector2d c(150.7, 90.2);
  const GreyRoi roi = Blob(c, 8.0, 2.0, 0.05, 0, nullptr);
  const HighlightDetection d = DetectHighlight(roi, kDisc, kDiscRadiusPx, HighlightOptions());
  ASSERT_EQ(d.status, HighlightStatus::kFound);
  EXPECT_GT(d.candidates[0].clipped_px, 10);
  EXPECT_TRUE(d.candidates[0].fitted);
  EXPECT_LT((d.candidates[0].center_px - c).norm(), kTolPx);
}

TEST(Highlight, NoiseStaysSubPixelAndFitBeatsCentroidOnASlope) {
  // A background gradient (a lit glossy sphere) biases the centroid, not the local fit.
  constexpr double kFitTolPx = 0.15;  // RMS over 50 noisy trials at SNR ~ 60
  Rng rng(11);
  double sq_fit = 0, sq_cen = 0;
  HighlightOptions fit, cen;
  cen.method = HighlightMethod::kCentroid;
  const int n = 50;
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector2d c(140 + rng.Uniform(0, 10), 90 + rng.Uniform(0, 10));
    GreyRoi roi = Blob(c, 0.6, 1.2, 0.05, 0.01, &rng);
    for (int y = 0; y < roi.height; ++y)
      for (int x = 0; x < roi.width; ++x) roi.v[y * roi.width + x] += 0.004f * x;
    const HighlightDetection a = DetectHighlight(roi, kDisc, kDiscRadiusPx, fit);
    const HighlightDetection b = DetectHighlight(roi, kDisc, kDiscRadiusPx, cen);
    ASSERT_EQ(a.status, HighlightStatus::kFound);
    ASSERT_EQ(b.status, HighlightStatus::kFound);
    sq_fit += (a.candidates[0].center_px - c).squaredNorm();
    sq_cen += (b.candidates[0].center_px - c).squaredNorm();
  }
  EXPECT_LT(std::sqrt(sq_fit / n), kFitTolPx);
  EXPECT_LT(sq_fit, sq_cen);
}

TEST(Highlight, NothingBrightIsNoHighlight) {
  Rng rng(2);
  const GreyRoi roi = Blob(kDisc, 0.0, 1.0, 0.1, 0.01, &rng);
  const HighlightDetection d = DetectHighlight(roi, kDisc, kDiscRadiusPx, HighlightOptions());
  EXPECT_EQ(d.status, HighlightStatus::kNoHighlight);
  EXPECT_TRUE(d.candidates.empty());
  EXPECT_NEAR(d.noise, 0.01, 0.002);
}

TEST(Highlight, SpuriousSecondBlobIsASecondCandidate) {
  GreyRoi roi = Blob({135, 85}, 0.9, 1.3, 0.05, 0, nullptr);
  const GreyRoi other = Blob({160, 105}, 0.5, 1.3, 0.0, 0, nullptr);
  for (size_t i = 0; i < roi.v.size(); ++i) roi.v[i] = std::min(1.0f, roi.v[i] + other.v[i]);
  const HighlightDetection d = DetectHighlight(roi, kDisc, kDiscRadiusPx, HighlightOptions());
  ASSERT_EQ(d.status, HighlightStatus::kFound);
  ASSERT_GE(d.candidates.size(), 2u);
  EXPECT_LT((d.candidates[0].center_px - Eigen::Vector2d(135, 85)).norm(), 0.1);
  EXPECT_LT((d.candidates[1].center_px - Eigen::Vector2d(160, 105)).norm(), 0.1);
}

TEST(Highlight, HugeBlobIsRejected) {
  const GreyRoi roi = Blob(kDisc, 3.0, 15.0, 0.05, 0, nullptr);
  const HighlightDetection d = DetectHighlight(roi, kDisc, kDiscRadiusPx, HighlightOptions());
  EXPECT_NE(d.status, HighlightStatus::kFound);
}

TEST(Highlight, MotionBlurIsElongated) {
  GreyRoi roi = Blob({135, 95}, 0.4, 1.2, 0.05, 0, nullptr);
  for (double x = 136; x <= 150; x += 1) {
    const GreyRoi more = Blob({x, 95}, 0.4, 1.2, 0.0, 0, nullptr);
    for (size_t i = 0; i < roi.v.size(); ++i) roi.v[i] = std::min(1.0f, roi.v[i] + more.v[i]);
  }
  const HighlightDetection d = DetectHighlight(roi, kDisc, kDiscRadiusPx, HighlightOptions());
  ASSERT_EQ(d.status, HighlightStatus::kFound);
  EXPECT_GT(d.candidates[0].elongation, 3.0);
}

// A ceiling lamp's clipped reflection touching the spotlight's clipped highlight (a chrome sphere
// under a room light): one merged blob. With the spotlight-off frame's room mask, the highlight
// keeps its own outline.
TEST(Highlight, RoomReflectionTouchingTheHighlightIsLeftOut) {
  constexpr double kMergedBiasPx = 1.0;  // the merged blob's centre is pulled this far (1.5)
  constexpr double kTolPx = 0.15;        // an ellipse on the rim's free part (0.06 here)
  const Eigen::Vector2d c(150.3, 90.6), lamp_c(155.2, 93.4);
  const GreyRoi lamp = Blob(lamp_c, 12.0, 1.2, 0.0, 0, nullptr);  // a small clipped disc
  GreyRoi room = Blob(lamp_c, 0.0, 1.0, 0.05, 0, nullptr);        // the background only
  for (size_t i = 0; i < room.v.size(); ++i) room.v[i] = std::min(1.0f, room.v[i] + lamp.v[i]);
  GreyRoi lit = Blob(c, 8.0, 2.0, 0.05, 0, nullptr);
  for (size_t i = 0; i < lit.v.size(); ++i) lit.v[i] = std::min(1.0f, lit.v[i] + lamp.v[i]);
  const HighlightDetection merged = DetectHighlight(lit, kDisc, kDiscRadiusPx, HighlightOptions());
  ASSERT_EQ(merged.status, HighlightStatus::kFound);
  EXPECT_GT((merged.candidates[0].center_px - c).norm(), kMergedBiasPx);
  lit.room = RoomReflectionMask(room.v.data(), room.width, room.height, 0.2, 1);
  const HighlightDetection d = DetectHighlight(lit, kDisc, kDiscRadiusPx, HighlightOptions());
  ASSERT_EQ(d.status, HighlightStatus::kFound);
  EXPECT_LT((d.candidates[0].center_px - c).norm(), kTolPx);
  for (const HighlightCandidate& k : d.candidates)  // the lamp itself is no candidate
    EXPECT_GT((k.center_px - lamp_c).norm(), 2.0);
}

TEST(RoomMask, GrowsByThePixelsAsked) {
  std::vector<float> grey(7 * 5, 0.0f);
  grey[2 * 7 + 3] = 0.5f;  // one bright pixel at (3, 2)
  const std::vector<uint8_t> none = RoomReflectionMask(grey.data(), 7, 5, 0.6, 1);
  EXPECT_EQ(std::count(none.begin(), none.end(), 1), 0);
  const std::vector<uint8_t> one = RoomReflectionMask(grey.data(), 7, 5, 0.2, 0);
  EXPECT_EQ(std::count(one.begin(), one.end(), 1), 1);
  const std::vector<uint8_t> grown = RoomReflectionMask(grey.data(), 7, 5, 0.2, 1);
  EXPECT_EQ(std::count(grown.begin(), grown.end(), 1), 9);
  EXPECT_THROW(RoomReflectionMask(grey.data(), 7, 5, 0.2, -1), std::invalid_argument);
}

}  // namespace
}  // namespace pif
