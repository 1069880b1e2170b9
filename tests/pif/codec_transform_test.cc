// The codec's orthonormal colour rotation (KLT) and its whitening by the test lights' Gram matrix,
// with the real SH basis on a hemisphere of lights (where SH is not orthonormal).
#include <gtest/gtest.h>

#include <cmath>

#include "pif/codec.h"
#include "pif/sh.h"
#include "tests/pif/codec_test_util.h"

namespace pif {
namespace {

using testing::SmoothMaps;

// n directions on the upper hemisphere, polar angle <= 80 degrees (a capture dome).
std::vector<Eigen::Vector3d> Dome(int n) {
  std::vector<Eigen::Vector3d> dirs;
  const double z_min = std::cos(80.0 * M_PI / 180.0);
  for (int i = 0; i < n; ++i) {
    const double z = 1.0 - (1.0 - z_min) * (i + 0.5) / n, r = std::sqrt(1 - z * z);
    dirs.emplace_back(r * std::cos(2.39996323 * i), r * std::sin(2.39996323 * i), z);
  }
  return dirs;
}

TEST(CodecTransform, KltMatrixIsOrthonormalAndInvertible) {
  constexpr double kFloatTol = 1e-5;  // float32 rotation of values of order 1
  ShMaps maps = SmoothMaps(20, 12, 3, 1, 51);
  const std::vector<float> m = KltColourMatrix(maps, nullptr);
  ASSERT_EQ(m.size(), 9u);
  for (int a = 0; a < 3; ++a)
    for (int b = 0; b < 3; ++b) {
      double dot = 0;
      for (int k = 0; k < 3; ++k) dot += double(m[a * 3 + k]) * m[b * 3 + k];
      EXPECT_NEAR(dot, a == b ? 1.0 : 0.0, kFloatTol);
    }
  const ShMaps original = maps;
  ApplyColourMatrix(m, false, &maps, 2);
  ApplyColourMatrix(m, true, &maps, 2);
  for (size_t i = 0; i < maps.coeffs.data().size(); ++i)
    EXPECT_NEAR(maps.coeffs.data()[i], original.coeffs.data()[i], kFloatTol);
}

TEST(CodecTransform, WhiteningMakesTheGramIdentity) {
  constexpr double kGramTol = 1e-4;  // float32 decode matrix
  const Eigen::MatrixXd b = ShBasisMatrix(3, Dome(200));
  const Eigen::MatrixXd gram = RelitGram(&b, 16);
  std::vector<float> decode;
  Eigen::MatrixXd encode;
  WhiteningMatrices(gram, 1e-6, &decode, &encode);
  const Eigen::MatrixXd d =
      Eigen::Map<const Eigen::Matrix<float, -1, -1, Eigen::RowMajor>>(decode.data(), 16, 16)
          .cast<double>();
  EXPECT_LT((d.transpose() * gram * d - Eigen::MatrixXd::Identity(16, 16)).cwiseAbs().maxCoeff(),
            kGramTol);
  EXPECT_LT((d * encode - Eigen::MatrixXd::Identity(16, 16)).cwiseAbs().maxCoeff(), 1e-9);
}

TEST(CodecTransform, HemisphereRoundTripReachesTheTarget) {
  const ShMaps maps = SmoothMaps(33, 17, 3, 2, 52);
  const Eigen::MatrixXd basis = ShBasisMatrix(2, Dome(120));
  for (bool whiten : {false, true}) {
    CodecOptions opt;
    opt.target_psnr_db = 42;
    opt.whiten = whiten;
    CodecReport rep;
    const QuantisedMaps q = EncodeShMaps(maps, opt, &basis, nullptr, {}, &rep);
    EXPECT_EQ(q.coeff_matrix.empty(), !whiten);
    EXPECT_EQ(q.colour_matrix.size(), 9u);
    EXPECT_TRUE(rep.target_reached);
    const double mse = RelitMse(maps, DecodeShMaps(q, nullptr, 2), RelitGram(&basis, 9), nullptr);
    EXPECT_NEAR(10 * std::log10(rep.peak * rep.peak / mse), rep.psnr_db, 1e-6);
    EXPECT_GE(rep.psnr_db, 42.0);
  }
}

TEST(CodecTransform, WhiteningAndKltDoNotCostBitsOnAHemisphere) {
  constexpr double kTieTol = 1.03;  // equal-PSNR rates from a bisection; allow 3%
  const ShMaps maps = SmoothMaps(48, 32, 3, 2, 53);
  const Eigen::MatrixXd basis = ShBasisMatrix(2, Dome(120));
  auto bits = [&](bool whiten, ColourTransform colour) {
    CodecOptions opt;
    opt.target_psnr_db = 40;
    opt.whiten = whiten, opt.colour_transform = colour;
    return EntropyBits(EncodeShMaps(maps, opt, &basis, nullptr, {}, nullptr));
  };
  const double plain = bits(false, ColourTransform::kNone);
  const double klt = bits(false, ColourTransform::kKlt);
  const double both = bits(true, ColourTransform::kKlt);
  EXPECT_LE(klt, plain * kTieTol);
  EXPECT_LE(both, klt * kTieTol);
  RecordProperty("bits", std::to_string(plain) + " plain, " + std::to_string(klt) + " klt, " +
                             std::to_string(both) + " klt+whiten");
}

}  // namespace
}  // namespace pif
