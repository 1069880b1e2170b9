#include "eval/tracker_eval.h"

#include <algorithm>
#include <sstream>

#include "eval/tracker_real_eval.h"
#include "synth/synthetic_source.h"

namespace pif {
namespace {

// The evaluation scene: the default tabletop at the requested size with 4 highlight spheres.
Scene TrackerScene(const TrackerEvalOptions& o) {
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

// The rig handed to the tracker from the scene's truth (a perfect calibration).
TrackerBenchRig TruthRig(const Scene& scene, const SceneTruth& truth, int spheres) {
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

// Renders the capture in batches and hands every frame with its true light to `eval`.
void TrackAllFrames(const SyntheticCapture& capture, int threads, TrackerBenchEval* eval) {
  constexpr int kBatch = 6;  // frames rendered at once (memory: 12 MB per 1080p frame)
  for (int first = 0; first < capture.frames(); first += kBatch) {
    const int count = std::min(kBatch, capture.frames() - first);
    const std::vector<Frame> frames = capture.RenderFrames(first, count, threads);
    for (int k = 0; k < count; ++k)
      eval->Add(frames[k], capture.FrameTruthOf(first + k).light_in_cam);
  }
}

}  // namespace

bool TrackerEvalOptions::Check(std::string* why) const {
  if (frames < 1) return *why = "--frames must be >= 1", false;
  if (width < 160 || height < 120) return *why = "--width/--height must be >= 160x120", false;
  if (spheres < 1 || spheres > 4) return *why = "--spheres must be in 1..4", false;
  if (kind != "glossy_black" && kind != "mirror")
    return *why = "--kind must be glossy_black or mirror", false;
  if (threads < 1) return *why = "--threads must be >= 1", false;
  if (board_views < 3) return *why = "--board-views must be >= 3", false;
  return true;
}

Status EvaluateTracker(const TrackerEvalOptions& o, TrackerReport* report) {
  std::string why;
  if (!o.Check(&why)) return Status::InvalidInput(why);
  *report = TrackerReport();
  const Scene scene = TrackerScene(o);
  const SyntheticCapture capture(scene, o.frames, o.seed);
  TrackerBenchRig estimated;
  if (o.estimated_rig) {
    EstimatedRigReport calibration;
    if (Status st = EstimateTrackerBenchRig(capture, o.board_views, o.spheres, o.threads,
                                            &estimated, &calibration);
        !st.ok())
      return Status(st.code(), "estimated rig: " + st.message());
    report->estimated_rig = calibration;
  }
  TrackerBenchEval eval(TruthRig(scene, capture.Truth(), o.spheres),
                        o.estimated_rig ? &estimated : nullptr, o.debug);
  TrackAllFrames(capture, o.threads, &eval);
  report->frames = o.frames;
  report->image = std::to_string(o.width) + "x" + std::to_string(o.height);
  report->sphere_kind = o.kind;
  report->spheres = o.spheres;
  report->seed = o.seed;
  report->variants = eval.Report();
  report->variants_table = eval.Table();
  report->debug_lines = eval.DebugLines();
  if (!o.real.empty()) report->real = EvaluateRealProbes(o.real);
  return Status::Ok();
}

nlohmann::ordered_json TrackerReport::ToJson() const {
  nlohmann::ordered_json j;
  j["frames"] = frames;
  j["image"] = image;
  j["sphere_kind"] = sphere_kind;
  j["spheres"] = spheres;
  j["seed"] = seed;
  j.update(variants);
  if (estimated_rig)
    j["estimated_rig_calibration"] = {
        {"seconds", estimated_rig->seconds},
        {"camera_rms_px", estimated_rig->camera_rms_px},
        {"board_views_used", estimated_rig->board_views_used},
        {"fx_rel_err", estimated_rig->fx_rel_err},
        {"sphere_center_mm_err_max", estimated_rig->sphere_center_mm_err_max}};
  if (!real.is_null()) j["real"] = real;
  return j;
}

std::string TrackerReport::Table() const {
  std::ostringstream out;
  out << "tracker bench: " << frames << " frames " << image << ", " << spheres << " " << sphere_kind
      << " spheres, seed " << seed << "\n"
      << variants_table;
  if (estimated_rig)
    out << "estimated_rig: calibrated from " << estimated_rig->board_views_used
        << " board views, 4 dark frames and the first 40 frames in " << estimated_rig->seconds
        << " s (fx " << estimated_rig->fx_rel_err * 100 << " % off, highlight sphere centres "
        << estimated_rig->sphere_center_mm_err_max << " mm off at most)\n";
  if (!real.is_null()) out << RealProbesTable(real);
  return out.str();
}

}  // namespace pif
