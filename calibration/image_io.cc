#include "calibration/image_io.h"

#include <cstdint>
#include <filesystem>
#include <opencv2/imgproc.hpp>

#include "pif/io/atomic_file.h"
#include "pif/io/image_codec.h"

namespace pif {

Status ReadRawImage(const std::string& path, cv::Mat* image) {
  if (Status s = DecodeImageFile(path, image); !s.ok()) return s;
  if (image->channels() == 4) cv::cvtColor(*image, *image, cv::COLOR_BGRA2BGR);
  return Status::Ok();
}

namespace {

// The lowest 16-bit code counted as clipped: a 10-bit maximum shifted into 16 bits (1023 << 6),
// so 10-, 12- and 14-bit data stored high-aligned (as cameras and `pif render` write it) clip at
// their own maximum, and full 16-bit data within 0.1 % of full scale.
constexpr double kClipped16 = 65472;

// 255 where a channel of `raw` (8 or 16 bits) is at its maximum (kClipped16 for 16 bits), else 0.
cv::Mat ClippedChannels(const cv::Mat& raw) {
  cv::Mat per_pixel_max;
  cv::reduce(raw.reshape(1, raw.rows * raw.cols), per_pixel_max, 1, cv::REDUCE_MAX);
  const double top = raw.depth() == CV_8U ? 255 : kClipped16;
  return per_pixel_max.reshape(1, raw.rows) >= top;
}

}  // namespace

Status ReadGrayImage(const std::string& path, cv::Mat* gray, cv::Mat* clipped) {
  cv::Mat raw;
  Status st = ReadRawImage(path, &raw);
  if (!st.ok()) return st;
  double scale = 1.0;
  if (raw.depth() == CV_8U) {
    scale = 1.0 / 255;
  } else if (raw.depth() == CV_16U) {
    scale = 1.0 / 65535;
  } else if (raw.depth() != CV_32F) {
    return Status::InvalidInput(path + ": unsupported pixel type (use 8/16-bit or float)");
  }
  if (clipped) {
    *clipped = raw.depth() == CV_32F ? cv::Mat::zeros(raw.size(), CV_8UC1) : ClippedChannels(raw);
  }
  cv::Mat f;
  raw.convertTo(f, CV_32F, scale);
  if (f.channels() == 3) {
    cv::transform(f, *gray, cv::Matx13f(1.f / 3, 1.f / 3, 1.f / 3));
  } else {
    *gray = f;
  }
  return Status::Ok();
}

cv::Mat FrameToGray(const Frame& frame, cv::Mat* clipped) {
  cv::Mat gray(frame.height, frame.width, CV_32FC1, cv::Scalar(0));
  if (clipped) *clipped = cv::Mat::zeros(frame.height, frame.width, CV_8UC1);
  const float scale = 1.0f / (frame.max_value() * frame.channels);
  const int top = frame.max_value();
  uint8_t* m = clipped ? clipped->ptr<uint8_t>() : nullptr;
  float* g = gray.ptr<float>();
  for (int c = 0; c < frame.channels; ++c) {
    const uint16_t* p = frame.pixels.data() + c * frame.plane_size();
    for (size_t i = 0; i < frame.plane_size(); ++i) {
      g[i] += p[i] * scale;
      if (m && p[i] >= top) m[i] = 255;
    }
  }
  return gray;
}

Status WritePng(const std::string& path, const cv::Mat& image) {
  std::vector<uint8_t> buf;
  if (Status s = EncodePng(image, kFigurePngLevel, &buf); !s.ok()) return s;
  return WriteFileAtomically(
      path, std::string_view(reinterpret_cast<const char*>(buf.data()), buf.size()));
}

}  // namespace pif
