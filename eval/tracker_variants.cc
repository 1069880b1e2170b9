// The tracker side of the tracker evaluation (see eval/tracker_variants.h): every variant of the
// error-against-time comparison tracks the same frames with its own Tracker, timed on one thread.
#include <Eigen/Geometry>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <map>

#include "eval/tracker_variants.h"
#include "geometry/mirror_sphere.h"
#include "tracker/tracker.h"

namespace pif {
namespace {

constexpr double kDeg = M_PI / 180.0;
constexpr double kWrongDeg = 3.0;  // an accepted frame off by more than this is "wrong"
constexpr const char* kEstimatedRig = "estimated_rig";  // the full variant on the estimated rig

// One variant of the comparison and its results.
struct Variant {
  std::string name;
  int spheres = 4;
  HighlightMethod method = HighlightMethod::kFit;
  bool refine = true;
  bool orthographic = false;  // classic shortcut: per-sphere 2-D offset, directions averaged
  TrackMode mode = TrackMode::kSequence;
  std::vector<double> err_deg, pos_rel;
  int within_2sigma = 0, with_sigma = 0;  // accepted frames whose error is within 2 dir_std_deg
  int accepted = 0, wrong = 0, frames = 0, blurred = 0, directional = 0, wrong_directional = 0;
  std::map<std::string, int> reasons;  // rejection reasons
  double ms = 0;
  std::unique_ptr<Tracker> tracker;
};

double Percentile(std::vector<double> v, double q) {
  if (v.empty()) return NAN;
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, static_cast<size_t>(q * (v.size() - 1) + 0.5))];
}

// The orthographic estimate: each used sphere's direction from its highlight offset in the disc
// (the classic tools ignore the view angle), averaged.
Eigen::Vector3d OrthoDir(const Tracker& t, const FrameTrack& f) {
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  for (size_t i = 0; i < f.spheres.size(); ++i) {
    if (!f.spheres[i].used) continue;
    sum +=
        OrthographicLightDir(f.spheres[i].highlight_px, t.disc_center_px(i), t.disc_radius_px(i));
  }
  return sum.normalized();
}

// Whether `debug` lists a frame of `variant` with error `err_deg`.
bool DebugWanted(const TrackerDebugOptions& debug, const std::string& variant, double err_deg) {
  return !debug.variant.empty() && variant == debug.variant &&
         (err_deg > kWrongDeg || debug.all_frames);
}

// Appends printf-formatted text to `out`.
template <typename... Args>
void Appendf(std::string* out, const char* format, Args... args) {
  char line[400];
  std::snprintf(line, sizeof line, format, args...);
  *out += line;
}

// One frame's debug lines: each sphere's highlight against the truth's mirror point, and the
// solve from the true highlight pixels (separates detection error from model error).
void AppendDebug(const Tracker& t, const std::string& variant, const FrameTrack& f, int64_t index,
                 const Eigen::Vector3d& light_in_cam, double err_deg, std::string* out) {
  Appendf(out, "%s frame %lld err %.2f model %s note '%s'\n", variant.c_str(),
          static_cast<long long>(index), err_deg, LightModelName(f.light.model),
          f.light.note.c_str());
  const TrackerSetup& su = t.setup();
  std::vector<HighlightObservation> truth_obs;
  for (size_t i = 0; i < f.spheres.size(); ++i) {
    const SphereTrack& s = f.spheres[i];
    const MirrorPointSolution mp = SolveMirrorPoint(
        su.spheres[i].sphere, RayEnd::Point(Eigen::Vector3d::Zero()), RayEnd::Point(light_in_cam));
    const Eigen::Vector2d px = ProjectToPixel(su.camera, mp.point_in_cam);
    Appendf(out,
            "  sphere %zu %s used %d windowed %d snr %.1f elongation %.2f px (%.2f %.2f) "
            "truth (%.2f %.2f) residual %.2f\n",
            i, SphereStatusName(s.status), s.used, s.windowed, s.snr, s.elongation,
            s.highlight_px.x(), s.highlight_px.y(), px.x(), px.y(), s.residual_px);
    if (!s.used || mp.status != MirrorPointStatus::kOk) continue;
    HighlightObservation o;
    o.sphere = su.spheres[i].sphere;
    o.image_xy = mp.point_in_cam.head<2>() / mp.point_in_cam.z();
    o.sigma_px = t.options().highlight_sigma_px;
    truth_obs.push_back(o);
  }
  if (truth_obs.empty()) return;
  const ViewModel vm{false, su.camera.fx_px, su.camera.fy_px};
  const LightEstimate lt = SolveLight(truth_obs, vm, t.options().solve);
  const Eigen::Vector3d td = (light_in_cam - lt.reference_in_cam).normalized();
  Appendf(out, "  solve from true pixels: err %.3f deg\n",
          std::atan2(lt.dir_in_cam.cross(td).norm(), lt.dir_in_cam.dot(td)) / kDeg);
}

