// `pif bench adaptive`: model only what a scene needs, measured against the truth. On the glossy
// tabletop with cast shadows of `pif bench codec` (1024x256, 300 capture lights on a cap of 80
// degrees, 40 held-out lights), fixed orders (9, 16, 25, 36 coefficients) and the per-block order
// of pif/sh_order.h are fitted from the true renders (so the model alone is measured), coded at
// several qualities through the real .pif writer and reader, relit at the held-out lights and
// compared with the scene's true renders there: 8-bit sRGB PSNR over the frame, no gain (relit and
// truth share one unit). Baseline: nearest-sample relighting (the capture photo nearest in angle).
#include <Eigen/Dense>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <functional>
#include <nlohmann/json.hpp>
#include <ostream>
#include <sstream>

#include "apps/codec_bench_scene.h"
#include "apps/command.h"
#include "pif/codec.h"
#include "pif/io/pif_file.h"
#include "pif/io/ptm_file.h"
#include "pif/io/rti_file.h"
#include "pif/relight.h"
#include "pif/sh.h"
#include "pif/sh_order.h"
#include "pif/srgb.h"
#include "pif/util/parallel_for.h"
#include "pif/util/progress.h"

namespace pif {
namespace {

using Clock = std::chrono::steady_clock;
using Json = nlohmann::ordered_json;

double Since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

// Options of `pif bench adaptive`.
struct BenchAdaptiveOptions {
  CodecSceneOptions scene;                // size, lights, held-out lights
  int lmax_max = 8;                       // highest order a block may take
  std::vector<int> fixed = {2, 3, 4, 5};  // fixed orders measured (9..36 coefficients)
  std::vector<double> qualities = {35, 50, 65, 80};
  double reference_quality = 50;  // the fixed-25 point the headline compares with
  double gcv_tolerance = 0.05;    // ChooseBlockOrders rule 1
  // Rate term of the order rule: band_floor = rate_weight * QuantiserBandFloor(step).
  double rate_weight = 1.0;
  bool whiten = true;  // codec whitening by the held-out lights
  bool json = false;

