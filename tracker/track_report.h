#pragma once
// Reading back the light positions of a `pif track --report` file (track.json): the frames whose
// light was solved with the point model, by image file name.

#include <Eigen/Core>
#include <map>
#include <string>
#include <string_view>

#include "pif/util/status.h"

namespace pif {

// Parses track.json text (`source` names it in messages) into file name -> light position in the
// camera frame (metres). Frames without "position_in_cam_m" (rejected, directional) are skipped.
// InvalidInput naming the problem for text that is no track report or a malformed position; never
// throws on any input.
Status ParseTrackPositions(std::string_view text, const std::string& source,
                           std::map<std::string, Eigen::Vector3d>* positions);

}  // namespace pif
