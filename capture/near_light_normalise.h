#pragma once
// The legacy near-light route of `pif build --near-light track.json --rig rig.json`: each
// photograph's samples divided by the near light's per-pixel intensity factor on the table plane
// (1/r^2, the spot's cone, and the light power measured on the rig's matte reference sphere when it
// has one), so that every sample reads as if lit with one intensity from one distance. The
// per-pixel direction is computed too and its spread reported; the SH fit still uses one direction
// per photograph (from the .lp file).

#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "calibration/rig.h"
#include "dataset/rti_capture.h"
#include "pif/util/status.h"
#include "tracker/near_light.h"

namespace pif {

// Options of NormaliseNearLight.
struct NearLightBuildOptions {
  std::string track_json;                // pif track --report output (light positions)
  std::string rig_path;                  // rig.json with the camera and the table plane
  std::optional<double> cone_inner_deg;  // spot cone (aimed at the image centre's table point)
  std::optional<double> cone_outer_deg;  // both or neither
};

// Normalises `capture` (fit space must be linear) in place. InvalidInput when the rig has no table,
// the sizes disagree, or track.json is unreadable; photographs without a point-light position are
// left as they are and counted in the report (keys: normalised, not_normalised, matte_used,
// factor_range, dir_spread_deg_max).
Status NormaliseNearLight(const NearLightBuildOptions& options, RtiCapture* capture,
                          nlohmann::ordered_json* report);

}  // namespace pif
