#pragma once
// Finding a calibration sphere's image circle in photographs of an unknown camera (a dark glossy
// or chrome ball on a stand, the background as dark as it, a highlight and reflections inside).
// A coarse search scores every circle of a downscaled per-pixel median by the length of its rim
// that lies on a strong edge across it (a signed-direction Hough transform, exhaustive over centre
// and radius, larger circles preferred at equal coverage); the best circle is then refined at full
// resolution by calibration's edge candidates summed over the photographs (the silhouette adds up
// while highlights and shadows move) and its robust outline (RANSAC circle, then the ellipse).

#include <vector>

#include "capture/photo_tracking.h"

namespace pif {

// Options of DetectImageCircles.
struct CircleDetectOptions {
  int coarse_side_px = 250;     // the coarse search runs on the median scaled to this short side
  double min_radius_rel = 0.1;  // radii searched, of the short image side
  double max_radius_rel = 0.5;
  int directions = 90;         // rim samples of each coarse circle
  double edge_quantile = 0.9;  // a rim sample is on an edge above this quantile of |gradient|
  int max_images = 16;         // photographs used, evenly spread

  bool Check(std::string* why) const;
};

// Up to `max_spheres` circles, the best first (non-overlapping). kInvalidInput, one line, when
// none is found.
Status DetectImageCircles(const std::vector<TrackerImage>& images, int max_spheres,
                          std::vector<ImageCircle>* circles,
                          const CircleDetectOptions& options = {});

}  // namespace pif
