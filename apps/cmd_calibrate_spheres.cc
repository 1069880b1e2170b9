// `pif calibrate spheres`: finds and locates the calibration spheres (and the table plane), into
// rig.json (docs/calibration.md).
#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <ostream>

#include "apps/calibrate_parts.h"
#include "apps/command.h"
#include "calibration/image_io.h"
#include "calibration/rig.h"
#include "calibration/spheres/sphere_detect.h"
#include "capture/chain_calibrate.h"

namespace pif {
namespace {

using Json = nlohmann::ordered_json;

struct SpheresOptions {
  std::string rig = "rig.json";     // rig file with the camera; spheres and table are written
  std::vector<std::string> images;  // frames of the static scene (several: median/max used)
  std::vector<double> radius_mm;    // one for all, or one per sphere (left to right); 0: unknown
  std::vector<std::string> kinds;   // override the detected kinds, left to right
  std::string mask;                 // non-zero around each sphere, one region per sphere
  std::vector<std::string> guess;   // approximate spheres "x,y,r" (pixels), one per sphere
  std::string review;               // PNG with the fitted outlines drawn
  bool keep_table = false;          // hold the rig's table plane (e.g. from a board) fixed
  int spheres = 0;                  // how many spheres the scene holds; 0: as many values as
                                    // --radius-mm or --kinds has (if more than one), else any
  bool json = false;                // print JSON
  SphereDetectOptions detect;       // detection
  SphereCalibrationOptions fit;     // edges and refinement

  bool Check(std::string* why) const {
    if (images.empty()) return *why = "--images is required (frames showing the spheres)", false;
    if (radius_mm.empty()) return *why = "--radius-mm is required (0 for unknown radii)", false;
    for (double r : radius_mm) {
      if (!(r >= 0)) return *why = "--radius-mm values must be >= 0 (0: unknown)", false;
    }
    if (!guess.empty() && !mask.empty()) return *why = "give --mask or --guess, not both", false;
    if (spheres < 0) return *why = "--spheres must be >= 0 (0: from --radius-mm or --kinds)", false;
    return detect.Check(why) && fit.Check(why);
  }
};

// The mask of `pif calibrate spheres --guess`: a disc 1.25 times each guessed radius, so the
// detection searches one sphere near each guess. InvalidInput for a malformed guess.
Status MaskFromGuesses(const std::vector<std::string>& guesses, cv::Size size, cv::Mat* mask) {
  *mask = cv::Mat::zeros(size, CV_8UC1);
  for (const std::string& g : guesses) {
    double x, y, r;
    char tail;
    if (std::sscanf(g.c_str(), "%lf,%lf,%lf%c", &x, &y, &r, &tail) != 3 || !(r >= 3) ||
        !(x >= 0 && y >= 0 && x < size.width && y < size.height)) {
      return Status::InvalidInput("--guess '" + g +
                                  "': want x,y,r in pixels (centre inside the image, r >= 3)");
    }
    const double reach = 1.25 * r;
    for (int py = std::max(0, int(y - reach)); py <= std::min(size.height - 1, int(y + reach));
         ++py) {
      for (int px = std::max(0, int(x - reach)); px <= std::min(size.width - 1, int(x + reach));
           ++px) {
        if (std::hypot(px - x, py - y) <= reach) mask->at<uint8_t>(py, px) = 255;
      }
    }
  }
  return Status::Ok();
}

class CalibrateSpheresCommand : public Command {
 public:
  void AddOptions(OptionSet* app) override {
    SpheresOptions& o = options_;
    app->add_option("--rig", o.rig, "rig file with the camera (updated)")->capture_default_str();
    app->add_option("--images", o.images, "frames of the static scene");
    app->add_option("--radius-mm", o.radius_mm,
                    "sphere radius, mm: one for all or one per sphere "
                    "left to right; 0 = unknown (from the table)")
        ->delimiter(',');
    app->add_option("--kinds", o.kinds,
                    "sphere kinds left to right: mirror, glossy_black, "
                    "matte_white, unknown")
        ->delimiter(',');
    app->add_option("--mask", o.mask, "mask image: non-zero around each sphere");
    app->add_option("--guess", o.guess,
                    "approximate sphere x,y,r in pixels (repeat per sphere; instead of --mask)");
    app->add_option("--review", o.review, "write a review PNG with the fitted outlines");
    app->add_flag("--keep-table", o.keep_table, "hold the rig's table plane fixed");
    app->add_option("--spheres", o.spheres,
                    "how many spheres the scene holds (the best candidates are kept); "
                    "0: one per --radius-mm or --kinds value when several are given")
        ->capture_default_str();
    app->add_option("--min-radius-px", o.detect.min_radius_px, "smallest sphere radius, px")
        ->capture_default_str();
    app->add_option("--max-radius-px", o.detect.max_radius_px, "largest sphere radius, px (0 auto)")
        ->capture_default_str();
    app->add_flag("--json", o.json, "print the report as JSON");
  }

