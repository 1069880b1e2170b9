#include "apps/pipeline.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <ostream>
#include <sstream>
#include <tuple>

#include "calibration/image_io.h"
#include "capture/chain_calibrate.h"
#include "capture/chain_track.h"
#include "capture/frame_radiometry.h"
#include "pif/io/atomic_file.h"
#include "pif/io/lp_file.h"
#include "pif/io/pif_file.h"
#include "synth/board.h"
#include "synth/output.h"
#include "synth/scene.h"
#include "synth/scene_json.h"
#include "tracker/track_report.h"

namespace pif {
namespace fs = std::filesystem;

namespace {

bool HasCommand(const std::string& name) {
  for (const CommandInfo& info : CommandTable())
    if (info.name == name) return true;
  return false;
}

// The files `pif render` wrote with `pattern` (printf, one int), indices [0, count).
std::vector<std::string> RenderedFiles(const PipelineOptions& o, const char* pattern, int count) {
  std::vector<std::string> files;
  for (int i = 0; i < count; ++i) {
    char name[64];
    std::snprintf(name, sizeof name, pattern, i);
    files.push_back(SessionPath(o, name));
  }
  return files;
}

// Links the rendered frames (not the board views, calibration frames or maps) into frames/, the
// image folder the tracker and the builder read, as a user's capture folder holds only them.
Status LinkFrames(const PipelineOptions& o) {
  std::error_code ec;
  fs::remove_all(SessionPath(o, "frames"), ec);
  fs::create_directories(SessionPath(o, "frames"), ec);
  for (const std::string& file : RenderedFiles(o, "capture/frame_%04d.png", o.frames)) {
    const fs::path to = fs::path(SessionPath(o, "frames")) / fs::path(file).filename();
    fs::create_hard_link(file, to, ec);
    if (ec) fs::copy_file(file, to, ec);
    if (ec) return Status::IoError("cannot place '" + file + "' in frames/: " + ec.message());
  }
  return Status::Ok();
}

// Writes the session's rig.json (after each calibration step, as the commands do).
Status WriteSessionRig(const PipelineOptions& o, const Rig& rig, std::string* out) {
  if (Status st = WriteRig(SessionPath(o, "rig.json"), rig); !st.ok()) return st;
  *out += "wrote " + SessionPath(o, "rig.json") + "\n";
  return Status::Ok();
}

// Typed step: the camera from the rendered chessboard views (capture/chain_calibrate.h).
Status CalibrateCameraStage(const PipelineOptions& o, PipelineSession* s, std::string* out) {
  const BoardSpec board = BoardSpec(Chessboard{}.grid);  // the board WriteBoardViews draws
  CameraCalibrationResult result;
  BoardViewsReport views;
  if (Status st =
          CalibrateCameraFromFiles(RenderedFiles(o, "capture/board_%04d.png", o.board_views), board,
                                   CameraCalibrationOptions(), &result, &views);
      !st.ok())
    return st;
  s->rig = Rig();
  s->rig.camera = result.camera;
  std::ostringstream line;
  line << "camera " << result.camera.width_px << "x" << result.camera.height_px << ": fx "
       << result.camera.fx_px << " fy " << result.camera.fy_px << " px, rms "
       << result.camera.rms_px << " px over " << views.used.size() << " views ("
       << views.rejected.size() << " rejected)\n";
  *out = line.str();
  return WriteSessionRig(o, s->rig, out);
}

// Typed step: the linear sensor's black level from the rendered dark frames.
Status CalibrateResponseStage(const PipelineOptions& o, PipelineSession* s, std::string* out) {
  Response& r = s->rig.response;
  r.kind = ResponseKind::kLinear;
  if (Status st = CalibrateBlackLevelFromFiles(
          RenderedFiles(o, "capture/calibration/dark_%04d.png", kCaptureCalibrationFrames), &r);
      !st.ok())
    return st;
  *out = "response linear; black level " +
         (r.black_level.empty() ? std::string("none") : std::to_string(r.black_level[0])) + "\n";
  return WriteSessionRig(o, s->rig, out);
}

// Typed step: the spheres and the table plane from the first 40 frames (enough for the per-pixel
// median and maximum the detector uses), with the radii and kinds the person who set up the rig
// knows; writes spheres_review.png.
Status CalibrateSpheresStage(const PipelineOptions& o, PipelineSession* s, std::string* out) {
  std::vector<cv::Mat> frames, clipped;
  if (Status st = ReadGrayFrames(RenderedFiles(o, "capture/frame_%04d.png", std::min(o.frames, 40)),
                                 &frames, &clipped);
      !st.ok())
    return st;
  RigSpheresOptions spheres;
  for (const auto& [radius_m, kind] : SphereRadiiAndKinds(SessionScene(o))) {
    spheres.radius_m.push_back(radius_m);
    spheres.kinds.push_back(kind);
  }
  RigSpheresResult found;
  if (Status st = CalibrateRigSpheres(frames, clipped, spheres, &s->rig, &found); !st.ok())
    return st;
  std::ostringstream line;
  line.precision(4);
  line << s->rig.spheres.size() << " spheres (" << found.calibration.summary.BriefReport() << ")";
  if (s->rig.table) line << "; table " << s->rig.table->plane.distance << " m away";
  line << "\n";
  for (const std::string& note : found.calibration.notes) line << "  note: " << note << "\n";
  *out = line.str();
  if (Status st = WritePng(SessionPath(o, "spheres_review.png"),
                           DrawSphereReview(PixelMedian(frames), s->rig.camera, s->rig.spheres));
      !st.ok())
    return st;
  return WriteSessionRig(o, s->rig, out);
}

// Typed step: the frames tracked through the rig's radiometry; writes track.json and lights.lp.
Status TrackStage(const PipelineOptions& o, PipelineSession* s, std::string* out) {
  const std::vector<std::string> files = RenderedFiles(o, "frames/frame_%04d.png", o.frames);
  PlanarImage ambient;
  if (o.ambient)
    if (Status st = MeanLinearFrameOfFiles(SessionAmbientFiles(o), s->rig.response, &ambient);
        !st.ok())
      return st;
  ChainTrackOptions track = o.track;
  track.ambient = o.ambient ? &ambient : nullptr;
  ChainTrackResult tracked;
  if (Status st = TrackFrameFiles(files, s->rig, track, &s->lights, &tracked); !st.ok()) return st;
  s->tracks = std::move(tracked.tracks);
  s->aim = tracked.aim;
  nlohmann::ordered_json report;
  report["mode"] = "sequence";
  std::vector<LpLight> lp;
  for (size_t i = 0; i < s->tracks.size(); ++i) {
    const LightLogEntry& e = s->lights.frames[i];
    nlohmann::ordered_json f = TrackFrameJson(e.frame, s->tracks[i]);
    if (e.matte_intensity > 0) f["matte_intensity"] = e.matte_intensity;
    if (e.aim_in_cam) f["aim_in_cam"] = {e.aim_in_cam->x(), e.aim_in_cam->y(), e.aim_in_cam->z()};
    report["frames"].push_back(std::move(f));
    if (e.accepted) lp.push_back({e.frame, LpDirFromCamDir(e.dir_in_cam), 0});
  }
  if (s->lights.spot_cone_deg)
    report["spot_cone_deg"] = {s->lights.spot_cone_deg->x(), s->lights.spot_cone_deg->y()};
  report["tracked"] = s->lights.accepted();
  report["images"] = s->lights.frames.size();
  if (Status st = WriteFileAtomically(SessionPath(o, "track.json"), report.dump(2) + "\n");
      !st.ok())
    return st;
  if (Status st = WriteFileAtomically(SessionPath(o, "lights.lp"), FormatLp(lp)); !st.ok())
    return st;
  if (s->lights.accepted() == 0) return Status::Internal("no frame was tracked");
  *out = "tracked " + std::to_string(s->lights.accepted()) + " of " +
         std::to_string(s->lights.frames.size()) + " frames (" +
         std::to_string(s->lights.with_position()) +
         " with a light position); wrote track.json, lights.lp\n";
  if (!tracked.aim_why.empty()) *out += "  spot aims not estimated (" + tracked.aim_why + ")\n";
  if (s->aim.frames > 0) {
    std::ostringstream aim;
    aim.precision(3);
    aim << "  spot aims from the table's brightness: " << s->aim.frames << " frames, median "
        << s->aim.aim_change_median_deg << " deg from the image centre, cone "
        << s->aim.cone_inner_deg << "/" << s->aim.cone_outer_deg << " deg, " << s->aim.seconds
        << " s\n";
    *out += aim.str();
  }
  return Status::Ok();
}

// Typed step: frames + light log + rig -> scene.pif.
Status BuildStage(const PipelineOptions& o, PipelineSession* s, std::string* out) {
  const FrameLoader load = SessionFrameLoader(o);
  std::vector<Frame> ambient;
  if (o.ambient)
    if (Status st = SessionAmbientFrames(o, &ambient); !st.ok()) return st;
  ChainBuildResult& b = s->build;
  if (Status st = BuildChainDataset(s->rig, s->lights, load, ambient, o.build, &b); !st.ok())
    return st;
  if (Status st = WritePifFile(SessionPath(o, "scene.pif"), b.dataset); !st.ok()) return st;
  std::ostringstream line;
  line << "wrote scene.pif: " << b.frames_used << " frames, light model "
       << BuildLightModelName(b.model) << ", " << ShResamplingName(o.build.fit.resampling)
       << " resampling, lmax " << b.maps.lmax << ", " << b.left_out.size() - b.frames_uncertain
       << " left out (the matte sphere refutes their light position), " << b.frames_uncertain
       << " (their position too uncertain), " << b.fit.pixels_masked
       << " pixels masked (too few samples or never lit), "
       << fs::file_size(SessionPath(o, "scene.pif")) << " bytes, " << b.seconds << " s\n  "
       << b.radiometry << (o.ambient ? "; ambient frames subtracted" : "") << "\n";
  *out = line.str();
  return Status::Ok();
}

// Typed step: the dataset relit at held-out lights against the renderer's truth.
Status EvaluateStage(const PipelineOptions& o, PipelineSession* s, std::string* out) {
  const SyntheticCapture capture(SessionScene(o), o.frames, o.seed);
  const SceneTruth truth = capture.Truth();
  const Eigen::Isometry3d& cam_from_table = capture.scene().cam_from_table;
  const Eigen::Vector3d centre = SceneCentreInTable(capture);
  std::vector<Eigen::Vector3d> captured;
  for (const FrameTruth& f : truth.frames)
    captured.push_back((f.light_in_table - centre).normalized());
  s->held_out = ChooseHeldOutLights(captured, o.held_out_per_group);
  const TruthRenders renders = RenderTruth(capture, s->held_out, o.build.fit.threads);
  const Eigen::Matrix3d maps_from_table =
      s->rig.table->cam_from_table.linear().transpose() * cam_from_table.linear();
  s->score = ScoreRelit(s->build.maps, s->build.mask, maps_from_table, s->held_out, renders);
  s->oracle = OracleScore(capture, centre, s->held_out, renders, o.build.fit);
  s->tracker = TrackerDirErrorsOf(capture, centre, s->lights);
  std::ostringstream line;
  line.precision(3);
  line << "relit at " << s->held_out.dirs_in_table.size()
       << " held-out lights against the true renders: " << s->score.psnr_db << " dB PSNR (8-bit "
       << "sRGB, one gain), " << s->score.psnr_covered_db << " dB inside the covered region, "
       << s->score.psnr_uncovered_db << " dB outside, worst " << s->score.psnr_min_db << " dB\n"
       << "the oracle (the same build from true renders at the capture's directions): "
       << s->oracle.psnr_db << " dB, " << s->oracle.psnr_covered_db << " dB covered\n"
       << "tracked directions against the truth: median " << s->tracker.median_deg << " deg, p95 "
       << s->tracker.p95_deg << " deg\n";
  *out = line.str();
  return Status::Ok();
}

}  // namespace

Scene SessionScene(const PipelineOptions& o) {
  Scene scene = DefaultScene();
  if (!o.scene_path.empty()) ThrowIfError(LoadScene(o.scene_path, &scene));
  return scene;
}

std::string SessionPath(const PipelineOptions& o, const std::string& name) {
  return (fs::path(o.out_dir) / name).string();
}

std::vector<std::string> SessionAmbientFiles(const PipelineOptions& o) {
  return RenderedFiles(o, "capture/calibration/ambient_%04d.png", kCaptureCalibrationFrames);
}

Status SessionAmbientFrames(const PipelineOptions& o, std::vector<Frame>* frames) {
  frames->clear();
  for (const std::string& f : SessionAmbientFiles(o)) {
    frames->emplace_back();
    if (Status st = ReadFrameFile(f, &frames->back()); !st.ok()) return st;
  }
  return Status::Ok();
}

FrameLoader SessionFrameLoader(const PipelineOptions& o) {
  return [o](const LightLogEntry& e, Frame* frame) {
    return ReadFrameFile(SessionPath(o, "frames/" + e.frame), frame);
  };
}

bool PipelineOptions::Check(std::string* why) const {
  if (out_dir.empty()) return *why = "--out must name a folder", false;
  if (frames < 8 || frames > 100000) return *why = "--frames must be in [8, 100000]", false;
  if (board_views < 4 || board_views > 100)
    return *why = "--board-views must be in [4, 100]", false;
  if (held_out_per_group < 1 || held_out_per_group > 100)
    return *why = "held-out lights per group must be in [1, 100]", false;
  return build.Check(why);
}

std::vector<PipelineStage> PipelineStages(const PipelineOptions& o) {
  std::vector<std::string> render = {"render",
                                     "--out",
                                     SessionPath(o, "capture"),
                                     "--frames",
                                     std::to_string(o.frames),
                                     "--seed",
                                     std::to_string(o.seed),
                                     "--board-views",
                                     std::to_string(o.board_views)};
  if (!o.scene_path.empty()) render.insert(render.begin() + 1, o.scene_path);
  std::vector<PipelineStage> stages = {
      {"render",
       "synthetic tabletop capture with a handheld light (frames, dark and ambient "
       "frames, truth.json)",
       render, nullptr},
      {"calibrate camera",
       "intrinsics and distortion from chessboard views",
       {},
       [o](PipelineSession* s, std::string* out) { return CalibrateCameraStage(o, s, out); }},
      {"calibrate response",
       "black level from the dark frames (linear sensor)",
       {},
       [o](PipelineSession* s, std::string* out) { return CalibrateResponseStage(o, s, out); }},
      {"calibrate spheres",
       "sphere detection, 3-D centres, table plane (spheres_review.png)",
       {},
       [o](PipelineSession* s, std::string* out) { return CalibrateSpheresStage(o, s, out); }},
      {"track",
       "light position and direction per frame through the rig's radiometry (light log, "
       "track.json, lights.lp)",
       {},
       [o](PipelineSession* s, std::string* out) { return TrackStage(o, s, out); }},
      {"build",
       "per-pixel near light, SH fit streamed over frames, DCT-coded .pif",
       {},
       [o](PipelineSession* s, std::string* out) { return BuildStage(o, s, out); }},
      {"coverage",
       "which light directions the capture holds (coverage.png)",
       {},
       [o](PipelineSession* s, std::string* out) { return CoverageStage(o, s, out); }},
      {"relight",
       "the scene under distant, point, spot and environment light (relit_*.png)",
       {},
       [o](PipelineSession* s, std::string* out) { return RelightShowcaseStage(o, s, out); }},
      {"export",
       "the dataset for other tools: EXR, HSH .rti, LRGB .ptm, Relight web folder, .lp",
       {},
       [o](PipelineSession* s, std::string* out) { return ExportStage(o, s, out); }},
  };
  if (o.evaluate)
    stages.push_back(
        {"evaluate",
         "the dataset relit at held-out lights against the true renders",
         {},
         [o](PipelineSession* s, std::string* out) { return EvaluateStage(o, s, out); }});
  stages.push_back({"report",
                    "summary.json and report.html (one self-contained page)",
                    {},
                    [o](PipelineSession* s, std::string* out) { return ReportStage(o, s, out); }});
  for (PipelineStage& s : stages) s.available = s.run ? true : HasCommand(s.args[0]);
  return stages;
}

Status RunPipeline(const PipelineOptions& o, CommandContext& ctx, PipelineSession* session) {
  std::error_code ec;
  fs::create_directories(o.out_dir, ec);
  if (ec) return Status::IoError("cannot create '" + o.out_dir + "': " + ec.message());
  const bool reuse = o.reuse_capture && fs::exists(SessionPath(o, "rig.json")) &&
                     fs::exists(SessionPath(o, "frames"));
  // A session is calibrated afresh: the commands update rig.json, so a stale one would carry over.
  if (!reuse) fs::remove(SessionPath(o, "rig.json"), ec);
  PipelineSession local;
  PipelineSession& s = session ? *session : local;
  if (reuse)
    if (Status st = ReadRig(SessionPath(o, "rig.json"), &s.rig); !st.ok()) return st;
  std::vector<PipelineStage> stages;
  try {
    stages = PipelineStages(o);
  } catch (const StatusError& e) {
    return e.status();
  }
  Status failed = Status::Ok();
  for (PipelineStage& stage : stages) {
    nlohmann::ordered_json row = {{"stage", stage.name}, {"what", stage.what}};
    if (reuse && (stage.name == "render" || stage.name.rfind("calibrate", 0) == 0)) {
      row["status"] = "reused";
      s.report.push_back(row);
      continue;
    }
    if (!stage.available || !failed.ok()) {
      row["status"] = !stage.available ? "not built yet" : "skipped (an earlier stage failed)";
      s.report.push_back(row);
      continue;
    }
    const auto t0 = std::chrono::steady_clock::now();
    std::string output, error;
    Status st = Status::Ok();
    if (stage.run) {
      try {
        st = stage.run(&s, &output);
      } catch (const StatusError& e) {
        st = e.status();
      }
      if (!st.ok()) error = st.message();
    } else {
      std::vector<std::string> argv = {"pif"};
      argv.insert(argv.end(), stage.args.begin(), stage.args.end());
      if (ctx.quiet) argv.insert(argv.begin() + 1, "--quiet");
      std::ostringstream out, err;
      const int code = RunPif(argv, out, err);
      output = out.str(), error = err.str();
      if (code != 0)
        st = Status(code == 2 ? StatusCode::kInvalidInput : StatusCode::kInternal,
                    error.substr(0, error.find('\n')));
    }
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    row["status"] = st.ok() ? "ran" : "failed";
    row["seconds"] = std::round(seconds * 100) / 100;
    s.total_s += seconds;
    row["output"] = output;
    if (!st.ok()) {
      row["error"] = error;
      failed = Status(st.code(), "stage '" + stage.name + "' failed: " + st.message());
    }
    if (st.ok() && stage.name == "render") {
      if (Status l = LinkFrames(o); !l.ok()) failed = l;
    }
    s.report.push_back(row);
  }
  if (o.json) {
    nlohmann::ordered_json j = {{"out_dir", o.out_dir}, {"stages", s.report}};
    if (o.evaluate && failed.ok()) {
      j["relit_psnr_db"] = s.score.psnr_db;
      j["relit_psnr_covered_db"] = s.score.psnr_covered_db;
    }
    ctx.out << j.dump(2) << "\n";
  } else {
    for (const auto& row : s.report) {
      ctx.out << "== " << row["stage"].get<std::string>() << ": "
              << row["status"].get<std::string>();
      if (row.contains("seconds")) ctx.out << " in " << row["seconds"].get<double>() << " s";
      ctx.out << "  (" << row["what"].get<std::string>() << ")\n";
      if (row.contains("output")) {
        std::istringstream lines(row["output"].get<std::string>());
        for (std::string line; std::getline(lines, line);) ctx.out << "   " << line << "\n";
      }
    }
    ctx.out << "session folder: " << o.out_dir << "\n";
  }
  return failed;
}

}  // namespace pif
