#pragma once
// The main job, `pif run`: the whole capture pipeline on the built-in synthetic scene, run as the
// sequence of real commands a user would type (render -> calibrate camera -> calibrate spheres ->
// track -> build -> relight), in-process, each writing into one session folder. A stage whose
// command is not in this build is reported as such; every figure printed comes from a command.

#include <cstdint>
#include <string>
#include <vector>

#include "apps/command.h"

namespace pif {

// Options of `pif run`.
struct PipelineOptions {
  std::string out_dir = "pif-demo";  // session folder, created if missing
  int frames = 120;                  // frames of the synthetic capture
  uint64_t seed = 1;                 // seed of the synthetic capture and the board views
  int board_views = 15;              // chessboard views rendered for the camera calibration
  bool json = false;                 // print the stage report as JSON

  // Names the violated rule in `why`.
  bool Check(std::string* why) const;
};

// One stage of the pipeline: the command line it runs (without "pif") and whether this build has
// the command.
struct PipelineStage {
  std::string name;               // e.g. "track"
  std::string what;               // one line
  std::vector<std::string> args;  // the command's arguments
  bool available = false;         // the command is in this build's CommandTable()
};

// The stages in order for `options` (paths inside options.out_dir).
std::vector<PipelineStage> PipelineStages(const PipelineOptions& options);

// Prepares the session folder (board views rendered by the synthetic camera) and runs every
// available stage in order; stops at the first failing stage and returns its status.
Status RunPipeline(const PipelineOptions& options, CommandContext& ctx);

}  // namespace pif
