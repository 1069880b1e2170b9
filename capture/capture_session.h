#pragma once
// The live capture session: grab -> track -> accept or reject -> journal, on three threads joined
// by bounded queues, with the coverage of light directions kept live so the person holding the
// light is told which directions are still missing, and the session stops itself when the
// largest gap is below the target. Data flow of ARCHITECTURE.md: FrameSource -> CaptureSession ->
// Tracker -> accepted frame + light sample -> Journal (SessionWriter).
#include <Eigen/Core>
#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "calibration/rig.h"
#include "capture/chain_track.h"
#include "capture/coverage.h"
#include "capture/session_folder.h"
#include "pif/io/frame_source.h"
#include "pif/util/status.h"

namespace pif {

// Options of a capture session.
struct CaptureOptions {
  double target_gap_deg = 15;      // stop once the largest gap is below this (0: never)
  int64_t max_frames = 0;          // stop after this many frames grabbed (0: no limit)
  double min_separation_deg = 3;   // reject a light within this angle of one already held
  double max_dir_std_deg = 2;      // reject a light whose direction σ is larger (degrees)
  bool reject_motion_blur = true;  // reject frames whose highlights are smeared
  int queue_frames = 8;  // capacity of each queue between the threads (frames: 0.27 s at 30 fps)
  // A live camera does not wait: a frame that finds the track queue full is dropped (counted).
  // A file or a replay waits instead.
  bool drop_when_full = true;
  ChainTrackOptions track;  // the tracker (sequence mode) and the matte reading
  // The coverage (from 10 degrees above the table: a handheld light is seldom lower).
  CoverageOptions coverage = [] {
    CoverageOptions c;
    c.min_elevation_deg = 10;
    return c;
  }();
  // False with the violated rule in *why.
  bool Check(std::string* why) const;
};

// What the session has done so far (a snapshot; every count since this run started, plus what a
// resumed journal held).
struct CaptureProgress {
  int64_t grabbed = 0;           // frames the source delivered
  int64_t tracked = 0;           // frames the tracker saw
  int64_t accepted = 0;          // frames journaled as accepted (with a resumed journal's)
  int64_t dropped = 0;           // frames lost because a queue was full (track or write)
  int64_t dropped_at_write = 0;  // of those, accepted frames the writer could not take in time
  std::map<std::string, int64_t> rejected;                     // reason -> frames
  int samples = 0;                                             // light directions held
  double max_gap_deg = 90;                                     // the largest gap of the coverage
  Eigen::Vector3d largest_gap_dir = Eigen::Vector3d::UnitZ();  // hemisphere frame
  // Where the light should go next: the nearest of the large gaps from the last light
  // (HemisphereCoverage::NearestLargeGapDir), hemisphere frame.
  Eigen::Vector3d hint_dir = Eigen::Vector3d::UnitZ();
  std::optional<Eigen::Vector3d> last_dir;  // the last tracked light, hemisphere frame
  double elapsed_s = 0;                     // since Run() started
  double fps = 0;                           // frames tracked per second, over the run
};

// The outcome of a session.
struct CaptureReport {
  CaptureProgress progress;
  std::string stopped_by;     // "target gap", "max frames", "end of stream", "stopped", "error"
  double latency_ms_p50 = 0;  // grab to journal, accepted frames
  double latency_ms_p95 = 0;
  double write_ms_median = 0;  // one accepted frame's PNG + journal line
};

// The direction of the hemisphere the coverage is kept in: the table frame (z up) when the rig
// has a table, else the RTI convention (x right, y up in the image, z towards the camera).
Eigen::Vector3d HemisphereDirOf(const Rig& rig, const Eigen::Vector3d& dir_in_cam);
// The inverse: a hemisphere direction back in the camera frame.
Eigen::Vector3d CamDirOfHemisphere(const Rig& rig, const Eigen::Vector3d& dir_in_hemisphere);

// Tracks one frame into the tracker's outcome and the light log's entry. The session's own is a
// ChainFrameTracker on the rig; a bench may plug in the truth to tell the tracker's share.
using SessionFrameTracker =
    std::function<Status(const Frame& frame, FrameTrack* track, LightLogEntry* entry)>;

// A capture session into a session folder.
class CaptureSession {
 public:
  // `rig` and `writer` must outlive the session. Throws std::invalid_argument for bad options.
  CaptureSession(const Rig& rig, const CaptureOptions& options, SessionWriter* writer);
  ~CaptureSession();

  // The directions already held (a resumed journal's accepted frames).
  void Seed(const LightLog& held);
  // Runs until the source ends, max_frames, the target gap, Stop() or a failure; joins its
  // threads before it returns. A camera that fails or is unplugged ends the session cleanly with
  // everything captured kept (its status returned); a failing disk stops it with the status.
  Status Run(FrameSource* source, CaptureReport* report);
  // Asks Run() to stop (thread-safe; from a signal handler use the flag of StopFlag()).
  void Stop() { stop_ = true; }
  std::atomic<bool>* StopFlag() { return &stop_; }
  // A snapshot (thread-safe).
  CaptureProgress Progress() const;
  // A snapshot once every frame grabbed so far is tracked (or dropped), the session stops or
  // `timeout_s` passes: the screen of a person who waits for it to catch up. A replayed closed
  // loop (drop_when_full false) that reads its hint here does not depend on the machine's load.
  CaptureProgress ProgressWhenCaughtUp(double timeout_s = 60) const;
  // The held light directions, hemisphere frame (thread-safe copy).
  std::vector<Eigen::Vector3d> HeldDirections() const;
  // Replaces the tracker (call before Run()).
  void set_tracker(SessionFrameTracker tracker) { tracker_ = std::move(tracker); }
  // Called on the track thread after each tracked frame (for a live view); may be empty.
  std::function<void(const Frame& frame, const CaptureProgress& progress)> on_frame;

 private:
  struct Impl;
  const Rig& rig_;
  CaptureOptions options_;
  SessionWriter* writer_;
  std::atomic<bool> stop_{false};
  mutable std::mutex mutex_;                 // guards progress_ and coverage_
  mutable std::condition_variable tracked_;  // notified after each tracked frame and on a failure
  CaptureProgress progress_;
  HemisphereCoverage coverage_;
  SessionFrameTracker tracker_;
  std::vector<Eigen::Vector3d> held_;  // the held lights, hemisphere frame (the track thread's)
};

}  // namespace pif
