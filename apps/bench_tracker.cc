// `pif bench tracker`: the tracker evaluation (eval/tracker_eval.h) with its options on the command
// line, printed as JSON or as a text table.
#include <ostream>

#include "apps/command.h"
#include "eval/tracker_eval.h"

namespace pif {
namespace {

class BenchTrackerCommand : public Command {
 public:
  void AddOptions(OptionSet* app) override {
    app->add_option("--frames", o_.frames, "synthetic frames")->capture_default_str();
    app->add_option("--seed", o_.seed, "seed of the capture")->capture_default_str();
    app->add_option("--width", o_.width, "image width, px")->capture_default_str();
    app->add_option("--height", o_.height, "image height, px")->capture_default_str();
    app->add_option("--spheres", o_.spheres, "highlight spheres (1..4)")->capture_default_str();
    app->add_option("--kind", o_.kind, "sphere kind: glossy_black or mirror")
        ->capture_default_str();
    app->add_option("--threads", o_.threads, "render threads")->capture_default_str();
    app->add_option("--real", o_.real,
                    "folder of the PSBox real photographs (key \"real\"; \"\" skips)")
        ->capture_default_str();
    app->add_option("--estimated-rig", o_.estimated_rig,
                    "also track with the rig calibrated from the same capture (true|false)")
        ->capture_default_str();
    app->add_option("--board-views", o_.board_views, "board views of that calibration")
        ->capture_default_str();
    app->add_flag("--json", json_, "print JSON");
    app->add_option("--debug-variant", o_.debug.variant,
                    "on stderr, debug lines of this variant's wrong frames (e.g. full): each "
                    "sphere's highlight against the truth, the solve from the true pixels");
    app->add_flag("--debug-all", o_.debug.all_frames,
                  "with --debug-variant: every frame, not only the wrong ones");
  }

  Status Run(CommandContext& ctx) override {
    TrackerReport report;
    if (Status st = EvaluateTracker(o_, &report); !st.ok()) return st;
    ctx.err << report.debug_lines;
    if (json_) {
      ctx.out << report.ToJson().dump(2) << "\n";
    } else {
      ctx.out << report.Table();
    }
    return Status::Ok();
  }

 private:
  TrackerEvalOptions o_;
  bool json_ = false;  // print JSON
};

}  // namespace

std::unique_ptr<Command> MakeBenchTrackerCommand() {
  return std::make_unique<BenchTrackerCommand>();
}

}  // namespace pif
