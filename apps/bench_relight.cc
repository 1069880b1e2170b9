// `pif bench relight`: directional relighting of planar SH maps against the streaming limit (the
// time to read the same coefficient bytes once), its 2-thread scaling, its error against the
// slow reference, and the throughput of the batch SH fitter (pixels per second).
#include <algorithm>
#include <chrono>
#include <cmath>
#include <ctime>
#include <nlohmann/json.hpp>
#include <ostream>

#include "apps/command.h"
#include "pif/relight.h"
#include "pif/relight_local.h"
#include "pif/sh.h"
#include "pif/sh_fit.h"
#include "pif/util/median.h"
#include "pif/util/random.h"

namespace pif {
namespace {

constexpr double kPi = 3.14159265358979323846;

// Options of the relight benchmark.
struct BenchRelightOptions {
  int width = 1024;      // relit image width, px
  int height = 256;      // relit image height, px
  int lmax = 4;          // SH order of the maps (25 coefficients at 4)
  int lights = 8;        // directional RGB lights folded into one vector per channel
  int repeats = 21;      // timed repetitions; medians are reported
  int threads = 2;       // thread count of the scaling measurement
  int copies = 1;        // map copies rotated per repetition (> L3 size for cold-cache figures)
  int fit_width = 320;   // fit benchmark image width, px
  int fit_height = 320;  // fit benchmark image height, px
  int fit_lights = 49;   // fit benchmark light count (dome 10..80 degrees)
  bool json = false;     // print JSON

