#include "tracker/track_report.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>

namespace pif {

Eigen::Vector3d LpDirFromCamDir(const Eigen::Vector3d& d) { return {d.x(), -d.y(), -d.z()}; }

double SphereSpreadDeg(const FrameTrack& f) {
  double worst = 0;
  for (size_t i = 0; i < f.spheres.size(); ++i)
    for (size_t j = i + 1; j < f.spheres.size(); ++j) {
      if (!f.spheres[i].used || !f.spheres[j].used) continue;
      const Eigen::Vector3d& a = f.spheres[i].dir_in_cam;
      const Eigen::Vector3d& b = f.spheres[j].dir_in_cam;
      worst = std::max(worst, std::atan2(a.cross(b).norm(), a.dot(b)) * 180 / M_PI);
    }
  return worst;
}

nlohmann::ordered_json TrackFrameJson(const std::string& name, const FrameTrack& f) {
  nlohmann::ordered_json j;
  j["file"] = name;
  j["status"] = f.accepted ? "accepted" : "rejected";
  if (!f.accepted) j["reason"] = f.reason;
  if (f.light.ok) {
    const Eigen::Vector3d lp = LpDirFromCamDir(f.light.dir_in_cam);
    j["model"] = LightModelName(f.light.model);
    j["dir_lp"] = {lp.x(), lp.y(), lp.z()};
    if (f.light.model == LightModel::kPoint) {
      const Eigen::Vector3d& p = f.light.position_in_cam;
      j["position_in_cam_m"] = {p.x(), p.y(), p.z()};
      j["position_std_mm"] = f.light.position_std_mm;
    }
    j["dir_std_deg"] = f.light.dir_std_deg;
    j["rms_px"] = f.light.rms_px;
    int used = 0;
    for (const SphereTrack& s : f.spheres) used += s.used;
    if (used >= 2) j["sphere_spread_deg"] = SphereSpreadDeg(f);
  }
  j["motion_blur"] = f.motion_blur;
  for (const SphereTrack& s : f.spheres) {
    nlohmann::ordered_json js;
    js["status"] = SphereStatusName(s.status);
    js["candidates"] = s.candidates;
    if (s.status == SphereStatus::kOk || s.status == SphereStatus::kSpurious) {
      const Eigen::Vector3d lp = LpDirFromCamDir(s.dir_in_cam);
      js["highlight_px"] = {s.highlight_px.x(), s.highlight_px.y()};
      js["dir_lp"] = {lp.x(), lp.y(), lp.z()};
      js["centre"] = s.from_core        ? "clipped_core"
                     : s.clipped_px > 0 ? "rim_contour"
                                        : "unclipped_fit";
      js["blob_px"] = s.blob_px;
      js["clipped_px"] = s.clipped_px;
      js["contrast"] = s.contrast;
      js["snr"] = s.snr;
      js["rival_flux_ratio"] = s.rival_flux_ratio;
      if (s.room_edge_fraction > 0) js["room_edge_fraction"] = s.room_edge_fraction;
    }
    if (s.used) js["residual_px"] = s.residual_px;
    j["spheres"].push_back(js);
  }
  return j;
}

Status ParseTrackPositions(std::string_view text, const std::string& source,
                           std::map<std::string, Eigen::Vector3d>* positions) {
  positions->clear();
  const nlohmann::json j = nlohmann::json::parse(text, nullptr, false);
  if (j.is_discarded() || !j.is_object() || !j.contains("frames") || !j["frames"].is_array())
    return Status::InvalidInput(source + ": not a pif track report (no \"frames\" array)");
  for (const nlohmann::json& f : j["frames"]) {
    if (!f.is_object() || !f.contains("file") || !f["file"].is_string()) continue;
    if (!f.contains("position_in_cam_m")) continue;
    const std::string file = f["file"].get<std::string>();
    const nlohmann::json& p = f["position_in_cam_m"];
    if (!p.is_array() || p.size() != 3 || !p[0].is_number() || !p[1].is_number() ||
        !p[2].is_number())
      return Status::InvalidInput(source + ": bad position_in_cam_m for " + file);
    const Eigen::Vector3d x(p[0].get<double>(), p[1].get<double>(), p[2].get<double>());
    if (!x.allFinite()) return Status::InvalidInput(source + ": non-finite position for " + file);
    (*positions)[std::filesystem::path(file).filename().string()] = x;
  }
  return Status::Ok();
}

}  // namespace pif
