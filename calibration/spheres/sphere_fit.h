#pragma once
// Sub-pixel silhouette edges of a sphere and the joint Ceres refinement of all spheres (and the
// table plane they rest on) with the edge points of several frames as residuals.

#include <Eigen/Geometry>
#include <opencv2/core/mat.hpp>
#include <optional>
#include <string>
#include <vector>

#include "geometry/camera.h"
#include "geometry/sphere_image.h"

namespace pif {

// How silhouette edges are searched around a guessed ellipse.
struct EdgeOptions {
  int rays = 360;          // search lines, evenly spaced in the ellipse parameter
  double search_px = 4.0;  // half-length of each search line along the ellipse normal, pixels
  double step_px = 0.25;   // sample spacing along a search line, pixels
  double smooth_px = 0.5;  // sigma of the derivative-of-Gaussian applied to each profile, pixels
  double min_contrast = 0.03;  // minimum step across the edge, in units of the image value range

  bool Check(std::string* why) const;
};

// Edge points (distorted pixels) found on the lines normal to `guess`: on each line the sub-pixel
// peak of the smoothed profile's derivative (a parabola through the three samples around it). Lines
// that leave the image or have too little contrast give no point. `gray` is CV_32F, one channel.
// `lines`, when given, receives the search line index of each point. With several frames (one
// static camera) the derivative magnitudes of all frames with enough contrast on a line are summed
// before the peak is taken: the silhouette adds up while shadows, shading terminators and
// highlights, which move with the light, smear out.
std::vector<Eigen::Vector2d> FindSilhouetteEdges(const std::vector<cv::Mat>& frames,
                                                 const Ellipse& guess, const EdgeOptions& options,
                                                 std::vector<int>* lines = nullptr);
std::vector<Eigen::Vector2d> FindSilhouetteEdges(const cv::Mat& gray, const Ellipse& guess,
                                                 const EdgeOptions& options,
                                                 std::vector<int>* lines = nullptr);

// Bilinear sample of a CV_32F image at (x, y), pixel centres at integers; false outside.
bool SampleBilinear(const cv::Mat& img, double x, double y, double* v);

// One edge candidate: a local maximum of the summed derivative on a search line.
struct EdgeCandidate {
  Eigen::Vector2d point_px = Eigen::Vector2d::Zero();  // distorted pixels
  double offset_px = 0;  // along the outward normal from the guessed outline, pixels
  double strength = 0;   // summed derivative magnitude (frame-contrast weighted)
  double width_px = 0;   // full width of the derivative peak at half its height, pixels
  int line = 0;          // search line index, 0..rays-1
};

// Every local maximum of the summed derivative on each search line of FindSilhouetteEdges that
// reaches `min_relative_peak` of the line's strongest one (the same profiles and contrast test)
// and is at most `max_width_px` wide at half height: a silhouette is a sharp step, while shading
// across a terminator or a soft shadow is a broad ramp.
std::vector<EdgeCandidate> FindEdgeCandidates(const std::vector<cv::Mat>& frames,
                                              const Ellipse& guess, const EdgeOptions& options,
                                              double min_relative_peak = 0.2,
                                              double max_width_px = 1e9);

// A sphere while it is being refined: centre and radius in metres, camera frame.
struct SphereState {
  Eigen::Vector3d center_in_cam = Eigen::Vector3d::Zero();
  double radius = 0;          // metres
  bool radius_known = true;   // false: the radius is solved for (needs the plane)
  bool on_plane = true;       // the sphere rests on the table plane
  bool erosion_free = false;  // solve for an erosion of its outline (a mirror; needs the plane)
  double erosion_px = 0;      // pixels its edge points lie inside the true silhouette
  Eigen::Matrix3d center_cov = Eigen::Matrix3d::Zero();  // covariance of the centre, m^2
  double radius_std = 0;                                 // standard deviation of the radius, m
};

// What the plane does in the refinement.
enum class PlaneMode {
  kNone,      // no plane: every radius must be known
  kFixed,     // the plane is known (e.g. from a board on the table) and held constant
  kEstimate,  // the plane is solved for from the spheres resting on it (needs >= 3 of them)
};

// Options of RefineSpheres.
struct SphereRefineOptions {
  double huber_px = 0.25;         // robust loss scale of the silhouette residuals, pixels
  double contact_sigma_m = 1e-4;  // how exactly a sphere touches the table, metres
  int max_iterations = 100;       // Levenberg–Marquardt iterations
  PlaneMode plane_mode = PlaneMode::kEstimate;
  bool compute_covariance = true;  // fill center_cov / radius_std and the plane's uncertainty
  double outline_bias_px = 0.008;  // in the covariance only: an outline's edge points share a bias
                                   // of this standard deviation (its rim's shading and blur, an
                                   // arc of shadow), which independent residuals miss (bench: the
                                   // reported deviations were 3-20x below the errors; the errors'
                                   // rms over 24 seeds implies 0.0055 (plane) to 0.0074 (centres)
                                   // since the mirror's sheen is fitted, 0.010-0.016 before)

  bool Check(std::string* why) const;
};

// The outcome of RefineSpheres (Ceres's Summary, condensed).
struct SphereRefineSummary {
  bool converged = false;
  int edge_points = 0;
  double rms_px = 0;                // RMS silhouette residual of the inliers, pixels
  int outliers = 0;                 // edge points with |residual| > 3 huber_px
  double noise_sigma_px = 0;        // residual standard deviation used to scale the covariances
  double plane_normal_std_rad = 0;  // standard deviation of the plane normal's direction
  double plane_distance_std = 0;    // standard deviation of the plane distance, metres
  std::string message;              // Ceres's brief report

  bool usable() const { return converged && edge_points > 0; }
  std::string BriefReport() const;
};

// Refines all spheres together: silhouette edge points (distorted pixels, per sphere, pooled over
// frames) as residuals under a Huber loss, plus the contact of each resting sphere with the plane.
// `plane` is read (kFixed, and as the start for kEstimate) and written (kEstimate). Throws
// std::invalid_argument when the problem is underdetermined (an unknown radius without a plane,
// kEstimate with fewer than 3 resting spheres, a perspective camera missing).
SphereRefineSummary RefineSpheres(const Camera& camera,
                                  const std::vector<std::vector<Eigen::Vector2d>>& edges_px,
                                  const SphereRefineOptions& options,
                                  std::vector<SphereState>* spheres, Plane* plane);

// Points of a sphere's silhouette in distorted pixels, `n` evenly spaced around its cone.
std::vector<Eigen::Vector2d> SphereSilhouettePoints(const Camera& camera,
                                                    const Eigen::Vector3d& center_in_cam,
                                                    double radius, int n);

// An initial sphere from an ellipse fitted to its edge points (undistorted first): the centre from
// the known radius, or (radius unknown) from the plane. nullopt if the ellipse is not the image of
// a sphere in front of the camera.
std::optional<SphereState> InitialSphere(const Camera& camera,
                                         const std::vector<Eigen::Vector2d>& edges_px,
                                         std::optional<double> radius, const Plane* plane);

}  // namespace pif
