// `pif bench pipeline`: the user's chain on the synthetic capture with nothing taken from the
// truth (camera from board views, black level from dark frames, spheres and table from the frames,
// lights from the tracker), its dataset relit at held-out lights and compared with the renderer's
// true plenoptic function; with oracle rows that locate a loss: the same build from true
// directional renders (what the model can do), and from the captured frames with the true lights
// and rig (what tracking and calibration cost); and the path before the chain (rti_build).
#include <sys/resource.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <ostream>
#include <random>
#include <sstream>

#include "apps/build_options.h"
#include "apps/command.h"
#include "apps/pipeline.h"
#include "apps/pipeline_eval.h"
#include "capture/chain_track.h"
#include "capture/frame_radiometry.h"
#include "dataset/rti_build.h"
#include "dataset/rti_capture.h"
#include "pif/io/pif_file.h"
#include "pif/sh.h"
#include "pif/sh_order.h"
#include "synth/scene_json.h"

namespace pif {
namespace {

namespace fs = std::filesystem;
using Json = nlohmann::ordered_json;
constexpr double kDeg = M_PI / 180.0;

// The cone of the scene's spotlight (for the rows that take the truth).
void TruthCone(const Scene& scene, NearLightShOptions* fit) {
  fit->cone_inner_deg = scene.light.cone_inner_deg;
  fit->cone_outer_deg = scene.light.cone_outer_deg;
  if (!scene.nuisances.spot_cone) fit->model = BuildLightModel::kPoint;
}

// Frames `load` gives (the session's captured ones, or an ideal capture's) with the true light
// positions, aims and cone and the true rig.
RelitScore TruthLightsRow(const SyntheticCapture& capture, const PipelineOptions& o,
                          const HeldOutLights& held, const TruthRenders& truth,
                          const FrameLoader& load, const std::vector<Frame>& ambient,
                          ChainBuildResult* out) {
  const SceneTruth t = capture.Truth();
  LightLog log;
  for (const FrameTruth& f : t.frames) {
    LightLogEntry e;
    char name[64];
    std::snprintf(name, sizeof name, "frame_%04d.png", f.index);
    e.frame = name, e.index = f.index, e.accepted = true;
    e.dir_in_cam = f.light_in_cam.normalized();
    e.position_in_cam = f.light_in_cam;
    e.aim_in_cam = t.cam_from_table.linear() * f.aim_in_table;
    log.frames.push_back(e);
  }
  ChainBuildOptions build = o.build;
  TruthCone(capture.scene(), &build.fit);
  build.auto_model = false;
  ThrowIfError(BuildChainDataset(TruthRigOf(capture), log, load, ambient, build, out));
  return ScoreRelit(out->maps, out->mask, Eigen::Matrix3d::Identity(), held, truth);
}

constexpr double kIdealLight = 0.25;  // of the light's intensity in the ideal capture

// The same scene and light path with every nuisance of the sensor and the room off (no noise, no
// clipping: a quarter of the light at 16 bits; no motion blur, hand, ambient, room reflections or
// emitter), rendered as the build reads each frame: what near-light sampling alone costs against
// the oracle's directional renders, so truth_lights minus this row is what the nuisances cost.
RelitScore IdealNearRow(const Scene& scene, const PipelineOptions& o, const HeldOutLights& held,
                        const TruthRenders& truth, ChainBuildResult* out) {
  Scene ideal = scene;
  Nuisances& n = ideal.nuisances;
  n.shot_noise = n.read_noise = n.motion_blur = n.hand = n.ambient = n.environment = false;
  n.emitter_visible = n.black_level = n.saturation = false;
  ideal.light.intensity_w_sr *= kIdealLight;  // nothing reaches the full well
  ideal.sensor.bit_depth = 16;
  const SyntheticCapture capture(ideal, o.frames, o.seed);
  const FrameLoader load = [&capture](const LightLogEntry& e, Frame* f) {
    *f = capture.RenderFrame(static_cast<int>(e.index));
    return Status::Ok();
  };
  return TruthLightsRow(capture, o, held, truth, load, {}, out);
}

// The chain on the true rig: the tracker and the build with the true calibration.
RelitScore TruthRigRow(const SyntheticCapture& capture, const PipelineOptions& o,
                       const HeldOutLights& held, const TruthRenders& truth, LightLog* log) {
  const Rig rig = TruthRigOf(capture);
  std::vector<std::string> files;
  for (int i = 0; i < o.frames; ++i) {
    char name[64];
    std::snprintf(name, sizeof name, "frames/frame_%04d.png", i);
    files.push_back(SessionPath(o, name));
  }
  PlanarImage ambient_mean;
  if (o.ambient)
    ThrowIfError(MeanLinearFrameOfFiles(SessionAmbientFiles(o), rig.response, &ambient_mean));
  ChainTrackOptions track = o.track;
  track.ambient = o.ambient ? &ambient_mean : nullptr;
  ThrowIfError(TrackFrameFiles(files, rig, track, log));
  const FrameLoader load = SessionFrameLoader(o);
  std::vector<Frame> ambient;
  if (o.ambient) ThrowIfError(SessionAmbientFrames(o, &ambient));
  ChainBuildResult out;
  ThrowIfError(BuildChainDataset(rig, *log, load, ambient, o.build, &out));
  return ScoreRelit(out.maps, out.mask, Eigen::Matrix3d::Identity(), held, truth);
}

// The session's frames and light log through the build with other options (the other route).
RelitScore OtherRouteRow(const SyntheticCapture& capture, const PipelineOptions& o,
                         const PipelineSession& s, const ChainBuildOptions& build,
                         const HeldOutLights& held, const TruthRenders& truth,
                         ChainBuildResult* out) {
  const FrameLoader load = SessionFrameLoader(o);
  std::vector<Frame> ambient;
  if (o.ambient) ThrowIfError(SessionAmbientFrames(o, &ambient));
  ThrowIfError(BuildChainDataset(s.rig, s.lights, load, ambient, build, out));
  const Eigen::Matrix3d maps_from_table =
      s.rig.table->cam_from_table.linear().transpose() * capture.scene().cam_from_table.linear();
  return ScoreRelit(out->maps, out->mask, maps_from_table, held, truth);
}

// The path before the chain: the session's frames and lights.lp through `pif build --images --lp
// --fit-space linear` (one direction per photograph, the frames taken as sRGB).
RelitScore RtiBuildRow(const SyntheticCapture& capture, const PipelineOptions& o,
                       const HeldOutLights& held, const TruthRenders& truth) {
  RtiLoadOptions load;
  load.images_dir = SessionPath(o, "frames");
  load.lp_path = SessionPath(o, "lights.lp");
  load.fit_space = ColorEncoding::kLinear;
  load.quiet = true;
  RtiCapture rti;
  ThrowIfError(LoadRtiCapture(load, &rti));
  RtiBuildOptions build;
  build.quality = o.build.quality;
  build.threads = o.build.fit.threads;
  RtiBuildResult r;
  ThrowIfError(BuildRtiDataset(rti, build, "", &r));
  // Its light frame is the .lp's: x right, y up, z towards the camera.
  const Eigen::Matrix3d lp_from_cam = Eigen::Vector3d(1, -1, -1).asDiagonal();
  return ScoreRelit(r.maps, {}, lp_from_cam * capture.scene().cam_from_table.linear(), held, truth);
}

void PutScore(Json* j, const std::string& prefix, const RelitScore& s) {
  (*j)[prefix + "_psnr_db"] = s.psnr_db;
  (*j)[prefix + "_psnr_min_db"] = s.psnr_min_db;
  (*j)[prefix + "_psnr_covered_db"] = s.psnr_covered_db;
  (*j)[prefix + "_psnr_uncovered_db"] = s.psnr_uncovered_db;
}

// Tracking and calibration against the truth.
void PutEstimates(const SyntheticCapture& capture, const Eigen::Vector3d& centre_in_table,
                  const PipelineSession& s, Json* j) {
  const SceneTruth t = capture.Truth();
  const Eigen::Vector3d centre = t.cam_from_table * centre_in_table;
  std::vector<double> pos_err;
  for (const LightLogEntry& e : s.lights.frames) {
    if (!e.accepted || !e.position_in_cam) continue;
    const Eigen::Vector3d truth = t.frames[e.index].light_in_cam;
    pos_err.push_back((*e.position_in_cam - truth).norm() / (truth - centre).norm());
  }
  const TrackerDirErrors dir = TrackerDirErrorsOf(capture, centre_in_table, s.lights);
  // The spot's aims from the table against the true axes, and what aiming every frame at the
  // scene's centre would be off by.
  std::vector<double> aim_err, aim_centre_err;
  for (const LightLogEntry& e : s.lights.frames) {
    if (!e.accepted || !e.aim_in_cam || !e.position_in_cam) continue;
    const Eigen::Vector3d truth = t.cam_from_table.linear() * t.frames[e.index].aim_in_table;
    aim_err.push_back(AngleDeg(*e.aim_in_cam, truth));
    aim_centre_err.push_back(AngleDeg(centre - *e.position_in_cam, truth));
  }
  if (!aim_err.empty()) {
    (*j)["aim_err_median_deg"] = Quantile(aim_err, 0.5);
    (*j)["aim_err_p95_deg"] = Quantile(aim_err, 0.95);
    (*j)["aim_at_centre_err_median_deg"] = Quantile(aim_centre_err, 0.5);
  }
  if (s.lights.spot_cone_deg)
    (*j)["spot_cone_deg"] = {s.lights.spot_cone_deg->x(), s.lights.spot_cone_deg->y()};
  (*j)["aim_s"] = s.aim.seconds;
  (*j)["frames_tracked"] = s.lights.accepted();
  (*j)["tracker_median_deg"] = dir.median_deg;
  (*j)["tracker_p95_deg"] = dir.p95_deg;
  (*j)["position_err_rel"] = Quantile(pos_err, 0.5);
  double worst_mm = 0;
  for (const RigSphere& r : s.rig.spheres) {
    double best = 1e9;
    for (const SphereTruth& st : t.spheres)
      best = std::min(best, (r.center_in_cam - st.center_in_cam).norm() * 1e3);
    worst_mm = std::max(worst_mm, best);
  }
  (*j)["sphere_center_mm_err"] = worst_mm;
  (*j)["plane_normal_deg_err"] =
      s.rig.table ? AngleDeg(s.rig.table->plane.normal_in_cam, t.table_normal_in_cam) : -1.0;
}

struct BenchPipelineOptions {
  PipelineOptions run;
  std::string out;                    // session folder (empty: a temporary one, removed afterwards)
  std::string resampling = "direct";  // the chain's route; the other is measured beside it
  bool json = false;
};

class BenchPipelineCommand : public Command {
 public:
  void AddOptions(OptionSet* app) override {
    app->add_option("--seed", o_.run.seed, "seed of the synthetic capture")->capture_default_str();
    app->add_option("--frames", o_.run.frames, "frames of the capture")->capture_default_str();
    app->add_option("--scene", o_.run.scene_path, "scene JSON (default: the built-in tabletop)");
    app->add_option("--out", o_.out, "keep the session in this folder (default: a temporary one)");
    app->add_option("--tile-px", o_.run.build.fit.tile_px, "pixels sharing a light direction")
        ->capture_default_str();
    app->add_option("--resampling", o_.resampling, "the build's route: direct or grid")
        ->capture_default_str();
    app->add_option("--grid-cell-deg", o_.run.build.fit.grid_cell_deg, "the grid's cell size")
        ->capture_default_str();
    app->add_option("--grid-kernel-deg", o_.run.build.fit.grid_kernel_deg, "the grid's kernel σ")
        ->capture_default_str();
    app->add_option("--board-views", o_.run.board_views, "chessboard views for the camera")
        ->capture_default_str();
    app->add_option("--lambda", o_.run.build.fit.lambda, "the build's Tikhonov weight on l(l+1)")
        ->capture_default_str();
    app->add_flag("--reuse", o_.run.reuse_capture,
                  "with --out: keep that session's frames and rig from an earlier run");
    app->add_flag("--no-fit-cone{false}", o_.run.track.aim.fit_cone,
                  "keep the spot's cone at the build's angles instead of estimating it");
    app->add_flag("--no-aim{false}", o_.run.track.estimate_spot_aim,
                  "aim every spot at the image centre's table point instead of estimating");
    app->add_flag("--no-matte-power{false}", o_.run.build.matte_power,
                  "every frame's light at the same power (no reading off the matte sphere)");
    app->add_option("--lmax", o_.run.build.fit.lmax,
                    "highest SH band (with --order auto: a block's highest)")
        ->capture_default_str();
    app->add_option("--order", order_,
                    "fixed (lmax everywhere) or auto (per 8x8 block, the direct route)")
        ->capture_default_str();
    app->add_flag("--json", o_.json, "print JSON");
  }

