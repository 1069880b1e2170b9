#include "tracker/near_light.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace pif {
namespace {

constexpr double kDeg = M_PI / 180.0;

double SmoothStep(double x) {
  x = std::clamp(x, 0.0, 1.0);
  return x * x * (3.0 - 2.0 * x);
}

NearLightMaps EmptyMaps(const Camera& camera) {
  NearLightMaps m;
  m.width = camera.width_px, m.height = camera.height_px;
  const size_t n = static_cast<size_t>(m.width) * m.height;
  m.dir_x.assign(n, 0.f), m.dir_y.assign(n, 0.f), m.dir_z.assign(n, 0.f);
  m.factor_per_m2.assign(n, 0.f), m.distance_m.assign(n, 0.f);
  return m;
}

void Store(const PointLight& p, size_t i, NearLightMaps* m) {
  m->dir_x[i] = static_cast<float>(p.dir_in_cam.x());
  m->dir_y[i] = static_cast<float>(p.dir_in_cam.y());
  m->dir_z[i] = static_cast<float>(p.dir_in_cam.z());
  m->factor_per_m2[i] = static_cast<float>(p.factor_per_m2);
  m->distance_m[i] = static_cast<float>(p.distance_m);
}

}  // namespace

double SpotCone::Factor(const Eigen::Vector3d& dir_from_light) const {
  const double cos_inner = std::cos(inner_deg * kDeg), cos_outer = std::cos(outer_deg * kDeg);
  return SmoothStep((dir_from_light.dot(axis_in_cam) - cos_outer) / (cos_inner - cos_outer));
}

bool SpotCone::Check(std::string* why) const {
  if (!(std::abs(axis_in_cam.norm() - 1) < 1e-6)) return *why = "cone axis must be unit", false;
  if (!(inner_deg >= 0 && inner_deg < outer_deg && outer_deg <= 180))
    return *why = "cone angles must satisfy 0 <= inner < outer <= 180 degrees", false;
  return true;
}

PointLight LightAtPoint(const NearLight& light, const Eigen::Vector3d& point_in_cam) {
  PointLight p;
  const Eigen::Vector3d to_light = light.position_in_cam - point_in_cam;
  p.distance_m = to_light.norm();
  if (!(p.distance_m > 0)) return p;
  p.dir_in_cam = to_light / p.distance_m;
  const double cone = light.cone ? light.cone->Factor(-p.dir_in_cam) : 1.0;
  p.factor_per_m2 = light.relative_power * cone / (p.distance_m * p.distance_m);
  return p;
}

double RelativePowerFromMatte(double frame_intensity, double reference_intensity,
                              const NearLight& light, const Eigen::Vector3d& matte_center_in_cam) {
  if (!(reference_intensity > 0)) throw std::invalid_argument("matte reference intensity <= 0");
  double cone = 1.0;
  if (light.cone)
    cone = light.cone->Factor((matte_center_in_cam - light.position_in_cam).normalized());
  if (!(cone > 1e-6)) return 0;  // the matte sphere is outside the cone: nothing to compare
  return frame_intensity / reference_intensity / cone;
}

NearLightMaps NearLightMapsOnPlane(const Camera& camera, const Plane& table_in_cam,
                                   const NearLight& light) {
  NearLightMaps m = EmptyMaps(camera);
  const Eigen::Vector3d& n = table_in_cam.normal_in_cam;
  for (int y = 0; y < m.height; ++y) {
    for (int x = 0; x < m.width; ++x) {
      const ViewRay ray = PixelToRay(camera, Eigen::Vector2d(x, y));
      // n . (o + t d) = -distance.
      const double nd = n.dot(ray.dir_in_cam);
      if (!(std::abs(nd) > 1e-12)) continue;
      const double t = (-table_in_cam.distance - n.dot(ray.origin_in_cam)) / nd;
      if (!(t > 0)) continue;
      Store(LightAtPoint(light, ray.origin_in_cam + t * ray.dir_in_cam),
            static_cast<size_t>(y) * m.width + x, &m);
    }
  }
  return m;
}

NearLightMaps NearLightMapsFromDepth(const Camera& camera, const std::vector<float>& depth_z_m,
                                     const NearLight& light) {
  NearLightMaps m = EmptyMaps(camera);
  if (depth_z_m.size() != m.dir_x.size())
    throw std::invalid_argument("depth map size differs from the camera's");
  for (int y = 0; y < m.height; ++y) {
    for (int x = 0; x < m.width; ++x) {
      const size_t i = static_cast<size_t>(y) * m.width + x;
      const double z = depth_z_m[i];
      if (!(z > 0)) continue;  // also NaN
      const ViewRay ray = PixelToRay(camera, Eigen::Vector2d(x, y));
      Eigen::Vector3d point;
      if (camera.projection == Projection::kOrthographic) {
        point = Eigen::Vector3d(ray.origin_in_cam.x(), ray.origin_in_cam.y(), z);
      } else {
        point = ray.dir_in_cam * (z / ray.dir_in_cam.z());
      }
      Store(LightAtPoint(light, point), i, &m);
    }
  }
  return m;
}

}  // namespace pif
