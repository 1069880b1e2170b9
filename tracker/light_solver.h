#pragma once
// The light from its highlights in one frame: a direction per sphere (perspective reflection of the
// view ray), a position from 2+ spheres by ray intersection, then a joint Ceres refinement against
// the highlight pixels (robust loss) with the covariance turned into an uncertainty in millimetres
// and degrees. Directional mode (ceres::SphereManifold<3>) when one sphere is seen, the rays are
// (nearly) parallel or the intersection is far or behind the spheres.

#include <Eigen/Core>
#include <optional>
#include <string>
#include <vector>

#include "geometry/mirror_sphere.h"
#include "tracker/light_residuals.h"

namespace pif {

// Options of SolveLight.
struct LightSolveOptions {
  bool refine = true;               // run the Ceres refinement (false: closed form only)
  bool covariance = true;           // compute the uncertainty (needs refine)
  double huber_scale = 2.5;         // robust loss scale, in highlight standard deviations
  int max_iterations = 25;          // Ceres iterations
  double max_point_distance = 8.0;  // metres: a farther intersection is treated as directional
  double min_ray_eigen = 2e-4;      // conditioning of the ray intersection (sin^2 of the spread)
  bool allow_point = true;          // false: always directional

  // Names the violated rule in `why`.
  bool Check(std::string* why) const;
};

// The light model of an estimate.
enum class LightModel { kPoint, kDirectional };
const char* LightModelName(LightModel m);

// One frame's light estimate.
struct LightEstimate {
  bool ok = false;  // false: nothing usable
  LightModel model = LightModel::kDirectional;
  Eigen::Vector3d position_in_cam = Eigen::Vector3d::Zero();   // metres (point model)
  Eigen::Vector3d dir_in_cam = Eigen::Vector3d::UnitZ();       // unit, from reference_in_cam
  Eigen::Vector3d reference_in_cam = Eigen::Vector3d::Zero();  // point model: centroid of the
                                                               // spheres used; directional: of
                                                               // their highlight points
  Eigen::Matrix3d position_cov = Eigen::Matrix3d::Zero();      // m^2 (point model)
  double position_std_mm = -1;                                 // sqrt(trace(cov)) in mm; -1 unknown
  double dir_std_deg = -1;          // direction standard deviation at the reference; -1 unknown
  double rms_px = 0;                // RMS highlight residual after the solve
  std::vector<double> residual_px;  // per observation, pixels
  std::vector<Eigen::Vector3d> sphere_dirs_in_cam;  // direction to the light from each centre
  std::string note;                                 // why directional, or why not ok
};

// The reflection of the view ray through an observation's image point (perspective from the
// camera centre, or orthographic along +z); nullopt if the ray misses the sphere.
std::optional<MirrorReflection> ReflectObservation(const HighlightObservation& obs,
                                                   const ViewModel& view);

// The light from the observations of one frame (one per sphere). `initial` seeds the point model
// (e.g. the previous frame's position); without it the ray intersection does.
LightEstimate SolveLight(const std::vector<HighlightObservation>& observations,
                         const ViewModel& view, const LightSolveOptions& options,
                         const std::optional<Eigen::Vector3d>& initial = std::nullopt);

// The predicted highlight image point (undistorted coordinates) of a light on a sphere; nullopt if
// the reflection-law point is not visible and lit.
std::optional<Eigen::Vector2d> PredictHighlight(const MirrorSphere& sphere, const ViewModel& view,
                                                const Eigen::Vector3d& light,
                                                bool light_at_infinity);

}  // namespace pif