nlohmann::ordered_json Row(const Variant& v) {
  nlohmann::ordered_json r;
  r["median_deg"] = Percentile(v.err_deg, 0.5);
  r["p95_deg"] = Percentile(v.err_deg, 0.95);
  r["position_err_rel"] = Percentile(v.pos_rel, 0.5);
  r["position_err_rel_p95"] = Percentile(v.pos_rel, 0.95);
  r["ms_per_frame"] = v.ms / std::max(1, v.frames);
  r["accepted_frac"] = static_cast<double>(v.accepted) / std::max(1, v.frames);
  r["wrong_accepted_frac"] = static_cast<double>(v.wrong) / std::max(1, v.frames);
  r["blurred_frac"] = static_cast<double>(v.blurred) / std::max(1, v.frames);
  r["directional_frac"] = static_cast<double>(v.directional) / std::max(1, v.frames);
  r["wrong_directional_frac"] = static_cast<double>(v.wrong_directional) / std::max(1, v.frames);
  // How honest the per-frame uncertainty is: ~0.95 for a calibrated Gaussian error.
  r["within_2sigma_frac"] =
      v.with_sigma ? static_cast<double>(v.within_2sigma) / v.with_sigma : NAN;
  return r;
}

}  // namespace

struct TrackerBenchEval::Impl {
  std::vector<Variant> variants;
  TrackerDebugOptions debug;
  std::string debug_lines;
};

TrackerBenchEval::TrackerBenchEval(const TrackerBenchRig& truth_rig,
                                   const TrackerBenchRig* estimated,
                                   const TrackerDebugOptions& debug)
    : impl_(std::make_unique<Impl>()) {
  impl_->debug = debug;
  const TrackerBenchRig* use = &truth_rig;  // the rig of the variants being added
  auto add = [&](std::string name, int spheres, HighlightMethod m, bool refine, bool ortho,
                 bool on_sphere = true, TrackMode mode = TrackMode::kSequence) {
    const TrackerBenchRig& rig = *use;
    Variant v;
    v.name = std::move(name);
    v.spheres = spheres, v.method = m, v.refine = refine, v.orthographic = ortho, v.mode = mode;
    TrackerSetup setup;
    setup.camera = rig.camera;
    for (size_t i = 0; i < rig.names.size() && static_cast<int>(i) < spheres; ++i)
      setup.spheres.push_back({rig.names[i], {rig.centers_in_cam[i], rig.radii[i]}});
    TrackerOptions to;
    to.black_level = rig.black_level;
    to.highlight.method = m;
    to.solve.refine = refine;
    to.fit_on_sphere = on_sphere;
    to.solve.covariance = refine;
    to.mode = mode;
    v.tracker = std::make_unique<Tracker>(setup, to);
    impl_->variants.push_back(std::move(v));
  };
  const int n = static_cast<int>(truth_rig.names.size());
  add("full", n, HighlightMethod::kFit, true, false);
  add("centroid_only", n, HighlightMethod::kCentroid, false, false);
  add("subpixel_fit", n, HighlightMethod::kFit, false, false);
  add("image_plane_fit", n, HighlightMethod::kFit, true, false, false);
  for (int k = 1; k < n; ++k)
    add("spheres_" + std::to_string(k), k, HighlightMethod::kFit, true, false);
  add("orthographic", n, HighlightMethod::kFit, true, true);
  // Every frame on its own (no prediction, occlusion reference, static spots or jump check): the
  // order of the frames cannot matter (tests/tracker: StillsAreJudgedEachOnItsOwn).
  add("stills", n, HighlightMethod::kFit, true, false, true, TrackMode::kStills);
  if (estimated != nullptr) {
    use = estimated;
    add(kEstimatedRig, static_cast<int>(estimated->names.size()), HighlightMethod::kFit, true,
        false);
  }
}

