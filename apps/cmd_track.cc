// `pif track --images DIR [--rig rig.json | --mask SPHERE_MASK.png | --circle x,y,r ...]
// --out lights.lp [--report track.json] [--review DIR] [--sequence]`: the offline Highlight-RTI
// workflow. A folder of photographs is a set of independent stills unless --sequence says it is one
// capture in time order. Writes a standard .lp (count line, then `filename x y z`, x right, y up,
// z towards the camera), a per-image report and review images.
#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <ostream>
#include <sstream>

#include "apps/command.h"
#include "apps/track_review.h"
#include "calibration/rig.h"
#include "capture/frame_radiometry.h"
#include "capture/image_circle_detect.h"
#include "capture/photo_tracking.h"
#include "pif/io/atomic_file.h"
#include "pif/io/lp_file.h"
#include "tracker/track_report.h"

namespace pif {
namespace {

namespace fs = std::filesystem;

// Options of `pif track`.
struct TrackOptions {
  std::string images;                // folder of photographs (png, jpg, tif), in name order
  std::string rig;                   // rig.json (camera + spheres); optional
  std::string mask;                  // image marking the sphere's pixels (white); optional
  std::vector<std::string> circles;  // "x,y,r" image circles (pixels, y down); optional
  std::string out;                   // the .lp file to write
  std::string report;                // the per-image JSON report; optional
  std::string review;                // folder of review images; optional
  bool sequence = false;             // the folder is one capture in time order
  int spheres = 1;                   // spheres to detect when none is given

  bool Check(std::string* why) const {
    if (images.empty()) return *why = "--images is required", false;
    if (out.empty()) return *why = "--out is required", false;
    const int given = !rig.empty() + !mask.empty() + !circles.empty();
    if (given > 1) return *why = "give one of --rig, --mask and --circle", false;
    if (spheres < 1) return *why = "--spheres must be >= 1", false;
    return true;
  }
};

// Parses "x,y,r" (pixels).
Status ParseCircle(const std::string& text, ImageCircle* c) {
  std::istringstream in(text);
  char a = 0, b = 0;
  double x = 0, y = 0, r = 0;
  if (!(in >> x >> a >> y >> b >> r) || a != ',' || b != ',' || !in.eof() || !(r > 0) ||
      !std::isfinite(x) || !std::isfinite(y) || !std::isfinite(r))
    return Status::InvalidInput("--circle '" + text +
                                "' is not x,y,r in pixels (x right, y down, r > 0)");
  c->center_px = {x, y};
  c->radius_px = r;
  return Status::Ok();
}

// The rig's response in words, for the report.
std::string RadiometryNote(const Response& r) {
  std::string note = std::string("the rig's response (") + ResponseKindName(r.kind);
  char buf[64];
  std::snprintf(buf, sizeof buf, ", black level %.4g",
                r.black_level.empty() ? 0.0 : r.black_level[0]);
  return note + buf + ")";
}

std::string CircleText(const ImageCircle& c) {
  char buf[80];
  std::snprintf(buf, sizeof buf, "centre %.1f %.1f px, radius %.1f px", c.center_px.x(),
                c.center_px.y(), c.radius_px);
  return buf;
}

class TrackCommand : public Command {
 public:
  void AddOptions(OptionSet* app) override {
    app->add_option("--images", o_.images, "folder of photographs, tracked in name order");
    app->add_option("--rig", o_.rig, "rig.json: calibrated camera and spheres (perspective)");
    app->add_option("--mask", o_.mask, "image whose white pixels are the sphere");
    app->add_option("--circle", o_.circles, "a sphere's image circle x,y,r in pixels (y down)")
        ->allow_extra_args(false);
    app->add_option("--spheres", o_.spheres, "spheres to detect when none is given")
        ->capture_default_str();
    app->add_option("--out", o_.out, "the .lp light file to write");
    app->add_option("--report", o_.report, "per-image JSON report to write");
    app->add_option("--review", o_.review,
                    "folder for review images (each sphere, highlight marked)");
    app->add_flag("--sequence", o_.sequence,
                  "the images are one capture in time order (video frames): predict the highlight "
                  "from the last frames and check continuity; default: independent stills");
  }

