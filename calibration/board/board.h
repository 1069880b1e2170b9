#pragma once
// Camera intrinsics from chessboard or ChArUco views (OpenCV's calibrateCamera, Zhang 2000), with
// per-view errors and bad views rejected; the pose of a board lying on the table. A ChArUco board
// (OpenCV aruco: markers in the white squares) is found when only part of it is in view or part is
// occluded, and each corner carries its id.

#include <Eigen/Geometry>
#include <opencv2/core/mat.hpp>
#include <optional>
#include <string>
#include <vector>

#include "geometry/board_grid.h"
#include "geometry/camera.h"
#include "pif/util/status.h"

namespace pif {

// What is printed on the board.
enum class BoardType {
  kChessboard,  // plain squares; the whole board must be in view
  kCharuco,     // OpenCV ChArUco: squares with ArUco markers in the white ones
};

// A calibration board: its grid (inner corners cols x rows, square side in metres), and for
// ChArUco also the marker side and the ArUco dictionary.
struct BoardSpec : BoardGrid {
  BoardSpec() = default;
  // A plain chessboard of this grid (e.g. the one the synthetic camera draws).
  explicit BoardSpec(const BoardGrid& grid) : BoardGrid(grid) {}

  BoardType type = BoardType::kChessboard;
  double marker_m = 0.018;                  // ChArUco marker side, metres (< square_m)
  std::string dictionary = "DICT_5X5_100";  // ChArUco marker dictionary (OpenCV's name)

  bool Check(std::string* why) const;
  // The corners in the board frame (z = 0), row by row: corner id i is element i. Chessboard:
  // origin at the first inner corner; ChArUco: at the board's outer corner (OpenCV's frame).
  std::vector<Eigen::Vector3d> ObjectPoints() const;
};

// The ArUco dictionary id of an OpenCV name such as "DICT_5X5_100"; -1 if unknown.
int ArucoDictionaryId(const std::string& name);

// The inner corners of a chessboard in an 8-bit grey image, refined to sub-pixel accuracy; nullopt
// if the whole board is not found.
std::optional<std::vector<Eigen::Vector2d>> DetectChessboard(const cv::Mat& gray8,
                                                             const BoardSpec& board);

// One view of the board: which frame it came from and its corners in pixels, with their ids
// (indices into BoardSpec::ObjectPoints; empty: every corner, in order).
struct BoardObservation {
  int frame = 0;
  std::vector<Eigen::Vector2d> corners_px;
  std::vector<int> ids;
};

// The ChArUco corners in an 8-bit grey image (markers detected, corners interpolated and refined
// to sub-pixel accuracy), with their ids; nullopt if fewer than `min_corners` are found.
std::optional<BoardObservation> DetectCharuco(const cv::Mat& gray8, const BoardSpec& board,
                                              int min_corners = 6);

// The board's corners in an image of either type (a chessboard only when whole).
std::optional<BoardObservation> DetectBoard(const cv::Mat& gray8, const BoardSpec& board);

// An image of the ChArUco board as printed, `px_per_m` pixels per metre, the board frame's origin
// at pixel (0, 0)'s corner (x right, y down), no margin.
cv::Mat DrawCharuco(const BoardSpec& board, double px_per_m);

// Options of CalibrateCameraFromBoard.
struct CameraCalibrationOptions {
  int min_views = 4;             // views needed after rejection
  double max_view_rms_px = 1.0;  // a view with a larger RMS reprojection error is rejected...
  double reject_factor = 3.0;    // ...when it is also this many times the median view RMS
  bool fix_k3 = true;            // hold k3 at 0 (the usual choice for non-fisheye lenses)
  bool fix_tangential = false;   // hold p1, p2 at 0

  bool Check(std::string* why) const;
};

// The outcome of a board calibration.
struct CameraCalibrationResult {
  Camera camera;                                  // intrinsics, distortion, their std, rms_px
  std::vector<int> used_frames;                   // frames of the views kept
  std::vector<double> view_rms_px;                // RMS reprojection error of each kept view
  std::vector<int> rejected_frames;               // frames of the views rejected
  std::vector<Eigen::Isometry3d> cam_from_board;  // pose of each kept view

  std::string BriefReport() const;
};

// Calibrates intrinsics and distortion from board views of a width x height camera. Fails
// (InvalidInput) when fewer than options.min_views views remain.
Status CalibrateCameraFromBoard(const std::vector<BoardObservation>& views, const BoardSpec& board,
                                int width_px, int height_px,
                                const CameraCalibrationOptions& options,
                                CameraCalibrationResult* result);

// The pose of the board in one view for a known camera (OpenCV solvePnP, iterative).
Eigen::Isometry3d EstimateBoardPose(const Camera& camera, const BoardSpec& board,
                                    const std::vector<Eigen::Vector2d>& corners_px,
                                    const std::vector<int>& ids = {});

}  // namespace pif
