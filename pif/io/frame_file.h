#pragma once
// Frames as image files: 16-bit PNG or TIFF with the values MSB-aligned (value << (16 -
// bit_depth)), RGB planes as a colour image, a single plane (grey or Bayer mosaic) as a grey one.
// What the synthetic camera writes (PNG) and the capture session journals (TIFF by default: at
// 1920x1080 an uncompressed TIFF encodes in ~45 ms, a PNG at zlib level 1 in ~800 ms).

#include <string>

#include "pif/io/frame_source.h"
#include "pif/util/status.h"

namespace pif {

// Encodes a frame as a 16-bit PNG (zlib level 1: a capture's frames are written at video rate).
Status EncodeFramePng(const Frame& frame, std::string* bytes);
// Decodes a PNG written by EncodeFramePng back into values at `bit_depth` (for tests and tools).
Status DecodeFramePng(const std::string& bytes, int bit_depth, Frame* frame);
// Encodes a frame as an uncompressed 16-bit TIFF.
Status EncodeFrameTiff(const Frame& frame, std::string* bytes);
// Encodes the frame (TIFF for a .tif/.tiff path, else PNG) and writes it atomically (write, fsync,
// rename) to `path`.
Status WriteFrameFile(const std::string& path, const Frame& frame);

}  // namespace pif
