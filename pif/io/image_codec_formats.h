#pragma once
// The per-format halves of image_codec.h (not its interface): one decoder and one encoder per
// library, each returning InvalidInput with one line for bytes it cannot take.
#include <cstddef>
#include <cstdint>
#include <opencv2/core.hpp>
#include <vector>

#include "pif/util/status.h"

namespace pif::codec_internal {

// Decoders of whole encoded images (the format already sniffed).
Status DecodePng(const uint8_t* data, size_t size, cv::Mat* image);
Status DecodeJpeg(const uint8_t* data, size_t size, cv::Mat* image);
Status DecodeTiff(const uint8_t* data, size_t size, cv::Mat* image);
Status DecodePnm(const uint8_t* data, size_t size, cv::Mat* image);

// Decoded images larger than this many pixels are refused (a corrupt header, not a photograph).
constexpr int64_t kMaxDecodedPixels = int64_t{1} << 26;  // 67 Mpx: every camera of today

// BGR(A) <-> RGB(A) in place for 3 or 4 channels (1 channel untouched).
void SwapRedBlue(cv::Mat* image);

}  // namespace pif::codec_internal
