#include "calibration/image_io.h"

#include <cstdint>
#include <filesystem>
#include <opencv2/imgproc.hpp>

#include "pif/io/atomic_file.h"
#include "pif/io/frame_file.h"
#include "pif/io/image_codec.h"

namespace pif {

Status ReadRawImage(const std::string& path, cv::Mat* image) {
  if (Status s = DecodeImageFile(path, image); !s.ok()) return s;
  if (image->channels() == 4) cv::cvtColor(*image, *image, cv::COLOR_BGRA2BGR);
  return Status::Ok();
}

namespace {

// The lowest 16-bit code of a file counted as clipped: a 10-bit maximum shifted into 16 bits
// (1023 << 6), so 10-, 12- and 14-bit data stored high-aligned (as cameras and `pif render` write
// it) clip at their own maximum, and full 16-bit data within 0.1 % of full scale.
constexpr int kClipped16 = 65472;

}  // namespace

Status ReadGrayImage(const std::string& path, cv::Mat* gray, cv::Mat* clipped) {
  cv::Mat raw;
  if (Status st = ReadRawImage(path, &raw); !st.ok()) return st;
  if (raw.depth() == CV_32F) {  // linear float: as it is, nothing clipped
    if (clipped) *clipped = cv::Mat::zeros(raw.size(), CV_8UC1);
    if (raw.channels() == 3) {
      cv::transform(raw, *gray, cv::Matx13f(1.f / 3, 1.f / 3, 1.f / 3));
    } else {
      *gray = raw;
    }
    return Status::Ok();
  }
  if (raw.depth() != CV_8U && raw.depth() != CV_16U)
    return Status::InvalidInput(path + ": unsupported pixel type (use 8/16-bit or float)");
  Frame frame;
  if (Status st = FrameFromImage(raw, path, &frame); !st.ok()) return st;
  *gray = FrameToGray(frame, clipped, frame.bit_depth == 16 ? kClipped16 : 255);
  return Status::Ok();
}

cv::Mat FrameToGray(const Frame& frame, cv::Mat* clipped, int clip_code) {
  cv::Mat gray(frame.height, frame.width, CV_32FC1, cv::Scalar(0));
  if (clipped) *clipped = cv::Mat::zeros(frame.height, frame.width, CV_8UC1);
  const float scale = 1.0f / (frame.max_value() * frame.channels);
  const int top = clip_code > 0 ? clip_code : frame.max_value();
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
