// `pif track --images DIR [--rig rig.json | --mask SPHERE_MASK.png] --out lights.lp
// [--report track.json]`: the offline Highlight-RTI workflow. Finds the highlight sphere (rig,
// mask, or a Hough circle on the mean image), tracks every image and writes a standard .lp (count
// line, then `filename x y z`, x right, y up, z towards the camera) and a per-frame report.
#include <CLI/CLI.hpp>
#include <Eigen/Geometry>
#include <algorithm>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <opencv2/imgproc.hpp>
#include <ostream>

#include "apps/command.h"
#include "calibration/rig.h"
#include "pif/io/atomic_file.h"
#include "pif/io/image_file.h"
#include "pif/io/lp_file.h"
#include "tracker/tracker.h"

namespace pif {
namespace {

namespace fs = std::filesystem;

// Options of `pif track`.
struct TrackOptions {
  std::string images;  // folder of photographs (png, jpg, tif), tracked in name order
  std::string rig;     // rig.json (camera + spheres); optional
  std::string mask;    // image marking the sphere's pixels (white); optional
  std::string out;     // the .lp file to write
  std::string report;  // the per-frame JSON report; optional

  bool Check(std::string* why) const {
    if (images.empty()) return *why = "--images is required", false;
    if (out.empty()) return *why = "--out is required", false;
    if (!rig.empty() && !mask.empty()) return *why = "give --rig or --mask, not both", false;
    return true;
  }
};

bool IsImage(const fs::path& p) {
  std::string e = p.extension().string();
  std::transform(e.begin(), e.end(), e.begin(), ::tolower);
  return e == ".png" || e == ".jpg" || e == ".jpeg" || e == ".tif" || e == ".tiff";
}

// The image's grey value: the maximum over channels (a highlight clips in its brightest channel).
std::vector<float> Grey(const PlanarImage& im) {
  std::vector<float> g(im.plane(0), im.plane(0) + im.plane_size());
  for (int c = 1; c < im.planes(); ++c)
    for (size_t i = 0; i < g.size(); ++i) g[i] = std::max(g[i], im.plane(c)[i]);
  return g;
}

// An orthographic setup with one sphere given by its image circle (pixels).
TrackerSetup CircleSetup(int w, int h, const Eigen::Vector2d& c_px, double r_px) {
  TrackerSetup s;
  s.camera = OrthographicCamera(w, h, 1.0);
  const Eigen::Vector2d xy = PixelToNormalized(s.camera, c_px);
  s.spheres.push_back({"sphere", {Eigen::Vector3d(xy.x(), xy.y(), 0), r_px / s.camera.fx_px}});
  return s;
}

Status CircleFromMask(const std::string& path, int w, int h, Eigen::Vector2d* c, double* r) {
  LoadedImage m;
  if (Status s = ReadImage(path, &m); !s.ok()) return s;
  if (m.pixels.width() != w || m.pixels.height() != h)
    return Status::InvalidInput("--mask " + path + " differs in size from the images");
  double n = 0;
  Eigen::Vector2d sum = Eigen::Vector2d::Zero();
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      if (m.pixels.at(x, y, 0) > 0.5f) sum += Eigen::Vector2d(x, y), n += 1;
  if (n < 20) return Status::InvalidInput("--mask " + path + " marks fewer than 20 pixels");
  *c = sum / n;
  *r = std::sqrt(n / M_PI);
  return Status::Ok();
}

// The strongest Hough circle of the mean image (a dark glossy or bright chrome ball).
Status CircleFromHough(const std::vector<float>& mean, int w, int h, Eigen::Vector2d* c,
                       double* r) {
  cv::Mat f(h, w, CV_32F, const_cast<float*>(mean.data())), u8;
  f.convertTo(u8, CV_8U, 255.0);
  cv::GaussianBlur(u8, u8, cv::Size(5, 5), 1.5);
  std::vector<cv::Vec3f> circles;
  const int min_r = std::max(8, std::min(w, h) / 40), max_r = std::min(w, h) / 2;
  cv::HoughCircles(u8, circles, cv::HOUGH_GRADIENT, 1.5, std::min(w, h) / 4.0, 100, 40, min_r,
                   max_r);
  if (circles.empty())
    return Status::InvalidInput("no sphere found in the images; give --mask or --rig");
  *c = Eigen::Vector2d(circles[0][0], circles[0][1]);
  *r = circles[0][2];
  return Status::Ok();
}

// The .lp direction (x right, y up, z towards the camera) of a camera-frame (OpenCV) direction.
Eigen::Vector3d LpDirFromCamDir(const Eigen::Vector3d& d) { return {d.x(), -d.y(), -d.z()}; }

nlohmann::ordered_json FrameJson(const std::string& name, const FrameTrack& f) {
  nlohmann::ordered_json j;
  j["file"] = name;
  j["status"] = f.accepted ? "accepted" : "rejected";
  if (!f.accepted) j["reason"] = f.reason;
  if (f.light.ok) {
    const Eigen::Vector3d lp = LpDirFromCamDir(f.light.dir_in_cam);
    j["model"] = LightModelName(f.light.model);
    j["dir_lp"] = {lp.x(), lp.y(), lp.z()};
    if (f.light.model == LightModel::kPoint) {
      const Eigen::Vector3d& p = f.light.position_in_cam;
      j["position_in_cam_m"] = {p.x(), p.y(), p.z()};
      j["position_std_mm"] = f.light.position_std_mm;
    }
    j["dir_std_deg"] = f.light.dir_std_deg;
    j["rms_px"] = f.light.rms_px;
  }
  j["motion_blur"] = f.motion_blur;
  for (const SphereTrack& s : f.spheres) {
    nlohmann::ordered_json js;
    js["status"] = s.status;
    if (s.status == "ok" || s.status == "spurious")
      js["highlight_px"] = {s.highlight_px.x(), s.highlight_px.y()};
    if (s.used) js["residual_px"] = s.residual_px;
    j["spheres"].push_back(js);
  }
  return j;
}

class TrackCommand : public Command {
 public:
  void AddOptions(CLI::App* app) override {
    app->add_option("--images", o_.images, "folder of photographs, tracked in name order");
    app->add_option("--rig", o_.rig, "rig.json: calibrated camera and spheres");
    app->add_option("--mask", o_.mask, "image whose white pixels are the sphere");
    app->add_option("--out", o_.out, "the .lp light file to write");
    app->add_option("--report", o_.report, "per-frame JSON report to write");
  }

