#include "pif/codec.h"

#include <gtest/gtest.h>

#include <cmath>

#include "pif/dct.h"
#include "tests/pif/codec_test_util.h"

namespace pif {
namespace {

using testing::OrthonormalBasis;
using testing::SmoothMaps;

constexpr double kPsnrTol = 1e-6;  // reported PSNR is the exact decode, recomputed here in double

double Psnr(double peak, double mse) { return 10 * std::log10(peak * peak / mse); }

TEST(Codec, QualityRoundTripReportsTheExactPsnr) {
  const ShMaps maps = SmoothMaps(37, 21, 3, 2, 11);  // sizes not multiples of 8: edge blocks
  const Eigen::MatrixXd basis = OrthonormalBasis(40, maps.coeff_count(), 5);
  CodecOptions opt;
  opt.quality = 60;
  CodecReport rep;
  const QuantisedMaps q = EncodeShMaps(maps, opt, &basis, nullptr, {}, &rep);
  const ShMaps back = DecodeShMaps(q, nullptr, 2);
  const double mse = RelitMse(maps, back, RelitGram(&basis, maps.coeff_count()), nullptr);
  EXPECT_NEAR(rep.psnr_db, Psnr(rep.peak, mse), kPsnrTol);
  EXPECT_EQ(rep.mode, "quality");
  EXPECT_GT(rep.psnr_db, 30.0);  // quality 60 is a step of ~0.3% of the peak
}

TEST(Codec, HigherQualityGivesHigherPsnr) {
  const ShMaps maps = SmoothMaps(32, 24, 1, 3, 12);
  const Eigen::MatrixXd basis = OrthonormalBasis(30, maps.coeff_count(), 6);
  double last = 0;
  for (double quality : {20.0, 50.0, 80.0}) {
    CodecOptions opt;
    opt.quality = quality;
    CodecReport rep;
    EncodeShMaps(maps, opt, &basis, nullptr, {}, &rep);
    EXPECT_GT(rep.psnr_db, last + 3.0) << quality;  // 30 quality points = 5 halvings of the step
    last = rep.psnr_db;
  }
}

TEST(Codec, TargetPsnrIsReachedAndTight) {
  const ShMaps maps = SmoothMaps(40, 30, 3, 2, 13);
  const Eigen::MatrixXd basis = OrthonormalBasis(50, maps.coeff_count(), 7);
  for (double target : {35.0, 45.0, 55.0}) {
    CodecOptions opt;
    opt.target_psnr_db = target;
    CodecReport rep;
    const QuantisedMaps q = EncodeShMaps(maps, opt, &basis, nullptr, {}, &rep);
    EXPECT_TRUE(rep.target_reached);
    EXPECT_GE(rep.psnr_db, target);
    EXPECT_LT(rep.psnr_db, target + 1.5) << "rate control wastes bits";  // one step ~ 0.1 dB
    const double mse =
        RelitMse(maps, DecodeShMaps(q, nullptr, 1), RelitGram(&basis, maps.coeff_count()), nullptr);
    EXPECT_NEAR(Psnr(rep.peak, mse), rep.psnr_db, kPsnrTol);
  }
}

TEST(Codec, TargetBytesUsesTheSizeFunction) {
  const ShMaps maps = SmoothMaps(48, 40, 1, 2, 14);
  const Eigen::MatrixXd basis = OrthonormalBasis(30, maps.coeff_count(), 8);
  const SizeFunction entropy_bytes = [](const QuantisedMaps& q) {
    return static_cast<int64_t>(std::ceil(EntropyBits(q) / 8));
  };
  CodecOptions opt;
  opt.target_bytes = 2000;
  CodecReport rep;
  EncodeShMaps(maps, opt, &basis, nullptr, entropy_bytes, &rep);
  EXPECT_TRUE(rep.target_reached);
  EXPECT_LE(rep.bytes, 2000);
  EXPECT_GT(rep.bytes, 1900);  // the search lands within a few percent of the budget
}

TEST(Codec, EdgeBlocksOfOddSizesRoundTrip) {
  constexpr double kFineMse = 1e-8;  // step 2^-15 of the peak: error ~ step^2 / 12
  for (auto [w, h] : {std::pair{1, 1}, {9, 7}, {8, 8}, {17, 3}, {3, 17}}) {
    const ShMaps maps = SmoothMaps(w, h, 1, 1, 15 + w);
    CodecOptions opt;
    opt.quality = 100;
    opt.peak = 1.0;
    CodecReport rep;
    const QuantisedMaps q = EncodeShMaps(maps, opt, nullptr, nullptr, {}, &rep);
    EXPECT_EQ(q.block_count(), ((w + 7) / 8) * ((h + 7) / 8));
    const ShMaps back = DecodeShMaps(q, nullptr, 1);
    const Eigen::MatrixXd eye = Eigen::MatrixXd::Identity(maps.coeff_count(), maps.coeff_count());
    EXPECT_LT(RelitMse(maps, back, eye, nullptr), kFineMse) << w << "x" << h;
  }
}

TEST(Codec, MaskedPixelsCostNothingAndDecodeToZero) {
  const int w = 40, h = 24;
  ShMaps maps = SmoothMaps(w, h, 1, 2, 16);
  PixelMask mask(w * h, 0);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < 13; ++x) mask[y * w + x] = 1;  // columns 0..12: blocks 0 and 1 coded
  const Eigen::MatrixXd basis = OrthonormalBasis(30, maps.coeff_count(), 9);
  CodecOptions opt;
  opt.quality = 70;
  CodecReport rep;
  const QuantisedMaps q = EncodeShMaps(maps, opt, &basis, &mask, {}, &rep);
  for (int b = 0; b < q.block_count(); ++b) {
    EXPECT_EQ(q.coded_blocks[b], (b % q.blocks_x()) < 2 ? 1 : 0) << b;
    if (q.coded_blocks[b]) continue;
    for (const auto& map : q.maps)
      for (int i = 0; i < 64; ++i) EXPECT_EQ(map[b * 64 + i], 0);
  }
  // Garbage outside the mask changes nothing in the code.
  ShMaps noisy = maps;
  for (int p = 0; p < noisy.coeffs.planes(); ++p)
    for (int i = 0; i < w * h; ++i)
      if (!mask[i]) noisy.coeffs.plane(p)[i] = 1e6f * (i % 7);
  opt.peak = rep.peak;
  const QuantisedMaps q2 = EncodeShMaps(noisy, opt, &basis, &mask, {}, nullptr);
  EXPECT_EQ(q2.maps, q.maps);
  const ShMaps back = DecodeShMaps(q, &mask, 1);
  for (int i = 0; i < w * h; ++i)
    if (!mask[i]) {
      EXPECT_EQ(back.coeffs.plane(0)[i], 0.0f);
    }
  EXPECT_GT(rep.psnr_db, 35.0);
}

TEST(Codec, ParsevalOrthonormalBasisGivesCoefficientMse) {
  // For an orthonormal basis the relit MSE over lights equals the coefficient-space MSE.
  const ShMaps a = SmoothMaps(16, 16, 2, 2, 17);
  const ShMaps b = SmoothMaps(16, 16, 2, 2, 18);
  const Eigen::MatrixXd basis = OrthonormalBasis(60, a.coeff_count(), 10);
  double coef_sq = 0;
  for (size_t i = 0; i < a.coeffs.data().size(); ++i)
    coef_sq += std::pow(double(a.coeffs.data()[i]) - b.coeffs.data()[i], 2);
  const double coef_mse = coef_sq / (16 * 16 * 2);
  // Direct relighting: mean over lights of (B e)^2.
  double direct = 0;
  for (int c = 0; c < 2; ++c)
    for (int i = 0; i < 256; ++i) {
      Eigen::VectorXd e(a.coeff_count());
      for (int k = 0; k < a.coeff_count(); ++k) e[k] = double(a.map(c, k)[i]) - b.map(c, k)[i];
      direct += (basis * e).squaredNorm() / basis.rows();
    }
  direct /= 256 * 2;
  const double via_gram = RelitMse(a, b, RelitGram(&basis, a.coeff_count()), nullptr);
  EXPECT_NEAR(via_gram, direct, 1e-9 * direct);
  EXPECT_NEAR(via_gram, coef_mse, 1e-9 * coef_mse);
}

TEST(Codec, BadOptionsNameTheRule) {
  std::string why;
  CodecOptions opt;
  opt.quality = 0;
  EXPECT_FALSE(opt.Check(&why));
  EXPECT_NE(why.find("quality"), std::string::npos);
  opt = {};
  opt.target_bytes = 10, opt.target_psnr_db = 40;
  EXPECT_FALSE(opt.Check(&why));
  EXPECT_NE(why.find("exclusive"), std::string::npos);
  const ShMaps maps = SmoothMaps(8, 8, 1, 1, 1);
  EXPECT_THROW(EncodeShMaps(maps, {}, nullptr, nullptr, {}, nullptr), std::invalid_argument);
}

}  // namespace
}  // namespace pif
