#pragma once
// Sphere calibration from frames: silhouette edges around each guessed outline (pooled over the
// frames), the ellipse each sphere projects to, the 3-D centres from known radii (or radii from the
// table plane), all refined together with the plane in Ceres. Bad input is reported, never fitted.

#include <opencv2/core/mat.hpp>
#include <optional>
#include <string>
#include <vector>

#include "calibration/internal/limb_edge.h"
#include "calibration/internal/mirror_rim.h"
#include "calibration/internal/silhouette_arcs.h"
#include "calibration/mirror/mirror_reflection.h"
#include "calibration/rig.h"
#include "calibration/spheres/robust_outline.h"
#include "calibration/spheres/sphere_fit.h"

namespace pif {

// A sphere to calibrate: its rough outline (distorted pixels), radius if known, what it is.
struct SphereGuess {
  Ellipse outline_px;            // within a few pixels of the silhouette
  std::optional<double> radius;  // metres; nullopt: solve for it from the table plane
  SphereKind kind = SphereKind::kUnknown;
  bool on_plane = true;  // the sphere rests on the table
};

// Options of CalibrateSpheres.
struct SphereCalibrationOptions {
  EdgeOptions edge;                   // first edge search around the guesses
  RobustOutlineOptions robust;        // the outline chosen among the first search's candidates
  double mirror_outer_support = 0.6;  // a mirror's outline: the largest hypothesis explaining
                                      // this fraction of the best one's lines (prefer_outer)
  double mirror_search_rel = 0.3;     // a mirror's first search half-length, fraction of its radius
                                      // (its reflections often lure the guess inside)
  bool mirror_rim = false;  // a mirror's edge points: its rim fitted with the reflection model
                            // (FindMirrorRim) around the visible outline; best with
                            // rim.reflectance given (estimated, it is biased towards 1 on synth)
  MirrorRimOptions rim;     // ...with these options (rays: edge.rays)
  bool mirror_reflection = true;       // with the table plane known, a mirror's outline from its
                                       // reflection of the table (FitMirrorByReflection), and the
                                       // spheres refined again with it
  MirrorReflectionOptions reflection;  // ...with these options
  bool mirror_hinge = true;  // when the plane leans on the mirror (two other spheres of known
                             // radius), the reflection fit also turns the table about their
                             // contacts
  bool mirror_rests_on_known_table = true;  // where the plane does not lean on the mirror (a
                                            // board, or >= 3 other spheres), its reflection fit
                                            // searches only its image centre, the depth
                                            // following from the plane (rest_on_table)
  bool solve_mirror_erosion = true;      // a mirror's depth from the plane when the other spheres
                                         // (>= 3 of known radius) or a board give it
  double candidate_relative_peak = 0.2;  // edge candidates reach this fraction of a line's peak
  double candidate_max_width_px = 3.0;   // ...and are at most this wide at half height, pixels
                                         // (not for a mirror: its reflections blur its rim)
  bool limb_model = true;  // final edges from the limb profile model (limb_edge.h), not the
                           // derivative peaks (not for a mirror: its rim shows reflections)
  LimbEdgeOptions limb;    // that model's fit
  double limb_outlier_sigmas = 4.0;  // limb points farther from their ellipse than this many
                                     // robust (MAD) residual deviations are cut...
  double limb_outlier_min_px = 0.3;  // ...but never closer than this, pixels
  SphereRefineOptions refine;        // the joint Ceres refinement
  ArcTrimOptions arc_trim;           // arcs of a shaded sphere's edges that disagree with the
                                     // rest of its fitted outline are left out (silhouette_arcs.h)
  bool cone_outline = true;      // the outlines collected around each guess are the silhouettes of
                                 // spheres under the camera (3 parameters), not free ellipses (5)
  int outline_iterations = 2;    // edge search / ellipse fit rounds before the 3-D fit
  double final_search_px = 2.0;  // half-length of the search lines after the first round
  double outlier_sampson_px = 1.0;  // edge points farther than this from the fitted outline drop
  double min_edge_fraction = 0.35;  // of the search lines that must find the edge (the rest may
                                    // face a shadow as dark as the sphere)
  double min_gap_px = 2.0;          // two outlines closer than this are "touching"
  double poor_fit_rms_px = 0.25;    // a sphere's final edge RMS above this gets a note (a rim
                                    // seen all around fits to 0.02-0.1 px on the bench)
  double clipped_note_fraction = 0.25;  // a note when more of a sphere's rim points than this
                                        // are seen only in frames clipping beyond the rim
  double unsure_plane_deg = 0.1;  // a table from the spheres whose normal's deviation is above
                                  // this gets a note pointing to a board (the target)

  bool Check(std::string* why) const;
};

// The spheres (and the table, when it is estimated or given) of a calibration.
struct SphereCalibration {
  std::vector<RigSphere> spheres;
  std::optional<RigTable> table;
  SphereRefineSummary summary;
  std::vector<std::optional<MirrorReflectionFit>> reflection;  // per sphere: a mirror's
                                                               // reflection fit, if one was used
  std::vector<std::string> notes;  // what the user should know (e.g. a reflection fit skipped)
};

// Calibrates spheres in `frames` (CV_32FC1, one static camera) of `camera`. `known_plane` (e.g.
// from a board) holds the plane fixed; otherwise the plane is estimated when >= 3 known-radius
// spheres rest on it. InvalidInput with one line naming the sphere for: a frame of the wrong size,
// a sphere cut by the image border, two spheres touching, an edge not found, an unknown radius
// without a plane.
// `clipped` (optional, one CV_8UC1 mask per frame, non-zero where a colour channel clipped:
// FrameToGray, ReadGrayImage): on each rim line the limb fit prefers frames not clipping just
// beyond the rim (LimbEdgeOptions::clip_guard_px), with a note when a sphere has few of them;
// a mirror's reflection fit does not use a pixel in a frame where it, or the table predicting
// it, clips.
Status CalibrateSpheres(const Camera& camera, const std::vector<cv::Mat>& frames,
                        const std::vector<SphereGuess>& guesses,
                        const SphereCalibrationOptions& options,
                        const std::optional<Plane>& known_plane, SphereCalibration* out,
                        const std::vector<cv::Mat>* clipped = nullptr);

// Collects the silhouette edges of one sphere over all frames, starting from `guess`: the first
// round picks the outline among all edge candidates (RobustOutline; for a mirror the outermost
// well-supported one), later rounds take on each line the candidate nearest to the outline and
// re-fit it; with `limb_model` (not for a mirror) a last round fits the limb profile model on
// every line around that outline. Returns the edge points and updates `guess` to the final ellipse
// fitted to them (distorted pixels). The points left after the outlier cut, possibly few. With a
// perspective `camera` every outline is a sphere's (3 parameters, FitOutline) instead of a free
// ellipse (5), so an arc of edges off the rim cannot stretch it. `clipped_beyond_points` counts the
// limb points seen only in frames whose table clips just beyond the rim (LimbEdgePoint).
std::vector<Eigen::Vector2d> CollectSphereEdges(
    const std::vector<cv::Mat>& frames, const SphereCalibrationOptions& options, Ellipse* guess,
    SphereKind kind = SphereKind::kUnknown, const Camera* camera = nullptr,
    const std::vector<cv::Mat>* clipped = nullptr, int* clipped_beyond_points = nullptr);

}  // namespace pif
