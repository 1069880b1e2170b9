#include "calibration/spheres/robust_outline.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <opencv2/core.hpp>

#include "pif/util/random.h"

namespace pif {
namespace {

constexpr double kCentreTol = 0.05;  // px: 0.05 px noise on ~250 points
constexpr int kRays = 360;

// Candidates on the radial lines of a circle at `r` (noise in px), optionally on an arc only.
void AddCircle(const Eigen::Vector2d& c, double r, double from_rad, double to_rad, double noise,
               double strength, Rng* rng, std::vector<EdgeCandidate>* out) {
  for (int k = 0; k < kRays; ++k) {
    const double t = 2 * std::numbers::pi * k / kRays;
    if (t < from_rad || t > to_rad) continue;
    EdgeCandidate e;
    e.point_px = c + (r + rng->Normal(0, noise)) * Eigen::Vector2d(std::cos(t), std::sin(t));
    e.strength = strength;
    e.line = k;
    out->push_back(e);
  }
}

// A dark sphere merging with its shadow below: the lower arc's candidates sit on the shadow's
// boundary (a larger circle, shifted down, stronger); the outline follows the sphere.
TEST(RobustOutline, IgnoresAShadowArc) {
  Rng rng(3);
  const Eigen::Vector2d c(100, 80);
  std::vector<EdgeCandidate> cands;
  AddCircle(c, 27, 0.9 * std::numbers::pi, 2.1 * std::numbers::pi, 0.05, 1, &rng, &cands);
  AddCircle(c + Eigen::Vector2d(0, 3), 30, 0.25 * std::numbers::pi, 0.75 * std::numbers::pi, 0.05,
            3, &rng, &cands);
  Ellipse guess;
  guess.center_px = c + Eigen::Vector2d(1, 2);
  guess.semi_major_px = guess.semi_minor_px = 29;
  const auto r = RobustOutline(cands, guess, RobustOutlineOptions());
  ASSERT_TRUE(r.has_value());
  EXPECT_NEAR(r->outline_px.center_px.x(), c.x(), kCentreTol);
  EXPECT_NEAR(r->outline_px.center_px.y(), c.y(), kCentreTol);
  EXPECT_NEAR(r->outline_px.semi_major_px, 27, kCentreTol);
}

// A mirror: a strong reflection edge inside the whole outline, the weak silhouette outside it;
// prefer_outer takes the silhouette, the default the better supported inner edge.
TEST(RobustOutline, PreferOuterTakesTheMirrorRim) {
  Rng rng(4);
  const Eigen::Vector2d c(100, 80);
  std::vector<EdgeCandidate> cands;
  AddCircle(c, 22, 0, 2 * std::numbers::pi, 0.05, 5, &rng, &cands);
  AddCircle(c, 27, 0, 1.6 * std::numbers::pi, 0.05, 1, &rng, &cands);
  Ellipse guess;
  guess.center_px = c;
  guess.semi_major_px = guess.semi_minor_px = 23;
  RobustOutlineOptions options;
  const auto inner = RobustOutline(cands, guess, options);
  ASSERT_TRUE(inner.has_value());
  EXPECT_NEAR(inner->outline_px.semi_major_px, 22, kCentreTol);
  options.prefer_outer_support = 0.6;
  const auto outer = RobustOutline(cands, guess, options);
  ASSERT_TRUE(outer.has_value());
  EXPECT_NEAR(outer->outline_px.semi_major_px, 27, kCentreTol);
  EXPECT_NEAR((outer->outline_px.center_px - c).norm(), 0, kCentreTol);
}

// A sharp disc edge at 20 px and a broad ramp (shading, soft shadow) at 26 px: both are
// candidates, but only the sharp one is narrower than 3 px at half height.
TEST(FindEdgeCandidates, WidthSeparatesSilhouettesFromRamps) {
  constexpr double kSharp = 20, kRamp = 26, kRampWidth = 6;  // px
  cv::Mat img(120, 120, CV_32FC1);
  for (int y = 0; y < img.rows; ++y) {
    for (int x = 0; x < img.cols; ++x) {
      double inside = 0;  // 4x4 supersampled disc coverage
      for (int k = 0; k < 16; ++k) {
        inside +=
            std::hypot(x + (k % 4 + 0.5) / 4 - 0.5 - 60, y + (k / 4 + 0.5) / 4 - 0.5 - 60) < kSharp;
      }
      const double r = std::hypot(x - 60.0, y - 60.0);
      const double ramp = std::clamp((r - kRamp) / kRampWidth + 0.5, 0.0, 1.0);
      img.at<float>(y, x) = static_cast<float>(0.2 + 0.6 * inside / 16 + 0.4 * ramp);
    }
  }
  Ellipse guess;
  guess.center_px = Eigen::Vector2d(60, 60);
  guess.semi_major_px = guess.semi_minor_px = 23;
  EdgeOptions edge;
  edge.rays = 36;
  edge.search_px = 8;
  auto count_near = [](const std::vector<EdgeCandidate>& cands, double radius) {
    int n = 0;
    for (const auto& c : cands)
      n += std::abs((c.point_px - Eigen::Vector2d(60, 60)).norm() - radius) < 1;
    return n;
  };
  const std::vector<EdgeCandidate> all = FindEdgeCandidates({img}, guess, edge, 0.1);
  EXPECT_EQ(count_near(all, kSharp), 36);
  EXPECT_GE(count_near(all, kRamp), 36);  // a flat-topped peak may split
  const std::vector<EdgeCandidate> sharp = FindEdgeCandidates({img}, guess, edge, 0.1, 3.0);
  EXPECT_EQ(count_near(sharp, kSharp), 36);
  EXPECT_EQ(count_near(sharp, kRamp), 0);
}

TEST(RobustOutline, TooFewLinesIsNullopt) {
  std::vector<EdgeCandidate> cands(3);
  for (int i = 0; i < 3; ++i) cands[i].line = i;
  EXPECT_FALSE(RobustOutline(cands, Ellipse(), RobustOutlineOptions()).has_value());
}

}  // namespace
}  // namespace pif
