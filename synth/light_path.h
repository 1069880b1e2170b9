#pragma once
// The path of the handheld light: a person walking around the table with a spotlight, with
// irregular directions over the upper hemisphere, varying distance, tremor, pauses and fast sweeps;
// and the episodes in which a forearm crosses over a calibration sphere. Table frame, metres.

#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "synth/scene.h"

namespace pif {

// The light at one instant.
struct LightState {
  Eigen::Vector3d position_in_table = Eigen::Vector3d::Zero();  // emitter centre, metres
  Eigen::Vector3d aim_in_table = -Eigen::Vector3d::UnitZ();     // unit spot axis
};

// A forearm (a capsule) over the table in one frame.
struct HandState {
  bool active = false;  // false: no hand in this frame
  int sphere = -1;      // index into Scene::spheres it was placed over
  Eigen::Vector3d a_in_table = Eigen::Vector3d::Zero();  // capsule axis ends, metres
  Eigen::Vector3d b_in_table = Eigen::Vector3d::Zero();
  double radius = 0.035;  // capsule radius, metres
};

// A light path of a given number of frames, generated once from a seed.
class LightPath {
 public:
  // Generates frames + 1 knots at the frame times (the last one ends the final exposure).
  LightPath(const Scene& scene, int frames, uint64_t seed);

  int frames() const { return static_cast<int>(knots_.size()) - 1; }
  // The light at time t seconds (linear between knots; clamped to the path).
  LightState At(double t_s) const;
  // The hand of frame i (inactive unless nuisances.hand).
  const HandState& Hand(int frame) const { return hands_[frame]; }
  // Time of the start of frame i's exposure, seconds.
  double FrameTime(int frame) const { return frame / fps_; }

 private:
  double fps_ = 30.0;
  std::vector<LightState> knots_;
  std::vector<HandState> hands_;
};

}  // namespace pif
