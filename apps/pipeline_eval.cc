#include "apps/pipeline_eval.h"

#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>

#include "capture/frame_radiometry.h"
#include "pif/relight.h"
#include "pif/srgb.h"
#include "pif/util/angle.h"
#include "pif/util/parallel_for.h"

namespace pif {

namespace fs = std::filesystem;

namespace {

constexpr double kDeg = M_PI / 180.0;
constexpr int kCandidates = 4000;  // Fibonacci directions over the hemisphere

// Farthest-point sampling of `count` of `pool`, starting from the highest one.
std::vector<int> Spread(const std::vector<Eigen::Vector3d>& dirs, const std::vector<int>& pool,
                        int count) {
  std::vector<int> chosen;
  if (pool.empty()) return chosen;
  int first = pool[0];
  for (int i : pool)
    if (dirs[i].z() > dirs[first].z()) first = i;
  chosen.push_back(first);
  std::vector<double> dist(pool.size(), 1e9);
  while (static_cast<int>(chosen.size()) < std::min<int>(count, pool.size())) {
    int best = -1;
    for (size_t k = 0; k < pool.size(); ++k) {
      dist[k] = std::min(dist[k], AngleDeg(dirs[pool[k]], dirs[chosen.back()]));
      if (best < 0 || dist[k] > dist[best]) best = static_cast<int>(k);
    }
    chosen.push_back(pool[best]);
  }
  return chosen;
}

// 8-bit sRGB code of a linear value over white.
inline int Code(double v, double white) {
  const double x = std::clamp(v / white, 0.0, 1.0);
  return static_cast<int>(std::lround(LinearToSrgb(x) * 255));
}

double Psnr(double mse) { return mse > 0 ? 10 * std::log10(255.0 * 255.0 / mse) : 99.0; }

}  // namespace

Rig TruthRigOf(const SyntheticCapture& capture) {
  const SceneTruth t = ComputeSceneTruth(capture.renderer());
  const Scene& scene = capture.scene();
  Rig rig;
  rig.camera = t.camera;
  RigTable table;
  table.plane.normal_in_cam = t.table_normal_in_cam;
  table.plane.distance = t.table_d_in_cam;
  table.cam_from_table = t.cam_from_table;
  table.source = "truth";
  rig.table = table;
  for (const SphereTruth& s : t.spheres) {
    RigSphere r;
    r.center_in_cam = s.center_in_cam, r.radius = s.radius;
    r.kind = RigKindOf(s.kind);
    rig.spheres.push_back(r);
  }
  const double max_code = (1 << scene.sensor.bit_depth) - 1;
  if (scene.nuisances.black_level)
    rig.response.black_level.assign(3, scene.sensor.black_level_dn / max_code);
  return rig;
}

Eigen::Vector3d SceneCentreInTable(const SyntheticCapture& capture) {
  const Camera camera = capture.renderer().camera();
  const ViewRay r = PixelToRay(camera, {0.5 * (camera.width_px - 1), 0.5 * (camera.height_px - 1)});
  const Eigen::Isometry3d table_from_cam = capture.scene().cam_from_table.inverse();
  const Eigen::Vector3d o = table_from_cam * r.origin_in_cam;
  const Eigen::Vector3d d = table_from_cam.linear() * r.dir_in_cam;
  return o + (-o.z() / d.z()) * d;  // the table is z = 0 in its frame
}

HeldOutLights ChooseHeldOutLights(const std::vector<Eigen::Vector3d>& captured, int per_group) {
  std::vector<Eigen::Vector3d> dirs;
  std::vector<double> nearest;
  const double golden = M_PI * (3 - std::sqrt(5.0));
  for (int i = 0; i < kCandidates; ++i) {
    const double z = 1 - (i + 0.5) / kCandidates;  // upper hemisphere
    if (z < std::sin(kMinElevationDeg * kDeg)) continue;
    const double r = std::sqrt(1 - z * z);
    const Eigen::Vector3d d(r * std::cos(golden * i), r * std::sin(golden * i), z);
    double best = 180;
    for (const Eigen::Vector3d& c : captured) best = std::min(best, AngleDeg(d, c));
    dirs.push_back(d), nearest.push_back(best);
  }
  std::vector<int> in, out;
  for (size_t i = 0; i < dirs.size(); ++i) {
    if (nearest[i] >= kCoveredMinDeg && nearest[i] <= kCoveredMaxDeg) in.push_back(i);
    if (nearest[i] >= kUncoveredMinDeg) out.push_back(i);
  }
  HeldOutLights h;
  for (const bool covered : {true, false})
    for (int i : Spread(dirs, covered ? in : out, per_group)) {
      h.dirs_in_table.push_back(dirs[i]);
      h.covered.push_back(covered);
      h.nearest_deg.push_back(nearest[i]);
    }
  return h;
}

TruthRenders RenderTruth(const SyntheticCapture& capture, const HeldOutLights& lights,
                         int threads) {
  TruthRenders t;
  t.images.resize(lights.dirs_in_table.size());
  ParallelFor(static_cast<int>(t.images.size()), threads,
              [&](int i) { t.images[i] = capture.RenderDirectional(lights.dirs_in_table[i]); });
  std::vector<float> values;
  for (const PlanarImage& im : t.images)
    for (int c = 0; c < im.planes(); ++c)
      for (size_t k = 0; k < im.plane_size(); k += 7) values.push_back(im.plane(c)[k]);
  if (!values.empty()) {
    const size_t at = values.size() * 99 / 100;
    std::nth_element(values.begin(), values.begin() + at, values.end());
    t.white = std::max(1e-6f, values[at]);
  }
  return t;
}

RelitScore ScoreRelit(const ShMaps& maps, const std::vector<uint8_t>& mask,
                      const Eigen::Matrix3d& maps_from_table, const HeldOutLights& lights,
                      const TruthRenders& truth) {
  const int n = static_cast<int>(lights.dirs_in_table.size());
  std::vector<PlanarImage> relit(n);
  double tr = 0, rr = 0;
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector3d d = (maps_from_table * lights.dirs_in_table[i]).normalized();
    relit[i] = RelightDirectional(maps, {DirectionalLight{d, Eigen::Vector3d::Ones()}});
    const PlanarImage& t = truth.images[i];
    for (int c = 0; c < t.planes(); ++c)
      for (size_t k = 0; k < t.plane_size(); ++k) {
        float& r = relit[i].plane(c)[k];
        if (!mask.empty() && !mask[k]) r = 0;
        if (!lights.covered[i]) continue;  // the gain from where the capture sampled
        tr += static_cast<double>(t.plane(c)[k]) * r, rr += static_cast<double>(r) * r;
      }
  }
  RelitScore s;
  s.gain = rr > 0 ? tr / rr : 0;
  double se_all = 0, se_in = 0, se_out = 0;
  int n_in = 0, n_out = 0;
  s.psnr_min_db = 99;
  for (int i = 0; i < n; ++i) {
    const PlanarImage& t = truth.images[i];
    double se = 0;
    for (int c = 0; c < t.planes(); ++c)
      for (size_t k = 0; k < t.plane_size(); ++k) {
        const int e =
            Code(t.plane(c)[k], truth.white) - Code(s.gain * relit[i].plane(c)[k], truth.white);
        se += e * e;
      }
    const double mse = se / (static_cast<double>(t.planes()) * t.plane_size());
    s.per_light_db.push_back(Psnr(mse));
    s.psnr_min_db = std::min(s.psnr_min_db, s.per_light_db.back());
    se_all += mse;
    (lights.covered[i] ? se_in : se_out) += mse;
    ++(lights.covered[i] ? n_in : n_out);
  }
  s.psnr_db = Psnr(se_all / std::max(1, n));
  s.psnr_covered_db = Psnr(se_in / std::max(1, n_in));
  s.psnr_uncovered_db = Psnr(se_out / std::max(1, n_out));
  return s;
}

