#pragma once
// Frames to linear radiance, once, through the rig's radiometry: the black level removed, the
// response inverted (linear, sRGB, gamma, a fitted table or polynomial), divided by the frame's
// exposure relative to a reference exposure, with a mask of the pixels where a channel clipped.
// Every later stage (tracking, the build) reads these values, so none decodes a frame twice.
#include <Eigen/Geometry>
#include <cstdint>
#include <string>
#include <vector>

#include "calibration/radiometry/radiometry.h"
#include "pif/image.h"
#include "pif/io/frame_source.h"
#include "pif/util/status.h"

namespace pif {

// A frame in linear units: response(code) with response(1) = 1 at the reference exposure.
struct LinearFrame {
  PlanarImage radiance;          // planes = the frame's channels
  std::vector<uint8_t> clipped;  // per pixel: 1 where any channel is at/above the saturation
  double exposure_s = 0;         // the frame's exposure (0: unknown, scale 1)
};

// Maps codes of one bit depth to linear values with a lookup table per channel.
class FrameLinearizer {
 public:
  // InvalidInput when the response does not increase with the code (a curve that does not
  // invert), or the bit depth is not in 8..16.
  static Status Make(const Response& response, int bit_depth, int channels, FrameLinearizer* out);
  // Converts `frame` (same bit depth and channels; a Bayer mosaic is refused) dividing by
  // frame.exposure_s / reference_exposure_s when both are known. `channel_max` (may be null)
  // receives each pixel's largest linear value over the channels, in the same pass.
  Status Apply(const Frame& frame, double reference_exposure_s, LinearFrame* out,
               std::vector<float>* channel_max = nullptr) const;
  // Only each pixel's largest linear value over the channels (what the tracker reads), in one
  // pass: a third of Apply's memory traffic, for the live session.
  Status ChannelMax(const Frame& frame, std::vector<float>* channel_max) const;
  // Apply inside the box [x0, x1] x [y0, y1] only (inclusive pixels); `out` keeps its size and
  // what it held outside the box.
  Status ApplyBox(const Frame& frame, const Eigen::AlignedBox2i& box, LinearFrame* out) const;
  int bit_depth() const { return bit_depth_; }
  int channels() const { return channels_; }

 private:
  int bit_depth_ = 0, channels_ = 0;
  std::vector<std::vector<float>> lut_;  // [channel][code]
  std::vector<uint16_t> clip_code_;      // [channel]: codes at or above are clipped
};

// The mean of dark frames (lens capped) or ambient frames (the spotlight off) as linear values
// (through `linearizer`, black level removed, scaled to `reference_exposure_s` when it and the
// frames' exposures are known): subtracted from every lit frame. InvalidInput for no frames or
// frames of another size.
Status MeanLinearFrame(const std::vector<Frame>& frames, const FrameLinearizer& linearizer,
                       PlanarImage* mean, double reference_exposure_s = 0);

// The pixels MatteIntensityOf reads for a sphere (its image disc with a margin), clipped to the
// image; empty when the sphere is not in front of the camera.
Eigen::AlignedBox2i MatteBox(const Camera& camera, const Eigen::Vector3d& center_in_cam,
                             double radius);

// MatteLightIntensity (calibration/radiometry/radiometry.h) of a linear frame: the channels' mean
// minus `ambient` (may be null), clipped pixels left out, on a sphere of `center_in_cam` and
// `radius` lit from `light_in_cam`. 0 when too few pixels face the light.
double MatteIntensityOf(const LinearFrame& frame, const PlanarImage* ambient, const Camera& camera,
                        const Eigen::Vector3d& center_in_cam, double radius,
                        const Eigen::Vector3d& light_in_cam);

// The mean linear frame of image files (ambient or dark frames) through `response`.
Status MeanLinearFrameOfFiles(const std::vector<std::string>& files, const Response& response,
                              PlanarImage* mean);

// A single-plane Bayer mosaic (frame.bayer "RGGB", "BGGR", "GRBG" or "GBRG") as three planes R, G,
// B at the same bit depth (OpenCV's bilinear demosaicing; the sensor's values are kept: no white
// balance, no curve). InvalidInput for another pattern or a frame that is no mosaic.
Status DemosaicFrame(const Frame& mosaic, Frame* rgb);

}  // namespace pif
