#include "pif/io/frame_file.h"

#include <opencv2/imgcodecs.hpp>
#include <vector>

#include "pif/io/atomic_file.h"

namespace pif {

Status EncodeFramePng(const Frame& frame, std::string* bytes) {
  if (frame.channels != 1 && frame.channels != 3)
    return Status::InvalidInput("a PNG frame needs 1 or 3 channels");
  const int shift = 16 - frame.bit_depth;
  cv::Mat mat(frame.height, frame.width, frame.channels == 3 ? CV_16UC3 : CV_16UC1);
  for (int y = 0; y < frame.height; ++y) {
    uint16_t* row = mat.ptr<uint16_t>(y);
    for (int x = 0; x < frame.width; ++x) {
      for (int c = 0; c < frame.channels; ++c) {
        const int out_c = frame.channels == 3 ? 2 - c : 0;  // OpenCV stores BGR
        row[x * frame.channels + out_c] = static_cast<uint16_t>(frame.at(x, y, c) << shift);
      }
    }
  }
  std::vector<uchar> buffer;
  if (!cv::imencode(".png", mat, buffer, {cv::IMWRITE_PNG_COMPRESSION, 1}))
    return Status::Internal("PNG encoding failed");
  bytes->assign(buffer.begin(), buffer.end());
  return Status::Ok();
}

Status DecodeFramePng(const std::string& bytes, int bit_depth, Frame* frame) {
  const std::vector<uchar> buffer(bytes.begin(), bytes.end());
  const cv::Mat mat = cv::imdecode(buffer, cv::IMREAD_UNCHANGED);
  if (mat.empty() || mat.depth() != CV_16U || (mat.channels() != 1 && mat.channels() != 3))
    return Status::InvalidInput("not a 16-bit grey or colour PNG");
  frame->width = mat.cols;
  frame->height = mat.rows;
  frame->channels = mat.channels();
  frame->bit_depth = bit_depth;
  frame->pixels.assign(frame->plane_size() * frame->channels, 0);
  const int shift = 16 - bit_depth;
  for (int y = 0; y < mat.rows; ++y) {
    const uint16_t* row = mat.ptr<uint16_t>(y);
    for (int x = 0; x < mat.cols; ++x) {
      for (int c = 0; c < frame->channels; ++c) {
        const int in_c = frame->channels == 3 ? 2 - c : 0;
        frame->pixels[c * frame->plane_size() + static_cast<size_t>(y) * mat.cols + x] =
            static_cast<uint16_t>(row[x * frame->channels + in_c] >> shift);
      }
    }
  }
  return Status::Ok();
}

Status WriteFramePng(const std::string& path, const Frame& frame) {
  std::string bytes;
  if (Status s = EncodeFramePng(frame, &bytes); !s.ok())
    return Status(s.code(), path + ": " + s.message());
  return WriteFileAtomically(path, bytes);
}

}  // namespace pif
