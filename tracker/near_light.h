#pragma once
// Per-pixel light for a near (handheld) light. A light 0.5 m away is seen from different table
// points in directions up to tens of degrees apart, and its irradiance falls as 1/r^2 and with the
// spot's cone: one direction per frame is not enough. For each pixel's 3-D point (on the table
// plane or from a depth map) this gives the unit direction to the light, the distance and an
// intensity factor cone / r^2, scaled by the light's power relative to the calibration's matte
// reference (MatteLightIntensity of this frame over that of the reference frame), so frames lit
// from different distances and with different aims can be normalised to one light.

#include <Eigen/Core>
#include <optional>
#include <string>
#include <vector>

#include "geometry/camera.h"
#include "geometry/sphere_image.h"

namespace pif {

// The spot's angular profile: full intensity inside `inner_deg` of its axis, a smoothstep to zero
// at `outer_deg` (the usual LED spotlight; measured or given by the user).
struct SpotCone {
  Eigen::Vector3d axis_in_cam = Eigen::Vector3d::UnitZ();  // unit, from the light along its aim
  double inner_deg = 25;
  double outer_deg = 45;

  // The relative intensity towards `dir_from_light` (unit, from the light), in [0, 1].
  double Factor(const Eigen::Vector3d& dir_from_light) const;
  // Names the violated rule in `why`.
  bool Check(std::string* why) const;
};

// A near light in one frame.
struct NearLight {
  Eigen::Vector3d position_in_cam = Eigen::Vector3d::Zero();  // metres
  std::optional<SpotCone> cone;                               // none: isotropic
  double relative_power = 1;  // this frame's matte intensity over the reference frame's
};

// The light at one surface point.
struct PointLight {
  Eigen::Vector3d dir_in_cam = Eigen::Vector3d::UnitZ();  // unit, from the point to the light
  double distance_m = 0;
  double factor_per_m2 = 0;  // relative_power * cone / distance^2 (1/m^2): irradiance over the
                             // reference light's intensity, before the cosine of the surface
};

// The light at a point in the camera frame.
PointLight LightAtPoint(const NearLight& light, const Eigen::Vector3d& point_in_cam);

// relative_power from the matte sphere: `frame_intensity` (MatteLightIntensity of this frame) over
// `reference_intensity` (rig.json's matte reference), divided by the cone factor towards the matte
// sphere's centre (MatteLightIntensity measures the light in that direction only).
double RelativePowerFromMatte(double frame_intensity, double reference_intensity,
                              const NearLight& light, const Eigen::Vector3d& matte_center_in_cam);

// Per-pixel light maps of one frame, row-major width x height; pixels whose ray misses the surface
// (above the horizon, no depth) have factor 0 and direction 0.
struct NearLightMaps {
  int width = 0, height = 0;
  std::vector<float> dir_x, dir_y, dir_z;  // unit direction to the light, camera frame
  std::vector<float> factor_per_m2;        // PointLight::factor_per_m2
  std::vector<float> distance_m;
};

// The maps for the surface given by the table plane (camera frame).
NearLightMaps NearLightMapsOnPlane(const Camera& camera, const Plane& table_in_cam,
                                   const NearLight& light);
// The maps for a depth map: `depth_z_m` (row-major, camera z in metres, <= 0 or NaN = none) of the
// camera's size.
NearLightMaps NearLightMapsFromDepth(const Camera& camera, const std::vector<float>& depth_z_m,
                                     const NearLight& light);

}  // namespace pif
