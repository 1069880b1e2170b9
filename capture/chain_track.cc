#include "capture/chain_track.h"

#include <algorithm>
#include <filesystem>
#include <optional>

#include "capture/frame_radiometry.h"
#include "capture/photo_tracking.h"

namespace pif {

Status TrackFrameFiles(const std::vector<std::string>& files, const Rig& rig,
                       const ChainTrackOptions& options, LightLog* log, ChainTrackResult* result) {
  const TrackMode mode = options.mode;
  const PlanarImage* ambient = options.ambient;
  ChainTrackResult local;
  ChainTrackResult* r = result ? result : &local;
  *r = ChainTrackResult{};
  std::vector<FrameTrack>* tracks = &r->tracks;
  int matte = -1;
  for (size_t i = 0; i < rig.spheres.size(); ++i)
    if (rig.spheres[i].kind == RigSphereKind::kMatteWhite) matte = static_cast<int>(i);
  *log = LightLog{};
  std::optional<SpotAimEstimator> aims;
  try {
    if (options.estimate_spot_aim && rig.table) aims.emplace(rig, options.aim);
  } catch (const StatusError& e) {
    return e.status();  // bad aim options
  }
  if (files.empty()) return Status::InvalidInput("no frames to track");
  TrackerSetup setup;
  if (Status s = RigSetup(rig, rig.camera.width_px, rig.camera.height_px, &setup); !s.ok())
    return s;
  std::unique_ptr<Tracker> tracker;
  FrameLinearizer linearizer;
  Frame frame;
  LinearFrame lin;
  std::vector<float> grey;
  for (size_t i = 0; i < files.size(); ++i) {
    if (Status s = ReadFrameFile(files[i], &frame); !s.ok()) return s;
    frame.index = static_cast<int64_t>(i);
    if (frame.width != rig.camera.width_px || frame.height != rig.camera.height_px)
      return Status::InvalidInput(files[i] + " is " + std::to_string(frame.width) + "x" +
                                  std::to_string(frame.height) + ", the rig's camera " +
                                  std::to_string(rig.camera.width_px) + "x" +
                                  std::to_string(rig.camera.height_px));
    if (!tracker) {
      if (Status s =
              FrameLinearizer::Make(rig.response, frame.bit_depth, frame.channels, &linearizer);
          !s.ok())
        return s;
      tracker = std::make_unique<Tracker>(setup, PhotoTrackerOptions(mode, frame.bit_depth));
    }
    if (Status s = linearizer.Apply(frame, 0, &lin); !s.ok())
      return Status(s.code(), files[i] + ": " + s.message());
    // A highlight clips in its brightest channel first: the maximum over channels.
    const PlanarImage& p = lin.radiance;
    grey.assign(p.plane(0), p.plane(0) + p.plane_size());
    for (int c = 1; c < p.planes(); ++c)
      for (size_t k = 0; k < grey.size(); ++k) grey[k] = std::max(grey[k], p.plane(c)[k]);
    const FrameTrack t = tracker->Track(grey.data(), p.width(), p.height(), frame.index);
    LightLogEntry e = LightLogEntryOf(t, std::filesystem::path(files[i]).filename().string(), 0);
    if (matte >= 0 && e.position_in_cam) {
      const bool fits = ambient && ambient->width() == p.width() && ambient->height() == p.height();
      e.matte_intensity = MatteIntensityOf(lin, fits ? ambient : nullptr, rig.camera,
                                           rig.spheres[matte].center_in_cam,
                                           rig.spheres[matte].radius, *e.position_in_cam);
    }
    if (aims && e.accepted && e.position_in_cam) {
      const bool fits = ambient && ambient->width() == p.width() && ambient->height() == p.height();
      aims->Add(static_cast<int>(log->frames.size()), *e.position_in_cam, lin,
                fits ? ambient : nullptr);
    }
    log->frames.push_back(std::move(e));
    tracks->push_back(t);
  }
  // The aims need every frame's light (the albedo is shared), so they come after the last frame.
  if (aims && aims->frames() > 0) {
    // No lit table block: the frames keep no aim (the build aims at the image centre), and say so.
    const Status s = aims->Estimate(log, &r->aim);
    r->aim_estimated = s.ok();
    if (!s.ok()) r->aim_why = s.message();
  }
  return Status::Ok();
}

}  // namespace pif
