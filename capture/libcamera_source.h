#pragma once
// An optional libcamera camera as a FrameSource (CSI sensors with raw Bayer and per-frame
// metadata). Built with libcamera when CMake finds it, else a stub that says how to get it; no
// libcamera type appears here, so callers compile without libcamera's headers. Manual exposure,
// gain and white balance are locked; the configuration is negotiated (validate(): valid, adjusted
// or invalid) and every device failure is a one-line Status, never an exception.

#include <array>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "pif/io/frame_source.h"
#include "pif/util/status.h"

namespace pif {

// What to ask of the camera. Values the pipeline cannot meet are adjusted (and said in Describe()).
struct LibcameraOptions {
  std::string camera_id;       // libcamera camera id (as `cam --list` prints it); "" = the first
  int width = 0;               // requested width, pixels; 0 (with height 0) = the stream's default
  int height = 0;              // requested height, pixels; 0 (with width 0) = the stream's default
  double exposure_s = 0.010;   // locked exposure, seconds (sent as controls::ExposureTime in us)
  double analogue_gain = 1.0;  // locked controls::AnalogueGain, a multiplier >= 1
  // Locked {red, blue} gains (controls::ColourGains) with AWB off; none: AWB off, pipeline gains.
  std::optional<std::array<double, 2>> colour_gains;
  int buffer_count = 4;   // buffers (and requests) in flight, in [2, 32]
  int timeout_ms = 2000;  // no completed request for this long is a DeviceError (> exposure), ms

  // False (and the violated rule in *why) when an option is out of range.
  bool Check(std::string* why) const;
};

// True when this build has libcamera support compiled in.
bool LibcameraAvailable();

// Starts libcamera, acquires and configures the camera and starts streaming into *out. Bad options
// are InvalidInput; no camera, no such id, a camera in use, an invalid configuration or an
// unsupported pixel format is a DeviceError with one line saying what to do. At most one source
// is open per process (libcamera allows one CameraManager).
Status OpenLibcameraSource(const LibcameraOptions& options, std::unique_ptr<FrameSource>* out);

// The pixel layer of the source, free of libcamera so that it is tested without a camera.

// True when UnpackLibcameraPixels() reads `format`, a libcamera PixelFormat name ("SRGGB12").
bool LibcameraFormatSupported(const std::string& format);

// The formats UnpackLibcameraPixels() reads, best first (unpacked raw, packed raw, grey, RGB,
// YUYV).
const std::vector<std::string>& LibcameraFormatsBestFirst();

// Unpacks one single-plane image of `format` (rows `stride_bytes` apart in `data`, `bytes` long)
// into frame's width, height, channels, bit_depth, bayer and pixels. Bayer SxxxxN and SxxxxN_CSI2P
// (N = 8, 10, 12, 16) give one mosaic plane with frame->bayer set; R8/R10/R12 one grey plane;
// RGB888, BGR888, XRGB8888, XBGR8888 (DRM little-endian order) and YUYV (BT.601 full range, as the
// V4L2 source) three 8-bit R, G, B planes. DeviceError naming the format when it is not supported,
// or when the buffer is too short for the size.
Status UnpackLibcameraPixels(const std::string& format, const uint8_t* data, size_t bytes,
                             int width, int height, int stride_bytes, Frame* frame);

}  // namespace pif
