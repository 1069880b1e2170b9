#pragma once
// The rate model of the codec's byte target (internal to pif_core): a histogram of the DCT
// magnitudes, from which a rate proxy at any step costs the histogram's bins, not the values.

#include <vector>

#include "pif/codec.h"

namespace pif {

// The DCT magnitudes in units of each map's step weight (x / w_p: quantising x with step s w_p is
// quantising x / w_p with step s), as a histogram in log2 with kBinsPerOctave bins per octave.
struct MagnitudeHistogram {
  static constexpr int kBinsPerOctave = 32, kMinLog2 = -60, kMaxLog2 = 40;
  std::vector<double> counts =
      std::vector<double>((kMaxLog2 - kMinLog2) * kBinsPerOctave, 0.0);  // per bin
  double zeros = 0;                                                      // exact zeros

  // One pass over the values (threads over maps); weights: one per map.
  MagnitudeHistogram(const BlockMaps<float>& dct, const std::vector<double>& weights, int threads);

  // Rate proxy of quantising with `step` (bits, up to a scale): a value quantised to 0 costs
  // nothing (zero runs compress away), one above half a step about 2 + log2 of its size in steps.
  double RateProxy(double step) const;
};

}  // namespace pif
