// `pif calibrate response`: the camera's response and black level, into rig.json
// (docs/calibration.md).
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <ostream>

#include "apps/calibrate_parts.h"
#include "apps/command.h"
#include "calibration/image_io.h"
#include "calibration/radiometry/radiometry.h"
#include "calibration/rig.h"
#include "capture/chain_calibrate.h"

namespace pif {
namespace {

using Json = nlohmann::ordered_json;

struct ResponseOptions {
  std::string rig = "rig.json";      // rig file (updated; created if missing)
  std::string curve;                 // linear, srgb or gamma (no bracket)
  double gamma = 2.2;                // exponent of --curve gamma
  std::vector<std::string> bracket;  // exposure bracket of a static scene
  std::vector<double> exposures_ms;  // exposure of each bracket image, ms
  std::vector<std::string> dark;     // dark frames (lens capped) for the black level
  bool json = false;                 // print JSON
  ResponseFitOptions fit;            // the Ceres fit for 16-bit/float brackets

  bool Check(std::string* why) const {
    if (curve.empty() == bracket.empty() && dark.empty()) {
      return *why = "give --curve or --bracket (with --exposures-ms), and/or --dark", false;
    }
    if (!curve.empty() && !bracket.empty())
      return *why = "give --curve or --bracket, not both", false;
    if (!curve.empty() && curve != "linear" && curve != "srgb" && curve != "gamma") {
      return *why = "--curve must be linear, srgb or gamma", false;
    }
    if (!(gamma > 0)) return *why = "--gamma must be > 0", false;
    if (bracket.size() != exposures_ms.size()) {
      return *why = "--exposures-ms needs one value per --bracket image", false;
    }
    return fit.Check(why);
  }
};

class CalibrateResponseCommand : public Command {
 public:
  void AddOptions(OptionSet* app) override {
    ResponseOptions& o = options_;
    app->add_option("--rig", o.rig, "rig file to update")->capture_default_str();
    app->add_option("--curve", o.curve, "known response: linear, srgb or gamma");
    app->add_option("--gamma", o.gamma, "exponent of --curve gamma")->capture_default_str();
    app->add_option("--bracket", o.bracket, "exposure bracket images of a static scene");
    app->add_option("--exposures-ms", o.exposures_ms, "exposure of each bracket image, ms")
        ->delimiter(',');
    app->add_option("--dark", o.dark, "dark frames (lens capped) for the black level");
    app->add_option("--degree", o.fit.degree, "polynomial degree of the 16-bit fit")
        ->capture_default_str();
    app->add_flag("--json", o.json, "print the report as JSON");
  }

  Status Run(CommandContext& ctx) override {
    std::string why;
    if (!options_.Check(&why)) return Status::InvalidInput(why);
    Rig rig;
    Status st = LoadRig(options_.rig, false, &rig);
    if (!st.ok()) return st;
    Response& r = rig.response;
    if (!options_.curve.empty()) {
      ParseResponseKind(options_.curve, &r.kind);
      r.gamma = options_.gamma;
    }
    if (!options_.bracket.empty()) {
      std::vector<cv::Mat> images;
      std::vector<double> times;
      for (size_t i = 0; i < options_.bracket.size(); ++i) {
        cv::Mat m;
        st = ReadRawImage(options_.bracket[i], &m);
        if (!st.ok()) return st;
        images.push_back(m);
        times.push_back(options_.exposures_ms[i] * 1e-3);
      }
      const std::vector<double> black = r.black_level;
      st = CalibrateResponse(images, times, options_.fit, &r);
      if (!st.ok()) return st;
      r.black_level = black;
    }
    if (!options_.dark.empty()) {
      st = CalibrateBlackLevelFromFiles(options_.dark, &r);
      if (!st.ok()) return st;
    }
    if (rig.camera.width_px > 0 && !options_.bracket.empty()) {
      cv::Mat first;
      st = ReadRawImage(options_.bracket[0], &first);
      if (st.ok()) st = CheckImageSize(rig, first.cols, first.rows);
      if (!st.ok()) return st;
    }
    st = WriteRig(options_.rig, rig);
    if (!st.ok()) return st;
    Json j;
    j["rig"] = options_.rig;
    j["kind"] = ResponseKindName(r.kind);
    j["fit_rms"] = r.fit_rms;
    j["black_level"] = r.black_level;
    j["samples"] = Json::array();
    for (double code : {0.1, 0.25, 0.5, 0.75, 1.0}) {
      j["samples"].push_back({{"code", code}, {"linear", r.ToLinear(code)}});
    }
    if (options_.json) {
      ctx.out << j.dump(2) << "\n";
    } else {
      ctx.out << "response " << ResponseKindName(r.kind) << ": code 0.25 -> " << r.ToLinear(0.25)
              << ", 0.5 -> " << r.ToLinear(0.5) << ", 0.75 -> " << r.ToLinear(0.75);
      if (!r.black_level.empty()) ctx.out << "; black level " << r.black_level[0];
      ctx.out << "\nwrote " << options_.rig << "\n";
    }
    return Status::Ok();
  }

 private:
  ResponseOptions options_;
};

// ---- pif calibrate -------------------------------------------------------------------------

}  // namespace

std::unique_ptr<Command> MakeCalibrateResponseCommand() {
  return std::make_unique<CalibrateResponseCommand>();
}

}  // namespace pif
