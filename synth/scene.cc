#include "synth/scene.h"

#include <algorithm>
#include <cmath>
#include <set>
#include <tuple>

namespace pif {

Material MaterialOfKind(SphereKind kind) {
  Material m;
  switch (kind) {
    case SphereKind::kMirror:  // chrome: a 0.9 mirror, nothing diffuse
      m.albedo.setZero();
      m.mirror = 0.9;
      break;
    case SphereKind::kGlossyBlack:  // black lacquer: dark, a sharp lobe, a 4% Fresnel mirror
      m.albedo.setConstant(0.03);
      m.specular = 0.3;
      m.shininess = 400.0;
      m.mirror = 0.04;
      break;
    case SphereKind::kMatteWhite:  // a Lambertian white
      m.albedo.setConstant(0.85);
      break;
    case SphereKind::kDiffuse:
    case SphereKind::kUnknown:
      break;
  }
  return m;
}

namespace {

bool Fail(std::string* why, const std::string& message) {
  *why = message;
  return false;
}

// The camera's rules for a scene (the JSON names the fields camera.width, camera.fx, ...).
bool CheckCamera(const Camera& c, std::string* why) {
  if (c.width_px < 8 || c.height_px < 8 || c.width_px > 8192 || c.height_px > 8192)
    return Fail(why, "camera.width and camera.height must be in [8, 8192] pixels");
  if (c.projection != Projection::kPerspective)
    return Fail(why, "camera: the synthetic camera is perspective");
  if (!(c.fx_px > 0) || !(c.fy_px > 0))
    return Fail(why, "camera.fx and camera.fy must be positive (pixels)");
  bool finite = std::isfinite(c.cx_px) && std::isfinite(c.cy_px);
  for (double k : c.distortion) finite = finite && std::isfinite(k);
  if (!finite) return Fail(why, "camera.cx, cy and distortion coefficients must be finite");
  return true;
}

bool MaterialOk(const Material& m) {
  return (m.albedo.array() >= 0).all() && (m.albedo.array() <= 1).all() && m.specular >= 0 &&
         m.specular <= 1 && m.shininess >= 1 && m.mirror >= 0 && m.mirror <= 1;
}

}  // namespace

bool Scene::Check(std::string* why) const {
  if (!CheckCamera(camera, why)) return false;
  std::set<std::string> names;
  for (const SphereObject& s : spheres) {
    if (!(s.radius > 0)) return Fail(why, "spheres[].radius must be positive (metres): " + s.name);
    if (!names.insert(s.name).second) return Fail(why, "object names must be unique: " + s.name);
    if (!MaterialOk(s.material)) return Fail(why, "material out of range in sphere " + s.name);
    const Eigen::Vector3d c = cam_from_table * s.center_in_table;
    if (!(c.z() > s.radius * 1.01))
      return Fail(why, "sphere must be in front of the camera: " + s.name);
  }
  for (const BoxObject& b : boxes) {
    if (!(b.half_size.array() > 0).all())
      return Fail(why, "boxes[].half_size must be positive: " + b.name);
    if (!names.insert(b.name).second) return Fail(why, "object names must be unique: " + b.name);
    if (!MaterialOk(b.material)) return Fail(why, "material out of range in box " + b.name);
  }
  for (const ReliefObject& r : reliefs) {
    if (!(r.half_size.array() > 0).all())
      return Fail(why, "reliefs[].half_size must be positive: " + r.name);
    if (!names.insert(r.name).second) return Fail(why, "object names must be unique: " + r.name);
    for (const ReliefBump& b : r.bumps) {
      if (!(b.sigma > 0)) return Fail(why, "reliefs[].bumps[].sigma must be positive: " + r.name);
    }
  }
  if (spheres.size() + boxes.size() + reliefs.size() > 63)
    return Fail(why, "at most 63 objects (spheres, boxes and reliefs together)");
  const HandheldLight& l = light;
  if (!(l.distance_min_m > 0.05) || !(l.distance_max_m >= l.distance_min_m))
    return Fail(why, "light.distance_min_m must exceed 0.05 m and not exceed distance_max_m");
  if (!(l.elevation_min_deg > 0) || !(l.elevation_max_deg <= 90) ||
      !(l.elevation_min_deg <= l.elevation_max_deg))
    return Fail(why,
                "light elevations must satisfy 0 < elevation_min_deg <= elevation_max_deg <= 90");
  if (!(l.cone_inner_deg >= 0) || !(l.cone_outer_deg > l.cone_inner_deg) || l.cone_outer_deg > 90)
    return Fail(why, "light cone must satisfy 0 <= cone_inner_deg < cone_outer_deg <= 90");
  if (!(l.fps > 0)) return Fail(why, "light.fps must be positive");
  if (!(l.emitter_radius_m > 0)) return Fail(why, "light.emitter_radius_m must be positive");
  if (!(sensor.exposure_s > 0) || sensor.exposure_s > 1.0 / l.fps)
    return Fail(why, "sensor.exposure_s must be positive and at most one frame time (1/fps)");
  if (sensor.bit_depth < 8 || sensor.bit_depth > 16)
    return Fail(why, "sensor.bit_depth must be in [8, 16]");
  if (sensor.black_level_dn < 0 || sensor.black_level_dn >= (1 << sensor.bit_depth) / 2)
    return Fail(why, "sensor.black_level_dn must be in [0, 2^bit_depth / 2)");
  if (sensor.response != "linear" && sensor.response != "srgb" && sensor.response != "gamma")
    return Fail(why, "sensor.response must be linear, srgb or gamma");
  if (!(sensor.gamma > 0)) return Fail(why, "sensor.gamma must be positive");
  if (!(sensor.full_well_e > 0) || !(sensor.electrons_per_unit > 0) || sensor.read_noise_e < 0)
    return Fail(why,
                "sensor.full_well_e and electrons_per_unit must be positive, read_noise_e >= 0");
  if (sensor.bayer != "RGGB" && sensor.bayer != "BGGR" && sensor.bayer != "GRBG" &&
      sensor.bayer != "GBRG")
    return Fail(why, "sensor.bayer must be RGGB, BGGR, GRBG or GBRG");
  if (nuisances.blur_samples < 1 || nuisances.blur_samples > 16)
    return Fail(why, "nuisances.blur_samples must be in [1, 16]");
  if (frames < 1 || frames > 100000) return Fail(why, "frames must be in [1, 100000]");
  return true;
}

Camera Scene::EffectiveCamera() const {
  Camera c = camera;
  if (!nuisances.distortion) c.distortion = {};
  return c;
}

Eigen::Isometry3d LookAt(const Eigen::Vector3d& eye, const Eigen::Vector3d& target) {
  const Eigen::Vector3d z = (target - eye).normalized();  // camera forward
  Eigen::Vector3d up = Eigen::Vector3d::UnitY();
  if (std::abs(z.dot(up)) > 0.999) up = Eigen::Vector3d::UnitX();
  const Eigen::Vector3d x = z.cross(up).normalized();  // image right
  const Eigen::Vector3d y = z.cross(x);                // image down (table +y appears up)
  Eigen::Matrix3d table_from_cam_r;
  table_from_cam_r.col(0) = x;
  table_from_cam_r.col(1) = y;
  table_from_cam_r.col(2) = z;
  Eigen::Isometry3d table_from_cam = Eigen::Isometry3d::Identity();
  table_from_cam.linear() = table_from_cam_r;
  table_from_cam.translation() = eye;
  return table_from_cam.inverse();
}

Scene DefaultScene() {
  Scene s;
  s.camera.distortion = {-0.12, 0.05, 0.0005, -0.0003, 0.0};  // k1 k2 p1 p2 k3
  s.cam_from_table = LookAt({0.0, -0.35, 0.5}, {0.0, 0.02, 0.0});
  auto sphere = [&](const char* name, SphereKind kind, Eigen::Vector3d c, double r) {
    SphereObject o;
    o.name = name;
    o.kind = kind;
    o.center_in_table = c;
    o.radius = r;
    o.material = MaterialOfKind(kind);
    s.spheres.push_back(o);
  };
  sphere("mirror", SphereKind::kMirror, {-0.12, 0.06, 0.03}, 0.03);
  sphere("glossy_black", SphereKind::kGlossyBlack, {0.12, 0.06, 0.03}, 0.03);
  sphere("matte_white", SphereKind::kMatteWhite, {0.0, 0.14, 0.025}, 0.025);
  sphere("red_ball", SphereKind::kDiffuse, {0.07, -0.09, 0.04}, 0.04);
  s.spheres.back().material.albedo = {0.7, 0.12, 0.1};
  s.spheres.back().material.specular = 0.1;
  BoxObject blue;
  blue.name = "blue_box";
  blue.center_in_table = {-0.15, -0.09, 0.035};
  blue.half_size = {0.04, 0.03, 0.035};
  blue.yaw_rad = 0.4;
  blue.material.albedo = {0.1, 0.2, 0.6};
  blue.material.specular = 0.1;
  s.boxes.push_back(blue);
  BoxObject green = blue;
  green.name = "green_box";
  green.center_in_table = {0.2, -0.08, 0.02};
  green.half_size = {0.03, 0.05, 0.02};
  green.yaw_rad = -0.2;
  green.material.albedo = {0.15, 0.5, 0.15};
  s.boxes.push_back(green);
  ReliefObject relief;
  relief.name = "relief";
  relief.center_in_table = {-0.02, 0.02};
  relief.half_size = {0.045, 0.045};
  relief.bumps = {{{-0.015, -0.01}, 0.01, 0.008},
                  {{0.02, 0.015}, 0.007, 0.006},
                  {{0.01, -0.02}, 0.012, -0.0015}};
  relief.material.albedo = {0.8, 0.78, 0.7};
  s.reliefs.push_back(relief);
  s.light.target_in_table = {0.0, 0.02, 0.03};
  return s;
}

std::vector<std::pair<double, std::string>> SphereRadiiAndKinds(const Scene& scene) {
  const Camera camera = scene.EffectiveCamera();
  std::vector<std::tuple<double, double, std::string>> spheres;  // image x, radius m, kind
  for (const auto& s : scene.spheres) {
    const Eigen::Vector3d c = scene.cam_from_table * s.center_in_table;
    const char* kind = SphereKindName(RigKindOf(s.kind));
    spheres.emplace_back(ProjectToPixel(camera, c).x(), s.radius, kind);
  }
  std::sort(spheres.begin(), spheres.end());
  std::vector<std::pair<double, std::string>> out;
  for (const auto& [x, r, kind] : spheres) out.emplace_back(r, kind);
  return out;
}

}  // namespace pif