  Status Run(CommandContext& ctx) override {
    const auto t0 = std::chrono::steady_clock::now();
    PipelineOptions o = o_.run;
    if (Status s = ParseOrderOption(order_, &o.build.fit.adaptive_order); !s.ok()) return s;
    if (!ParseShResampling(o_.resampling, &o.build.fit.resampling))
      return Status::InvalidInput("--resampling must be direct or grid, not '" + o_.resampling +
                                  "'");
    const bool temporary = o_.out.empty();
    o.out_dir = temporary ? (fs::temp_directory_path() /
                             ("pif-bench-pipeline-" + std::to_string(std::random_device{}())))
                                .string()
                          : o_.out;
    o.json = false;
    std::string why;
    if (!o.Check(&why)) return Status::InvalidInput(why);
    std::ostringstream quiet_out;
    CommandContext quiet{quiet_out, ctx.err, true};
    PipelineSession s;
    Status st = RunPipeline(o, quiet, &s);
    Json j;
    j["seed"] = o.seed;
    j["frames"] = o.frames;
    if (st.ok()) st = Evaluate(o, s, &j);
    if (temporary) {
      std::error_code ec;
      fs::remove_all(o.out_dir, ec);
    }
    if (!st.ok()) return st;
    j["total_s"] = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    j["peak_rss_mb"] = PeakRssMb();
    if (o_.json) {
      ctx.out << j.dump(2) << "\n";
    } else {
      for (auto it = j.begin(); it != j.end(); ++it)
        ctx.out << it.key() << ": " << it.value().dump() << "\n";
    }
    return Status::Ok();
  }

