#include "pif/io/image_codec.h"

#include <cctype>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <opencv2/core.hpp>

#include "pif/io/image_codec_formats.h"

namespace pif {

ImageFormat SniffImageFormat(const uint8_t* data, size_t size) {
  const auto starts = [&](const char* magic, size_t n) {
    return size >= n && std::memcmp(data, magic, n) == 0;
  };
  if (starts("\x89PNG\r\n\x1a\n", 8)) return ImageFormat::kPng;
  if (starts("\xff\xd8\xff", 3)) return ImageFormat::kJpeg;
  if (starts("II*\0", 4) || starts("MM\0*", 4)) return ImageFormat::kTiff;
  if (starts("P5", 2) || starts("P6", 2)) return ImageFormat::kPnm;
  return ImageFormat::kUnknown;
}

Status DecodeImageBytes(const uint8_t* data, size_t size, cv::Mat* image) {
  *image = cv::Mat();
  switch (SniffImageFormat(data, size)) {
    case ImageFormat::kPng:
      return codec_internal::DecodePng(data, size, image);
    case ImageFormat::kJpeg:
      return codec_internal::DecodeJpeg(data, size, image);
    case ImageFormat::kTiff:
      return codec_internal::DecodeTiff(data, size, image);
    case ImageFormat::kPnm:
      return codec_internal::DecodePnm(data, size, image);
    case ImageFormat::kUnknown:
      break;
  }
  return Status::InvalidInput("not a PNG, JPEG, TIFF or binary PNM (P5/P6) image");
}

Status DecodeImageFile(const std::string& path, cv::Mat* image) {
  *image = cv::Mat();
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec))
    return Status::NotFound(path + ": no such image file");
  std::ifstream in(path, std::ios::binary);
  const std::vector<uint8_t> bytes((std::istreambuf_iterator<char>(in)),
                                   std::istreambuf_iterator<char>());
  if (!in.good() && !in.eof()) return Status::IoError(path + ": cannot read");
  if (Status s = DecodeImageBytes(bytes.data(), bytes.size(), image); !s.ok())
    return Status::InvalidInput(path + ": " + s.message());
  return Status::Ok();
}

namespace codec_internal {

void SwapRedBlue(cv::Mat* image) {
  const int channels = image->channels();
  if (channels < 3) return;
  const size_t step = image->elemSize1();
  for (int y = 0; y < image->rows; ++y) {
    uint8_t* row = image->ptr<uint8_t>(y);
    for (int x = 0; x < image->cols; ++x) {
      uint8_t* px = row + static_cast<size_t>(x) * channels * step;
      for (size_t b = 0; b < step; ++b) std::swap(px[b], px[2 * step + b]);
    }
  }
}

namespace {

// The next PNM header token (skipping white space and # comments); false at the end.
bool PnmToken(const uint8_t* data, size_t size, size_t* pos, long* value) {
  while (*pos < size) {
    if (data[*pos] == '#') {
      while (*pos < size && data[*pos] != '\n') ++*pos;
    } else if (std::isspace(data[*pos])) {
      ++*pos;
    } else {
      break;
    }
  }
  long v = 0;
  size_t digits = 0;
  while (*pos < size && std::isdigit(data[*pos]) && digits < 9) {
    v = v * 10 + (data[(*pos)++] - '0');
    ++digits;
  }
  *value = v;
  return digits > 0;
}

}  // namespace

Status DecodePnm(const uint8_t* data, size_t size, cv::Mat* image) {
  const int channels = data[1] == '6' ? 3 : 1;
  size_t pos = 2;
  long w = 0, h = 0, maxval = 0;
  if (!PnmToken(data, size, &pos, &w) || !PnmToken(data, size, &pos, &h) ||
      !PnmToken(data, size, &pos, &maxval) || pos >= size || !std::isspace(data[pos]))
    return Status::InvalidInput("PNM: a broken header (width, height, maxval)");
  ++pos;  // the one white-space byte before the samples
  if (w < 1 || h < 1 || w * h > kMaxDecodedPixels)
    return Status::InvalidInput("PNM: a size of " + std::to_string(w) + "x" + std::to_string(h));
  if (maxval < 1 || maxval > 65535)
    return Status::InvalidInput("PNM: maxval " + std::to_string(maxval) + " is not in 1..65535");
  const int bytes_per_sample = maxval > 255 ? 2 : 1;
  const size_t needed = static_cast<size_t>(w) * h * channels * bytes_per_sample;
  if (size - pos < needed)
    return Status::InvalidInput("PNM: the file ends before its " + std::to_string(needed) +
                                " bytes of samples");
  const int depth = bytes_per_sample == 2 ? CV_16U : CV_8U;
  cv::Mat m(static_cast<int>(h), static_cast<int>(w), CV_MAKETYPE(depth, channels));
  const uint8_t* in = data + pos;
  for (int y = 0; y < m.rows; ++y) {
    const size_t row_bytes = static_cast<size_t>(w) * channels * bytes_per_sample;
    if (bytes_per_sample == 1) {
      std::memcpy(m.ptr(y), in + y * row_bytes, row_bytes);
    } else {
      uint16_t* out = m.ptr<uint16_t>(y);
      const uint8_t* src = in + y * row_bytes;
      for (size_t i = 0; i < row_bytes / 2; ++i) out[i] = (src[2 * i] << 8) | src[2 * i + 1];
    }
  }
  SwapRedBlue(&m);
  *image = m;
  return Status::Ok();
}

}  // namespace codec_internal
}  // namespace pif
