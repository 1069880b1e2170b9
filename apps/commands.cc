// The one table of pif subcommands. A new command: write apps/cmd_<name>.cc with a Make...Command()
// factory, declare it here and add a row.
#include "apps/command.h"

namespace pif {

std::unique_ptr<Command> MakeBenchCommand();
std::unique_ptr<Command> MakeCalibrateCommand();
std::unique_ptr<Command> MakeRenderCommand();
std::unique_ptr<Command> MakeInfoCommand();
std::unique_ptr<Command> MakeBuildCommand();
std::unique_ptr<Command> MakeRelightCommand();
std::unique_ptr<Command> MakeRunCommand();
std::unique_ptr<Command> MakeVersionCommand();

const std::vector<CommandInfo>& CommandTable() {
  static const std::vector<CommandInfo> table = {
      {"run", "the main job: the full capture pipeline on the built-in synthetic scene",
       MakeRunCommand},
      {"render", "render a synthetic tabletop capture with ground truth (frames, truth.json)",
       MakeRenderCommand},
      {"info", "what a .pif dataset holds: header, chunk sizes, encoder PSNR", MakeInfoCommand},
      {"build", "an RTI capture (photos + .lp) fitted and coded into a .pif dataset",
       MakeBuildCommand},
      {"relight", "a .pif dataset under coloured directional lights, to PNG or EXR",
       MakeRelightCommand},
      {"calibrate", "calibrate the rig: camera, spheres and table, response (writes rig.json)",
       MakeCalibrateCommand},
      {"bench", "measured speed and error figures (--json for scripts)", MakeBenchCommand},
      {"version", "version, git hash and dependency versions", MakeVersionCommand},
  };
  return table;
}

}  // namespace pif
