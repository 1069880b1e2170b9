#pragma once
// The tracker evaluation (`pif bench tracker`): light-tracking error against time on the synthetic
// camera (noise, motion blur, saturation, distortion, hand and environment reflections on). Every
// variant (centroid only, sub-pixel fit, + Ceres, 1..4 spheres, orthographic, stills) tracks the
// same frames with its own Tracker, timed on one thread; the calibration is the scene's truth, and
// the full variant runs again on the rig the calibration stage estimates from the same capture
// (eval/tracker_bench_rig.h), key "estimated_rig"; the real PSBox photographs under "real".

#include <cstdint>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "eval/tracker_bench_rig.h"
#include "pif/util/status.h"

namespace pif {

// Options of the tracker evaluation.
struct TrackerEvalOptions {
  int frames = 90;                    // synthetic frames tracked
  uint64_t seed = 1;                  // seed of the capture
  int width = 1920;                   // image width, px (focal scales with it)
  int height = 1080;                  // image height, px
  int spheres = 4;                    // glossy black highlight spheres in the rig (1..4)
  std::string kind = "glossy_black";  // sphere kind: glossy_black or mirror
  int threads = 2;                    // render threads (tracking is timed on one)
  std::string real = "../shared/data/real-spheres-psbox";  // real photographs ("" skips)
  bool estimated_rig = true;  // also track with the rig calibrated from the capture
  int board_views = 15;       // chessboard views for that calibration
  TrackerDebugOptions debug;  // debug lines of one variant's frames (TrackerReport::debug_lines)

  // Names the violated rule (by its CLI flag) in `why`.
  bool Check(std::string* why) const;
};

// The figures of one tracker evaluation.
struct TrackerReport {
  int frames = 0;                   // synthetic frames tracked
  std::string image;                // "WIDTHxHEIGHT"
  std::string sphere_kind;          // glossy_black or mirror
  int spheres = 0;                  // highlight spheres used
  uint64_t seed = 0;                // seed of the capture
  nlohmann::ordered_json variants;  // the full variant's keys and "variants" (per name)
  std::string variants_table;       // the same as a text table
  std::optional<EstimatedRigReport> estimated_rig;  // how the estimated rig came out, if asked
  nlohmann::ordered_json real;  // the real photographs' figures; null when skipped
  std::string debug_lines;      // TrackerEvalOptions::debug's lines; "" when off

  // The JSON of `pif bench tracker --json` (a contract: scripts parse its keys).
  nlohmann::ordered_json ToJson() const;
  // The text of `pif bench tracker` (a contract too).
  std::string Table() const;
};

// Renders the synthetic capture in batches and tracks it with every variant. Fails when the
// options are invalid or the estimated rig cannot be calibrated.
Status EvaluateTracker(const TrackerEvalOptions& options, TrackerReport* report);

}  // namespace pif
