// The claim behind the default step rule: for an orthonormal basis, one common quantisation step
// for every map is MSE-optimal at a given rate, against per-map alternatives (range- or std-scaled
// steps as in JPEG'd RTI planes, and random per-map perturbations of the common step).
#include <gtest/gtest.h>

#include <cmath>

#include "pif/codec.h"
#include "pif/codec_rate.h"
#include "tests/pif/codec_test_util.h"

namespace pif {
namespace {

using testing::OrthonormalBasis;
using testing::SmoothMaps;

// Relit MSE at the rate `bits` (zeroth-order entropy) of steps s * weights, s found by bisection.
double MseAtRate(const ShMaps& maps, const BlockMaps<float>& dct, const Eigen::MatrixXd& gram,
                 const std::vector<double>& weights, double bits) {
  auto quantise = [&](double log_s) {
    std::vector<float> steps(weights.size());
    for (size_t p = 0; p < steps.size(); ++p) steps[p] = float(std::exp(log_s) * weights[p]);
    return QuantiseMaps(dct, steps, 0.5, 2);
  };
  double lo = std::log(1e-6), hi = std::log(1.0);
  for (int i = 0; i < 30; ++i) {
    const double mid = 0.5 * (lo + hi);
    (EntropyBits(quantise(mid)) > bits ? lo : hi) = mid;  // bits fall as the step grows
  }
  return RelitMse(maps, DecodeShMaps(quantise(hi), nullptr, 2), gram, nullptr);
}

// Per-map weights proportional to each map's standard deviation or range.
std::vector<double> SpreadWeights(const ShMaps& maps, bool range) {
  std::vector<double> w(maps.coeffs.planes());
  for (int p = 0; p < maps.coeffs.planes(); ++p) {
    const float* m = maps.coeffs.plane(p);
    const size_t n = maps.coeffs.plane_size();
    double lo = m[0], hi = m[0], s = 0, s2 = 0;
    for (size_t i = 0; i < n; ++i)
      lo = std::min(lo, double(m[i])), hi = std::max(hi, double(m[i])), s += m[i],
      s2 += double(m[i]) * m[i];
    w[p] = range ? hi - lo : std::sqrt(s2 / n - (s / n) * (s / n));
  }
  return w;
}

TEST(CodecRate, CommonStepIsMseOptimalForAnOrthonormalBasis) {
  constexpr double kRateTieTol = 1.005;  // rates matched by bisection to ~0.01%; allow 0.5% MSE
  const ShMaps maps = SmoothMaps(64, 64, 1, 3, 21, 0.004);
  const Eigen::MatrixXd basis = OrthonormalBasis(40, maps.coeff_count(), 22);
  const Eigen::MatrixXd gram = RelitGram(&basis, maps.coeff_count());
  const BlockMaps<float> dct = TransformMaps(maps, nullptr, 2);
  const int n = maps.coeffs.planes();
  for (double bits_per_coef : {0.5, 1.5, 3.0}) {
    const double bits = bits_per_coef * 64 * 64 * n;
    const double common = MseAtRate(maps, dct, gram, std::vector<double>(n, 1.0), bits);
    const double by_range = MseAtRate(maps, dct, gram, SpreadWeights(maps, true), bits);
    const double by_std = MseAtRate(maps, dct, gram, SpreadWeights(maps, false), bits);
    EXPECT_LT(common, by_range) << bits_per_coef << " bits/coef";
    EXPECT_LT(common, by_std) << bits_per_coef << " bits/coef";
    Rng rng(23);
    for (int trial = 0; trial < 6; ++trial) {
      std::vector<double> w(n);
      for (double& x : w) x = std::exp(rng.Normal(0, 0.3));  // per-map steps within ~x1.35
      EXPECT_LE(common, MseAtRate(maps, dct, gram, w, bits) * kRateTieTol)
          << bits_per_coef << " bits/coef, trial " << trial;
    }
    RecordProperty("bits_per_coef_" + std::to_string(bits_per_coef),
                   std::to_string(common) + " common, " + std::to_string(by_range) + " range, " +
                       std::to_string(by_std) + " std");
  }
}

// The rate model's histogram against the per-value sum it stands for (the slow reference): bins of
// 1/32 octave move a value's log2 by at most 1/32, and a value near half a step may fall on the
// other side of the cut, so the two agree to about 2 %.
TEST(CodecRateModel, HistogramProxyMatchesThePerValueSum) {
  const ShMaps maps = testing::SmoothMaps(40, 24, 3, 2, 71);
  const BlockMaps<float> dct = TransformMaps(maps, nullptr, 2);
  std::vector<double> weights(dct.map_count());
  for (size_t p = 0; p < weights.size(); ++p) weights[p] = 0.5 + 0.1 * p;
  const MagnitudeHistogram histogram(dct, weights, 2);
  for (double step : {1e-4, 1e-3, 1e-2, 1e-1}) {
    double direct = 0;
    for (int p = 0; p < dct.map_count(); ++p)
      for (float x : dct.maps[p]) {
        const double a = std::abs(x) / (step * weights[p]);
        if (a >= 0.5) direct += 2.0 + std::log2(a + 0.5);
      }
    EXPECT_NEAR(histogram.RateProxy(step), direct, 0.02 * direct + 1.0) << step;
  }
}

}  // namespace
}  // namespace pif
