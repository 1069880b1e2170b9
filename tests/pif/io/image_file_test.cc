#include "pif/io/image_file.h"
#include "pif/srgb.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <opencv2/imgcodecs.hpp>

namespace pif {
namespace {

namespace fs = std::filesystem;

constexpr float k8BitTol = 0.5f / 255.0f + 1e-6f;     // rounding to 8-bit codes
constexpr float k16BitTol = 0.5f / 65535.0f + 1e-7f;  // rounding to 16-bit codes
constexpr float kSrgbRoundTripTol = 2e-6f;            // float pow round trip
constexpr float kJpegTol = 6.0f / 255.0f;             // JPEG q95 on a smooth ramp

class ImageFileTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("pif_img_" + std::to_string(getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string Path(const std::string& name) const { return (dir_ / name).string(); }
  // A smooth RGB ramp in [0, 1].
  static PlanarImage Ramp(int w, int h) {
    PlanarImage img(w, h, 3);
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x)
        for (int p = 0; p < 3; ++p) img.at(x, y, p) = (x + 2.0f * y + 7.0f * p) / (w + 2 * h + 14);
    return img;
  }
  static float MaxDiff(const PlanarImage& a, const PlanarImage& b) {
    float d = 0;
    for (size_t i = 0; i < a.data().size(); ++i)
      d = std::max(d, std::fabs(a.data()[i] - b.data()[i]));
    return d;
  }
  fs::path dir_;
};

TEST_F(ImageFileTest, Png8And16RoundTrip) {
  const PlanarImage ramp = Ramp(17, 9);
  for (bool png16 : {false, true}) {
    ASSERT_TRUE(WriteImage(Path("a.png"), ramp, png16).ok());
    LoadedImage back;
    ASSERT_TRUE(ReadImage(Path("a.png"), &back).ok());
    EXPECT_EQ(back.bit_depth, png16 ? 16 : 8);
    EXPECT_EQ(back.encoding, ColorEncoding::kSrgb);
    ASSERT_EQ(back.pixels.width(), 17);
    ASSERT_EQ(back.pixels.planes(), 3);
    EXPECT_LE(MaxDiff(back.pixels, ramp), png16 ? k16BitTol : k8BitTol);
  }
}

TEST_F(ImageFileTest, ChannelOrderIsRgb) {
  cv::Mat m(1, 1, CV_8UC3, cv::Scalar(10, 20, 30));  // B, G, R
  ASSERT_TRUE(cv::imwrite(Path("c.png"), m));
  LoadedImage back;
  ASSERT_TRUE(ReadImage(Path("c.png"), &back).ok());
  EXPECT_NEAR(back.pixels.at(0, 0, 0), 30 / 255.0f, 1e-6);
  EXPECT_NEAR(back.pixels.at(0, 0, 2), 10 / 255.0f, 1e-6);
}

TEST_F(ImageFileTest, JpegTiffAndGreyRead) {
  const PlanarImage ramp = Ramp(32, 16);
  cv::Mat m(16, 32, CV_8UC3);
  for (int y = 0; y < 16; ++y)
    for (int x = 0; x < 32; ++x)
      for (int p = 0; p < 3; ++p)
        m.ptr<uint8_t>(y)[x * 3 + 2 - p] = cv::saturate_cast<uint8_t>(ramp.at(x, y, p) * 255);
  ASSERT_TRUE(cv::imwrite(Path("j.jpg"), m, {cv::IMWRITE_JPEG_QUALITY, 95}));
  ASSERT_TRUE(cv::imwrite(Path("t.tif"), m));
  LoadedImage jpg, tif;
  ASSERT_TRUE(ReadImage(Path("j.jpg"), &jpg).ok());
  ASSERT_TRUE(ReadImage(Path("t.tif"), &tif).ok());
  EXPECT_LE(MaxDiff(jpg.pixels, ramp), kJpegTol);
  EXPECT_LE(MaxDiff(tif.pixels, ramp), k8BitTol);
  cv::Mat grey(4, 4, CV_16UC1, cv::Scalar(65535));
  ASSERT_TRUE(cv::imwrite(Path("g.png"), grey));
  LoadedImage g;
  ASSERT_TRUE(ReadImage(Path("g.png"), &g).ok());
  EXPECT_EQ(g.pixels.planes(), 1);
  EXPECT_EQ(g.bit_depth, 16);
  EXPECT_FLOAT_EQ(g.pixels.at(3, 3, 0), 1.0f);
}

TEST_F(ImageFileTest, ExrRoundTripIsExact) {
  PlanarImage hdr = Ramp(9, 5);
  hdr.at(2, 3, 1) = 1234.5f;  // beyond 1: linear HDR stays as is
  ASSERT_TRUE(WriteImage(Path("h.exr"), hdr).ok());
  LoadedImage back;
  ASSERT_TRUE(ReadImage(Path("h.exr"), &back).ok());
  EXPECT_EQ(back.encoding, ColorEncoding::kLinear);
  EXPECT_EQ(back.bit_depth, 32);
  EXPECT_EQ(MaxDiff(back.pixels, hdr), 0.0f);
}

TEST_F(ImageFileTest, LinearDecodeMatchesTheCurve) {
  const PlanarImage ramp = Ramp(17, 9);
  ASSERT_TRUE(WriteImage(Path("a.png"), ramp).ok());
  LoadedImage enc, lin;
  ASSERT_TRUE(ReadImage(Path("a.png"), &enc).ok());
  ASSERT_TRUE(ReadImage(Path("a.png"), &lin, /*to_linear=*/true).ok());
  EXPECT_EQ(lin.encoding, ColorEncoding::kLinear);
  SrgbToLinear(&enc.pixels);
  EXPECT_LE(MaxDiff(enc.pixels, lin.pixels), 1e-7f);
}

TEST(Srgb, CurveRoundTripsAndHitsKnownValues) {
  EXPECT_NEAR(SrgbToLinear(0.5f), 0.21404114f, 1e-6f);  // IEC 61966-2-1
  EXPECT_NEAR(LinearToSrgb(0.0031308f), 0.04045f, 1e-5f);
  for (float v = -0.2f; v <= 1.5f; v += 0.01f) {
    EXPECT_NEAR(LinearToSrgb(SrgbToLinear(v)), v, kSrgbRoundTripTol) << v;
  }
}

TEST_F(ImageFileTest, BadFilesGiveOneLine) {
  LoadedImage img;
  Status s = ReadImage(Path("missing.png"), &img);
  EXPECT_EQ(s.code(), StatusCode::kNotFound);
  EXPECT_NE(s.message().find("missing.png"), std::string::npos);
  std::ofstream(Path("junk.jpg")) << "not a jpeg at all";
  s = ReadImage(Path("junk.jpg"), &img);
  EXPECT_EQ(s.code(), StatusCode::kInvalidInput);
  EXPECT_NE(s.message().find("cannot be decoded"), std::string::npos) << s.message();
  std::ofstream(Path("junk.exr")) << "not an exr";
  s = ReadImage(Path("junk.exr"), &img);
  EXPECT_EQ(s.code(), StatusCode::kInvalidInput);
  EXPECT_EQ(s.message().find('\n'), std::string::npos);
  EXPECT_EQ(WriteImage(Path("x.bmp"), PlanarImage(2, 2, 3)).code(), StatusCode::kInvalidInput);
  EXPECT_FALSE(fs::exists(Path("x.bmp")));
}

}  // namespace
}  // namespace pif
