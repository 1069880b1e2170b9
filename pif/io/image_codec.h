#pragma once
// Image files as bytes and pixels, straight on the format libraries: PNG (libpng), JPEG
// (libjpeg-turbo), TIFF (libtiff) and binary PNM (P5/P6). Decoded as OpenCV's
// imread(IMREAD_UNCHANGED) would: CV_8U or CV_16U (CV_32F for float TIFF), 1, 3 or 4 channels,
// colour in BGR(A) order, no EXIF rotation. OpenCV's imgcodecs is not linked: it pulls GDAL and
// ~140 libraries that cost every command 0.25 s and 60 MB at start.
#include <cstddef>
#include <cstdint>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "pif/util/status.h"

namespace pif {

// The encoded formats.
enum class ImageFormat { kPng, kJpeg, kTiff, kPnm, kUnknown };

// The format by its first bytes (kUnknown when none matches).
ImageFormat SniffImageFormat(const uint8_t* data, size_t size);

// Decodes an encoded image. InvalidInput, one line saying what is wrong, for bytes that are not a
// whole image of a supported format and layout.
Status DecodeImageBytes(const uint8_t* data, size_t size, cv::Mat* image);

// Reads and decodes a file: NotFound for a missing one, InvalidInput (naming the file) for one
// that does not decode.
Status DecodeImageFile(const std::string& path, cv::Mat* image);

// The zlib level of figures, plots and relit images (OpenCV's imwrite default: speed first).
constexpr int kFigurePngLevel = 1;

// PNG of an 8/16-bit image of 1, 3 (BGR) or 4 (BGRA) channels; zlib level 0..9.
Status EncodePng(const cv::Mat& image, int compression_level, std::vector<uint8_t>* bytes);

// Baseline JPEG of an 8-bit image of 1 or 3 (BGR) channels; quality 1..100.
Status EncodeJpeg(const cv::Mat& image, int quality, std::vector<uint8_t>* bytes);

// Uncompressed TIFF of an 8/16-bit image of 1, 3 (BGR) or 4 (BGRA) channels.
Status EncodeTiff(const cv::Mat& image, std::vector<uint8_t>* bytes);

}  // namespace pif
