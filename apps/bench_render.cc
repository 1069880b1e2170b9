// `pif bench render`: time per synthetic frame (radiance + sensor) on one core and in a two-thread
// batch, wall and CPU time, for the default scene at a chosen resolution.
#include <chrono>
#include <ctime>
#include <nlohmann/json.hpp>
#include <ostream>

#include "apps/command.h"
#include "synth/synthetic_source.h"

namespace pif {
namespace {

// Options of `pif bench render`.
struct BenchRenderOptions {
  int width = 640;    // pixels (intrinsics scale with width)
  int height = 480;   // pixels
  int frames = 5;     // frames timed per measurement
  int threads = 2;    // threads of the batch measurement
  bool json = false;  // print JSON

  bool Check(std::string* why) const {
    if (width < 16 || height < 16 || width > 8192 || height > 8192)
      return *why = "--width and --height must be in [16, 8192]", false;
    if (frames < 1 || frames > 1000) return *why = "--frames must be in [1, 1000]", false;
    if (threads < 1 || threads > 64) return *why = "--threads must be in [1, 64]", false;
    return true;
  }
};

class BenchRenderCommand : public Command {
 public:
  void AddOptions(OptionSet* app) override {
    app->add_option("--width", o_.width, "image width, pixels")->capture_default_str();
    app->add_option("--height", o_.height, "image height, pixels")->capture_default_str();
    app->add_option("--frames", o_.frames, "frames per measurement")->capture_default_str();
    app->add_option("--threads", o_.threads, "threads of the batch")->capture_default_str();
    app->add_flag("--json", o_.json, "print JSON");
  }

  Status Run(CommandContext& ctx) override {
    std::string why;
    if (!o_.Check(&why)) return Status::InvalidInput(why);
    Scene scene = DefaultScene();
    const double k = o_.width / 640.0;
    scene.camera.width_px = o_.width;
    scene.camera.height_px = o_.height;
    scene.camera.fx_px = scene.camera.fy_px = 560.0 * k;
    scene.camera.cx_px = (o_.width - 1) / 2.0;
    scene.camera.cy_px = (o_.height - 1) / 2.0;
    using Clock = std::chrono::steady_clock;
    auto ms = [](Clock::time_point a, Clock::time_point b) {
      return std::chrono::duration<double, std::milli>(b - a).count();
    };
    const Clock::time_point t0 = Clock::now();
    const SyntheticCapture capture(scene, 2 * o_.frames, 1);
    const Clock::time_point t1 = Clock::now();
    const std::clock_t c1 = std::clock();
    for (int i = 0; i < o_.frames; ++i) capture.RenderFrame(i);
    const std::clock_t c2 = std::clock();
    const Clock::time_point t2 = Clock::now();
    capture.RenderFrames(o_.frames, o_.frames, o_.threads);
    const Clock::time_point t3 = Clock::now();
    const double setup_ms = ms(t0, t1);
    const double frame_ms = ms(t1, t2) / o_.frames;
    const double frame_cpu_ms = 1000.0 * (c2 - c1) / CLOCKS_PER_SEC / o_.frames;
    const double batch_ms = ms(t2, t3) / o_.frames;
    if (o_.json) {
      ctx.out << nlohmann::json{{"subject", "render"},         {"width", o_.width},
                                {"height", o_.height},         {"setup_ms", setup_ms},
                                {"frame_ms", frame_ms},        {"frame_cpu_ms", frame_cpu_ms},
                                {"batch_threads", o_.threads}, {"batch_ms_per_frame", batch_ms}}
                     .dump()
              << "\n";
    } else {
      ctx.out << "render " << o_.width << "x" << o_.height << ": setup " << setup_ms
              << " ms; one core " << frame_ms << " ms/frame (cpu " << frame_cpu_ms << " ms); "
              << o_.threads << " threads " << batch_ms << " ms/frame\n";
    }
    return Status::Ok();
  }

 private:
  BenchRenderOptions o_;
};

}  // namespace

std::unique_ptr<Command> MakeBenchRenderCommand() { return std::make_unique<BenchRenderCommand>(); }

}  // namespace pif
