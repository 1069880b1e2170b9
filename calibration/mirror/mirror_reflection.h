#pragma once
// A mirror (chrome) sphere located by predicting its image near the rim from the table it
// reflects, which the same frames show directly.
//
// A mirror's silhouette barely shows: at the rim it reflects what lies just behind it, so the
// image runs on across the rim, dimmed only by the reflectance R, and the visible edge is
// wherever that compressed reflection changes (often a pixel inside). Given the camera and the
// table plane, a hypothesised sphere predicts every pixel near its rim exactly: each point of the
// pixel's square either misses the sphere and sees the table there, or hits it and reflects a ray
// that meets the table at a point the camera sees elsewhere in the frame (or the room, which does
// not change while the light moves). The fit compares these predictions with the pixels over all
// frames, per pixel about its mean over the frames (what does not change with the light drops
// out: the room, black level, fixed reflections), with R (and the sheen below) solved in closed
// form (mirror_residuals.h); the sphere's image centre and size are searched for by a pattern
// search. A varnished table's sheen differs between the camera's view and the mirror's, more the
// further the mirror turns the view (from 0 at the rim): one term per frame, in proportion to
// 1 - cos of that turn, takes it up (its part that varies around the rim is not modelled, nor a
// table glossier still); pixels whose reflection meets another sphere or leaves the image are
// not used, nor a pixel in a frame where it or the table predicting it clips; a Cauchy weight
// tames the reflected hand and lamp, and a frame with a hand over the mirror (its median
// residual far above the others') is left out.

#include <Eigen/Core>
#include <functional>
#include <opencv2/core/mat.hpp>
#include <optional>
#include <string>
#include <vector>

#include "geometry/camera.h"
#include "geometry/sphere_image.h"

namespace pif {

// Options of FitMirrorByReflection.
struct MirrorReflectionOptions {
  double band_in_px = 6.0;            // pixels whose centre is at most this inside the rim (the
                                      // bench's best plane; 3 and 12 worse, 8 close)...
  double band_out_px = 1.5;           // ...or this outside it are predicted (the first guess's rim)
  double clean_px = 2.0;              // the table is read directly this far beyond the first rim;
                                      // nearer it is extrapolated along the radial line
  int subsamples = 8;                 // per pixel axis, for the mean over a pixel's square
  double first_step_px = 0.5;         // first step of the pattern search, pixels
  double final_step_px = 0.01;        // it stops below this step, pixels
  double max_shift_px = 2.5;          // the result may move at most this far from the guess, pixels
  double start_spread_px = 0.8;       // searches also start this far from the guess in x and y
                                      // (0: from the guess only), pixels...
  double start_turn_deg = 1.5;        // with a hinge, also from the table turned this much
                                      // about the turn a first scan found lowest:
  bool rest_on_table = false;         // without a hinge: the sphere rests on the plane given and
                                      // only its image centre is searched (its depth follows)
  double scan_turn_deg = 16;          // the scan's reach on either side of the given table (0: no
                                      // scan), degrees...
  double scan_step_deg = 1;           // ...and its step
  int coarse_subsamples = 4;          // ...with this many subsamples per axis, the best refined
  double same_minimum_px = 0.3;       // starts settling this close to the result found the same
                                      // minimum (their spread enters the deviation), pixels
  int max_rounds = 4;                 // searches, each with the band laid around the last result...
  double settled_px = 0.03;           // ...until one moves the image centre less than this, pixels
  double cauchy_sigmas = 3.0;         // Cauchy scale, robust (MAD) deviations of the residuals of
  double scale_outside_px = 0.7;      // the pixels this far outside the first rim (noise only)
  double clip_level = 0.98;           // a pixel reaching this (or marked clipped) in a frame is
                                      // not used there, nor where it is read as the table...
  double max_clipped_fraction = 0.1;  // ...and frames in which more than this fraction of the
                                      // band does (the light close by) are left out
  double disturbed_frame_ratio = 4;   // a frame whose median residual exceeds this many times
                                      // the frames' median is left out: something in front of
                                      // the mirror or its table (bench seed 13's hand: 13x,
                                      // other frames <= 1.9x); 0: none
  bool fit_sheen = true;              // per frame, a term of the reflected table growing from
                                      // 0 at the rim (a varnished table looks brighter or
                                      // darker from the mirror than from the camera; bench
                                      // seed 13's mirror 0.75 -> 0.42 mm deep)
  double min_reflectance = 0.2;       // a fit reflecting less of the table than this is no fit:
                                      // a chrome or steel ball reflects 0.5-0.9 (the bench
                                      // 0.8-0.9), a false minimum next to nothing (bench seed 24
                                      // at 24 frames, the outline 5 px inside the rim: 0.02)
  int max_frames = 24;                // more frames than this: this many, evenly spread
  int min_frames = 3;                 // fewer frames than this: no fit (the light must move)
  int min_pixels = 100;               // fewer usable pixels than this: no fit
  std::function<double(double)> to_linear;  // frame value -> linear exposure (the camera's
                                            // response); empty: the frames are linear already