  bool Check(std::string* why) const {
    if (scene.width < 8 || scene.height < 8) return *why = "--width/--height must be >= 8", false;
    if (lmax_max < 1 || lmax_max > 10) return *why = "--lmax-max must be in 1..10", false;
    if (scene.lights < ShCount(lmax_max))
      return *why = "--lights must be at least (lmax_max + 1)^2", false;
    if (scene.test_lights < 1) return *why = "--test-lights must be >= 1", false;
    if (qualities.empty()) return *why = "give at least one --quality", false;
    return true;
  }
};

// The true renders at the held-out lights: per light, pixel-major RGB (3 floats per pixel).
using Truth = std::vector<std::vector<float>>;

// The scene projected once at lmax_max (NestedShFit) and its true held-out renders.
// A fixed basis of the RTI tools, fitted the usual way (unweighted least squares per pixel and
// channel from the capture lights) and scored at the held-out lights as the samples stream past.
struct RtiBaseline {
  std::string name;                                           // "ptm_6", "hsh_9", "hsh_16"
  int terms = 0;                                              // coefficients per channel
  std::function<void(const Eigen::Vector3d&, double*)> eval;  // basis at a direction
  Eigen::MatrixXf fit;          // terms x capture lights: pinv of the basis
  Eigen::MatrixXf test;         // test lights x terms
  std::vector<double> se_rows;  // per image row: squared 8-bit error
};

std::vector<RtiBaseline> MakeBaselines(const CodecScene& lights, int height) {
  std::vector<RtiBaseline> out;
  out.push_back({"ptm_6", 6, [](const Eigen::Vector3d& d, double* o) { EvalPtmBasis(d, o); }});
  for (int terms : {9, 16})
    out.push_back({"hsh_" + std::to_string(terms), terms,
                   [terms](const Eigen::Vector3d& d, double* o) { EvalHsh(terms, d, o); }});
  for (RtiBaseline& b : out) {
    auto matrix = [&](const std::vector<Eigen::Vector3d>& dirs) {
      Eigen::MatrixXd m(dirs.size(), b.terms);
      std::vector<double> row(b.terms);
      for (size_t i = 0; i < dirs.size(); ++i) {
        b.eval(dirs[i], row.data());
        for (int k = 0; k < b.terms; ++k) m(i, k) = row[k];
      }
      return m;
    };
    const Eigen::MatrixXd a = matrix(lights.capture_dirs);
    b.fit =
        a.colPivHouseholderQr().solve(Eigen::MatrixXd::Identity(a.rows(), a.rows())).cast<float>();
    b.test = matrix(lights.test_dirs).cast<float>();
    b.se_rows.assign(height, 0.0);
  }
  return out;
}

struct AdaptiveScene {
  CodecScene lights;
  std::unique_ptr<NestedShFit> fit;
  NestedProjection projection;
  Truth truth;
  std::vector<RtiBaseline> baselines;
  double render_s = 0.0;
};

// 8-bit sRGB code of a linear value.
double Code8(float v) {
  return std::round(std::clamp(LinearToSrgb(std::max(v, 0.0f)), 0.f, 1.f) * 255);
}

AdaptiveScene MakeScene(const BenchAdaptiveOptions& o) {
  AdaptiveScene s;
  const auto t0 = Clock::now();
  s.lights = MakeCodecSceneLights(o.scene);
  s.fit = std::make_unique<NestedShFit>(s.lights.capture_dirs, o.lmax_max,
                                        ShBasisKind::kHemisphereSh, true);
  const int w = o.scene.width, h = o.scene.height, k = s.fit->coeff_count();
  s.projection.z = ShMaps(w, h, 3, o.lmax_max);
  s.projection.z.basis = ShBasisKind::kHemisphereSh;
  s.projection.stats = MakeBlockOrderStats(w, h, *s.fit);
  s.truth.assign(s.lights.test_dirs.size(), std::vector<float>(size_t(w) * h * 3));
  s.baselines = MakeBaselines(s.lights, h);
  ParallelFor((h + 7) / 8, o.scene.threads, [&](int by) {  // a job per block row: no shared stats
    Eigen::MatrixXf f, z, t;
    Eigen::VectorXf rss;
    for (int y = by * 8; y < std::min(h, by * 8 + 8); ++y) {
      RenderCodecSceneRow(o.scene, s.lights, y, s.lights.capture_dirs, &f);
      s.fit->Project(f, &z, &rss);
      for (int x = 0; x < w; ++x)
        for (int c = 0; c < 3; ++c)
          for (int kk = 0; kk < k; ++kk)
            s.projection.z.map(c, kk)[size_t(y) * w + x] = z(kk, 3 * x + c);
      AccumulateBlockStats(z, rss, 0, y, w, 3, &s.projection.stats);
      RenderCodecSceneRow(o.scene, s.lights, y, s.lights.test_dirs, &t);
      for (size_t i = 0; i < s.truth.size(); ++i)
        for (int j = 0; j < 3 * w; ++j) s.truth[i][size_t(y) * w * 3 + j] = t(i, j);
      for (RtiBaseline& b : s.baselines) {  // fitted from the row's samples, relit, scored
        const Eigen::MatrixXf relit = b.test * (b.fit * f);  // test lights x (3 w)
        double se = 0;
        for (int i = 0; i < relit.rows(); ++i)
          for (int j = 0; j < 3 * w; ++j) {
            const double d = Code8(relit(i, j)) - Code8(t(i, j));
            se += d * d;
          }
        b.se_rows[y] = se;
      }
    }
  });
  s.render_s = Since(t0);
  return s;
}

// Relit error against the truth at every held-out light.
struct Score {
  double psnr_db = 0.0;      // 8-bit sRGB PSNR over all lights, pixels and channels
  double max_abs_err = 0.0;  // largest linear error
};

// Relights `maps` at each held-out light (SH basis values B, lights x K) and scores it.
Score ScoreMaps(const ShMaps& maps, const Eigen::MatrixXf& b, const Truth& truth, int threads) {
  const size_t pixels = maps.coeffs.plane_size();
  const int k = maps.coeff_count(), n = static_cast<int>(b.rows());
  constexpr size_t kChunk = 4096;
  const int chunks = static_cast<int>((pixels + kChunk - 1) / kChunk);
  std::vector<double> se(chunks, 0.0), mx(chunks, 0.0);
  ParallelFor(chunks, threads, [&](int job) {
    const size_t start = size_t(job) * kChunk, len = std::min(kChunk, pixels - start);
    for (int c = 0; c < maps.channels; ++c) {
      const Eigen::Map<const Eigen::MatrixXf, 0, Eigen::OuterStride<>> x(
          maps.map(c, 0) + start, len, k, Eigen::OuterStride<>(pixels));
      const Eigen::MatrixXf relit = x * b.transpose();  // len x lights
      for (int i = 0; i < n; ++i)
        for (size_t p = 0; p < len; ++p) {
          const float want = truth[i][(start + p) * 3 + c], got = relit(p, i);
          const double d = Code8(got) - Code8(want);
          se[job] += d * d;
          mx[job] = std::max(mx[job], double(std::abs(got - want)));
        }
    }
  });
  double sum = 0, top = 0;
  for (int j = 0; j < chunks; ++j) sum += se[j], top = std::max(top, mx[j]);
  const double mse = sum / (double(pixels) * maps.channels * n);
  return {mse > 0 ? 10 * std::log10(255.0 * 255.0 / mse) : 99.0, top};
}

// SH values of the held-out lights in the hemisphere basis of order l (lights x K_l).
Eigen::MatrixXf TestBasis(const CodecScene& s, int l) {
  return (ShBasisMatrix(l, s.test_dirs) * ShFromBasis(ShBasisKind::kHemisphereSh, l)).cast<float>();
}

// The first K_l coefficients of every channel: maps of order l (what a fixed-order file holds).
ShMaps Truncate(const ShMaps& m, int l) {
  ShMaps out(m.width(), m.height(), m.channels, l);
  out.basis = m.basis;
  for (int c = 0; c < m.channels; ++c)
    for (int k = 0; k < out.coeff_count(); ++k)
      std::copy_n(m.map(c, k), m.coeffs.plane_size(), out.map(c, k));
  return out;
}

// One coded point: encode, write, read back, relight, score.
Json MeasureCoded(const ShMaps& maps, const std::vector<uint8_t>& orders, double quality,
                  double peak, bool whiten, const AdaptiveScene& s, int threads) {
  const Eigen::MatrixXd basis = TestBasis(s.lights, maps.lmax).cast<double>();
  CodecOptions co;
  co.quality = quality, co.peak = peak, co.threads = threads, co.block_lmax = orders;
  co.whiten = whiten;
  PifHeader h;
  h.light_frame = PifLightFrame::kTable;
  const auto t0 = Clock::now();
  const PifDataset ds = MakePifDataset(maps, h, co, &basis, nullptr, nullptr);
  const std::string bytes = SerializePif(ds);
  const double encode_s = Since(t0);
  PifDataset head;
  ShMaps decoded;
  const auto t1 = Clock::now();
  ThrowIfError(ParseAndDecodePif(bytes, "bench.pif", &head, &decoded, threads));
  const double decode_s = Since(t1);
  // One directional relight of the whole frame by the product's kernel: median of 3.
  std::vector<double> relight;
  DirectionalLight light;
  light.dir_in_light = s.lights.test_dirs[0];
  RelightOptions ro;
  ro.threads = threads;
  for (int r = 0; r < 3; ++r) {
    const auto t2 = Clock::now();
    const PlanarImage img = RelightDirectional(decoded, {light}, ro);
    relight.push_back(Since(t2));
  }
  std::sort(relight.begin(), relight.end());
  const Score sc = ScoreMaps(decoded, TestBasis(s.lights, maps.lmax), s.truth, threads);
  Json row;
  row["quality"] = quality;
  row["bytes"] = bytes.size();
  row["psnr_db"] = sc.psnr_db;
  row["max_abs_err"] = sc.max_abs_err;
  row["encode_s"] = encode_s;
  row["decode_s"] = decode_s;
  row["relight_ms"] = relight[1] * 1e3;
  return row;
}

// Nearest-sample relighting: each held-out light takes the capture render nearest in angle.
double NearestSamplePsnr(const AdaptiveScene& s, const BenchAdaptiveOptions& o, int threads) {
  std::vector<Eigen::Vector3d> nearest;
  for (const Eigen::Vector3d& t : s.lights.test_dirs) {
    size_t best = 0;
    for (size_t i = 1; i < s.lights.capture_dirs.size(); ++i)
      if (s.lights.capture_dirs[i].dot(t) > s.lights.capture_dirs[best].dot(t)) best = i;
    nearest.push_back(s.lights.capture_dirs[best]);
  }
  const int w = o.scene.width, h = o.scene.height;
  std::vector<double> se(h, 0.0);
  ParallelFor(h, threads, [&](int y) {
    Eigen::MatrixXf f;
    RenderCodecSceneRow(o.scene, s.lights, y, nearest, &f);
    for (size_t i = 0; i < nearest.size(); ++i)
      for (int j = 0; j < 3 * w; ++j) {
        const double d = Code8(f(i, j)) - Code8(s.truth[i][size_t(y) * w * 3 + j]);
        se[y] += d * d;
      }
  });
  double sum = 0;
  for (double v : se) sum += v;
  const double mse = sum / (double(w) * h * 3 * nearest.size());
  return mse > 0 ? 10 * std::log10(255.0 * 255.0 / mse) : 99.0;
}

// Bytes at a PSNR on a rate-distortion curve (rows sorted by quality): linear in log(bytes)
// between the two points around it; -1 outside the curve.
double BytesAtPsnr(const Json& rows, double psnr) {
  for (size_t i = 0; i + 1 < rows.size(); ++i) {
    const double p0 = rows[i]["psnr_db"], p1 = rows[i + 1]["psnr_db"];
    if ((psnr - p0) * (psnr - p1) > 0 || p0 == p1) continue;
    const double b0 = std::log(double(rows[i]["bytes"])),
                 b1 = std::log(double(rows[i + 1]["bytes"]));
    return std::exp(b0 + (b1 - b0) * (psnr - p0) / (p1 - p0));
  }
  return -1;
}

// PSNR at a byte count on a curve: linear in log(bytes); NaN outside the curve.
double PsnrAtBytes(const Json& rows, double bytes) {
  const double lb = std::log(bytes);
  for (size_t i = 0; i + 1 < rows.size(); ++i) {
    const double b0 = std::log(double(rows[i]["bytes"])),
                 b1 = std::log(double(rows[i + 1]["bytes"]));
    if ((lb - b0) * (lb - b1) > 0 || b0 == b1) continue;
    const double p0 = rows[i]["psnr_db"], p1 = rows[i + 1]["psnr_db"];
    return p0 + (p1 - p0) * (lb - b0) / (b1 - b0);
  }
  return std::nan("");
}

Json NumberOrNull(double v) { return std::isfinite(v) ? Json(v) : Json(nullptr); }

class BenchAdaptiveCommand : public Command {
 public:
  void AddOptions(OptionSet* app) override {
    app->add_option("--width", o_.scene.width, "scene width (px)")->capture_default_str();
    app->add_option("--height", o_.scene.height, "scene height (px)")->capture_default_str();
    app->add_option("--lights", o_.scene.lights, "capture lights")->capture_default_str();
    app->add_option("--test-lights", o_.scene.test_lights, "held-out lights")
        ->capture_default_str();
    app->add_option("--lmax-max", o_.lmax_max, "highest order a block may take")
        ->capture_default_str();
    app->add_option("--quality", o_.qualities, "codec qualities")->delimiter(',');
    app->add_option("--gcv-tolerance", o_.gcv_tolerance, "order rule: within (1+tol) of the best")
        ->capture_default_str();
    app->add_option("--rate-weight", o_.rate_weight, "order rule: weight of the quantiser noise")
        ->capture_default_str();
    app->add_flag("--matte{false}", o_.scene.glossy, "the scene without its glossy regions");
    app->add_flag("--no-whiten{false}", o_.whiten, "code without whitening by the held-out lights");
    app->add_option("--threads", o_.scene.threads, "worker threads")->capture_default_str();
    app->add_flag("--json", o_.json, "print JSON");
  }

