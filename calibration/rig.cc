#include "calibration/rig.h"

#include <cmath>
#include <nlohmann/json.hpp>

#include "pif/io/atomic_file.h"

namespace pif {

using Json = nlohmann::ordered_json;

namespace {

template <typename V>
Json Array(const V& v) {
  Json a = Json::array();
  for (auto x : v) a.push_back(x);
  return a;
}

Json MatrixJson(const Eigen::MatrixXd& m) {  // row-major
  Json a = Json::array();
  for (int r = 0; r < m.rows(); ++r) {
    for (int c = 0; c < m.cols(); ++c) a.push_back(m(r, c));
  }
  return a;
}

// Reading: every accessor throws BadField naming the path; ParseRigJson turns it into a Status.
struct BadField {
  std::string what;
};

const Json& Field(const Json& j, const char* key, const std::string& where) {
  if (!j.is_object() || !j.contains(key)) throw BadField{where + "." + key + " is missing"};
  return j.at(key);
}

double Number(const Json& j, const char* key, const std::string& where) {
  const Json& v = Field(j, key, where);
  if (!v.is_number() || !std::isfinite(v.get<double>())) {
    throw BadField{where + "." + key + " must be a finite number"};
  }
  return v.get<double>();
}

double NumberOr(const Json& j, const char* key, const std::string& where, double fallback) {
  return j.is_object() && j.contains(key) ? Number(j, key, where) : fallback;
}

std::vector<double> Numbers(const Json& j, const char* key, const std::string& where, int n) {
  const Json& v = Field(j, key, where);
  if (!v.is_array() || (n >= 0 && static_cast<int>(v.size()) != n)) {
    throw BadField{where + "." + key + " must be an array of " +
                   (n >= 0 ? std::to_string(n) + " numbers" : "numbers")};
  }
  std::vector<double> out;
  for (const Json& x : v) {
    if (!x.is_number() || !std::isfinite(x.get<double>())) {
      throw BadField{where + "." + key + " must hold finite numbers"};
    }
    out.push_back(x.get<double>());
  }
  return out;
}

std::string Text(const Json& j, const char* key, const std::string& where) {
  const Json& v = Field(j, key, where);
  if (!v.is_string()) throw BadField{where + "." + key + " must be a string"};
  return v.get<std::string>();
}

Json CameraJson(const Camera& c) {
  Json j;
  j["width_px"] = c.width_px;
  j["height_px"] = c.height_px;
  j["projection"] = ProjectionName(c.projection);
  j["fx_px"] = c.fx_px;
  j["fy_px"] = c.fy_px;
  j["cx_px"] = c.cx_px;
  j["cy_px"] = c.cy_px;
  j["distortion"] = Array(c.distortion);
  j["intrinsics_std_px"] = Array(c.intrinsics_std);
  j["distortion_std"] = Array(c.distortion_std);
  j["rms_px"] = c.rms_px;
  return j;
}

Camera ParseCamera(const Json& j) {
  const std::string w = "camera";
  Camera c;
  const double width = Number(j, "width_px", w), height = Number(j, "height_px", w);
  if (width < 1 || height < 1 || width > 1e6 || height > 1e6 || width != std::floor(width) ||
      height != std::floor(height)) {
    throw BadField{"camera.width_px/height_px must be positive integers"};
  }
  c.width_px = static_cast<int>(width);
  c.height_px = static_cast<int>(height);
  if (!ParseProjection(Text(j, "projection", w), &c.projection)) {
    throw BadField{"camera.projection must be \"perspective\" or \"orthographic\""};
  }
  c.fx_px = Number(j, "fx_px", w);
  c.fy_px = Number(j, "fy_px", w);
  if (!(c.fx_px > 0) || !(c.fy_px > 0)) throw BadField{"camera.fx_px/fy_px must be > 0"};
  c.cx_px = Number(j, "cx_px", w);
  c.cy_px = Number(j, "cy_px", w);
  const auto d = Numbers(j, "distortion", w, 5);
  std::copy(d.begin(), d.end(), c.distortion.begin());
  if (j.contains("intrinsics_std_px")) {
    const auto s = Numbers(j, "intrinsics_std_px", w, 4);
    std::copy(s.begin(), s.end(), c.intrinsics_std.begin());
  }
  if (j.contains("distortion_std")) {
    const auto s = Numbers(j, "distortion_std", w, 5);
    std::copy(s.begin(), s.end(), c.distortion_std.begin());
  }
  c.rms_px = NumberOr(j, "rms_px", w, 0);
  return c;
}

Json SphereJson(const RigSphere& s) {
  Json j;
  j["kind"] = SphereKindName(s.kind);
  j["center_in_cam_m"] = Array(s.center_in_cam);
  j["radius_m"] = s.radius;
  j["radius_known"] = s.radius_known;
  j["ellipse"] = {{"center_px", Array(s.ellipse.center_px)},
                  {"semi_major_px", s.ellipse.semi_major_px},
                  {"semi_minor_px", s.ellipse.semi_minor_px},
                  {"angle_rad", s.ellipse.angle_rad}};
  j["center_cov_m2"] = MatrixJson(s.center_cov);
  j["radius_std_m"] = s.radius_std;
  j["fit_rms_px"] = s.fit_rms_px;
  return j;
}

RigSphere ParseSphere(const Json& j, const std::string& w) {
  RigSphere s;
  if (!ParseSphereKind(Text(j, "kind", w), &s.kind) || s.kind == SphereKind::kDiffuse) {
    throw BadField{w + ".kind must be mirror, glossy_black, matte_white or unknown"};
  }
  const auto c = Numbers(j, "center_in_cam_m", w, 3);
  s.center_in_cam = Eigen::Vector3d(c[0], c[1], c[2]);
  s.radius = Number(j, "radius_m", w);
  if (!(s.radius > 0)) throw BadField{w + ".radius_m must be > 0"};
  const Json& known = Field(j, "radius_known", w);
  if (!known.is_boolean()) throw BadField{w + ".radius_known must be true or false"};
  s.radius_known = known.get<bool>();
  const Json& e = Field(j, "ellipse", w);
  const auto ec = Numbers(e, "center_px", w + ".ellipse", 2);
  s.ellipse.center_px = Eigen::Vector2d(ec[0], ec[1]);
  s.ellipse.semi_major_px = Number(e, "semi_major_px", w + ".ellipse");
  s.ellipse.semi_minor_px = Number(e, "semi_minor_px", w + ".ellipse");
  s.ellipse.angle_rad = Number(e, "angle_rad", w + ".ellipse");
  if (j.contains("center_cov_m2")) {
    const auto cov = Numbers(j, "center_cov_m2", w, 9);
    for (int i = 0; i < 9; ++i) s.center_cov(i / 3, i % 3) = cov[i];
  }
  s.radius_std = NumberOr(j, "radius_std_m", w, 0);
  s.fit_rms_px = NumberOr(j, "fit_rms_px", w, 0);
  return s;
}

Json TableJson(const RigTable& t) {
  Json j;
  j["normal_in_cam"] = Array(t.plane.normal_in_cam);
  j["distance_m"] = t.plane.distance;
  j["cam_from_table"] = MatrixJson(t.cam_from_table.matrix());
  j["normal_std_deg"] = t.normal_std_deg;
  j["distance_std_m"] = t.distance_std;
  j["source"] = t.source;
  return j;
}

RigTable ParseTable(const Json& j) {
  const std::string w = "table";
  RigTable t;
  const auto n = Numbers(j, "normal_in_cam", w, 3);
  t.plane.normal_in_cam = Eigen::Vector3d(n[0], n[1], n[2]);
  if (std::abs(t.plane.normal_in_cam.norm() - 1) > 1e-6) {
    throw BadField{"table.normal_in_cam must be a unit vector"};
  }
  t.plane.distance = Number(j, "distance_m", w);
  const auto m = Numbers(j, "cam_from_table", w, 16);
  Eigen::Matrix4d mat;
  for (int i = 0; i < 16; ++i) mat(i / 4, i % 4) = m[i];
  const Eigen::Matrix3d r = mat.topLeftCorner<3, 3>();
  if ((r.transpose() * r - Eigen::Matrix3d::Identity()).norm() > 1e-6 || r.determinant() < 0 ||
      mat.row(3) != Eigen::RowVector4d(0, 0, 0, 1)) {
    throw BadField{"table.cam_from_table must be a rigid transform (row-major 4x4)"};
  }
  t.cam_from_table.matrix() = mat;
  t.normal_std_deg = NumberOr(j, "normal_std_deg", w, 0);
  t.distance_std = NumberOr(j, "distance_std_m", w, 0);
  t.source = j.contains("source") ? Text(j, "source", w) : "";
  return t;
}

Json ResponseJson(const Response& r) {
  Json j;
  j["kind"] = ResponseKindName(r.kind);
  j["gamma"] = r.gamma;
  if (r.kind == ResponseKind::kTable) {
    j["table"] = Json::array();
    for (const auto& t : r.table) j["table"].push_back(Array(t));
  }
  if (r.kind == ResponseKind::kPolynomial) {
    j["poly"] = Json::array();
    for (const auto& p : r.poly) j["poly"].push_back(Array(p));
  }
  j["black_level"] = Array(r.black_level);
  j["black_level_std"] = Array(r.black_level_std);
  j["saturation"] = r.saturation;
  j["fit_rms"] = r.fit_rms;
  return j;
}

// Reads an array of channels, each an array of numbers of length `n` (any length when n < 0).
std::vector<std::vector<double>> Channels(const Json& j, const char* key, int n) {
  const std::string w = std::string("response.") + key;
  const Json& v = Field(j, key, "response");
  if (!v.is_array() || v.empty() || v.size() > 4) throw BadField{w + " must hold 1 to 4 channels"};
  std::vector<std::vector<double>> out;
  for (size_t c = 0; c < v.size(); ++c) {
    Json wrap;
    wrap["c"] = v[c];
    out.push_back(Numbers(wrap, "c", w, n));
    if (out.back().empty() || out.back().size() > 16) throw BadField{w + " has a bad length"};
  }
  return out;
}

Response ParseResponse(const Json& j) {
  const std::string w = "response";
  Response r;
  if (!ParseResponseKind(Text(j, "kind", w), &r.kind)) {
    throw BadField{"response.kind must be linear, srgb, gamma, table or polynomial"};
  }
  r.gamma = NumberOr(j, "gamma", w, 2.2);
  if (!(r.gamma > 0)) throw BadField{"response.gamma must be > 0"};
  if (r.kind == ResponseKind::kTable) {
    const Json& v = Field(j, "table", w);
    if (!v.is_array() || v.empty() || v.size() > 4)
      throw BadField{"response.table must hold 1 to 4 channels"};
    for (const Json& ch : v) {
      Json wrap;
      wrap["c"] = ch;
      r.table.push_back(Numbers(wrap, "c", "response.table", 256));
    }
  }
  if (r.kind == ResponseKind::kPolynomial) r.poly = Channels(j, "poly", -1);
  if (j.contains("black_level")) r.black_level = Numbers(j, "black_level", w, -1);
  if (j.contains("black_level_std")) r.black_level_std = Numbers(j, "black_level_std", w, -1);
  for (double b : r.black_level) {
    if (!(b >= 0 && b < 1)) throw BadField{"response.black_level must be in [0, 1)"};
  }
  r.saturation = NumberOr(j, "saturation", w, 0.98);
  r.fit_rms = NumberOr(j, "fit_rms", w, 0);
  return r;
}

}  // namespace

std::string RigToJson(const Rig& rig) {
  Json j;
  j["format"] = "pif-rig";
  j["version"] = Rig::kFormatVersion;
  j["camera"] = CameraJson(rig.camera);
  j["spheres"] = Json::array();
  for (const RigSphere& s : rig.spheres) j["spheres"].push_back(SphereJson(s));
  if (rig.table) j["table"] = TableJson(*rig.table);
  j["response"] = ResponseJson(rig.response);
  if (rig.matte) {
    j["matte_reference"] = {{"sphere", rig.matte->sphere}, {"intensity", rig.matte->intensity}};
  }
  return j.dump(2) + "\n";
}

Status ParseRigJson(std::string_view text, Rig* rig) {
  const Json j = Json::parse(text.begin(), text.end(), nullptr, false);
  if (j.is_discarded())
    return Status::InvalidInput("rig.json is not valid JSON; recalibrate or fix the file");
  try {
    if (!j.is_object() || Text(j, "format", "rig") != "pif-rig") {
      throw BadField{"rig.format must be \"pif-rig\""};
    }
    const double version = Number(j, "version", "rig");
    if (version != Rig::kFormatVersion) {
      throw BadField{"rig.version " + std::to_string(version) +
                     " is not supported (this pif reads " + std::to_string(Rig::kFormatVersion) +
                     ")"};
    }
    Rig out;
    out.camera = ParseCamera(Field(j, "camera", "rig"));
    const Json& spheres = Field(j, "spheres", "rig");
    if (!spheres.is_array()) throw BadField{"rig.spheres must be an array"};
    for (size_t i = 0; i < spheres.size(); ++i) {
      out.spheres.push_back(ParseSphere(spheres[i], "spheres[" + std::to_string(i) + "]"));
    }
    if (j.contains("table")) out.table = ParseTable(j.at("table"));
    out.response = ParseResponse(Field(j, "response", "rig"));
    if (j.contains("matte_reference")) {
      MatteReference m;
      const Json& mj = j.at("matte_reference");
      const double s = Number(mj, "sphere", "matte_reference");
      if (s < 0 || s >= static_cast<double>(out.spheres.size()) || s != std::floor(s)) {
        throw BadField{"matte_reference.sphere must index a sphere"};
      }
      m.sphere = static_cast<int>(s);
      m.intensity = Number(mj, "intensity", "matte_reference");
      out.matte = m;
    }
    *rig = std::move(out);
  } catch (const BadField& e) {
    return Status::InvalidInput("rig.json: " + e.what);
  } catch (const nlohmann::json::exception& e) {
    return Status::InvalidInput(std::string("rig.json: ") + e.what());
  }
  return Status::Ok();
}

Status ReadRig(const std::string& path, Rig* rig) {
  std::string bytes;
  Status s = ReadFile(path, &bytes);
  if (!s.ok()) return s;
  s = ParseRigJson(bytes, rig);
  if (!s.ok()) return Status(s.code(), path + ": " + s.message());
  return s;
}

Status WriteRig(const std::string& path, const Rig& rig) {
  return WriteFileAtomically(path, RigToJson(rig));
}

Status CheckImageSize(const Rig& rig, int width_px, int height_px) {
  if (width_px == rig.camera.width_px && height_px == rig.camera.height_px) return Status::Ok();
  return Status::InvalidInput("image is " + std::to_string(width_px) + "x" +
                              std::to_string(height_px) + " but the rig's camera is " +
                              std::to_string(rig.camera.width_px) + "x" +
                              std::to_string(rig.camera.height_px) +
                              "; use frames of the calibrated camera or recalibrate");
}

Eigen::Vector3d SpheresCentroid(const Rig& rig) {
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  for (const RigSphere& s : rig.spheres) c += s.center_in_cam;
  return rig.spheres.empty() ? c : Eigen::Vector3d(c / static_cast<double>(rig.spheres.size()));
}

}  // namespace pif
