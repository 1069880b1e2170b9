#include "geometry/mirror_sphere.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

#include "geometry/mirror_point.h"

namespace pif {

std::optional<double> RaySphereDistance(const Eigen::Vector3d& origin, const Eigen::Vector3d& dir,
                                        const Eigen::Vector3d& center, double radius, double t_min,
                                        double t_max) {
  const Eigen::Vector3d oc = origin - center;
  const double b = oc.dot(dir);
  const double q = oc.squaredNorm() - radius * radius;
  const double disc = b * b - q;
  if (disc < 0) return std::nullopt;
  const double s = std::sqrt(disc);
  double t = -b - s;
  if (t <= t_min) t = -b + s;
  if (t <= t_min || t >= t_max) return std::nullopt;
  return t;
}

std::optional<MirrorReflection> ReflectViewRay(const Eigen::Vector3d& origin,
                                               const Eigen::Vector3d& dir,
                                               const MirrorSphere& sphere) {
  const Eigen::Vector3d v = dir.normalized();
  const std::optional<double> t = RaySphereDistance(origin, v, sphere.center_in_cam, sphere.radius);
  if (!t) return std::nullopt;
  MirrorReflection r;
  r.point_in_cam = origin + *t * v;
  r.normal_in_cam = (r.point_in_cam - sphere.center_in_cam).normalized();
  r.light_dir_in_cam = (v - 2 * v.dot(r.normal_in_cam) * r.normal_in_cam).normalized();
  r.cos_incidence = -v.dot(r.normal_in_cam);
  return r;
}

Eigen::Vector3d OrthographicLightDir(const Eigen::Vector2d& highlight_px,
                                     const Eigen::Vector2d& circle_center_px, double radius_px) {
  Eigen::Vector2d xy = (highlight_px - circle_center_px) / radius_px;
  if (xy.norm() > 1) xy.normalize();
  // Normal towards the camera (-z); the view direction is +z.
  const Eigen::Vector3d n(xy.x(), xy.y(), -std::sqrt(std::max(0.0, 1 - xy.squaredNorm())));
  const Eigen::Vector3d v = Eigen::Vector3d::UnitZ();
  return (v - 2 * v.dot(n) * n).normalized();
}

MirrorPointSolution SolveMirrorPoint(const MirrorSphere& sphere, const RayEnd& eye,
                                     const RayEnd& light) {
  MirrorPointSolution s;
  const Eigen::Vector3d& c = sphere.center_in_cam;
  const Eigen::Vector3d l = light.at_infinity ? light.v : Eigen::Vector3d(light.v - c);
  const Eigen::Vector3d e = eye.at_infinity ? eye.v : Eigen::Vector3d(eye.v - c);
  if (!light.at_infinity && l.norm() <= sphere.radius) return s;  // light inside the sphere
  internal::MirrorPlane<double> p;
  if (!internal::MakeMirrorPlane<double>(c, sphere.radius, eye.v, eye.at_infinity, light.v,
                                         light.at_infinity, &p)) {
    // On the axis: the light straight behind the eye gives the point facing the eye; straight
    // behind the sphere gives none (a ring at the limb).
    if (l.dot(e) <= 0) return s;
    s.normal_in_cam = e.normalized();
  } else {
    double t0 = 0, fprime = 0;
    internal::SolveMirrorAngle(p, &t0, &fprime);
    s.t_rad = t0;
    s.normal_in_cam = std::cos(t0) * p.a + std::sin(t0) * p.b;
  }
  s.point_in_cam = c + sphere.radius * s.normal_in_cam;
  const Eigen::Vector3d to_eye = eye.at_infinity ? eye.v : Eigen::Vector3d(eye.v - s.point_in_cam);
  const Eigen::Vector3d to_light =
      light.at_infinity ? light.v : Eigen::Vector3d(light.v - s.point_in_cam);
  constexpr double kGrazingCos = 1e-9;  // below: on the limb or horizon, not a usable highlight
  if (s.normal_in_cam.dot(to_eye.normalized()) <= kGrazingCos) {
    s.status = MirrorPointStatus::kBeyondLimb;
  } else if (s.normal_in_cam.dot(to_light.normalized()) <= kGrazingCos) {
    s.status = MirrorPointStatus::kUnlit;
  } else {
    s.status = MirrorPointStatus::kOk;
  }
  return s;
}

std::optional<Eigen::Vector3d> MirrorPoint(const Eigen::Vector3d& center, double radius,
                                           const Eigen::Vector3d& eye,
                                           const Eigen::Vector3d& light) {
  const MirrorPointSolution s =
      SolveMirrorPoint({center, radius}, RayEnd::Point(eye), RayEnd::Point(light));
  if (s.status == MirrorPointStatus::kNoHighlight) return std::nullopt;
  return s.point_in_cam;
}

}  // namespace pif
