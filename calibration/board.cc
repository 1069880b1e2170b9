#include "calibration/board.h"

#include <algorithm>
#include <opencv2/calib3d.hpp>
#include <opencv2/core/eigen.hpp>
#include <opencv2/imgproc.hpp>
#include <sstream>

namespace pif {

bool BoardSpec::Check(std::string* why) const {
  if (cols < 3 || rows < 3) return *why = "board needs >= 3 x 3 inner corners", false;
  if (!(square_m > 0)) return *why = "board square size must be > 0", false;
  return true;
}

std::vector<Eigen::Vector3d> BoardSpec::ObjectPoints() const {
  std::vector<Eigen::Vector3d> pts;
  for (int r = 0; r < rows; ++r) {
    for (int c = 0; c < cols; ++c) pts.emplace_back(c * square_m, r * square_m, 0.0);
  }
  return pts;
}

bool CameraCalibrationOptions::Check(std::string* why) const {
  if (min_views < 3) return *why = "camera.min_views must be >= 3", false;
  if (!(max_view_rms_px > 0)) return *why = "camera.max_view_rms_px must be > 0", false;
  if (!(reject_factor >= 1)) return *why = "camera.reject_factor must be >= 1", false;
  return true;
}

std::optional<std::vector<Eigen::Vector2d>> DetectChessboard(const cv::Mat& gray8,
                                                             const BoardSpec& board) {
  std::vector<cv::Point2f> corners;
  const cv::Size size(board.cols, board.rows);
  if (!cv::findChessboardCorners(gray8, size, corners,
                                 cv::CALIB_CB_ADAPTIVE_THRESH | cv::CALIB_CB_NORMALIZE_IMAGE)) {
    return std::nullopt;
  }
  cv::cornerSubPix(gray8, corners, cv::Size(5, 5), cv::Size(-1, -1),
                   cv::TermCriteria(cv::TermCriteria::EPS + cv::TermCriteria::COUNT, 50, 1e-4));
  std::vector<Eigen::Vector2d> out;
  for (const auto& p : corners) out.emplace_back(p.x, p.y);
  return out;
}

std::string CameraCalibrationResult::BriefReport() const {
  std::ostringstream s;
  s << "fx " << camera.fx_px << " fy " << camera.fy_px << " cx " << camera.cx_px << " cy "
    << camera.cy_px << " px, rms " << camera.rms_px << " px over " << used_frames.size()
    << " views, " << rejected_frames.size() << " rejected";
  return s.str();
}

namespace {

// One calibrateCamera run over `views`; fills everything but the frame lists.
void RunCalibration(const std::vector<BoardObservation>& views, const BoardSpec& board,
                    int width_px, int height_px, const CameraCalibrationOptions& options,
                    CameraCalibrationResult* result) {
  std::vector<cv::Point3f> obj;
  for (const auto& p : board.ObjectPoints()) obj.emplace_back(p.x(), p.y(), p.z());
  std::vector<std::vector<cv::Point3f>> object_points(views.size(), obj);
  std::vector<std::vector<cv::Point2f>> image_points;
  for (const BoardObservation& v : views) {
    std::vector<cv::Point2f> pts;
    for (const auto& p : v.corners_px) pts.emplace_back(p.x(), p.y());
    image_points.push_back(std::move(pts));
  }
  cv::Mat k, d, std_intr, std_extr, per_view;
  std::vector<cv::Mat> rvecs, tvecs;
  int flags = 0;
  if (options.fix_k3) flags |= cv::CALIB_FIX_K3;
  if (options.fix_tangential) flags |= cv::CALIB_ZERO_TANGENT_DIST;
  const cv::TermCriteria criteria(cv::TermCriteria::COUNT + cv::TermCriteria::EPS, 200, 1e-12);
  Camera& c = result->camera;
  c = Camera();
  c.rms_px = cv::calibrateCamera(object_points, image_points, cv::Size(width_px, height_px), k, d,
                                 rvecs, tvecs, std_intr, std_extr, per_view, flags, criteria);
  c.width_px = width_px;
  c.height_px = height_px;
  c.fx_px = k.at<double>(0, 0);
  c.fy_px = k.at<double>(1, 1);
  c.cx_px = k.at<double>(0, 2);
  c.cy_px = k.at<double>(1, 2);
  for (int i = 0; i < 5; ++i) c.distortion[i] = d.at<double>(i);
  for (int i = 0; i < 4; ++i) c.intrinsics_std[i] = std_intr.at<double>(i);
  for (int i = 0; i < 5; ++i) c.distortion_std[i] = std_intr.at<double>(4 + i);
  result->view_rms_px.assign(per_view.begin<double>(), per_view.end<double>());
  result->cam_from_board.clear();
  for (size_t i = 0; i < views.size(); ++i) {
    cv::Mat r;
    cv::Rodrigues(rvecs[i], r);
    Eigen::Matrix3d re;
    Eigen::Vector3d te;
    cv::cv2eigen(r, re);
    cv::cv2eigen(tvecs[i], te);
    Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
    pose.linear() = re;
    pose.translation() = te;
    result->cam_from_board.push_back(pose);
  }
}

}  // namespace

Status CalibrateCameraFromBoard(const std::vector<BoardObservation>& views, const BoardSpec& board,
                                int width_px, int height_px,
                                const CameraCalibrationOptions& options,
                                CameraCalibrationResult* result) {
  constexpr int kMaxRounds = 3;  // rejection rounds; one usually suffices
  const auto too_few = [&](size_t n) {
    return Status::InvalidInput("camera calibration: only " + std::to_string(n) +
                                " usable board views (need " + std::to_string(options.min_views) +
                                "); capture more frames showing the whole board");
  };
  std::vector<BoardObservation> kept = views;
  *result = CameraCalibrationResult();
  for (int round = 0; round < kMaxRounds; ++round) {
    if (static_cast<int>(kept.size()) < options.min_views) return too_few(kept.size());
    RunCalibration(kept, board, width_px, height_px, options, result);
    std::vector<double> sorted = result->view_rms_px;
    std::nth_element(sorted.begin(), sorted.begin() + sorted.size() / 2, sorted.end());
    const double limit =
        std::max(options.max_view_rms_px, options.reject_factor * sorted[sorted.size() / 2]);
    std::vector<BoardObservation> next;
    for (size_t i = 0; i < kept.size(); ++i) {
      if (result->view_rms_px[i] > limit) {
        result->rejected_frames.push_back(kept[i].frame);
      } else {
        next.push_back(kept[i]);
      }
    }
    if (next.size() == kept.size()) break;
    kept = std::move(next);
    if (round + 1 == kMaxRounds) {
      if (static_cast<int>(kept.size()) < options.min_views) return too_few(kept.size());
      RunCalibration(kept, board, width_px, height_px, options, result);
    }
  }
  result->used_frames.clear();
  for (const BoardObservation& v : kept) result->used_frames.push_back(v.frame);
  std::sort(result->rejected_frames.begin(), result->rejected_frames.end());
  return Status::Ok();
}

Eigen::Isometry3d BoardPose(const Camera& camera, const BoardSpec& board,
                            const std::vector<Eigen::Vector2d>& corners_px) {
  std::vector<cv::Point3d> obj;
  for (const auto& p : board.ObjectPoints()) obj.emplace_back(p.x(), p.y(), p.z());
  std::vector<cv::Point2d> img;
  for (const auto& p : corners_px) img.emplace_back(p.x(), p.y());
  cv::Mat k;
  cv::eigen2cv(camera.K(), k);
  const cv::Mat d(1, 5, CV_64F, const_cast<double*>(camera.distortion.data()));
  cv::Mat rvec, tvec, r;
  cv::solvePnP(obj, img, k, d, rvec, tvec, false, cv::SOLVEPNP_ITERATIVE);
  cv::Rodrigues(rvec, r);
  Eigen::Matrix3d re;
  Eigen::Vector3d te;
  cv::cv2eigen(r, re);
  cv::cv2eigen(tvec, te);
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.linear() = re;
  pose.translation() = te;
  return pose;
}

}  // namespace pif