  bool Check(std::string* why) const {
    auto fail = [why](const char* rule) {
      *why = rule;
      return false;
    };
    if (width < 1 || height < 1 || width > 16384 || height > 16384)
      return fail("--width and --height must be in 1..16384");
    if (lmax < 0 || lmax > 8) return fail("--lmax must be in 0..8");
    if (lights < 1) return fail("--lights must be >= 1");
    if (repeats < 1) return fail("--repeats must be >= 1");
    if (threads < 1 || threads > 64) return fail("--threads must be in 1..64");
    if (copies < 1 || copies > 64) return fail("--copies must be in 1..64");
    if (fit_width < 0 || fit_height < 0) return fail("--fit-width/--fit-height must be >= 0");
    if (fit_lights < 1) return fail("--fit-lights must be >= 1");
    return true;
  }
};

double Ms(std::chrono::steady_clock::duration d) {
  return std::chrono::duration<double, std::milli>(d).count();
}

// CPU time of the calling thread, ms (immune to preemption on a shared machine).
double ThreadCpuMs() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return ts.tv_sec * 1e3 + ts.tv_nsec * 1e-6;
}

std::vector<DirectionalLight> BenchLights(int n, Rng& rng) {
  std::vector<DirectionalLight> lights(n);
  for (DirectionalLight& l : lights) {
    l.dir_in_light = ShDirection(rng.Uniform(0, 1.4), rng.Uniform(0, 2 * kPi));
    l.rgb = Eigen::Vector3d(rng.Uniform(0.2, 1), rng.Uniform(0.2, 1), rng.Uniform(0.2, 1));
  }
  return lights;
}

// Median relight and stream times (ms) on `threads` threads, interleaved so both see the same
// cache state.
// Median and minimum of relight and stream times.
struct RelightTimes {
  double relight_ms = 0, stream_ms = 0, relight_min_ms = 0, stream_min_ms = 0;
  double relight_cpu_ms = 0, stream_cpu_ms = 0;  // median CPU time of the calling thread
};

RelightTimes TimeRelight(const std::vector<ShMaps>& maps, const Eigen::MatrixXf& y, int threads,
                         int repeats, double* checksum) {
  RelightOptions o;
  o.threads = threads;
  PlanarImage out;
  Relight(maps[0], y, o, &out);  // warm up and allocate
  std::vector<double> tr, ts, cr, cs;
  for (int r = 0; r < repeats; ++r) {
    const ShMaps& m = maps[r % maps.size()];
    const double c0 = ThreadCpuMs();
    auto t0 = std::chrono::steady_clock::now();
    Relight(m, y, o, &out);
    auto t1 = std::chrono::steady_clock::now();
    const double c1 = ThreadCpuMs();
    *checksum += StreamMaps(maps[(r + 1) % maps.size()], threads);
    auto t2 = std::chrono::steady_clock::now();
    const double c2 = ThreadCpuMs();
    tr.push_back(Ms(t1 - t0));
    ts.push_back(Ms(t2 - t1));
    cr.push_back(c1 - c0);
    cs.push_back(c2 - c1);
    *checksum += out.data()[r % out.data().size()];
  }
  RelightTimes t;
  t.relight_ms = Median(tr);
  t.stream_ms = Median(ts);
  t.relight_min_ms = *std::min_element(tr.begin(), tr.end());
  t.stream_min_ms = *std::min_element(ts.begin(), ts.end());
  t.relight_cpu_ms = Median(cr);
  t.stream_cpu_ms = Median(cs);
  return t;
}

// Max |fast - reference| over the first rows of the maps.
double RelightError(const ShMaps& maps, const std::vector<DirectionalLight>& lights) {
  const int rows = std::min(maps.height(), 4);
  ShMaps crop(maps.width(), rows, maps.channels, maps.lmax);
  for (int p = 0; p < crop.coeffs.planes(); ++p)
    std::copy_n(maps.coeffs.plane(p), crop.coeffs.plane_size(), crop.coeffs.plane(p));
  const PlanarImage fast = RelightDirectional(crop, lights);
  const PlanarImage ref = RelightReference(crop, lights);
  double err = 0.0;
  for (size_t i = 0; i < ref.data().size(); ++i)
    err = std::max(err, std::abs(double(fast.data()[i]) - ref.data()[i]));
  return err;
}

// Pixel points on a 0.5 m wide table under the bench's lights.
PixelPoints BenchPoints(int w, int h) {
  PixelPoints p;
  p.Resize(w, h);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      p.Set(static_cast<size_t>(y) * w + x,
            Eigen::Vector3d(0.5 * x / w - 0.25, 0.5 * (h - y) / w - 0.25 * h / w, 0.0));
  return p;
}

// A local light of `kind` 0.6 m over the table, aimed at its centre.
LocalLight BenchLocalLight(LocalLightKind kind) {
  LocalLight l;
  l.kind = kind;
  l.position_m = {0.2, -0.3, 0.5};
  l.axis = -l.position_m.normalized();
  l.cone_inner_deg = 25, l.cone_outer_deg = 35;
  l.rgb = {1.0, 0.8, 0.6};
  return l;
}

// Median CPU time (ms) of the calling thread for RelightLocal with `lights` on one thread (immune
// to preemption by other work on a shared machine; one thread, so wall time equals it on an idle
// one), and the max |fast - ref| over the first rows.
double TimeLocal(const ShMaps& maps, const PixelPoints& pts, const std::vector<LocalLight>& lights,
                 int repeats, double* checksum, double* max_err) {
  LocalRelightOptions o;
  PlanarImage out;
  std::vector<double> t;
  for (int r = 0; r <= repeats; ++r) {
    out = PlanarImage(maps.width(), maps.height(), maps.channels);  // zeroed: RelightLocal adds
    const double c0 = ThreadCpuMs();
    RelightLocal(maps, pts, lights, o, &out);
    if (r > 0) t.push_back(ThreadCpuMs() - c0);  // r = 0 warms up
    *checksum += out.data()[r % out.data().size()];
  }
  const int rows = std::min(maps.height(), 2);
  ShMaps crop(maps.width(), rows, maps.channels, maps.lmax);
  for (int p = 0; p < crop.coeffs.planes(); ++p)
    std::copy_n(maps.coeffs.plane(p), crop.coeffs.plane_size(), crop.coeffs.plane(p));
  PixelPoints cp = pts;
  cp.height = rows;
  for (auto* v : {&cp.x_m, &cp.y_m, &cp.z_m}) v->resize(crop.coeffs.plane_size());
  cp.valid.resize(crop.coeffs.plane_size());
  const PlanarImage ref = RelightLocalReference(crop, cp, lights, o);
  for (size_t i = 0; i < ref.data().size(); ++i) {
    const size_t plane = i / ref.plane_size(), px = i % ref.plane_size();
    *max_err = std::max(*max_err, std::abs(double(out.plane(plane)[px]) - ref.data()[i]));
  }
  return Median(t);
}

// Synthetic RTI photo set: Lambertian pixels with 8-bit noise, 1 % of them saturating.
std::vector<PlanarImage> FitPhotos(const std::vector<Eigen::Vector3d>& dirs, int w, int h,
                                   Rng& rng) {
  std::vector<Eigen::Vector3d> normals(static_cast<size_t>(w) * h);
  std::vector<float> albedo(normals.size());
  for (size_t p = 0; p < normals.size(); ++p) {
    normals[p] = ShDirection(0.8 * std::sqrt(rng.Uniform()), rng.Uniform(0, 2 * kPi));
    albedo[p] = static_cast<float>(p % 100 == 0 ? 3.0 : rng.Uniform(0.2, 0.9));
  }
  std::vector<PlanarImage> photos;
  for (const Eigen::Vector3d& l : dirs) {
    PlanarImage img(w, h, 3);
    for (size_t p = 0; p < normals.size(); ++p)
      for (int c = 0; c < 3; ++c)
        img.plane(c)[p] =
            std::min(1.0f, static_cast<float>(albedo[p] * std::max(0.0, l.dot(normals[p])) +
                                              rng.Normal(0, 1.0 / 255)));
    photos.push_back(std::move(img));
  }
  return photos;
}

// point_ms, spot_ms, projector_ms (one light, one core), the per-light time of 8 point lights in
// one pass, the one-off basis conversion, and the kernels' error against the reference.
void PutLocalTimes(const ShMaps& maps_sh, int repeats, double* checksum,
                   nlohmann::ordered_json* j) {
  const PixelPoints pts = BenchPoints(maps_sh.width(), maps_sh.height());
  PlanarImage slide(64, 48, 3, 1.0f);
  LocalLight proj = BenchLocalLight(LocalLightKind::kProjector);
  proj.slide = &slide;
  double err = 0;
  (*j)["point_ms"] =
      TimeLocal(maps_sh, pts, {BenchLocalLight(LocalLightKind::kPoint)}, repeats, checksum, &err);
  (*j)["spot_ms"] =
      TimeLocal(maps_sh, pts, {BenchLocalLight(LocalLightKind::kSpot)}, repeats, checksum, &err);
  (*j)["projector_ms"] = TimeLocal(maps_sh, pts, {proj}, repeats, checksum, &err);
  std::vector<LocalLight> eight(8, BenchLocalLight(LocalLightKind::kPoint));
  for (int i = 0; i < 8; ++i) eight[i].position_m.x() += 0.05 * i;
  (*j)["point_ms_per_light_of_8"] = TimeLocal(maps_sh, pts, eight, repeats, checksum, &err) / 8;
  (*j)["local_max_abs_err"] = err;
  ShMaps hemi = maps_sh;
  hemi.basis = ShBasisKind::kHemisphereSh;
  const auto t0 = std::chrono::steady_clock::now();
  *checksum += ToShBasis(hemi, 1).coeffs.data()[0];
  (*j)["to_sh_basis_ms"] = Ms(std::chrono::steady_clock::now() - t0);
}

class BenchRelightCommand : public Command {
 public:
  void AddOptions(OptionSet* app) override {
    BenchRelightOptions& o = options_;
    app->add_option("--width", o.width, "relit image width, px");
    app->add_option("--height", o.height, "relit image height, px");
    app->add_option("--lmax", o.lmax, "SH order (0..8)");
    app->add_option("--lights", o.lights, "directional RGB lights");
    app->add_option("--repeats", o.repeats, "timed repetitions (median reported)");
    app->add_option("--threads", o.threads, "threads of the scaling measurement");
    app->add_option("--copies", o.copies, "map copies rotated (cold-cache figures)");
    app->add_option("--fit-width", o.fit_width, "fit benchmark width, px (0 skips the fit)");
    app->add_option("--fit-height", o.fit_height, "fit benchmark height, px");
    app->add_option("--fit-lights", o.fit_lights, "fit benchmark light count");
    app->add_flag("--json", o.json, "print JSON");
  }

