// `pif bench calibration`: the calibration evaluation (eval/calibration_eval.h) with its options on
// the command line, printed as JSON or as "key: value" lines.
#include <ostream>

#include "apps/command.h"
#include "eval/calibration_eval.h"

namespace pif {
namespace {

class BenchCalibrationCommand : public Command {
 public:
  void AddOptions(OptionSet* app) override {
    CalibrationEvalOptions& o = options_;
    app->add_option("--frames", o.frames, "rendered frames of the scene")->capture_default_str();
    app->add_option("--views", o.views, "chessboard views")->capture_default_str();
    app->add_option("--stride", o.stride, "light path frames between calibration frames")
        ->capture_default_str();
    app->add_option("--scale", o.scale, "camera resolution multiplier")->capture_default_str();
    app->add_option("--seed", o.seed, "seed")->capture_default_str();
    app->add_option("--board-noise", o.board_noise, "board image noise, fraction of full scale")
        ->capture_default_str();
    app->add_option("--review", o.review, "write a review PNG of the sphere fit");
    app->add_flag("--json", json_, "print JSON");
    app->add_option("--channel-clip", o.channel_clip,
                    "the limb and mirror reflection fits use the masks of pixels clipping in a "
                    "colour channel (1), or only saturated grey (0)")
        ->capture_default_str();
    app->add_option("--sheen", o.sheen,
                    "the mirror reflection fit takes up the varnished table's sheen, which the "
                    "mirror sees from another angle than the camera (1), or not (0)")
        ->capture_default_str();
    app->add_flag("--edge-offsets", o.edge_offsets,
                  "first print each sphere's edge offsets from the true silhouette per "
                  "15-degree sector (mean px outward / points)");
    app->add_option("--edge-offsets-rim", o.edge_offsets_rim_reflectance,
                    "with --edge-offsets: the edges of the mirror-rim fit with this reflectance "
                    "(0: the default fit)")
        ->capture_default_str();
  }

  Status Run(CommandContext& ctx) override {
    CalibrationReport report;
    if (Status st = EvaluateCalibration(options_, &report); !st.ok()) return st;
    ctx.out << report.edge_offsets;
    if (json_) {
      ctx.out << report.ToJson().dump(2) << "\n";
    } else {
      ctx.out << report.Table();
    }
    return Status::Ok();
  }

 private:
  CalibrationEvalOptions options_;
  bool json_ = false;  // print JSON
};

}  // namespace

std::unique_ptr<Command> MakeBenchCalibrationCommand() {
  return std::make_unique<BenchCalibrationCommand>();
}

}  // namespace pif
