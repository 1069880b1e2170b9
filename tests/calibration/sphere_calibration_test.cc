#include "calibration/spheres/sphere_calibration.h"

#include <gtest/gtest.h>

#include <cstdio>
#include <opencv2/core.hpp>

#include "analytic_images.h"
#include "calibration/board/table_plane.h"

namespace pif {
namespace {

// Looser than the bench targets (0.1 px, 0.5 mm, 0.3 %, 0.1 deg): one seed, few frames.
constexpr double kCentrePxTol = 0.15;   // px, ellipse centre
constexpr double kCentreMmTol = 1.0;    // mm, 3-D centre at ~0.6 m
constexpr double kRadiusRelTol = 0.01;  // relative, radius solved from the plane
constexpr double kNormalDegTol = 0.3;   // degrees, plane from 3 spheres
constexpr double kNoise = 0.01;         // image noise sigma, in units of the 0..1 range

struct Scene {
  Camera camera = testing::TestCamera();
  Plane table;
  std::vector<Eigen::Vector3d> centres;
  std::vector<double> radii;
  std::vector<float> values;
};

// Four spheres resting on a table tilted 30 degrees, about 0.6 m away.
Scene MakeScene() {
  Scene s;
  s.table.normal_in_cam = Eigen::Vector3d(0, -0.5, -std::sqrt(0.75));
  s.table.distance = 0.5;
  const std::vector<Eigen::Vector2d> at_px = {{300, 300}, {950, 320}, {420, 700}, {900, 690}};
  s.radii = {0.025, 0.025, 0.025, 0.02};
  s.values = {0.85f, 0.05f, 0.8f, 0.7f};
  for (size_t i = 0; i < at_px.size(); ++i) {
    const Eigen::Vector3d d = PixelToRay(s.camera, at_px[i]).dir_in_cam;
    const double t = (s.radii[i] - s.table.distance) / s.table.normal_in_cam.dot(d);
    s.centres.push_back(t * d);
  }
  return s;
}

std::vector<cv::Mat> Render(const Scene& s, int frames, uint64_t seed) {
  Rng rng(seed);
  std::vector<cv::Mat> out;
  for (int f = 0; f < frames; ++f) {
    cv::Mat img(s.camera.height_px, s.camera.width_px, CV_32FC1, cv::Scalar(0.35));
    for (size_t i = 0; i < s.centres.size(); ++i) {
      testing::PaintSphere(s.camera, s.centres[i], s.radii[i], s.values[i], 8, &img);
    }
    testing::AddNoise(kNoise, &rng, &img);
    out.push_back(img);
  }
  return out;
}

// Guesses 1.5 px and 3 % off the true distorted outline, as a detector might give.
std::vector<SphereGuess> Guesses(const Scene& s, bool last_radius_known) {
  std::vector<SphereGuess> g;
  for (size_t i = 0; i < s.centres.size(); ++i) {
    SphereGuess guess;
    guess.outline_px =
        *FitEllipseDirect(SphereSilhouettePoints(s.camera, s.centres[i], s.radii[i], 64));
    guess.outline_px.center_px += Eigen::Vector2d(1.0, -1.1);
    guess.outline_px.semi_major_px *= 1.03;
    guess.outline_px.semi_minor_px *= 1.03;
    if (i + 1 < s.centres.size() || last_radius_known) guess.radius = s.radii[i];
    g.push_back(guess);
  }
  return g;
}

TEST(SphereCalibration, RecoversCentresRadiusAndPlane) {
  const Scene s = MakeScene();
  const std::vector<cv::Mat> frames = Render(s, 2, 7);
  SphereCalibration cal;
  const Status st = CalibrateSpheres(s.camera, frames, Guesses(s, false),
                                     SphereCalibrationOptions(), std::nullopt, &cal);
  ASSERT_TRUE(st.ok()) << st.message();
  EXPECT_TRUE(cal.summary.usable()) << cal.summary.BriefReport();
  ASSERT_EQ(cal.spheres.size(), s.centres.size());
  for (size_t i = 0; i < s.centres.size(); ++i) {
    const Ellipse truth = *SphereImageEllipse(s.camera.K(), s.centres[i], s.radii[i]);
    EXPECT_LT((cal.spheres[i].ellipse.center_px - truth.center_px).norm(), kCentrePxTol) << i;
    EXPECT_LT((cal.spheres[i].center_in_cam - s.centres[i]).norm() * 1e3, kCentreMmTol) << i;
    EXPECT_GT(cal.spheres[i].center_cov.trace(), 0) << i;
    std::printf("sphere %zu: centre %.4f px, %.4f mm, std %.4f mm, rms %.3f px\n", i,
                (cal.spheres[i].ellipse.center_px - truth.center_px).norm(),
                (cal.spheres[i].center_in_cam - s.centres[i]).norm() * 1e3,
                std::sqrt(cal.spheres[i].center_cov.trace()) * 1e3, cal.spheres[i].fit_rms_px);
  }
  EXPECT_FALSE(cal.spheres.back().radius_known);
  EXPECT_NEAR(cal.spheres.back().radius / s.radii.back(), 1.0, kRadiusRelTol);
  EXPECT_GT(cal.spheres.back().radius_std, 0);
  ASSERT_TRUE(cal.table);
  EXPECT_LT(PlaneNormalAngleDeg(cal.table->plane, s.table), kNormalDegTol);
  EXPECT_EQ(cal.table->source, "spheres");
}

// Whether a note points the user to a board on the table.
bool PointsToABoard(const SphereCalibration& cal) {
  for (const std::string& n : cal.notes) {
    if (n.find("lay a board on the table") != std::string::npos) return true;
  }
  return false;
}

// A table from the spheres whose normal's deviation exceeds unsure_plane_deg gets a note pointing
// to a board; below it, or with the board's plane, none.
TEST(SphereCalibration, AnUnsureTableGetsANote) {
  const Scene s = MakeScene();
  const std::vector<cv::Mat> frames = Render(s, 2, 7);
  SphereCalibration cal;
  ASSERT_TRUE(CalibrateSpheres(s.camera, frames, Guesses(s, false), {}, std::nullopt, &cal).ok());
  ASSERT_TRUE(cal.table);
  const double std_deg = cal.table->normal_std_deg;
  ASSERT_GT(std_deg, 0);
  for (double factor : {0.5, 2.0}) {
    SphereCalibrationOptions options;
    options.unsure_plane_deg = factor * std_deg;
    ASSERT_TRUE(
        CalibrateSpheres(s.camera, frames, Guesses(s, false), options, std::nullopt, &cal).ok());
    EXPECT_EQ(PointsToABoard(cal), factor < 1) << factor;
  }
  SphereCalibrationOptions options;
  options.unsure_plane_deg = 0.5 * std_deg;
  ASSERT_TRUE(CalibrateSpheres(s.camera, frames, Guesses(s, false), options, s.table, &cal).ok());
  EXPECT_FALSE(PointsToABoard(cal));
}

TEST(SphereCalibration, BadInputIsNamed) {
  const Scene s = MakeScene();
  const std::vector<cv::Mat> frames = Render(s, 1, 8);
  SphereCalibration cal;
  // Cut by the border.
  std::vector<SphereGuess> g = Guesses(s, true);
  g[0].outline_px.center_px.x() = 20;
  Status st = CalibrateSpheres(s.camera, frames, g, {}, std::nullopt, &cal);
  EXPECT_NE(st.message().find("border"), std::string::npos) << st.message();
  // Touching.
  g = Guesses(s, true);
  g[1].outline_px = g[0].outline_px;
  g[1].outline_px.center_px.x() += 1.5 * g[0].outline_px.semi_major_px;
  st = CalibrateSpheres(s.camera, frames, g, {}, std::nullopt, &cal);
  EXPECT_NE(st.message().find("touch"), std::string::npos) << st.message();
  // Nothing there: a blank frame.
  const std::vector<cv::Mat> blank = {cv::Mat(960, 1280, CV_32FC1, cv::Scalar(0.3))};
  st = CalibrateSpheres(s.camera, blank, Guesses(s, true), {}, std::nullopt, &cal);
  EXPECT_NE(st.message().find("edge found on only"), std::string::npos) << st.message();
  // Wrong size.
  const std::vector<cv::Mat> small = {cv::Mat(480, 640, CV_32FC1, cv::Scalar(0.3))};
  st = CalibrateSpheres(s.camera, small, Guesses(s, true), {}, std::nullopt, &cal);
  EXPECT_EQ(st.code(), StatusCode::kInvalidInput);
  EXPECT_NE(st.message().find("640x480"), std::string::npos) << st.message();
  // Clip masks that do not match the frames.
  const std::vector<cv::Mat> no_masks, small_masks = {cv::Mat(480, 640, CV_8UC1, cv::Scalar(0))};
  for (const std::vector<cv::Mat>* masks : {&no_masks, &small_masks}) {
    st = CalibrateSpheres(s.camera, frames, Guesses(s, true), {}, std::nullopt, &cal, masks);
    EXPECT_EQ(st.code(), StatusCode::kInvalidInput);
    EXPECT_NE(st.message().find("clip mask"), std::string::npos) << st.message();
  }
  // Unknown radius and fewer than three known spheres.
  g = Guesses(s, false);
  g.erase(g.begin(), g.begin() + 2);
  st = CalibrateSpheres(s.camera, frames, g, {}, std::nullopt, &cal);
  EXPECT_NE(st.message().find("no radius"), std::string::npos) << st.message();
}

TEST(SphereCalibration, KnownPlaneFromABoard) {
  const Scene s = MakeScene();
  const std::vector<cv::Mat> frames = Render(s, 1, 9);
  std::vector<SphereGuess> g = Guesses(s, false);
  g.erase(g.begin(), g.begin() + 2);  // one known, one unknown radius
  SphereCalibration cal;
  const Status st = CalibrateSpheres(s.camera, frames, g, {}, s.table, &cal);
  ASSERT_TRUE(st.ok()) << st.message();
  EXPECT_NEAR(cal.spheres[1].radius / s.radii.back(), 1.0, kRadiusRelTol);
  EXPECT_EQ(cal.table->source, "board");
}

}  // namespace
}  // namespace pif