  Status Run(CommandContext& ctx) override {
    std::string why;
    if (!options_.Check(&why)) return Status::InvalidInput("bench relight: " + why);
    const BenchRelightOptions& o = options_;
    Rng rng(2002);
    std::vector<ShMaps> maps;
    for (int c = 0; c < o.copies; ++c) {
      maps.emplace_back(o.width, o.height, 3, o.lmax);
      for (float& v : maps.back().coeffs.data()) v = static_cast<float>(rng.Normal(0.0, 0.2));
    }
    const std::vector<DirectionalLight> lights = BenchLights(o.lights, rng);
    auto f0 = std::chrono::steady_clock::now();
    const Eigen::MatrixXf y = FoldLights(lights, o.lmax, 3, ShBasisKind::kSh);
    const double fold_us = 1e3 * Ms(std::chrono::steady_clock::now() - f0);
    double checksum = 0.0;
    const RelightTimes one = TimeRelight(maps, y, 1, o.repeats, &checksum);
    const RelightTimes many = TimeRelight(maps, y, o.threads, o.repeats, &checksum);
    const double r1 = one.relight_ms, s1 = one.stream_ms, rn = many.relight_ms, sn = many.stream_ms;
    const double bytes = static_cast<double>(maps[0].coeffs.data().size()) * sizeof(float);

    nlohmann::ordered_json j;
    j["width"] = o.width;
    j["height"] = o.height;
    j["channels"] = 3;
    j["coeffs"] = ShCount(o.lmax);
    j["lights"] = o.lights;
    j["copies"] = o.copies;
    j["coeff_mb"] = bytes / 1e6;
    j["fold_us"] = fold_us;
    j["relight_ms"] = r1;
    j["stream_ms"] = s1;
    j["relight_over_stream"] = r1 / s1;
    j["relight_gb_per_s"] = bytes / (r1 * 1e6);
    j["relight_min_ms"] = one.relight_min_ms;
    j["stream_min_ms"] = one.stream_min_ms;
    j["relight_cpu_ms"] = one.relight_cpu_ms;
    j["stream_cpu_ms"] = one.stream_cpu_ms;
    j["relight_over_stream_cpu"] = one.relight_cpu_ms / one.stream_cpu_ms;
    j["threads"] = o.threads;
    j["relight_ms_threads"] = rn;
    j["stream_ms_threads"] = sn;
    j["relight_scaling"] = r1 / rn;
    j["stream_scaling"] = s1 / sn;
    j["relight_scaling_min"] = one.relight_min_ms / many.relight_min_ms;
    j["relight_max_abs_err"] = RelightError(maps[0], lights);
    PutLocalTimes(maps[0], o.repeats, &checksum, &j);
    if (o.fit_width > 0 && o.fit_height > 0) AddFit(&j, rng);
    j["checksum"] = checksum;
    if (o.json) {
      ctx.out << j.dump(2) << "\n";
    } else {
      for (const auto& [key, value] : j.items()) ctx.out << key << ": " << value.dump() << "\n";
    }
    return Status::Ok();
  }

