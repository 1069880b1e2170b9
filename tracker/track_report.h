#pragma once
// The `pif track --report` file (track.json): each frame's outcome written as JSON, and the light
// positions read back (the frames whose light was solved with the point model, by file name).

#include <Eigen/Core>
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <string_view>

#include "pif/util/status.h"
#include "tracker/tracker.h"

namespace pif {

// The .lp direction (x right, y up, z towards the camera) of a camera-frame (OpenCV) direction.
Eigen::Vector3d LpDirFromCamDir(const Eigen::Vector3d& dir_in_cam);

// The largest angle (degrees) between the directions the used spheres give on their own: a real
// error measure without ground truth where several spheres see one far light (a near light adds
// its parallax). 0 with fewer than two used spheres.
double SphereSpreadDeg(const FrameTrack& frame);

// One frame of track.json: the file, accepted or rejected and why, the light (.lp frame), its
// uncertainty, and per sphere where the highlight was found and how confidently.
nlohmann::ordered_json TrackFrameJson(const std::string& file, const FrameTrack& frame);

// Parses track.json text (`source` names it in messages) into file name -> light position in the
// camera frame (metres). Frames without "position_in_cam_m" (rejected, directional) are skipped.
// InvalidInput naming the problem for text that is no track report or a malformed position; never
// throws on any input.
Status ParseTrackPositions(std::string_view text, const std::string& source,
                           std::map<std::string, Eigen::Vector3d>* positions);

}  // namespace pif
