#include "pif/io/ptm_file.h"

#include <gtest/gtest.h>

#include <cmath>
#include <sstream>

#include "pif/util/random.h"

namespace pif {
namespace {

constexpr double kScaleTol = 1e-6;     // relative: scales are printed with 9 digits
constexpr float kQuantSlack = 1.001f;  // half a byte step, plus float rounding

// Reference decoder written from the published PTM_1.2 layout (PtmFormat12.pdf as summarised in
// docs/formats.md), independent of ParsePtm: 4 text lines, a line of 6 scales, a line of 6 biases,
// W*H*6 coefficient bytes then W*H*3 RGB bytes, both bottom row first; a = scale * (byte - bias).
struct ReferencePtm {
  int w = 0, h = 0;
  std::vector<double> coeffs;  // (y * w + x) * 6 + i, y = 0 at the top
  std::vector<int> rgb;        // (y * w + x) * 3 + c
  double scale[6] = {};
  int bias[6] = {};
};
ReferencePtm ReferenceDecode(const std::string& bytes) {
  ReferencePtm r;
  std::istringstream in(bytes);
  std::string version, format;
  std::getline(in, version);
  std::getline(in, format);
  EXPECT_EQ(version, "PTM_1.2");
  EXPECT_EQ(format, "PTM_FORMAT_LRGB");
  in >> r.w >> r.h;
  for (double& s : r.scale) in >> s;
  for (int& b : r.bias) in >> b;
  in.get();
  const size_t start = static_cast<size_t>(in.tellg());
  const auto* p = reinterpret_cast<const unsigned char*>(bytes.data()) + start;
  r.coeffs.resize(r.w * r.h * 6);
  r.rgb.resize(r.w * r.h * 3);
  for (int row = 0; row < r.h; ++row) {
    const int y = r.h - 1 - row;
    for (int i = 0; i < r.w * 6; ++i)
      r.coeffs[y * r.w * 6 + i] = r.scale[i % 6] * (p[row * r.w * 6 + i] - r.bias[i % 6]);
    for (int i = 0; i < r.w * 3; ++i) r.rgb[y * r.w * 3 + i] = p[r.w * r.h * 6 + row * r.w * 3 + i];
  }
  return r;
}

PtmLrgbImage RandomPtm(int w, int h, uint64_t seed) {
  Rng rng(seed);
  PtmLrgbImage im;
  im.coeffs = PlanarImage(w, h, 6);
  im.rgb = PlanarImage(w, h, 3);
  for (int i = 0; i < 6; ++i) {
    for (size_t p = 0; p < im.coeffs.plane_size(); ++p)
      im.coeffs.plane(i)[p] = static_cast<float>(rng.Uniform(-200.0, 300.0));
  }
  for (float& v : im.rgb.data()) v = static_cast<float>(std::round(rng.Uniform(0, 255))) / 255.0f;
  return im;
}

std::string ParseError(const std::string& bytes) {
  PtmLrgbImage im;
  const Status s = ParsePtm(bytes, "t.ptm", &im);
  EXPECT_FALSE(s.ok());
  EXPECT_EQ(s.code(), StatusCode::kInvalidInput);
  EXPECT_EQ(s.message().find('\n'), std::string::npos) << "one line";
  return s.message();
}

TEST(PtmFile, WriterMatchesHandComputedFixture) {
  PtmLrgbImage im;
  im.coeffs = PlanarImage(1, 2, 6);
  im.rgb = PlanarImage(1, 2, 3);
  const float top[6] = {0, 51, -10, 255, 0, 102}, bottom[6] = {0, 255, 10, 0, -255, 255};
  const float top_rgb[3] = {0.2f, 0.4f, 1.0f}, bottom_rgb[3] = {0.0f, 0.6f, 0.8f};
  for (int i = 0; i < 6; ++i) im.coeffs.at(0, 0, i) = top[i], im.coeffs.at(0, 1, i) = bottom[i];
  for (int c = 0; c < 3; ++c) im.rgb.at(0, 0, c) = top_rgb[c], im.rgb.at(0, 1, c) = bottom_rgb[c];
  std::string bytes;
  ASSERT_TRUE(SerializePtm(im, &bytes).ok());
  const ReferencePtm ref = ReferenceDecode(bytes);
  // By hand: a0 constant 0 -> bias 0, tiny scale; a1 in [51, 255] -> scale 1; a2 in [-10, 10] ->
  // bias round(127.5) = 128, scale max(10/128, 10/127); a3 -> scale 1; a4 <= 0 -> bias 255; a5.
  const double want_scale[6] = {1e-6, 1, 10.0 / 127, 1, 1, 1};
  const int want_bias[6] = {0, 0, 128, 0, 255, 0};
  for (int i = 0; i < 6; ++i) {
    EXPECT_NEAR(ref.scale[i], want_scale[i], kScaleTol * want_scale[i]) << i;
    EXPECT_EQ(ref.bias[i], want_bias[i]) << i;
  }
  const unsigned char want_px[18] = {0,   255, 255, 0, 0,   255, 0,  51,  1,
                                     255, 255, 102, 0, 153, 204, 51, 102, 255};
  ASSERT_EQ(bytes.size() - 18,
            bytes.rfind(std::string(reinterpret_cast<const char*>(want_px), 18)));
  EXPECT_EQ(bytes.substr(0, 27), "PTM_1.2\nPTM_FORMAT_LRGB\n1\n2");
}

TEST(PtmFile, ReferenceDecoderReadsTheWriter) {
  const PtmLrgbImage im = RandomPtm(6, 5, 21);
  std::string bytes;
  ASSERT_TRUE(SerializePtm(im, &bytes).ok());
  const ReferencePtm ref = ReferenceDecode(bytes);
  ASSERT_EQ(ref.w, 6);
  ASSERT_EQ(ref.h, 5);
  for (int y = 0; y < 5; ++y) {
    for (int x = 0; x < 6; ++x) {
      for (int i = 0; i < 6; ++i) {
        EXPECT_NEAR(ref.coeffs[(y * 6 + x) * 6 + i], im.coeffs.at(x, y, i),
                    0.5 * ref.scale[i] * kQuantSlack);
      }
      for (int c = 0; c < 3; ++c)
        EXPECT_EQ(ref.rgb[(y * 6 + x) * 3 + c], std::lround(im.rgb.at(x, y, c) * 255));
    }
  }
}

TEST(PtmFile, RoundTripAndViewerValue) {
  const PtmLrgbImage im = RandomPtm(4, 3, 8);
  std::string bytes;
  ASSERT_TRUE(SerializePtm(im, &bytes).ok());
  PtmLrgbImage back;
  ASSERT_TRUE(ParsePtm(bytes, "t.ptm", &back).ok());
  const std::vector<PtmCoeffQuant> q = PtmQuantisation(im);
  for (int i = 0; i < 6; ++i) {
    for (size_t p = 0; p < im.coeffs.plane_size(); ++p) {
      EXPECT_NEAR(back.coeffs.plane(i)[p], im.coeffs.plane(i)[p], 0.5f * q[i].scale * kQuantSlack);
    }
  }
  EXPECT_EQ(back.rgb.data(), im.rgb.data());
  // Under the light (0, 0, 1) only a5 remains: RGB/255 * a5/255.
  EXPECT_NEAR(EvalPtmPixel(back, 1, 2, 1, Eigen::Vector3d::UnitZ()),
              back.rgb.at(1, 2, 1) * back.coeffs.at(1, 2, 5) / 255.0, 1e-6);
}

TEST(PtmFile, ReadsInterleavedPtm11) {
  std::string bytes = "PTM_1.1\nPTM_FORMAT_LRGB\n2\n1\n1 1 1 1 1 1\n0 0 0 0 0 0\n";
  const unsigned char px[18] = {1, 2, 3, 4, 5, 6, 10, 20, 30, 7, 8, 9, 10, 11, 12, 40, 50, 60};
  bytes += std::string(reinterpret_cast<const char*>(px), 18);
  PtmLrgbImage im;
  ASSERT_TRUE(ParsePtm(bytes, "t.ptm", &im).ok());
  EXPECT_EQ(im.coeffs.at(1, 0, 0), 7.0f);
  EXPECT_NEAR(im.rgb.at(1, 0, 2), 60 / 255.0f, 1e-7);
}

TEST(PtmFile, MalformedHeadersGiveOneLine) {
  const std::string head = "PTM_1.2\nPTM_FORMAT_LRGB\n";
  EXPECT_NE(ParseError("").find("not a PTM"), std::string::npos);
  EXPECT_NE(ParseError("#HSH1.2\n").find("not a PTM"), std::string::npos);
  EXPECT_NE(ParseError("PTM_1.2\nPTM_FORMAT_RGB\n").find("not supported"), std::string::npos);
  EXPECT_NE(ParseError(head + "1\n").find("truncated header"), std::string::npos);
  EXPECT_NE(ParseError(head + "0\n1\n1 1 1 1 1 1\n0 0 0 0 0 0\n").find("width and height"),
            std::string::npos);
  EXPECT_NE(ParseError(head + "1\n1\n1 1 x 1 1 1\n0 0 0 0 0 0\n").find("scale 2"),
            std::string::npos);
  EXPECT_NE(ParseError(head + "1\n1\n1 1 1 1 1 1\n0 0 0 0 0 300\n").find("bias 5"),
            std::string::npos);
  EXPECT_NE(ParseError(head + "1\n1\n1 1 1 1 1 1\n0 0 0 0 0 0 7\n").find("extra fields"),
            std::string::npos);
  EXPECT_NE(
      ParseError(head + "30000\n30000\n1 1 1 1 1 1\n0 0 0 0 0 0\nxyz").find("truncated pixel"),
      std::string::npos);
}

TEST(PtmFile, EveryTruncationFailsCleanly) {
  std::string bytes;
  ASSERT_TRUE(SerializePtm(RandomPtm(2, 2, 4), &bytes).ok());
  for (size_t n = 0; n < bytes.size(); ++n) {
    PtmLrgbImage im;
    EXPECT_FALSE(ParsePtm(bytes.substr(0, n), "t.ptm", &im).ok()) << n;
  }
}

}  // namespace
}  // namespace pif
