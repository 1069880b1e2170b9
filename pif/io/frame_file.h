#pragma once
// Frames as image files: 16-bit PNG or TIFF with the values MSB-aligned (value << (16 -
// bit_depth)), RGB planes as a colour image, a single plane (grey or Bayer mosaic) as a grey one.
// What the synthetic camera writes (PNG) and the capture session journals (TIFF by default: at
// 1920x1080 an uncompressed TIFF encodes in ~45 ms, a PNG at zlib level 1 in ~800 ms).

#include <opencv2/core/mat.hpp>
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
// The one reader of integer image files as frames: PNG/TIFF/JPEG/PNM, 8 or 16 bit, 1 or 3 channels
// (alpha dropped), values as stored (bit depth 8 or 16). kNotFound / kInvalidInput with one line
// naming the file.
Status ReadFrameFile(const std::string& path, Frame* frame);
// A decoded 8/16-bit image of 1 or 3 channels (OpenCV's BGR order) as a frame of R, G, B planes;
// InvalidInput (prefixed by `what`) for other depths or channel counts.
Status FrameFromImage(const cv::Mat& image, const std::string& what, Frame* frame);

}  // namespace pif
