// `pif build SESSION --out DATASET.pif`: a capture session (pif capture, pif run) built through
// the chain: frames + light log + rig, per-pixel near light, into a `.pif` dataset.
// `pif build --images DIR --lp FILE --out DATASET.pif`: an existing RTI capture (photographs plus
// an `.lp` light file) fitted with SH per pixel, DCT-coded and written as a `.pif` dataset.
#include <chrono>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <ostream>

#include "apps/build_options.h"
#include "apps/command.h"
#include "capture/chain_build.h"
#include "capture/near_light_normalise.h"
#include "capture/session_folder.h"
#include "dataset/rti_build.h"
#include "pif/sh.h"
#include "pif/sh_order.h"
#include "pif/util/process_stats.h"

namespace pif {
namespace {

// Keeps the light log's first `n` accepted frames and the rejected ones among them.
void KeepFirstAccepted(int n, LightLog* log) {
  int kept = 0;
  size_t end = 0;
  while (end < log->frames.size() && kept < n) kept += log->frames[end++].accepted ? 1 : 0;
  log->frames.resize(end);
}

// Options of `pif build`.
struct BuildCommandOptions {
  std::string session;                // a session folder (pif capture, pif run)
  std::string images_dir;             // folder of photographs
  std::string lp_path;                // .lp light file
  std::string out_path;               // output .pif
  std::string fit_space = "srgb";     // --fit-space: "srgb" or "linear" (ParseFitSpace)
  std::string resampling = "direct";  // a session's route: "direct" or "grid"
  RtiBuildOptions build;              // fit and codec settings
  NearLightBuildOptions near;         // --near-light: per-pixel 1/r^2 and cone normalisation
  int max_frames = 0;                 // a session: the first N accepted frames only (0: all)
  bool json = false;                  // print the result as JSON

  bool Check(std::string* why) const {
    if (out_path.empty()) return *why = "give --out DATASET.pif", false;
    if (max_frames < 0) return *why = "--max-frames must be >= 0 (0: every frame)", false;
    if (max_frames > 0 && session.empty())
      return *why = "--max-frames is for a SESSION folder", false;
    if (!session.empty()) {
      if (!images_dir.empty() || !lp_path.empty())
        return *why = "give a SESSION folder or --images and --lp, not both", false;
      ShResampling r;
      if (!ParseShResampling(resampling, &r))
        return *why = "--resampling must be direct or grid, not '" + resampling + "'", false;
      return build.Check(why);
    }
    if (images_dir.empty() || lp_path.empty()) {
      return *why =
                 "give a SESSION folder (pif capture) or --images DIR and --lp FILE (an "
                 "existing RTI capture)",
             false;
    }
    if (near.track_json.empty() != near.rig_path.empty())
      return *why = "--near-light TRACK.json needs --rig RIG.json (and the reverse)", false;
    return build.Check(why);
  }
};

class BuildCommand : public Command {
 public:
  void AddOptions(OptionSet* app) override {
    app->add_option("session", o_.session,
                    "a session folder (pif capture, pif run): rig.json, frames/, journal or "
                    "track.json");
    app->add_option("--images", o_.images_dir, "folder of photographs (PNG/JPEG/TIFF/EXR)");
    app->add_option("--lp", o_.lp_path, ".lp light file (count, then 'filename x y z' lines)");
    app->add_option("--out", o_.out_path, "output dataset (.pif)");
    app->add_option("--lmax", o_.build.lmax, "highest SH band")->capture_default_str();
    app->add_option("--lambda", o_.build.lambda, "Tikhonov weight on l(l+1)")
        ->capture_default_str();
    app->add_option("--fit-space", o_.fit_space, "srgb (default, measured) or linear")
        ->capture_default_str();
    AddBuildOptions(app, &o_.build, &order_);
    app->add_option("--resampling", o_.resampling,
                    "a session's route from the samples to SH: direct (per-pixel least squares) or "
                    "grid (the paper's spherical grid)")
        ->capture_default_str();
    app->add_option("--near-light", o_.near.track_json,
                    "track.json of pif track: divide samples by the near light's per-pixel "
                    "1/r^2 (and cone) on the table (needs --rig, --fit-space linear)");
    app->add_option("--rig", o_.near.rig_path, "rig.json with the table plane (for --near-light)");
    app->add_option("--cone-inner-deg", o_.near.cone_inner_deg,
                    "spot cone: full intensity within this angle of its aim (degrees)");
    app->add_option("--cone-outer-deg", o_.near.cone_outer_deg,
                    "spot cone: zero intensity beyond this angle (degrees)");
    app->add_option("--max-frames", o_.max_frames,
                    "a session: build from its first N accepted frames only (0: all)")
        ->capture_default_str();
    app->add_flag("--json", o_.json, "print the result as JSON");
  }

