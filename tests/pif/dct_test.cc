#include "pif/dct.h"

#include <gtest/gtest.h>

#include <set>

#include "pif/util/random.h"

namespace pif {
namespace {

constexpr double kFastTol = 2e-5;  // float32 separable kernel vs double sum, values of order 1

TEST(Dct, FastForwardMatchesReference) {
  Rng rng(1);
  for (int trial = 0; trial < 50; ++trial) {
    float in[64], out[64];
    double in_d[64], ref[64];
    for (int i = 0; i < 64; ++i) in_d[i] = in[i] = static_cast<float>(rng.Uniform(-1, 1));
    ForwardDct8x8(in, out);
    ForwardDct8x8Reference(in_d, ref);
    for (int i = 0; i < 64; ++i) EXPECT_NEAR(out[i], ref[i], kFastTol) << i;
  }
}

TEST(Dct, FastInverseMatchesReference) {
  Rng rng(2);
  for (int trial = 0; trial < 50; ++trial) {
    float in[64], out[64];
    double in_d[64], ref[64];
    for (int i = 0; i < 64; ++i) in_d[i] = in[i] = static_cast<float>(rng.Normal(0, 2));
    InverseDct8x8(in, out);
    InverseDct8x8Reference(in_d, ref);
    for (int i = 0; i < 64; ++i) EXPECT_NEAR(out[i], ref[i], 2 * kFastTol) << i;
  }
}

TEST(Dct, RoundTripAndParseval) {
  Rng rng(3);
  float in[64], coef[64], back[64];
  double e_in = 0, e_coef = 0;
  for (float& x : in) x = static_cast<float>(rng.Uniform(-3, 3)), e_in += x * x;
  ForwardDct8x8(in, coef);
  for (float c : coef) e_coef += c * c;
  InverseDct8x8(coef, back);
  for (int i = 0; i < 64; ++i) EXPECT_NEAR(back[i], in[i], 1e-5);
  EXPECT_NEAR(e_coef, e_in, 1e-5 * e_in);  // orthonormal: energy is preserved
}

TEST(Dct, ConstantBlockHasOnlyDc) {
  float in[64], coef[64];
  std::fill(in, in + 64, 0.5f);
  ForwardDct8x8(in, coef);
  EXPECT_NEAR(coef[0], 4.0, 1e-6);  // 8 * mean for the orthonormal 2-D DCT
  for (int i = 1; i < 64; ++i) EXPECT_NEAR(coef[i], 0.0, 1e-6);
}

TEST(Dct, ZigZagIsJpegOrder) {
  const auto& zz = ZigZagOrder();
  const int jpeg_start[] = {0, 1, 8, 16, 9, 2, 3, 10, 17, 24, 32, 25, 18, 11, 4, 5};
  for (int i = 0; i < 16; ++i) EXPECT_EQ(zz[i], jpeg_start[i]) << i;
  EXPECT_EQ(zz[63], 63);
  EXPECT_EQ(std::set<int>(zz.begin(), zz.end()).size(), 64u);  // a permutation
}

}  // namespace
}  // namespace pif
