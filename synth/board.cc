#include "synth/board.h"

#include <cmath>

namespace pif {

namespace {

// The radiance of a planar target seen by `camera`: each pixel the mean of n x n sub-pixel rays,
// each `albedo(p)` at its hit point p on the board plane (z = 0) in front of the camera (albedo
// returns the background off the board), else `background`.
template <typename Albedo>
PlanarImage RenderPlane(const Camera& camera, const Eigen::Isometry3d& cam_from_board,
                        int supersample, double background, const Albedo& albedo) {
  PlanarImage out(camera.width_px, camera.height_px, 1);
  const Eigen::Isometry3d board_from_cam = cam_from_board.inverse();
  const Eigen::Vector3d eye = board_from_cam.translation();
  const int n = std::max(1, supersample);
  for (int y = 0; y < camera.height_px; ++y) {
    for (int x = 0; x < camera.width_px; ++x) {
      double sum = 0.0;
      for (int sy = 0; sy < n; ++sy) {
        for (int sx = 0; sx < n; ++sx) {
          const Eigen::Vector2d px(x + (sx + 0.5) / n - 0.5, y + (sy + 0.5) / n - 0.5);
          const Eigen::Vector3d d = board_from_cam.linear() * PixelToRay(camera, px).dir_in_cam;
          double value = background;
          if (d.z() != 0.0) {
            const double t = -eye.z() / d.z();
            if (t > 0) value = albedo(eye + t * d);
          }
          sum += value;
        }
      }
      out.at(x, y, 0) = static_cast<float>(sum / (n * n));
    }
  }
  return out;
}

}  // namespace

RenderedBoard RenderBoard(const Camera& camera, const Chessboard& board,
                          const Eigen::Isometry3d& cam_from_board) {
  RenderedBoard view;
  const BoardGrid& g = board.grid;
  const double s = g.square_m;
  const double x0 = -s - board.margin_m, x1 = g.cols * s + board.margin_m;
  const double y0 = -s - board.margin_m, y1 = g.rows * s + board.margin_m;
  view.radiance = RenderPlane(camera, cam_from_board, board.supersample, board.background,
                              [&](const Eigen::Vector3d& p) {
                                if (p.x() < x0 || p.x() > x1 || p.y() < y0 || p.y() > y1) {
                                  return board.background;
                                }
                                // Squares: column i covers [(i-1) s, i s), row j likewise; (0,0)
                                // black.
                                const int i = static_cast<int>(std::floor(p.x() / s)) + 1;
                                const int j = static_cast<int>(std::floor(p.y() / s)) + 1;
                                const bool inside = i >= 0 && i <= g.cols && j >= 0 && j <= g.rows;
                                return inside && ((i + j) % 2 == 0) ? board.black : board.white;
                              });
  view.corners_in_board = g.InnerCorners();
  for (const Eigen::Vector3d& corner : view.corners_in_board)
    view.corners_px.push_back(ProjectToPixel(camera, cam_from_board * corner));
  return view;
}

TexturedBoard TexturedBoardFromPrint(const cv::Mat& print8, double texels_per_m, double black,
                                     double white) {
  TexturedBoard t;
  t.texels_per_m = texels_per_m;
  t.albedo = PlanarImage(print8.cols, print8.rows, 1);
  for (int y = 0; y < print8.rows; ++y) {
    for (int x = 0; x < print8.cols; ++x) {
      t.albedo.at(x, y, 0) =
          static_cast<float>(black + (white - black) * print8.at<uint8_t>(y, x) / 255.0);
    }
  }
  return t;
}

PlanarImage RenderTexturedBoard(const Camera& camera, const TexturedBoard& board,
                                const Eigen::Isometry3d& cam_from_board) {
  const double w = board.albedo.width() / board.texels_per_m;
  const double h = board.albedo.height() / board.texels_per_m;
  const double m = board.margin_m;
  return RenderPlane(
      camera, cam_from_board, board.supersample, board.background,
      [&](const Eigen::Vector3d& p) -> double {
        if (p.x() < -m || p.x() > w + m || p.y() < -m || p.y() > h + m) {
          return board.background;
        }
        const int i = static_cast<int>(std::floor(p.x() * board.texels_per_m));
        const int j = static_cast<int>(std::floor(p.y() * board.texels_per_m));
        if (i < 0 || j < 0 || i >= board.albedo.width() || j >= board.albedo.height())
          return board.margin_albedo;
        return board.albedo.at(i, j, 0);
      });
}

Eigen::Isometry3d PlaceBoard(const Chessboard& board, double distance_m, double tilt_x_rad,
                             double tilt_y_rad, double dx_m, double dy_m) {
  const Eigen::Vector3d center_in_board = board.grid.Centre();
  Eigen::Isometry3d cam_from_board = Eigen::Isometry3d::Identity();
  cam_from_board.linear() = (Eigen::AngleAxisd(tilt_y_rad, Eigen::Vector3d::UnitY()) *
                             Eigen::AngleAxisd(tilt_x_rad, Eigen::Vector3d::UnitX()))
                                .toRotationMatrix();
  cam_from_board.translation() =
      Eigen::Vector3d(dx_m, dy_m, distance_m) - cam_from_board.linear() * center_in_board;
  return cam_from_board;
}

Eigen::Isometry3d RandomBoardPose(const BoardPoseRange& range,
                                  const Eigen::Vector3d& centre_in_board, Rng* rng) {
  const Eigen::Vector3d axis(rng->Uniform(-1, 1), rng->Uniform(-1, 1),
                             rng->Uniform(-range.axis_z, range.axis_z));
  Eigen::Isometry3d cam_from_board = Eigen::Isometry3d::Identity();
  cam_from_board.linear() =
      Eigen::AngleAxisd(rng->Uniform(range.min_tilt_rad, range.max_tilt_rad), axis.normalized())
          .toRotationMatrix();
  const double z = rng->Uniform(range.min_distance_m, range.max_distance_m);
  const Eigen::Vector3d centre_in_cam(
      rng->Uniform(-range.max_x_per_distance, range.max_x_per_distance) * z,
      rng->Uniform(-range.max_y_per_distance, range.max_y_per_distance) * z, z);
  cam_from_board.translation() = centre_in_cam - cam_from_board.linear() * centre_in_board;
  return cam_from_board;
}

Eigen::Isometry3d RandomBoardPoseInView(const Camera& camera, const Chessboard& board,
                                        const BoardPoseRange& range, Rng* rng) {
  const BoardGrid& g = board.grid;
  for (;;) {
    const Eigen::Isometry3d cam_from_board = RandomBoardPose(range, g.Centre(), rng);
    bool inside = true;
    for (double u : {-2.0, g.cols + 1.0}) {
      for (double v : {-2.0, g.rows + 1.0}) {
        const Eigen::Vector3d p =
            cam_from_board * Eigen::Vector3d(u * g.square_m, v * g.square_m, 0);
        if (p.z() <= 0.1) {
          inside = false;
          continue;
        }
        const Eigen::Vector2d px = ProjectToPixel(camera, p);
        inside &= px.x() > 5 && px.y() > 5 && px.x() < camera.width_px - 6 &&
                  px.y() < camera.height_px - 6;
      }
    }
    if (inside) return cam_from_board;
  }
}

}  // namespace pif
