#include "synth/board.h"

#include <cmath>

namespace pif {

RenderedBoard RenderBoard(const CameraModel& camera, const Chessboard& board,
                          const Eigen::Isometry3d& cam_from_board) {
  RenderedBoard view;
  view.radiance = PlanarImage(camera.width, camera.height, 1);
  const Eigen::Isometry3d board_from_cam = cam_from_board.inverse();
  const Eigen::Vector3d eye = board_from_cam.translation();
  const double s = board.square_m;
  const double x0 = -s - board.margin_m, x1 = (board.squares_x - 1) * s + board.margin_m;
  const double y0 = -s - board.margin_m, y1 = (board.squares_y - 1) * s + board.margin_m;
  const int n = std::max(1, board.supersample);
  for (int y = 0; y < camera.height; ++y) {
    for (int x = 0; x < camera.width; ++x) {
      double sum = 0.0;
      for (int sy = 0; sy < n; ++sy) {
        for (int sx = 0; sx < n; ++sx) {
          const Eigen::Vector2d px(x + (sx + 0.5) / n - 0.5, y + (sy + 0.5) / n - 0.5);
          const Eigen::Vector3d d = board_from_cam.linear() * camera.PixelRay(px);
          double value = board.background;
          if (d.z() != 0.0) {
            const double t = -eye.z() / d.z();
            const Eigen::Vector3d p = eye + t * d;
            if (t > 0 && p.x() >= x0 && p.x() <= x1 && p.y() >= y0 && p.y() <= y1) {
              // Squares: column i covers [(i-1) s, i s), row j likewise; (0,0) black.
              const int i = static_cast<int>(std::floor(p.x() / s)) + 1;
              const int j = static_cast<int>(std::floor(p.y() / s)) + 1;
              const bool inside = i >= 0 && i < board.squares_x && j >= 0 && j < board.squares_y;
              value = inside && ((i + j) % 2 == 0) ? board.black : board.white;
            }
          }
          sum += value;
        }
      }
      view.radiance.at(x, y, 0) = static_cast<float>(sum / (n * n));
    }
  }
  for (int j = 0; j < board.squares_y - 1; ++j) {
    for (int i = 0; i < board.squares_x - 1; ++i) {
      const Eigen::Vector3d corner(i * s, j * s, 0.0);
      view.corners_in_board.push_back(corner);
      view.corners_px.push_back(camera.Project(cam_from_board * corner));
    }
  }
  return view;
}

PlanarImage RenderTexturedBoard(const CameraModel& camera, const TexturedBoard& board,
                                const Eigen::Isometry3d& cam_from_board) {
  PlanarImage out(camera.width, camera.height, 1);
  const Eigen::Isometry3d board_from_cam = cam_from_board.inverse();
  const Eigen::Vector3d eye = board_from_cam.translation();
  const double w = board.albedo.width() / board.texels_per_m;
  const double h = board.albedo.height() / board.texels_per_m;
  const int n = std::max(1, board.supersample);
  for (int y = 0; y < camera.height; ++y) {
    for (int x = 0; x < camera.width; ++x) {
      double sum = 0.0;
      for (int sy = 0; sy < n; ++sy) {
        for (int sx = 0; sx < n; ++sx) {
          const Eigen::Vector2d px(x + (sx + 0.5) / n - 0.5, y + (sy + 0.5) / n - 0.5);
          const Eigen::Vector3d d = board_from_cam.linear() * camera.PixelRay(px);
          double value = board.background;
          const double t = d.z() != 0.0 ? -eye.z() / d.z() : -1.0;
          const Eigen::Vector3d p = eye + t * d;
          if (t > 0 && p.x() >= -board.margin_m && p.x() <= w + board.margin_m &&
              p.y() >= -board.margin_m && p.y() <= h + board.margin_m) {
            value = board.margin_albedo;
            const int i = static_cast<int>(std::floor(p.x() * board.texels_per_m));
            const int j = static_cast<int>(std::floor(p.y() * board.texels_per_m));
            if (i >= 0 && j >= 0 && i < board.albedo.width() && j < board.albedo.height()) {
              value = board.albedo.at(i, j, 0);
            }
          }
          sum += value;
        }
      }
      out.at(x, y, 0) = static_cast<float>(sum / (n * n));
    }
  }
  return out;
}

Eigen::Isometry3d BoardPose(const Chessboard& board, double distance_m, double tilt_x_rad,
                            double tilt_y_rad, double dx_m, double dy_m) {
  const Eigen::Vector3d center_in_board(0.5 * (board.squares_x - 2) * board.square_m,
                                        0.5 * (board.squares_y - 2) * board.square_m, 0.0);
  Eigen::Isometry3d cam_from_board = Eigen::Isometry3d::Identity();
  cam_from_board.linear() = (Eigen::AngleAxisd(tilt_y_rad, Eigen::Vector3d::UnitY()) *
                             Eigen::AngleAxisd(tilt_x_rad, Eigen::Vector3d::UnitX()))
                                .toRotationMatrix();
  cam_from_board.translation() =
      Eigen::Vector3d(dx_m, dy_m, distance_m) - cam_from_board.linear() * center_in_board;
  return cam_from_board;
}

}  // namespace pif
