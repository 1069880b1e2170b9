#pragma once
// A sphere's outline chosen robustly among the edge candidates of its search lines: a RANSAC
// circle (3 candidates on different lines) scored by how many lines it explains, then the ellipse
// through the candidate nearest to it on each line. Shadows, terminators and reflections that
// merge with a part of the silhouette explain only their own arc and lose to the full outline.

#include <optional>
#include <vector>

#include "calibration/spheres/sphere_fit.h"

namespace pif {

// Options of RobustOutline.
struct RobustOutlineOptions {
  int iterations = 600;         // RANSAC samples
  double inlier_px = 0.5;       // a candidate within this of the circle supports it, pixels
  double min_radius_rel = 0.6;  // hypotheses smaller than this times the guess's radius drop
  double max_radius_rel = 1.6;  // ...and larger than this
  // > 0: among hypotheses explaining at least this fraction of the best one's lines, take the
  // largest (a mirror: its reflections make strong edges inside the silhouette, never outside).
  double prefer_outer_support = 0;
  uint64_t seed = 1;  // of the sampling (the result is deterministic)
};

// The outline and the candidates it keeps (at most one per line); nullopt when fewer than 5
// lines support any hypothesis.
struct RobustOutlineResult {
  Ellipse outline_px;
  std::vector<Eigen::Vector2d> points_px;
  int support = 0;  // lines with an inlier
};
std::optional<RobustOutlineResult> RobustOutline(const std::vector<EdgeCandidate>& candidates,
                                                 const Ellipse& guess,
                                                 const RobustOutlineOptions& options);

}  // namespace pif
