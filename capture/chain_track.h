#pragma once
// The chain's tracking stage: frames in capture order, each read once through the rig's
// radiometry (black level removed, response inverted: the same linear values the build reads),
// tracked on the rig's chrome and glossy black spheres, into the light log.
#include <string>
#include <vector>

#include "calibration/rig.h"
#include "capture/light_log.h"
#include "capture/spot_aim.h"
#include "pif/image.h"
#include "pif/util/status.h"
#include "tracker/tracker.h"

namespace pif {

// Options of the tracking stage.
struct ChainTrackOptions {
  TrackMode mode = TrackMode::kSequence;
  // The mean of frames with the spotlight off (MeanLinearFrame), subtracted before the matte
  // reading and the aim's thumbnails; may be null.
  const PlanarImage* ambient = nullptr;
  // With light positions and the rig's table: every frame's spot aim from the table's brightness
  // (SpotAimEstimator), written to the log (its cone too when aim.fit_cone).
  bool estimate_spot_aim = true;
  SpotAimOptions aim;
};

// What the tracking stage measured besides the log.
struct ChainTrackResult {
  std::vector<FrameTrack> tracks;  // the tracker's full outcome per frame
  bool aim_estimated = false;      // whether the aims were estimated (SpotAimReport below)
  std::string aim_why;             // why not, when there were positions and a table
  SpotAimReport aim;
};

// Tracks image files (16-bit linear sensor frames or 8-bit photographs) in order. A file that is
// unreadable or of another size than the rig's camera stops with one line naming it. With a matte
// white sphere in the rig, each frame with a light position gets its matte_intensity. `result`
// may be null.
Status TrackFrameFiles(const std::vector<std::string>& files, const Rig& rig,
                       const ChainTrackOptions& options, LightLog* log,
                       ChainTrackResult* result = nullptr);

}  // namespace pif
