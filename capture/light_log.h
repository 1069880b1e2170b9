#pragma once
// The light log: what tracking found in every frame of a capture, in the order captured, for the
// build. Per frame: accepted or why not, the light's direction and (near light) position in the
// camera frame, their uncertainties and the frame's exposure. The stage between `track` and
// `build`, typed so nothing the tracker estimated is lost on the way (track.json is its file).
#include <Eigen/Core>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "pif/util/status.h"
#include "tracker/tracker.h"

namespace pif {

// One frame's light.
struct LightLogEntry {
  std::string frame;  // file name (or "frame N" for a stream)
  int64_t index = 0;  // position in the capture
  bool accepted = false;
  std::string why;                                        // why rejected (empty when accepted)
  Eigen::Vector3d dir_in_cam = Eigen::Vector3d::UnitZ();  // unit, from the spheres to the light
  std::optional<Eigen::Vector3d> position_in_cam;         // metres (a near light's position)
  double dir_std_deg = -1;                                // direction σ; -1 unknown
  double position_std_mm = -1;  // position σ, sqrt(trace(cov)); -1 unknown
  double exposure_s = 0;        // exposure time; 0 unknown (taken as the others')
  // MatteIntensityOf the rig's matte white sphere with this position (0: none measured). Its ratio
  // between frames is the ratio of the light's power, when the position is right.
  double matte_intensity = 0;
  std::optional<Eigen::Vector3d> aim_in_cam;  // a spot's axis when known (unit); none: the build
                                              // takes it towards the image centre's table point
};

// The light log of a capture.
struct LightLog {
  std::vector<LightLogEntry> frames;
  // The spot's cone (inner, outer angle in degrees) when the tracking stage estimated it or the
  // user gave it; none: the build's options.
  std::optional<Eigen::Vector2d> spot_cone_deg;
  // Number of accepted frames, and of those with a position.
  int accepted() const;
  int with_position() const;
};

// A position σ above this fraction of the light's distance to the scene is not trusted by the
// near-light stages (the spot's aim, the build): the inverse square law would turn it into an
// error of twice that fraction in every sample of the frame. Measured on `pif bench pipeline`:
// the frames above 0.1 are the ones whose position is 38-135 % off.
inline constexpr double kMaxPositionStdRel = 0.1;

// Whether the entry's position may serve a near-light model: it has one, and its σ (when known)
// is at most max_std_rel times its distance from `scene_in_cam` (camera frame, metres).
bool PositionTrusted(const LightLogEntry& e, const Eigen::Vector3d& scene_in_cam,
                     double max_std_rel);

// The entry of a tracked frame.
LightLogEntry LightLogEntryOf(const FrameTrack& track, const std::string& frame, double exposure_s);

// Parses the frames of a track.json report (`pif track --report`, TrackFrameJson): per frame
// "file", "status", "reason", "dir_lp", "position_in_cam_m", "dir_std_deg", "position_std_mm",
// "exposure_s", "matte_intensity", "aim_in_cam", and the report's "spot_cone_deg". InvalidInput
// naming `source` and the first bad field (never throws).
Status ParseLightLog(std::string_view track_json, const std::string& source, LightLog* log);

}  // namespace pif
