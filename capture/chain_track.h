#pragma once
// The chain's tracking stage: frames in capture order, each read once through the rig's
// radiometry (black level removed, response inverted: the same linear values the build reads),
// tracked on the rig's chrome and glossy black spheres, into the light log.
#include <memory>
#include <string>
#include <vector>

#include "calibration/rig.h"
#include "capture/frame_radiometry.h"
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
  // With `ambient`: the tracker subtracts the room's reflections in it and masks where they clip
  // (a lamp, a window; Tracker::SetRoomImage), so a highlight touching one keeps its own outline.
  bool mask_room = true;
  // With light positions and the rig's table: every frame's spot aim from the table's brightness
  // (SpotAimEstimator), written to the log (its cone too when aim.fit_cone).
  bool estimate_spot_aim = true;
  SpotAimOptions aim;
  // The aim and cone are estimated from frames whose position is trusted (PositionTrusted): a
  // wrong distance reads as a wrong cone.
  double max_position_std_rel = kMaxPositionStdRel;
};

// What the tracking stage measured besides the log.
struct ChainTrackResult {
  std::vector<FrameTrack> tracks;  // the tracker's full outcome per frame
  bool aim_estimated = false;      // whether the aims were estimated (SpotAimReport below)
  std::string aim_why;             // why not, when there were positions and a table
  SpotAimReport aim;
};

// Tracks frames one at a time through the rig's radiometry, as the tracking stage and the live
// capture session do: linear values, the maximum over channels to the tracker, the light log's
// entry with the matte sphere's reading. Not thread-safe (the tracker carries the sequence).
class ChainFrameTracker {
 public:
  // InvalidInput (Make) for a rig the tracker cannot set up.
  static Status Make(const Rig& rig, const ChainTrackOptions& options,
                     std::unique_ptr<ChainFrameTracker>* out);
  // Tracks one frame (the rig's size; the first frame fixes the bit depth and channels) named
  // `name` in the log. `lin` (may be null) receives the frame's linear values.
  Status Track(const Frame& frame, const std::string& name, FrameTrack* track, LightLogEntry* entry,
               LinearFrame* lin = nullptr);

 private:
  ChainFrameTracker(const Rig& rig, const ChainTrackOptions& options)
      : rig_(rig), options_(options) {}
  const Rig& rig_;
  ChainTrackOptions options_;
  TrackerSetup setup_;
  int matte_ = -1;  // the rig's matte white sphere, -1 none
  std::unique_ptr<Tracker> tracker_;
  FrameLinearizer linearizer_;
  LinearFrame lin_;
  std::vector<float> grey_;
};

// Tracks image files (16-bit linear sensor frames or 8-bit photographs) in order. A file that is
// unreadable or of another size than the rig's camera stops with one line naming it. With a matte
// white sphere in the rig, each frame with a light position gets its matte_intensity. `result`
// may be null.
Status TrackFrameFiles(const std::vector<std::string>& files, const Rig& rig,
                       const ChainTrackOptions& options, LightLog* log,
                       ChainTrackResult* result = nullptr);

}  // namespace pif
