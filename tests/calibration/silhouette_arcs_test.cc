#include "calibration/internal/silhouette_arcs.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "analytic_images.h"
#include "pif/util/random.h"

namespace pif {
namespace {

constexpr double kEdgeNoisePx = 0.05;  // edge point noise, pixels (the limb model's typical)
constexpr double kShadowPx = 3.0;      // a shadow's border this far outside the rim (bench seed 14)
constexpr double kCleanPx = 0.03;      // centre error with only noisy rim points, pixels

struct Points {
  Camera camera = testing::TestCamera();
  Eigen::Vector3d center_in_cam{0.05, -0.03, 0.6};
  double radius = 0.025;
  Eigen::Vector2d center_px = Eigen::Vector2d::Zero();  // the outline's image centre
  std::vector<Eigen::Vector2d> edges;
};

// A sphere's silhouette points with noise; those within `arc_deg` of straight down (image y) moved
// `shift_px` outwards, as where its rim meets its own shadow.
Points MakePoints(double arc_deg, double shift_px, uint64_t seed) {
  Points p;
  Rng rng(seed);
  const std::vector<Eigen::Vector2d> rim =
      SphereSilhouettePoints(p.camera, p.center_in_cam, p.radius, 360);
  for (const auto& q : rim) p.center_px += q / rim.size();
  for (const auto& q : rim) {
    const Eigen::Vector2d out = (q - p.center_px).normalized();
    const double from_down = std::acos(std::clamp(out.y(), -1.0, 1.0)) * 180 / std::numbers::pi;
    const double shift = from_down <= 0.5 * arc_deg ? shift_px : 0.0;
    p.edges.push_back(q + out * (shift + rng.Normal(0, kEdgeNoisePx)));
  }
  return p;
}

// The image error of a fitted centre against the truth, pixels.
double CentreErrorPx(const Points& p, const SphereState& s) {
  const Eigen::Vector3d a = p.camera.K() * s.center_in_cam, b = p.camera.K() * p.center_in_cam;
  return (a.hnormalized() - b.hnormalized()).norm();
}

SphereState Start(const Points& p) {
  SphereState s;
  s.center_in_cam = p.center_in_cam * 1.01 + Eigen::Vector3d(0.001, -0.001, 0);
  s.radius = p.radius;
  s.on_plane = false;
  return s;
}

SphereRefineOptions NoPlane() {
  SphereRefineOptions o;
  o.plane_mode = PlaneMode::kNone;
  o.compute_covariance = false;
  return o;
}

TEST(SilhouetteArcs, ShadowArcIsDroppedAndTheSphereRecovered) {
  Points p = MakePoints(90, kShadowPx, 3);
  // Robust loss alone: the coherent arc pulls the sphere.
  std::vector<SphereState> plain = {Start(p)};
  Plane unused;
  RefineSpheres(p.camera, {p.edges}, NoPlane(), &plain, &unused);  // may run out of iterations
  EXPECT_GT(CentreErrorPx(p, plain[0]), 0.3);

  std::vector<std::vector<Eigen::Vector2d>> edges = {p.edges};
  std::vector<SphereState> trimmed = {Start(p)};
  std::vector<int> dropped;
  const SphereRefineSummary summary =
      RefineWithoutDisagreeingArcs(p.camera, {p.center_px}, {true}, {100}, NoPlane(),
                                   ArcTrimOptions(), &edges, &trimmed, &unused, &dropped);
  ASSERT_TRUE(summary.usable()) << summary.message;
  EXPECT_LT(CentreErrorPx(p, trimmed[0]), kCleanPx);
  // The 90 shifted points go, and at most a sector (15 points) either side of them.
  EXPECT_GE(dropped[0], 85);
  EXPECT_LE(dropped[0], 120);
  EXPECT_EQ(edges[0].size() + dropped[0], p.edges.size());
}

TEST(SilhouetteArcs, ACleanRimKeepsEveryPoint) {
  Points p = MakePoints(0, 0, 4);
  std::vector<std::vector<Eigen::Vector2d>> edges = {p.edges};
  std::vector<SphereState> s = {Start(p)};
  std::vector<int> dropped;
  Plane unused;
  ASSERT_TRUE(RefineWithoutDisagreeingArcs(p.camera, {p.center_px}, {true}, {100}, NoPlane(),
                                           ArcTrimOptions(), &edges, &s, &unused, &dropped)
                  .usable());
  EXPECT_EQ(dropped[0], 0);
  EXPECT_LT(CentreErrorPx(p, s[0]), kCleanPx);
}

TEST(SilhouetteArcs, LimitsHold) {
  Points p = MakePoints(90, kShadowPx, 5);
  // Not trimmed when told not to, or when the points left would be too few.
  for (const auto& [trim, min_points] : {std::pair{false, 100}, std::pair{true, 330}}) {
    std::vector<std::vector<Eigen::Vector2d>> edges = {p.edges};
    std::vector<SphereState> s = {Start(p)};
    std::vector<int> dropped;
    Plane unused;
    RefineWithoutDisagreeingArcs(p.camera, {p.center_px}, {trim}, {min_points}, NoPlane(),
                                 ArcTrimOptions(), &edges, &s, &unused, &dropped);
    EXPECT_EQ(dropped[0], 0);
    EXPECT_EQ(edges[0].size(), p.edges.size());
  }
  ArcTrimOptions bad;
  std::string why;
  bad.sectors = 4;
  EXPECT_FALSE(bad.Check(&why));
  EXPECT_NE(why.find("sectors"), std::string::npos);
  bad = ArcTrimOptions();
  bad.max_dropped_fraction = 1;
  EXPECT_FALSE(bad.Check(&why));
  EXPECT_TRUE(ArcTrimOptions().Check(&why));
}

}  // namespace
}  // namespace pif