  Status Run(CommandContext& ctx) override {
    std::string why;
    if (!o_.Check(&why)) return Status::InvalidInput(why);
    std::vector<fs::path> files;
    std::error_code ec;
    for (const auto& e : fs::directory_iterator(o_.images, ec))
      if (e.is_regular_file() && IsImage(e.path()) &&
          (o_.mask.empty() || !fs::equivalent(e.path(), o_.mask, ec)))
        files.push_back(e.path());
    if (ec) return Status::NotFound("--images " + o_.images + ": " + ec.message());
    std::sort(files.begin(), files.end());
    if (files.empty()) return Status::InvalidInput("--images " + o_.images + " holds no images");
    std::vector<std::vector<float>> greys;
    int w = 0, h = 0;
    for (const fs::path& p : files) {
      LoadedImage im;
      // 8-bit files are sRGB photographs: decode to linear light; 16-bit files are taken as linear.
      if (Status s = ReadImage(p.string(), &im); !s.ok()) return s;
      if (im.bit_depth == 8) SrgbToLinear(&im.pixels);
      if (greys.empty()) w = im.pixels.width(), h = im.pixels.height();
      if (im.pixels.width() != w || im.pixels.height() != h)
        return Status::InvalidInput(p.string() + " differs in size from " + files[0].string());
      greys.push_back(Grey(im.pixels));
    }
    TrackerSetup setup;
    std::string camera_note;
    if (Status s = MakeSetup(greys, w, h, &setup, &camera_note); !s.ok()) return s;
    TrackerOptions to;
    to.temporal = false;          // an image set is in no particular order
    to.occlusion_fraction = 1.0;  // every image is lit differently: no reference to compare
    Tracker tracker(setup, to);
    std::vector<LpLight> lights;
    nlohmann::ordered_json report;
    report["camera"] = camera_note;
    std::vector<std::string> rejected;
    for (size_t i = 0; i < files.size(); ++i) {
      const FrameTrack f = tracker.Track(greys[i].data(), w, h, static_cast<int64_t>(i));
      const std::string name = files[i].filename().string();
      report["frames"].push_back(FrameJson(name, f));
      if (!f.accepted) {
        rejected.push_back(name + " (" + f.reason + ")");
        continue;
      }
      lights.push_back({name, LpDirFromCamDir(f.light.dir_in_cam), 0});
    }
    if (lights.empty()) return Status::InvalidInput("no image gave a usable highlight");
    if (Status s = WriteFileAtomically(o_.out, FormatLp(lights)); !s.ok()) return s;
    if (!o_.report.empty())
      if (Status s = WriteFileAtomically(o_.report, report.dump(2) + "\n"); !s.ok()) return s;
    ctx.out << "tracked " << lights.size() << " of " << files.size() << " images; wrote " << o_.out
            << "\n";
    ctx.out << "camera: " << camera_note << "\n";
    for (const std::string& r : rejected) ctx.err << "rejected: " << r << "\n";
    return Status::Ok();
  }

