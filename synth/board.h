#pragma once
// A chessboard for camera calibration, rendered at any pose through the scene's camera (with its
// distortion) under uniform light, anti-aliased by supersampling, with its true corner pixels.
// Board frame: origin at the first inner corner, x along columns, y along rows, z into the board.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <opencv2/core/mat.hpp>
#include <vector>

#include "geometry/board_grid.h"
#include "geometry/camera.h"
#include "pif/image.h"
#include "pif/util/random.h"

namespace pif {

// A chessboard as the synthetic camera draws it: its grid and how it looks.
struct Chessboard {
  BoardGrid grid{8, 6, 0.025};  // inner corners (9 x 7 squares of 25 mm)
  double margin_m = 0.02;       // white border around the squares, metres
  double black = 0.05;          // albedo of black squares
  double white = 0.85;          // albedo of white squares and border
  double background = 0.3;      // radiance where the board is not
  int supersample = 4;          // samples per pixel side (anti-aliasing)
};

// A rendered board view.
struct RenderedBoard {
  PlanarImage radiance;                     // 1 plane: radiance (white square = `white`)
  std::vector<Eigen::Vector2d> corners_px;  // inner corners row by row, through the distortion;
                                            // empty entries never happen: off-image corners are
                                            // listed with their (outside) pixel
  std::vector<Eigen::Vector3d> corners_in_board;  // metres, z = 0
};

// Renders `board` seen by `camera` at pose cam_from_board.
RenderedBoard RenderBoard(const Camera& camera, const Chessboard& board,
                          const Eigen::Isometry3d& cam_from_board);

// A planar target whose albedo is an image, e.g. a ChArUco board drawn by OpenCV. Texel (i, j)
// covers board x in [i, i + 1) / texels_per_m and y in [j, j + 1) / texels_per_m (x right and y
// down the image, z into the board), the board frame of OpenCV's drawn boards; white paper of
// `margin_m` around it.
struct TexturedBoard {
  PlanarImage albedo;           // one plane, 0..1
  double texels_per_m = 2e4;    // texture resolution (20 texels per mm)
  double margin_m = 0.02;       // white border around the texture, metres
  double margin_albedo = 0.85;  // albedo of that border
  double background = 0.3;      // radiance where the board is not
  int supersample = 4;          // samples per pixel side (anti-aliasing)
};

// A textured board from an 8-bit print (e.g. calibration's DrawCharuco): grey level g becomes the
// albedo black + (white - black) g / 255.
TexturedBoard TexturedBoardFromPrint(const cv::Mat& print8, double texels_per_m,
                                     double black = 0.05, double white = 0.85);

// Renders a textured board seen by `camera` at pose cam_from_board: 1 plane of radiance (albedo
// under unit light).
PlanarImage RenderTexturedBoard(const Camera& camera, const TexturedBoard& board,
                                const Eigen::Isometry3d& cam_from_board);

// Places the board (returns cam_from_board) with the centre of its inner corners at `distance_m`
// in front of the camera, tilted by (tilt_x_rad, tilt_y_rad) and offset laterally by (dx_m, dy_m):
// a helper to sweep many calibration views.
Eigen::Isometry3d PlaceBoard(const Chessboard& board, double distance_m, double tilt_x_rad,
                             double tilt_y_rad, double dx_m, double dy_m);

// The ranges of a random board pose: a rotation by an angle in [min_tilt_rad, max_tilt_rad) about
// an axis drawn in [-1, 1) x [-1, 1) x [-axis_z, axis_z) (camera frame), and the board's centre at
// depth [min_distance_m, max_distance_m) and lateral offset up to max_x/y_per_distance x depth.
struct BoardPoseRange {
  double min_tilt_rad = 0.15;        // rotation angle, radians
  double max_tilt_rad = 0.7;         // radians
  double axis_z = 0.3;               // the rotation axis's z bound before normalising (x, y: 1)
  double min_distance_m = 0.4;       // depth of the board's centre, metres
  double max_distance_m = 0.7;       // metres
  double max_x_per_distance = 0.25;  // |x| of the centre over its depth
  double max_y_per_distance = 0.18;  // |y| of the centre over its depth
};

// A random cam_from_board drawn from `range` (5 draws of `rng`: axis, angle, depth, x, y) that puts
// the board point `centre_in_board` (metres) at the drawn centre; no check that it is in view.
Eigen::Isometry3d RandomBoardPose(const BoardPoseRange& range,
                                  const Eigen::Vector3d& centre_in_board, Rng* rng);

// Random poses of the chessboard (centre of its inner corners) drawn until the board with a margin
// of two squares around its inner corners lies in front of `camera` (depth > 0.1 m) and projects
// inside the image with 5 px to spare: a random calibration view.
Eigen::Isometry3d RandomBoardPoseInView(const Camera& camera, const Chessboard& board,
                                        const BoardPoseRange& range, Rng* rng);

}  // namespace pif
