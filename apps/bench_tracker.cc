// `pif bench tracker`: light-tracking error against time on the synthetic camera (noise, motion
// blur, saturation, distortion, hand and environment reflections on). Frames are rendered in
// batches; every variant (centroid only, sub-pixel fit, + Ceres, 1..4 spheres, orthographic) tracks
// the same frames with its own Tracker, timed on one thread; the calibration is the scene's truth,
// and the full variant runs again on the rig the calibration stage estimates from the same capture
// (board views, dark frames, the first 40 frames: apps/tracker_bench_rig.h), key "estimated_rig".
#include <algorithm>
#include <chrono>
#include <cmath>
#include <nlohmann/json.hpp>
#include <ostream>

#include "apps/bench_tracker.h"
#include "apps/command.h"
#include "apps/tracker_bench_rig.h"
#include "apps/tracker_real_eval.h"
#include "synth/synthetic_source.h"

namespace pif {
namespace {

// Options of the tracker benchmark.
struct BenchTrackerOptions {
  int frames = 90;                    // synthetic frames tracked
  uint64_t seed = 1;                  // seed of the capture
  int width = 1920;                   // image width, px (focal scales with it)
  int height = 1080;                  // image height, px
  int spheres = 4;                    // glossy black highlight spheres in the rig (1..4)
  std::string kind = "glossy_black";  // sphere kind: glossy_black or mirror
  int threads = 2;                    // render threads (tracking is timed on one)
  bool json = false;                  // print JSON
  std::string real = "../shared/data/real-spheres-psbox";  // real photographs ("" skips)
  bool estimated_rig = true;  // also track with the rig calibrated from the capture
  int board_views = 15;       // chessboard views for that calibration

  bool Check(std::string* why) const {
    if (frames < 1) return *why = "--frames must be >= 1", false;
    if (width < 160 || height < 120) return *why = "--width/--height must be >= 160x120", false;
    if (spheres < 1 || spheres > 4) return *why = "--spheres must be in 1..4", false;
    if (kind != "glossy_black" && kind != "mirror")
      return *why = "--kind must be glossy_black or mirror", false;
    if (threads < 1) return *why = "--threads must be >= 1", false;
    if (board_views < 3) return *why = "--board-views must be >= 3", false;
    return true;
  }
};

// The bench scene: the default tabletop at the requested size with `n` highlight spheres.
Scene BenchScene(const BenchTrackerOptions& o) {
  Scene s = DefaultScene();
  const double k = static_cast<double>(o.width) / s.camera.width_px;
  s.camera.width_px = o.width, s.camera.height_px = o.height;
  s.camera.fx_px *= k, s.camera.fy_px *= k;
  s.camera.cx_px = (o.width - 1) / 2.0, s.camera.cy_px = (o.height - 1) / 2.0;
  SphereKind kind = SphereKind::kGlossyBlack;
  ParseSphereKind(o.kind, &kind);
  const Eigen::Vector3d at[4] = {
      {-0.16, 0.08, 0.03}, {0.16, 0.08, 0.03}, {-0.2, -0.1, 0.03}, {0.2, -0.1, 0.03}};
  std::vector<SphereObject> keep;
  for (const SphereObject& so : s.spheres)
    if (so.kind == SphereKind::kMatteWhite || so.kind == SphereKind::kDiffuse) keep.push_back(so);
  for (int i = 0; i < 4; ++i) {
    SphereObject so;
    so.name = "hl" + std::to_string(i);
    so.kind = kind;
    so.center_in_table = at[i];
    so.radius = 0.03;
    so.material = MaterialOfKind(kind);
    keep.push_back(so);
  }
  s.spheres = keep;
  s.boxes.clear();  // keep the field of view to the spheres and the relief
  return s;
}

// The rig the bench hands to the tracker: the scene's truth (a perfect calibration).
TrackerBenchRig RigOf(const Scene& scene, const SceneTruth& truth, int spheres) {
  TrackerBenchRig r;
  r.camera = truth.camera;
  for (const SphereTruth& s : truth.spheres) {
    if (s.kind != SphereKind::kGlossyBlack && s.kind != SphereKind::kMirror) continue;
    if (static_cast<int>(r.names.size()) >= spheres) break;
    r.names.push_back(s.name);
    r.centers_in_cam.push_back(s.center_in_cam);
    r.radii.push_back(s.radius);
  }
  if (scene.nuisances.black_level)
    r.black_level = scene.sensor.black_level_dn / ((1 << scene.sensor.bit_depth) - 1.0);
  return r;
}

class BenchTrackerCommand : public Command {
 public:
  void AddOptions(OptionSet* app) override {
    app->add_option("--frames", o_.frames, "synthetic frames")->capture_default_str();
    app->add_option("--seed", o_.seed, "seed of the capture")->capture_default_str();
    app->add_option("--width", o_.width, "image width, px")->capture_default_str();
    app->add_option("--height", o_.height, "image height, px")->capture_default_str();
    app->add_option("--spheres", o_.spheres, "highlight spheres (1..4)")->capture_default_str();
    app->add_option("--kind", o_.kind, "sphere kind: glossy_black or mirror")
        ->capture_default_str();
    app->add_option("--threads", o_.threads, "render threads")->capture_default_str();
    app->add_option("--real", o_.real,
                    "folder of the PSBox real photographs (key \"real\"; \"\" skips)")
        ->capture_default_str();
    app->add_option("--estimated-rig", o_.estimated_rig,
                    "also track with the rig calibrated from the same capture (true|false)")
        ->capture_default_str();
    app->add_option("--board-views", o_.board_views, "board views of that calibration")
        ->capture_default_str();
    app->add_flag("--json", o_.json, "print JSON");
  }

