#pragma once
// The frame-source boundary: every camera (V4L2, libcamera, video, images, the synthetic camera)
// delivers frames through FrameSource, so every caller can run on the synthetic source. No OpenCV.

#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "pif/util/status.h"

namespace pif {

// One captured frame at the sensor's bit depth: `channels` planes of width x height uint16 values
// (plane c at offset c * width * height), each value in [0, 2^bit_depth - 1] (not rescaled).
struct Frame {
  int width = 0;      // pixels
  int height = 0;     // pixels
  int channels = 0;   // 1 (grey or Bayer mosaic) or 3 (R, G, B planes)
  int bit_depth = 0;  // bits per value, 8..16
  std::string bayer;  // "" for none, else the 2x2 pattern of a single-plane mosaic, e.g. "RGGB"
  std::vector<uint16_t> pixels;  // channels * width * height values, planar, row-major
  int64_t index = 0;             // frame number in the stream, from 0
  double timestamp_s = 0.0;      // start of exposure, seconds since the stream began
  double exposure_s = 0.0;       // exposure time, seconds
  std::map<std::string, std::string> metadata;  // optional source-specific key/value pairs

  // Number of values in one plane.
  size_t plane_size() const { return static_cast<size_t>(width) * height; }
  // Value of plane c at pixel (x, y).
  uint16_t at(int x, int y, int c) const {
    return pixels[c * plane_size() + static_cast<size_t>(y) * width + x];
  }
  // Largest value the bit depth allows.
  int max_value() const { return (1 << bit_depth) - 1; }
};

// A stream of frames. Next() fills `frame` and returns Ok, or sets *end_of_stream and returns Ok
// when the stream has no more frames; a device or file failure returns a non-ok status.
class FrameSource {
 public:
  virtual ~FrameSource() = default;
  // Delivers the next frame, or sets *end_of_stream = true (frame untouched) at the end.
  virtual Status Next(Frame* frame, bool* end_of_stream) = 0;
  // One line describing the source, e.g. "synthetic: default tabletop, 640x480, 120 frames".
  virtual std::string Describe() const = 0;
};

}  // namespace pif
