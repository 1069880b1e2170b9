#pragma once
// The synthetic camera as a FrameSource, and the in-memory API the tests of other modules call:
// build a capture from a Scene and a seed, render frame i (radiance or sensor values), get the
// ground truth, render under an ideal directional light.

#include <cstdint>
#include <functional>
#include <memory>
#include <mutex>
#include <vector>

#include "pif/image.h"
#include "pif/io/frame_source.h"
#include "pif/util/parallel_for.h"
#include "synth/light_path.h"
#include "synth/renderer.h"
#include "synth/scene.h"
#include "synth/truth.h"

namespace pif {

// A synthetic capture: a scene, a light path of `frames` frames from `seed`, and its renderer.
// Every method is const and thread-safe; the same seed gives the same frames bit for bit.
class SyntheticCapture {
 public:
  // Throws std::invalid_argument if scene.Check() fails or frames < 1.
  SyntheticCapture(const Scene& scene, int frames, uint64_t seed);

  const Scene& scene() const { return renderer_.scene(); }
  const Renderer& renderer() const { return renderer_; }
  const LightPath& path() const { return path_; }
  int frames() const { return frames_; }
  uint64_t seed() const { return seed_; }

  // Linear radiance of frame i, 3 planes, W/(m^2 sr) (before the sensor).
  PlanarImage RenderRadiance(int frame) const;
  // Frame i as the sensor delivers it (noise seeded by seed and i).
  Frame RenderFrame(int frame) const;
  // Calibration frames a user takes once: a dark frame (lens capped: black level and noise only)
  // and an ambient frame (the spotlight off: the room's light on the scene and in the mirrors).
  // Index i seeds the noise (each i its own noise).
  Frame RenderDarkFrame(int i) const;
  Frame RenderAmbientFrame(int i) const;
  // Frames [first, first + count) rendered on `threads` threads (0: hardware concurrency).
  std::vector<Frame> RenderFrames(int first, int count, int threads) const;
  // Radiance under an ideal directional light of unit irradiance towards dir_in_table.
  PlanarImage RenderDirectional(const Eigen::Vector3d& dir_in_table) const {
    return renderer_.RenderDirectional(dir_in_table);
  }
  // Truth of frame i.
  FrameTruth FrameTruthOf(int frame) const { return ComputeFrameTruth(renderer_, path_, frame); }
  // The static truth plus every frame's truth.
  SceneTruth Truth() const;

 private:
  Renderer renderer_;
  LightPath path_;
  int frames_;
  uint64_t seed_;
};

// The synthetic camera behind the FrameSource interface: frames 0..frames-1 in order.
class SyntheticSource : public FrameSource {
 public:
  explicit SyntheticSource(std::shared_ptr<const SyntheticCapture> capture)
      : capture_(std::move(capture)) {}
  Status Next(Frame* frame, bool* end_of_stream) override;
  std::string Describe() const override;

 private:
  std::shared_ptr<const SyntheticCapture> capture_;
  int next_ = 0;
};

}  // namespace pif
