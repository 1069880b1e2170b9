// The deep-core centre of a large clipped highlight: the exact distance transform against a slow
// brute-force reference, and the centre of a clipped disc with a lens streak and bloom (the shape
// of a real flash in a glossy sphere), where the centroid and the rim contour are pulled away.
#include <gtest/gtest.h>

#include <cmath>

#include "pif/util/random.h"
#include "tracker/highlight.h"
#include "tracker/highlight_core.h"

namespace pif {
namespace {

// Slow reference: the squared distance to the nearest outside pixel, the mask's surround outside.
std::vector<float> BruteForceSquaredDistance(const std::vector<uint8_t>& inside, int w, int h) {
  std::vector<float> d(inside.size(), 0.0f);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      if (!inside[static_cast<size_t>(y) * w + x]) continue;
      // The surround: the nearest pixel beyond the border.
      double best = std::min({x + 1, y + 1, w - x, h - y});
      best *= best;
      for (int v = 0; v < h; ++v)
        for (int u = 0; u < w; ++u)
          if (!inside[static_cast<size_t>(v) * w + u])
            best = std::min<double>(best, (u - x) * (u - x) + (v - y) * (v - y));
      d[static_cast<size_t>(y) * w + x] = static_cast<float>(best);
    }
  return d;
}

TEST(HighlightCore, DistanceTransformMatchesBruteForce) {
  Rng rng(7);
  for (int trial = 0; trial < 20; ++trial) {
    const int w = 5 + static_cast<int>(rng.Uniform(0, 30)),
              h = 5 + static_cast<int>(rng.Uniform(0, 30));
    const double fill = rng.Uniform(0.3, 0.97);
    std::vector<uint8_t> inside(static_cast<size_t>(w) * h);
    for (auto& v : inside) v = rng.Uniform() < fill;
    const std::vector<float> fast = SquaredDistanceToOutside(inside, w, h);
    const std::vector<float> slow = BruteForceSquaredDistance(inside, w, h);
    for (size_t i = 0; i < inside.size(); ++i)
      ASSERT_EQ(fast[i], slow[i]) << "trial " << trial << " pixel " << i;  // integers: exact
  }
}

// A normalised ROI: a clipped disc of radius `core_px` at `c` with a Gaussian bloom, a thin
// clipped streak through it along `streak_dir` reaching `streak_px` on one side only, and noise.
GreyRoi FlashRoi(const Eigen::Vector2d& c, double core_px, double streak_px, Rng* rng) {
  GreyRoi roi;
  roi.x0 = 300, roi.y0 = 200, roi.width = 160, roi.height = 160;
  roi.v.resize(static_cast<size_t>(roi.width) * roi.height);
  const Eigen::Vector2d dir = Eigen::Vector2d(1, -2).normalized();
  for (int y = 0; y < roi.height; ++y)
    for (int x = 0; x < roi.width; ++x) {
      const Eigen::Vector2d p(roi.x0 + x, roi.y0 + y);
      const double r = (p - c).norm();
      double v = 0.02 + 1.5 * std::exp(-std::pow(std::max(0.0, r - core_px) / 6.0, 2));
      const double along = (p - c).dot(dir),
                   across = std::abs((p - c).dot(Eigen::Vector2d(-dir.y(), dir.x())));
      if (along > 0 && along < streak_px && across < 2.0) v += 1.2;  // the streak
      v += 0.01 * rng->Normal();
      roi.v[static_cast<size_t>(y) * roi.width + x] = static_cast<float>(std::min(v, 1.0));
    }
  return roi;
}

TEST(HighlightCore, ALargeClippedCoreIsCentredOnItsInsideNotItsStreak) {
  constexpr double kTolPx = 0.5;        // a 12 px core, a 60 px streak: the inside barely moves
  constexpr double kCentroidOffPx = 2;  // the streak pulls the blob's centroid at least this far
  Rng rng(3);
  const Eigen::Vector2d c(381.3, 276.8);
  const GreyRoi roi = FlashRoi(c, 12, 60, &rng);
  HighlightOptions o;
  o.max_blob_disc_fraction = 0.15;  // a core this large on a disc this small: a relative giant
  const HighlightDetection d = DetectHighlight(roi, {380, 280}, 75, o);
  ASSERT_EQ(d.status, HighlightStatus::kFound);
  const HighlightCandidate& h = d.candidates[0];
  EXPECT_TRUE(h.from_core);
  EXPECT_GT(h.clipped_px, 400);
  EXPECT_NEAR((h.center_px - c).norm(), 0, kTolPx);
  EXPECT_LT(h.elongation, 1.3);  // the core is round: the streak is no motion blur
  // The classic centre (the blob's intensity centroid) follows the streak.
  HighlightOptions centroid = o;
  centroid.method = HighlightMethod::kCentroid;
  const HighlightDetection dc = DetectHighlight(roi, {380, 280}, 75, centroid);
  ASSERT_EQ(dc.status, HighlightStatus::kFound);
  EXPECT_GT((dc.candidates[0].center_px - c).norm(), kCentroidOffPx);
}

TEST(HighlightCore, TheLargerClippedCoreComesBeforeAClippedSpeck) {
  Rng rng(4);
  const Eigen::Vector2d c(400, 300);
  GreyRoi roi = FlashRoi(c, 10, 0, &rng);
  // A small clipped speck (a lamp's reflection) higher in the disc: found first by the scan.
  for (int y = 223; y < 227; ++y)
    for (int x = 408; x < 412; ++x)
      roi.v[static_cast<size_t>(y - roi.y0) * roi.width + x - roi.x0] = 1;
  HighlightOptions o;
  o.max_blob_disc_fraction = 0.15;
  const HighlightDetection d = DetectHighlight(roi, {380, 280}, 78, o);
  ASSERT_EQ(d.status, HighlightStatus::kFound);
  ASSERT_GE(d.candidates.size(), 2u);
  EXPECT_LT((d.candidates[0].center_px - c).norm(), 0.5);
}

TEST(HighlightCore, ALargeBlobIsAHighlightOnlyOnALargeDisc) {
  Rng rng(5);
  const GreyRoi roi = FlashRoi({381, 277}, 12, 60, &rng);
  HighlightOptions o;
  o.max_blob_disc_fraction = 0;  // the absolute limit alone: 600 px
  EXPECT_EQ(DetectHighlight(roi, {380, 280}, 75, o).status, HighlightStatus::kBlobTooLarge);
}

TEST(HighlightCore, ASaturatedDiscIsReported) {
  GreyRoi roi;
  roi.x0 = 0, roi.y0 = 0, roi.width = 40, roi.height = 40;
  roi.v.assign(1600, 1.0f);
  EXPECT_EQ(DetectHighlight(roi, {20, 20}, 18, HighlightOptions()).status,
            HighlightStatus::kSaturated);
}

}  // namespace
}  // namespace pif
