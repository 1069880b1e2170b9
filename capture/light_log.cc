#include "capture/light_log.h"

#include <cmath>
#include <nlohmann/json.hpp>

namespace pif {
namespace {

// A 3-vector field of a frame object; false when absent or malformed.
bool ReadVector3(const nlohmann::json& f, const char* key, Eigen::Vector3d* v) {
  if (!f.contains(key)) return false;
  const nlohmann::json& a = f[key];
  if (!a.is_array() || a.size() != 3) return false;
  for (int i = 0; i < 3; ++i) {
    if (!a[i].is_number()) return false;
    (*v)[i] = a[i].get<double>();
  }
  return v->allFinite();
}

// A number field, or `fallback` when absent.
bool ReadNumber(const nlohmann::json& f, const char* key, double fallback, double* x) {
  *x = fallback;
  if (!f.contains(key)) return true;
  if (!f[key].is_number()) return false;
  *x = f[key].get<double>();
  return std::isfinite(*x);
}

}  // namespace

int LightLog::accepted() const {
  int n = 0;
  for (const LightLogEntry& e : frames) n += e.accepted;
  return n;
}

int LightLog::with_position() const {
  int n = 0;
  for (const LightLogEntry& e : frames) n += e.accepted && e.position_in_cam.has_value();
  return n;
}

bool PositionTrusted(const LightLogEntry& e, const Eigen::Vector3d& scene_in_cam,
                     double max_std_rel) {
  if (!e.position_in_cam) return false;
  if (e.position_std_mm < 0) return true;
  return 1e-3 * e.position_std_mm <= max_std_rel * (*e.position_in_cam - scene_in_cam).norm();
}

LightLogEntry LightLogEntryOf(const FrameTrack& track, const std::string& frame,
                              double exposure_s) {
  LightLogEntry e;
  e.frame = frame;
  e.index = track.index;
  e.accepted = track.accepted && track.light.ok;
  e.why = track.accepted && !track.light.ok ? "no light estimate" : track.reason;
  e.exposure_s = exposure_s;
  if (track.light.ok) {
    e.dir_in_cam = track.light.dir_in_cam.normalized();
    e.dir_std_deg = track.light.dir_std_deg;
    if (track.light.model == LightModel::kPoint) {
      e.position_in_cam = track.light.position_in_cam;
      e.position_std_mm = track.light.position_std_mm;
    }
  }
  return e;
}

Status ParseLightLog(std::string_view text, const std::string& source, LightLog* log) {
  *log = LightLog{};
  const nlohmann::json j = nlohmann::json::parse(text, nullptr, false);
  if (j.is_discarded() || !j.is_object() || !j.contains("frames") || !j["frames"].is_array())
    return Status::InvalidInput(source + ": not a pif track report (no \"frames\" array)");
  if (j.contains("spot_cone_deg")) {
    const nlohmann::json& c = j["spot_cone_deg"];
    if (!c.is_array() || c.size() != 2 || !c[0].is_number() || !c[1].is_number() ||
        !(c[0].get<double>() >= 0 && c[0].get<double>() < c[1].get<double>() &&
          c[1].get<double>() < 90))
      return Status::InvalidInput(source +
                                  ": bad spot_cone_deg (want [inner, outer], 0 <= inner < outer "
                                  "< 90 degrees)");
    log->spot_cone_deg = Eigen::Vector2d(c[0].get<double>(), c[1].get<double>());
  }
  int64_t index = 0;
  for (const nlohmann::json& f : j["frames"]) {
    const std::string at = source + ": frame " + std::to_string(index);
    if (!f.is_object() || !f.contains("file") || !f["file"].is_string())
      return Status::InvalidInput(at + " has no \"file\"");
    LightLogEntry e;
    e.frame = f["file"].get<std::string>();
    e.index = index++;
    e.accepted = f.contains("status") && f["status"] == "accepted";
    if (f.contains("reason") && f["reason"].is_string()) e.why = f["reason"].get<std::string>();
    Eigen::Vector3d lp;
    const bool has_dir = ReadVector3(f, "dir_lp", &lp) && lp.norm() > 0;
    if (e.accepted && !has_dir) return Status::InvalidInput(at + " (" + e.frame + "): bad dir_lp");
    if (has_dir) e.dir_in_cam = Eigen::Vector3d(lp.x(), -lp.y(), -lp.z()).normalized();
    Eigen::Vector3d p;
    if (f.contains("position_in_cam_m")) {
      if (!ReadVector3(f, "position_in_cam_m", &p))
        return Status::InvalidInput(at + " (" + e.frame + "): bad position_in_cam_m");
      e.position_in_cam = p;
    }
    if (f.contains("aim_in_cam")) {
      if (!ReadVector3(f, "aim_in_cam", &p) || !(p.norm() > 0))
        return Status::InvalidInput(at + " (" + e.frame + "): bad aim_in_cam");
      e.aim_in_cam = p.normalized();
    }
    if (!ReadNumber(f, "dir_std_deg", -1, &e.dir_std_deg) ||
        !ReadNumber(f, "position_std_mm", -1, &e.position_std_mm) ||
        !ReadNumber(f, "exposure_s", 0, &e.exposure_s) || e.exposure_s < 0 ||
        !ReadNumber(f, "matte_intensity", 0, &e.matte_intensity) || e.matte_intensity < 0)
      return Status::InvalidInput(at + " (" + e.frame +
                                  "): bad dir_std_deg, position_std_mm, "
                                  "exposure_s or matte_intensity");
    log->frames.push_back(std::move(e));
  }
  return Status::Ok();
}

}  // namespace pif
