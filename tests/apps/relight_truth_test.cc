// Every light type of `pif relight` against the synthetic rig's truth. A dataset is fitted from the
// renderer's true plenoptic function (RenderDirectional at 160 directions over the hemisphere, the
// build's own accumulator), then relit with a point light, a spotlight, a slide projector and an
// environment, and compared with what the renderer gives for the same light: the ray-traced point
// and spot renders, the point render times the slide's value at each true surface point, and the
// sum of directional renders over the environment map's own cells. Scored as 8-bit sRGB PSNR of
// value / white (the truth's 99th percentile) with no gain fitted: the units must agree too.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "apps/pipeline_eval.h"
#include "capture/dataset_geometry.h"
#include "capture/dataset_relight.h"
#include "capture/near_light_sh.h"
#include "pif/sh.h"
#include "pif/util/median.h"
#include "synth/renderer.h"
#include "synth/synthetic_source.h"

namespace pif {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr int kDirections = 160;  // fitted directions over the hemisphere (>= 10 deg elevation)
// How far under the model's own limit for one light (ModelLimitDb) a local light may score: the
// near light's per-pixel directions sample the model where no held-out directional light does.
constexpr double kMarginDb = 2.0;
// The least-squares gain between relit and true images: 1 when the units agree (a light of colour
// 1 at 1 m against unit irradiance); the model's own error moves it by about 2 %.
constexpr double kGainTol = 0.05;

Scene SmallScene(bool spot_cone) {
  Scene s = DefaultScene();
  s.camera.width_px = 160, s.camera.height_px = 120;
  s.camera.fx_px /= 4, s.camera.fy_px /= 4;
  s.camera.cx_px = (s.camera.cx_px + 0.5) / 4 - 0.5,
  s.camera.cy_px = (s.camera.cy_px + 0.5) / 4 - 0.5;
  s.nuisances.ambient = s.nuisances.environment = s.nuisances.emitter_visible = false;
  s.nuisances.motion_blur = s.nuisances.hand = false;
  s.nuisances.spot_cone = spot_cone;
  s.light.cone_inner_deg = 20, s.light.cone_outer_deg = 30;
  return s;
}

std::vector<Eigen::Vector3d> HemisphereDirs(int n) {  // Fibonacci, elevation >= 10 deg
  std::vector<Eigen::Vector3d> d;
  const double z_min = std::sin(10 * kPi / 180), golden = kPi * (3 - std::sqrt(5.0));
  for (int i = 0; i < n; ++i) {
    const double z = z_min + (1 - z_min) * (i + 0.5) / n, r = std::sqrt(1 - z * z);
    d.emplace_back(r * std::cos(golden * i), r * std::sin(golden * i), z);
  }
  return d;
}

// The dataset fitted from true directional renders, with the truth's rig and depth map.
struct TruthDataset {
  PifDataset dataset;
  ShMaps maps;
};

TruthDataset FitTruth(const SyntheticCapture& capture) {
  const Rig rig = TruthRigOf(capture);
  const std::vector<Eigen::Vector3d> dirs = HemisphereDirs(kDirections);
  std::vector<BuildFrameLight> lights;
  for (const Eigen::Vector3d& d : dirs) {
    BuildFrameLight l;
    l.dir_in_cam = rig.table->cam_from_table.linear() * d;
    lights.push_back(l);
  }
  NearLightShOptions fit;
  fit.model = BuildLightModel::kDirectional;
  NearLightShAccumulator acc(rig.camera, rig.table->plane, rig.table->cam_from_table, {}, 3, lights,
                             fit);
  for (size_t i = 0; i < dirs.size(); ++i) {
    LinearFrame f;
    f.radiance = capture.RenderDirectional(dirs[i]);
    f.clipped.assign(f.radiance.plane_size(), 0);
    acc.Add(static_cast<int>(i), f, nullptr);
  }
  TruthDataset t;
  NearLightShReport report;
  t.maps = acc.Solve(&t.dataset.mask, &report);
  t.dataset.header.width = t.maps.width(), t.dataset.header.height = t.maps.height();
  t.dataset.header.channels = 3, t.dataset.header.lmax = t.maps.lmax;
  t.dataset.header.light_frame = PifLightFrame::kTable;
  nlohmann::ordered_json meta;
  meta["rig"] = RigMetadata(rig);
  meta["reference_distance_m"] = 1.0;  // unit irradiance of RenderDirectional
  t.dataset.metadata_json = meta.dump();
  const PlanarImage& depth = capture.renderer().depth();
  t.dataset.depth_m.assign(depth.data().begin(), depth.data().end());
  return t;
}

// 8-bit sRGB PSNR of `relit` against `truth` over the fitted pixels, both divided by the
// truth's 99th-percentile white.
double Psnr(const PlanarImage& relit, const PlanarImage& truth, const std::vector<uint8_t>& mask,
            bool check_units = true) {
  std::vector<float> v(truth.data());
  std::sort(v.begin(), v.end());
  const double white = std::max(1e-12f, v[static_cast<size_t>(0.99 * (v.size() - 1))]);
  auto code = [white](double x) {
    x = std::clamp(x / white, 0.0, 1.0);
    return 255.0 * (x <= 0.0031308 ? 12.92 * x : 1.055 * std::pow(x, 1 / 2.4) - 0.055);
  };
  double se = 0, tr = 0, rr = 0;
  size_t n = 0;
  for (size_t i = 0; i < truth.data().size(); ++i)
    tr += truth.data()[i] * relit.data()[i], rr += relit.data()[i] * relit.data()[i];
  if (check_units)
    EXPECT_NEAR(tr / rr, 1.0, kGainTol) << "the units of the relit image and the truth differ";
  for (int c = 0; c < 3; ++c)
    for (size_t i = 0; i < truth.plane_size(); ++i) {
      if (!mask.empty() && !mask[i]) continue;
      const double d = code(relit.plane(c)[i]) - code(truth.plane(c)[i]);
      se += d * d, ++n;
    }
  return 10 * std::log10(255.0 * 255.0 / std::max(1e-12, se / n));
}

PlanarImage Relit(const TruthDataset& t, const std::vector<LightSpec>& lights) {
  PlanarImage out;
  EXPECT_TRUE(RelightDataset(t.dataset, t.maps, lights, 2, &out).ok());
  return out;
}

LightSpec Local(LocalLightKind kind, const Eigen::Vector3d& pos, const Eigen::Vector3d& aim) {
  LightSpec l;
  l.kind = LightSpec::Kind::kLocal;
  l.local.kind = kind, l.local.position_m = pos, l.local.axis = aim.normalized();
  return l;
}

PlanarImage RenderPoint(const SyntheticCapture& c, const Eigen::Vector3d& pos,
                        const Eigen::Vector3d& aim) {
  Lighting lighting;
  lighting.samples.push_back(LightState{pos, aim.normalized()});
  return c.renderer().Render(lighting);
}

class RelightTruth : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    point_capture_ = new SyntheticCapture(SmallScene(false), 4, 3);
    spot_capture_ = new SyntheticCapture(SmallScene(true), 4, 3);
    truth_ = new TruthDataset(FitTruth(*point_capture_));
  }
  static void TearDownTestSuite() { delete point_capture_, delete spot_capture_, delete truth_; }
  static SyntheticCapture* point_capture_;
  static SyntheticCapture* spot_capture_;
  static TruthDataset* truth_;
  const Eigen::Vector3d light_{0.25, -0.3, 0.45};  // table frame, metres: 0.6 m away, low
  const Eigen::Vector3d aim_ = -light_;            // at the table's origin
};
SyntheticCapture* RelightTruth::point_capture_ = nullptr;
SyntheticCapture* RelightTruth::spot_capture_ = nullptr;
TruthDataset* RelightTruth::truth_ = nullptr;

