#include "tracker/track_report.h"

#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>

namespace pif {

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
