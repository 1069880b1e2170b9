// `pif render [SCENE.json] --out DIR [--frames N] [--seed S]`: renders a synthetic tabletop capture
// (frames, depth and normal maps, truth.json). Without a scene file the built-in default is used.
#include <chrono>
#include <ostream>

#include "apps/command.h"
#include "synth/output.h"
#include "synth/scene_json.h"
#include "synth/synthetic_source.h"

namespace pif {
namespace {

// Options of `pif render`.
struct RenderOptions {
  std::string scene_path;      // scene JSON; empty: the built-in default scene
  std::string out_dir;         // output folder (required)
  int frames = 0;              // frames to render; 0: the scene's own count
  uint64_t seed = 1;           // seed of the light path and the noise
  std::string format = "png";  // frame files: png (16-bit) or exr
  int threads = 0;             // render threads; 0: all cores
  int board_views = 0;         // chessboard views for camera calibration (0: none)

  // Names the violated rule in `why`.
  bool Check(std::string* why) const {
    if (out_dir.empty()) return *why = "--out DIR is required", false;
    if (frames < 0 || frames > 100000) return *why = "--frames must be in [1, 100000]", false;
    if (format != "png" && format != "exr") return *why = "--format must be png or exr", false;
    if (threads < 0 || threads > 256) return *why = "--threads must be in [0, 256]", false;
    if (board_views < 0 || board_views > 1000)
      return *why = "--board-views must be in [0, 1000]", false;
    return true;
  }
};

class RenderCommand : public Command {
 public:
  void AddOptions(OptionSet* app) override {
    app->add_option("scene", options_.scene_path, "scene JSON (default: the built-in tabletop)");
    app->add_option("--out", options_.out_dir, "output folder (created if missing)");
    app->add_option("--frames", options_.frames, "frames to render (0: the scene's count)")
        ->capture_default_str();
    app->add_option("--seed", options_.seed, "seed of the light path and sensor noise")
        ->capture_default_str();
    app->add_option("--format", options_.format, "frame files: png (16-bit) or exr")
        ->capture_default_str();
    app->add_option("--threads", options_.threads, "render threads (0: all cores)")
        ->capture_default_str();
    app->add_option("--board-views", options_.board_views,
                    "also write N chessboard views with true corners (board_*.png, board.json)")
        ->capture_default_str();
  }

  Status Run(CommandContext& ctx) override {
    std::string why;
    if (!options_.Check(&why)) return Status::InvalidInput(why);
    Scene scene = DefaultScene();
    if (!options_.scene_path.empty()) {
      Status st = LoadScene(options_.scene_path, &scene);
      if (!st.ok()) return st;
    }
    const int frames = options_.frames > 0 ? options_.frames : scene.frames;
    const auto start = std::chrono::steady_clock::now();
    SyntheticCapture capture(scene, frames, options_.seed);
    CaptureWriteOptions write;
    write.out_dir = options_.out_dir;
    write.format = options_.format;
    write.threads = options_.threads;
    write.quiet = ctx.quiet;
    Status st = WriteCapture(capture, write);
    if (!st.ok()) return st;
    if (options_.board_views > 0) {
      st = WriteBoardViews(capture.renderer().camera(), options_.board_views, options_.seed,
                           options_.out_dir, ctx.quiet);
      if (!st.ok()) return st;
    }
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    ctx.out << "rendered " << frames << " frames of '" << scene.name << "' ("
            << scene.camera.width_px << "x" << scene.camera.height_px << ") to " << options_.out_dir
            << " in " << seconds << " s\n";
    return Status::Ok();
  }

 private:
  RenderOptions options_;
};

}  // namespace

std::unique_ptr<Command> MakeRenderCommand() { return std::make_unique<RenderCommand>(); }

}  // namespace pif