// What the model itself reaches for one light: the directional relight at the light's direction
// from the table's origin against RenderDirectional there (shadow edges and highlights at lmax 4).
double ModelLimitDb(const TruthDataset& t, const SyntheticCapture& c, const Eigen::Vector3d& dir) {
  LightSpec l;
  l.directional.dir_in_light = dir;
  return Psnr(Relit(t, {l}), c.RenderDirectional(dir), t.dataset.mask);
}

TEST_F(RelightTruth, APointLightMatchesTheRayTracedRender) {
  const PlanarImage truth = RenderPoint(*point_capture_, light_, aim_);
  const double depth_db = Psnr(Relit(*truth_, {Local(LocalLightKind::kPoint, light_, aim_)}), truth,
                               truth_->dataset.mask);
  TruthDataset plane = *truth_;
  plane.dataset.depth_m.clear();  // every pixel on the rig's spheres or the table plane
  const double plane_db = Psnr(Relit(plane, {Local(LocalLightKind::kPoint, light_, aim_)}), truth,
                               truth_->dataset.mask);
  // The far-light model of today's directional relight: one direction and 1/r^2 from the centre.
  LightSpec far;
  far.directional.dir_in_light = light_.normalized();
  far.directional.rgb = Eigen::Vector3d::Constant(1 / light_.squaredNorm());
  const double far_db = Psnr(Relit(*truth_, {far}), truth, truth_->dataset.mask);
  const double limit_db = ModelLimitDb(*truth_, *point_capture_, light_.normalized());
  std::printf(
      "point light: depth %.2f dB, rig surface %.2f dB, one far direction %.2f dB; "
      "the model's directional limit %.2f dB\n",
      depth_db, plane_db, far_db, limit_db);
  EXPECT_GT(depth_db, limit_db - kMarginDb);  // the near light costs nothing beyond the model
  EXPECT_GT(depth_db, far_db + 6.0);          // the per-pixel light is what a near light needs
  EXPECT_GT(plane_db, far_db + 6.0);          // and the rig's surface alone already gives it
}