 private:
  Status Evaluate(const PipelineOptions& o, const PipelineSession& s, Json* j) {
    Scene scene = DefaultScene();
    if (!o.scene_path.empty()) ThrowIfError(LoadScene(o.scene_path, &scene));
    const SyntheticCapture capture(scene, o.frames, o.seed);
    const Eigen::Vector3d centre = SceneCentreInTable(capture);
    const TruthRenders truth = RenderTruth(capture, s.held_out, o.build.fit.threads);
    PutScore(j, "relit", s.score);
    (*j)["relit_psnr_db"] = s.score.psnr_db;
    Json stages;
    for (const auto& row : s.report)
      if (row.contains("seconds")) stages[row["stage"].get<std::string>()] = row["seconds"];
    auto t0 = std::chrono::steady_clock::now();
    PutScore(j, "oracle", OracleScore(capture, centre, s.held_out, truth, o.build.fit));
    stages["oracle"] = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    t0 = std::chrono::steady_clock::now();
    ChainBuildResult truth_build;
    std::vector<Frame> ambient;
    if (o.ambient) ThrowIfError(SessionAmbientFrames(o, &ambient));
    PutScore(j, "truth_lights",
             TruthLightsRow(capture, o, s.held_out, truth, SessionFrameLoader(o), ambient,
                            &truth_build));
    stages["truth_lights"] =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    t0 = std::chrono::steady_clock::now();
    ChainBuildResult ideal;
    PutScore(j, "ideal_near", IdealNearRow(scene, o, s.held_out, truth, &ideal));
    (*j)["ideal_near_samples_clipped"] = ideal.fit.samples_clipped;
    (*j)["ideal_near_pixels_masked"] = ideal.fit.pixels_masked;
    (*j)["truth_lights_pixels_masked"] = truth_build.fit.pixels_masked;
    stages["ideal_near"] =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    t0 = std::chrono::steady_clock::now();
    PipelineSession truth_rig;
    PutScore(j, "truth_rig", TruthRigRow(capture, o, s.held_out, truth, &truth_rig.lights));
    truth_rig.rig = TruthRigOf(capture);
    Json tr;
    PutEstimates(capture, centre, truth_rig, &tr);
    (*j)["truth_rig_tracker_median_deg"] = tr["tracker_median_deg"];
    (*j)["truth_rig_tracker_p95_deg"] = tr["tracker_p95_deg"];
    (*j)["truth_rig_position_err_rel"] = tr["position_err_rel"];
    stages["truth_rig"] =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    t0 = std::chrono::steady_clock::now();
    PutScore(j, "rti_build", RtiBuildRow(capture, o, s.held_out, truth));
    stages["rti_build"] =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    // The other resampling route on the same frames and light log.
    t0 = std::chrono::steady_clock::now();
    ChainBuildOptions other = o.build;
    other.fit.resampling =
        o.build.fit.resampling == ShResampling::kGrid ? ShResampling::kDirect : ShResampling::kGrid;
    ChainBuildResult other_build;
    const std::string other_name = ShResamplingName(other.fit.resampling);
    PutScore(j, other_name, OtherRouteRow(capture, o, s, other, s.held_out, truth, &other_build));
    (*j)[other_name + "_build_s"] = other_build.seconds;
    stages[other_name] =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (other.fit.resampling == ShResampling::kGrid) {
      (*j)["grid_cells"] = other_build.fit.grid_cells;
      (*j)["grid_empty_fraction"] = other_build.fit.grid_empty_fraction;
    }
    PutEstimates(capture, centre, s, j);
    (*j)["build_s"] = s.build.seconds;
    (*j)["dataset_bytes"] = SerializePif(s.build.dataset).size();
    (*j)["order"] = s.build.fit.block_lmax.empty() ? "fixed" : "auto";
    (*j)["mean_coeffs"] = s.build.fit.block_lmax.empty() ? double(ShCount(s.build.maps.lmax))
                                                         : MeanCoeffs(s.build.fit.block_lmax);
    (*j)["build_parts_s"] = {{"read", s.build.read_s},
                             {"accumulate", s.build.accumulate_s},
                             {"solve", s.build.solve_s},
                             {"encode", s.build.encode_s}};
    (*j)["build_accumulator_mb"] = s.build.fit.bytes / 1e6;
    (*j)["frames_left_out_power"] = s.build.left_out.size() - s.build.frames_uncertain;
    (*j)["frames_left_out_uncertain"] = s.build.frames_uncertain;
    (*j)["pixels_masked"] = s.build.fit.pixels_masked;
    (*j)["pixels_dark"] = s.build.fit.pixels_dark;
    (*j)["pixels_fallback"] = s.build.fit.pixels_fallback;
    (*j)["samples_clipped"] = s.build.fit.samples_clipped;
    (*j)["resampling"] = ShResamplingName(o.build.fit.resampling);
    std::ostringstream model;
    model << BuildLightModelName(s.build.model);
    if (s.build.model == BuildLightModel::kSpot && s.lights.spot_cone_deg)
      model << " (aims from the table, cone " << s.lights.spot_cone_deg->x() << "/"
            << s.lights.spot_cone_deg->y() << " deg "
            << (o.track.aim.fit_cone ? "estimated" : "given") << ")";
    (*j)["near_light_model"] = model.str();
    (*j)["near_light_model_reason"] = s.build.model_reason;
    (*j)["held_out_nearest_deg"] = s.held_out.nearest_deg;
    (*j)["relit_per_light_db"] = s.score.per_light_db;
    t0 = std::chrono::steady_clock::now();
    if (Status st = BuildMemoryRows(o, s, j); !st.ok()) return st;
    stages["build_memory"] =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    (*j)["stage_s"] = stages;
    return Status::Ok();
  }

