// `pif calibrate camera|spheres|response`: calibrates the rig once per setup, writing or updating
// rig.json (docs/rig-format.md) and printing a short report (or --json). Each subcommand has its
// file: cmd_calibrate_camera.cc, cmd_calibrate_spheres.cc, cmd_calibrate_response.cc.
#include <memory>
#include <vector>

#include "apps/calibrate_parts.h"
#include "apps/command.h"

namespace pif {
namespace {

class CalibrateCommand : public Command {
 public:
  void AddOptions(OptionSet* app) override {
    app->require_subcommand(1, 1);
    Add(app, "camera", "camera intrinsics from board images, a focal length, or orthographic",
        MakeCalibrateCameraCommand());
    Add(app, "spheres", "detect and locate the calibration spheres (and the table plane)",
        MakeCalibrateSpheresCommand());
    Add(app, "response", "camera response, black level", MakeCalibrateResponseCommand());
  }

  Status Run(CommandContext& ctx) override {
    for (size_t i = 0; i < subs_.size(); ++i) {
      if (subs_[i]->parsed()) return parts_[i]->Run(ctx);
    }
    return Status::InvalidInput("name what to calibrate: camera, spheres or response");
  }

 private:
  void Add(OptionSet* app, const char* name, const char* summary, std::unique_ptr<Command> cmd) {
    OptionSet* sub = app->add_subcommand(name, summary);
    cmd->AddOptions(sub);
    subs_.push_back(sub);
    parts_.push_back(std::move(cmd));
  }

  std::vector<std::unique_ptr<Command>> parts_;
  std::vector<OptionSet*> subs_;
};

}  // namespace

std::unique_ptr<Command> MakeCalibrateCommand() { return std::make_unique<CalibrateCommand>(); }

}  // namespace pif
