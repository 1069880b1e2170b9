// `pif bench codec`: the rate-distortion table of the SH-map codec on the procedural scene
// (apps/codec_bench_scene.h): bytes, held-out relit PSNR, encode and decode time per quality.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <ctime>
#include <nlohmann/json.hpp>
#include <ostream>
#include <vector>

#include "apps/codec_bench_scene.h"
#include "apps/command.h"
#include "pif/codec.h"
#include "pif/io/pif_file.h"
#include "pif/sh.h"
#include "pif/util/random.h"

namespace pif {
namespace {

constexpr int kDomainLights = 400;  // encoder test lights: dense enough for a K=81 Gram matrix
constexpr int kDecodeRepeats = 3;   // decodes per row; decode_s is their median

// Options of the codec benchmark.
struct BenchCodecOptions {
  CodecSceneOptions scene;
  std::vector<double> qualities = {30, 40, 50, 60, 70};  // one table row each
  double target_psnr_db =
      40.0;  // a rate-controlled row (dB at the encoder's test lights); 0 = none
  int64_t target_bytes = 2000000;  // a rate-controlled row (bytes); 0 = none
  bool compare_rules = true;       // rows for the per-map step rules at the bytes of the PSNR row
  int zstd_level = 6;              // zstd level of the .pif chunks
  // The encoder's test lights (rate control and whitening): kDomainLights Fibonacci directions with
  // polar angle <= this: the relighting domain (90 = the whole upper hemisphere, beyond the
  // capture's 80, so grazing lights are protected too).
  double encoder_max_theta_deg = 90.0;
  bool json = false;  // print JSON

