#pragma once
// The SH fit on hard light sets, for `pif bench all`: hemisphere-only lights, a clustered handheld
// path, saturated samples, a shadow edge, near-degenerate lights. Each case fits one known
// function of the light direction with the product's fitter (ShFitter, lmax 4) and reports the
// conditioning, the coefficient magnitudes and the error inside the sampled region and over the
// whole upper hemisphere.

#include <nlohmann/json.hpp>

namespace pif {

// One JSON row per case: case, lights, condition, condition_regularized, lambda, lambda_raised,
// max_abs_coeff, rms_err_sampled, rms_err_hemisphere, kept_samples.
nlohmann::ordered_json MeasureFitStability(uint64_t seed);

}  // namespace pif
