#pragma once
// The highlight's centre on the sphere, not in the image. A glossy lobe (or an emitter disc) lights
// the normals within an angle of the reflection-law normal: a cap on the sphere whose rim is a
// level contour of the blob. The image of that cap is foreshortened, so its contour's image centre
// misses the cap's centre by up to ~0.5 px near the limb. Back-projecting the contour onto the
// sphere and fitting the cap's plane (n . a = cos(alpha)) gives the centre normal a without that
// bias; its pixel is the highlight the reflection law expects.

#include <Eigen/Core>
#include <optional>
#include <vector>

#include "geometry/camera.h"
#include "geometry/mirror_sphere.h"

namespace pif {

// A cap fitted to a highlight contour: its centre normal and pixel.
struct HighlightCap {
  Eigen::Vector3d axis_in_cam = Eigen::Vector3d::UnitZ();  // unit normal at the cap's centre
  Eigen::Vector2d center_px = Eigen::Vector2d::Zero();     // distorted pixel of that sphere point
  double radius_deg = 0;                                   // angular radius of the cap
  double rms_deg = 0;  // RMS angular distance of the contour normals from the cap's rim
  int points = 0;      // contour points on the sphere that were used
};

// Options of FitHighlightCap.
struct HighlightCapOptions {
  int min_points = 8;          // fewer contour points on the sphere: no fit
  double max_radius_deg = 25;  // a larger cap is no highlight (a window's reflection)
  double max_rms_deg = 1.0;    // contour normals farther from a plane: no fit
};

// Fits the cap to the contour pixels (distorted, full-image) of one highlight on `sphere`, seen by
// `camera` (perspective or orthographic). nullopt when too few points hit the sphere, the cap is
// too large, the contour is not planar on the sphere, or its centre is not visible.
std::optional<HighlightCap> FitHighlightCap(const Camera& camera, const MirrorSphere& sphere,
                                            const std::vector<Eigen::Vector2d>& contour_px,
                                            const HighlightCapOptions& options = {});

}  // namespace pif
