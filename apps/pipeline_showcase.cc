#include "apps/pipeline_showcase.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <map>
#include <sstream>

#include "apps/pipeline.h"
#include "capture/coverage.h"
#include "capture/dataset_relight.h"
#include "dataset/lp_export.h"
#include "pif/io/exr_maps.h"
#include "pif/io/image_file.h"
#include "pif/io/relight_folder.h"
#include "pif/io/rti_refit.h"
#include "pif/srgb.h"
#include "synth/renderer.h"
#include "synth/synthetic_source.h"

namespace pif {
namespace fs = std::filesystem;

namespace {

constexpr double kCoverageMinElevationDeg = 10;  // as the live session counts (capture/)
constexpr double kPi = 3.14159265358979323846;

double Since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

int64_t PathBytes(const std::string& path) {
  std::error_code ec;
  if (fs::is_regular_file(path, ec)) return static_cast<int64_t>(fs::file_size(path, ec));
  int64_t total = 0;
  for (const auto& e : fs::recursive_directory_iterator(path, ec))
    if (e.is_regular_file(ec)) total += static_cast<int64_t>(e.file_size(ec));
  return total;
}

// The estimated table frame (the dataset's light frame) to the true one.
Eigen::Isometry3d TrueFromEstimatedTable(const PipelineSession& s, const Scene& scene) {
  return scene.cam_from_table.inverse() * s.rig.table->cam_from_table;
}

// A sky for the environment light: a blue gradient, brighter at the horizon, and a small warm sun
// (equirectangular, linear RGB; row 0 at the zenith).
PlanarImage ShowcaseSky() {
  PlanarImage sky(128, 64, 3, 0.0f);
  const Eigen::Vector3d sun = Eigen::Vector3d(0.5, -0.4, 0.77).normalized();
  for (int row = 0; row < sky.height(); ++row)
    for (int col = 0; col < sky.width(); ++col) {
      const double theta = (row + 0.5) * kPi / sky.height();
      const double phi = (col + 0.5) * 2 * kPi / sky.width();
      const Eigen::Vector3d d(std::sin(theta) * std::cos(phi), std::sin(theta) * std::sin(phi),
                              std::cos(theta));
      const double horizon = 1 - std::max(0.0, d.z());
      Eigen::Vector3d rgb =
          Eigen::Vector3d(0.25, 0.35, 0.6) + horizon * Eigen::Vector3d(0.2, 0.2, 0.15);
      if (d.dot(sun) > std::cos(4 * kPi / 180)) rgb += Eigen::Vector3d(60, 50, 35);
      for (int c = 0; c < 3; ++c) sky.at(col, row, c) = static_cast<float>(rgb[c]);
    }
  return sky;
}

// The renderer's truth for a point or spot light given in the estimated table frame: the scene as
// rendered without what the dataset leaves out (ambient light, the room in the mirrors, the
// emitter, the hand).
PlanarImage TruthUnder(const PipelineOptions& o, const PipelineSession& s, const LocalLight& l) {
  Scene scene = SessionScene(o);
  scene.nuisances.ambient = scene.nuisances.environment = false;
  scene.nuisances.emitter_visible = scene.nuisances.hand = false;
  scene.nuisances.spot_cone = l.kind == LocalLightKind::kSpot;
  if (l.kind == LocalLightKind::kSpot)
    scene.light.cone_inner_deg = l.cone_inner_deg, scene.light.cone_outer_deg = l.cone_outer_deg;
  const Eigen::Isometry3d to_true = TrueFromEstimatedTable(s, scene);
  const Renderer renderer(scene);
  Lighting lighting;
  lighting.samples.push_back(
      LightState{to_true * l.position_m, (to_true.linear() * l.axis).normalized()});
  return renderer.Render(lighting);
}

// 8-bit sRGB PSNR of `relit` against `truth` over the fitted pixels after one least-squares gain
// (the dataset's unit is relative to the capture light's unknown power), white = the truth's
// 99th percentile.
double GainPsnrDb(const PlanarImage& relit, const PlanarImage& truth,
                  const std::vector<uint8_t>& mask) {
  double tr = 0, rr = 0;
  std::vector<float> values;
  for (int c = 0; c < truth.planes(); ++c)
    for (size_t i = 0; i < truth.plane_size(); ++i) {
      if (!mask.empty() && !mask[i]) continue;
      tr += double{truth.plane(c)[i]} * relit.plane(c)[i];
      rr += double{relit.plane(c)[i]} * relit.plane(c)[i];
      values.push_back(truth.plane(c)[i]);
    }
  if (values.empty() || rr <= 0) return -1;
  std::nth_element(values.begin(), values.begin() + values.size() * 99 / 100, values.end());
  const double white = std::max(1e-12f, values[values.size() * 99 / 100]), gain = tr / rr;
  double se = 0;
  for (int c = 0; c < truth.planes(); ++c)
    for (size_t i = 0; i < truth.plane_size(); ++i) {
      if (!mask.empty() && !mask[i]) continue;
      const double a = LinearToSrgb(std::clamp(gain * relit.plane(c)[i] / white, 0.0, 1.0));
      const double b = LinearToSrgb(std::clamp(truth.plane(c)[i] / white, 0.0, 1.0));
      se += 255 * 255 * (a - b) * (a - b);
    }
  return 10 * std::log10(255.0 * 255.0 / std::max(1e-12, se / values.size()));
}

// Writes a linear image as an sRGB PNG scaled so its 99th percentile is white.
Status WriteDisplayPng(const std::string& path, PlanarImage image) {
  std::vector<float> v(image.data());
  if (v.empty()) return Status::Ok();
  std::nth_element(v.begin(), v.begin() + v.size() * 99 / 100, v.end());
  const float white = std::max(1e-12f, v[v.size() * 99 / 100]);
  for (float& x : image.data()) x = LinearToSrgb(std::clamp(x / white, 0.0f, 1.0f));
  return WriteImage(path, image);
}

LightSpec LocalSpec(LocalLightKind kind, const Eigen::Vector3d& pos, double cone_deg) {
  LightSpec l;
  l.kind = LightSpec::Kind::kLocal;
  l.local.kind = kind, l.local.position_m = pos;
  l.local.axis = -pos.normalized();  // at the table's origin
  if (kind == LocalLightKind::kSpot)
    l.local.cone_outer_deg = cone_deg, l.local.cone_inner_deg = cone_deg - 8;
  return l;
}

// One relight: the image, and the truth for a local light.
Status RelightOne(const PipelineOptions& o, PipelineSession* s, const ShMaps& maps,
                  const std::string& name, const std::string& spec,
                  const std::vector<LightSpec>& lights, ShowcaseRelight* r) {
  r->name = name, r->spec = spec;
  r->file = name == "directional" ? "relit.png" : "relit_" + name + ".png";
  const auto t0 = std::chrono::steady_clock::now();
  PlanarImage linear;
  if (Status st = RelightDataset(s->build.dataset, maps, lights, 2, &linear); !st.ok()) return st;
  r->seconds = Since(t0);
  if (Status st = WriteDisplayPng(SessionPath(o, r->file), linear); !st.ok()) return st;
  if (lights.size() != 1 || lights[0].kind != LightSpec::Kind::kLocal) return Status::Ok();
  const PlanarImage truth = TruthUnder(o, *s, lights[0].local);
  r->truth_file = "truth_" + name + ".png";
  r->psnr_db = GainPsnrDb(linear, truth, s->build.mask);
  return WriteDisplayPng(SessionPath(o, r->truth_file), truth);
}

}  // namespace

Status CoverageStage(const PipelineOptions& o, PipelineSession* s, std::string* out) {
  CoverageOptions options;
  options.min_elevation_deg = kCoverageMinElevationDeg;
  HemisphereCoverage coverage(options);
  const Eigen::Matrix3d table_from_cam = s->rig.table->cam_from_table.linear().transpose();
  std::vector<double> sigma;
  std::map<std::string, int> rejected;
  for (const LightLogEntry& e : s->lights.frames) {
    if (!e.accepted) {
      ++rejected[e.why.substr(0, e.why.find(':'))];
      continue;
    }
    coverage.Add(table_from_cam * e.dir_in_cam);
    sigma.push_back(e.dir_std_deg);
  }
  if (coverage.samples().empty()) return Status::InvalidInput("no accepted frame to review");
  CoveragePlotInput plot = PlotInputOf(coverage, 3);
  plot.title = "pif run: tracked light directions";
  plot.frame = "table frame (z up), seen from above";
  plot.dir_std_deg = sigma;
  plot.rejected = rejected;
  if (Status st = RenderCoveragePlot(plot, SessionPath(o, "coverage.png")); !st.ok()) return st;
  s->showcase.coverage_max_gap_deg = coverage.max_gap_deg();
  s->showcase.coverage_covered_sr = coverage.covered_sr();
  std::ostringstream line;
  line.precision(3);
  line << coverage.samples().size() << " directions; largest gap " << coverage.max_gap_deg()
       << " deg above " << kCoverageMinElevationDeg << " deg elevation, " << coverage.covered_sr()
       << " of " << coverage.zone_sr() << " sr within 10 deg of a light; wrote coverage.png\n";
  *out = line.str();
  return Status::Ok();
}

Status RelightShowcaseStage(const PipelineOptions& o, PipelineSession* s, std::string* out) {
  const ShMaps& maps = s->build.maps;
  auto sky = std::make_shared<PlanarImage>(ShowcaseSky());
  if (Status st = WriteImage(SessionPath(o, "sky.exr"), *sky); !st.ok()) return st;
  std::vector<LightSpec> two(2);
  two[0].directional = {Eigen::Vector3d(-0.5, 0.3, 0.8).normalized(), {1, 0.8, 0.6}};
  two[1].directional = {Eigen::Vector3d(0.6, -0.2, 0.5).normalized(), {0.3, 0.4, 1}};
  LightSpec env;
  env.kind = LightSpec::Kind::kEnvironment, env.environment = sky;
  const Eigen::Vector3d point_at(0.15, -0.25, 0.45), spot_at(-0.3, 0.2, 0.55);
  struct Item {
    std::string name, spec;
    std::vector<LightSpec> lights;
  };
  const std::vector<Item> items = {
      {"directional", "dir:-0.5,0.3,0.8:1,0.8,0.6 dir:0.6,-0.2,0.5:0.3,0.4,1", two},
      {"point", "point:0.15,-0.25,0.45", {LocalSpec(LocalLightKind::kPoint, point_at, 0)}},
      {"spot",
       "spot:-0.3,0.2,0.55:0.3,-0.2,-0.55:25:8",
       {LocalSpec(LocalLightKind::kSpot, spot_at, 25)}},
      {"environment", "env:sky.exr", {env}},
  };
  std::ostringstream line;
  line.precision(3);
  s->showcase.relights.clear();
  for (const Item& item : items) {
    ShowcaseRelight r;
    if (Status st = RelightOne(o, s, maps, item.name, item.spec, item.lights, &r); !st.ok())
      return st;
    line << r.name << ": " << r.file << " (" << r.seconds << " s)";
    if (r.psnr_db >= 0) line << ", " << r.psnr_db << " dB against the renderer's " << r.truth_file;
    line << "\n";
    s->showcase.relights.push_back(r);
  }
  *out = line.str();
  return Status::Ok();
}

Status ExportStage(const PipelineOptions& o, PipelineSession* s, std::string* out) {
  const std::string dir = SessionPath(o, "exports");
  std::error_code ec;
  fs::remove_all(dir, ec);  // the folder writers refuse a non-empty target
  fs::create_directories(dir, ec);
  const PifDataset& ds = s->build.dataset;
  const ShMaps& maps = s->build.maps;
  RtiRefitOptions refit;
  refit.rti_from_light = RtiFromLightFrame(ds.header.light_frame);
  refit.threads = 2;
  std::ostringstream line;
  line.precision(3);
  s->showcase.exports.clear();
  auto add = [&](const std::string& format, const std::string& name, double psnr, double t) {
    ShowcaseExport e{format, "exports/" + name, PathBytes(dir + "/" + name), psnr, t};
    line << format << ": " << e.path << " (" << e.bytes << " bytes";
    if (psnr >= 0) line << ", refit " << psnr << " dB against the dataset";
    line << ", " << t << " s)\n";
    s->showcase.exports.push_back(e);
  };
  auto t0 = std::chrono::steady_clock::now();
  Status st = WriteShMapsExr(dir + "/scene.exr", maps,
                             {{"light_frame", PifLightFrameName(ds.header.light_frame)}});
  if (!st.ok()) return st;
  add("exr", "scene.exr", -1, Since(t0));
  t0 = std::chrono::steady_clock::now();
  RtiHshImage hsh;
  if (!(st = RefitHsh(maps, ds.header.colour_space, kHshTerms9, refit, &hsh)).ok()) return st;
  if (!(st = WriteRtiFile(dir + "/scene.rti", hsh)).ok()) return st;
  const double hsh_db = HshRefitPsnrDb(maps, ds.header.colour_space, hsh, refit);
  add("rti", "scene.rti", hsh_db, Since(t0));
  t0 = std::chrono::steady_clock::now();
  if (!(st = WriteRelightFolder(dir + "/relight", hsh, {})).ok()) return st;
  add("relight", "relight", hsh_db, Since(t0));
  t0 = std::chrono::steady_clock::now();
  PtmLrgbImage ptm;
  if (!(st = RefitPtm(maps, ds.header.colour_space, refit, &ptm)).ok()) return st;
  if (!(st = WritePtmFile(dir + "/scene.ptm", ptm)).ok()) return st;
  add("ptm", "scene.ptm", PtmRefitPsnrDb(maps, ds.header.colour_space, ptm, refit), Since(t0));
  t0 = std::chrono::steady_clock::now();
  LpExportOptions lp;
  lp.rti_from_light = refit.rti_from_light, lp.threads = 2;
  if (!(st = WriteLpFolder(dir + "/lp", maps, ds.header.colour_space, lp)).ok()) return st;
  add("lp", "lp", -1, Since(t0));
  *out = line.str();
  return Status::Ok();
}

}  // namespace pif
