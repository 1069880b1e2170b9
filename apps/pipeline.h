#pragma once
// The main job's pipeline: render (synthetic camera) -> calibrate -> track -> build -> relight.

#include <cstdint>
#include <string>
#include <vector>

#include "apps/command.h"

namespace pif {

// Options of `pif run`.
struct PipelineOptions {
  std::string out_dir = "pif-demo";  // session folder, created if missing
  int frames = 120;                  // frames of the synthetic capture
  uint64_t seed = 1;                 // seed of the synthetic capture
  bool json = false;                 // print the report as JSON

  // Names the violated rule in `why`.
  bool Check(std::string* why) const;
};

// One stage of the pipeline and whether this build has it.
struct PipelineStage {
  std::string name;  // e.g. "track"
  std::string what;  // one line
  bool available;    // false until its issue lands
};

// The stages in order, with their availability in this build.
std::vector<PipelineStage> PipelineStages();

// Runs every available stage in order and reports what each produced.
Status RunPipeline(const PipelineOptions& options, CommandContext& ctx);

}  // namespace pif
