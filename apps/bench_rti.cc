// `pif bench rti`: leave-one-out on an RTI capture (default ../shared/data/rti-dome-synthetic): for
// each light, build from the other lights (fit + codec), relight at the held-out direction and
// compare with its photograph by PSNR over the whole image in 8-bit sRGB.
#include <chrono>
#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <ostream>
#include <sstream>

#include "apps/build_options.h"
#include "apps/command.h"
#include "dataset/rti_build.h"
#include "dataset/rti_relight.h"
#include "eval/rti_baselines.h"
#include "pif/sh.h"
#include "pif/sh_order.h"
#include "pif/srgb.h"
#include "pif/util/progress.h"

namespace pif {
namespace {

// Options of `pif bench rti`.
struct BenchRtiOptions {
  std::string data_dir = "../shared/data/rti-dome-synthetic";  // folder with dirs.lp and photos
  std::string lp_name = "dirs.lp";                             // light file inside data_dir
  std::vector<int> lmax = {2, 3, 4, 5, 6};                     // bands to measure
  std::vector<double> lambda = {3e-4};                         // Tikhonov weights to measure
  std::vector<std::string> fit_space = {"srgb"};               // "srgb" and/or "linear"
  RtiBuildOptions build;                                       // the rest of the build settings
  bool baselines = true;                                       // PTM-6, HSH-9, HSH-16 rows too
  bool json = false;                                           // print JSON

  bool Check(std::string* why) const {
    if (lmax.empty() || lambda.empty() || fit_space.empty()) {
      return *why = "give at least one --lmax, --lambda and --fit-space", false;
    }
    return build.Check(why);
  }
};

// 8-bit sRGB code of a value of `space`.
double Code8(float v, ColorEncoding space) {
  const float enc = space == ColorEncoding::kLinear ? LinearToSrgb(std::max(v, 0.0f)) : v;
  return std::round(std::clamp(enc, 0.0f, 1.0f) * 255.0f);
}

// PSNR (dB, peak 255) of a relit linear image against a photograph stored in `space`.
double Psnr8(const PlanarImage& relit_linear, const PlanarImage& photo, ColorEncoding space) {
  double se = 0.0;
  const auto& a = relit_linear.data();
  const auto& b = photo.data();
  for (size_t i = 0; i < a.size(); ++i) {
    const double d = Code8(a[i], ColorEncoding::kLinear) - Code8(b[i], space);
    se += d * d;
  }
  const double mse = se / static_cast<double>(a.size());
  return mse > 0 ? 10.0 * std::log10(255.0 * 255.0 / mse) : 99.0;
}

double Since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

// One measured row.
nlohmann::ordered_json MeasureSetting(const BenchRtiOptions& o, const RtiBuildOptions& build,
                                      ColorEncoding space, bool quiet) {
  RtiLoadOptions load;
  load.images_dir = o.data_dir;
  load.lp_path = (std::filesystem::path(o.data_dir) / o.lp_name).string();
  load.fit_space = space;
  load.quiet = true;
  // The full build, timed end to end (load, fit, encode, serialise).
  const auto t0 = std::chrono::steady_clock::now();
  RtiCapture all;
  ThrowIfError(LoadRtiCapture(load, &all));
  RtiBuildResult full;
  ThrowIfError(BuildRtiDataset(all, build, "", &full));
  const size_t bytes = SerializePif(full.dataset).size();
  const double build_s = Since(t0);
  // Leave one out.
  const int n = static_cast<int>(all.light_dirs.size());
  double sum = 0.0, worst = 1e9;
  std::vector<double> per_light;
  ProgressReporter progress("loo lmax " + std::to_string(build.lmax), n, quiet);
  for (int i = 0; i < n; ++i) {
    RtiCapture rest = all;
    rest.light_dirs.erase(rest.light_dirs.begin() + i);
    rest.images.erase(rest.images.begin() + i);
    rest.files.erase(rest.files.begin() + i);
    RtiBuildResult r;
    ThrowIfError(BuildRtiDataset(rest, build, "", &r));
    const ShMaps decoded = DecodePifMaps(r.dataset, build.threads);
    DirectionalLight light;
    light.dir_in_light = all.light_dirs[i];
    const PlanarImage relit =
        RelightLinear(decoded, r.dataset.header.colour_space, {light}, build.threads);
    const double psnr = Psnr8(relit, all.images[i], all.fit_space);
    per_light.push_back(psnr);
    sum += psnr;
    worst = std::min(worst, psnr);
    progress.Update();
  }
  progress.Done();
  nlohmann::ordered_json row;
  row["lmax"] = build.lmax;
  row["order"] = build.adaptive_order ? "auto" : "fixed";
  if (!full.block_lmax.empty()) {
    row["mean_coeffs"] = MeanCoeffs(full.block_lmax);
  }
  row["lambda"] = build.auto_lambda ? full.fit.lambda : build.lambda;
  row["lambda_rule"] = build.auto_lambda ? "gcv" : "given";
  row["fit_space"] = ColorEncodingName(space);
  row["quality"] = build.quality;
  if (build.target_psnr_db > 0) row["target_psnr_db"] = build.target_psnr_db;
  row["mask_black"] = build.mask_black;
  row["basis"] = build.hemisphere_basis ? "hemisphere_sh" : "sh";
  row["loo_psnr_db"] = sum / n;
  row["loo_min_db"] = worst;
  row["bytes"] = bytes;
  row["build_s"] = build_s;
  row["fit_s"] = full.fit_s;
  row["encode_s"] = full.encode_s;
  row["codec_psnr_db"] = full.codec.psnr_db;
  row["per_light_db"] = per_light;
  return row;
}

class BenchRtiCommand : public Command {
 public:
  void AddOptions(OptionSet* app) override {
    app->add_option("--data", o_.data_dir, "capture folder")->capture_default_str();
    app->add_option("--lp", o_.lp_name, "light file inside the folder")->capture_default_str();
    app->add_option("--lmax", o_.lmax, "bands to measure")->delimiter(',');
    app->add_option("--lambda", o_.lambda, "Tikhonov weights to measure")->delimiter(',');
    app->add_option("--fit-space", o_.fit_space, "srgb and/or linear")->delimiter(',');
    AddBuildOptions(app, &o_.build, &order_);
    app->add_option("--baselines", o_.baselines,
                    "also PTM-6, HSH-9, HSH-16 fitted the usual way, left one out (true|false)")
        ->capture_default_str();
    app->add_flag("--json", o_.json, "print JSON");
  }

