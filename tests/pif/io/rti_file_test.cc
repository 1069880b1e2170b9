#include "pif/io/rti_file.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <sstream>

#include "pif/util/random.h"

namespace pif {
namespace {

constexpr double kBasisTol = 1e-12;    // closed forms in double
constexpr double kOrthoTol = 2e-3;     // hemisphere quadrature with 40000 equal-area points
constexpr float kQuantSlack = 1.001f;  // half a byte step, plus float rounding

// Reference HSH terms written from the published angle form (Gautron et al. 2004, as listed in
// CHI hshfitter and RTIViewer getHSH), taking θ and φ instead of a direction.
std::vector<double> ReferenceHsh(double theta, double phi) {
  const double pi = M_PI, c = std::cos(theta), t = c - c * c, s = std::sqrt(t);
  return {1 / std::sqrt(2 * pi),
          std::sqrt(6 / pi) * std::cos(phi) * s,
          std::sqrt(3 / (2 * pi)) * (-1 + 2 * c),
          std::sqrt(6 / pi) * s * std::sin(phi),
          std::sqrt(30 / pi) * std::cos(2 * phi) * (-c + c * c),
          std::sqrt(30 / pi) * std::cos(phi) * (-1 + 2 * c) * s,
          std::sqrt(5 / (2 * pi)) * (1 - 6 * c + 6 * c * c),
          std::sqrt(30 / pi) * (-1 + 2 * c) * s * std::sin(phi),
          std::sqrt(30 / pi) * (-c + c * c) * std::sin(2 * phi),
          2 * std::sqrt(35 / pi) * std::cos(3 * phi) * std::pow(t, 1.5),
          std::sqrt(210 / pi) * std::cos(2 * phi) * (-1 + 2 * c) * (-c + c * c),
          2 * std::sqrt(21 / pi) * std::cos(phi) * s * (1 - 5 * c + 5 * c * c),
          std::sqrt(7 / (2 * pi)) * (-1 + 12 * c - 30 * c * c + 20 * c * c * c),
          2 * std::sqrt(21 / pi) * s * (1 - 5 * c + 5 * c * c) * std::sin(phi),
          std::sqrt(210 / pi) * (-1 + 2 * c) * (-c + c * c) * std::sin(2 * phi),
          2 * std::sqrt(35 / pi) * std::pow(t, 1.5) * std::sin(3 * phi)};
}

// Reference decoder written from the published layout (docs/formats.md), independent of
// ParseRti: text lines, float32 LE scale[T] and bias[T], rows bottom to top, R[T] G[T] B[T].
struct ReferenceRti {
  int w = 0, h = 0, terms = 0;
  std::vector<float> values;  // (y * w + x) * 3 * terms + c * terms + k, y = 0 at the top
};
ReferenceRti ReferenceDecode(const std::string& bytes) {
  ReferenceRti r;
  std::istringstream in(bytes);
  std::string line;
  while (in.peek() == '#') std::getline(in, line);
  int type = 0, channels = 0, basis = 0, elem = 0;
  in >> type >> r.w >> r.h >> channels >> r.terms >> basis >> elem;
  in.get();  // the '\n' after the element size
  EXPECT_EQ(type, 3);
  EXPECT_EQ(channels, 3);
  EXPECT_EQ(elem, 1);
  const size_t start = static_cast<size_t>(in.tellg());
  std::vector<float> scale(r.terms), bias(r.terms);
  std::memcpy(scale.data(), bytes.data() + start, 4 * r.terms);  // little-endian host
  std::memcpy(bias.data(), bytes.data() + start + 4 * r.terms, 4 * r.terms);
  const unsigned char* px =
      reinterpret_cast<const unsigned char*>(bytes.data()) + start + 8 * r.terms;
  r.values.resize(static_cast<size_t>(r.w) * r.h * 3 * r.terms);
  for (int row = 0; row < r.h; ++row) {
    for (int i = 0; i < r.w * 3 * r.terms; ++i) {
      const int k = i % r.terms;
      r.values[(r.h - 1 - row) * r.w * 3 * r.terms + i] =
          px[row * r.w * 3 * r.terms + i] / 255.0f * scale[k] + bias[k];
    }
  }
  return r;
}

RtiHshImage RandomImage(int w, int h, int terms, uint64_t seed) {
  Rng rng(seed);
  RtiHshImage im;
  im.terms = terms;
  im.coeffs = PlanarImage(w, h, 3 * terms);
  for (float& v : im.coeffs.data()) v = static_cast<float>(rng.Uniform(-1.5, 2.0));
  im.comments = {"pif-export test"};
  return im;
}

std::string ParseError(const std::string& bytes) {
  RtiHshImage im;
  const Status s = ParseRti(bytes, "t.rti", &im);
  EXPECT_FALSE(s.ok());
  EXPECT_EQ(s.code(), StatusCode::kInvalidInput);
  EXPECT_EQ(s.message().find('\n'), std::string::npos) << "one line";
  return s.message();
}

TEST(RtiFile, HshMatchesAngleFormOfTheReference) {
  Rng rng(7);
  for (int i = 0; i < 200; ++i) {
    const double theta = rng.Uniform(0.0, M_PI / 2), phi = rng.Uniform(-M_PI, M_PI);
    const Eigen::Vector3d d(std::sin(theta) * std::cos(phi), std::sin(theta) * std::sin(phi),
                            std::cos(theta));
    double got[16];
    EvalHsh(16, d, got);
    const std::vector<double> want = ReferenceHsh(theta, phi);
    for (int k = 0; k < 16; ++k) EXPECT_NEAR(got[k], want[k], kBasisTol) << "term " << k;
  }
}

TEST(RtiFile, HshIsOrthonormalOnTheUpperHemisphere) {
  const int n = 40000;  // equal-area Fibonacci points over z in [0, 1]
  Eigen::MatrixXd gram = Eigen::MatrixXd::Zero(16, 16);
  for (int i = 0; i < n; ++i) {
    const double z = 1.0 - (i + 0.5) / n, r = std::sqrt(1 - z * z), phi = i * 2.399963229728653;
    double h[16];
    EvalHsh(16, Eigen::Vector3d(r * std::cos(phi), r * std::sin(phi), z), h);
    const Eigen::Map<Eigen::VectorXd> v(h, 16);
    gram += v * v.transpose() * (2 * M_PI / n);
  }
  EXPECT_LT((gram - Eigen::MatrixXd::Identity(16, 16)).cwiseAbs().maxCoeff(), kOrthoTol);
}

TEST(RtiFile, WriterBytesMatchHandComputedFixture) {
  RtiHshImage im;
  im.terms = 4;
  im.coeffs = PlanarImage(1, 2, 12);
  const float top[12] = {0, 1, -1, 0.5f, 0.5f, 0, 0, 0.5f, 1, 0.5f, 1, 0.5f};
  const float bottom[12] = {1, 0, 1, 0.5f, 0, 0, 0, 0.5f, 0, 1, -1, 0.5f};
  for (int p = 0; p < 12; ++p) im.coeffs.at(0, 0, p) = top[p], im.coeffs.at(0, 1, p) = bottom[p];
  std::string bytes;
  // scale = max - min per term over pixels and channels: 1, 1, 2, 1 (constant); bias = min.
  const unsigned char f[] = {0,    0, 0x80, 0x3F, 0,    0,    0x80, 0x3F, 0, 0,   0,
                             0x40, 0, 0,    0x80, 0x3F, 0,    0,    0,    0, 0,   0,
                             0,    0, 0,    0,    0x80, 0xBF, 0,    0,    0, 0x3F};
  // Bottom row first; per pixel R[4] G[4] B[4]; byte = round((v - bias) / scale * 255).
  const unsigned char px[] = {255, 0,   255, 0, 0,   0, 128, 0, 0,   255, 0,   0,
                              0,   255, 0,   0, 128, 0, 128, 0, 255, 128, 255, 0};
  const std::string want = "#HSH1.2\n#pif-export test\n3\n1 2 3\n4 2 1\n" +
                           std::string(reinterpret_cast<const char*>(f), sizeof(f)) +
                           std::string(reinterpret_cast<const char*>(px), sizeof(px));
  im.comments = {"pif-export test"};
  ASSERT_TRUE(SerializeRti(im, &bytes).ok());
  EXPECT_EQ(bytes, want);
}

TEST(RtiFile, ReferenceDecoderReadsTheWriter) {
  for (int terms : {9, 16}) {
    const RtiHshImage im = RandomImage(5, 4, terms, 11 + terms);
    std::string bytes;
    ASSERT_TRUE(SerializeRti(im, &bytes).ok());
    const ReferenceRti ref = ReferenceDecode(bytes);
    ASSERT_EQ(ref.w, 5);
    ASSERT_EQ(ref.h, 4);
    ASSERT_EQ(ref.terms, terms);
    const std::vector<RtiTermQuant> q = RtiQuantisation(im);
    for (int y = 0; y < 4; ++y) {
      for (int x = 0; x < 5; ++x) {
        for (int p = 0; p < 3 * terms; ++p) {
          const float step = q[p % terms].scale / 255.0f;
          EXPECT_NEAR(ref.values[(y * 5 + x) * 3 * terms + p], im.coeffs.at(x, y, p),
                      0.5f * step * kQuantSlack);
        }
      }
    }
  }
}

TEST(RtiFile, RoundTripKeepsCoefficientsToHalfAStepAndComments) {
  const RtiHshImage im = RandomImage(7, 3, 9, 5);
  std::string bytes;
  ASSERT_TRUE(SerializeRti(im, &bytes).ok());
  RtiHshImage back;
  ASSERT_TRUE(ParseRti(bytes, "t.rti", &back).ok());
  ASSERT_EQ(back.terms, 9);
  ASSERT_EQ(back.comments, im.comments);
  const std::vector<RtiTermQuant> q = RtiQuantisation(im);
  for (int p = 0; p < 27; ++p) {
    for (size_t i = 0; i < im.coeffs.plane_size(); ++i) {
      EXPECT_NEAR(back.coeffs.plane(p)[i], im.coeffs.plane(p)[i],
                  0.5f * q[p % 9].scale / 255 * kQuantSlack);
    }
  }
}

TEST(RtiFile, MalformedHeadersGiveOneLine) {
  EXPECT_NE(ParseError("").find("not an .rti"), std::string::npos);
  EXPECT_NE(ParseError("PTM_1.2\n").find("not an .rti"), std::string::npos);
  EXPECT_NE(ParseError("#HSH1.2\n2\n1 1 3\n9 2 1\n").find("RTI type 2"), std::string::npos);
  EXPECT_NE(ParseError("#HSH1.2\nx\n").find("RTI type"), std::string::npos);
  EXPECT_NE(ParseError("#HSH1.2\n3\n1 1\n").find("width height"), std::string::npos);
  EXPECT_NE(ParseError("#HSH1.2\n3\n1 1 4\n9 2 1\n").find("channels"), std::string::npos);
  EXPECT_NE(ParseError("#HSH1.2\n3\n0 1 3\n9 2 1\n").find("width height"), std::string::npos);
  // 19 digits pass int64's range (a fuzzer's find: signed overflow before the range check).
  EXPECT_NE(ParseError("#HSH1.2\n3\n9999999299999999999 1 3\n9 2 1\n").find("width height"),
            std::string::npos);
  EXPECT_NE(ParseError("#HSH1.2\n3\n-9999999999999999999 1 3\n9 2 1\n").find("width height"),
            std::string::npos);
  EXPECT_NE(ParseError("#HSH1.2\n3\n1 1 3\n7 2 1\n").find("basis terms"), std::string::npos);
  EXPECT_NE(ParseError("#HSH1.2\n3\n1 1 3\n9 2 4\n").find("element size"), std::string::npos);
  EXPECT_NE(ParseError("#HSH1.2\n3\n1 1 3\n9 2 1\nab").find("scale/bias"), std::string::npos);
  // A huge size announced by a tiny file: refused before any allocation.
  EXPECT_NE(
      ParseError("#HSH1.2\n3\n1000000 1000 3\n4 2 1\n" + std::string(32, '\0')).find("truncated"),
      std::string::npos);
  std::string nan_scale = "#HSH1.2\n3\n1 1 3\n4 2 1\n" + std::string(32, '\0');
  nan_scale.replace(nan_scale.size() - 32, 4, "\x00\x00\xC0\x7F", 4);
  EXPECT_NE(ParseError(nan_scale + std::string(12, '\0')).find("not a finite number"),
            std::string::npos);
}

TEST(RtiFile, EveryTruncationFailsCleanly) {
  std::string bytes;
  ASSERT_TRUE(SerializeRti(RandomImage(2, 2, 4, 3), &bytes).ok());
  for (size_t n = 0; n < bytes.size(); ++n) {
    RtiHshImage im;
    EXPECT_FALSE(ParseRti(bytes.substr(0, n), "t.rti", &im).ok()) << n;
  }
}

TEST(RtiFile, CrlfHeaderIsAccepted) {
  std::string bytes;
  ASSERT_TRUE(SerializeRti(RandomImage(1, 1, 4, 9), &bytes).ok());
  std::string crlf;
  size_t binary = bytes.find("4 2 1\n") + 6;
  for (size_t i = 0; i < binary; ++i)
    crlf += bytes[i] == '\n' ? std::string("\r\n") : std::string(1, bytes[i]);
  RtiHshImage im;
  EXPECT_TRUE(ParseRti(crlf + bytes.substr(binary), "t.rti", &im).ok());
}

TEST(RtiFile, WriterRejectsBadImages) {
  RtiHshImage im = RandomImage(1, 1, 9, 1);
  std::string bytes;
  im.comments = {"two\nlines"};
  EXPECT_EQ(SerializeRti(im, &bytes).code(), StatusCode::kInvalidInput);
  im = RandomImage(1, 1, 9, 1);
  im.coeffs.at(0, 0, 3) = NAN;
  EXPECT_EQ(SerializeRti(im, &bytes).code(), StatusCode::kInvalidInput);
  im.terms = 8;
  EXPECT_EQ(SerializeRti(im, &bytes).code(), StatusCode::kInvalidInput);
}

}  // namespace
}  // namespace pif
