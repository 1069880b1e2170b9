#pragma once
// The chain's build stage: frames + light log + rig -> a relightable dataset. Each frame is read
// once through the rig's radiometry (FrameLinearizer), the ambient light (frames with the
// spotlight off) subtracted, and every pixel fitted at its own light direction with 1/r^2 and the
// spot's cone divided out (NearLightShAccumulator). Frames stream: memory does not grow with their
// number. The dataset records the light model, the radiometric unit and the tracker's σ summary.
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "calibration/rig.h"
#include "capture/light_log.h"
#include "capture/near_light_sh.h"
#include "pif/codec.h"
#include "pif/io/frame_source.h"
#include "pif/io/pif_file.h"
#include "pif/util/status.h"

namespace pif {

// Options of the chain's build.
struct ChainBuildOptions {
  NearLightShOptions fit;  // model, lmax, λ, cone, tile size, threads
  // Pick the model from the light log: kSpot when at least 3/4 of the accepted frames have a
  // position (those without are left out) and the light's median parallax across the scene (the
  // table points at the image corners) exceeds the tracker's median direction σ, else
  // kDirectional (fit.model is then only the preferred near model).
  bool auto_model = true;
  // Near models: each frame's light power relative to the first's, read off the rig's matte white
  // sphere (MatteLightIntensity with the tracked position, over the cone factor towards it). As the
  // sphere stands in the scene, it also takes up most of a frame's error in the light's distance.
  bool matte_power = true;
  // Near models: a frame whose matte reading of the power is off the median by more than this
  // fraction (either way) has a wrong light position (the tracker's range along its ray): it is
  // left out with its reason.
  double max_power_disagreement = 0.15;
  // Near models: a frame whose position σ exceeds this fraction of its distance from the spheres
  // (PositionTrusted) is left out with its reason.
  double max_position_std_rel = kMaxPositionStdRel;
  // A spot's cone from the light log (the tracking stage's estimate) when it has one, over
  // fit.cone_inner_deg / cone_outer_deg.
  bool cone_from_log = true;
  double quality = 70;  // codec quality 1..100
  // fit.adaptive_order: the rate term's weight (QuantiserBandFloor units of the codec's step).
  double rate_weight = 1.0;
  // False with the violated rule in *why.
  bool Check(std::string* why) const;
};

// Delivers frame `index` of the capture (the light log's LightLogEntry::index).
using FrameLoader = std::function<Status(const LightLogEntry& entry, Frame* frame)>;

// What the build produced.
struct ChainBuildResult {
  ShMaps maps;                // fitted maps (hemisphere basis, table light frame)
  std::vector<uint8_t> mask;  // 1 = fitted
  PifDataset dataset;         // encoded, metadata filled
  CodecReport codec;
  NearLightShReport fit;
  BuildLightModel model = BuildLightModel::kDirectional;
  std::string model_reason;  // why that model (positions, parallax against the tracker's σ)
  int frames_used = 0;
  int frames_left_out = 0;            // accepted, but no position for a near model
  int frames_uncertain = 0;           // of left_out, those whose position σ is too large
  std::vector<std::string> left_out;  // frames left out with the reason: a position the matte
                                      // sphere refutes, or one too uncertain (PositionTrusted)
  int matte_power_frames = 0;         // frames whose power came from the matte sphere
  double matte_power_min = 0, matte_power_max = 0;  // their range, relative to the first
  std::string radiometry;  // e.g. "linear, black level 0.0156 (rig response)"
  double seconds = 0;      // the whole build
  double read_s = 0, accumulate_s = 0, solve_s = 0, encode_s = 0;  // its parts
};

// Builds the dataset. `ambient` (may be empty): frames with the spotlight off, averaged and
// subtracted. InvalidInput (one line) for a rig without the table plane a near model needs, a
// frame whose size, bit depth or exposure disagrees with the rest, a light log naming a frame the
// loader cannot deliver, a response that does not invert, or no accepted frames.
Status BuildChainDataset(const Rig& rig, const LightLog& log, const FrameLoader& load,
                         const std::vector<Frame>& ambient, const ChainBuildOptions& options,
                         ChainBuildResult* result);

}  // namespace pif
