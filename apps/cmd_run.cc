// `pif run`: the main job. Runs the full capture pipeline on the built-in synthetic scene, stage by
// stage; a stage whose issue has not landed yet is listed as such, and no figure is printed for it.
#include <filesystem>
#include <ostream>

#include "apps/build_options.h"
#include "apps/command.h"
#include "apps/pipeline.h"

namespace pif {
namespace {

class RunCommand : public Command {
 public:
  void AddOptions(OptionSet* app) override {
    app->add_option("--out", options_.out_dir, "session folder for every stage's output")
        ->capture_default_str();
    app->add_option("--frames", options_.frames, "frames of the synthetic capture")
        ->capture_default_str();
    app->add_option("--seed", options_.seed, "seed of the synthetic capture")
        ->capture_default_str();
    app->add_option("--board-views", options_.board_views, "chessboard views for the camera")
        ->capture_default_str();
    app->add_option("--resampling", resampling_, "the build's route: direct or grid")
        ->capture_default_str();
    app->add_option("--lmax", options_.build.fit.lmax,
                    "highest SH band (with --order auto: a block's highest)")
        ->capture_default_str();
    app->add_option("--order", order_,
                    "fixed (lmax everywhere) or auto (per 8x8 block, the direct route)")
        ->capture_default_str();
    app->add_flag("--json", options_.json, "print the stage report as JSON");
  }

  Status Run(CommandContext& ctx) override {
    std::string why;
    if (Status s = ParseOrderOption(order_, &options_.build.fit.adaptive_order); !s.ok()) return s;
    if (!ParseShResampling(resampling_, &options_.build.fit.resampling))
      return Status::InvalidInput("--resampling must be direct or grid, not '" + resampling_ + "'");
    if (!options_.Check(&why)) return Status::InvalidInput(why);
    return RunPipeline(options_, ctx);
  }

 private:
  PipelineOptions options_;
  std::string resampling_ = "direct";
  std::string order_ = "fixed";  // --order
};

}  // namespace

std::unique_ptr<Command> MakeRunCommand() { return std::make_unique<RunCommand>(); }

}  // namespace pif
