// `pif bench <subject>`: measured figures (speed against error) printed as text or --json. Each
// subject is a Command in BenchTable(); a new one is a row there.

#include "apps/command.h"

namespace pif {

std::unique_ptr<Command> MakeBenchCalibrationCommand();
std::unique_ptr<Command> MakeBenchRelightCommand();
std::unique_ptr<Command> MakeBenchTrackerCommand();
std::unique_ptr<Command> MakeBenchCodecCommand();
std::unique_ptr<Command> MakeBenchRtiCommand();
std::unique_ptr<Command> MakeBenchRenderCommand();
std::unique_ptr<Command> MakeBenchPipelineCommand();
std::unique_ptr<Command> MakeBenchCaptureCommand();
std::unique_ptr<Command> MakeBenchAdaptiveCommand();
std::unique_ptr<Command> MakeBenchAllCommand();

const std::vector<CommandInfo>& BenchTable() {
  static const std::vector<CommandInfo> table = {
      {"calibration", "rig calibration accuracy on the synthetic tabletop (spheres, camera, table)",
       MakeBenchCalibrationCommand},
      {"relight", "directional relighting vs the memory-streaming limit; SH fit throughput",
       MakeBenchRelightCommand},
      {"tracker", "light tracking error vs time on the synthetic rig (centroid/fit/Ceres, spheres)",
       MakeBenchTrackerCommand},
      {"all", "every speed-against-error bench, one report: --out DIR (report.md, plots, JSON)",
       MakeBenchAllCommand},
      {"adaptive", "per-block SH order against fixed orders: bytes and PSNR against the truth",
       MakeBenchAdaptiveCommand},
      {"codec", "SH-map codec: bytes, held-out relit PSNR, encode/decode time per quality",
       MakeBenchCodecCommand},
      {"rti", "leave-one-out PSNR, bytes and build time on an RTI capture (photos + .lp)",
       MakeBenchRtiCommand},
      {"render", "synthetic camera: ms per frame, one core and a batch", MakeBenchRenderCommand},
      {"pipeline", "the user's chain end to end against the truth, with oracle rows",
       MakeBenchPipelineCommand},
      {"capture",
       "the live session: sustained fps at 1080p, drops, latency, frames to the target gap",
       MakeBenchCaptureCommand},
  };
  return table;
}

namespace {

class BenchCommand : public Command {
 public:
  void AddOptions(OptionSet* app) override {
    app->require_subcommand(1, 1);
    for (const CommandInfo& info : BenchTable()) {
      subjects_.push_back(info.make());
      OptionSet* sub = app->add_subcommand(info.name, info.summary);
      subjects_.back()->AddOptions(sub);
      subs_.push_back(sub);
    }
  }

  Status Run(CommandContext& ctx) override {
    for (size_t i = 0; i < subs_.size(); ++i) {
      if (subs_[i]->parsed()) return subjects_[i]->Run(ctx);
    }
    return Status::InvalidInput("name a benchmark subject (see 'pif bench --help')");
  }

 private:
  std::vector<std::unique_ptr<Command>> subjects_;
  std::vector<OptionSet*> subs_;
};

}  // namespace

std::unique_ptr<Command> MakeBenchCommand() { return std::make_unique<BenchCommand>(); }

}  // namespace pif
