#pragma once
// Arcs of a sphere's edge points that disagree with the rest of its outline. Where a shaded
// sphere's rim is as dark as what lies behind it (its underside against its own shadow, lit from
// above), the edge found there is the shadow's border, a few pixels outside the rim, all along a
// coherent arc that robust losses cannot reject point by point: it pulls the whole sphere. Left
// out, the rest fits a sphere (3 parameters, not an ellipse's 5) to its noise and the arc lies
// pixels off it; a rim seen all around fits everywhere, whichever arc is left out.

#include <Eigen/Core>
#include <string>
#include <vector>

#include "calibration/spheres/sphere_fit.h"
#include "geometry/camera.h"

namespace pif {

// Options of RefineWithoutDisagreeingArcs.
struct ArcTrimOptions {
  bool enabled = true;                // false: every edge point is kept
  int sectors = 24;                   // the outline's angular sectors (about the image centre)
  double outlier_px = 0.25;           // a sector whose median residual exceeds this disagrees
  double max_dropped_fraction = 0.4;  // the widest arc tried, a fraction of the sectors
  int min_arc_sectors = 2;            // the narrowest arc tried, sectors
  double min_ratio = 5;               // the arc's median residual at least this many times the
                                      // rest's median |residual| (its noise)

  bool Check(std::string* why) const;
};

// The signed silhouette residuals (pixels, positive outside the sphere's cone) of edge points
// (distorted pixels) against a sphere.
std::vector<double> SilhouetteResiduals(const Camera& camera, const SphereState& sphere,
                                        const std::vector<Eigen::Vector2d>& edges_px);

// Whether some sector (about `center_px`, of options.sectors) of `edges_px` has a median residual
// against `sphere` beyond options.outlier_px.
bool ArcDisagrees(const Camera& camera, const SphereState& sphere, const Eigen::Vector2d& center_px,
                  const ArcTrimOptions& options, const std::vector<Eigen::Vector2d>& edges_px);

// Drops from `edges_px` the arc that disagrees with the rest: every run of options.min_arc_sectors
// up to the allowed fraction of sectors is left out in turn and the sphere refined alone on the
// rest (the plane held only if its radius is unknown; `plane`, `refine` as in the joint fit);
// the narrowest run whose points lie beyond options.outlier_px (median) of that fit, at least
// options.min_ratio times the rest's median |residual| and near the best such ratio, is dropped.
// Returns the number of points dropped (0: none, or the sphere's size would be free alone).
int DropDisagreeingArc(const Camera& camera, const SphereState& sphere, const Plane& plane,
                       const SphereRefineOptions& refine, const Eigen::Vector2d& center_px,
                       const ArcTrimOptions& options, std::vector<Eigen::Vector2d>* edges_px);

// RefineSpheres, then, for each sphere with trim[i] set whose arc disagrees (ArcDisagrees), that
// arc dropped (DropDisagreeingArc; if min_points[i] points remain), and all spheres refined again.
// `dropped[i]` receives the points dropped from sphere i. `centers_px` are the spheres' image
// centres (for the sectors).
SphereRefineSummary RefineWithoutDisagreeingArcs(
    const Camera& camera, const std::vector<Eigen::Vector2d>& centers_px,
    const std::vector<bool>& trim, const std::vector<int>& min_points,
    const SphereRefineOptions& refine, const ArcTrimOptions& options,
    std::vector<std::vector<Eigen::Vector2d>>* edges_px, std::vector<SphereState>* spheres,
    Plane* plane, std::vector<int>* dropped);

}  // namespace pif
