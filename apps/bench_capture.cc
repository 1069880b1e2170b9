// `pif bench capture [--json]`: the live capture session measured.
// - fps: the sustained grab -> track -> journal rate on replayed 1920x1080 synthetic frames (the
//   session's own threads: grab, track, write) with nothing dropped (the replay waits);
// - frames_dropped, latency_ms_p95: the same replay paced at the camera's 30 fps, dropping what
//   finds a queue full, as a live camera does;
// - build_s: that session's dataset (pif build SESSION);
// - frames_to_target_gap: frames the simulated person needs to bring the largest gap under 15 deg
//   following the hints, against one who ignores them (the session's logic with the true light
//   direction plus tracker-like noise in place of render + track), and the rendered loop with
//   the real tracker at a coarser gap as the check of that shortcut.
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <ostream>
#include <random>
#include <sstream>
#include <thread>

#include "apps/command.h"
#include "apps/pipeline_eval.h"
#include "capture/capture_session.h"
#include "capture/chain_build.h"
#include "synth/live_person.h"

namespace pif {
namespace {

namespace fs = std::filesystem;
// The rendered loop's person moves the light 3x the scene's 40 deg/s: ~100 rendered frames
// instead of ~300 to the coarse gap (the light-only loops keep the scene's speed).
constexpr double kRenderedSpeedDegPerS = 120;
using Clock = std::chrono::steady_clock;
using Json = nlohmann::ordered_json;

// Options of the bench.
struct BenchCaptureOptions {
  int distinct_frames = 12;  // 1080p frames rendered, then replayed in a loop
  int replay_frames = 300;   // frames each replay delivers (10 s at 30 fps)
  double camera_fps = 30;    // the paced replay's rate
  double target_gap_deg = 15;
  int loop_max_frames = 12000;     // the light-only loop's limit per person
  double rendered_gap_deg = 30;    // the rendered loop's target
  int rendered_max_frames = 400;   // and its limit
  double tracker_noise_deg = 0.5;  // the light-only loop's direction noise (1σ per axis)
  uint64_t seed = 1;
  bool json = false;
};

// Replays frames in a loop, paced at `fps` (0: as fast as taken).
class ReplaySource : public FrameSource {
 public:
  ReplaySource(const std::vector<Frame>* frames, int count, double fps)
      : frames_(frames), count_(count), fps_(fps) {}
  Status Next(Frame* frame, bool* end) override {
    if (next_ >= count_) return *end = true, Status::Ok();
    if (fps_ > 0) {
      if (next_ == 0) start_ = Clock::now();
      std::this_thread::sleep_until(start_ + std::chrono::duration<double>(next_ / fps_));
    }
    *frame = (*frames_)[next_ % frames_->size()];
    frame->index = next_;
    frame->timestamp_s = next_ / (fps_ > 0 ? fps_ : 30.0);
    ++next_;
    return Status::Ok();
  }
  std::string Describe() const override { return "replay of rendered frames"; }