double Quantile(std::vector<double> v, double q) {
  if (v.empty()) return -1;
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, static_cast<size_t>(q * (v.size() - 1) + 0.5))];
}

RelitScore OracleScore(const SyntheticCapture& capture, const Eigen::Vector3d& centre,
                       const HeldOutLights& held, const TruthRenders& truth,
                       const NearLightShOptions& fit_in) {
  const SceneTruth t = capture.Truth();
  const Rig rig = TruthRigOf(capture);
  std::vector<BuildFrameLight> lights;
  for (const FrameTruth& f : t.frames) {
    BuildFrameLight l;
    l.dir_in_cam = t.cam_from_table.linear() * (f.light_in_table - centre).normalized();
    lights.push_back(l);
  }
  NearLightShOptions fit = fit_in;
  fit.model = BuildLightModel::kDirectional;
  NearLightShAccumulator acc(rig.camera, rig.table->plane, rig.table->cam_from_table, {}, 3, lights,
                             fit);
  const int batch = std::max(1, fit.threads);
  for (int first = 0; first < static_cast<int>(lights.size()); first += batch) {
    const int n = std::min<int>(batch, lights.size() - first);
    std::vector<LinearFrame> frames(n);
    ParallelFor(n, fit.threads, [&](int i) {
      frames[i].radiance =
          capture.RenderDirectional((t.frames[first + i].light_in_table - centre).normalized());
      frames[i].clipped.assign(frames[i].radiance.plane_size(), 0);
    });
    for (int i = 0; i < n; ++i) acc.Add(first + i, frames[i], nullptr);
  }
  std::vector<uint8_t> mask;
  NearLightShReport report;
  const ShMaps maps = acc.Solve(&mask, &report);
  return ScoreRelit(maps, mask, Eigen::Matrix3d::Identity(), held, truth);
}