  Status Run(CommandContext& ctx) override {
    if (Status s = ParseOrderOption(order_, &o_.build.adaptive_order); !s.ok()) return s;
    std::vector<ColorEncoding> spaces;
    for (const std::string& name : o_.fit_space) {
      if (Status s = ParseFitSpace(name, &spaces.emplace_back()); !s.ok()) return s;
    }
    std::string why;
    if (!o_.Check(&why)) return Status::InvalidInput(why);
    const std::string lp = (std::filesystem::path(o_.data_dir) / o_.lp_name).string();
    if (!std::filesystem::exists(lp)) {
      ctx.out << (o_.json ? "{\"skipped\": \"" : "skipped: ") << "no RTI capture at '" << lp
              << "' (give --data DIR)" << (o_.json ? "\"}\n" : "\n");
      return Status::Ok();
    }
    nlohmann::ordered_json rows = nlohmann::ordered_json::array();
    for (ColorEncoding space : spaces) {
      for (int lmax : o_.lmax) {
        for (double lambda : o_.lambda) {
          RtiBuildOptions b = o_.build;
          b.lmax = lmax;
          b.lambda = lambda;
          nlohmann::ordered_json row = MeasureSetting(o_, b, space, ctx.quiet);
          if (!o_.json) {
            std::ostringstream line;
            line << ColorEncodingName(space) << " lmax " << lmax << " lambda " << lambda << ": loo "
                 << row["loo_psnr_db"].get<double>() << " dB (min "
                 << row["loo_min_db"].get<double>() << "), " << row["bytes"] << " bytes, build "
                 << row["build_s"].get<double>() << " s\n";
            ctx.out << line.str() << std::flush;
          }
          rows.push_back(row);
        }
      }
    }
    nlohmann::ordered_json baselines;
    if (o_.baselines) {
      RtiLoadOptions load;
      load.images_dir = o_.data_dir;
      load.lp_path = lp;
      load.fit_space = ColorEncoding::kSrgb;  // the photographs as stored
      load.quiet = true;
      RtiCapture capture;
      if (Status s = LoadRtiCapture(load, &capture); !s.ok()) return s;
      baselines = MeasureRtiBaselines(capture, o_.build.threads, ctx.quiet);
      if (!o_.json)
        for (auto it = baselines.begin(); it != baselines.end(); ++it)
          ctx.out << it.key() << " (usual fit): loo " << (*it)["loo_psnr_db"].get<double>()
                  << " dB (min " << (*it)["loo_min_db"].get<double>() << "), " << (*it)["bytes"]
                  << " bytes raw\n";
    }
    if (o_.json) {
      nlohmann::ordered_json j;
      j["subject"] = "rti";
      j["data"] = o_.data_dir;
      j["anchor_hsh9_loo_psnr_db"] = 21.19;
      j["rows"] = rows;
      if (o_.baselines) j["baselines"] = baselines;
      ctx.out << j.dump(2) << "\n";
    }
    return Status::Ok();
  }

 private:
  BenchRtiOptions o_;
  std::string order_ = "fixed";  // --order
};

}  // namespace

std::unique_ptr<Command> MakeBenchRtiCommand() { return std::make_unique<BenchRtiCommand>(); }

}  // namespace pif