TrackerBenchEval::~TrackerBenchEval() = default;

void TrackerBenchEval::Add(const Frame& frame, const Eigen::Vector3d& light_in_cam) {
  for (Variant& v : impl_->variants) {
    const auto t0 = std::chrono::steady_clock::now();
    const FrameTrack f = v.tracker->Track(frame);
    Eigen::Vector3d dir = f.light.dir_in_cam;
    if (v.orthographic && f.accepted) dir = OrthoDir(*v.tracker, f);
    v.ms +=
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    ++v.frames;
    if (!f.accepted) ++v.reasons[f.reason];
    if (!f.accepted) continue;
    ++v.accepted;
    v.blurred += f.motion_blur;
    const Eigen::Vector3d truth_dir = (light_in_cam - f.light.reference_in_cam).normalized();
    const double err = std::atan2(dir.cross(truth_dir).norm(), dir.dot(truth_dir)) / kDeg;
    v.err_deg.push_back(err);
    v.wrong += err > kWrongDeg;
    if (f.light.dir_std_deg > 0) ++v.with_sigma, v.within_2sigma += err <= 2 * f.light.dir_std_deg;
    v.directional += f.light.model == LightModel::kDirectional;
    v.wrong_directional += err > kWrongDeg && f.light.model == LightModel::kDirectional;
    if (DebugWanted(impl_->debug, v.name, err))
      AppendDebug(*v.tracker, v.name, f, frame.index, light_in_cam, err, &impl_->debug_lines);
    int used = 0;
    for (const SphereTrack& s : f.spheres) used += s.used;
    if (f.light.model == LightModel::kPoint && used >= 3) {
      v.pos_rel.push_back((f.light.position_in_cam - light_in_cam).norm() /
                          (light_in_cam - f.light.reference_in_cam).norm());
    }
  }
}

const std::string& TrackerBenchEval::DebugLines() const { return impl_->debug_lines; }

nlohmann::ordered_json TrackerBenchEval::Report() const {
  nlohmann::ordered_json j;
  const nlohmann::ordered_json full = Row(impl_->variants[0]);
  for (const auto& [k, val] : full.items()) j[k] = val;
  for (const auto& [reason, count] : impl_->variants[0].reasons) j["rejections"][reason] = count;
  for (const Variant& v : impl_->variants) j["variants"][v.name] = Row(v);
  for (const Variant& v : impl_->variants)
    if (v.name == kEstimatedRig) j[kEstimatedRig] = Row(v);
  // The check: stills mode's median against the sequence mode's.
  for (const Variant& v : impl_->variants)
    if (v.mode == TrackMode::kStills)
      j["stills_minus_sequence_median_deg"] =
          Percentile(v.err_deg, 0.5) - full["median_deg"].get<double>();
  return j;
}

std::string TrackerBenchEval::Table() const {
  std::string s =
      "variant          median_deg  p95_deg  pos_err_rel  ms/frame  accepted  wrong  blurred\n";
  for (const Variant& v : impl_->variants) {
    const nlohmann::ordered_json r = Row(v);
    char line[200];
    std::snprintf(line, sizeof line, "%-16s %10.3f %8.3f %12.5f %9.3f %9.3f %6.3f %8.3f\n",
                  v.name.c_str(), r["median_deg"].get<double>(), r["p95_deg"].get<double>(),
                  r["position_err_rel"].get<double>(), r["ms_per_frame"].get<double>(),
                  r["accepted_frac"].get<double>(), r["wrong_accepted_frac"].get<double>(),
                  r["blurred_frac"].get<double>());
    s += line;
  }
  for (const Variant& v : impl_->variants)
    for (const auto& [reason, count] : v.reasons)
      s += "rejected (" + v.name + "): " + reason + ": " + std::to_string(count) + "\n";
  return s;
}

}  // namespace pif