  Status Run(CommandContext& ctx) override {
    std::string why;
    if (!o_.Check(&why)) return Status::InvalidInput(why);
    const Scene scene = BenchScene(o_);
    const SyntheticCapture capture(scene, o_.frames, o_.seed);
    TrackerBenchRig estimated;
    EstimatedRigReport calibration;
    if (o_.estimated_rig) {
      if (Status st = EstimateTrackerBenchRig(capture, o_.board_views, o_.spheres, o_.threads,
                                              &estimated, &calibration);
          !st.ok())
        return Status(st.code(), "estimated rig: " + st.message());
    }
    TrackerBenchEval eval(RigOf(scene, capture.Truth(), o_.spheres),
                          o_.estimated_rig ? &estimated : nullptr);
    constexpr int kBatch = 6;  // frames rendered at once (memory: 12 MB per 1080p frame)
    for (int first = 0; first < o_.frames; first += kBatch) {
      const int count = std::min(kBatch, o_.frames - first);
      const std::vector<Frame> frames = capture.RenderFrames(first, count, o_.threads);
      for (int k = 0; k < count; ++k)
        eval.Add(frames[k], capture.FrameTruthOf(first + k).light_in_cam);
    }
    nlohmann::ordered_json j;
    j["frames"] = o_.frames;
    j["image"] = std::to_string(o_.width) + "x" + std::to_string(o_.height);
    j["sphere_kind"] = o_.kind;
    j["spheres"] = o_.spheres;
    j["seed"] = o_.seed;
    j.update(eval.Report());
    if (o_.estimated_rig)
      j["estimated_rig_calibration"] = {
          {"seconds", calibration.seconds},
          {"camera_rms_px", calibration.camera_rms_px},
          {"board_views_used", calibration.board_views_used},
          {"fx_rel_err", calibration.fx_rel_err},
          {"sphere_center_mm_err_max", calibration.sphere_center_mm_err_max}};
    if (!o_.real.empty()) j["real"] = EvaluateRealProbes(o_.real);
    if (o_.json) {
      ctx.out << j.dump(2) << "\n";
    } else {
      ctx.out << "tracker bench: " << o_.frames << " frames " << j["image"].get<std::string>()
              << ", " << o_.spheres << " " << o_.kind << " spheres, seed " << o_.seed << "\n"
              << eval.Table();
      if (o_.estimated_rig)
        ctx.out << "estimated_rig: calibrated from " << calibration.board_views_used
                << " board views, 4 dark frames and the first 40 frames in " << calibration.seconds
                << " s (fx " << calibration.fx_rel_err * 100 << " % off, highlight sphere centres "
                << calibration.sphere_center_mm_err_max << " mm off at most)\n";
      if (j.contains("real")) ctx.out << RealProbesTable(j["real"]);
    }
    return Status::Ok();
  }

 private:
  BenchTrackerOptions o_;
};

}  // namespace

std::unique_ptr<Command> MakeBenchTrackerCommand() {
  return std::make_unique<BenchTrackerCommand>();
}

}  // namespace pif
