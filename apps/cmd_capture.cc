// `pif capture --source SPEC --rig rig.json --out SESSION [--target-gap-deg G] [--max-frames N]
// [--headless] [--resume]`: the live capture session. Frames are grabbed, tracked, accepted or
// rejected and journaled into the session folder while the person holding the light is told which
// directions are still missing; the session stops when the largest gap is below the target.
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <csignal>
#include <filesystem>
#include <mutex>
#include <nlohmann/json.hpp>
#include <ostream>
#include <thread>

#include <unistd.h>

#include "apps/capture_view.h"
#include "apps/command.h"
#include "apps/pipeline_eval.h"
#include "capture/capture_session.h"
#include "capture/frame_radiometry.h"
#include "capture/frame_sources.h"
#include "capture/session_folder.h"
#include "synth/live_person.h"
#include "synth/scene_json.h"

namespace pif {
namespace {

namespace fs = std::filesystem;

// Options of `pif capture`.
struct CaptureCommandOptions {
  std::string source;  // the source spec
  std::string rig;     // rig.json (the session's own on --resume; the truth for synthetic)
  std::string out;     // the session folder
  bool resume = false;
  bool headless = false;
  bool json = false;
  CaptureOptions session;
  CameraSettings camera;
  double exposure_ms = 10;            // the locked exposure
  std::string frame_format = "tiff";  // how frames/ holds the accepted frames
  bool ignore_hints = false;          // synthetic: the person ignores the hints
  int synthetic_frames = 900;         // synthetic: frames before the source ends
  uint64_t seed = 1;                  // synthetic: the walk and the noise
  LivePersonOptions person;

  bool Check(std::string* why) const {
    if (source.empty())
      return *why =
                 "give --source SPEC (v4l2:/dev/videoN, libcamera:ID, "
                 "video:FILE, images:DIR or synthetic[:SCENE.json])",
             false;
    if (out.empty()) return *why = "give --out SESSION (the session folder)", false;
    if (!(exposure_ms > 0)) return *why = "--exposure-ms must be > 0", false;
    if (synthetic_frames < 1) return *why = "--synthetic-frames must be >= 1", false;
    if (frame_format != "tiff" && frame_format != "png")
      return *why = "--frame-format must be tiff or png", false;
    return session.Check(why) && person.Check(why);
  }
};

// Delivers a frame already grabbed first, then the source's.
class PeekedSource : public FrameSource {
 public:
  PeekedSource(FrameSource* source, Frame first) : source_(source), first_(std::move(first)) {}
  Status Next(Frame* frame, bool* end) override {
    if (!used_) return used_ = true, *frame = std::move(first_), Status::Ok();
    return source_->Next(frame, end);
  }
  std::string Describe() const override { return source_->Describe(); }

 private:
  FrameSource* source_;
  Frame first_;
  bool used_ = false;
};

std::atomic<bool>* g_stop = nullptr;  // the running session's stop flag, for SIGINT/SIGTERM
extern "C" void OnSignal(int) {
  if (g_stop) g_stop->store(true);
}

nlohmann::ordered_json ReportJson(const CaptureCommandOptions& o, const CaptureReport& r,
                                  const std::string& source_line) {
  const CaptureProgress& p = r.progress;
  nlohmann::ordered_json j;
  j["out"] = o.out;
  j["source"] = source_line;
  j["stopped_by"] = r.stopped_by;
  j["grabbed"] = p.grabbed;
  j["tracked"] = p.tracked;
  j["accepted"] = p.accepted;
  j["rejected"] = p.rejected;
  j["dropped"] = p.dropped;
  j["dropped_at_write"] = p.dropped_at_write;
  j["samples"] = p.samples;
  j["max_gap_deg"] = p.max_gap_deg;
  j["target_gap_deg"] = o.session.target_gap_deg;
  j["largest_gap_dir"] = {p.largest_gap_dir.x(), p.largest_gap_dir.y(), p.largest_gap_dir.z()};
  j["hint_dir"] = {p.hint_dir.x(), p.hint_dir.y(), p.hint_dir.z()};
  j["fps"] = p.fps;
  j["elapsed_s"] = p.elapsed_s;
  j["latency_ms_p50"] = r.latency_ms_p50;
  j["latency_ms_p95"] = r.latency_ms_p95;
  j["write_ms_median"] = r.write_ms_median;
  return j;
}

class CaptureCommand : public Command {
 public:
  void AddOptions(OptionSet* app) override {
    app->add_option("--source", o_.source,
                    "v4l2:/dev/videoN | libcamera:ID | video:FILE | images:DIR | "
                    "synthetic[:SCENE.json]");
    app->add_option("--rig", o_.rig,
                    "rig.json (camera, spheres, table, response); --resume: the session's own; "
                    "synthetic: the scene's true rig");
    app->add_option("--out", o_.out, "the session folder (what pif build SESSION reads)");
    app->add_flag("--resume", o_.resume,
                  "continue the session in --out (same rig and camera, refused otherwise)");
    app->add_flag("--headless", o_.headless, "no window (automatic when there is no display)");
    app->add_option("--target-gap-deg", o_.session.target_gap_deg,
                    "stop once the largest gap between light directions is below this (0: never)")
        ->capture_default_str();
    app->add_option("--max-frames", o_.session.max_frames, "stop after this many frames (0: none)")
        ->capture_default_str();
    app->add_option("--min-separation-deg", o_.session.min_separation_deg,
                    "reject a light this close to one already held (degrees)")
        ->capture_default_str();
    app->add_option("--max-sigma-deg", o_.session.max_dir_std_deg,
                    "reject a light whose direction sigma is larger (degrees)")
        ->capture_default_str();
    app->add_option("--exposure-ms", o_.exposure_ms, "camera: locked exposure (ms)")
        ->capture_default_str();
    app->add_option("--gain", o_.camera.gain, "camera: locked gain (device units)")
        ->capture_default_str();
    app->add_option("--fps", o_.camera.fps, "camera: frame rate")->capture_default_str();
    app->add_option("--width", o_.camera.width, "camera: width (0: the rig's)");
    app->add_option("--height", o_.camera.height, "camera: height (0: the rig's)");
    app->add_flag("--allow-mjpeg", o_.camera.allow_mjpeg,
                  "v4l2: accept MJPEG (lossy, not radiometric)");
    app->add_option("--frame-format", o_.frame_format,
                    "frames/ as tiff (uncompressed, fast) or png (smaller, slow at 1080p)")
        ->capture_default_str();
    app->add_flag("--ignore-hints", o_.ignore_hints,
                  "synthetic: the simulated person ignores the coverage hints");
    app->add_option("--synthetic-frames", o_.synthetic_frames, "synthetic: frames of the source")
        ->capture_default_str();
    app->add_option("--seed", o_.seed, "synthetic: seed of the walk and the noise")
        ->capture_default_str();
    app->add_flag("--json", o_.json, "print the session's report as JSON");
  }

