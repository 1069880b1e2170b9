// ChArUco boards: the printed board drawn by OpenCV, rendered by the synthetic camera at known
// poses (synth::RenderTexturedBoard, exact ray-plane texture lookup through the distortion),
// detected, and used to calibrate the camera.
#include <gtest/gtest.h>

#include <cstdio>
#include <opencv2/core.hpp>

#include "calibration/board/board.h"
#include "pif/util/random.h"
#include "synth/board.h"
#include "synth/scene.h"

namespace pif {
namespace {

constexpr double kTexelsPerM = 8000;  // the printed board's texture: 8 texels per mm
constexpr double kNoise = 0.01;       // image noise, fraction of full scale (8-bit views)
constexpr double kCornerMeanTol =
    0.15;                              // px: mean corner error at 1 % noise, 8-bit (0.11 measured)
constexpr double kCornerMaxTol = 0.5;  // px: the worst corner (0.43 measured; markers near corners)
constexpr double kFocalRelTol = 0.003;   // the target, 15 views
constexpr double kCornerBiasTol = 0.05;  // px: OpenCV 4.6 alone is +0.5 px off in x and y

BoardSpec Charuco() {
  BoardSpec b;
  b.type = BoardType::kCharuco;
  b.cols = 9, b.rows = 6, b.square_m = 0.025, b.marker_m = 0.018;
  return b;
}

// The synth camera of the default tabletop (640 x 480, distorted).
Camera SynthCamera() { return DefaultScene().camera; }

TexturedBoard PrintedBoard(const BoardSpec& spec) {
  return TexturedBoardFromPrint(DrawCharuco(spec, kTexelsPerM), kTexelsPerM);
}

cv::Mat ToGray8(const PlanarImage& radiance, double noise, Rng* rng) {
  cv::Mat out(radiance.height(), radiance.width(), CV_8UC1);
  for (int y = 0; y < radiance.height(); ++y) {
    for (int x = 0; x < radiance.width(); ++x) {
      const double v = radiance.at(x, y, 0) + rng->Normal(0, noise);
      out.at<uint8_t>(y, x) = static_cast<uint8_t>(std::clamp(std::lround(v * 255), 0L, 255L));
    }
  }
  return out;
}

// A pose 0.35-0.6 m away, tilted up to ~35 degrees, its centre shifted by up to `shift` of the
// field of view (large shifts put part of the board outside the image).
Eigen::Isometry3d RandomPose(const BoardSpec& b, double shift, Rng* rng) {
  const Eigen::Vector3d axis(rng->Uniform(-1, 1), rng->Uniform(-1, 1), rng->Uniform(-0.2, 0.2));
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.linear() = Eigen::AngleAxisd(rng->Uniform(0.15, 0.6), axis.normalized()).toRotationMatrix();
  const double z = rng->Uniform(0.35, 0.6);
  const Eigen::Vector3d centre(rng->Uniform(-shift, shift) * 0.55 * z,
                               rng->Uniform(-shift, shift) * 0.42 * z, z);
  const Eigen::Vector3d mid((b.cols + 1) * b.square_m / 2, (b.rows + 1) * b.square_m / 2, 0);
  pose.translation() = centre - pose.linear() * mid;
  return pose;
}

TEST(Charuco, DetectsCornersWithIdsAndCalibratesTheCamera) {
  const BoardSpec spec = Charuco();
  std::string why;
  ASSERT_TRUE(spec.Check(&why)) << why;
  const Camera model = SynthCamera();
  const Camera truth = model;
  const TexturedBoard printed = PrintedBoard(spec);
  const std::vector<Eigen::Vector3d> object = spec.ObjectPoints();
  ASSERT_EQ(object.size(), static_cast<size_t>(spec.cols * spec.rows));
  Rng rng(31);
  std::vector<BoardObservation> views;
  double sum = 0, worst = 0;
  int corners = 0;
  Eigen::Vector2d mean_d = Eigen::Vector2d::Zero();
  for (int v = 0; v < 15; ++v) {
    const Eigen::Isometry3d pose = RandomPose(spec, 0.35, &rng);
    const cv::Mat img = ToGray8(RenderTexturedBoard(model, printed, pose), kNoise, &rng);
    std::optional<BoardObservation> seen = DetectCharuco(img, spec);
    if (!seen) continue;
    for (size_t i = 0; i < seen->ids.size(); ++i) {
      const double e =
          (seen->corners_px[i] - ProjectToPixel(model, pose * object[seen->ids[i]])).norm();
      sum += e, worst = std::max(worst, e), ++corners;
      mean_d += seen->corners_px[i] - ProjectToPixel(model, pose * object[seen->ids[i]]);
    }
    seen->frame = v;
    views.push_back(*seen);
  }
  ASSERT_GE(views.size(), 13u);
  std::printf(
      "charuco: %zu views, %d corners, mean error %.3f px, bias (%.3f, %.3f) px, worst %.3f px\n",
      views.size(), corners, sum / corners, mean_d.x() / corners, mean_d.y() / corners, worst);
  EXPECT_LT(mean_d.norm() / corners, kCornerBiasTol);
  EXPECT_LT(sum / corners, kCornerMeanTol);
  EXPECT_LT(worst, kCornerMaxTol);
  CameraCalibrationResult r;
  ASSERT_TRUE(CalibrateCameraFromBoard(views, spec, model.width_px, model.height_px, {}, &r).ok());
  EXPECT_NEAR(r.camera.fx_px / truth.fx_px, 1.0, kFocalRelTol);
  EXPECT_NEAR(r.camera.fy_px / truth.fy_px, 1.0, kFocalRelTol);
}

TEST(Charuco, APartlyVisibleBoardStillGivesItsCorners) {
  // Half the board outside the image: a chessboard detector needs it whole, ChArUco does not.
  const BoardSpec spec = Charuco();
  const Camera model = SynthCamera();
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.translation() = Eigen::Vector3d(0.02, -0.08, 0.4);  // the board's left half in view
  Rng rng(32);
  const cv::Mat img = ToGray8(RenderTexturedBoard(model, PrintedBoard(spec), pose), kNoise, &rng);
  EXPECT_FALSE(DetectBoard(img, [&] {
    BoardSpec chess = spec;
    chess.type = BoardType::kChessboard;
    return chess;
  }()));
  const std::optional<BoardObservation> seen = DetectCharuco(img, spec);
  ASSERT_TRUE(seen);
  EXPECT_GE(seen->ids.size(), 12u);
  EXPECT_LT(seen->ids.size(), static_cast<size_t>(spec.cols * spec.rows));
  const std::vector<Eigen::Vector3d> object = spec.ObjectPoints();
  for (size_t i = 0; i < seen->ids.size(); ++i) {
    EXPECT_LT((seen->corners_px[i] - ProjectToPixel(model, pose * object[seen->ids[i]])).norm(),
              kCornerMaxTol);
  }
}

TEST(Charuco, NoBoardAndBadSpecsAreReported) {
  const BoardSpec spec = Charuco();
  const cv::Mat blank(480, 640, CV_8UC1, cv::Scalar(128));
  EXPECT_FALSE(DetectCharuco(blank, spec));
  BoardSpec bad = spec;
  std::string why;
  bad.marker_m = 0.03;
  EXPECT_FALSE(bad.Check(&why));
  EXPECT_NE(why.find("marker"), std::string::npos);
  bad = spec;
  bad.dictionary = "DICT_9X9_1";
  EXPECT_FALSE(bad.Check(&why));
  EXPECT_NE(why.find("dictionary"), std::string::npos);
  bad = spec;
  bad.dictionary = "DICT_4X4_50";
  bad.cols = 11, bad.rows = 9;  // 60 markers
  EXPECT_FALSE(bad.Check(&why));
  EXPECT_NE(why.find("larger dictionary"), std::string::npos);
}

}  // namespace
}  // namespace pif
