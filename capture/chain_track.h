#pragma once
// The chain's tracking stage: frames in capture order, each read once through the rig's
// radiometry (black level removed, response inverted: the same linear values the build reads),
// tracked on the rig's chrome and glossy black spheres, into the light log.
#include <string>
#include <vector>

#include "calibration/rig.h"
#include "capture/light_log.h"
#include "pif/image.h"
#include "pif/util/status.h"
#include "tracker/tracker.h"

namespace pif {

// Tracks image files (16-bit linear sensor frames or 8-bit photographs) in order. A file that is
// unreadable or of another size than the rig's camera stops with one line naming it. `tracks`
// (may be null) receives the tracker's full outcome per frame. With a matte white sphere in the
// rig, each frame with a light position gets its matte_intensity (`ambient`, the mean of frames
// with the spotlight off as MeanLinearFrame gives it, subtracted first; may be null).
Status TrackFrameFiles(const std::vector<std::string>& files, const Rig& rig, TrackMode mode,
                       LightLog* log, std::vector<FrameTrack>* tracks = nullptr,
                       const PlanarImage* ambient = nullptr);

}  // namespace pif
