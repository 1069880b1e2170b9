#include "apps/pipeline.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <ostream>
#include <sstream>
#include <tuple>

#include "synth/scene.h"

namespace pif {
namespace fs = std::filesystem;

namespace {

bool HasCommand(const std::string& name) {
  for (const CommandInfo& info : CommandTable())
    if (info.name == name) return true;
  return false;
}

std::string Path(const PipelineOptions& o, const std::string& name) {
  return (fs::path(o.out_dir) / name).string();
}

// The files `pif render` wrote with `pattern` (printf, one int), indices [0, count).
std::vector<std::string> RenderedFiles(const PipelineOptions& o, const char* pattern, int count) {
  std::vector<std::string> files;
  for (int i = 0; i < count; ++i) {
    char name[64];
    std::snprintf(name, sizeof name, pattern, i);
    files.push_back(Path(o, name));
  }
  return files;
}

// Links the rendered frames (not the board views, depth or normal maps) into frames/, the image
// folder the tracker and the builder read, as a user's capture folder holds only the photographs.
Status LinkFrames(const PipelineOptions& o) {
  std::error_code ec;
  fs::remove_all(Path(o, "frames"), ec);
  fs::create_directories(Path(o, "frames"), ec);
  for (const std::string& file : RenderedFiles(o, "capture/frame_%04d.png", o.frames)) {
    const fs::path to = fs::path(Path(o, "frames")) / fs::path(file).filename();
    fs::create_hard_link(file, to, ec);
    if (ec) fs::copy_file(file, to, ec);
    if (ec) return Status::IoError("cannot place '" + file + "' in frames/: " + ec.message());
  }
  return Status::Ok();
}

// The spheres' radii in millimetres and kinds, left to right in the image, as the person who set up
// the rig knows them (`pif calibrate spheres --radius-mm ... --kinds ...`).
std::pair<std::string, std::string> SphereRadiiAndKinds() {
  const Scene scene = DefaultScene();
  const CameraModel camera = scene.EffectiveCamera();
  std::vector<std::tuple<double, double, std::string>> spheres;  // image x, radius mm, kind
  for (const auto& s : scene.spheres) {
    const Eigen::Vector3d c = scene.cam_from_table * s.center_in_table;
    const char* kind = s.kind == SphereKind::kMirror        ? "mirror"
                       : s.kind == SphereKind::kGlossyBlack ? "glossy_black"
                       : s.kind == SphereKind::kMatteWhite  ? "matte_white"
                                                            : "unknown";
    spheres.emplace_back(camera.Project(c).x(), s.radius * 1e3, kind);
  }
  std::sort(spheres.begin(), spheres.end());
  std::string radii, kinds;
  for (const auto& [x, r, kind] : spheres) {
    radii += (radii.empty() ? "" : ",") + std::to_string(r);
    kinds += (kinds.empty() ? "" : ",") + kind;
  }
  return {radii, kinds};
}

}  // namespace

bool PipelineOptions::Check(std::string* why) const {
  if (out_dir.empty()) return *why = "--out must name a folder", false;
  if (frames < 8 || frames > 100000) return *why = "--frames must be in [8, 100000]", false;
  if (board_views < 4 || board_views > 100)
    return *why = "--board-views must be in [4, 100]", false;
  return true;
}

std::vector<PipelineStage> PipelineStages(const PipelineOptions& o) {
  const std::string rig = Path(o, "rig.json");
  const auto [radii_mm, kinds] = SphereRadiiAndKinds();
  std::vector<PipelineStage> stages = {
      {"render",
       "synthetic tabletop capture with a handheld light (frames + truth.json)",
       {"render", "--out", Path(o, "capture"), "--frames", std::to_string(o.frames), "--seed",
        std::to_string(o.seed), "--board-views", std::to_string(o.board_views)}},
      {"calibrate camera",
       "intrinsics and distortion from chessboard views",
       {"calibrate", "camera", "--rig", rig, "--board", "8x6", "--square-mm", "25",
        "--board-images"}},
      {"calibrate spheres",
       "sphere detection, 3-D centres, table plane",
       {"calibrate", "spheres", "--rig", rig, "--radius-mm", radii_mm, "--kinds", kinds, "--review",
        Path(o, "spheres_review.png"), "--images"}},
      {"track",
       "light direction and position per frame (lights.lp, track.json)",
       {"track", "--images", Path(o, "frames"), "--rig", rig, "--out", Path(o, "lights.lp"),
        "--report", Path(o, "track.json"), "--sequence"}},
      {"build",
       "SH fit per pixel, DCT-coded SH maps, .pif dataset",
       {"build", "--images", Path(o, "frames"), "--lp", Path(o, "lights.lp"), "--out",
        Path(o, "scene.pif"), "--fit-space", "linear", "--quality", "70"}},
      {"relight",
       "the scene under two new coloured lights",
       {"relight", Path(o, "scene.pif"), "--light", "dir:-0.5,0.3,0.8:1,0.8,0.6", "--light",
        "dir:0.6,-0.2,0.5:0.3,0.4,1", "--out", Path(o, "relit.png")}},
  };
  for (PipelineStage& s : stages) s.available = HasCommand(s.args[0]);
  return stages;
}

Status RunPipeline(const PipelineOptions& o, CommandContext& ctx) {
  std::error_code ec;
  fs::create_directories(o.out_dir, ec);
  if (ec) return Status::IoError("cannot create '" + o.out_dir + "': " + ec.message());
  std::vector<PipelineStage> stages = PipelineStages(o);
  nlohmann::ordered_json report = nlohmann::ordered_json::array();
  Status failed = Status::Ok();
  for (PipelineStage& stage : stages) {
    nlohmann::ordered_json row = {{"stage", stage.name}, {"what", stage.what}};
    if (!stage.available || !failed.ok()) {
      row["status"] = !stage.available ? "not built yet" : "skipped (an earlier stage failed)";
      report.push_back(row);
      continue;
    }
    if (stage.name == "calibrate camera") {
      const auto boards = RenderedFiles(o, "capture/board_%04d.png", o.board_views);
      stage.args.insert(stage.args.end(), boards.begin(), boards.end());
    } else if (stage.name == "calibrate spheres") {
      // 40 frames are enough for the per-pixel median and maximum the detector uses.
      const auto frames = RenderedFiles(o, "capture/frame_%04d.png", std::min(o.frames, 40));
      stage.args.insert(stage.args.end(), frames.begin(), frames.end());
    }
    std::vector<std::string> argv = {"pif"};
    argv.insert(argv.end(), stage.args.begin(), stage.args.end());
    if (ctx.quiet) argv.insert(argv.begin() + 1, "--quiet");
    std::ostringstream out, err;
    const auto t0 = std::chrono::steady_clock::now();
    const int code = RunPif(argv, out, err);
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    row["status"] = code == 0 ? "ran" : "failed";
    row["seconds"] = std::round(seconds * 100) / 100;
    row["output"] = out.str();
    if (code != 0) {
      row["error"] = err.str();
      failed =
          Status(code == 2 ? StatusCode::kInvalidInput : StatusCode::kInternal,
                 "stage '" + stage.name + "' failed: " + err.str().substr(0, err.str().find('\n')));
    }
    if (code == 0 && stage.name == "render") {
      if (Status s = LinkFrames(o); !s.ok()) failed = s;
    }
    report.push_back(row);
  }
  if (o.json) {
    ctx.out << nlohmann::ordered_json{{"out_dir", o.out_dir}, {"stages", report}}.dump(2) << "\n";
  } else {
    for (const auto& row : report) {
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