  Status Run(CommandContext& ctx) override {
    std::string why;
    if (!o_.Check(&why)) return Status::InvalidInput(why);
    SourceSpec spec;
    if (Status s = ParseSourceSpec(o_.source, &spec); !s.ok()) return s;
    o_.camera.exposure_s = o_.exposure_ms / 1000;
    o_.person.follow_hints = !o_.ignore_hints;
    // The live window needs the main thread; the session then runs on its own.
    bool window = !o_.headless && CaptureWindow::DisplayAvailable();
    if (Status s = LoadRigOrTruth(spec); !s.ok()) return s;
    if (Status s = OpenSource(spec); !s.ok()) return s;
    Frame first;
    bool end = false;
    if (Status s = source_->Next(&first, &end); !s.ok()) return s;
    if (end) return Status::InvalidInput(o_.source + " delivered no frame");
    if (first.width != rig_.camera.width_px || first.height != rig_.camera.height_px)
      return Status::InvalidInput("the camera delivers " + std::to_string(first.width) + "x" +
                                  std::to_string(first.height) + " but the rig was calibrated at " +
                                  std::to_string(rig_.camera.width_px) + "x" +
                                  std::to_string(rig_.camera.height_px) +
                                  ": give --width/--height or calibrate at this size");
    SessionInfo info;
    info.source = o_.source;
    info.source_line = source_->Describe();
    info.camera = {first.width, first.height, first.channels, first.bit_depth, first.bayer};
    info.controls = controls_;
    info.frame_format = o_.frame_format;
    info.settings = {{"target_gap_deg", o_.session.target_gap_deg},
                     {"min_separation_deg", o_.session.min_separation_deg},
                     {"max_dir_std_deg", o_.session.max_dir_std_deg},
                     {"exposure_s", o_.camera.exposure_s}};
    SessionWriter writer;
    LightLog held;
    if (o_.resume) {
      JournalReadReport jr;
      if (Status s = writer.Resume(o_.out, info, rig_, &jr); !s.ok()) return s;
      if (Status s = ReadSessionJournal(o_.out, &held, &jr); !s.ok()) return s;
      if (!ctx.quiet)
        ctx.err << "resuming " << o_.out << ": " << jr.accepted << " frames held"
                << (jr.torn_tail ? " (a line cut by the interruption was dropped)" : "") << "\n";
    } else if (Status s = writer.Create(o_.out, info, rig_); !s.ok()) {
      return s;
    }
    // Spotlight-off frames already in the session (ambient/): the tracker subtracts the room's
    // reflections and masks where they clip (Tracker::SetRoomImage).
    const std::vector<std::string> ambient_files = SessionAmbientFrameFiles(o_.out);
    if (!ambient_files.empty()) {
      if (Status s = MeanLinearFrameOfFiles(ambient_files, rig_.response, &ambient_); !s.ok())
        return Status(s.code(), "ambient frames: " + s.message());
      o_.session.track.ambient = &ambient_;
    }
    CaptureSession session(rig_, o_.session, &writer);
    session.Seed(held);
    session_ = &session;
    PeekedSource peeked(source_.get(), std::move(first));
    g_stop = session.StopFlag();
    std::signal(SIGINT, OnSignal);
    std::signal(SIGTERM, OnSignal);
    CaptureReport report;
    CaptureWindow view;
    if (window)
      if (Status opened = view.Open(); !opened.ok()) {
        ctx.err << "no live window (" << opened.message() << "); running headless\n";
        window = false;
      }
    const Status s = window ? RunWithWindow(&session, &peeked, &view, &report)
                            : RunHeadless(ctx, &session, &peeked, &report);
    std::signal(SIGINT, SIG_DFL);
    std::signal(SIGTERM, SIG_DFL);
    g_stop = nullptr;
    session_ = nullptr;
    if (!ctx.quiet && ::isatty(STDERR_FILENO)) ctx.err << "\n";  // ends the \r line
    if (o_.json)
      ctx.out << ReportJson(o_, report, info.source_line).dump(2) << "\n";
    else
      ctx.out << "session " << o_.out << " (" << report.stopped_by
              << "): " << ProgressLine(report.progress) << "\n  build it with: pif build " << o_.out
              << " --out " << (fs::path(o_.out) / "scene.pif").string() << "\n";
    return s;
  }

