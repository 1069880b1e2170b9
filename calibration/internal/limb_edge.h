#pragma once
// The limb of a shaded sphere located by a model of its intensity profile across the rim, not by
// the peak of a derivative. At distance d inside the rim a sphere's normal turns as sqrt(d), so a
// smooth shading of the normal reads a + b sqrt(d) there (the limb model); a dark, flat sphere
// reads a + c d (the step model); the background outside is e + f t. The pixels along each search
// line are fitted, each the model integrated over its square (the pixel footprint projected on the
// line), per frame, with the rim offset found by a grid search over the linear least-squares fits
// (variable projection). Clipped pixels are left out. A derivative peak is pulled by the shading
// ramp inside the rim (up to a pixel on a matte sphere's dark side) and by clipping (towards the
// dark side); this model is not.

#include <Eigen/Core>
#include <array>
#include <opencv2/core/mat.hpp>
#include <optional>
#include <string>
#include <vector>

#include "geometry/sphere_image.h"

namespace pif {

// Options of the limb model fit.
struct LimbEdgeOptions {
  double inside_px = 3.0;      // pixels used inside the outline, distance along the normal
  double outside_px = 2.0;     // pixels used outside the outline, distance along the normal
  double band_px = 1.5;        // pixels used up to this far across the search line
  double search_px = 1.5;      // rim offsets tried, +- pixels from the outline
  double grid_px = 0.05;       // spacing of the tried offsets (then a parabola), pixels
  double saturated = 0.98;     // pixels at or above this (full scale 1.0) are clipped: left out
  double clip_guard_px = 1.5;  // a frame's fit with clipped pixels (saturated, or a colour channel
                               // marked) this near its rim beyond it, and none inside, is used on
                               // a line only when no other frame's is (bench seeds 14, 22: a white
                               // sphere's rim seen only against a table clipping in red)
  int min_side_pixels = 4;     // pixels needed on each side of a tried rim
  double min_step = 0.01;      // a frame's |outside - inside| at the rim must reach this (full
                               // scale 1.0), or the frame shows no limb on that line
  double min_step_rel = 0.35;  // ...and this fraction of the median over the sphere's lines of
                               // each line's strongest step (tuned on bench seeds 1-4)
  double min_std_px = 0.01;    // floor of a frame's offset standard deviation (no frame dominates)
  double max_std_px = 0.08;    // a frame's offset with a larger standard deviation is not used
  int rays = 360;              // search lines, evenly spaced in the ellipse parameter
  int max_frames = 32;         // frames fitted per line at most (evenly spaced over the input)

  bool Check(std::string* why) const;
};

// The pixel footprint projected on a line at angle `normal_angle_rad` to the image x axis, the
// trapezoid box(|cos|) * box(|sin|) (exact for a straight rim across a square pixel), applied to
// the five basis functions of the model, tabulated against u = t - rim (pixels, outward positive).
class LimbProfileBasis {
 public:
  static constexpr int kTerms = 5;  // inside step, inside sqrt, inside ramp, outside step, ramp
  explicit LimbProfileBasis(double normal_angle_rad, double half_range_px = 8.0);

  // The smoothed basis at u (pixels; clamped to the tabulated range).
  std::array<double, kTerms> At(double u) const;
  // The unsmoothed basis at u (the model's radiance terms).
  static std::array<double, kTerms> Raw(double u);

 private:
  double half_range_px_;
  std::vector<std::array<double, kTerms>> table_;  // at u = -half_range + i * kTablePx
};

// The rim offset from pixels at signed distances `u_px` (outward positive) from the outline: inside
// either a limb's a + b sqrt(d) or a step's a + c d, whichever fits better (four coefficients
// each), outside e + f t.
struct LimbFit {
  double offset_px = 0;    // rim position, pixels along the outward normal from t = 0
  double std_px = 0;       // its standard deviation from the fit's residual and curvature
  double step = 0;         // outside minus inside model radiance at the rim
  double rms = 0;          // residual RMS of the fit
  bool with_sqrt = false;  // the limb model (sqrt, no inside ramp) was chosen, else the step
};
std::optional<LimbFit> FitLimbPixels(const LimbProfileBasis& basis, const std::vector<double>& u_px,
                                     const std::vector<double>& value,
                                     const LimbEdgeOptions& options);

// One limb point per search line around `outline` (distorted pixels): the frames' rim offsets
// combined by inverse variance around their weighted median. `std_px` per point. `clipped`
// (optional, one CV_8UC1 per frame, non-zero where a colour channel clipped) marks the frames
// clipping just beyond the rim, used on a line only when no other frame is (clip_guard_px).
struct LimbEdgePoint {
  Eigen::Vector2d point_px = Eigen::Vector2d::Zero();
  double std_px = 0;
  int line = 0;
  int frames = 0;               // frames that contributed
  bool clipped_beyond = false;  // only from frames clipping beyond the rim (clip_guard_px)
};
std::vector<LimbEdgePoint> FindLimbEdges(const std::vector<cv::Mat>& frames, const Ellipse& outline,
                                         const LimbEdgeOptions& options,
                                         const std::vector<cv::Mat>* clipped = nullptr);

}  // namespace pif
