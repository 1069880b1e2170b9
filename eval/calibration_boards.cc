#include "eval/calibration_boards.h"

#include <algorithm>
#include <cmath>

#include "synth/board.h"

namespace pif {

cv::Mat BoardImage(const PlanarImage& radiance, double white, double noise, Rng* rng) {
  cv::Mat out(radiance.height(), radiance.width(), CV_8UC1);
  for (int y = 0; y < radiance.height(); ++y) {
    for (int x = 0; x < radiance.width(); ++x) {
      const double v = 0.85 * radiance.at(x, y, 0) / white + rng->Normal(0, noise);
      out.at<uint8_t>(y, x) = static_cast<uint8_t>(std::clamp(std::lround(v * 255), 0L, 255L));
    }
  }
  return out;
}

std::optional<Plane> PlaneFromBoardOnTable(const Camera& camera, const SceneTruth& truth,
                                           double noise, Rng* rng) {
  const Chessboard chess;
  const BoardSpec spec = BoardSpec(chess.grid);
  // Board frame: x along the table's x, z into the board (down into the table).
  Eigen::Isometry3d table_from_board = Eigen::Isometry3d::Identity();
  table_from_board.linear() = Eigen::Vector3d(1, -1, -1).asDiagonal();
  table_from_board.translation() = Eigen::Vector3d(-0.5 * (spec.cols - 1) * spec.square_m,
                                                   0.5 * (spec.rows - 1) * spec.square_m, 0);
  const RenderedBoard bv =
      RenderBoard(truth.camera, chess, truth.cam_from_table * table_from_board);
  const cv::Mat img = BoardImage(bv.radiance, chess.white, noise, rng);
  const std::optional<std::vector<Eigen::Vector2d>> corners = DetectChessboard(img, spec);
  if (!corners) return std::nullopt;
  return PlaneFromBoardPose(EstimateBoardPose(camera, spec, *corners), 0.0);
}

Status ChessboardCamera(const SceneTruth& truth, int views, double noise, uint64_t seed,
                        CameraCalibrationResult* result, CalibrationReport* report) {
  const Chessboard chess;  // synth's board: 9 x 7 squares of 25 mm
  const BoardSpec board = BoardSpec(chess.grid);
  const BoardPoseRange range;  // 0.4-0.7 m away, tilted up to 0.7 rad
  Rng rng(seed * 7919 + 1);
  std::vector<BoardObservation> seen;
  double corner_err = 0;
  for (int v = 0; v < views; ++v) {
    const RenderedBoard bv =
        RenderBoard(truth.camera, chess, RandomBoardPoseInView(truth.camera, chess, range, &rng));
    const cv::Mat img = BoardImage(bv.radiance, chess.white, noise, &rng);
    if (const auto c = DetectChessboard(img, board)) {
      seen.push_back({v, *c, {}});
      for (size_t k = 0; k < c->size(); ++k)
        corner_err = std::max(corner_err, ((*c)[k] - bv.corners_px[k]).norm());
    }
  }
  report->board_corner_max_err_px = corner_err;
  report->board_views_found = static_cast<int>(seen.size());
  return CalibrateCameraFromBoard(seen, board, truth.camera.width_px, truth.camera.height_px, {},
                                  result);
}

CharucoFigures CharucoCamera(const SceneTruth& truth, int views, double noise, uint64_t seed) {
  BoardSpec spec;
  spec.type = BoardType::kCharuco;
  spec.cols = 9, spec.rows = 6, spec.square_m = 0.025, spec.marker_m = 0.018;
  constexpr double kTexelsPerM = 8000;
  const TexturedBoard printed = TexturedBoardFromPrint(DrawCharuco(spec, kTexelsPerM), kTexelsPerM);
  const std::vector<Eigen::Vector3d> object = spec.ObjectPoints();
  // Closer, wider and less tilted than the chessboard's, with no check that the board is in view.
  BoardPoseRange range;
  range.max_tilt_rad = 0.6, range.axis_z = 0.2;
  range.min_distance_m = 0.35, range.max_distance_m = 0.65;
  range.max_x_per_distance = 0.3, range.max_y_per_distance = 0.25;
  const Eigen::Vector3d centre_in_board((spec.cols + 1) * spec.square_m / 2,
                                        (spec.rows + 1) * spec.square_m / 2, 0);
  Rng rng(seed * 6007 + 5);
  std::vector<BoardObservation> seen;
  CharucoFigures f;
  double sum = 0;
  int corners = 0;
  for (int v = 0; v < views; ++v) {
    const Eigen::Isometry3d pose = RandomBoardPose(range, centre_in_board, &rng);
    const cv::Mat img =
        BoardImage(RenderTexturedBoard(truth.camera, printed, pose), 1.0, noise, &rng);
    std::optional<BoardObservation> view = DetectCharuco(img, spec);
    if (!view) continue;
    for (size_t i = 0; i < view->ids.size(); ++i) {
      const double e =
          (view->corners_px[i] - ProjectToPixel(truth.camera, pose * object[view->ids[i]])).norm();
      sum += e, f.corner_max_err_px = std::max(f.corner_max_err_px, e), ++corners;
    }
    f.views_partial += view->ids.size() < object.size();
    view->frame = v;
    seen.push_back(std::move(*view));
  }
  f.views_found = static_cast<int>(seen.size());
  f.corner_mean_err_px = corners ? sum / corners : 0.0;
  const Camera& true_cam = truth.camera;
  CameraCalibrationResult cal;
  const Status st =
      CalibrateCameraFromBoard(seen, spec, true_cam.width_px, true_cam.height_px, {}, &cal);
  if (!st.ok()) {
    f.error = st.message();
    return f;
  }
  f.focal_rel_err = std::max(std::abs(cal.camera.fx_px / true_cam.fx_px - 1),
                             std::abs(cal.camera.fy_px / true_cam.fy_px - 1));
  f.principal_point_err_px =
      std::hypot(cal.camera.cx_px - true_cam.cx_px, cal.camera.cy_px - true_cam.cy_px);
  f.camera_rms_px = cal.camera.rms_px;
  return f;
}

}  // namespace pif