 private:
  // The rig: --rig, the session's own on --resume, or the synthetic scene's truth.
  Status LoadRigOrTruth(const SourceSpec& spec) {
    if (spec.kind == "synthetic") {
      Scene scene = DefaultScene();
      if (!spec.arg.empty())
        if (Status s = LoadScene(spec.arg, &scene); !s.ok()) return s;
      capture_ = std::make_shared<SyntheticCapture>(scene, o_.synthetic_frames, o_.seed);
    }
    std::string path = o_.rig;
    if (path.empty() && o_.resume) path = SessionFile(o_.out, "rig.json");
    if (!path.empty()) return ReadRig(path, &rig_);
    if (!capture_) return Status::InvalidInput("give --rig rig.json (pif calibrate writes it)");
    rig_ = TruthRigOf(*capture_);
    return Status::Ok();
  }

  Status OpenSource(const SourceSpec& spec) {
    if (spec.kind != "synthetic") return OpenFrameSource(spec, o_.camera, &source_, &controls_);
    // The person steers towards the largest gap the session reports, in the scene's table frame.
    const Eigen::Isometry3d table_from_cam = capture_->scene().cam_from_table.inverse();
    LightHint hint = [this, table_from_cam]() -> std::optional<Eigen::Vector3d> {
      if (!session_) return std::nullopt;
      const Eigen::Vector3d cam = CamDirOfHemisphere(rig_, session_->Progress().hint_dir);
      return (table_from_cam.linear() * cam).normalized();
    };
    source_ = std::make_unique<SyntheticLiveSource>(capture_, o_.person, hint);
    return Status::Ok();
  }

  // The session on this thread, a progress line every second on another.
  Status RunHeadless(CommandContext& ctx, CaptureSession* session, FrameSource* source,
                     CaptureReport* report) {
    std::atomic<bool> done{false};
    // A terminal gets the line rewritten every second; a log a new line every 10 s.
    const bool tty = ::isatty(STDERR_FILENO);
    std::thread progress([&] {
      while (!done) {
        for (int i = 0; i < (tty ? 10 : 100) && !done; ++i)
          std::this_thread::sleep_for(std::chrono::milliseconds(100));
        if (!ctx.quiet && !done)
          ctx.err << (tty ? "\r" : "") << ProgressLine(session->Progress()) << (tty ? "" : "\n")
                  << std::flush;
      }
    });
    const Status s = session->Run(source, report);
    done = true;
    progress.join();
    return s;
  }

  // The session on a thread, the window on this one.
  Status RunWithWindow(CaptureSession* session, FrameSource* source, CaptureWindow* view,
                       CaptureReport* report) {
    std::mutex m;
    Frame last;
    session->on_frame = [&](const Frame& f, const CaptureProgress&) {
      std::lock_guard<std::mutex> lock(m);
      last = f;
    };
    Status status;
    std::atomic<bool> done{false};
    std::thread worker([&] {
      status = session->Run(source, report);
      done = true;
    });
    while (!done) {
      Frame f;
      {
        std::lock_guard<std::mutex> lock(m);
        f = last;
      }
      if (f.width > 0 && !view->Show(f, session->Progress(), session->HeldDirections()))
        session->Stop();
      std::this_thread::sleep_for(std::chrono::milliseconds(30));
    }
    worker.join();
    return status;
  }

  CaptureCommandOptions o_;
  Rig rig_;
  PlanarImage ambient_;  // the mean of the session's spotlight-off frames (may be empty)
  std::shared_ptr<SyntheticCapture> capture_;
  std::unique_ptr<FrameSource> source_;
  std::map<std::string, std::string> controls_;
  CaptureSession* session_ = nullptr;  // the running session (for the synthetic person's hints)
};

}  // namespace

std::unique_ptr<Command> MakeCaptureCommand() { return std::make_unique<CaptureCommand>(); }

}  // namespace pif
