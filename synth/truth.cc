#include "synth/truth.h"

#include <cmath>
#include <nlohmann/json.hpp>
#include <optional>
#include <stdexcept>

#include "geometry/mirror_sphere.h"
#include "geometry/sphere_image.h"
#include "synth/scene_json.h"

namespace pif {

namespace {

// Points on the circle where the camera's rays touch the sphere (the silhouette), table frame.
std::vector<Eigen::Vector3d> SilhouetteCircle(const Eigen::Vector3d& c, double r,
                                              const Eigen::Vector3d& eye, int count) {
  const Eigen::Vector3d v = eye - c;
  const double d2 = v.squaredNorm();
  const Eigen::Vector3d center = c + (r * r / d2) * v;
  const double rho = r * std::sqrt(d2 - r * r) / std::sqrt(d2);
  const Eigen::Vector3d axis = v.normalized();
  const Eigen::Vector3d a = axis.unitOrthogonal(), b = axis.cross(a);
  std::vector<Eigen::Vector3d> points;
  for (int k = 0; k < count; ++k) {
    const double phi = 2 * M_PI * k / count;
    points.push_back(center + rho * (std::cos(phi) * a + std::sin(phi) * b));
  }
  return points;
}

// Fraction of sample points of the sphere's visible cap hidden from the eye by the hand.
double HandOcclusion(const Renderer& renderer, const SphereObject& s, const HandState& hand) {
  if (!hand.active) return 0.0;
  const Eigen::Vector3d eye = renderer.eye_in_table();
  const Eigen::Vector3d axis = (eye - s.center_in_table).normalized();
  const Eigen::Vector3d a = axis.unitOrthogonal(), b = axis.cross(a);
  int hidden = 0, total = 0;
  for (int i = 0; i <= 4; ++i) {
    for (int k = 0; k < (i == 0 ? 1 : 8); ++k) {
      const double polar = 0.9 * (M_PI / 2) * i / 4, phi = 2 * M_PI * k / 8;
      const Eigen::Vector3d n =
          std::cos(polar) * axis + std::sin(polar) * (std::cos(phi) * a + std::sin(phi) * b);
      const Eigen::Vector3d p = s.center_in_table + s.radius * n;
      PrimHit h;
      const Eigen::Vector3d d = p - eye;
      const Ray ray{eye, d.normalized()};
      hidden +=
          IntersectCapsule(ray, hand.a_in_table, hand.b_in_table, hand.radius, 0.0, d.norm(), &h);
      ++total;
    }
  }
  return static_cast<double>(hidden) / total;
}

}  // namespace

SceneTruth ComputeSceneTruth(const Renderer& renderer) {
  const Scene& scene = renderer.scene();
  SceneTruth t;
  t.camera = renderer.camera();
  t.cam_from_table = scene.cam_from_table;
  t.table_normal_in_cam = scene.cam_from_table.linear() * Eigen::Vector3d::UnitZ();
  t.table_d_in_cam = -t.table_normal_in_cam.dot(scene.cam_from_table.translation());
  for (const SphereObject& s : scene.spheres) {
    SphereTruth st;
    st.name = s.name;
    st.kind = s.kind;
    st.center_in_table = s.center_in_table;
    st.center_in_cam = scene.cam_from_table * s.center_in_table;
    st.radius = s.radius;
    const std::optional<Ellipse> ellipse =
        SphereImageEllipse(t.camera.K(), st.center_in_cam, s.radius);
    if (!ellipse || !(st.center_in_cam.z() > s.radius))
      throw std::invalid_argument("sphere '" + s.name +
                                  "' must lie entirely in front of the camera");
    st.ellipse = *ellipse;
    st.center_px = ProjectToPixel(t.camera, st.center_in_cam);
    for (const Eigen::Vector3d& p :
         SilhouetteCircle(s.center_in_table, s.radius, renderer.eye_in_table(), 72)) {
      st.silhouette_px.push_back(ProjectToPixel(t.camera, scene.cam_from_table * p));
    }
    t.spheres.push_back(st);
  }
  return t;
}

FrameTruth ComputeFrameTruth(const Renderer& renderer, const LightPath& path, int frame) {
  const Scene& scene = renderer.scene();
  const Lighting lighting = renderer.FrameLighting(path, frame);
  FrameTruth f;
  f.index = frame;
  f.timestamp_s = path.FrameTime(frame);
  f.exposure_s = scene.sensor.exposure_s;
  const LightState mid = path.At(f.timestamp_s + 0.5 * f.exposure_s);
  f.light_in_table = mid.position_in_table;
  f.light_in_cam = scene.cam_from_table * mid.position_in_table;
  f.aim_in_table = mid.aim_in_table;
  for (const LightState& s : lighting.samples)
    f.blur_positions_in_table.push_back(s.position_in_table);
  f.hand_active = lighting.hand.active;
  f.hand_sphere = lighting.hand.active ? lighting.hand.sphere : -1;
  const Eigen::Vector3d eye = renderer.eye_in_table();
  for (const SphereObject& s : scene.spheres) {
    SphereFrameTruth st;
    st.light_dir_in_table = (f.light_in_table - s.center_in_table).normalized();
    st.light_dir_in_cam = scene.cam_from_table.linear() * st.light_dir_in_table;
    st.has_highlight = s.kind == SphereKind::kMirror || s.kind == SphereKind::kGlossyBlack;
    const std::optional<Eigen::Vector3d> mirror_point =
        st.has_highlight ? MirrorPoint(s.center_in_table, s.radius, eye, f.light_in_table)
                         : std::nullopt;
    if (mirror_point) {  // none: the light inside the sphere or straight behind it
      const Eigen::Vector3d p = *mirror_point;
      const Eigen::Vector3d n = (p - s.center_in_table).normalized();
      const Eigen::Vector3d p_off = p + 1e-6 * n;
      st.highlight_in_table = p;
      st.highlight_px = ProjectToPixel(renderer.camera(), scene.cam_from_table * p);
      st.highlight_pinhole_px = ProjectPinhole(renderer.camera(), scene.cam_from_table * p);
      st.highlight_visible = n.dot(eye - p) > 0.0 && n.dot(f.light_in_table - p) > 0.0 &&
                             !renderer.Blocked(p_off, eye, lighting.hand) &&
                             !renderer.Blocked(p_off, f.light_in_table, lighting.hand);
    }
    st.hand_occluded = HandOcclusion(renderer, s, lighting.hand);
    f.spheres.push_back(st);
  }
  return f;
}

namespace {

nlohmann::json Vec(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }
nlohmann::json Vec(const Eigen::Vector2d& v) { return {v.x(), v.y()}; }

nlohmann::json Matrix4(const Eigen::Isometry3d& m) {
  nlohmann::json rows = nlohmann::json::array();
  for (int r = 0; r < 4; ++r) {
    rows.push_back({m.matrix()(r, 0), m.matrix()(r, 1), m.matrix()(r, 2), m.matrix()(r, 3)});
  }
  return rows;
}

}  // namespace

nlohmann::json TruthToJson(const SceneTruth& t) {
  nlohmann::json j;
  j["format"] = "pif-synth-truth/1";
  j["camera"] = CameraToJson(t.camera);
  j["cam_from_table"] = Matrix4(t.cam_from_table);
  j["table_plane_in_cam"] = {{"normal", Vec(t.table_normal_in_cam)}, {"d", t.table_d_in_cam}};
  for (const SphereTruth& s : t.spheres) {
    nlohmann::json sj = {{"name", s.name},
                         {"kind", SphereKindName(s.kind)},
                         {"center_in_table", Vec(s.center_in_table)},
                         {"center_in_cam", Vec(s.center_in_cam)},
                         {"radius", s.radius},
                         {"center_px", Vec(s.center_px)},
                         {"ellipse_pinhole",
                          {{"center_px", Vec(s.ellipse.center_px)},
                           {"semi_major_px", s.ellipse.semi_major_px},
                           {"semi_minor_px", s.ellipse.semi_minor_px},
                           {"angle_rad", s.ellipse.angle_rad}}}};
    nlohmann::json sil = nlohmann::json::array();
    for (const Eigen::Vector2d& p : s.silhouette_px) sil.push_back(Vec(p));
    sj["silhouette_px"] = sil;
    j["spheres"].push_back(sj);
  }
  j["frames"] = nlohmann::json::array();
  for (const FrameTruth& f : t.frames) {
    nlohmann::json fj = {{"index", f.index},
                         {"file", ""},
                         {"timestamp_s", f.timestamp_s},
                         {"exposure_s", f.exposure_s},
                         {"light_in_table", Vec(f.light_in_table)},
                         {"light_in_cam", Vec(f.light_in_cam)},
                         {"aim_in_table", Vec(f.aim_in_table)},
                         {"hand_active", f.hand_active},
                         {"hand_sphere", f.hand_sphere}};
    for (const Eigen::Vector3d& p : f.blur_positions_in_table)
      fj["blur_positions_in_table"].push_back(Vec(p));
    for (const SphereFrameTruth& s : f.spheres) {
      nlohmann::json sj = {{"light_dir_in_table", Vec(s.light_dir_in_table)},
                           {"light_dir_in_cam", Vec(s.light_dir_in_cam)},
                           {"hand_occluded", s.hand_occluded}};
      if (s.has_highlight) {
        sj["highlight_visible"] = s.highlight_visible;
        sj["highlight_in_table"] = Vec(s.highlight_in_table);
        sj["highlight_px"] = Vec(s.highlight_px);
        sj["highlight_pinhole_px"] = Vec(s.highlight_pinhole_px);
      }
      fj["spheres"].push_back(sj);
    }
    j["frames"].push_back(fj);
  }
  return j;
}

}  // namespace pif