  Status Run(CommandContext& ctx) override {
    std::string why;
    if (!options_.Check(&why)) return Status::InvalidInput(why);
    Rig rig;
    Status st = LoadRig(options_.rig, true, &rig);
    if (!st.ok()) return st;
    std::vector<cv::Mat> frames, clipped;  // grey frames; where a colour channel clipped
    st = ReadGrayFrames(options_.images, &frames, &clipped);
    if (!st.ok()) return st;
    st = CheckImageSize(rig, frames[0].cols, frames[0].rows);
    if (!st.ok()) return Status(st.code(), options_.images[0] + ": " + st.message());
    RigSpheresOptions spheres;
    for (double r_mm : options_.radius_mm) spheres.radius_m.push_back(r_mm * 1e-3);
    spheres.kinds = options_.kinds;
    spheres.spheres = options_.spheres;
    spheres.keep_table = options_.keep_table;
    spheres.detect = options_.detect;
    spheres.fit = options_.fit;
    if (!options_.mask.empty()) {
      cv::Mat m;
      st = ReadGrayImage(options_.mask, &m);
      if (!st.ok()) return st;
      spheres.mask = m > 0.5 / 255;
    }
    if (!options_.guess.empty()) {
      st = MaskFromGuesses(options_.guess, frames[0].size(), &spheres.mask);
      if (!st.ok()) return st;
    }
    RigSpheresResult found;
    st = CalibrateRigSpheres(frames, clipped, spheres, &rig, &found);
    if (!st.ok()) return st;
    const SphereCalibration& cal = found.calibration;
    st = WriteRig(options_.rig, rig);
    if (!st.ok()) return st;
    if (!options_.review.empty()) {
      st =
          WritePng(options_.review, DrawSphereReview(PixelMedian(frames), rig.camera, rig.spheres));
      if (!st.ok()) return st;
    }
    Report(rig, cal, ctx);
    return Status::Ok();
  }

 private:
  void Report(const Rig& rig, const SphereCalibration& cal, CommandContext& ctx) const {
    Json j;
    j["rig"] = options_.rig;
    j["refinement"] = cal.summary.BriefReport();
    j["spheres"] = Json::array();
    for (size_t i = 0; i < rig.spheres.size(); ++i) {
      const RigSphere& s = rig.spheres[i];
      const auto& reflection = cal.reflection.at(i);
      j["spheres"].push_back(
          {{"kind", SphereKindName(s.kind)},
           {"outline_from", reflection ? "reflection" : "silhouette"},
           {"reflectance", reflection ? reflection->reflectance : 0.0},
           {"center_in_cam_m", {s.center_in_cam.x(), s.center_in_cam.y(), s.center_in_cam.z()}},
           {"center_std_mm", std::sqrt(s.center_cov.trace()) * 1e3},
           {"radius_mm", s.radius * 1e3},
           {"radius_std_mm", s.radius_std * 1e3},
           {"ellipse_center_px", {s.ellipse.center_px.x(), s.ellipse.center_px.y()}},
           {"fit_rms_px", s.fit_rms_px}});
    }
    if (rig.table) {
      j["table"] = {{"normal_in_cam",
                     {rig.table->plane.normal_in_cam.x(), rig.table->plane.normal_in_cam.y(),
                      rig.table->plane.normal_in_cam.z()}},
                    {"distance_m", rig.table->plane.distance},
                    {"normal_std_deg", rig.table->normal_std_deg},
                    {"source", rig.table->source}};
    }
    j["notes"] = cal.notes;
    if (options_.json) {
      ctx.out << j.dump(2) << "\n";
      return;
    }
    ctx.out << rig.spheres.size() << " spheres (" << cal.summary.BriefReport() << ")\n";
    for (size_t i = 0; i < rig.spheres.size(); ++i) {
      const RigSphere& s = rig.spheres[i];
      ctx.out << "  " << i + 1 << " " << SphereKindName(s.kind) << ": centre ("
              << s.center_in_cam.x() * 1e3 << ", " << s.center_in_cam.y() * 1e3 << ", "
              << s.center_in_cam.z() * 1e3 << ") mm +- " << std::sqrt(s.center_cov.trace()) * 1e3
              << " mm, radius " << s.radius * 1e3 << " mm" << (s.radius_known ? "" : " (solved)")
              << ", outline rms " << s.fit_rms_px << " px";
      if (cal.reflection.at(i)) {
        ctx.out << ", outline from its reflection of the table (R "
                << cal.reflection[i]->reflectance << ")";
      }
      ctx.out << "\n";
    }
    for (const std::string& note : cal.notes) ctx.out << "  note: " << note << "\n";
    if (rig.table) {
      ctx.out << "  table (" << rig.table->source << "): distance " << rig.table->plane.distance
              << " m, normal +- " << rig.table->normal_std_deg << " deg\n";
    }
    ctx.out << "wrote " << options_.rig
            << (options_.review.empty() ? "" : " and " + options_.review) << "\n";
  }

  SpheresOptions options_;
};

// ---- pif calibrate response ----------------------------------------------------------------

}  // namespace

std::unique_ptr<Command> MakeCalibrateSpheresCommand() {
  return std::make_unique<CalibrateSpheresCommand>();
}

}  // namespace pif
