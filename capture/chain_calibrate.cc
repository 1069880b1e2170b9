#include "capture/chain_calibrate.h"

#include <algorithm>
#include <optional>

#include "calibration/image_io.h"
#include "calibration/radiometry/radiometry.h"

namespace pif {
namespace {

// The number of spheres the user says the scene holds; 0: not said.
int ExpectedSpheres(const RigSpheresOptions& o) {
  if (o.spheres > 0) return o.spheres;
  const size_t listed = std::max(o.radius_m.size(), o.kinds.size());
  return listed > 1 ? static_cast<int>(listed) : 0;
}

// The detected spheres with the user's radii and kinds, left to right.
Status MakeGuesses(const std::vector<DetectedSphere>& found, const RigSpheresOptions& o,
                   std::vector<SphereGuess>* guesses) {
  const size_t n = found.size();
  if (o.radius_m.size() != 1 && o.radius_m.size() != n) {
    return Status::InvalidInput("found " + std::to_string(n) + " spheres but --radius-mm has " +
                                std::to_string(o.radius_m.size()) +
                                " values; give one for all or one per sphere, left to right");
  }
  if (!o.kinds.empty() && o.kinds.size() != n) {
    return Status::InvalidInput("found " + std::to_string(n) + " spheres but --kinds has " +
                                std::to_string(o.kinds.size()) + " names");
  }
  for (size_t i = 0; i < n; ++i) {
    SphereGuess g;
    g.outline_px = found[i].outline_px;
    g.kind = found[i].kind;
    if (!o.kinds.empty() && !ParseSphereKind(o.kinds[i], &g.kind)) {
      return Status::InvalidInput("--kinds: '" + o.kinds[i] +
                                  "' is not mirror, glossy_black, matte_white or unknown");
    }
    const double r = o.radius_m[o.radius_m.size() == 1 ? 0 : i];
    if (r > 0) g.radius = r;
    guesses->push_back(g);
  }
  return Status::Ok();
}

}  // namespace

Status ReadGrayFrames(const std::vector<std::string>& paths, std::vector<cv::Mat>* frames,
                      std::vector<cv::Mat>* clipped) {
  for (const std::string& p : paths) {
    cv::Mat g, c;
    Status st = ReadGrayImage(p, &g, clipped ? &c : nullptr);
    if (st.ok()) st = CheckFrameExposure(g, p);
    if (!st.ok()) return st;
    if (!frames->empty() && g.size() != frames->front().size()) {
      return Status::InvalidInput(p + " differs in size from the first frame; use one camera");
    }
    frames->push_back(g);
    if (clipped) clipped->push_back(c);
  }
  return Status::Ok();
}

Status CalibrateCameraFromViews(const std::vector<cv::Mat>& gray,
                                const std::vector<std::string>& names, const BoardSpec& board,
                                const CameraCalibrationOptions& options,
                                CameraCalibrationResult* result, BoardViewsReport* report) {
  if (gray.empty()) return Status::InvalidInput("no board views given");
  std::vector<BoardObservation> views;
  *report = BoardViewsReport();
  for (size_t i = 0; i < gray.size(); ++i) {
    const std::string name = i < names.size() ? names[i] : "view " + std::to_string(i);
    if (gray[i].size() != gray[0].size()) {
      return Status::InvalidInput(name +
                                  " differs in size from the first board image; use one camera "
                                  "setting");
    }
    cv::Mat g8;
    gray[i].convertTo(g8, CV_8UC1, 255.0);
    std::optional<BoardObservation> view = DetectBoard(g8, board);
    if (!view) {
      report->not_found.push_back(static_cast<int>(i));
      continue;
    }
    view->frame = static_cast<int>(i);
    views.push_back(std::move(*view));
  }
  if (views.empty()) {
    return Status::InvalidInput(
        "no " + std::to_string(board.cols) + "x" + std::to_string(board.rows) +
        (board.type == BoardType::kCharuco ? " charuco" : " chessboard") + " found in any of the " +
        std::to_string(gray.size()) + " images; check --board (inner corners)" +
        (board.type == BoardType::kCharuco ? ", --dictionary and --marker-mm"
                                           : " and that the whole board is in view"));
  }
  Status st = CalibrateCameraFromBoard(views, board, gray[0].cols, gray[0].rows, options, result);
  if (!st.ok()) return st;
  for (size_t i = 0; i < result->used_frames.size(); ++i) {
    const int f = result->used_frames[i];
    const auto view = std::find_if(views.begin(), views.end(),
                                   [&](const BoardObservation& v) { return v.frame == f; });
    report->used.push_back({f, result->view_rms_px[i], view->corners_px.size()});
  }
  report->rejected = result->rejected_frames;
  return Status::Ok();
}

Status CalibrateCameraFromFiles(const std::vector<std::string>& paths, const BoardSpec& board,
                                const CameraCalibrationOptions& options,
                                CameraCalibrationResult* result, BoardViewsReport* report) {
  std::vector<cv::Mat> views;
  for (const std::string& path : paths) {
    cv::Mat g;
    if (Status st = ReadGrayImage(path, &g); !st.ok()) return st;
    views.push_back(g);
  }
  return CalibrateCameraFromViews(views, paths, board, options, result, report);
}

Status CalibrateBlackLevelFromFiles(const std::vector<std::string>& dark_paths,
                                    Response* response) {
  std::vector<cv::Mat> frames;
  for (const std::string& p : dark_paths) {
    cv::Mat m;
    if (Status st = ReadRawImage(p, &m); !st.ok()) return st;
    frames.push_back(m);
  }
  return BlackLevelFromDarkFrames(frames, response);
}

Status CalibrateRigSpheres(const std::vector<cv::Mat>& frames, const std::vector<cv::Mat>& clipped,
                           const RigSpheresOptions& options, Rig* rig, RigSpheresResult* result) {
  if (frames.empty()) return Status::InvalidInput("no frames of the spheres given");
  if (options.radius_m.empty())
    return Status::InvalidInput("--radius-mm is required (0 for unknown radii)");
  *result = RigSpheresResult();
  SphereDetectOptions detect = options.detect;
  const int expected = ExpectedSpheres(options);
  if (expected > 0) detect.max_spheres = expected;
  std::vector<DetectedSphere> found;
  Status st = DetectSpheres(frames, options.mask, detect, &found, &result->dropped);
  if (!st.ok()) return st;
  std::vector<SphereGuess> guesses;
  if (st = MakeGuesses(found, options, &guesses); !st.ok()) return st;
  std::optional<Plane> known_plane;
  if (options.keep_table) {
    if (!rig->table) return Status::InvalidInput("--keep-table: the rig has no table plane yet");
    known_plane = rig->table->plane;
  }
  SphereCalibrationOptions fit = options.fit;
  if (rig->response.kind != ResponseKind::kLinear || !rig->response.black_level.empty()) {
    const Response response = rig->response;  // the mirror's reflection fit needs linear frames
    fit.reflection.to_linear = [response](double code) { return response.ToLinear(code); };
  }
  SphereCalibration& cal = result->calibration;
  st = CalibrateSpheres(rig->camera, frames, guesses, fit, known_plane, &cal,
                        clipped.empty() ? nullptr : &clipped);
  if (!st.ok()) return st;
  if (result->dropped > 0) {
    cal.notes.push_back("detection: " + std::to_string(result->dropped) +
                        " weaker candidate(s) left out, the scene holds " +
                        std::to_string(expected) +
                        " spheres (--spheres, or one per --radius-mm value); check the review "
                        "image shows the right ones");
  }
  rig->spheres = cal.spheres;
  if (cal.table) rig->table = cal.table;
  return Status::Ok();
}

}  // namespace pif