  bool Check(std::string* why) const {
    if (scene.width < 8 || scene.height < 8 || scene.width > 8192 || scene.height > 8192)
      return *why = "--width and --height must be in [8, 8192] px", false;
    if (scene.lmax < 0 || scene.lmax > 8) return *why = "--lmax must be in [0, 8]", false;
    if (scene.lights < ShCount(scene.lmax))
      return *why = "--lights must be at least (lmax+1)^2 for the least-squares fit", false;
    if (scene.test_lights < 1) return *why = "--test-lights must be >= 1", false;
    for (double q : qualities)
      if (q < 1 || q > 100) return *why = "--qualities must be in [1, 100]", false;
    if (zstd_level < 1 || zstd_level > 19) return *why = "--zstd-level must be in [1, 19]", false;
    if (!(encoder_max_theta_deg > 0 && encoder_max_theta_deg <= 180))
      return *why = "--encoder-domain-deg must be in (0, 180]", false;
    if (scene.threads < 1 || scene.threads > 64)
      return *why = "--threads must be in [1, 64]", false;
    return true;
  }
};

double Seconds(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

// Process CPU seconds since `c0` (all threads): the wall time on an idle machine is about this
// divided by the threads in use, whatever else the machine is running.
double CpuSeconds(std::clock_t c0) { return double(std::clock() - c0) / CLOCKS_PER_SEC; }

// `count` directions with polar angle in [lo, hi] (radians), seeded: lights outside the domain.
std::vector<Eigen::Vector3d> Band(int count, double lo, double hi, uint64_t seed) {
  Rng rng(seed);
  std::vector<Eigen::Vector3d> dirs;
  for (int i = 0; i < count; ++i) {
    const double theta = rng.Uniform(lo, hi), phi = rng.Uniform(0, 2 * M_PI);
    dirs.push_back(ShDirection(theta, phi));
  }
  return dirs;
}

// Largest relit value of the maps at the lights, over every pixel and channel.
double ExactPeak(const ShMaps& maps, const Eigen::MatrixXd& basis) {
  const Eigen::MatrixXf b = basis.cast<float>();
  double peak = 0;
  constexpr size_t kChunk = 8192;
  Eigen::MatrixXf c(maps.coeff_count(), kChunk);
  for (int ch = 0; ch < maps.channels; ++ch)
    for (size_t s = 0; s < maps.coeffs.plane_size(); s += kChunk) {
      const size_t n = std::min(kChunk, maps.coeffs.plane_size() - s);
      for (int k = 0; k < maps.coeff_count(); ++k)
        for (size_t i = 0; i < n; ++i) c(k, i) = maps.map(ch, k)[s + i];
      peak = std::max(peak, double((b * c.leftCols(n)).maxCoeff()));
    }
  return peak;
}

class BenchCodecCommand : public Command {
 public:
  void AddOptions(OptionSet* app) override {
    app->add_option("--width", o_.scene.width, "scene width (px)");
    app->add_option("--height", o_.scene.height, "scene height (px)");
    app->add_option("--lmax", o_.scene.lmax, "SH band of the fit");
    app->add_option("--lights", o_.scene.lights, "capture light directions");
    app->add_option("--test-lights", o_.scene.test_lights, "held-out light directions (PSNR)");
    app->add_option("--qualities", o_.qualities, "codec qualities, one row each")->delimiter(',');
    app->add_option("--target-psnr", o_.target_psnr_db, "a rate-controlled row (dB); 0 = none");
    app->add_option("--target-bytes", o_.target_bytes, "a rate-controlled row (bytes); 0 = none");
    app->add_option("--compare-rules", o_.compare_rules, "rows for per-map step rules (0/1)");
    app->add_option("--zstd-level", o_.zstd_level, "zstd level of the chunks");
    app->add_option("--encoder-domain-deg", o_.encoder_max_theta_deg,
                    "polar angle bound of the encoder's test lights (deg)");
    app->add_option("--threads", o_.scene.threads, "worker threads");
    app->add_flag("--json", o_.json, "print JSON");
  }

  Status Run(CommandContext& ctx) override {
    std::string why;
    if (!o_.Check(&why)) return Status::InvalidInput(why);
    auto t0 = std::chrono::steady_clock::now();
    const CodecScene scene = MakeCodecScene(o_.scene);
    const double scene_s = Seconds(t0);
    const Eigen::MatrixXd domain = ShBasisMatrix(
        o_.scene.lmax, FibonacciCap(kDomainLights, o_.encoder_max_theta_deg * M_PI / 180.0));
    const Eigen::MatrixXd test = ShBasisMatrix(o_.scene.lmax, scene.test_dirs);
    const Eigen::MatrixXd test_gram = RelitGram(&test, scene.maps.coeff_count());
    const double peak = ExactPeak(scene.maps, test);
    // Grazing lights, 80-89 degrees from the zenith: outside the capture domain (whitening trades
    // accuracy outside the encoder's test-light domain for bits inside it).
    const Eigen::MatrixXd grazing =
        ShBasisMatrix(o_.scene.lmax, Band(20, 80.0 * M_PI / 180, 89.0 * M_PI / 180, 11));
    const Eigen::MatrixXd grazing_gram = RelitGram(&grazing, scene.maps.coeff_count());
    const double grazing_peak = ExactPeak(scene.maps, grazing);
    const double coefs = double(scene.maps.coeffs.data().size());

    nlohmann::ordered_json rows = nlohmann::json::array();
    auto row = [&](const CodecOptions& opt, const std::string& label) {
      PifWriteOptions write;
      write.zstd_level = o_.zstd_level, write.threads = o_.scene.threads;
      auto t = std::chrono::steady_clock::now();
      std::clock_t c = std::clock();
      CodecReport rep;
      const PifDataset ds =
          MakePifDataset(scene.maps, PifHeader{}, opt, &domain, nullptr, &rep, write);
      const std::string bytes = SerializePif(ds, write);
      const double encode_s = Seconds(t), encode_cpu_s = CpuSeconds(c);
      // Decoded kDecodeRepeats times: the median is decode_s (a shared machine's noise and the
      // first run's page faults on fresh maps are not the decoder's), the first decode_first_s.
      PifDataset back;
      ShMaps decoded;
      std::vector<double> decode_times, decode_cpu;
      for (int k = 0; k < kDecodeRepeats; ++k) {
        t = std::chrono::steady_clock::now();
        c = std::clock();
        ThrowIfError(ParseAndDecodePif(bytes, "bench.pif", &back, &decoded, o_.scene.threads));
        decode_times.push_back(Seconds(t)), decode_cpu.push_back(CpuSeconds(c));
      }
      const double decode_first_s = decode_times.front();
      std::sort(decode_times.begin(), decode_times.end());
      std::sort(decode_cpu.begin(), decode_cpu.end());
      const double decode_s = decode_times[kDecodeRepeats / 2];
      const double decode_cpu_s = decode_cpu[kDecodeRepeats / 2];
      t = std::chrono::steady_clock::now();
      SumOfMaps(decoded, o_.scene.threads);  // one pass over the decoded floats
      const double pass_s = Seconds(t);
      const double mse = RelitMse(scene.maps, decoded, test_gram, nullptr);
      const double grazing_mse = RelitMse(scene.maps, decoded, grazing_gram, nullptr);
      nlohmann::ordered_json r;
      r["row"] = label, r["mode"] = rep.mode, r["step_rule"] = rep.step_rule;
      r["whiten"] = opt.whiten;
      r["colour_klt"] = opt.colour_transform == ColourTransform::kKlt;
      r["quality"] = opt.quality;
      r["bytes"] = bytes.size();
      r["psnr_db"] = 10 * std::log10(peak * peak / mse);
      r["encoder_psnr_db"] = rep.psnr_db;
      r["psnr_grazing_db"] = 10 * std::log10(grazing_peak * grazing_peak / grazing_mse);
      r["encode_s"] = encode_s, r["decode_s"] = decode_s, r["decode_first_s"] = decode_first_s;
      r["pass_s"] = pass_s, r["decode_over_pass"] = decode_s / pass_s;
      r["encode_cpu_s"] = encode_cpu_s, r["decode_cpu_s"] = decode_cpu_s;
      r["bits_per_coef"] = 8.0 * bytes.size() / coefs;
      r["nonzero_fraction"] = rep.nonzero_fraction, r["step"] = rep.step;
      r["rate_iterations"] = rep.iterations;  // encoder evaluations (real sizes for target_bytes)
      r["lights"] = o_.scene.lights, r["width"] = o_.scene.width, r["height"] = o_.scene.height;
      rows.push_back(r);
      return r;
    };
    for (double q : o_.qualities) {
      CodecOptions opt;
      opt.quality = q, opt.threads = o_.scene.threads;
      row(opt, "quality");
    }
    int64_t psnr_row_bytes = 0;
    if (o_.target_psnr_db > 0) {
      CodecOptions opt;
      opt.target_psnr_db = o_.target_psnr_db, opt.threads = o_.scene.threads;
      psnr_row_bytes = row(opt, "target_psnr")["bytes"].get<int64_t>();
    }
    if (o_.target_bytes > 0) {
      CodecOptions opt;
      opt.target_bytes = o_.target_bytes, opt.threads = o_.scene.threads;
      row(opt, "target_bytes");
      opt.rate_search = RateSearch::kBisection;  // the reference search, timed beside it
      row(opt, "target_bytes_bisection");
    }
    if (o_.compare_rules && o_.target_psnr_db > 0) {  // what the transforms buy at equal PSNR
      CodecOptions opt;
      opt.target_psnr_db = o_.target_psnr_db, opt.threads = o_.scene.threads;
      opt.whiten = false;
      row(opt, "target_psnr_no_whiten");
      opt.colour_transform = ColourTransform::kNone;
      row(opt, "target_psnr_plain");
    }
    if (o_.compare_rules && psnr_row_bytes > 0) {
      for (StepRule rule : {StepRule::kPerMapRange, StepRule::kPerMapStd}) {
        CodecOptions opt;
        opt.target_bytes = psnr_row_bytes, opt.step_rule = rule, opt.threads = o_.scene.threads;
        row(opt, "same_bytes_as_target_psnr");
      }
    }
    nlohmann::ordered_json j;
    j["subject"] = "codec";
    j["data"] =
        "procedural relief scene (apps/codec_bench_scene.h): Lambertian normal map, albedo "
        "texture, cast shadow of a box, Blinn-Phong glossy regions; least-squares SH fit";
    j["width"] = o_.scene.width, j["height"] = o_.scene.height, j["lmax"] = o_.scene.lmax;
    j["lights"] = o_.scene.lights, j["test_lights"] = o_.scene.test_lights;
    j["threads"] = o_.scene.threads;
    j["encoder_test_lights"] = kDomainLights;
    j["encoder_domain_deg"] = o_.encoder_max_theta_deg;
    j["fit_rms"] = scene.fit_rms, j["relit_peak"] = peak, j["scene_s"] = scene_s;
    j["raw_8bit_bytes"] = int64_t{o_.scene.width} * o_.scene.height * o_.scene.lights * 3;
    j["sh_float_bytes"] = int64_t(coefs) * 4;
    j["rows"] = rows;
    if (o_.json) {
      ctx.out << j.dump(2) << "\n";
      return Status::Ok();
    }
    ctx.out << "codec: " << o_.scene.width << "x" << o_.scene.height << ", " << o_.scene.lights
            << " lights, lmax " << o_.scene.lmax << ", PSNR at " << o_.scene.test_lights
            << " held-out lights (fit RMS " << scene.fit_rms << ")\n";
    ctx.out << "row                        rule           quality     bytes  psnr_db  grazing  "
               "encode_s  decode_s\n";
    for (const auto& r : rows) {
      char line[200];
      std::snprintf(line, sizeof(line), "%-26s %-14s %7.1f %9lld %8.2f %8.2f %9.3f %9.3f\n",
                    r["row"].get<std::string>().c_str(), r["step_rule"].get<std::string>().c_str(),
                    r["quality"].get<double>(), (long long)r["bytes"].get<int64_t>(),
                    r["psnr_db"].get<double>(), r["psnr_grazing_db"].get<double>(),
                    r["encode_s"].get<double>(), r["decode_s"].get<double>());
      ctx.out << line;
    }
    return Status::Ok();
  }

 private:
  BenchCodecOptions o_;
};

}  // namespace

std::unique_ptr<Command> MakeBenchCodecCommand() { return std::make_unique<BenchCodecCommand>(); }

}  // namespace pif
