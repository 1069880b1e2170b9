#pragma once
// The tracker variants of the tracker evaluation (eval/tracker_eval.h): every variant of the
// error-against-time comparison tracks the same frames with its own Tracker. This header shares
// only the geometry layer's camera, so the synth side (tracker_eval.cc) and the tracker side
// (tracker_variants.cc) stay independent.

#include <Eigen/Core>
#include <array>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "geometry/camera.h"
#include "pif/io/frame_source.h"

namespace pif {

// The rig as the bench hands it to the tracker (the synthetic truth, or estimated).
struct TrackerBenchRig {
  Camera camera;                                // intrinsics and distortion
  std::vector<std::string> names;               // highlight spheres, at most 4 used
  std::vector<Eigen::Vector3d> centers_in_cam;  // metres
  std::vector<double> radii;                    // metres
  double black_level = 0;                       // normalised black code
};

// Which frames of which variant get debug lines (TrackerBenchEval::DebugLines).
struct TrackerDebugOptions {
  std::string variant;      // the variant's name ("full", ...); "" lists nothing
  bool all_frames = false;  // every frame of it, not only the wrong ones (error > 3 deg)
};

// Runs every variant of the comparison on the same frames.
class TrackerBenchEval {
 public:
  // `estimated` (may be null): the rig as the calibration stage estimated it; the full variant
  // then also runs on it ("estimated_rig" under "variants" and at the top level).
  explicit TrackerBenchEval(const TrackerBenchRig& rig, const TrackerBenchRig* estimated = nullptr,
                            const TrackerDebugOptions& debug = {});
  ~TrackerBenchEval();
  // Tracks one frame with every variant; `light_in_cam` is the true light (metres).
  void Add(const Frame& frame, const Eigen::Vector3d& light_in_cam);
  // The debug lines of the frames `debug` selects: each sphere's highlight against the truth's
  // mirror point, and the solve from the true highlight pixels; "" when none.
  const std::string& DebugLines() const;
  // The figures: the full variant's keys at the top level, every variant under "variants".
  nlohmann::ordered_json Report() const;
  // The same as a text table.
  std::string Table() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace pif