  bool Check(std::string* why) const;
};

// Another sphere of the scene, which hides the table from the camera and from the mirror.
struct OccludingSphere {
  Eigen::Vector3d center_in_cam = Eigen::Vector3d::Zero();  // metres
  double radius = 0;                                        // metres
};

// A line on the table (two points of it, e.g. where two other spheres touch it) about which the
// fit may turn the table, when the table is known only from the spheres.
struct TableHinge {
  Eigen::Vector3d a_in_cam = Eigen::Vector3d::Zero();  // metres, on the plane given
  Eigen::Vector3d b_in_cam = Eigen::Vector3d::UnitX();
};

// The mirror found by FitMirrorByReflection.
struct MirrorReflectionFit {
  Eigen::Vector3d center_in_cam = Eigen::Vector3d::Zero();  // metres (radius as given)
  Eigen::Vector3d std_px = Eigen::Vector3d::Zero();  // std of the image centre (x, y) and of the
                                                     // apparent radius, pixels (with a hinge:
                                                     // of the table's turn, degrees): the
                                                     // larger of the cost's curvature and the
                                                     // starts' spread
  Plane table;                                       // the table (turned about the hinge)
  double reflectance = 0;                            // R fitted
  double rms = 0;                                    // weighted residual RMS, image units
  int pixels = 0;                                    // pixels used
  int frames = 0;  // frames used (after leaving out those saturated about the rim)...
  std::vector<int> disturbed_frames;  // ...of which these (indices into the frames given) were
                                      // left out as disturbed (a hand)
  int evaluations = 0;                // predictions made by the searches
  int rounds = 0;                     // searches run
  double mean_cost = 0;               // robust cost per pixel and frame of the last search
  double shift_px = 0;                // how far the image centre moved from the guess, pixels
};

// Fits the mirror sphere of radius `radius` (metres) near `guess_center_in_cam` in `frames`
// (CV_32FC1, linear up to an offset or made so by options.to_linear, one static camera, the
// light moving), with the table `plane` and the `others` spheres. With a `hinge`, the table may
// turn about it and the sphere rests on the table (the third parameter turns the table instead of
// sizing the sphere). nullopt with `why` when the frames cannot say (too few frames or usable
// pixels, no variation, no minimum within max_shift_px, a best match that reflects less than
// min_reflectance of the table). `clipped` (optional, one CV_8UC1 per frame, non-zero where a
// colour channel clips: FrameToGray's mask) marks more pixels clipped than the grey shows: the
// grey mean of a table clipping in red is too dark, its reflection (dimmed by R) is not.
// Throws std::invalid_argument for bad options, frame types or masks.
std::optional<MirrorReflectionFit> FitMirrorByReflection(
    const Camera& camera, const std::vector<cv::Mat>& frames,
    const Eigen::Vector3d& guess_center_in_cam, double radius, const Plane& plane,
    const std::vector<OccludingSphere>& others, const MirrorReflectionOptions& options,
    std::string* why, const std::optional<TableHinge>& hinge = std::nullopt,
    const std::vector<cv::Mat>* clipped = nullptr);

}  // namespace pif
