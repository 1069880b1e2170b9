#include "capture/chain_track.h"

#include <algorithm>
#include <filesystem>
#include <optional>

#include "capture/photo_tracking.h"
#include "pif/io/frame_file.h"

namespace pif {

Status ChainFrameTracker::Make(const Rig& rig, const ChainTrackOptions& options,
                               std::unique_ptr<ChainFrameTracker>* out) {
  std::unique_ptr<ChainFrameTracker> t(new ChainFrameTracker(rig, options));
  if (Status s = RigSetup(rig, rig.camera.width_px, rig.camera.height_px, &t->setup_); !s.ok())
    return s;
  for (size_t i = 0; i < rig.spheres.size(); ++i)
    if (rig.spheres[i].kind == SphereKind::kMatteWhite) t->matte_ = static_cast<int>(i);
  *out = std::move(t);
  return Status::Ok();
}

Status ChainFrameTracker::Track(const Frame& frame, const std::string& name, FrameTrack* track,
                                LightLogEntry* entry, LinearFrame* lin) {
  const Camera& cam = rig_.camera;
  if (frame.width != cam.width_px || frame.height != cam.height_px)
    return Status::InvalidInput(name + " is " + std::to_string(frame.width) + "x" +
                                std::to_string(frame.height) + ", the rig's camera " +
                                std::to_string(cam.width_px) + "x" + std::to_string(cam.height_px));
  if (!tracker_) {
    if (Status s =
            FrameLinearizer::Make(rig_.response, frame.bit_depth, frame.channels, &linearizer_);
        !s.ok())
      return s;
    tracker_ =
        std::make_unique<Tracker>(setup_, PhotoTrackerOptions(options_.mode, frame.bit_depth));
    const PlanarImage* room = options_.ambient;
    if (options_.mask_room && room && room->width() == cam.width_px &&
        room->height() == cam.height_px) {
      // The spotlight-off frame's brightest channel, as the tracker reads the lit frames.
      std::vector<float> grey(room->plane_size(), 0.0f);
      for (int c = 0; c < room->planes(); ++c) {
        const float* p = room->plane(c);
        for (size_t i = 0; i < grey.size(); ++i) grey[i] = std::max(grey[i], p[i]);
      }
      tracker_->SetRoomImage(grey.data(), cam.width_px, cam.height_px);
    }
  }
  LinearFrame& l = lin ? *lin : lin_;
  // A highlight clips in its brightest channel first: the maximum over channels. Without a caller
  // for the whole linear frame, only the maximum, and the linear values of the matte sphere's box.
  const Status s =
      lin ? linearizer_.Apply(frame, 0, &l, &grey_) : linearizer_.ChannelMax(frame, &grey_);
  if (!s.ok()) return Status(s.code(), name + ": " + s.message());
  const int w = frame.width, h = frame.height;
  *track = tracker_->Track(grey_.data(), w, h, frame.index);
  *entry = LightLogEntryOf(*track, name, frame.exposure_s);
  if (matte_ < 0 || !entry->position_in_cam) return Status::Ok();
  const RigSphere& matte = rig_.spheres[matte_];
  if (!lin)
    if (Status b =
            linearizer_.ApplyBox(frame, MatteBox(cam, matte.center_in_cam, matte.radius), &l);
        !b.ok())
      return b;
  const PlanarImage* ambient = options_.ambient;
  const bool fits = ambient && ambient->width() == w && ambient->height() == h;
  entry->matte_intensity = MatteIntensityOf(l, fits ? ambient : nullptr, cam, matte.center_in_cam,
                                            matte.radius, *entry->position_in_cam);
  return Status::Ok();
}

Status TrackFrameFiles(const std::vector<std::string>& files, const Rig& rig,
                       const ChainTrackOptions& options, LightLog* log, ChainTrackResult* result) {
  const PlanarImage* ambient = options.ambient;
  ChainTrackResult local;
  ChainTrackResult* r = result ? result : &local;
  *r = ChainTrackResult{};
  *log = LightLog{};
  std::optional<SpotAimEstimator> aims;
  try {
    if (options.estimate_spot_aim && rig.table) aims.emplace(rig, options.aim);
  } catch (const std::invalid_argument& e) {
    return Status::InvalidInput(e.what());  // bad aim options
  }
  if (files.empty()) return Status::InvalidInput("no frames to track");
  std::unique_ptr<ChainFrameTracker> tracker;
  if (Status s = ChainFrameTracker::Make(rig, options, &tracker); !s.ok()) return s;
  Frame frame;
  LinearFrame lin;
  const Eigen::Vector3d scene = SpheresCentroid(rig);
  for (size_t i = 0; i < files.size(); ++i) {
    if (Status s = ReadFrameFile(files[i], &frame); !s.ok()) return s;
    frame.index = static_cast<int64_t>(i);
    frame.exposure_s = 0;  // image files carry no exposure here
    FrameTrack t;
    LightLogEntry e;
    const std::string name = std::filesystem::path(files[i]).filename().string();
    if (Status s = tracker->Track(frame, files[i], &t, &e, &lin); !s.ok()) return s;
    e.frame = name;
    if (aims && e.accepted && PositionTrusted(e, scene, options.max_position_std_rel)) {
      const PlanarImage& p = lin.radiance;
      const bool fits = ambient && ambient->width() == p.width() && ambient->height() == p.height();
      aims->Add(static_cast<int>(log->frames.size()), *e.position_in_cam, lin,
                fits ? ambient : nullptr);
    }
    log->frames.push_back(std::move(e));
    r->tracks.push_back(std::move(t));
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
