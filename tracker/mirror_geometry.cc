#include "tracker/mirror_geometry.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

#include "tracker/mirror_point.h"

namespace pif {

std::optional<Eigen::Vector3d> IntersectRaySphere(const Eigen::Vector3d& origin,
                                                  const Eigen::Vector3d& dir,
                                                  const MirrorSphere& sphere) {
  const Eigen::Vector3d u = dir.normalized();
  const Eigen::Vector3d oc = origin - sphere.center_in_cam;
  const double b = oc.dot(u);
  const double c = oc.squaredNorm() - sphere.radius * sphere.radius;
  const double disc = b * b - c;
  if (disc < 0) return std::nullopt;
  const double sq = std::sqrt(disc);
  double t = -b - sq;
  if (t < 0) t = -b + sq;
  if (t < 0) return std::nullopt;
  return origin + t * u;
}

std::optional<MirrorReflection> ReflectViewRay(const Eigen::Vector3d& origin,
                                               const Eigen::Vector3d& dir,
                                               const MirrorSphere& sphere) {
  const std::optional<Eigen::Vector3d> hit = IntersectRaySphere(origin, dir, sphere);
  if (!hit) return std::nullopt;
  MirrorReflection r;
  const Eigen::Vector3d v = dir.normalized();
  r.point_in_cam = *hit;
  r.normal_in_cam = (*hit - sphere.center_in_cam).normalized();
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

}  // namespace pif
