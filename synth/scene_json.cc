#include "synth/scene_json.h"

#include <algorithm>
#include <nlohmann/json.hpp>
#include <set>
#include <stdexcept>

#include "pif/io/atomic_file.h"

namespace pif {
namespace {

using nlohmann::json;

// Reads the keys of one JSON object into fields, remembering which keys were known.
class Reader {
 public:
  Reader(const json& j, std::string where) : j_(j), where_(std::move(where)) {
    if (!j_.is_object()) throw std::invalid_argument(where_ + " must be a JSON object");
  }
  template <typename T>
  void Get(const char* key, T* value) {
    known_.insert(key);
    if (!j_.contains(key)) return;
    try {
      *value = j_.at(key).get<T>();
    } catch (const json::exception&) {
      throw std::invalid_argument(where_ + "." + key + " has the wrong type");
    }
  }
  void Get(const char* key, Eigen::Vector3d* v) { GetVec<3>(key, v->data()); }
  void Get(const char* key, Eigen::Vector2d* v) { GetVec<2>(key, v->data()); }
  // The sub-object `key`, or null if absent.
  const json* Child(const char* key) {
    known_.insert(key);
    return j_.contains(key) ? &j_.at(key) : nullptr;
  }
  // Fails on a key nobody asked for.
  void Finish() const {
    for (auto it = j_.begin(); it != j_.end(); ++it) {
      if (!known_.count(it.key()))
        throw std::invalid_argument("unknown key " + where_ + "." + it.key());
    }
  }
  const std::string& where() const { return where_; }

