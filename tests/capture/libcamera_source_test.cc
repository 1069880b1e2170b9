// The libcamera source without a camera: the options' rules, the pixel unpacking against
// hand-packed buffers, and the one-line DeviceError when libcamera sees no camera (or the build
// has no libcamera). With a camera connected those tests skip and a smoke test grabs frames.
#include "capture/libcamera_source.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

namespace pif {
namespace {

const char kNoCamera[] =
    "no libcamera camera found (libcamera sees 0 cameras): connect one or use another --source";
const char kNoSupport[] = "this build has no libcamera support: install libcamera-dev and rebuild";

// The rule Check() names for `options`, or "" when they pass.
std::string Why(const LibcameraOptions& options) {
  std::string why;
  return options.Check(&why) ? "" : why;
}

TEST(LibcameraOptions, DefaultsPass) { EXPECT_EQ(Why(LibcameraOptions()), ""); }

TEST(LibcameraOptions, NamesTheViolatedRule) {
  LibcameraOptions o;
  o.width = 640;  // height left at 0
  EXPECT_NE(Why(o).find("width and height"), std::string::npos);
  o = {}, o.width = -1, o.height = -1;
  EXPECT_NE(Why(o).find("width and height"), std::string::npos);
  o = {}, o.exposure_s = 0.0;
  EXPECT_NE(Why(o).find("exposure_s"), std::string::npos);
  o = {}, o.exposure_s = std::nan("");
  EXPECT_NE(Why(o).find("exposure_s"), std::string::npos);
  o = {}, o.analogue_gain = 0.5;
  EXPECT_NE(Why(o).find("analogue_gain"), std::string::npos);
  o = {}, o.colour_gains = std::array<double, 2>{1.5, 0.0};
  EXPECT_NE(Why(o).find("colour_gains"), std::string::npos);
  o.colour_gains = std::array<double, 2>{std::numeric_limits<double>::infinity(), 1.0};
  EXPECT_NE(Why(o).find("colour_gains"), std::string::npos);
  o = {}, o.buffer_count = 1;
  EXPECT_NE(Why(o).find("buffer_count"), std::string::npos);
  o = {}, o.buffer_count = 33;
  EXPECT_NE(Why(o).find("buffer_count"), std::string::npos);
  o = {}, o.timeout_ms = 0;
  EXPECT_NE(Why(o).find("timeout_ms"), std::string::npos);
  o = {}, o.exposure_s = 3.0;  // longer than the 2 s default timeout
  EXPECT_NE(Why(o).find("timeout_ms must exceed"), std::string::npos);
  o = {}, o.width = 1920, o.height = 1080, o.colour_gains = std::array<double, 2>{1.9, 1.4};
  EXPECT_EQ(Why(o), "");
}

TEST(LibcameraSource, BadOptionsAreInvalidInput) {
  LibcameraOptions o;
  o.buffer_count = 0;
  std::unique_ptr<FrameSource> source;
  const Status s = OpenLibcameraSource(o, &source);
  EXPECT_EQ(s.code(), StatusCode::kInvalidInput);
  EXPECT_NE(s.message().find("buffer_count"), std::string::npos);
  EXPECT_EQ(source, nullptr);
}

TEST(LibcameraSource, NoCameraIsOneLineDeviceError) {
  for (int attempt = 0; attempt < 2; ++attempt) {  // the manager starts and stops cleanly, twice
    std::unique_ptr<FrameSource> source;
    const Status s = OpenLibcameraSource(LibcameraOptions(), &source);
    if (s.ok()) GTEST_SKIP() << "a camera is connected: " << source->Describe();
    EXPECT_EQ(s.code(), StatusCode::kDeviceError);
    EXPECT_EQ(s.message(), LibcameraAvailable() ? kNoCamera : kNoSupport);
    EXPECT_EQ(s.message().find('\n'), std::string::npos);
    EXPECT_EQ(s.exit_code(), 1);
    EXPECT_EQ(source, nullptr);
  }
}

TEST(LibcameraSource, SmokeWithACamera) {
  std::unique_ptr<FrameSource> source;
  const Status s = OpenLibcameraSource(LibcameraOptions(), &source);
  if (!s.ok()) GTEST_SKIP() << "no camera: " << s.message();
  EXPECT_EQ(source->Describe().rfind("libcamera ", 0), 0u) << source->Describe();
  for (int i = 0; i < 3; ++i) {
    Frame frame;
    bool end = false;
    const Status n = source->Next(&frame, &end);
    ASSERT_TRUE(n.ok()) << n.message();
    ASSERT_FALSE(end);
    EXPECT_EQ(frame.index, i);
    EXPECT_GT(frame.width, 0);
    EXPECT_EQ(frame.pixels.size(), frame.channels * frame.plane_size());
    EXPECT_GT(frame.exposure_s, 0.0);
    EXPECT_GE(frame.timestamp_s, 0.0);
  }
  std::unique_ptr<FrameSource> second;
  EXPECT_EQ(OpenLibcameraSource(LibcameraOptions(), &second).code(), StatusCode::kDeviceError);
}

TEST(LibcameraPixels, FormatsBestFirst) {
  const std::vector<std::string>& names = LibcameraFormatsBestFirst();
  ASSERT_FALSE(names.empty());
  EXPECT_EQ(names.front(), "SRGGB16");
  EXPECT_EQ(names.back(), "YUYV");
  EXPECT_TRUE(LibcameraFormatSupported("SBGGR10_CSI2P"));
  EXPECT_FALSE(LibcameraFormatSupported("NV12"));
}

TEST(LibcameraPixels, UnpackedBayerWithStridePadding) {
  // 2x2 SGRBG12 in 16-bit little-endian words, rows 6 bytes apart; high nibbles must be masked.
  const std::vector<uint8_t> data = {0x01, 0x00, 0xff, 0xff, 0, 0, 0x34, 0x02, 0x00, 0x08, 0, 0};
  Frame f;
  ASSERT_TRUE(UnpackLibcameraPixels("SGRBG12", data.data(), data.size(), 2, 2, 6, &f).ok());
  EXPECT_EQ(f.channels, 1);
  EXPECT_EQ(f.bit_depth, 12);
  EXPECT_EQ(f.bayer, "GRBG");
  EXPECT_EQ(f.pixels, (std::vector<uint16_t>{1, 4095, 0x234, 0x800}));
}

TEST(LibcameraPixels, Csi2Packed10And12) {
  // 10-bit: pixels 0x3ff, 0x001, 0x200, 0x155 -> high bytes ff 00 80 55, low bits 11 01 00 01.
  const std::vector<uint8_t> p10 = {0xff, 0x00, 0x80, 0x55, 0x47};
  Frame f;
  ASSERT_TRUE(UnpackLibcameraPixels("SRGGB10_CSI2P", p10.data(), p10.size(), 4, 1, 0, &f).ok());
  EXPECT_EQ(f.pixels, (std::vector<uint16_t>{0x3ff, 0x001, 0x200, 0x155}));
  EXPECT_EQ(f.bayer, "RGGB");
  // 12-bit: pixels 0xabc, 0x123 -> high bytes ab 12, then low nibbles (3 << 4) | c.
  const std::vector<uint8_t> p12 = {0xab, 0x12, 0x3c};
  ASSERT_TRUE(UnpackLibcameraPixels("SBGGR12_CSI2P", p12.data(), p12.size(), 2, 1, 0, &f).ok());
  EXPECT_EQ(f.pixels, (std::vector<uint16_t>{0xabc, 0x123}));
  EXPECT_EQ(f.bit_depth, 12);
}

TEST(LibcameraPixels, RgbByteOrders) {
  // RGB888 is B, G, R in memory (DRM little-endian); XBGR8888 is R, G, B, X.
  const std::vector<uint8_t> bgr = {10, 20, 30};
  Frame f;
  ASSERT_TRUE(UnpackLibcameraPixels("RGB888", bgr.data(), bgr.size(), 1, 1, 0, &f).ok());
  EXPECT_EQ(f.channels, 3);
  EXPECT_EQ(f.pixels, (std::vector<uint16_t>{30, 20, 10}));
  const std::vector<uint8_t> rgbx = {10, 20, 30, 99};
  ASSERT_TRUE(UnpackLibcameraPixels("XBGR8888", rgbx.data(), rgbx.size(), 1, 1, 0, &f).ok());
  EXPECT_EQ(f.pixels, (std::vector<uint16_t>{10, 20, 30}));
  EXPECT_EQ(f.bayer, "");
}

TEST(LibcameraPixels, YuyvGreyAndRed) {
  // A neutral pair (U = V = 128) is grey; V = 255 pushes red up and green down (BT.601).
  const std::vector<uint8_t> yuyv = {100, 128, 200, 128, 100, 128, 100, 255};
  Frame f;
  ASSERT_TRUE(UnpackLibcameraPixels("YUYV", yuyv.data(), yuyv.size(), 2, 2, 4, &f).ok());
  EXPECT_EQ(f.at(0, 0, 0), 100);
  EXPECT_EQ(f.at(1, 0, 1), 200);
  EXPECT_EQ(f.at(0, 1, 0), 255);  // 100 + 1.402 * 127 clamps
  EXPECT_EQ(f.at(0, 1, 1), 9);    // 100 - 0.714136 * 127 = 9.3
  EXPECT_EQ(f.at(0, 1, 2), 100);
}

TEST(LibcameraPixels, UnsupportedAndShortBuffersAreDeviceErrors) {
  const std::vector<uint8_t> data(16, 0);
  Frame f;
  Status s = UnpackLibcameraPixels("NV12", data.data(), data.size(), 2, 2, 0, &f);
  EXPECT_EQ(s.code(), StatusCode::kDeviceError);
  EXPECT_NE(s.message().find("NV12"), std::string::npos);
  s = UnpackLibcameraPixels("SRGGB16", data.data(), data.size(), 4, 4, 0, &f);
  EXPECT_EQ(s.code(), StatusCode::kDeviceError);
  EXPECT_NE(s.message().find("too short"), std::string::npos);
  s = UnpackLibcameraPixels("SRGGB16", data.data(), data.size(), 4, 1, 4, &f);  // stride < row
  EXPECT_EQ(s.code(), StatusCode::kDeviceError);
}

}  // namespace
}  // namespace pif