  Status Run(CommandContext& ctx) override {
    std::string why;
    if (!o_.Check(&why)) return Status::InvalidInput(why);
    std::vector<std::string> files;
    if (Status s = ListPhotographs(o_.images, o_.mask, &files); !s.ok()) return s;
    TrackerSetup setup;
    std::string camera_note, radiometry_note;
    int bit_depth = 8;
    TrackerImageReader reader;  // null: ReadTrackerImage (8-bit sRGB, 16-bit linear)
    if (Status s = MakeSetup(files, &setup, &camera_note, &bit_depth, &reader, &radiometry_note);
        !s.ok())
      return s;
    const TrackMode mode = o_.sequence ? TrackMode::kSequence : TrackMode::kStills;
    const std::string mode_note =
        o_.sequence ? "sequence (--sequence: frames in time order, predicted and checked for "
                      "continuity)"
                    : "stills (a folder of photographs: every image judged on its own; "
                      "--sequence for frames in time order)";
    Tracker tracker(setup, PhotoTrackerOptions(mode, bit_depth));
    if (!o_.review.empty()) {
      std::error_code ec;
      fs::create_directories(o_.review, ec);
      if (ec) return Status::IoError("--review " + o_.review + ": " + ec.message());
    }
    Status review_status = Status::Ok();
    auto review = [&](const TrackerImage& im, const PhotoTrack& pt) {
      if (o_.review.empty() || !pt.read || !review_status.ok()) return;
      const std::string name = fs::path(pt.file).filename().string();
      const std::string caption =
          name + (pt.accepted() ? ": accepted" : ": rejected (" + pt.reason + ")");
      review_status = WriteTrackReview(
          (fs::path(o_.review) / (fs::path(name).stem().string() + ".png")).string(), im.grey,
          im.width, im.height, tracker, pt.track, caption);
    };
    const std::vector<PhotoTrack> tracks = TrackPhotographs(files, &tracker, review, reader);
    if (!review_status.ok()) return review_status;
    return Write(ctx, tracks, camera_note, mode_note, radiometry_note);
  }

 private:
  // The .lp, the report and the summary lines; a runtime failure when no image was tracked.
  Status Write(CommandContext& ctx, const std::vector<PhotoTrack>& tracks,
               const std::string& camera_note, const std::string& mode_note,
               const std::string& radiometry_note) const {
    std::vector<LpLight> lights;
    nlohmann::ordered_json report;
    report["camera"] = camera_note;
    report["radiometry"] = radiometry_note;
    report["mode"] = o_.sequence ? "sequence" : "stills";
    report["mode_reason"] = mode_note;
    std::vector<std::string> rejected;
    for (const PhotoTrack& pt : tracks) {
      const std::string name = fs::path(pt.file).filename().string();
      nlohmann::ordered_json j;
      if (pt.read) {
        j = TrackFrameJson(name, pt.track);
      } else {
        j["file"] = name, j["status"] = "rejected", j["reason"] = pt.reason;
      }
      report["frames"].push_back(j);
      if (!pt.accepted()) {
        rejected.push_back(name + " (" + pt.reason + ")");
        continue;
      }
      lights.push_back({name, LpDirFromCamDir(pt.track.light.dir_in_cam), 0});
    }
    report["tracked"] = lights.size();
    report["images"] = tracks.size();
    if (!o_.report.empty())
      if (Status s = WriteFileAtomically(o_.report, report.dump(2) + "\n"); !s.ok()) return s;
    if (lights.empty()) {
      // One line: the reasons counted.
      std::map<std::string, int> reasons;
      for (const PhotoTrack& pt : tracks) ++reasons[pt.reason];
      std::string why;
      for (const auto& [reason, count] : reasons)
        why += (why.empty() ? "" : "; ") + std::to_string(count) + " " + reason;
      return Status::Internal("no image of " + std::to_string(tracks.size()) +
                              " gave a usable highlight (" + why + ")" +
                              (o_.review.empty() ? "; --review DIR shows each sphere" : ""));
    }
    for (const std::string& r : rejected) ctx.err << "rejected: " << r << "\n";
    if (Status s = WriteFileAtomically(o_.out, FormatLp(lights)); !s.ok()) return s;
    ctx.out << "tracked " << lights.size() << " of " << tracks.size() << " images; wrote " << o_.out
            << "\n";
    ctx.out << "camera: " << camera_note << "\n";
    ctx.out << "mode: " << mode_note << "\n";
    ctx.out << "radiometry: " << radiometry_note << "\n";
    return Status::Ok();
  }

