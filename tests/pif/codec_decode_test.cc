// The fast decoder (DecodeShMaps, pif/codec_decode.cc) against its reference on random quantised
// maps: masks, sizes that are not multiples of 8, colour and coefficient matrices, lmax 0..4.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "pif/codec.h"
#include "pif/util/random.h"
#include "tests/pif/codec_test_util.h"

namespace pif {
namespace {

// Float sums of up to channels * K products in another order (the matrices are applied before
// the inverse DCT, not after): a few hundred float roundings of the largest term, relative to the
// largest decoded magnitude of the set.
constexpr double kFastRelTol = 2e-5;

// Random sparse quantised maps (about 1 in 8 values nonzero, most of them small), with random
// steps, an orthonormal colour matrix and a random coefficient matrix when asked.
QuantisedMaps RandomQuantised(int w, int h, int channels, int lmax, bool matrices, uint64_t seed) {
  Rng rng(seed);
  QuantisedMaps q;
  q.width = w, q.height = h, q.channels = channels, q.lmax = lmax;
  q.coded_blocks.assign(q.block_count(), 1);
  for (uint8_t& c : q.coded_blocks) c = rng.Uniform(0, 1) < 0.8;
  for (int p = 0; p < q.map_count(); ++p) {
    q.steps.push_back(static_cast<float>(rng.Uniform(0.01, 0.1)));
    std::vector<int32_t> map(static_cast<size_t>(q.block_count()) * 64, 0);
    for (size_t i = 0; i < map.size(); ++i)
      if (q.coded_blocks[i / 64] && rng.Uniform(0, 1) < 0.12)
        map[i] = static_cast<int32_t>(std::lround(rng.Normal(0, i % 64 == 0 ? 200 : 6)));
    q.maps.push_back(map);
  }
  if (matrices) {
    const int k = ShCount(lmax);
    const Eigen::MatrixXd m = testing::OrthonormalBasis(channels, channels, seed + 1);
    for (int r = 0; r < channels; ++r)
      for (int c = 0; c < channels; ++c) q.colour_matrix.push_back(static_cast<float>(m(r, c)));
    for (int i = 0; i < k * k; ++i) q.coeff_matrix.push_back(static_cast<float>(rng.Normal(0, 1)));
  }
  return q;
}

// Largest |a - b| over the largest |b|.
double RelativeError(const ShMaps& a, const ShMaps& b) {
  double diff = 0, scale = 1e-30;
  for (size_t i = 0; i < a.coeffs.data().size(); ++i) {
    diff = std::max(diff, double(std::abs(a.coeffs.data()[i] - b.coeffs.data()[i])));
    scale = std::max(scale, double(std::abs(b.coeffs.data()[i])));
  }
  return diff / scale;
}

TEST(CodecDecode, FastMatchesTheReference) {
  uint64_t seed = 100;
  for (int lmax = 0; lmax <= 4; ++lmax)
    for (auto [w, h] : {std::pair{1, 1}, {13, 9}, {24, 16}, {37, 21}})
      for (int channels : {1, 3})
        for (bool matrices : {false, true})
          for (bool masked : {false, true}) {
            const QuantisedMaps q = RandomQuantised(w, h, channels, lmax, matrices, ++seed);
            PixelMask mask(static_cast<size_t>(w) * h);
            Rng rng(seed);
            for (uint8_t& m : mask) m = rng.Uniform(0, 1) < 0.7;
            const PixelMask* mp = masked ? &mask : nullptr;
            const ShMaps fast = DecodeShMaps(q, mp, 2);
            const ShMaps ref = DecodeShMapsReference(q, mp, 1);
            ASSERT_EQ(fast.coeffs.planes(), ref.coeffs.planes());
            EXPECT_LT(RelativeError(fast, ref), kFastRelTol)
                << w << "x" << h << " c" << channels << " lmax " << lmax << " m" << matrices;
            for (int p = 0; masked && p < fast.coeffs.planes(); ++p)
              for (size_t i = 0; i < mask.size(); ++i) {
                if (!mask[i]) {
                  ASSERT_EQ(fast.coeffs.plane(p)[i], 0.0f);
                }
              }
          }
}

TEST(CodecDecode, EncodedMapsDecodeAsTheReference) {
  const ShMaps maps = testing::SmoothMaps(45, 29, 3, 4, 21);
  const Eigen::MatrixXd basis = testing::OrthonormalBasis(60, maps.coeff_count(), 22);
  CodecOptions opt;  // KLT colour rotation and whitening: both matrices present
  opt.quality = 70;
  const QuantisedMaps q = EncodeShMaps(maps, opt, &basis, nullptr, {}, nullptr);
  ASSERT_FALSE(q.colour_matrix.empty());
  ASSERT_FALSE(q.coeff_matrix.empty());
  EXPECT_LT(RelativeError(DecodeShMaps(q, nullptr, 2), DecodeShMapsReference(q, nullptr, 2)),
            kFastRelTol);
}

TEST(CodecDecode, BadMatrixSizesThrow) {
  QuantisedMaps q = RandomQuantised(8, 8, 3, 1, true, 5);
  q.coeff_matrix.pop_back();
  EXPECT_THROW(DecodeShMaps(q, nullptr, 1), std::invalid_argument);
  q = RandomQuantised(8, 8, 3, 1, true, 5);
  q.colour_matrix.pop_back();
  EXPECT_THROW(DecodeShMaps(q, nullptr, 1), std::invalid_argument);
  PixelMask small(10, 1);
  EXPECT_THROW(DecodeShMaps(RandomQuantised(8, 8, 1, 0, false, 6), &small, 1),
               std::invalid_argument);
}

}  // namespace
}  // namespace pif
