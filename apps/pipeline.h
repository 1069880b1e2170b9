#pragma once
// The main job, `pif run`: the whole capture pipeline on the synthetic scene into one session
// folder: render (the synthetic camera, with dark and ambient frames, run as the command a user
// types); then the chain in code (capture/), typed from stage to stage: calibrate the camera from
// the board views, the black level from the dark frames, the spheres and table plane from the
// frames (rig.json after each) -> track the frames through the rig's radiometry into a light log ->
// build the dataset from frames + light log + rig with the per-pixel near light -> coverage,
// relight, export -> evaluate (the relit dataset against the renderer's true plenoptic function at
// held-out lights, since the scene is synthetic) -> report.
#include <cstdint>
#include <functional>
#include <nlohmann/json.hpp>
#include <string>
#include <utility>
#include <vector>

#include "apps/command.h"
#include "apps/pipeline_eval.h"
#include "apps/pipeline_showcase.h"
#include "calibration/rig.h"
#include "capture/chain_build.h"
#include "capture/chain_track.h"
#include "capture/light_log.h"
#include "capture/spot_aim.h"
#include "synth/scene.h"

namespace pif {

// Options of `pif run`.
struct PipelineOptions {
  std::string out_dir = "pif-demo";  // session folder, created if missing
  std::string scene_path;            // scene JSON (empty: the built-in default)
  int frames = 120;                  // frames of the synthetic capture
  uint64_t seed = 1;                 // seed of the synthetic capture and the board views
  int board_views = 15;              // chessboard views rendered for the camera calibration
  ChainBuildOptions build;           // the chain's build
  ChainTrackOptions track;           // the chain's tracking (its ambient is the session's)
  bool ambient = true;               // subtract the ambient frames (the spotlight off)
  bool evaluate = true;              // score the dataset against the truth at held-out lights
  int held_out_per_group = 10;       // held-out lights inside and outside the covered region
  bool json = false;                 // print the stage report as JSON
  // Keep the session's capture and rig.json from an earlier run with the same options: the
  // render and calibrate stages are reported as reused (for benches iterating on later stages).
  bool reuse_capture = false;

  // Names the violated rule in `why`.
  bool Check(std::string* why) const;
};

// What the chain's stages produced (typed, for the bench and the tests).
struct PipelineSession {
  Rig rig;          // after calibration
  LightLog lights;  // the tracker's light log
  std::vector<FrameTrack> tracks;
  SpotAimReport aim;         // the spot's aims from the table (frames = 0: not estimated)
  ChainBuildResult build;    // the dataset
  HeldOutLights held_out;    // the evaluation's lights
  RelitScore score;          // the dataset against the truth
  RelitScore oracle;         // the same build from true directional renders (OracleScore)
  TrackerDirErrors tracker;  // the tracked directions against the truth
  ShowcaseResult showcase;   // coverage, relights, exports (apps/pipeline_showcase.h)
  double total_s = 0;        // all stages so far
  nlohmann::ordered_json report = nlohmann::ordered_json::array();  // one row per stage
};

// One stage: a command line (without "pif") or a typed step of the chain.
struct PipelineStage {
  std::string name;               // e.g. "track"
  std::string what;               // one line
  std::vector<std::string> args;  // the command's arguments (empty for a typed step)
  std::function<Status(PipelineSession*, std::string* output)> run;  // a typed step
  bool available = false;  // a typed step, or a command in this build's CommandTable()
};

// The stages in order for `options` (paths inside options.out_dir).
std::vector<PipelineStage> PipelineStages(const PipelineOptions& options);

// Runs every stage in order into `session`; stops at the first failing stage and returns its
// status. Prints the stage report (text or JSON) to ctx.out.
Status RunPipeline(const PipelineOptions& options, CommandContext& ctx,
                   PipelineSession* session = nullptr);

// The scene of the session (the default, or the file given).
Scene SessionScene(const PipelineOptions& options);
// The path of `name` inside the session folder.
std::string SessionPath(const PipelineOptions& options, const std::string& name);
// The session's ambient frames (the spotlight off), as files and read.
std::vector<std::string> SessionAmbientFiles(const PipelineOptions& options);
Status SessionAmbientFrames(const PipelineOptions& options, std::vector<Frame>* frames);
// The build's loader of the session's frames (frames/<entry's file>).
FrameLoader SessionFrameLoader(const PipelineOptions& options);

}  // namespace pif