  Status Run(CommandContext& ctx) override {
    if (Status s = ParseOrderOption(order_, &o_.build.adaptive_order); !s.ok()) return s;
    std::string why;
    if (!o_.Check(&why)) return Status::InvalidInput(why);
    if (!o_.session.empty()) return RunSession(ctx);
    const auto t0 = std::chrono::steady_clock::now();
    RtiLoadOptions load;
    load.images_dir = o_.images_dir;
    load.lp_path = o_.lp_path;
    load.quiet = ctx.quiet;
    Status s = ParseFitSpace(o_.fit_space, &load.fit_space);
    if (!s.ok()) return s;
    RtiCapture capture;
    s = LoadRtiCapture(load, &capture);
    if (!s.ok()) return s;
    nlohmann::ordered_json near;
    if (!o_.near.track_json.empty()) {
      s = NormaliseNearLight(o_.near, &capture, &near);
      if (!s.ok()) return s;
    }
    nlohmann::ordered_json prov;
    prov["source"] = "rti_images";
    prov["images_dir"] = std::filesystem::absolute(o_.images_dir).string();
    prov["lp_file"] = std::filesystem::absolute(o_.lp_path).string();
    prov["images"] = static_cast<int>(capture.files.size());
    if (!near.is_null()) prov["near_light"] = near;
    RtiBuildResult r;
    if (s = BuildRtiDataset(capture, o_.build, prov.dump(), &r); !s.ok()) return s;
    s = WritePifFile(o_.out_path, r.dataset);
    if (!s.ok()) return s;
    const double build_s =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const auto bytes = std::filesystem::file_size(o_.out_path);
    nlohmann::ordered_json j;
    j["out"] = o_.out_path;
    j["width"] = capture.width;
    j["height"] = capture.height;
    j["lights"] = static_cast<int>(capture.light_dirs.size());
    j["lmax"] = r.maps.lmax;
    j["order"] = order_;
    if (!r.block_lmax.empty()) {
      j["mean_coeffs"] = MeanCoeffs(r.block_lmax);
    }
    j["fit_space"] = o_.fit_space;
    j["bytes"] = bytes;
    j["codec_psnr_db"] = r.codec.psnr_db;
    j["fit_s"] = r.fit_s;
    j["encode_s"] = r.encode_s;
    j["build_s"] = build_s;
    j["peak_rss_mb"] = PeakRssMb();  // the whole process, startup included
    j["fit"] = r.fit.BriefReport();
    j["lambda"] = r.fit.lambda;
    j["lambda_rule"] = o_.build.auto_lambda ? "gcv" : "given";
    if (!near.is_null()) j["near_light"] = near;
    if (o_.json) {
      ctx.out << j.dump(2) << "\n";
    } else {
      ctx.out << "wrote " << o_.out_path << ": " << capture.width << "x" << capture.height << ", "
              << j["lights"] << " lights, lmax " << r.maps.lmax
              << (r.block_lmax.empty() ? ""
                                       : " (per-block order, mean coefficients " +
                                             std::to_string(j["mean_coeffs"].get<double>()) + ")")
              << ", " << bytes << " bytes, codec " << r.codec.psnr_db << " dB, " << build_s
              << " s\n  fit: " << r.fit.BriefReport() << "\n";
      if (!near.is_null()) ctx.out << "  near light: " << near.dump() << "\n";
    }
    return Status::Ok();
  }

 private:
  // The session route: the chain's build (BuildChainDataset), as `pif run` builds.
  Status RunSession(CommandContext& ctx) {
    SessionContents session;
    if (Status s = ReadSessionFolder(o_.session, &session); !s.ok()) return s;
    if (o_.max_frames > 0) KeepFirstAccepted(o_.max_frames, &session.log);
    ChainBuildOptions options;
    options.fit.lmax = o_.build.lmax;
    options.fit.lambda = o_.build.lambda;
    options.fit.threads = o_.build.threads;
    ParseShResampling(o_.resampling, &options.fit.resampling);  // checked in Check()
    options.quality = o_.build.quality;
    options.fit.adaptive_order = o_.build.adaptive_order;
    options.fit.gcv_tolerance = o_.build.gcv_tolerance;
    options.rate_weight = o_.build.rate_weight;
    const std::string dir = o_.session;
    const FrameLoader load = [dir](const LightLogEntry& e, Frame* f) {
      return LoadSessionFrame(dir, e, f);
    };
    ChainBuildResult r;
    if (Status s = BuildChainDataset(session.rig, session.log, load, session.ambient, options, &r);
        !s.ok())
      return s;
    if (Status s = WritePifFile(o_.out_path, r.dataset); !s.ok()) return s;
    nlohmann::ordered_json j;
    j["out"] = o_.out_path;
    j["session"] = o_.session;
    j["light_log"] = session.log_file;
    j["frames_used"] = r.frames_used;
    j["frames_left_out"] = r.frames_left_out + static_cast<int>(r.left_out.size());
    j["frames_position_uncertain"] = r.frames_uncertain;
    j["light_model"] = BuildLightModelName(r.model);
    j["light_model_reason"] = r.model_reason;
    j["resampling"] = ShResamplingName(options.fit.resampling);
    j["ambient_frames"] = session.ambient.size();
    j["lmax"] = r.maps.lmax;
    j["order"] = order_;
    if (!r.fit.block_lmax.empty()) {
      j["mean_coeffs"] = MeanCoeffs(r.fit.block_lmax);
    }
    j["radiometry"] = r.radiometry;
    j["bytes"] = std::filesystem::file_size(o_.out_path);
    j["codec_psnr_db"] = r.codec.psnr_db;
    j["build_s"] = r.seconds;
    j["accumulator_mb"] = r.fit.bytes / 1e6;  // the per-pixel sums (clipped pixels' own blocks)
    j["peak_rss_mb"] = PeakRssMb();           // the whole process, startup included
    if (o_.json) {
      ctx.out << j.dump(2) << "\n";
    } else {
      ctx.out << "wrote " << o_.out_path << ": " << r.frames_used << " frames of " << o_.session
              << ", light model " << j["light_model"].get<std::string>() << ", "
              << j["resampling"].get<std::string>() << " route, lmax " << r.maps.lmax << ", "
              << j["bytes"] << " bytes, codec " << r.codec.psnr_db << " dB, " << r.seconds
              << " s\n  " << r.radiometry << "\n  light model: " << r.model_reason << "\n";
    }
    return Status::Ok();
  }

  BuildCommandOptions o_;
  std::string order_ = "fixed";  // --order
};

}  // namespace

std::unique_ptr<Command> MakeBuildCommand() { return std::make_unique<BuildCommand>(); }

}  // namespace pif
