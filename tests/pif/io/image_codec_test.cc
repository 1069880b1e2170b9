// The image codec on the format libraries, checked against OpenCV imgcodecs as an independent
// reference decoder and encoder: the same pixels both ways, and one clear line for bad bytes.
#include "pif/io/image_codec.h"

#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>
#include <random>

namespace pif {
namespace {

// A seeded random image of `type` (noise: every bit of every sample matters).
cv::Mat RandomImage(int rows, int cols, int type, uint64_t seed) {
  cv::Mat m(rows, cols, type);
  cv::RNG rng(seed);
  rng.fill(m, cv::RNG::UNIFORM, 0, m.depth() == CV_8U ? 256 : 65536);
  return m;
}

bool SamePixels(const cv::Mat& a, const cv::Mat& b) {
  return a.size() == b.size() && a.type() == b.type() && cv::norm(a, b, cv::NORM_INF) == 0;
}

std::vector<uint8_t> OpenCvEncode(const char* ext, const cv::Mat& m) {
  std::vector<uint8_t> bytes;
  EXPECT_TRUE(cv::imencode(ext, m, bytes));
  return bytes;
}

cv::Mat Decode(const std::vector<uint8_t>& bytes) {
  cv::Mat m;
  const Status s = DecodeImageBytes(bytes.data(), bytes.size(), &m);
  EXPECT_TRUE(s.ok()) << s.message();
  return m;
}

// Lossless formats, 8/16-bit, 1/3/4 channels: OpenCV's file decodes to the same pixels, and our
// file decodes in OpenCV to the same pixels.
TEST(ImageCodec, LosslessFormatsAgreeWithOpenCvBothWays) {
  for (int depth : {CV_8U, CV_16U})
    for (int channels : {1, 3, 4}) {
      const cv::Mat m = RandomImage(37, 53, CV_MAKETYPE(depth, channels), 7 + channels);
      for (const char* ext : {".png", ".tiff"}) {
        SCOPED_TRACE(std::string(ext) + " depth " + std::to_string(depth) + " channels " +
                     std::to_string(channels));
        EXPECT_TRUE(SamePixels(Decode(OpenCvEncode(ext, m)), m));
        std::vector<uint8_t> ours;
        const Status s = std::string(ext) == ".png" ? EncodePng(m, 3, &ours) : EncodeTiff(m, &ours);
        ASSERT_TRUE(s.ok()) << s.message();
        // OpenCV reads 8-bit RGBA TIFF through libtiff's RGBA interface, which premultiplies
        // unassociated alpha: there the reference is our own decoder.
        const bool premultiplied = std::string(ext) == ".tiff" && depth == CV_8U && channels == 4;
        EXPECT_TRUE(
            SamePixels(premultiplied ? Decode(ours) : cv::imdecode(ours, cv::IMREAD_UNCHANGED), m));
      }
    }
}

// PNM (P5/P6, 8 and 16 bits) as OpenCV writes it.
TEST(ImageCodec, PnmAgreesWithOpenCv) {
  for (int depth : {CV_8U, CV_16U}) {
    const cv::Mat grey = RandomImage(20, 31, CV_MAKETYPE(depth, 1), 3);
    const cv::Mat colour = RandomImage(20, 31, CV_MAKETYPE(depth, 3), 4);
    EXPECT_TRUE(SamePixels(Decode(OpenCvEncode(".pgm", grey)), grey));
    EXPECT_TRUE(SamePixels(Decode(OpenCvEncode(".ppm", colour)), colour));
  }
}

// JPEG is lossy: the same library decodes the same bytes to the same pixels; our encoding is
// close to the image (smooth content, quality 95: within a few code values).
TEST(ImageCodec, JpegDecodesAsOpenCvAndEncodesCloseToTheImage) {
  cv::Mat smooth(64, 80, CV_8UC3);
  for (int y = 0; y < smooth.rows; ++y)
    for (int x = 0; x < smooth.cols; ++x)
      smooth.at<cv::Vec3b>(y, x) = cv::Vec3b(2 * x, 3 * y, 100 + x + y);
  const std::vector<uint8_t> theirs = OpenCvEncode(".jpg", smooth);
  EXPECT_TRUE(SamePixels(Decode(theirs), cv::imdecode(theirs, cv::IMREAD_UNCHANGED)));
  std::vector<uint8_t> ours;
  ASSERT_TRUE(EncodeJpeg(smooth, 95, &ours).ok());
  constexpr double kMeanCodeError = 2.0;  // quality 95 on a smooth ramp
  const cv::Mat back = Decode(ours);
  ASSERT_EQ(back.type(), CV_8UC3);
  EXPECT_LT(cv::norm(back, smooth, cv::NORM_L1) / smooth.total() / 3, kMeanCodeError);
  cv::Mat grey;
  cv::extractChannel(smooth, grey, 1);
  ASSERT_TRUE(EncodeJpeg(grey, 90, &ours).ok());
  EXPECT_EQ(Decode(ours).type(), CV_8UC1);
}

// Truncated, corrupt and unknown bytes: InvalidInput with a line, never a crash.
TEST(ImageCodec, BadBytesAreOneLine) {
  const cv::Mat m = RandomImage(16, 16, CV_8UC3, 1);
  for (const char* ext : {".png", ".jpg", ".tiff", ".ppm"}) {
    SCOPED_TRACE(ext);
    std::vector<uint8_t> bytes = OpenCvEncode(ext, m);
    bytes.resize(bytes.size() / 2);
    cv::Mat out;
    const Status s = DecodeImageBytes(bytes.data(), bytes.size(), &out);
    EXPECT_EQ(s.code(), StatusCode::kInvalidInput);
    EXPECT_EQ(s.message().find('\n'), std::string::npos) << s.message();
  }
  const std::vector<uint8_t> text = {'h', 'e', 'l', 'l', 'o'};
  cv::Mat out;
  EXPECT_EQ(DecodeImageBytes(text.data(), text.size(), &out).code(), StatusCode::kInvalidInput);
  EXPECT_EQ(DecodeImageFile("/nonexistent/x.png", &out).code(), StatusCode::kNotFound);
}

// A JPEG cut inside its scan data: libjpeg only warns and greys the rest; we refuse it.
TEST(ImageCodec, AJpegCutInsideItsImageDataIsRefused) {
  const cv::Mat m = RandomImage(64, 64, CV_8UC3, 2);
  std::vector<uint8_t> bytes = OpenCvEncode(".jpg", m);
  bytes.resize(bytes.size() * 8 / 10);  // past the headers, inside the scan
  cv::Mat out;
  const Status s = DecodeImageBytes(bytes.data(), bytes.size(), &out);
  EXPECT_EQ(s.code(), StatusCode::kInvalidInput) << s.message();
  EXPECT_NE(s.message().find("truncated"), std::string::npos) << s.message();
}

// Found by fuzz_image_codec: a TIFF header asking libtiff for a terabyte (65535 samples per
// pixel). Refused with one line, nothing allocated.
TEST(ImageCodec, FuzzFoundTiffOfAbsurdSamplesIsRefused) {
  const std::vector<uint8_t> bytes = {
      0x49, 0x49, 0x2a, 0x00, 0x2c, 0x00, 0x00, 0x00, 0x80, 0x3d, 0x94, 0xc2, 0x42, 0x3a, 0x79,
      0x58, 0x8d, 0x4c, 0x5c, 0x1d, 0xaa, 0x7e, 0xd9, 0xdc, 0x5a, 0xf1, 0x28, 0x06, 0x51, 0x2f,
      0x50, 0x42, 0xb8, 0x00, 0x02, 0x07, 0xb1, 0xc6, 0xcb, 0x42, 0xdb, 0x50, 0xc7, 0x01, 0x0c,
      0x00, 0x00, 0x01, 0x03, 0x00, 0x01, 0x00, 0x00, 0x00, 0xff, 0x00, 0x00, 0x00, 0x01, 0x01,
      0x03, 0x00, 0x01, 0x00, 0x00, 0x00, 0xfb, 0xff, 0x00, 0x00, 0x02, 0x01, 0x03, 0x00, 0x01,
      0x00, 0x00, 0x00, 0x08, 0x00, 0x00, 0x00, 0x03, 0x01, 0x03, 0x00, 0x01, 0x00, 0x00, 0x00,
      0x05, 0x00, 0x00, 0x00, 0x06, 0x01, 0x03, 0x00, 0x01, 0x00, 0x00, 0x00, 0x01, 0x00, 0x00,
      0x00, 0x11, 0x01, 0x04, 0x00, 0x01, 0x00, 0x00, 0x00, 0x08, 0x00, 0x00, 0x00, 0x15, 0x01,
      0x03, 0x00, 0x01, 0x00, 0x00, 0x00, 0xff, 0xff, 0xff, 0xff, 0xff, 0xff, 0xff, 0xb7, 0x01,
      0x00, 0x00, 0x00, 0x06, 0x00, 0x00, 0x00, 0x17, 0x01, 0x04, 0x00, 0x01, 0x00, 0x00, 0x00,
      0x24, 0x00, 0x00, 0x00, 0x00, 0x01, 0x00, 0x01, 0x03, 0x00, 0x1c, 0x00, 0x01, 0x00, 0x00,
      0x00, 0x3d, 0x01, 0x03, 0x00, 0x01, 0x00, 0x00, 0x00, 0x02, 0x00, 0x00, 0x00, 0x53, 0x01,
      0x03, 0x00, 0x01, 0x00, 0x00, 0x00, 0x01, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00,
  };
  cv::Mat out;
  const Status s = DecodeImageBytes(bytes.data(), bytes.size(), &out);
  EXPECT_EQ(s.code(), StatusCode::kInvalidInput) << s.message();
  EXPECT_TRUE(out.empty());
}

}  // namespace
}  // namespace pif