 private:
  Status MakeSetup(const std::vector<std::vector<float>>& greys, int w, int h, TrackerSetup* setup,
                   std::string* note) const {
    if (!o_.rig.empty()) {
      Rig rig;
      if (Status s = ReadRig(o_.rig, &rig); !s.ok()) return s;
      if (Status s = CheckImageSize(rig, w, h); !s.ok()) return s;
      setup->camera = rig.camera;
      for (size_t i = 0; i < rig.spheres.size(); ++i) {
        const RigSphere& rs = rig.spheres[i];
        if (rs.kind != RigSphereKind::kMirror && rs.kind != RigSphereKind::kGlossyBlack) continue;
        setup->spheres.push_back({"sphere" + std::to_string(i), {rs.center_in_cam, rs.radius}});
      }
      if (setup->spheres.empty())
        return Status::InvalidInput("--rig " + o_.rig + " has no chrome or glossy black sphere");
      *note = std::string("calibrated (") + ProjectionName(rig.camera.projection) + ", rig " +
              o_.rig + ")";
      return Status::Ok();
    }
    Eigen::Vector2d c;
    double r = 0;
    if (!o_.mask.empty()) {
      if (Status s = CircleFromMask(o_.mask, w, h, &c, &r); !s.ok()) return s;
    } else {
      std::vector<float> mean(greys[0].size(), 0.0f);
      for (const auto& g : greys)
        for (size_t i = 0; i < g.size(); ++i) mean[i] += g[i] / greys.size();
      if (Status s = CircleFromHough(mean, w, h, &c, &r); !s.ok()) return s;
    }
    *setup = CircleSetup(w, h, c, r);
    char buf[200];
    std::snprintf(buf, sizeof buf,
                  "unknown: assumed orthographic, looking straight at the sphere (centre %.1f "
                  "%.1f px, radius %.1f px, from the %s)",
                  c.x(), c.y(), r, o_.mask.empty() ? "Hough circle of the mean image" : "mask");
    *note = buf;
    return Status::Ok();
  }

  TrackOptions o_;
};

}  // namespace

std::unique_ptr<Command> MakeTrackCommand() { return std::make_unique<TrackCommand>(); }

}  // namespace pif
