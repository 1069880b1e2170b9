#pragma once
// Frames as PNG files: 16-bit PNG with the values MSB-aligned (value << (16 - bit_depth)), RGB
// planes as a colour PNG, a single plane (grey or Bayer mosaic) as a grey PNG. What the synthetic
// camera writes and the capture session journals.

#include <string>

#include "pif/io/frame_source.h"
#include "pif/util/status.h"

namespace pif {

// Encodes a frame as a 16-bit PNG (zlib level 1: a capture's frames are written at video rate).
Status EncodeFramePng(const Frame& frame, std::string* bytes);
// Decodes a PNG written by EncodeFramePng back into values at `bit_depth` (for tests and tools).
Status DecodeFramePng(const std::string& bytes, int bit_depth, Frame* frame);
// Encodes the frame and writes it atomically (write, fsync, rename) to `path`.
Status WriteFramePng(const std::string& path, const Frame& frame);

}  // namespace pif
