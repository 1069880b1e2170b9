// The one table of pif subcommands. A new command: write apps/cmd_<name>.cc with a Make...Command()
// factory, declare it here and add a row. File names in apps/: cmd_<name>.cc is `pif <name>`,
// bench_<name>.cc is `pif bench <name>`, every other file is named for what it holds.
#include "apps/command.h"

namespace pif {

std::unique_ptr<Command> MakeBenchCommand();
std::unique_ptr<Command> MakeCalibrateCommand();
std::unique_ptr<Command> MakeTrackCommand();
std::unique_ptr<Command> MakeCaptureCommand();
std::unique_ptr<Command> MakeRenderCommand();
std::unique_ptr<Command> MakeInfoCommand();
std::unique_ptr<Command> MakeCoverageCommand();
std::unique_ptr<Command> MakeBuildCommand();
std::unique_ptr<Command> MakeRelightCommand();
std::unique_ptr<Command> MakeExportCommand();
std::unique_ptr<Command> MakeImportCommand();
std::unique_ptr<Command> MakeViewCommand();
std::unique_ptr<Command> MakeEncodeCommand();
std::unique_ptr<Command> MakeDecodeCommand();
std::unique_ptr<Command> MakeRunCommand();
std::unique_ptr<Command> MakeVersionCommand();

const std::vector<CommandInfo>& CommandTable() {
  static const std::vector<CommandInfo> table = {
      {"run", "the main job: the full capture pipeline on the built-in synthetic scene",
       MakeRunCommand},
      {"render", "render a synthetic tabletop capture with ground truth (frames, truth.json)",
       MakeRenderCommand},
      {"calibrate", "calibrate the rig: camera, spheres and table, response (writes rig.json)",
       MakeCalibrateCommand},
      {"capture",
       "live capture session (camera, video, images or synthetic) with coverage hints, journaled",
       MakeCaptureCommand},
      {"track", "light directions from sphere highlights in an image folder, to a .lp file",
       MakeTrackCommand},
      {"build", "an RTI capture (photos + .lp) fitted and coded into a .pif dataset",
       MakeBuildCommand},
      {"relight", "a .pif dataset under any lights (dir, point, spot, projector, env), to PNG/EXR",
       MakeRelightCommand},
      {"export",
       "a dataset for other tools: EXR maps, HSH .rti, LRGB .ptm, Relight web folder, .lp",
       MakeExportCommand},
      {"import", "an HSH .rti or LRGB .ptm file refitted into a .pif dataset", MakeImportCommand},
      {"view",
       "a .pif dataset in the browser: a local WebGL2 page to drag lights, colour, exposure",
       MakeViewCommand},
      {"encode", "SH maps (.exr) to a .pif dataset: DCT codec with rate control",
       MakeEncodeCommand},
      {"decode", "a .pif dataset to SH maps (.exr)", MakeDecodeCommand},
      {"info", "what a .pif dataset holds: header, chunk sizes, encoder PSNR", MakeInfoCommand},
      {"coverage", "light directions' coverage of the hemisphere (.lp or session), to a PNG",
       MakeCoverageCommand},
      {"bench", "measured speed and error figures (--json for scripts)", MakeBenchCommand},
      {"version", "version, git hash and dependency versions", MakeVersionCommand},
  };
  return table;
}

}  // namespace pif
