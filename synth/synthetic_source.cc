#include "synth/synthetic_source.h"

#include "pif/util/parallel_for.h"

#include <atomic>
#include <functional>
#include <stdexcept>
#include <thread>

#include "synth/sensor.h"

namespace pif {

SyntheticCapture::SyntheticCapture(const Scene& scene, int frames, uint64_t seed)
    : renderer_(scene), path_(scene, frames >= 1 ? frames : 1, seed), frames_(frames), seed_(seed) {
  if (frames < 1) throw std::invalid_argument("a synthetic capture needs at least one frame");
}

PlanarImage SyntheticCapture::RenderRadiance(int frame) const {
  if (frame < 0 || frame >= frames_) throw std::invalid_argument("frame index out of range");
  return renderer_.Render(renderer_.FrameLighting(path_, frame));
}

Frame SyntheticCapture::RenderFrame(int frame) const {
  Frame f;
  ApplySensor(RenderRadiance(frame), scene().sensor, scene().nuisances,
              MixSeed(seed_, static_cast<uint64_t>(frame), 0xF4A3u), &f);
  f.index = frame;
  f.timestamp_s = path_.FrameTime(frame);
  f.exposure_s = scene().sensor.exposure_s;
  f.metadata["source"] = "synthetic";
  f.metadata["scene"] = scene().name;
  return f;
}

Frame SyntheticCapture::RenderDarkFrame(int i) const {
  Frame f;
  const Camera& camera = renderer_.camera();
  ApplySensor(PlanarImage(camera.width_px, camera.height_px, 3), scene().sensor, scene().nuisances,
              MixSeed(seed_, static_cast<uint64_t>(i), 0xDA4Cu), &f);
  f.index = i;
  f.exposure_s = scene().sensor.exposure_s;
  f.metadata["source"] = "synthetic dark frame";
  return f;
}

Frame SyntheticCapture::RenderAmbientFrame(int i) const {
  Frame f;
  ApplySensor(renderer_.Render(Lighting{}), scene().sensor, scene().nuisances,
              MixSeed(seed_, static_cast<uint64_t>(i), 0xA3B1u), &f);
  f.index = i;
  f.exposure_s = scene().sensor.exposure_s;
  f.metadata["source"] = "synthetic ambient frame";
  return f;
}

std::vector<Frame> SyntheticCapture::RenderFrames(int first, int count, int threads) const {
  std::vector<Frame> frames(count);
  ParallelFor(count, threads, [&](int i) { frames[i] = RenderFrame(first + i); });
  return frames;
}

SceneTruth SyntheticCapture::Truth() const {
  SceneTruth t = ComputeSceneTruth(renderer_);
  for (int i = 0; i < frames_; ++i) t.frames.push_back(FrameTruthOf(i));
  return t;
}

Status SyntheticSource::Next(Frame* frame, bool* end_of_stream) {
  *end_of_stream = next_ >= capture_->frames();
  if (*end_of_stream) return Status::Ok();
  *frame = capture_->RenderFrame(next_++);
  return Status::Ok();
}

std::string SyntheticSource::Describe() const {
  const Camera& c = capture_->renderer().camera();
  return "synthetic: " + capture_->scene().name + ", " + std::to_string(c.width_px) + "x" +
         std::to_string(c.height_px) + ", " + std::to_string(capture_->frames()) +
         " frames, seed " + std::to_string(capture_->seed());
}

}  // namespace pif
