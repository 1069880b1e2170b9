#include "pif/io/frame_file.h"

#include <opencv2/core.hpp>
#include <vector>

#include "pif/io/atomic_file.h"
#include "pif/io/image_codec.h"

namespace pif {

namespace {

// The frame as an OpenCV matrix: 16-bit, MSB-aligned, BGR for three planes.
Status FrameMat(const Frame& frame, cv::Mat* mat) {
  if (frame.channels != 1 && frame.channels != 3)
    return Status::InvalidInput("a frame file needs 1 or 3 channels");
  if (frame.bit_depth < 1 || frame.bit_depth > 16 ||
      frame.pixels.size() != frame.plane_size() * frame.channels)
    return Status::InvalidInput("a frame's bit depth or pixel buffer is inconsistent");
  const int shift = 16 - frame.bit_depth;
  std::vector<cv::Mat> planes(frame.channels);
  for (int c = 0; c < frame.channels; ++c) {
    const cv::Mat in(frame.height, frame.width, CV_16UC1,
                     const_cast<uint16_t*>(frame.pixels.data() + c * frame.plane_size()));
    planes[frame.channels == 3 ? 2 - c : 0] = in * (1 << shift);  // OpenCV stores BGR
  }
  if (frame.channels == 1)
    *mat = planes[0];
  else
    cv::merge(planes, *mat);
  return Status::Ok();
}

Status Encode(const Frame& frame, ImageFormat format, std::string* bytes) {
  cv::Mat mat;
  if (Status s = FrameMat(frame, &mat); !s.ok()) return s;
  std::vector<uint8_t> buffer;
  constexpr int kFramePngLevel = 1;  // frames stream to disk: speed over size
  const Status s = format == ImageFormat::kTiff ? EncodeTiff(mat, &buffer)
                                                : EncodePng(mat, kFramePngLevel, &buffer);
  if (!s.ok()) return Status::Internal("frame encoding failed: " + s.message());
  bytes->assign(buffer.begin(), buffer.end());
  return Status::Ok();
}

}  // namespace

Status EncodeFramePng(const Frame& frame, std::string* bytes) {
  return Encode(frame, ImageFormat::kPng, bytes);
}

Status EncodeFrameTiff(const Frame& frame, std::string* bytes) {
  return Encode(frame, ImageFormat::kTiff, bytes);  // uncompressed
}

Status DecodeFramePng(const std::string& bytes, int bit_depth, Frame* frame) {
  cv::Mat mat;
  const Status decoded =
      DecodeImageBytes(reinterpret_cast<const uint8_t*>(bytes.data()), bytes.size(), &mat);
  if (!decoded.ok() || mat.depth() != CV_16U || (mat.channels() != 1 && mat.channels() != 3))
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

Status WriteFrameFile(const std::string& path, const Frame& frame) {
  std::string bytes;
  const bool tiff = path.size() > 4 && (path.substr(path.size() - 4) == ".tif" ||
                                        path.substr(path.size() - 5) == ".tiff");
  if (Status s = tiff ? EncodeFrameTiff(frame, &bytes) : EncodeFramePng(frame, &bytes); !s.ok())
    return Status(s.code(), path + ": " + s.message());
  return WriteFileAtomically(path, bytes);
}

Status FrameFromImage(const cv::Mat& m, const std::string& what, Frame* frame) {
  if (m.depth() != CV_8U && m.depth() != CV_16U)
    return Status::InvalidInput(what + ": want 8- or 16-bit integer pixels");
  if (m.channels() != 1 && m.channels() != 3 && m.channels() != 4)
    return Status::InvalidInput(what + ": want 1 or 3 channels, it has " +
                                std::to_string(m.channels()));
  const int channels = m.channels() == 1 ? 1 : 3;  // alpha dropped
  frame->width = m.cols, frame->height = m.rows, frame->channels = channels;
  frame->bit_depth = m.depth() == CV_8U ? 8 : 16;
  frame->bayer.clear();
  frame->pixels.resize(frame->plane_size() * channels);
  for (int c = 0; c < channels; ++c) {
    // OpenCV stores BGR; the frame's planes are R, G, B.
    cv::Mat plane;
    cv::extractChannel(m, plane, channels == 3 ? 2 - c : 0);
    cv::Mat dst(m.rows, m.cols, CV_16UC1, frame->pixels.data() + c * frame->plane_size());
    plane.convertTo(dst, CV_16U);  // 8-bit values are kept as they are (bit depth 8)
  }
  return Status::Ok();
}

Status ReadFrameFile(const std::string& path, Frame* frame) {
  cv::Mat m;
  if (Status s = DecodeImageFile(path, &m); !s.ok()) return s;
  return FrameFromImage(m, path, frame);
}

}  // namespace pif