  // A number as text that reads back to the same double.
  static std::string FullPrecision(double v) {
    std::ostringstream text;
    text.precision(17);
    text << v;
    return text.str();
  }

  // `pif build SESSION` as its own process on the first N accepted frames, N up to all of them:
  // its peak memory against the frame count (the build streams, so it should not grow).
  Status BuildMemoryRows(const PipelineOptions& o, const PipelineSession& s, Json* j) {
    const std::string exe = SelfExecutablePath();
    if (exe.empty()) return Status::Internal("cannot find this executable (/proc/self/exe)");
    const int all = s.lights.accepted();
    Json rows = Json::array();
    for (int n : {all / 4, all / 2, all}) {
      if (n < 1) continue;
      const std::string out = (fs::path(o.out_dir) / ("memory_" + std::to_string(n) + ".pif"));
      const std::vector<std::string> argv = {exe,
                                             "build",
                                             o.out_dir,
                                             "--out",
                                             out,
                                             "--max-frames",
                                             std::to_string(n),
                                             "--lmax",
                                             std::to_string(o.build.fit.lmax),
                                             "--lambda",
                                             FullPrecision(o.build.fit.lambda),
                                             "--quality",
                                             FullPrecision(o.build.quality),
                                             "--threads",
                                             std::to_string(o.build.fit.threads),
                                             "--resampling",
                                             ShResamplingName(o.build.fit.resampling),
                                             "--json"};
      ChildRun run;
      if (Status st = RunChildProcess(argv, &run); !st.ok()) return st;
      std::error_code ec;
      fs::remove(out, ec);
      if (run.exit_code != 0)
        return Status::Internal("pif build --max-frames " + std::to_string(n) + " exited with " +
                                std::to_string(run.exit_code));
      const Json built = Json::parse(run.stdout_text, nullptr, false);
      rows.push_back({{"frames", built.value("frames_used", n)},
                      {"peak_rss_mb", built.value("peak_rss_mb", 0.0)},  // its own VmHWM
                      {"accumulator_mb", built.value("accumulator_mb", 0.0)},
                      {"build_s", built.value("build_s", 0.0)},
                      {"wall_s", run.wall_s}});
    }
    (*j)["build_peak_rss_by_frames"] = rows;
    return Status::Ok();
  }

  BenchPipelineOptions o_;
  std::string order_ = "fixed";  // --order
};

}  // namespace

std::unique_ptr<Command> MakeBenchPipelineCommand() {
  return std::make_unique<BenchPipelineCommand>();
}

}  // namespace pif