TEST_F(RelightTruth, ASpotlightMatchesTheRayTracedRender) {
  const PlanarImage truth = RenderPoint(*spot_capture_, light_, aim_);
  LightSpec spot = Local(LocalLightKind::kSpot, light_, aim_);
  spot.local.cone_inner_deg = 20, spot.local.cone_outer_deg = 30;
  const double db = Psnr(Relit(*truth_, {spot}), truth, truth_->dataset.mask);
  const double limit_db = ModelLimitDb(*truth_, *spot_capture_, light_.normalized());
  std::printf("spotlight: %.2f dB (the model's directional limit %.2f dB)\n", db, limit_db);
  EXPECT_GT(db, limit_db - kMarginDb);
}

TEST_F(RelightTruth, AProjectorMatchesThePointRenderTimesItsSlide) {
  auto slide = std::make_shared<PlanarImage>(8, 6, 3, 0.2f);
  for (int y = 0; y < 6; ++y)
    for (int x = 0; x < 8; ++x)
      if ((x + y) % 2 == 0) slide->at(x, y, 0) = slide->at(x, y, 1) = slide->at(x, y, 2) = 1.0f;
  LightSpec proj = Local(LocalLightKind::kProjector, light_, aim_);
  proj.slide = slide, proj.local.slide = slide.get(), proj.local.fov_x_deg = 40;
  PlanarImage truth = RenderPoint(*point_capture_, light_, aim_);
  const PlanarImage& depth = point_capture_->renderer().depth();
  for (int y = 0; y < truth.height(); ++y)
    for (int x = 0; x < truth.width(); ++x) {
      const Ray ray = point_capture_->renderer().PixelRay(Eigen::Vector2d(x, y));
      const SurfaceHit hit = point_capture_->renderer().Intersect(ray, 1e-6, 1e3, HandState());
      const Eigen::Vector3d e = hit.valid && depth.at(x, y, 0) > 0
                                    ? LocalEmission(proj.local, (hit.p - light_).normalized())
                                    : Eigen::Vector3d::Zero();
      for (int c = 0; c < 3; ++c) truth.at(x, y, c) *= static_cast<float>(e[c]);
    }
  const double db = Psnr(Relit(*truth_, {proj}), truth, truth_->dataset.mask);
  const double limit_db = ModelLimitDb(*truth_, *point_capture_, light_.normalized());
  std::printf("projector: %.2f dB (the model's directional limit %.2f dB)\n", db, limit_db);
  EXPECT_GT(db, limit_db - kMarginDb);
}

TEST_F(RelightTruth, AnEnvironmentIsTheSumOfItsDirectionalLights) {
  const int w = 16, h = 8;  // cells of 22.5 deg; the upper 4 rows light the scene
  auto env = std::make_shared<PlanarImage>(w, h, 3, 0.0f);
  PlanarImage truth(160, 120, 3, 0.0f);
  for (int row = 0; row < h / 2; ++row)
    for (int col = 0; col < w; ++col) {
      const double theta = (row + 0.5) * kPi / h, phi = (col + 0.5) * 2 * kPi / w;
      const Eigen::Vector3d radiance(0.5 + 0.5 * std::cos(phi), 0.6, 0.4 + 0.1 * row);
      for (int c = 0; c < 3; ++c) env->at(col, row, c) = static_cast<float>(radiance[c]);
      const double d_omega = std::sin(theta) * (kPi / h) * (2 * kPi / w);
      const PlanarImage one = point_capture_->RenderDirectional(ShDirection(theta, phi));
      for (int c = 0; c < 3; ++c)
        for (size_t i = 0; i < one.plane_size(); ++i)
          truth.plane(c)[i] += static_cast<float>(radiance[c] * d_omega * one.plane(c)[i]);
    }
  LightSpec sky;
  sky.kind = LightSpec::Kind::kEnvironment;
  sky.environment = env;
  const double db = Psnr(Relit(*truth_, {sky}), truth, truth_->dataset.mask);
  std::printf("environment: %.2f dB\n", db);
  EXPECT_GT(db, 33.0 - kMarginDb);
}

