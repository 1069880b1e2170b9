// The tracker side of `pif bench tracker` (see apps/bench_tracker.h): every variant of the
// error-against-time comparison tracks the same frames with its own Tracker, timed on one thread.
#include <Eigen/Geometry>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <map>

#include "apps/bench_tracker.h"
#include "tracker/mirror_geometry.h"
#include "tracker/tracker.h"

namespace pif {
namespace {

constexpr double kDeg = M_PI / 180.0;
constexpr double kWrongDeg = 3.0;  // an accepted frame off by more than this is "wrong"

// One variant of the comparison and its results.
struct Variant {
  std::string name;
  int spheres = 4;
  HighlightMethod method = HighlightMethod::kFit;
  bool refine = true;
  bool orthographic = false;  // classic shortcut: per-sphere 2-D offset, directions averaged
  std::vector<double> err_deg, pos_rel;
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
  return r;
}

}  // namespace

struct TrackerBenchEval::Impl {
  std::vector<Variant> variants;
};

TrackerBenchEval::TrackerBenchEval(const TrackerBenchRig& rig) : impl_(std::make_unique<Impl>()) {
  auto add = [&](std::string name, int spheres, HighlightMethod m, bool refine, bool ortho,
                 bool on_sphere = true) {
    Variant v;
    v.name = std::move(name);
    v.spheres = spheres, v.method = m, v.refine = refine, v.orthographic = ortho;
    TrackerSetup setup;
    setup.camera.width_px = rig.width, setup.camera.height_px = rig.height;
    setup.camera.fx_px = rig.fx, setup.camera.fy_px = rig.fy;
    setup.camera.cx_px = rig.cx, setup.camera.cy_px = rig.cy;
    setup.camera.distortion = rig.distortion;
    for (size_t i = 0; i < rig.names.size() && static_cast<int>(i) < spheres; ++i)
      setup.spheres.push_back({rig.names[i], {rig.centers_in_cam[i], rig.radii[i]}});
    TrackerOptions to;
    to.black_level = rig.black_level;
    to.highlight.method = m;
    to.solve.refine = refine;
    to.fit_on_sphere = on_sphere;
    to.solve.covariance = refine;
    v.tracker = std::make_unique<Tracker>(setup, to);
    impl_->variants.push_back(std::move(v));
  };
  const int n = static_cast<int>(rig.names.size());
  add("full", n, HighlightMethod::kFit, true, false);
  add("centroid_only", n, HighlightMethod::kCentroid, false, false);
  add("subpixel_fit", n, HighlightMethod::kFit, false, false);
  add("image_plane_fit", n, HighlightMethod::kFit, true, false, false);
  for (int k = 1; k < n; ++k)
    add("spheres_" + std::to_string(k), k, HighlightMethod::kFit, true, false);
  add("orthographic", n, HighlightMethod::kFit, true, true);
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
    v.directional += f.light.model == LightModel::kDirectional;
    v.wrong_directional += err > kWrongDeg && f.light.model == LightModel::kDirectional;
    if (std::getenv("PIF_TRACKER_BENCH_DEBUG") &&
        (err > kWrongDeg || (std::getenv("PIF_TRACKER_BENCH_ALL") && v.name == "full")))
      std::fprintf(stderr, "%s frame %lld err %.2f model %s note '%s'\n", v.name.c_str(),
                   static_cast<long long>(frame.index), err, LightModelName(f.light.model),
                   f.light.note.c_str());
    if (std::getenv("PIF_TRACKER_BENCH_DEBUG") &&
        (err > kWrongDeg || std::getenv("PIF_TRACKER_BENCH_ALL")) && v.name == (std::getenv("PIF_TRACKER_BENCH_VARIANT") ? std::getenv("PIF_TRACKER_BENCH_VARIANT") : "full")) {
      const TrackerSetup& su = v.tracker->setup();
      for (size_t i = 0; i < f.spheres.size(); ++i) {
        const MirrorPointSolution mp =
            SolveMirrorPoint(su.spheres[i].sphere, RayEnd::Point(Eigen::Vector3d::Zero()),
                             RayEnd::Point(light_in_cam));
        const Eigen::Vector2d t = ProjectToPixel(su.camera, mp.point_in_cam);
        std::fprintf(stderr,
                     "  sphere %zu disc (%.1f %.1f r %.1f) %s used %d win %d snr %.1f el %.2f px (%.2f %.2f) truth (%.2f "
                     "%.2f) st %d res %.2f\n",
                     i, v.tracker->disc_center_px(i).x(), v.tracker->disc_center_px(i).y(),
                     v.tracker->disc_radius_px(i), f.spheres[i].status.c_str(), f.spheres[i].used, f.spheres[i].windowed,
                     f.spheres[i].snr, f.spheres[i].elongation, f.spheres[i].highlight_px.x(),
                     f.spheres[i].highlight_px.y(), t.x(), t.y(), static_cast<int>(mp.status),
                     f.spheres[i].residual_px);
      }
      {
        std::vector<HighlightObservation> obs_true, obs_det;
        for (size_t i = 0; i < f.spheres.size(); ++i) {
          if (!f.spheres[i].used) continue;
          const MirrorPointSolution mp =
              SolveMirrorPoint(su.spheres[i].sphere, RayEnd::Point(Eigen::Vector3d::Zero()),
                               RayEnd::Point(light_in_cam));
          HighlightObservation o;
          o.sphere = su.spheres[i].sphere;
          o.image_xy = mp.point_in_cam.head<2>() / mp.point_in_cam.z();
          o.sigma_px = 0.15;
          obs_true.push_back(o);
        }
        const ViewModel vm{false, su.camera.fx_px, su.camera.fy_px};
        const LightEstimate lt = SolveLight(obs_true, vm, v.tracker->options().solve);
        const Eigen::Vector3d td = (light_in_cam - lt.reference_in_cam).normalized();
        std::fprintf(stderr, "  truth-px solve err %.3f deg pos err %.4f\n",
                     std::atan2(lt.dir_in_cam.cross(td).norm(), lt.dir_in_cam.dot(td)) / kDeg,
                     (lt.position_in_cam - light_in_cam).norm() /
                         (light_in_cam - lt.reference_in_cam).norm());
      }
      std::fprintf(stderr, "  light est (%.3f %.3f %.3f) truth (%.3f %.3f %.3f)\n",
                   f.light.position_in_cam.x(), f.light.position_in_cam.y(),
                   f.light.position_in_cam.z(), light_in_cam.x(), light_in_cam.y(),
                   light_in_cam.z());
    }
    int used = 0;
    for (const SphereTrack& s : f.spheres) used += s.used;
    if (f.light.model == LightModel::kPoint && used >= 3) {
      v.pos_rel.push_back((f.light.position_in_cam - light_in_cam).norm() /
                          (light_in_cam - f.light.reference_in_cam).norm());
    }
  }
}

nlohmann::ordered_json TrackerBenchEval::Report() const {
  nlohmann::ordered_json j;
  const nlohmann::ordered_json full = Row(impl_->variants[0]);
  for (const auto& [k, val] : full.items()) j[k] = val;
  for (const auto& [reason, count] : impl_->variants[0].reasons) j["rejections"][reason] = count;
  for (const Variant& v : impl_->variants) j["variants"][v.name] = Row(v);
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
