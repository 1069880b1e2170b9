#pragma once
// The review image of one tracked photograph (`pif track --review DIR`): each sphere's crop with
// its disc outlined, every candidate marked, and the highlight the light was solved from circled,
// so a user checks a real capture by eye.

#include <Eigen/Core>
#include <string>
#include <vector>

#include "pif/util/status.h"
#include "tracker/tracker.h"

namespace pif {

// Writes `path` (PNG, sRGB): for each sphere of `tracker`, the crop around its disc from `grey`
// (normalised linear, width x height), outlined in green; the chosen highlight (used: yellow ring
// and cross; rejected: red), labelled with the sphere's status; the crops side by side, each
// scaled to about 400 px. The caption names the file and the frame's outcome.
Status WriteTrackReview(const std::string& path, const std::vector<float>& grey, int width,
                        int height, const Tracker& tracker, const FrameTrack& frame,
                        const std::string& caption);

}  // namespace pif
