#include "calibration/board/board.h"

#include <algorithm>
#include <opencv2/aruco/charuco.hpp>
#include <opencv2/calib3d.hpp>
#include <opencv2/core/eigen.hpp>
#include <opencv2/imgproc.hpp>
#include <sstream>

namespace pif {

namespace {

// The OpenCV ChArUco board of a spec (the spec checked).
cv::Ptr<cv::aruco::CharucoBoard> MakeCharuco(const BoardSpec& b) {
  return cv::aruco::CharucoBoard::create(
      b.cols + 1, b.rows + 1, static_cast<float>(b.square_m), static_cast<float>(b.marker_m),
      cv::aruco::getPredefinedDictionary(ArucoDictionaryId(b.dictionary)));
}

}  // namespace

namespace {

// An OpenCV predefined ArUco dictionary: name, id, markers.
struct ArucoDictionary {
  const char* name;
  int id;
  int markers;
};

constexpr ArucoDictionary kDictionaries[] = {
    {"DICT_4X4_50", cv::aruco::DICT_4X4_50, 50},
    {"DICT_4X4_100", cv::aruco::DICT_4X4_100, 100},
    {"DICT_4X4_250", cv::aruco::DICT_4X4_250, 250},
    {"DICT_4X4_1000", cv::aruco::DICT_4X4_1000, 1000},
    {"DICT_5X5_50", cv::aruco::DICT_5X5_50, 50},
    {"DICT_5X5_100", cv::aruco::DICT_5X5_100, 100},
    {"DICT_5X5_250", cv::aruco::DICT_5X5_250, 250},
    {"DICT_5X5_1000", cv::aruco::DICT_5X5_1000, 1000},
    {"DICT_6X6_50", cv::aruco::DICT_6X6_50, 50},
    {"DICT_6X6_100", cv::aruco::DICT_6X6_100, 100},
    {"DICT_6X6_250", cv::aruco::DICT_6X6_250, 250},
    {"DICT_6X6_1000", cv::aruco::DICT_6X6_1000, 1000},
    {"DICT_7X7_50", cv::aruco::DICT_7X7_50, 50},
    {"DICT_7X7_100", cv::aruco::DICT_7X7_100, 100},
    {"DICT_7X7_250", cv::aruco::DICT_7X7_250, 250},
    {"DICT_7X7_1000", cv::aruco::DICT_7X7_1000, 1000},
    {"DICT_ARUCO_ORIGINAL", cv::aruco::DICT_ARUCO_ORIGINAL, 1024}};

const ArucoDictionary* FindDictionary(const std::string& name) {
  for (const ArucoDictionary& d : kDictionaries) {
    if (name == d.name) return &d;
  }
  return nullptr;
}

}  // namespace

int ArucoDictionaryId(const std::string& name) {
  const ArucoDictionary* d = FindDictionary(name);
  return d ? d->id : -1;
}

bool BoardSpec::Check(std::string* why) const {
  if (cols < 3 || rows < 3) return *why = "board needs >= 3 x 3 inner corners", false;
  if (!(square_m > 0)) return *why = "board square size must be > 0", false;
  if (type == BoardType::kCharuco) {
    if (!(marker_m > 0 && marker_m < square_m)) {
      return *why = "ChArUco marker size must be > 0 and smaller than the square", false;
    }
    const ArucoDictionary* d = FindDictionary(dictionary);
    if (!d)
      return *why = "unknown ArUco dictionary '" + dictionary + "' (e.g. DICT_5X5_100)", false;
    const int markers = ((cols + 1) * (rows + 1)) / 2;
    if (markers > d->markers) {
      return *why = "the board needs " + std::to_string(markers) + " markers but " + dictionary +
                    " has " + std::to_string(d->markers) + "; use a larger dictionary",
             false;
    }
  }
  return true;
}

std::vector<Eigen::Vector3d> BoardSpec::ObjectPoints() const {
  std::vector<Eigen::Vector3d> pts;
  if (type == BoardType::kCharuco) {
    const cv::Ptr<cv::aruco::CharucoBoard> board = MakeCharuco(*this);
    for (const cv::Point3f& p : board->chessboardCorners) pts.emplace_back(p.x, p.y, p.z);
    return pts;
  }
  return InnerCorners();
}

std::optional<BoardObservation> DetectCharuco(const cv::Mat& gray8, const BoardSpec& board,
                                              int min_corners) {
  const cv::Ptr<cv::aruco::CharucoBoard> charuco = MakeCharuco(board);
  std::vector<std::vector<cv::Point2f>> marker_corners;
  std::vector<int> marker_ids;
  cv::aruco::detectMarkers(gray8, charuco->dictionary, marker_corners, marker_ids);
  if (marker_ids.empty()) return std::nullopt;
  std::vector<cv::Point2f> corners;
  std::vector<int> ids;
  cv::aruco::interpolateCornersCharuco(marker_corners, marker_ids, gray8, charuco, corners, ids);
  if (static_cast<int>(ids.size()) < min_corners) return std::nullopt;
  // OpenCV 4.6 returns these corners +0.5 px off (it shifts them around its cornerSubPix call;
  // opencv/opencv#25539, fixed upstream in 2026): refine them again in OpenCV's own pixel
  // convention, where cornerSubPix converges to the saddle point from any start in its window.
  const int half = 3;  // cornerSubPix half-window, px: ChArUco markers sit close to the corners
  cv::cornerSubPix(gray8, corners, cv::Size(half, half), cv::Size(-1, -1),
                   cv::TermCriteria(cv::TermCriteria::EPS + cv::TermCriteria::COUNT, 50, 1e-4));
  BoardObservation view;
  for (size_t i = 0; i < ids.size(); ++i) {
    view.corners_px.emplace_back(corners[i].x, corners[i].y);
    view.ids.push_back(ids[i]);
  }
  return view;
}

std::optional<BoardObservation> DetectBoard(const cv::Mat& gray8, const BoardSpec& board) {
  if (board.type == BoardType::kCharuco) return DetectCharuco(gray8, board);
  const auto corners = DetectChessboard(gray8, board);
  if (!corners) return std::nullopt;
  BoardObservation view;
  view.corners_px = *corners;
  return view;
}

cv::Mat DrawCharuco(const BoardSpec& board, double px_per_m) {
  cv::Mat img;
  const cv::Size size(static_cast<int>(std::lround((board.cols + 1) * board.square_m * px_per_m)),
                      static_cast<int>(std::lround((board.rows + 1) * board.square_m * px_per_m)));
  MakeCharuco(board)->draw(size, img, 0, 1);
  return img;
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
  const std::vector<Eigen::Vector3d> all = board.ObjectPoints();
  std::vector<std::vector<cv::Point3f>> object_points;
  std::vector<std::vector<cv::Point2f>> image_points;
  for (const BoardObservation& v : views) {
    std::vector<cv::Point3f> obj;
    std::vector<cv::Point2f> pts;
    for (size_t i = 0; i < v.corners_px.size(); ++i) {
      const Eigen::Vector3d& o = all.at(v.ids.empty() ? i : v.ids[i]);
      obj.emplace_back(o.x(), o.y(), o.z());
      pts.emplace_back(v.corners_px[i].x(), v.corners_px[i].y());
    }
    object_points.push_back(std::move(obj));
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

Eigen::Isometry3d EstimateBoardPose(const Camera& camera, const BoardSpec& board,
                                    const std::vector<Eigen::Vector2d>& corners_px,
                                    const std::vector<int>& ids) {
  const std::vector<Eigen::Vector3d> all = board.ObjectPoints();
  std::vector<cv::Point3d> obj;
  std::vector<cv::Point2d> img;
  for (size_t i = 0; i < corners_px.size(); ++i) {
    const Eigen::Vector3d& o = all.at(ids.empty() ? i : ids[i]);
    obj.emplace_back(o.x(), o.y(), o.z());
    img.emplace_back(corners_px[i].x(), corners_px[i].y());
  }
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