  Status Run(CommandContext& ctx) override {
    std::string why;
    if (!o_.Check(&why)) return Status::InvalidInput(why);
    std::sort(o_.qualities.begin(), o_.qualities.end());
    auto say = [&](const std::string& line) {
      if (!o_.json && !ctx.quiet) ctx.out << line << "\n" << std::flush;
      if (o_.json && !ctx.quiet) ctx.err << line << "\n" << std::flush;
    };
    const AdaptiveScene s = MakeScene(o_);
    const int threads = o_.scene.threads;
    say("rendered and projected in " + std::to_string(s.render_s) + " s");
    const int fixed_ref = 4;  // the 25 coefficients every dataset had before
    const ShMaps ref_maps =
        Truncate(OrderedCoefficients(
                     *s.fit, s.projection.z,
                     std::vector<uint8_t>(s.projection.stats.block_count(), fixed_ref), threads),
                 fixed_ref);
    const double peak = RelitPeak(ref_maps, TestBasis(s.lights, fixed_ref).cast<double>(), nullptr);
    Json configs = Json::array();
    auto run_config = [&](const std::string& name, int cap, bool adaptive, double floor_scale) {
      Json c;
      c["config"] = name;
      c["lmax"] = cap;
      Json rows = Json::array();
      const auto orders_for = [&](double quality) {
        if (!adaptive) return std::vector<uint8_t>(s.projection.stats.block_count(), cap);
        const double step = QualityStep(quality, peak);
        OrderChoiceOptions oc;
        oc.lmax = cap, oc.gcv_tolerance = o_.gcv_tolerance;
        oc.band_floor = floor_scale * QuantiserBandFloor(step);
        return ChooseBlockOrders(s.projection.stats, oc);
      };
      for (double q : o_.qualities) {
        const std::vector<uint8_t> orders = orders_for(q);
        const ShMaps maps =
            Truncate(OrderedCoefficients(*s.fit, s.projection.z, orders, threads), cap);
        Json row = MeasureCoded(maps, adaptive ? orders : std::vector<uint8_t>(), q, peak,
                                o_.whiten, s, threads);
        row["mean_coeffs"] = MeanCoeffs(orders);
        row["uncoded_psnr_db"] =
            ScoreMaps(maps, TestBasis(s.lights, cap), s.truth, threads).psnr_db;
        std::ostringstream line;
        line << name << " q" << q << ": " << row["bytes"] << " bytes, "
             << row["psnr_db"].get<double>() << " dB (uncoded "
             << row["uncoded_psnr_db"].get<double>() << "), " << row["mean_coeffs"].get<double>()
             << " coefficients per pixel";
        say(line.str());
        rows.push_back(row);
      }
      c["rows"] = rows;
      configs.push_back(c);
      return c;
    };
    Json fixed25;
    for (int l : o_.fixed) {
      const Json c = run_config("fixed_" + std::to_string(ShCount(l)), l, false, 0);
      if (l == fixed_ref) fixed25 = c;
    }
    const Json adaptive = run_config("adaptive", o_.lmax_max, true, o_.rate_weight);
    const Json adaptive25 = run_config("adaptive_lmax4", fixed_ref, true, o_.rate_weight);
    // The model alone: every block at its cross-validated order, no rate term, uncoded.
    OrderChoiceOptions model;
    model.lmax = o_.lmax_max, model.gcv_tolerance = o_.gcv_tolerance;
    const std::vector<uint8_t> model_orders = ChooseBlockOrders(s.projection.stats, model);
    const ShMaps model_maps = OrderedCoefficients(*s.fit, s.projection.z, model_orders, threads);
    const double adaptive_oracle =
        ScoreMaps(model_maps, TestBasis(s.lights, o_.lmax_max), s.truth, threads).psnr_db;
    const double oracle =
        ScoreMaps(ref_maps, TestBasis(s.lights, fixed_ref), s.truth, threads).psnr_db;
    const double nearest = NearestSamplePsnr(s, o_, threads);

    // Headline: against fixed 25 coefficients coded at the reference quality.
    Json ref_row;
    for (const Json& r : fixed25["rows"])
      if (r["quality"].get<double>() == o_.reference_quality) ref_row = r;
    if (ref_row.is_null()) ref_row = fixed25["rows"][fixed25["rows"].size() / 2];
    const double ref_bytes = ref_row["bytes"], ref_psnr = ref_row["psnr_db"];
    // Bytes saved at the reference's PSNR (negative: it costs more). When even the curve's
    // cheapest point is above that PSNR, the saving is at least that point's: a lower bound.
    auto saving = [&](const Json& c, bool* lower_bound) {
      *lower_bound = false;
      const double b = BytesAtPsnr(c["rows"], ref_psnr);
      if (b > 0) return 1.0 - b / ref_bytes;
      const Json& first = c["rows"].front();
      if (first["psnr_db"].get<double>() >= ref_psnr) {
        *lower_bound = true;
        return 1.0 - first["bytes"].get<double>() / ref_bytes;
      }
      return std::nan("");
    };
    Json j;
    j["subject"] = "adaptive";
    j["scene"] = {{"width", o_.scene.width},
                  {"height", o_.scene.height},
                  {"capture_lights", o_.scene.lights},
                  {"test_lights", o_.scene.test_lights},
                  {"cap_deg", o_.scene.max_theta_deg},
                  {"content",
                   o_.scene.glossy ? "glossy relief, cast shadows" : "matte relief, cast shadows"}};
    j["score"] =
        "8-bit sRGB PSNR over the frame at the held-out lights against true renders, no gain";
    j["order_rule"] = "smallest order with GCV + K * rate_weight * step^2/768 within (1 + " +
                      std::to_string(o_.gcv_tolerance) + ") of the block's best";
    j["rate_weight"] = o_.rate_weight;
    j["reference"] = {{"config", "fixed_25"},
                      {"quality", ref_row["quality"]},
                      {"bytes", ref_bytes},
                      {"psnr_db", ref_psnr}};
    j["oracle_psnr_db"] = oracle;
    j["adaptive_oracle_psnr_db"] = adaptive_oracle;
    j["adaptive_oracle_mean_coeffs"] = MeanCoeffs(model_orders);
    j["adaptive_psnr_db"] = NumberOrNull(PsnrAtBytes(adaptive["rows"], ref_bytes));
    j["adaptive_psnr_gain_db"] = NumberOrNull(PsnrAtBytes(adaptive["rows"], ref_bytes) - ref_psnr);
    bool bound = false, bound4 = false;
    j["adaptive_bytes_saving"] = NumberOrNull(saving(adaptive, &bound));
    j["adaptive_bytes_saving_is_lower_bound"] = bound;
    j["adaptive_lmax4_bytes_saving"] = NumberOrNull(saving(adaptive25, &bound4));
    j["adaptive_lmax4_bytes_saving_is_lower_bound"] = bound4;
    j["nearest_sample_psnr_db"] = nearest;
    // The RTI tools' bases fitted the usual way; bytes as their files store them (8 bits per
    // coefficient and channel, uncompressed), uncoded PSNR.
    Json rti = Json::object();
    for (const RtiBaseline& b : s.baselines) {
      double se = 0;
      for (double v : b.se_rows) se += v;
      const double mse =
          se / (double(o_.scene.width) * o_.scene.height * 3 * s.lights.test_dirs.size());
      rti[b.name] = {{"terms", b.terms},
                     {"psnr_db", mse > 0 ? 10 * std::log10(255.0 * 255.0 / mse) : 99.0},
                     {"bytes", int64_t(b.terms) * 3 * o_.scene.width * o_.scene.height}};
    }
    j["rti_baselines"] = rti;
    j["render_s"] = s.render_s;
    j["configs"] = configs;
    if (o_.json) {
      ctx.out << j.dump(2) << "\n";
    } else {
      std::ostringstream out;
      out << "reference fixed 25 at q" << ref_row["quality"] << ": " << ref_bytes << " bytes, "
          << ref_psnr << " dB\n"
          << "oracle (fixed 25, uncoded): " << oracle
          << " dB; adaptive model uncoded: " << adaptive_oracle << " dB at "
          << MeanCoeffs(model_orders) << " coefficients\n"
          << "adaptive at the reference's bytes: " << j["adaptive_psnr_db"]
          << " dB; bytes saved at "
          << "the reference's PSNR: " << j["adaptive_bytes_saving"]
          << " (lmax 4 cap: " << j["adaptive_lmax4_bytes_saving"] << ")\n"
          << "nearest-sample relighting: " << nearest << " dB; "
          << "PTM/HSH fitted the usual way: " << rti.dump() << "\n";
      ctx.out << out.str();
    }
    return Status::Ok();
  }

 private:
  BenchAdaptiveOptions o_;
};

}  // namespace

std::unique_ptr<Command> MakeBenchAdaptiveCommand() {
  return std::make_unique<BenchAdaptiveCommand>();
}

}  // namespace pif
