#pragma once
// The synthetic camera for a live capture session: a person moves the spotlight around the table,
// either ignoring the session's hints (the recorded handheld walk of LightPath) or steering the
// light towards the direction the session reports as most missing, as a person reading the live
// coverage would. Frames are rendered as they are grabbed, so the loop is closed: what the person
// does next depends on what the session has tracked so far.
#include <Eigen/Core>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "pif/io/frame_source.h"
#include "pif/util/random.h"
#include "synth/light_path.h"
#include "synth/synthetic_source.h"

namespace pif {

// Where the session tells the person to move the light (table frame, unit), if anywhere.
using LightHint = std::function<std::optional<Eigen::Vector3d>()>;

// How the simulated person moves.
struct LivePersonOptions {
  bool follow_hints = true;    // steer towards the hint; false: the recorded walk of LightPath
  int frames = 600;            // frames before the source ends
  uint64_t seed = 1;           // the walk, the tremor and the sensor noise
  double speed_deg_per_s = 0;  // angular speed around the target (0: the scene's sweep speed)
  double tremor_deg = 1.0;     // random direction change per frame (degrees, 1σ)
  // False: no render; each frame is one black pixel whose metadata "light_in_table" holds the
  // light's position ("x y z", metres): the coverage loop at the cost of its logic alone.
  bool render = true;
  bool Check(std::string* why) const;
};

// The synthetic live camera. Not thread-safe (one grab thread); the hint is called from it.
class SyntheticLiveSource : public FrameSource {
 public:
  // The capture gives the scene, the number of frames, the seed (noise, tremor) and the walk of
  // the person who ignores the hints (its path). Throws std::invalid_argument for bad options.
  SyntheticLiveSource(std::shared_ptr<const SyntheticCapture> capture,
                      const LivePersonOptions& options, LightHint hint);
  Status Next(Frame* frame, bool* end_of_stream) override;
  std::string Describe() const override;
  // The light of every frame delivered so far (the truth).
  const std::vector<LightState>& lights() const { return lights_; }

 private:
  // The light of the next frame.
  LightState Step();

  std::shared_ptr<const SyntheticCapture> capture_;
  LivePersonOptions options_;
  LightHint hint_;
  Eigen::Vector3d dir_;      // follower: unit direction from the target to the light
  double distance_m_ = 0.8;  // follower: distance from the target
  Rng rng_;
  std::vector<LightState> lights_;
};

}  // namespace pif
