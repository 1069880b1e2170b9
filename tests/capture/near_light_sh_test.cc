// The streamed near-light SH fit against an analytic scene: a Lambertian table seen straight down,
// lit by a point light (a spot) at known positions. Each pixel's fitted function, relit under a
// directional light, must be albedo/pi * cos (the plenoptic function the renderer defines), which
// only holds when every pixel gets its own direction, 1/r^2 and cone factor.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "capture/chain_build.h"
#include "capture/near_light_sh.h"
#include "pif/relight.h"
#include "pif/sh.h"

namespace pif {
namespace {

constexpr int kW = 64, kH = 48;
constexpr double kTableZ = 0.6;  // metres below the camera
constexpr double kAlbedo = 0.5;
constexpr double kIntensity = 0.25;         // W/sr: samples stay well below 1
constexpr double kInner = 25, kOuter = 45;  // the spot's cone, degrees
constexpr double kDeg = M_PI / 180;

Camera TestCamera() {
  Camera c;
  c.width_px = kW, c.height_px = kH;
  c.fx_px = c.fy_px = 60, c.cx_px = 31.5, c.cy_px = 23.5;
  return c;
}

// Table z = kTableZ in the camera frame, normal towards the camera; table frame z up.
Plane TablePlane() { return Plane{Eigen::Vector3d(0, 0, -1), kTableZ}; }
Eigen::Isometry3d CamFromTable() {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.linear() << 1, 0, 0, 0, -1, 0, 0, 0, -1;  // table x = cam x, table z = -cam z
  t.translation() = Eigen::Vector3d(0, 0, kTableZ);
  return t;
}

// Lights on a cap 0.5-0.8 m from the table centre, elevations 30-80 deg (seeded).
std::vector<BuildFrameLight> Lights(int n, uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0, 1);
  std::vector<BuildFrameLight> lights;
  for (int i = 0; i < n; ++i) {
    const double el = (30 + 50 * u(rng)) * kDeg, az = 2 * M_PI * u(rng), r = 0.5 + 0.3 * u(rng);
    const Eigen::Vector3d in_table(r * std::cos(el) * std::cos(az), r * std::cos(el) * std::sin(az),
                                   r * std::sin(el));
    BuildFrameLight l;
    l.position_in_cam = CamFromTable() * in_table;
    lights.push_back(l);
  }
  return lights;
}

// The frame a camera sees: albedo/pi * I * cone * cos / r^2 per pixel, plus Gaussian noise.
LinearFrame Render(const Camera& cam, const BuildFrameLight& l, std::mt19937_64* rng) {
  std::normal_distribution<float> noise(0, 2e-4f);
  LinearFrame f;
  f.radiance = PlanarImage(kW, kH, 1);
  f.clipped.assign(kW * kH, 0);
  const Eigen::Vector3d centre(0, 0, kTableZ);
  const Eigen::Vector3d axis = (centre - l.position_in_cam).normalized();
  for (int y = 0; y < kH; ++y)
    for (int x = 0; x < kW; ++x) {
      const ViewRay ray = PixelToRay(cam, {double(x), double(y)});
      const Eigen::Vector3d p = ray.dir_in_cam * (kTableZ / ray.dir_in_cam.z());
      const Eigen::Vector3d v = l.position_in_cam - p;
      const double cos_in = v.normalized().dot(Eigen::Vector3d(0, 0, -1));
      const double t = std::clamp(((-v.normalized()).dot(axis) - std::cos(kOuter * kDeg)) /
                                      (std::cos(kInner * kDeg) - std::cos(kOuter * kDeg)),
                                  0.0, 1.0);
      const double cone = t * t * (3 - 2 * t);
      f.radiance.at(x, y, 0) = static_cast<float>(kAlbedo / M_PI * kIntensity * cone *
                                                      std::max(0.0, cos_in) / v.squaredNorm() +
                                                  noise(*rng));
    }
  return f;
}

// The relit value at pixel (x, y) under a unit directional light towards dir_in_table.
double Relit(const ShMaps& maps, const Eigen::Vector3d& dir_in_table, int x, int y) {
  const PlanarImage im = RelightDirectional(
      maps, {DirectionalLight{dir_in_table.normalized(), Eigen::Vector3d::Ones()}});
  return im.at(x, y, 0);
}

ShMaps Fit(BuildLightModel model, int tile_px, std::vector<uint8_t>* mask,
           NearLightShReport* report, double* scale,
           ShResampling resampling = ShResampling::kDirect, bool adaptive_order = false) {
  const Camera cam = TestCamera();
  std::vector<BuildFrameLight> lights = Lights(150, 7);
  NearLightShOptions o;
  o.model = model;
  o.lmax = 4;
  o.tile_px = tile_px;
  o.cone_inner_deg = kInner, o.cone_outer_deg = kOuter;
  o.min_mean_signal = 0;
  o.resampling = resampling;
  o.adaptive_order = adaptive_order;
  NearLightShAccumulator acc(cam, TablePlane(), CamFromTable(), {}, 1, lights, o);
  std::mt19937_64 rng(11);
  for (size_t i = 0; i < lights.size(); ++i) acc.Add(i, Render(cam, lights[i], &rng), nullptr);
  const ShMaps maps = acc.Solve(mask, report);
  // Samples read as lit from the reference distance (the image centre's table point).
  *scale = kIntensity / (report->reference_distance_m * report->reference_distance_m);
  return maps;
}

// The largest relative error of the relit maps against albedo/pi * cos over directional lights
// every tested pixel's samples surround (elevations 60 and 75 deg: the lights stand 30-80 deg over
// the table centre, so from a corner the low ones are outside what it saw), at the centre, the
// edges and the corners.
double WorstError(const ShMaps& maps, const std::vector<uint8_t>& mask, double scale) {
  double worst = 0;
  for (const double el : {60.0, 75.0})
    for (const double az : {0.0, 120.0, 240.0}) {
      const Eigen::Vector3d d(std::cos(el * kDeg) * std::cos(az * kDeg),
                              std::cos(el * kDeg) * std::sin(az * kDeg), std::sin(el * kDeg));
      const double want = kAlbedo / M_PI * d.z() * scale;
      for (const auto& [x, y] :
           {std::pair{32, 24}, {10, 10}, {55, 40}, {5, 42}, {60, 5}, {32, 2}, {2, 24}}) {
        if (!mask[y * kW + x]) return INFINITY;
        worst = std::max(worst, std::abs(Relit(maps, d, x, y) / want - 1));
      }
    }
  return worst;
}

TEST(NearLightSh, EveryPixelGetsItsOwnDirectionDistanceAndCone) {
  std::vector<uint8_t> mask;
  NearLightShReport report;
  double scale = 0;
  // One pixel per tile: the model's own error (lmax 4 holds a cosine exactly; noise remains).
  const ShMaps exact = Fit(BuildLightModel::kSpot, 1, &mask, &report, &scale);
  EXPECT_EQ(report.frames_added, 150);
  EXPECT_EQ(report.pixels_masked, 0);
  // 2e-4 noise on samples of about 0.02, and the Tikhonov term's pull at the corners, whose
  // samples all lie to one side (measured 0.020 at pixel 60,5).
  constexpr double kExactTolerance = 0.025;
  EXPECT_LT(WorstError(exact, mask, scale), kExactTolerance);
  // Tiles of 4 px share their centre's direction: here a pixel is 1 cm of table (the rig's is
  // under 1 mm), so a tile's directions span up to 5 deg for the nearest lights.
  const ShMaps tiled = Fit(BuildLightModel::kSpot, 4, &mask, &report, &scale);
  constexpr double kTiledTolerance = 0.06;
  EXPECT_LT(WorstError(tiled, mask, scale), kTiledTolerance);
}

// The per-block order: each table pixel's function of the light is albedo/pi * cos, within band
// 1. Cross-validation over the 150 noisy samples keeps most blocks at order 2 or below (band 2
// takes up the Tikhonov term's pull on band 1 over a cap of lights: measured 41 blocks at 2 and 7
// at 4), far fewer coefficients than lmax 4's 25, and the fit is closer to the truth than the
// fixed order's (measured 0.012 against 0.020).
TEST(NearLightSh, ThePerBlockOrderKeepsTheCosineLow) {
  std::vector<uint8_t> mask;
  NearLightShReport report;
  double scale = 0;
  const ShMaps maps =
      Fit(BuildLightModel::kSpot, 1, &mask, &report, &scale, ShResampling::kDirect, true);
  ASSERT_EQ(report.block_lmax.size(), size_t((kW / 8) * (kH / 8)));
  int low = 0;
  double coeffs = 0;
  for (uint8_t l : report.block_lmax) low += l <= 2, coeffs += ShCount(l);
  EXPECT_GE(low, 0.8 * report.block_lmax.size());
  EXPECT_LT(coeffs / report.block_lmax.size(), 12.0);
  for (int b = 0; b < int(report.block_lmax.size()); ++b) {
    const int x = (b % (kW / 8)) * 8 + 3, y = (b / (kW / 8)) * 8 + 3;
    if (report.block_lmax[b] < 4)  // bands above a block's order are 0
      EXPECT_EQ(maps.map(0, ShCount(report.block_lmax[b]))[y * kW + x], 0.0f) << b;
  }
  constexpr double kOrderedTolerance = 0.018;  // below the fixed order's measured 0.020
  EXPECT_LT(WorstError(maps, mask, scale), kOrderedTolerance);
}

TEST(NearLightSh, TheGridRouteFitsTheSameScene) {
  std::vector<uint8_t> mask;
  NearLightShReport report;
  double scale = 0;
  const ShMaps grid = Fit(BuildLightModel::kSpot, 1, &mask, &report, &scale, ShResampling::kGrid);
  EXPECT_GT(report.grid_cells, 200);
  EXPECT_GT(report.grid_empty_fraction, 0);  // the lights stand 30-80 deg: low cells stay empty
  // The kernel average over σ = 8 deg flattens the cosine's curvature a little more than the
  // direct fit's noise (measured 0.060 against the direct route's 0.020).
  constexpr double kGridTolerance = 0.08;
  EXPECT_LT(WorstError(grid, mask, scale), kGridTolerance);
}

TEST(NearLightSh, LeavingTheConeOutBakesItsFalloffIn) {
  std::vector<uint8_t> mask_spot, mask_point;
  NearLightShReport report;
  double scale = 0;
  const ShMaps spot = Fit(BuildLightModel::kSpot, 1, &mask_spot, &report, &scale);
  const ShMaps point = Fit(BuildLightModel::kPoint, 1, &mask_point, &report, &scale);
  // Without the cone, pixels outside the inner cone of many frames read too dark.
  EXPECT_GT(WorstError(point, mask_point, scale), 5 * WorstError(spot, mask_spot, scale));
}

TEST(NearLightSh, BadInputThrows) {
  NearLightShOptions o;
  o.tile_px = 0;
  EXPECT_THROW(
      NearLightShAccumulator(TestCamera(), TablePlane(), CamFromTable(), {}, 1, Lights(10, 1), o),
      std::invalid_argument);
  EXPECT_THROW(NearLightShAccumulator(TestCamera(), TablePlane(), CamFromTable(), {}, 1, {},
                                      NearLightShOptions{}),
               std::invalid_argument);
  NearLightShAccumulator acc(TestCamera(), TablePlane(), CamFromTable(), {}, 1, Lights(10, 1),
                             NearLightShOptions{});
  LinearFrame wrong;
  wrong.radiance = PlanarImage(kW + 1, kH, 1);
  wrong.clipped.assign((kW + 1) * kH, 0);
  EXPECT_THROW(acc.Add(0, wrong, nullptr), std::invalid_argument);
}

TEST(FrameLinearizer, RemovesTheBlackLevelAndScalesByExposure) {
  Response r;
  r.black_level = {64.0 / 4095};
  FrameLinearizer lin;
  ASSERT_TRUE(FrameLinearizer::Make(r, 12, 1, &lin).ok());
  Frame f;
  f.width = 2, f.height = 1, f.channels = 1, f.bit_depth = 12, f.exposure_s = 0.02;
  f.pixels = {64 + 400, 4095};
  LinearFrame out;
  ASSERT_TRUE(lin.Apply(f, 0.01, &out).ok());
  EXPECT_NEAR(out.radiance.at(0, 0, 0), 0.5 * 400.0 / (4095 - 64), 1e-6);
  EXPECT_EQ(out.clipped[0], 0);
  EXPECT_EQ(out.clipped[1], 1);
  f.bit_depth = 16;
  EXPECT_FALSE(lin.Apply(f, 0.01, &out).ok());  // another bit depth than the linearizer's
}

TEST(FrameLinearizer, ACurveThatDoesNotIncreaseIsRefused) {
  Response r;
  r.kind = ResponseKind::kPolynomial;
  r.poly = {{2.0, -1.5}};  // 2x - 1.5x^2 falls above x = 2/3
  FrameLinearizer lin;
  const Status s = FrameLinearizer::Make(r, 8, 1, &lin);
  EXPECT_FALSE(s.ok());
  EXPECT_NE(s.message().find("does not increase"), std::string::npos) << s.message();
}

TEST(ChainBuild, ARigWithoutATableOrALogWithoutFramesSaysWhy) {
  Rig rig;
  rig.camera = TestCamera();
  LightLog log;
  ChainBuildResult r;
  const FrameLoader none = [](const LightLogEntry&, Frame*) { return Status::Ok(); };
  Status s = BuildChainDataset(rig, log, none, {}, ChainBuildOptions{}, &r);
  EXPECT_EQ(s.code(), StatusCode::kInvalidInput);
  EXPECT_NE(s.message().find("table plane"), std::string::npos) << s.message();
  RigTable table;
  table.plane = TablePlane(), table.cam_from_table = CamFromTable();
  rig.table = table;
  s = BuildChainDataset(rig, log, none, {}, ChainBuildOptions{}, &r);
  EXPECT_EQ(s.code(), StatusCode::kInvalidInput);
  EXPECT_NE(s.message().find("no accepted frame"), std::string::npos) << s.message();
  // A frame the loader cannot deliver names itself.
  LightLogEntry e;
  e.frame = "frame_0003.png", e.accepted = true, e.position_in_cam = Eigen::Vector3d(0, 0, 0);
  log.frames = {e};
  const FrameLoader missing = [](const LightLogEntry& e, Frame*) {
    return Status::NotFound(e.frame + ": no such file");
  };
  s = BuildChainDataset(rig, log, missing, {}, ChainBuildOptions{}, &r);
  EXPECT_EQ(s.code(), StatusCode::kNotFound);
  EXPECT_NE(s.message().find("frame_0003.png"), std::string::npos) << s.message();
}

// The near/far choice: the same scene lit from 0.7 m (parallax across the table tens of degrees)
// and from 3 km (parallax far below the tracker's 0.3 degrees): a spot model, then directional,
// each saying why.
TEST(ChainBuild, AFarLightIsDirectionalANearOneASpotAndTheBuildSaysWhy) {
  Rig rig;
  rig.camera = TestCamera();
  RigTable table;
  table.plane = TablePlane(), table.cam_from_table = CamFromTable();
  rig.table = table;
  const FrameLoader grey = [](const LightLogEntry& e, Frame* f) {
    f->width = kW, f->height = kH, f->channels = 1, f->bit_depth = 16;
    f->pixels.assign(size_t(kW) * kH, 20000);
    return Status::Ok();
  };
  for (const double distance_m : {0.7, 3000.0}) {
    LightLog log;
    std::mt19937_64 rng(5);
    std::uniform_real_distribution<double> u(0, 1);
    for (int i = 0; i < 40; ++i) {
      const double el = (35 + 45 * u(rng)) * kDeg, az = 2 * M_PI * u(rng);
      const Eigen::Vector3d dir_table(std::cos(el) * std::cos(az), std::cos(el) * std::sin(az),
                                      std::sin(el));
      LightLogEntry e;
      e.frame = "f" + std::to_string(i), e.accepted = true, e.dir_std_deg = 0.3;
      e.position_in_cam = CamFromTable() * (distance_m * dir_table);
      e.dir_in_cam = CamFromTable().linear() * dir_table;
      log.frames.push_back(e);
    }
    ChainBuildOptions o;
    o.fit.lmax = 2;
    ChainBuildResult r;
    const Status s = BuildChainDataset(rig, log, grey, {}, o, &r);
    ASSERT_TRUE(s.ok()) << s.message();
    const bool far = distance_m > 100;
    EXPECT_EQ(r.model, far ? BuildLightModel::kDirectional : BuildLightModel::kSpot) << distance_m;
    EXPECT_NE(r.model_reason.find(far ? "is within" : "exceeds"), std::string::npos)
        << r.model_reason;
  }
}

}  // namespace
}  // namespace pif
