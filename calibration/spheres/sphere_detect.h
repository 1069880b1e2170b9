#pragma once
// Automatic sphere detection: circle candidates (OpenCV's gradient Hough transform) in the
// per-pixel median and maximum over the frames, each verified by its silhouette edges and
// classified by its appearance; an optional mask restricts the search (one sphere per mask region).
// Also the review image with the fitted outlines drawn over a frame.

#include <opencv2/core/mat.hpp>
#include <string>
#include <vector>

#include "calibration/rig.h"
#include "calibration/spheres/sphere_calibration.h"

namespace pif {

// Options of DetectSpheres.
struct SphereDetectOptions {
  double min_radius_px = 10;       // smallest sphere radius searched, pixels
  double max_radius_px = 0;        // largest; 0: a quarter of the shorter image side
  int max_spheres = 8;             // at most this many spheres are returned: the best
                                   // candidates (edge fraction less fit RMS)
  double min_edge_fraction = 0.7;  // a candidate needs its edge on this fraction of search lines
  double max_fit_rms_px = 0.6;     // ...and its edge points within this RMS of an ellipse
  int hough_votes = 20;            // accumulator threshold of the Hough transform

  bool Check(std::string* why) const;
};

// A detected sphere: its outline (distorted pixels) and the kind its appearance suggests.
struct DetectedSphere {
  Ellipse outline_px;
  SphereKind kind = SphereKind::kUnknown;
  double edge_fraction = 0;  // of the verification search lines that found the edge
  double fit_rms_px = 0;     // RMS distance of the edge points to the outline
};

// The per-pixel median / maximum of equally sized CV_32FC1 frames.
cv::Mat PixelMedian(const std::vector<cv::Mat>& frames);
cv::Mat PixelMax(const std::vector<cv::Mat>& frames);

// Finds the spheres in `frames` (CV_32FC1, values in [0, 1], one static camera), sorted left to
// right. `mask` (CV_8UC1, non-zero where spheres are, or empty) guides the search: one sphere per
// connected region. InvalidInput, one line: no sphere found (or none in a mask region), a sphere
// cut by the image border, two spheres touching, a mask of the wrong size. `dropped`, when given,
// receives how many distinct candidates beyond options.max_spheres were left out (the weakest:
// the table's texture, a reflection inside a mirror), before the touching check.
Status DetectSpheres(const std::vector<cv::Mat>& frames, const cv::Mat& mask,
                     const SphereDetectOptions& options, std::vector<DetectedSphere>* spheres,
                     int* dropped = nullptr);

// A BGR 8-bit review image: `gray` (CV_32FC1 in [0, 1]) with each sphere's exact distorted
// silhouette drawn in green, its centre's projection as a red cross and its number.
cv::Mat DrawSphereReview(const cv::Mat& gray, const Camera& camera,
                         const std::vector<RigSphere>& spheres);

// InvalidInput when a frame is mostly saturated or black (names the frame and what to change).
Status CheckFrameExposure(const cv::Mat& gray, const std::string& name);

}  // namespace pif
