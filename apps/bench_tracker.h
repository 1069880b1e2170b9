#pragma once
// The tracker benchmark in two translation units: bench_tracker.cc renders the synthetic capture
// (synth headers) and tracker_eval.cc runs the tracker variants (tracker headers); this header
// shares only the geometry layer's camera, so the two sides stay independent.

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

// Runs every variant of the comparison on the same frames.
class TrackerBenchEval {
 public:
  // `estimated` (may be null): the rig as the calibration stage estimated it; the full variant
  // then also runs on it ("estimated_rig" under "variants" and at the top level).
  explicit TrackerBenchEval(const TrackerBenchRig& rig, const TrackerBenchRig* estimated = nullptr);
  ~TrackerBenchEval();
  // Tracks one frame with every variant; `light_in_cam` is the true light (metres).
  void Add(const Frame& frame, const Eigen::Vector3d& light_in_cam);
  // The figures: the full variant's keys at the top level, every variant under "variants".
  nlohmann::ordered_json Report() const;
  // The same as a text table.
  std::string Table() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace pif
