#include "eval/tracker_bench_rig.h"

#include <unistd.h>
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <limits>

#include "calibration/image_io.h"
#include "capture/chain_calibrate.h"
#include "pif/io/atomic_file.h"
#include "pif/io/frame_file.h"
#include "synth/board.h"
#include "synth/output.h"
#include "synth/scene.h"

namespace pif {
namespace fs = std::filesystem;
namespace {

constexpr int kSphereFrames = 40;  // frames of the static scene the sphere stage reads
constexpr int kDarkFrames = 4;     // dark frames for the black level

// A temporary folder removed when it goes out of scope.
struct ScratchFolder {
  fs::path path = fs::temp_directory_path() /
                  ("pif-bench-tracker-rig-" + std::to_string(static_cast<long>(::getpid())));
  ScratchFolder() { fs::create_directories(path); }
  ~ScratchFolder() {
    std::error_code ec;
    fs::remove_all(path, ec);
  }
};

// The camera from board views rendered into `dir` (the files `pif render --board-views` writes).
Status CalibrateCamera(const SyntheticCapture& capture, int views, const fs::path& dir, Rig* rig,
                       EstimatedRigReport* report) {
  if (Status st = WriteBoardViews(capture.renderer().camera(), views, capture.seed(), dir, true);
      !st.ok())
    return st;
  const BoardSpec board = BoardSpec(Chessboard{}.grid);
  std::vector<std::string> files;
  for (int v = 0; v < views; ++v) {
    char name[64];
    std::snprintf(name, sizeof name, "board_%04d.png", v);
    files.push_back((dir / name).string());
  }
  CameraCalibrationResult result;
  BoardViewsReport used;
  if (Status st =
          CalibrateCameraFromFiles(files, board, CameraCalibrationOptions(), &result, &used);
      !st.ok())
    return st;
  rig->camera = result.camera;
  report->camera_rms_px = result.camera.rms_px;
  report->board_views_used = static_cast<int>(used.used.size());
  return Status::Ok();
}

// The black level from dark frames written into `dir` as a user's camera would save them.
Status CalibrateBlackLevel(const SyntheticCapture& capture, const fs::path& dir, Rig* rig) {
  std::vector<std::string> files;
  for (int i = 0; i < kDarkFrames; ++i) {
    std::string bytes;
    if (Status st = EncodeFramePng(capture.RenderDarkFrame(i), &bytes); !st.ok()) return st;
    files.push_back((dir / ("dark_" + std::to_string(i) + ".png")).string());
    if (Status st = WriteFileAtomically(files.back(), bytes); !st.ok()) return st;
  }
  rig->response.kind = ResponseKind::kLinear;
  return CalibrateBlackLevelFromFiles(files, &rig->response);
}

// The spheres and the table from the first frames, with the user's radii and kinds.
Status CalibrateSpheres(const SyntheticCapture& capture, int threads, Rig* rig) {
  const std::vector<Frame> frames =
      capture.RenderFrames(0, std::min(kSphereFrames, capture.frames()), threads);
  std::vector<cv::Mat> gray, clipped;
  for (const Frame& f : frames) {
    cv::Mat c;
    gray.push_back(FrameToGray(f, &c));
    clipped.push_back(c);
  }
  RigSpheresOptions options;
  for (const auto& [radius_m, kind] : SphereRadiiAndKinds(capture.scene())) {
    options.radius_m.push_back(radius_m);
    options.kinds.push_back(kind);
  }
  RigSpheresResult found;
  return CalibrateRigSpheres(gray, clipped, options, rig, &found);
}

// The tracker bench's view of a calibrated rig: its camera, its first `spheres` highlight spheres.
TrackerBenchRig BenchRigOf(const Rig& rig, int spheres) {
  TrackerBenchRig r;
  r.camera = rig.camera;
  for (size_t i = 0; i < rig.spheres.size(); ++i) {
    const RigSphere& s = rig.spheres[i];
    if (s.kind != SphereKind::kGlossyBlack && s.kind != SphereKind::kMirror) continue;
    if (static_cast<int>(r.names.size()) >= spheres) break;
    r.names.push_back("sphere" + std::to_string(i));
    r.centers_in_cam.push_back(s.center_in_cam);
    r.radii.push_back(s.radius);
  }
  if (!rig.response.black_level.empty()) r.black_level = rig.response.black_level[0];
  return r;
}

}  // namespace

Status EstimateTrackerBenchRig(const SyntheticCapture& capture, int board_views, int spheres,
                               int threads, TrackerBenchRig* bench_rig,
                               EstimatedRigReport* report) {
  const auto t0 = std::chrono::steady_clock::now();
  *report = EstimatedRigReport();
  ScratchFolder scratch;
  Rig rig;
  if (Status st = CalibrateCamera(capture, board_views, scratch.path, &rig, report); !st.ok())
    return st;
  if (Status st = CalibrateBlackLevel(capture, scratch.path, &rig); !st.ok()) return st;
  if (Status st = CalibrateSpheres(capture, threads, &rig); !st.ok()) return st;
  *bench_rig = BenchRigOf(rig, spheres);
  if (bench_rig->names.empty()) return Status::Internal("calibration found no highlight sphere");
  const SceneTruth truth = capture.Truth();
  report->fx_rel_err = std::abs(rig.camera.fx_px - truth.camera.fx_px) / truth.camera.fx_px;
  for (const Eigen::Vector3d& c : bench_rig->centers_in_cam) {
    double nearest = std::numeric_limits<double>::infinity();
    for (const SphereTruth& t : truth.spheres)
      nearest = std::min(nearest, (t.center_in_cam - c).norm());
    report->sphere_center_mm_err_max = std::max(report->sphere_center_mm_err_max, nearest * 1e3);
  }
  report->seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return Status::Ok();
}

}  // namespace pif
