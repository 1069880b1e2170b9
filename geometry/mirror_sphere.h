#pragma once
// Ray-sphere and mirror-sphere geometry, on plain Eigen inputs: the one copy the synthetic camera
// renders with, calibration predicts with and the tracker inverts. Camera frame (OpenCV: x right, y
// down, z forward; metres) where the names say so; the math holds in any one frame. The inverse
// model (highlight pixel -> view ray -> sphere point
// -> normal -> reflected ray = direction to the light) and the forward model (light -> the sphere
// point where the reflection law holds, Alhazen's problem, solved in the plane of eye, centre and
// light).

#include <Eigen/Core>
#include <limits>
#include <optional>

namespace pif {

// A calibration sphere as the tracker sees it.
struct MirrorSphere {
  Eigen::Vector3d center_in_cam = Eigen::Vector3d::Zero();  // metres
  double radius = 0;                                        // metres
};

// The reflection of one view ray on a sphere.
struct MirrorReflection {
  Eigen::Vector3d point_in_cam = Eigen::Vector3d::Zero();      // where the ray meets the sphere
  Eigen::Vector3d normal_in_cam = Eigen::Vector3d::Zero();     // unit outward normal there
  Eigen::Vector3d light_dir_in_cam = Eigen::Vector3d::Zero();  // unit reflected ray, to the light
  double cos_incidence = 0;  // cosine between the normal and the direction back to the eye
};

// The nearest distance t in (t_min, t_max) at which the ray origin + t dir (dir unit) meets the
// sphere (centre, radius), all in one frame: the entry, or from inside the exit; nullopt if none.
std::optional<double> RaySphereDistance(const Eigen::Vector3d& origin, const Eigen::Vector3d& dir,
                                        const Eigen::Vector3d& center, double radius,
                                        double t_min = 0,
                                        double t_max = std::numeric_limits<double>::infinity());

// Reflects the view ray (origin, dir) on the sphere: l = v - 2 (v.n) n. nullopt if the ray misses.
std::optional<MirrorReflection> ReflectViewRay(const Eigen::Vector3d& origin,
                                               const Eigen::Vector3d& dir,
                                               const MirrorSphere& sphere);

// The orthographic shortcut of the classic Highlight-RTI tools: the camera looks along +z and the
// highlight's offset from the sphere's image circle centre, over the radius in pixels, is the
// normal's (x, y). Returns the unit light direction in the camera frame; an offset beyond the rim
// is clamped to the rim.
Eigen::Vector3d OrthographicLightDir(const Eigen::Vector2d& highlight_px,
                                     const Eigen::Vector2d& circle_center_px, double radius_px);

// One end of the reflection: a point (the camera centre, a near light) or a direction to infinity
// (an orthographic camera, a far light), in the camera frame.
struct RayEnd {
  Eigen::Vector3d v = Eigen::Vector3d::Zero();  // position (metres) or unit direction
  bool at_infinity = false;                     // true: v is a direction from the scene to it

  static RayEnd Point(const Eigen::Vector3d& p) { return {p, false}; }
  static RayEnd Direction(const Eigen::Vector3d& d) { return {d.normalized(), true}; }
};

// Why the forward model found no highlight.
enum class MirrorPointStatus {
  kOk,
  kNoHighlight,  // the light is behind the sphere as the eye sees it (no reflection-law point)
  kBeyondLimb,   // the point exists but is on the far side of the limb (not visible)
  kUnlit,        // the point is visible but the light is below its horizon (inside the sphere)
};

// The solution of the forward model in the plane of eye, centre and light.
struct MirrorPointSolution {
  MirrorPointStatus status = MirrorPointStatus::kNoHighlight;
  Eigen::Vector3d point_in_cam = Eigen::Vector3d::Zero();   // the highlight point on the sphere
  Eigen::Vector3d normal_in_cam = Eigen::Vector3d::Zero();  // its unit normal
  double t_rad = 0;  // angle of the normal from the direction to the eye, in that plane
};

// The point on the sphere where a ray from `eye` reflects to `light` (the reflection law), by
// bisection on the normal's angle between the directions to the eye and to the light.
MirrorPointSolution SolveMirrorPoint(const MirrorSphere& sphere, const RayEnd& eye,
                                     const RayEnd& light);
// The same for an eye and a light at finite points, all in any one frame (metres): the point
// whether or not it is visible; nullopt when there is none (the light inside the sphere, or
// straight behind it).
std::optional<Eigen::Vector3d> MirrorPoint(const Eigen::Vector3d& center, double radius,
                                           const Eigen::Vector3d& eye,
                                           const Eigen::Vector3d& light);

}  // namespace pif