TrackerDirErrors TrackerDirErrorsOf(const SyntheticCapture& capture,
                                    const Eigen::Vector3d& centre_in_table, const LightLog& log) {
  const SceneTruth t = capture.Truth();
  const Eigen::Vector3d centre = t.cam_from_table * centre_in_table;
  const Eigen::Matrix3d table_from_cam = t.cam_from_table.linear().transpose();
  TrackerDirErrors r;
  for (const LightLogEntry& e : log.frames) {
    if (!e.accepted || e.index < 0 || e.index >= static_cast<int64_t>(t.frames.size())) continue;
    const Eigen::Vector3d truth = t.frames[e.index].light_in_cam - centre;
    const Eigen::Vector3d est =
        e.position_in_cam ? Eigen::Vector3d(*e.position_in_cam - centre) : e.dir_in_cam;
    r.deg.push_back(AngleDeg(est, truth));
    r.tracked_in_table.push_back((table_from_cam * est).normalized());
    r.true_in_table.push_back((table_from_cam * truth).normalized());
  }
  r.median_deg = Quantile(r.deg, 0.5);
  r.p95_deg = Quantile(r.deg, 0.95);
  return r;
}

std::string SelfExecutablePath() {
  std::error_code ec;
  const fs::path p = fs::read_symlink("/proc/self/exe", ec);
  return ec ? std::string() : p.string();
}

Status RunChildProcess(const std::vector<std::string>& argv, ChildRun* run) {
  *run = ChildRun{};
  char out_path[] = "/tmp/pif-child-XXXXXX";
  const int out_fd = mkstemp(out_path);
  if (out_fd < 0) return Status::IoError("cannot create a temporary file for a child's output");
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_adddup2(&actions, out_fd, STDOUT_FILENO);
  std::vector<char*> args;
  for (const std::string& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  const auto t0 = std::chrono::steady_clock::now();
  pid_t pid = 0;
  const int rc = posix_spawn(&pid, args[0], &actions, nullptr, args.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  close(out_fd);
  if (rc != 0) {
    unlink(out_path);
    return Status::IoError("cannot start " + argv[0] + ": " + std::strerror(rc));
  }
  int status = 0;
  while (waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  run->wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  run->exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  std::ifstream in(out_path);
  run->stdout_text.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  unlink(out_path);
  return Status::Ok();
}

}  // namespace pif
