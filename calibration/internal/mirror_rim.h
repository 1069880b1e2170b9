#pragma once
// The true rim of a mirror (chrome) sphere, fitted per search line with a reflection model.
//
// A convex mirror seen at δ pixels inside its rim reflects a ray bent by about 2 asin(sqrt(2δ/r))
// away from the centre, in the plane through the camera centre, the view ray and the sphere centre.
// That plane projects to the radial image line, so the pixel δ inside the rim shows, times the
// reflectance R, what the camera sees directly on the same radial line u(δ) ≈ C sqrt(δ) pixels
// outside the rim (C depends on how far the background is; it is fitted per line). The visible
// edge is wherever that compressed reflection changes (often 1-1.5 px inside); the rim is where
// the profile stops being the background itself and becomes R times its compressed copy. Each line
// is fitted over all frames (moving lights change the background, not the geometry): the rim
// offset and C by a grid search, with each pixel's value modelled as the mean of the signal over
// its square. R (one per sphere, unless given) is the median over the lines of each line's best R
// (closed form: the model is linear in it), then every line is fitted again with it.

#include <Eigen/Core>
#include <opencv2/core/mat.hpp>
#include <string>
#include <vector>

#include "geometry/sphere_image.h"

namespace pif {

// Options of FindMirrorRim.
struct MirrorRimOptions {
  int rays = 360;                 // search lines, evenly spaced in the ellipse parameter
  double search_in_px = 1.0;      // the rim is searched from this inside the guess...
  double search_out_px = 2.5;     // ...to this outside it, pixels
  double search_step_px = 0.1;    // coarse grid of the rim offset, pixels (then refined x5)
  double fit_inside_px = 1.5;     // pixels whose centre is at most this inside the rim...
  double fit_outside_px = 1.5;    // ...or this outside it are fitted, pixels
  double band_px = 0.6;           // half-width of the band of pixels around each line, pixels
  double clean_outside_px = 1.5;  // the background is read directly this far beyond the rim;
                                  // nearer it is extrapolated linearly (the rim pixels mix)
  double reach_px = 40;           // farthest background reflected near the rim, pixels
  double max_spread_px = 30;      // largest C (background distance reflected at δ = 1 px), px
  int spreads = 12;               // log-spaced C values from 1 px to max_spread_px (plus C = 0)
  double black_level = 0;         // image value of no light (the reflection scales above it)
  double robust_rel = 0;          // > 0: Cauchy loss of this scale (x frame range) on each
                                  // pixel residual; 0: least squares
  double reflectance = 0;         // R in (0, 1]; 0: estimated (one value for the sphere)
  int subsamples = 4;             // per pixel axis, for the mean over a pixel's square

  bool Check(std::string* why) const;
};

// The rim found on one search line.
struct MirrorRimPoint {
  Eigen::Vector2d point_px = Eigen::Vector2d::Zero();  // on the rim, distorted pixels
  double offset_px = 0;  // along the outward normal from the guessed outline, pixels
  double spread_px = 0;  // the fitted C, pixels
  double rms = 0;        // residual RMS of the fit, image units
  int line = 0;          // search line index, 0..rays-1
};

// The rim points and the reflectance used for them.
struct MirrorRimResult {
  std::vector<MirrorRimPoint> points;
  double reflectance = 0;
};

// Fits the rim on the lines normal to `guess` (within a few pixels of the rim) over `frames`
// (CV_32FC1, one static camera). Lines that leave the image, or see no contrast in any frame,
// give no point. Throws std::invalid_argument for bad options or frame types.
MirrorRimResult FindMirrorRim(const std::vector<cv::Mat>& frames, const Ellipse& guess,
                              const MirrorRimOptions& options);

}  // namespace pif