 private:
  // Times FitShMaps on a synthetic photo set (1 and N threads) and records its summary.
  void AddFit(nlohmann::ordered_json* j, Rng& rng) const {
    const BenchRelightOptions& o = options_;
    std::vector<Eigen::Vector3d> dirs;
    const double z0 = std::cos(10 * kPi / 180), z1 = std::cos(80 * kPi / 180);
    for (int i = 0; i < o.fit_lights; ++i) {
      const double z = z0 + (z1 - z0) * (i + 0.5) / o.fit_lights;
      const double s = std::sqrt(1 - z * z), phi = i * kPi * (3 - std::sqrt(5.0));
      dirs.emplace_back(s * std::cos(phi), s * std::sin(phi), z);
    }
    const std::vector<PlanarImage> photos = FitPhotos(dirs, o.fit_width, o.fit_height, rng);
    std::vector<const PlanarImage*> ptrs;
    for (const PlanarImage& p : photos) ptrs.push_back(&p);
    ShFitOptions fo;
    fo.lmax = o.lmax;
    fo.saturation_level = 1.0;
    ShFitSummary summary;
    std::vector<double> t1, tn, c1;
    for (int r = 0; r < 3; ++r) {
      for (int threads : {1, o.threads}) {
        fo.threads = threads;
        const double c = ThreadCpuMs();
        auto a = std::chrono::steady_clock::now();
        ShMaps maps;
        ThrowIfError(FitShMaps(dirs, ptrs, fo, &maps, &summary));
        (threads == 1 ? t1 : tn).push_back(Ms(std::chrono::steady_clock::now() - a));
        if (threads == 1) c1.push_back(ThreadCpuMs() - c);
      }
    }
    const double pixels = static_cast<double>(o.fit_width) * o.fit_height;
    (*j)["fit_width"] = o.fit_width;
    (*j)["fit_height"] = o.fit_height;
    (*j)["fit_lights"] = o.fit_lights;
    (*j)["fit_ms"] = Median(t1);
    (*j)["fit_ms_threads"] = Median(tn);
    (*j)["fit_cpu_ms"] = Median(c1);
    (*j)["fit_pixels_per_s"] = pixels / (Median(t1) * 1e-3);
    (*j)["fit_pixels_per_cpu_s"] = pixels / (Median(c1) * 1e-3);
    (*j)["fit_pixels_per_s_threads"] = pixels / (Median(tn) * 1e-3);
    (*j)["fit_masked_pixels"] = summary.masked_pixels;
    (*j)["fit_summary"] = summary.BriefReport();
  }

  BenchRelightOptions options_;
};

}  // namespace

std::unique_ptr<Command> MakeBenchRelightCommand() {
  return std::make_unique<BenchRelightCommand>();
}

}  // namespace pif