 private:
  const std::vector<Frame>* frames_;
  int count_;
  double fps_;
  int next_ = 0;
  Clock::time_point start_;
};

fs::path TempSession(const std::string& name) {
  const fs::path d =
      fs::temp_directory_path() / ("pif_bench_capture_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(d);
  return d;
}

// One session of `source` into a fresh folder; the folder is left for the caller.
Status RunSession(const Rig& rig, const CaptureOptions& options, FrameSource* source,
                  const fs::path& dir, const SessionFrameTracker& tracker, CaptureReport* report,
                  CaptureSession** live = nullptr) {
  SessionWriter writer;
  SessionInfo info;
  info.source = source->Describe();
  if (Status s = writer.Create(dir.string(), info, rig); !s.ok()) return s;
  CaptureSession session(rig, options, &writer);
  if (tracker) session.set_tracker(tracker);
  if (live) *live = &session;
  const Status s = session.Run(source, report);
  if (live) *live = nullptr;
  return s;
}

// The 1080p rig of the default scene: the same view, 2.25x the pixels on each axis.
Scene Scene1080p() {
  Scene scene = DefaultScene();
  Camera& c = scene.camera;
  const double k = 1080.0 / c.height_px;
  c.fx_px *= k, c.fy_px *= k;
  c.width_px = 1920, c.height_px = 1080;
  c.cx_px = 959.5, c.cy_px = 539.5;
  return scene;
}

class BenchCaptureCommand : public Command {
 public:
  void AddOptions(OptionSet* app) override {
    app->add_option("--distinct-frames", o_.distinct_frames, "1080p frames rendered to replay")
        ->capture_default_str();
    app->add_option("--replay-frames", o_.replay_frames, "frames per replay")
        ->capture_default_str();
    app->add_option("--target-gap-deg", o_.target_gap_deg, "the coverage loop's target")
        ->capture_default_str();
    app->add_option("--loop-max-frames", o_.loop_max_frames, "the light-only loop's frame limit")
        ->capture_default_str();
    app->add_option("--rendered-gap-deg", o_.rendered_gap_deg, "the rendered loop's target")
        ->capture_default_str();
    app->add_option("--rendered-max-frames", o_.rendered_max_frames,
                    "the rendered loop's frame limit (0: skip it)")
        ->capture_default_str();
    app->add_flag("--json", o_.json, "print JSON");
  }

  Status Run(CommandContext& ctx) override {
    if (o_.distinct_frames < 1 || o_.replay_frames < 1 || o_.loop_max_frames < 1)
      return Status::InvalidInput("frame counts must be >= 1");
    Json j;
    j["subject"] = "capture";
    if (Status s = Throughput(ctx, &j); !s.ok()) return s;
    if (Status s = CoverageLoop(ctx, &j); !s.ok()) return s;
    j["peak_rss_mb"] = PeakRssMb();
    if (o_.json) {
      ctx.out << j.dump(2) << "\n";
    } else {
      ctx.out << "capture: " << j["fps"].get<double>() << " fps sustained at 1920x1080, "
              << j["frames_dropped"] << " dropped at " << o_.camera_fps << " fps, latency p95 "
              << j["latency_ms_p95"].get<double>() << " ms, build " << j["build_s"].get<double>()
              << " s; frames to a " << o_.target_gap_deg
              << " deg gap: " << j["frames_to_target_gap"] << " following the hints, "
              << j["frames_to_target_gap_ignoring_hints"] << " ignoring them\n";
    }
    return Status::Ok();
  }

 private:
  // The replays at 1920x1080: unpaced (fps), paced (drops, latency), and the build.
  Status Throughput(CommandContext& ctx, Json* j) {
    const SyntheticCapture capture(Scene1080p(), o_.distinct_frames, o_.seed);
    const Rig rig = TruthRigOf(capture);
    const auto t0 = Clock::now();
    const std::vector<Frame> frames = capture.RenderFrames(0, o_.distinct_frames, 0);
    (*j)["render_s"] = std::chrono::duration<double>(Clock::now() - t0).count();
    (*j)["width"] = 1920, (*j)["height"] = 1080;
    CaptureOptions options;
    options.target_gap_deg = 0;  // run through every frame
    options.drop_when_full = false;
    ReplaySource unpaced(&frames, o_.replay_frames, 0);
    CaptureReport fast;
    const fs::path d1 = TempSession("fast");
    if (Status s = RunSession(rig, options, &unpaced, d1, nullptr, &fast); !s.ok()) return s;
    fs::remove_all(d1);
    (*j)["fps"] = fast.progress.fps;
    (*j)["fps_frames"] = fast.progress.tracked;
    options.drop_when_full = true;
    ReplaySource paced(&frames, o_.replay_frames, o_.camera_fps);
    CaptureReport live;
    const fs::path d2 = TempSession("paced");
    if (Status s = RunSession(rig, options, &paced, d2, nullptr, &live); !s.ok()) return s;
    (*j)["camera_fps"] = o_.camera_fps;
    (*j)["frames_dropped"] = live.progress.dropped;
    (*j)["frames_dropped_at_write"] = live.progress.dropped_at_write;
    (*j)["paced_fps"] = live.progress.fps;
    (*j)["latency_ms_p50"] = live.latency_ms_p50;
    (*j)["latency_ms_p95"] = live.latency_ms_p95;
    (*j)["write_ms_median"] = live.write_ms_median;
    (*j)["accepted"] = live.progress.accepted;
    (*j)["rejected"] = live.progress.rejected;
    // The session's dataset, as `pif build SESSION` builds it.
    SessionContents session;
    if (Status s = ReadSessionFolder(d2.string(), &session); !s.ok()) return s;
    const std::string dir = d2.string();
    const FrameLoader load = [dir](const LightLogEntry& e, Frame* f) {
      return LoadSessionFrame(dir, e, f);
    };
    ChainBuildResult built;
    const auto b0 = Clock::now();
    const Status bs = BuildChainDataset(session.rig, session.log, load, {}, {}, &built);
    (*j)["build_s"] = std::chrono::duration<double>(Clock::now() - b0).count();
    (*j)["build_frames"] = built.frames_used;
    if (!bs.ok()) (*j)["build_error"] = bs.message();
    fs::remove_all(d2);
    if (!ctx.quiet) ctx.err << "capture: replays done\n";
    return Status::Ok();
  }

  // The coverage loop: light only for both persons, then rendered with the real tracker.
  Status CoverageLoop(CommandContext& ctx, Json* j) {
    for (const bool follow : {true, false}) {
      int frames = 0;
      double gap = 0;
      if (Status s = LightOnlyLoop(follow, &frames, &gap); !s.ok()) return s;
      (*j)[follow ? "frames_to_target_gap" : "frames_to_target_gap_ignoring_hints"] = frames;
      (*j)[follow ? "final_gap_deg" : "final_gap_deg_ignoring_hints"] = gap;
    }
    const double f = (*j)["frames_to_target_gap"].get<double>();
    const double i = (*j)["frames_to_target_gap_ignoring_hints"].get<double>();
    (*j)["hints_frame_saving"] = 1 - f / i;
    (*j)["target_gap_deg"] = o_.target_gap_deg;
    (*j)["frames_to_target_gap_mode"] = "session logic on the true light direction + " +
                                        std::to_string(o_.tracker_noise_deg) +
                                        " deg noise (no render, no tracker)";
    if (o_.rendered_max_frames > 0) {
      int frames = 0;
      double gap = 0;
      if (Status s = RenderedLoop(&frames, &gap); !s.ok()) return s;
      (*j)["rendered_loop_gap_deg"] = o_.rendered_gap_deg;
      (*j)["rendered_frames_to_gap"] = frames;
      (*j)["rendered_final_gap_deg"] = gap;
      (*j)["rendered_person_speed_deg_per_s"] = kRenderedSpeedDegPerS;
    }
    if (!ctx.quiet) ctx.err << "capture: coverage loops done\n";
    return Status::Ok();
  }

  // The person and the session without render or tracker: frames until the gap is below target
  // (the limit when never).
  Status LightOnlyLoop(bool follow, int* frames, double* gap) {
    auto capture = std::make_shared<SyntheticCapture>(DefaultScene(), o_.loop_max_frames, o_.seed);
    const Rig rig = TruthRigOf(*capture);
    CaptureOptions options;
    options.target_gap_deg = o_.target_gap_deg;
    options.drop_when_full = false;
    CaptureSession* live = nullptr;
    const Eigen::Isometry3d cam_from_table = capture->scene().cam_from_table;
    LightHint hint = [&]() -> std::optional<Eigen::Vector3d> {
      if (!live) return std::nullopt;
      return cam_from_table.linear().transpose() *
             CamDirOfHemisphere(rig, live->ProgressWhenCaughtUp().hint_dir);
    };
    LivePersonOptions person;
    person.follow_hints = follow;
    person.render = false;
    SyntheticLiveSource source(capture, person, hint);
    Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
    for (const RigSphere& s : rig.spheres) centroid += s.center_in_cam / rig.spheres.size();
    std::mt19937_64 rng(o_.seed);
    std::normal_distribution<double> noise(0, o_.tracker_noise_deg * M_PI / 180);
    const SessionFrameTracker truth = [&](const Frame& f, FrameTrack* t, LightLogEntry* e) {
      std::istringstream in(f.metadata.at("light_in_table"));
      Eigen::Vector3d p;
      in >> p.x() >> p.y() >> p.z();
      const Eigen::Vector3d dir = (cam_from_table * p - centroid).normalized();
      *t = FrameTrack{};
      t->index = f.index, t->accepted = true;
      t->light.ok = true;
      t->light.dir_in_cam =
          (dir + Eigen::Vector3d(noise(rng), noise(rng), noise(rng))).normalized();
      t->light.dir_std_deg = o_.tracker_noise_deg;
      *e = LightLogEntryOf(*t, "frame", f.exposure_s);
      return Status::Ok();
    };
    CaptureReport report;
    const fs::path dir = TempSession(follow ? "follow" : "ignore");
    const Status s = RunSession(rig, options, &source, dir, truth, &report, &live);
    fs::remove_all(dir);
    *frames = static_cast<int>(report.progress.grabbed);
    *gap = report.progress.max_gap_deg;
    return s;
  }

  // The follower rendered at 640x480 and tracked by the real tracker, to a coarser gap.
  Status RenderedLoop(int* frames, double* gap) {
    auto capture =
        std::make_shared<SyntheticCapture>(DefaultScene(), o_.rendered_max_frames, o_.seed);
    const Rig rig = TruthRigOf(*capture);
    CaptureOptions options;
    options.target_gap_deg = o_.rendered_gap_deg;
    options.drop_when_full = false;
    CaptureSession* live = nullptr;
    const Eigen::Isometry3d table_from_cam = capture->scene().cam_from_table.inverse();
    LightHint hint = [&]() -> std::optional<Eigen::Vector3d> {
      if (!live) return std::nullopt;
      const CaptureProgress screen = live->ProgressWhenCaughtUp();  // independent of the load
      return table_from_cam.linear() * CamDirOfHemisphere(rig, screen.hint_dir);
    };
    LivePersonOptions person;
    person.speed_deg_per_s = kRenderedSpeedDegPerS;
    SyntheticLiveSource source(capture, person, hint);
    CaptureReport report;
    const fs::path dir = TempSession("rendered");
    const Status s = RunSession(rig, options, &source, dir, nullptr, &report, &live);
    fs::remove_all(dir);
    *frames = static_cast<int>(report.progress.grabbed);
    *gap = report.progress.max_gap_deg;
    return s;
  }

  BenchCaptureOptions o_;
};

}  // namespace

std::unique_ptr<Command> MakeBenchCaptureCommand() {
  return std::make_unique<BenchCaptureCommand>();
}

}  // namespace pif
