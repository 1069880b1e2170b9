#include "eval/tracker_real_eval.h"

#include <Eigen/Geometry>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>

#include "capture/image_circle_detect.h"
#include "capture/photo_tracking.h"
#include "pif/util/angle.h"
#include "tracker/track_report.h"

namespace pif {
namespace {

namespace fs = std::filesystem;

constexpr int kImages = 12;  // lights of the PSBox capture

// circle_data.txt: x, y (1-based, y up from the bottom row), r.
bool ReadCircle(const fs::path& probe, int height_px, ImageCircle* c) {
  std::ifstream in(probe / "circle_data.txt");
  double x = 0, y = 0, r = 0;
  if (!(in >> x >> y >> r)) return false;
  *c = {{x - 1, height_px - y}, r};
  return true;
}

// A light_directions.txt (3 rows x 12 columns, .lp frame) as one direction per image.
bool ReadDirections(const fs::path& file, std::vector<Eigen::Vector3d>* dirs) {
  std::ifstream in(file);
  double v[3][kImages];
  for (auto& row : v)
    for (double& e : row)
      if (!(in >> e)) return false;
  dirs->clear();
  for (int i = 0; i < kImages; ++i) dirs->push_back({v[0][i], v[1][i], v[2][i]});
  return true;
}

// One probe tracked from its stills: directions (.lp frame; zero when rejected) and the time.
struct ProbeRun {
  std::vector<Eigen::Vector3d> dir_lp;
  std::vector<std::string> centre, reason;
  ImageCircle circle;
  int tracked = 0;
  double ms_per_image = 0;
};

bool RunProbe(const fs::path& probe, bool detect, ProbeRun* run, std::string* why) {
  std::vector<std::string> files;
  for (int i = 1; i <= kImages; ++i) {
    char name[32];
    std::snprintf(name, sizeof name, "Image_%02d.JPG", i);
    files.push_back((probe / name).string());
  }
  std::vector<TrackerImage> images(files.size());
  for (size_t i = 0; i < files.size(); ++i)
    if (Status s = ReadTrackerImage(files[i], &images[i]); !s.ok())
      return *why = s.message(), false;
  const int w = images[0].width, h = images[0].height;
  if (detect) {
    std::vector<ImageCircle> found;
    if (Status s = DetectImageCircles(images, 1, &found); !s.ok()) return *why = s.message(), false;
    run->circle = found[0];
  } else if (!ReadCircle(probe, h, &run->circle)) {
    return *why = "no circle_data.txt in " + probe.string(), false;
  }
  const auto t0 = std::chrono::steady_clock::now();
  Tracker tracker(OrthographicSetup(w, h, {run->circle}),
                  PhotoTrackerOptions(TrackMode::kStills, images[0].bit_depth));
  for (const TrackerImage& im : images) {
    const FrameTrack f = tracker.Track(im.grey.data(), w, h, 0);
    run->dir_lp.push_back(f.accepted ? LpDirFromCamDir(f.light.dir_in_cam)
                                     : Eigen::Vector3d::Zero());
    run->tracked += f.accepted;
    run->reason.push_back(f.reason);
    const SphereTrack& s = f.spheres[0];
    run->centre.push_back(s.from_core    ? "clipped_core"
                          : s.clipped_px ? "rim_contour"
                                         : "unclipped_fit");
  }
  run->ms_per_image =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count() /
      kImages;
  return true;
}

// Mean and max of the angles between two direction lists over the images both have.
nlohmann::ordered_json Agreement(const std::vector<Eigen::Vector3d>& a,
                                 const std::vector<Eigen::Vector3d>& b) {
  double sum = 0, worst = 0;
  int n = 0;
  nlohmann::ordered_json per = nlohmann::ordered_json::array();
  for (size_t i = 0; i < a.size() && i < b.size(); ++i) {
    if (a[i].norm() == 0 || b[i].norm() == 0) {
      per.push_back(nullptr);
      continue;
    }
    const double e = AngleDeg(a[i], b[i]);
    per.push_back(e);
    sum += e, worst = std::max(worst, e), ++n;
  }
  nlohmann::ordered_json j;
  j["mean_deg"] = n ? sum / n : NAN;
  j["max_deg"] = worst;
  j["images"] = n;
  j["per_image_deg"] = per;
  return j;
}

// The figures of one way of finding the circle (given or detected).
nlohmann::ordered_json EvaluateCircles(const fs::path& root, bool detect) {
  nlohmann::ordered_json j;
  ProbeRun runs[2];
  std::vector<Eigen::Vector3d> toolbox[2];
  for (int p = 0; p < 2; ++p) {
    const fs::path probe = root / ("LightProbe-" + std::to_string(p + 1));
    std::string why;
    if (!RunProbe(probe, detect, &runs[p], &why)) {
      j["error"] = why;
      return j;
    }
    ReadDirections(probe / "light_directions.txt", &toolbox[p]);
    nlohmann::ordered_json jp;
    jp["tracked"] = runs[p].tracked;
    jp["images"] = kImages;
    jp["circle_px"] = {runs[p].circle.center_px.x(), runs[p].circle.center_px.y(),
                       runs[p].circle.radius_px};
    jp["ms_per_image"] = runs[p].ms_per_image;
    jp["vs_toolbox"] = Agreement(runs[p].dir_lp, toolbox[p]);
    for (int i = 0; i < kImages; ++i) {
      nlohmann::ordered_json ji;
      ji["image"] = i + 1;
      const Eigen::Vector3d& d = runs[p].dir_lp[i];
      if (d.norm() > 0) {
        ji["dir_lp"] = {d.x(), d.y(), d.z()};
        ji["centre"] = runs[p].centre[i];
      } else {
        ji["reason"] = runs[p].reason[i];
      }
      jp["per_image"].push_back(ji);
    }
    j["probe" + std::to_string(p + 1)] = jp;
  }
  j["tracked"] = runs[0].tracked + runs[1].tracked;
  j["images"] = 2 * kImages;
  j["probes_agree"] = Agreement(runs[0].dir_lp, runs[1].dir_lp);
  // The toolbox's own agreement between its two probes, for comparison.
  j["toolbox_probes_agree_mean_deg"] = Agreement(toolbox[0], toolbox[1])["mean_deg"];
  std::vector<Eigen::Vector3d> mean_toolbox;
  if (ReadDirections(root / "light_directions.txt", &mean_toolbox)) {
    std::vector<Eigen::Vector3d> ours;
    for (int i = 0; i < kImages; ++i) {
      const Eigen::Vector3d a = runs[0].dir_lp[i], b = runs[1].dir_lp[i];
      ours.push_back(a.norm() > 0 && b.norm() > 0 ? Eigen::Vector3d((a + b).normalized())
                                                  : Eigen::Vector3d::Zero());
    }
    j["vs_toolbox_mean_dirs"] = Agreement(ours, mean_toolbox);
  }
  return j;
}

}  // namespace

nlohmann::ordered_json EvaluateRealProbes(const std::string& data_dir) {
  nlohmann::ordered_json j;
  if (!fs::exists(fs::path(data_dir) / "LightProbe-1")) {
    j["skipped"] = "no " + data_dir + " (the shared real-photograph data is absent)";
    return j;
  }
  j["data"] = data_dir;
  j["mode"] = "stills";
  j["camera"] = "unknown: orthographic";
  j["given_circles"] = EvaluateCircles(data_dir, false);
  j["detected_circles"] = EvaluateCircles(data_dir, true);
  return j;
}

std::string RealProbesTable(const nlohmann::ordered_json& real) {
  if (real.contains("skipped"))
    return "real photographs: skipped: " + real["skipped"].get<std::string>() + "\n";
  std::string s = "real photographs (PSBox probes, stills, orthographic):\n";
  for (const char* key : {"given_circles", "detected_circles"}) {
    const nlohmann::ordered_json& r = real[key];
    char line[300];
    if (r.contains("error")) {
      std::snprintf(line, sizeof line, "  %-16s error: %s\n", key,
                    r["error"].get<std::string>().c_str());
    } else {
      std::snprintf(
          line, sizeof line,
          "  %-16s tracked %d/%d  probes agree %.3f deg mean (%.3f max; toolbox %.3f)  vs "
          "toolbox %.3f / %.3f deg\n",
          key, r["tracked"].get<int>(), r["images"].get<int>(),
          r["probes_agree"]["mean_deg"].get<double>(), r["probes_agree"]["max_deg"].get<double>(),
          r["toolbox_probes_agree_mean_deg"].get<double>(),
          r["probe1"]["vs_toolbox"]["mean_deg"].get<double>(),
          r["probe2"]["vs_toolbox"]["mean_deg"].get<double>());
    }
    s += line;
  }
  return s;
}

}  // namespace pif