 private:
  template <int N>
  void GetVec(const char* key, double* out) {
    known_.insert(key);
    if (!j_.contains(key)) return;
    const json& a = j_.at(key);
    if (!a.is_array() || a.size() != N ||
        !std::all_of(a.begin(), a.end(), [](const json& x) { return x.is_number(); }))
      throw std::invalid_argument(where_ + "." + key + " must be an array of " + std::to_string(N) +
                                  " numbers");
    for (int i = 0; i < N; ++i) out[i] = a[i].get<double>();
  }
  const json& j_;
  std::string where_;
  std::set<std::string> known_;
};

void ReadMaterial(const json& j, const std::string& where, Material* m) {
  Reader r(j, where);
  r.Get("albedo", &m->albedo);
  r.Get("specular", &m->specular);
  r.Get("shininess", &m->shininess);
  r.Get("mirror", &m->mirror);
  r.Finish();
}

json MaterialJson(const Material& m) {
  return {{"albedo", {m.albedo.x(), m.albedo.y(), m.albedo.z()}},
          {"specular", m.specular},
          {"shininess", m.shininess},
          {"mirror", m.mirror}};
}

json V(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }
json V(const Eigen::Vector2d& v) { return {v.x(), v.y()}; }

void ReadCamera(Reader& r, Scene* s) {
  Camera& c = s->camera;
  if (const json* j = r.Child("camera")) {
    Reader cr(*j, "camera");
    cr.Get("width", &c.width_px);
    cr.Get("height", &c.height_px);
    cr.Get("fx", &c.fx_px);
    cr.Get("fy", &c.fy_px);
    cr.Get("cx", &c.cx_px);
    cr.Get("cy", &c.cy_px);
    std::vector<double> dist;
    cr.Get("distortion", &dist);
    if (j->contains("distortion")) {
      if (dist.size() != 5)
        throw std::invalid_argument("camera.distortion must be [k1, k2, p1, p2, k3]");
      std::copy(dist.begin(), dist.end(), c.distortion.begin());
    }
    cr.Finish();
  }
  if (const json* j = r.Child("camera_pose")) {
    Reader pr(*j, "camera_pose");
    Eigen::Vector3d eye(0, -0.35, 0.5), target(0, 0, 0);
    pr.Get("eye_in_table", &eye);
    pr.Get("target_in_table", &target);
    std::vector<std::vector<double>> m;
    pr.Get("cam_from_table", &m);
    pr.Finish();
    if (j->contains("cam_from_table")) {
      if (m.size() < 3 || m[0].size() != 4 || m[1].size() != 4 || m[2].size() != 4)
        throw std::invalid_argument("camera_pose.cam_from_table must be a 4x4 (or 3x4) matrix");
      Eigen::Matrix3d rot;
      Eigen::Vector3d t;
      for (int i = 0; i < 3; ++i) {
        for (int k = 0; k < 3; ++k) rot(i, k) = m[i][k];
        t[i] = m[i][3];
      }
      if ((rot * rot.transpose() - Eigen::Matrix3d::Identity()).norm() > 1e-6 ||
          rot.determinant() < 0)
        throw std::invalid_argument("camera_pose.cam_from_table rotation is not a rotation");
      s->cam_from_table = Eigen::Isometry3d::Identity();
      s->cam_from_table.linear() = rot;
      s->cam_from_table.translation() = t;
    } else {
      s->cam_from_table = LookAt(eye, target);
    }
  }
}

void ReadObjects(Reader& r, Scene* s) {
  if (const json* j = r.Child("spheres")) {
    if (!j->is_array()) throw std::invalid_argument("spheres must be an array");
    s->spheres.clear();
    for (size_t i = 0; i < j->size(); ++i) {
      Reader o((*j)[i], "spheres[" + std::to_string(i) + "]");
      SphereObject so;
      std::string kind = "diffuse";
      o.Get("name", &so.name);
      o.Get("kind", &kind);
      if (!ParseSphereKind(kind, &so.kind))
        throw std::invalid_argument(o.where() +
                                    ".kind must be mirror, glossy_black, matte_white or diffuse");
      so.material = MaterialOfKind(so.kind);
      o.Get("center_in_table", &so.center_in_table);
      o.Get("radius", &so.radius);
      if (const json* m = o.Child("material"))
        ReadMaterial(*m, o.where() + ".material", &so.material);
      o.Finish();
      if (so.name.empty()) so.name = "sphere" + std::to_string(i);
      s->spheres.push_back(so);
    }
  }
  if (const json* j = r.Child("boxes")) {
    if (!j->is_array()) throw std::invalid_argument("boxes must be an array");
    s->boxes.clear();
    for (size_t i = 0; i < j->size(); ++i) {
      Reader o((*j)[i], "boxes[" + std::to_string(i) + "]");
      BoxObject b;
      o.Get("name", &b.name);
      o.Get("center_in_table", &b.center_in_table);
      o.Get("half_size", &b.half_size);
      o.Get("yaw_rad", &b.yaw_rad);
      if (const json* m = o.Child("material"))
        ReadMaterial(*m, o.where() + ".material", &b.material);
      o.Finish();
      if (b.name.empty()) b.name = "box" + std::to_string(i);
      s->boxes.push_back(b);
    }
  }
  if (const json* j = r.Child("reliefs")) {
    if (!j->is_array()) throw std::invalid_argument("reliefs must be an array");
    s->reliefs.clear();
    for (size_t i = 0; i < j->size(); ++i) {
      Reader o((*j)[i], "reliefs[" + std::to_string(i) + "]");
      ReliefObject rel;
      o.Get("name", &rel.name);
      o.Get("center_in_table", &rel.center_in_table);
      o.Get("half_size", &rel.half_size);
      o.Get("base_height", &rel.base_height);
      if (const json* bumps = o.Child("bumps")) {
        if (!bumps->is_array()) throw std::invalid_argument(o.where() + ".bumps must be an array");
        for (size_t k = 0; k < bumps->size(); ++k) {
          Reader br((*bumps)[k], o.where() + ".bumps[" + std::to_string(k) + "]");
          ReliefBump b;
          br.Get("center", &b.center);
          br.Get("sigma", &b.sigma);
          br.Get("height", &b.height);
          br.Finish();
          rel.bumps.push_back(b);
        }
      }
      if (const json* m = o.Child("material"))
        ReadMaterial(*m, o.where() + ".material", &rel.material);
      o.Finish();
      if (rel.name.empty()) rel.name = "relief" + std::to_string(i);
      s->reliefs.push_back(rel);
    }
  }
}

void ReadRest(Reader& r, Scene* s) {
  if (const json* j = r.Child("table")) {
    Reader t(*j, "table");
    t.Get("half_size", &s->table.half_size);
    t.Get("albedo_a", &s->table.albedo_a);
    t.Get("albedo_b", &s->table.albedo_b);
    t.Get("checker_m", &s->table.checker_m);
    t.Get("specular", &s->table.specular);
    t.Get("shininess", &s->table.shininess);
    t.Finish();
  }
  if (const json* j = r.Child("light")) {
    HandheldLight& l = s->light;
    Reader t(*j, "light");
    t.Get("intensity_w_sr", &l.intensity_w_sr);
    t.Get("cone_inner_deg", &l.cone_inner_deg);
    t.Get("cone_outer_deg", &l.cone_outer_deg);
    t.Get("emitter_radius_m", &l.emitter_radius_m);
    t.Get("emitter_radiance", &l.emitter_radiance);
    t.Get("target_in_table", &l.target_in_table);
    t.Get("aim_jitter_deg", &l.aim_jitter_deg);
    t.Get("fps", &l.fps);
    t.Get("distance_min_m", &l.distance_min_m);
    t.Get("distance_max_m", &l.distance_max_m);
    t.Get("elevation_min_deg", &l.elevation_min_deg);
    t.Get("elevation_max_deg", &l.elevation_max_deg);
    t.Get("sweep_deg_per_s", &l.sweep_deg_per_s);
    t.Get("pause_probability", &l.pause_probability);
    t.Get("sweep_probability", &l.sweep_probability);
    t.Get("jitter_m", &l.jitter_m);
    t.Finish();
  }
  if (const json* j = r.Child("environment")) {
    Environment& e = s->environment;
    Reader t(*j, "environment");
    t.Get("background", &e.background);
    t.Get("window_dir_in_table", &e.window_dir_in_table);
    t.Get("window_half_width_deg", &e.window_half_width_deg);
    t.Get("window_half_height_deg", &e.window_half_height_deg);
    t.Get("window_radiance", &e.window_radiance);
    t.Get("lamp_dir_in_table", &e.lamp_dir_in_table);
    t.Get("lamp_radius_deg", &e.lamp_radius_deg);
    t.Get("lamp_radiance", &e.lamp_radiance);
    t.Get("ambient", &e.ambient);
    t.Finish();
  }
  if (const json* j = r.Child("sensor")) {
    SensorModel& m = s->sensor;
    Reader t(*j, "sensor");
    t.Get("exposure_s", &m.exposure_s);
    t.Get("electrons_per_unit", &m.electrons_per_unit);
    t.Get("full_well_e", &m.full_well_e);
    t.Get("read_noise_e", &m.read_noise_e);
    t.Get("black_level_dn", &m.black_level_dn);
    t.Get("bit_depth", &m.bit_depth);
    t.Get("response", &m.response);
    t.Get("gamma", &m.gamma);
    t.Get("bayer", &m.bayer);
    t.Finish();
  }
  if (const json* j = r.Child("nuisances")) {
    Nuisances& n = s->nuisances;
    Reader t(*j, "nuisances");
    t.Get("distortion", &n.distortion);
    t.Get("shadows", &n.shadows);
    t.Get("ambient", &n.ambient);
    t.Get("environment", &n.environment);
    t.Get("spot_cone", &n.spot_cone);
    t.Get("motion_blur", &n.motion_blur);
    t.Get("blur_samples", &n.blur_samples);
    t.Get("texture", &n.texture);
    t.Get("hand", &n.hand);
    t.Get("hand_probability", &n.hand_probability);
    t.Get("emitter_visible", &n.emitter_visible);
    t.Get("shot_noise", &n.shot_noise);
    t.Get("read_noise", &n.read_noise);
    t.Get("black_level", &n.black_level);
    t.Get("saturation", &n.saturation);
    t.Get("bayer", &n.bayer);
    t.Finish();
  }
}

}  // namespace

Status SceneFromJson(const json& j, Scene* scene) {
  Scene s = DefaultScene();
  try {
    Reader r(j, "scene");
    std::string format;
    r.Get("format", &format);
    if (!format.empty() && format != "pif-synth-scene/1")
      return Status::InvalidInput("scene.format must be pif-synth-scene/1, got " + format);
    r.Get("name", &s.name);
    r.Get("frames", &s.frames);
    ReadCamera(r, &s);
    ReadObjects(r, &s);
    ReadRest(r, &s);
    r.Finish();
  } catch (const std::invalid_argument& e) {  // the Reader's and the readers' bad values
    return Status::InvalidInput(e.what());
  }
  std::string why;
  if (!s.Check(&why)) return Status::InvalidInput("scene: " + why);
  *scene = s;
  return Status::Ok();
}

Status LoadScene(const std::string& path, Scene* scene) {
  std::string bytes;
  Status st = ReadFile(path, &bytes);
  if (!st.ok()) return st;
  json j;
  try {
    j = json::parse(bytes);
  } catch (const json::exception& e) {
    return Status::InvalidInput(path + ": not valid JSON (" + std::string(e.what()) + ")");
  }
  st = SceneFromJson(j, scene);
  if (!st.ok()) return Status::InvalidInput(path + ": " + st.message());
  return Status::Ok();
}

json CameraToJson(const Camera& c) {
  return {{"width", c.width_px},
          {"height", c.height_px},
          {"fx", c.fx_px},
          {"fy", c.fy_px},
          {"cx", c.cx_px},
          {"cy", c.cy_px},
          {"distortion", c.distortion}};
}

json SceneToJson(const Scene& s) {
  json j;
  j["format"] = "pif-synth-scene/1";
  j["name"] = s.name;
  j["frames"] = s.frames;
  j["camera"] = CameraToJson(s.camera);
  json m = json::array();
  for (int r = 0; r < 4; ++r) {
    const auto& mm = s.cam_from_table.matrix();
    m.push_back({mm(r, 0), mm(r, 1), mm(r, 2), mm(r, 3)});
  }
  j["camera_pose"] = {{"cam_from_table", m}};
  const Table& t = s.table;
  j["table"] = {{"half_size", V(t.half_size)}, {"albedo_a", V(t.albedo_a)},
                {"albedo_b", V(t.albedo_b)},   {"checker_m", t.checker_m},
                {"specular", t.specular},      {"shininess", t.shininess}};
  j["spheres"] = json::array();
  for (const SphereObject& o : s.spheres) {
    json sj = {{"name", o.name},
               {"kind", SphereKindName(o.kind)},
               {"center_in_table", V(o.center_in_table)},
               {"radius", o.radius}};
    if (o.kind == SphereKind::kDiffuse) sj["material"] = MaterialJson(o.material);
    j["spheres"].push_back(sj);
  }
  j["boxes"] = json::array();
  for (const BoxObject& b : s.boxes) {
    j["boxes"].push_back({{"name", b.name},
                          {"center_in_table", V(b.center_in_table)},
                          {"half_size", V(b.half_size)},
                          {"yaw_rad", b.yaw_rad},
                          {"material", MaterialJson(b.material)}});
  }
  j["reliefs"] = json::array();
  for (const ReliefObject& r : s.reliefs) {
    json bumps = json::array();
    for (const ReliefBump& b : r.bumps)
      bumps.push_back({{"center", V(b.center)}, {"sigma", b.sigma}, {"height", b.height}});
    j["reliefs"].push_back({{"name", r.name},
                            {"center_in_table", V(r.center_in_table)},
                            {"half_size", V(r.half_size)},
                            {"base_height", r.base_height},
                            {"bumps", bumps},
                            {"material", MaterialJson(r.material)}});
  }
  const HandheldLight& l = s.light;
  j["light"] = {
      {"intensity_w_sr", V(l.intensity_w_sr)},    {"cone_inner_deg", l.cone_inner_deg},
      {"cone_outer_deg", l.cone_outer_deg},       {"emitter_radius_m", l.emitter_radius_m},
      {"emitter_radiance", l.emitter_radiance},   {"target_in_table", V(l.target_in_table)},
      {"aim_jitter_deg", l.aim_jitter_deg},       {"fps", l.fps},
      {"distance_min_m", l.distance_min_m},       {"distance_max_m", l.distance_max_m},
      {"elevation_min_deg", l.elevation_min_deg}, {"elevation_max_deg", l.elevation_max_deg},
      {"sweep_deg_per_s", l.sweep_deg_per_s},     {"pause_probability", l.pause_probability},
      {"sweep_probability", l.sweep_probability}, {"jitter_m", l.jitter_m}};
  const Environment& e = s.environment;
  j["environment"] = {{"background", V(e.background)},
                      {"window_dir_in_table", V(e.window_dir_in_table)},
                      {"window_half_width_deg", e.window_half_width_deg},
                      {"window_half_height_deg", e.window_half_height_deg},
                      {"window_radiance", V(e.window_radiance)},
                      {"lamp_dir_in_table", V(e.lamp_dir_in_table)},
                      {"lamp_radius_deg", e.lamp_radius_deg},
                      {"lamp_radiance", V(e.lamp_radiance)},
                      {"ambient", V(e.ambient)}};
  const SensorModel& sm = s.sensor;
  j["sensor"] = {{"exposure_s", sm.exposure_s},
                 {"electrons_per_unit", sm.electrons_per_unit},
                 {"full_well_e", sm.full_well_e},
                 {"read_noise_e", sm.read_noise_e},
                 {"black_level_dn", sm.black_level_dn},
                 {"bit_depth", sm.bit_depth},
                 {"response", sm.response},
                 {"gamma", sm.gamma},
                 {"bayer", sm.bayer}};
  const Nuisances& n = s.nuisances;
  j["nuisances"] = {{"distortion", n.distortion},
                    {"shadows", n.shadows},
                    {"ambient", n.ambient},
                    {"environment", n.environment},
                    {"spot_cone", n.spot_cone},
                    {"motion_blur", n.motion_blur},
                    {"blur_samples", n.blur_samples},
                    {"texture", n.texture},
                    {"hand", n.hand},
                    {"hand_probability", n.hand_probability},
                    {"emitter_visible", n.emitter_visible},
                    {"shot_noise", n.shot_noise},
                    {"read_noise", n.read_noise},
                    {"black_level", n.black_level},
                    {"saturation", n.saturation},
                    {"bayer", n.bayer}};
  return j;
}

}  // namespace pif
