#include "calibration/board/board.h"

#include <gtest/gtest.h>

#include <opencv2/calib3d.hpp>
#include <opencv2/core/eigen.hpp>
#include <opencv2/imgproc.hpp>

#include "analytic_images.h"
#include "calibration/board/table_plane.h"

namespace pif {
namespace {

constexpr double kFocalRelTol = 0.005;  // 15 views with 0.1 px corner noise: ~0.1 % expected
constexpr double kCornerPxTol = 0.15;   // px; cornerSubPix on an anti-aliased rendering
constexpr double kCornerNoisePx = 0.1;  // px, detector noise of the simulated views

// A board pose looking at the camera from ~0.5 m, tilted by up to ~35 degrees.
Eigen::Isometry3d RandomPose(Rng* rng, const BoardSpec& b) {
  const Eigen::Vector3d axis(rng->Uniform(-1, 1), rng->Uniform(-1, 1), rng->Uniform(-0.2, 0.2));
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.linear() = Eigen::AngleAxisd(rng->Uniform(0.1, 0.6), axis.normalized()).toRotationMatrix();
  const Eigen::Vector3d centre(rng->Uniform(-0.08, 0.08), rng->Uniform(-0.06, 0.06),
                               rng->Uniform(0.45, 0.6));
  const Eigen::Vector3d board_mid((b.cols - 1) * b.square_m / 2, (b.rows - 1) * b.square_m / 2, 0);
  pose.translation() = centre - pose.linear() * board_mid;
  return pose;
}

std::vector<Eigen::Vector2d> Project(const Camera& cam, const BoardSpec& b,
                                     const Eigen::Isometry3d& pose, double noise, Rng* rng) {
  std::vector<Eigen::Vector2d> px;
  for (const auto& p : b.ObjectPoints()) {
    px.push_back(ProjectToPixel(cam, pose * p) +
                 Eigen::Vector2d(rng->Normal(0, noise), rng->Normal(0, noise)));
  }
  return px;
}

TEST(Board, CalibrationRecoversIntrinsicsAndRejectsABadView) {
  const Camera truth = testing::TestCamera();
  const BoardSpec board;
  Rng rng(11);
  std::vector<BoardObservation> views;
  for (int i = 0; i < 15; ++i) {
    views.push_back({i, Project(truth, board, RandomPose(&rng, board), kCornerNoisePx, &rng), {}});
  }
  views.push_back({99, Project(truth, board, RandomPose(&rng, board), 4.0, &rng), {}});  // blurred
  CameraCalibrationResult r;
  CameraCalibrationOptions options;
  options.fix_k3 = true;
  const Status st =
      CalibrateCameraFromBoard(views, board, truth.width_px, truth.height_px, options, &r);
  ASSERT_TRUE(st.ok()) << st.message();
  EXPECT_NEAR(r.camera.fx_px / truth.fx_px, 1, kFocalRelTol) << r.BriefReport();
  EXPECT_NEAR(r.camera.fy_px / truth.fy_px, 1, kFocalRelTol);
  EXPECT_NEAR(r.camera.distortion[0], truth.distortion[0], 0.01);
  EXPECT_EQ(r.rejected_frames, std::vector<int>{99});
  EXPECT_EQ(r.used_frames.size(), 15u);
  EXPECT_LT(r.camera.rms_px, 2 * kCornerNoisePx);
  EXPECT_GT(r.camera.intrinsics_std[0], 0);
}

TEST(Board, TooFewViews) {
  const Camera truth = testing::TestCamera();
  const BoardSpec board;
  Rng rng(12);
  std::vector<BoardObservation> views = {
      {0, Project(truth, board, RandomPose(&rng, board), 0.1, &rng), {}}};
  CameraCalibrationResult r;
  const Status st = CalibrateCameraFromBoard(views, board, 1280, 960, {}, &r);
  EXPECT_EQ(st.code(), StatusCode::kInvalidInput);
  EXPECT_NE(st.message().find("board views"), std::string::npos) << st.message();
}

// Renders the board (white margin of one square) through a distortion-free camera, 4x
// supersampled, and checks the detected corners and the board pose.
TEST(Board, DetectsARenderedBoardAndItsPose) {
  Camera cam = testing::TestCamera();
  cam.distortion = {};
  const BoardSpec board;
  constexpr int kTexPx = 40;  // texture pixels per square
  const int sq_x = board.cols + 1, sq_y = board.rows + 1;
  cv::Mat tex((sq_y + 2) * kTexPx, (sq_x + 2) * kTexPx, CV_8UC1, cv::Scalar(255));
  for (int y = 0; y < sq_y; ++y) {
    for (int x = 0; x < sq_x; ++x) {
      if ((x + y) % 2 == 0) {
        tex(cv::Rect((x + 1) * kTexPx, (y + 1) * kTexPx, kTexPx, kTexPx)).setTo(0);
      }
    }
  }
  Rng rng(13);
  const Eigen::Isometry3d pose = RandomPose(&rng, board);
  // Texture pixel (u, v) -> board point ((u / kTexPx - 2) * square, (v / kTexPx - 2) * square);
  // inner corner (0, 0) sits at texture (2 kTexPx, 2 kTexPx). Texture pixel centres: +0.5.
  constexpr int kSs = 4;
  Eigen::Matrix3d k_ss = cam.K();
  k_ss.topRows<2>() *= kSs;
  k_ss(0, 2) = kSs * cam.cx_px + (kSs - 1) / 2.0;
  k_ss(1, 2) = kSs * cam.cy_px + (kSs - 1) / 2.0;
  Eigen::Matrix3d board_from_tex;
  board_from_tex << board.square_m / kTexPx, 0, (0.5 / kTexPx - 2) * board.square_m, 0,
      board.square_m / kTexPx, (0.5 / kTexPx - 2) * board.square_m, 0, 0, 1;
  Eigen::Matrix3d plane_to_cam;
  plane_to_cam << pose.linear().col(0), pose.linear().col(1), pose.translation();
  const Eigen::Matrix3d h = k_ss * plane_to_cam * board_from_tex;
  cv::Mat hcv, big, img;
  cv::eigen2cv(h, hcv);
  cv::warpPerspective(tex, big, hcv, cv::Size(kSs * cam.width_px, kSs * cam.height_px),
                      cv::INTER_LINEAR, cv::BORDER_CONSTANT, cv::Scalar(128));
  cv::resize(big, img, cv::Size(cam.width_px, cam.height_px), 0, 0, cv::INTER_AREA);
  const auto corners = DetectChessboard(img, board);
  ASSERT_TRUE(corners);
  const auto obj = board.ObjectPoints();
  double worst = 0;
  for (size_t i = 0; i < obj.size(); ++i) {
    worst = std::max(worst, ((*corners)[i] - ProjectToPixel(cam, pose * obj[i])).norm());
  }
  EXPECT_LT(worst, kCornerPxTol);
  const Eigen::Isometry3d got = EstimateBoardPose(cam, board, *corners);
  EXPECT_LT((got.translation() - pose.translation()).norm(), 1e-3);
  Plane a = PlaneFromBoardPose(got, 0), b = PlaneFromBoardPose(pose, 0);
  EXPECT_LT(PlaneNormalAngleDeg(a, b), 0.2);
  EXPECT_FALSE(DetectChessboard(cv::Mat(480, 640, CV_8UC1, cv::Scalar(90)), board));
}

}  // namespace
}  // namespace pif
