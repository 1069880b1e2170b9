// libFuzzer target for the image decoders (PNG, JPEG, TIFF, PNM on their libraries): any bytes
// must decode or fail with a status, never crash; a decoded image has a sane shape and re-encodes.
#include <cstddef>
#include <cstdint>
#include <vector>

#include "pif/io/image_codec.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  cv::Mat image;
  const pif::Status s = pif::DecodeImageBytes(data, size, &image);
  if (!s.ok()) {
    if (!image.empty()) __builtin_trap();  // nothing half-decoded is handed out
    return 0;
  }
  const int channels = image.channels();
  if (image.empty() || (channels != 1 && channels != 3 && channels != 4)) __builtin_trap();
  if (image.depth() != CV_8U && image.depth() != CV_16U && image.depth() != CV_32F)
    __builtin_trap();
  if (image.depth() != CV_32F && image.total() < (1 << 16)) {
    std::vector<uint8_t> png;
    if (!pif::EncodePng(image, 1, &png).ok()) __builtin_trap();
    cv::Mat again;
    if (!pif::DecodeImageBytes(png.data(), png.size(), &again).ok()) __builtin_trap();
    if (cv::norm(again, image, cv::NORM_INF) != 0) __builtin_trap();
  }
  return 0;
}
