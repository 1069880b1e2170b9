#pragma once
// A diagnostic of the calibration evaluation (`pif bench calibration --edge-offsets`): how far
// the silhouette edges the sphere fit collects lie from the true distorted silhouette.

#include <opencv2/core/mat.hpp>
#include <ostream>
#include <vector>

#include "calibration/spheres/sphere_calibration.h"
#include "synth/truth.h"

namespace pif {

// Per 15-degree sector of each guessed sphere (matched to truth.spheres[match[k]]), the mean
// signed offset of the collected edge points from the true silhouette (outward positive, px) and
// their count, one line per sphere. rim_reflectance > 0: the edges of the mirror-rim fit with that
// reflectance.
void PrintEdgeOffsets(const SceneTruth& truth, const std::vector<cv::Mat>& frames,
                      const std::vector<SphereGuess>& guesses, const std::vector<int>& match,
                      double rim_reflectance, std::ostream& out);

}  // namespace pif
