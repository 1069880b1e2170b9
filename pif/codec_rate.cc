#include "pif/codec_rate.h"

#include <algorithm>
#include <cmath>

#include "pif/util/parallel_for.h"

namespace pif {

MagnitudeHistogram::MagnitudeHistogram(const BlockMaps<float>& dct,
                                       const std::vector<double>& weights, int threads) {
  std::vector<std::vector<double>> per(dct.map_count(), std::vector<double>(counts.size(), 0));
  std::vector<double> z(dct.map_count(), 0);
  ParallelFor(dct.map_count(), threads, [&](int p) {
    const double log2_w = std::log2(weights[p]);
    for (float x : dct.maps[p]) {
      if (x == 0.0f) {
        ++z[p];
        continue;
      }
      const double b = (std::log2(std::abs(double(x))) - log2_w - kMinLog2) * kBinsPerOctave;
      per[p][std::clamp(static_cast<int>(b), 0, static_cast<int>(counts.size()) - 1)] += 1;
    }
  });
  for (size_t p = 0; p < per.size(); ++p) {
    zeros += z[p];
    for (size_t i = 0; i < counts.size(); ++i) counts[i] += per[p][i];
  }
}

double MagnitudeHistogram::RateProxy(double step) const {
  double bits = 0.0;
  for (size_t i = 0; i < counts.size(); ++i) {
    if (counts[i] == 0) continue;
    const double a = std::exp2((i + 0.5) / kBinsPerOctave + kMinLog2) / step;
    if (a >= 0.5) bits += counts[i] * (2.0 + std::log2(a + 0.5));
  }
  return bits;
}

}  // namespace pif
