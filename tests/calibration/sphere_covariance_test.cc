// RefineSpheres' reported uncertainty against the errors it makes on outlines whose edge points
// share a bias per sphere (a rim's shading and blur), as real and rendered outlines do: with the
// bias integrated out (outline_bias_px) the table normal's reported deviation covers its error;
// with independent residuals only it was far too small (bench: errors 3-20x the deviation).

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <vector>

#include "analytic_images.h"
#include "calibration/board/table_plane.h"
#include "calibration/spheres/sphere_fit.h"
#include "pif/util/random.h"

namespace pif {
namespace {

constexpr double kEdgeNoisePx = 0.05;  // independent noise per edge point, pixels
constexpr double kBiasPx = 0.015;      // each outline's shared bias (outward), pixels: the default
constexpr int kTrials = 60;            // seeded captures
constexpr int kPoints = 180;           // edge points per outline
constexpr double kCovered = 0.85;      // of the trials, the error within 2 reported deviations
                                       // must be at least this (a Gaussian: 0.98)...
constexpr double kUncovered = 0.5;     // ...and without the bias term at most this

// Three spheres of known radius resting on a table 0.6 m away, tilted 40 degrees to the view.
struct Rig {
  Camera camera = testing::TestCamera();
  Plane table;
  std::vector<Eigen::Vector3d> centres_in_cam;
  std::vector<double> radii = {0.03, 0.025, 0.04};
};

Rig MakeRig() {
  Rig rig;
  Eigen::Isometry3d cam_from_table = Eigen::Isometry3d::Identity();
  cam_from_table.linear() = Eigen::AngleAxisd(0.9 * M_PI, Eigen::Vector3d::UnitX()).matrix() *
                            Eigen::AngleAxisd(0.1, Eigen::Vector3d::UnitZ()).matrix();
  cam_from_table.translation() = Eigen::Vector3d(0, 0.05, 0.6);
  rig.table = PlaneFromBoardPose(cam_from_table, 0);
  const Eigen::Vector2d feet[] = {{-0.12, 0.06}, {0.1, 0.05}, {0.0, -0.1}};
  for (int i = 0; i < 3; ++i) {
    rig.centres_in_cam.push_back(cam_from_table *
                                 Eigen::Vector3d(feet[i].x(), feet[i].y(), rig.radii[i]));
  }
  return rig;
}

// Fits the spheres and table from outlines with noise and one bias per outline; returns the
// normal's error and its reported deviation, degrees.
std::pair<double, double> Trial(const Rig& rig, double bias_prior_px, uint64_t seed) {
  Rng rng(seed);
  std::vector<std::vector<Eigen::Vector2d>> edges;
  std::vector<SphereState> states;
  for (size_t i = 0; i < rig.radii.size(); ++i) {
    const auto rim =
        SphereSilhouettePoints(rig.camera, rig.centres_in_cam[i], rig.radii[i], kPoints);
    Eigen::Vector2d mid = Eigen::Vector2d::Zero();
    for (const auto& q : rim) mid += q / rim.size();
    const double bias = rng.Normal(0, kBiasPx);
    std::vector<Eigen::Vector2d> e;
    for (const auto& q : rim)
      e.push_back(q + (q - mid).normalized() * (bias + rng.Normal(0, kEdgeNoisePx)));
    edges.push_back(e);
    SphereState s;
    s.center_in_cam = rig.centres_in_cam[i] * 1.002;
    s.radius = rig.radii[i];
    states.push_back(s);
  }
  SphereRefineOptions options;
  options.outline_bias_px = bias_prior_px;
  Plane plane = rig.table;
  const SphereRefineSummary summary = RefineSpheres(rig.camera, edges, options, &states, &plane);
  EXPECT_TRUE(summary.usable());
  return {PlaneNormalAngleDeg(plane, rig.table), summary.plane_normal_std_rad * 180 / M_PI};
}

TEST(SphereCovariance, TheTableNormalsDeviationCoversItsError) {
  const Rig rig = MakeRig();
  for (double prior : {0.0, kBiasPx}) {
    int covered = 0;
    double err2 = 0, std2 = 0;
    for (int t = 0; t < kTrials; ++t) {
      const auto [err_deg, std_deg] = Trial(rig, prior, 1000 + t);
      covered += err_deg < 2 * std_deg;
      err2 += err_deg * err_deg / kTrials;
      std2 += std_deg * std_deg / kTrials;
    }
    const double share = static_cast<double>(covered) / kTrials;
    std::printf("outline_bias_px %.3f: rms error %.4f deg, rms reported %.4f deg, %.2f covered\n",
                prior, std::sqrt(err2), std::sqrt(std2), share);
    if (prior > 0) {
      EXPECT_GE(share, kCovered);
    } else {
      EXPECT_LE(share, kUncovered);
    }
  }
}

}  // namespace
}  // namespace pif