// Heights over the table of the points a model gives, against the truth's (depth map) points.
struct HeightErrors {
  double table_mm = 0, objects_mm = 0;  // median |error| where the truth is the table / above it
};
HeightErrors HeightErrorsOf(const TruthDataset& with_depth, const TruthDataset& t,
                            PixelPointSource model) {
  PixelPoints truth, est;
  EXPECT_TRUE(
      DatasetPixelPoints(with_depth.dataset, &truth, nullptr, PixelPointSource::kDepthMap).ok());
  EXPECT_TRUE(DatasetPixelPoints(t.dataset, &est, nullptr, model, &t.maps).ok());
  std::vector<double> table, objects;
  for (size_t i = 0; i < truth.valid.size(); ++i) {
    if (!truth.valid[i] || !est.valid[i]) continue;
    const double err_mm = 1e3 * std::fabs(est.z_m[i] - truth.z_m[i]);
    (truth.z_m[i] < 0.002 ? table : objects).push_back(err_mm);
  }
  return {Median(table), Median(objects)};
}

TEST_F(RelightTruth, AHeightFieldFromTheNormalsRaisesTheObjects) {
  TruthDataset bare = *truth_;  // a rig that knows only the table: no spheres, no depth map
  bare.dataset.depth_m.clear();
  Rig rig = TruthRigOf(*point_capture_);
  rig.spheres.clear();
  nlohmann::ordered_json meta = nlohmann::ordered_json::parse(bare.dataset.metadata_json);
  meta["rig"] = RigMetadata(rig);
  bare.dataset.metadata_json = meta.dump();
  const HeightErrors plane = HeightErrorsOf(*truth_, bare, PixelPointSource::kRigSurface);
  const HeightErrors field = HeightErrorsOf(*truth_, bare, PixelPointSource::kHeightField);
  const PlanarImage truth = RenderPoint(*point_capture_, light_, aim_);
  const LightSpec point = Local(LocalLightKind::kPoint, light_, aim_);
  PlanarImage relit;
  ASSERT_TRUE(RelightDataset(bare.dataset, bare.maps, {point}, 2, &relit, nullptr,
                             PixelPointSource::kHeightField)
                  .ok());
  // Not unit-checked: the field lifts some of the table towards the light (brighter by ~6 %).
  const double field_db = Psnr(relit, truth, truth_->dataset.mask, false);
  const double plane_db = Psnr(Relit(bare, {point}), truth, truth_->dataset.mask);
  std::printf(
      "height over the table, median |error|: plane %.1f mm on objects (%.1f on the "
      "table), height field %.1f mm (%.1f); point light %.2f dB plane, %.2f dB field\n",
      plane.objects_mm, plane.table_mm, field.objects_mm, field.table_mm, plane_db, field_db);
  EXPECT_LT(field.objects_mm, plane.objects_mm);
  EXPECT_GT(field_db, plane_db - kMarginDb);
}

TEST_F(RelightTruth, LightsAddUpAndADatasetWithoutARigRefusesLocalLights) {
  const LightSpec point = Local(LocalLightKind::kPoint, light_, aim_);
  LightSpec dir;
  dir.directional.dir_in_light = Eigen::Vector3d(0.2, 0.1, 1).normalized();
  const PlanarImage a = Relit(*truth_, {point}), b = Relit(*truth_, {dir});
  const PlanarImage both = Relit(*truth_, {point, dir});
  double worst = 0;
  for (size_t i = 0; i < both.data().size(); ++i)  // where neither was clamped at 0
    if (a.data()[i] > 0 && b.data()[i] > 0)
      worst = std::max(worst, std::fabs(double{both.data()[i]} - a.data()[i] - b.data()[i]) /
                                  (double{a.data()[i]} + b.data()[i]));
  EXPECT_LT(worst, 1e-5);
  TruthDataset bare = *truth_;
  bare.dataset.metadata_json = "{}";
  PlanarImage out;
  const Status s = RelightDataset(bare.dataset, bare.maps, {point}, 1, &out);
  EXPECT_EQ(s.code(), StatusCode::kInvalidInput);
  EXPECT_NE(s.message().find("no camera or table"), std::string::npos) << s.message();
  EXPECT_TRUE(RelightDataset(bare.dataset, bare.maps, {dir}, 1, &out).ok());
}

}  // namespace
}  // namespace pif