  // The tracker setup from the rig, the mask, the circles or the detected spheres, the
  // photographs' bit depth (from the first readable one), and with a rig its radiometry's reader.
  Status MakeSetup(const std::vector<std::string>& files, TrackerSetup* setup, std::string* note,
                   int* bit_depth, TrackerImageReader* reader, std::string* radiometry) const {
    *radiometry = "no rig: 8-bit files decoded as sRGB, 16-bit taken as linear, black level 0";
    std::vector<TrackerImage> first;  // the first readable photograph (or several to detect)
    for (const std::string& f : files) {
      TrackerImage im;
      if (!ReadTrackerImage(f, &im).ok()) continue;
      if (!first.empty() && (im.width != first[0].width || im.height != first[0].height)) continue;
      first.push_back(std::move(im));
      const bool detect = o_.rig.empty() && o_.mask.empty() && o_.circles.empty();
      if (!detect || first.size() >= 16) break;
    }
    if (first.empty()) return Status::InvalidInput("--images " + o_.images + ": no readable image");
    const int w = first[0].width, h = first[0].height;
    *bit_depth = first[0].bit_depth;
    if (!o_.rig.empty()) {
      Rig rig;
      if (Status s = ReadRig(o_.rig, &rig); !s.ok()) return s;
      if (Status s = RigSetup(rig, w, h, setup); !s.ok())
        return Status::InvalidInput("--rig " + o_.rig + ": " + s.message());
      *note = std::string("calibrated (") + ProjectionName(rig.camera.projection) + ", rig " +
              o_.rig + ")";
      FrameLinearizer check;  // a response that does not invert is the rig's fault: one line
      if (Status s = FrameLinearizer::Make(rig.response, *bit_depth, 3, &check); !s.ok())
        return Status::InvalidInput("--rig " + o_.rig + ": " + s.message());
      *reader = RigRadiometryReader(rig.response);
      *radiometry = RadiometryNote(rig.response);
      return Status::Ok();
    }
    std::vector<ImageCircle> circles;
    std::string from;
    if (!o_.mask.empty()) {
      circles.emplace_back();
      if (Status s = CircleFromMask(o_.mask, w, h, &circles[0]); !s.ok()) return s;
      from = "the mask";
    } else if (!o_.circles.empty()) {
      for (const std::string& t : o_.circles) {
        circles.emplace_back();
        if (Status s = ParseCircle(t, &circles.back()); !s.ok()) return s;
      }
      from = "--circle";
    } else {
      if (Status s = DetectImageCircles(first, o_.spheres, &circles); !s.ok()) return s;
      from = "detected in " + std::to_string(first.size()) + " photographs";
    }
    *setup = OrthographicSetup(w, h, circles);
    *note = "unknown: assumed orthographic, looking straight at the sphere";
    for (const ImageCircle& c : circles) *note += " (" + CircleText(c) + ", from " + from + ")";
    return Status::Ok();
  }

  TrackOptions o_;
};

}  // namespace

std::unique_ptr<Command> MakeTrackCommand() { return std::make_unique<TrackCommand>(); }

}  // namespace pif
