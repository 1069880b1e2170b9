// The spot's aim from the table's brightness against an analytic scene: a textured Lambertian
// table seen straight down, lit by a spot at known positions whose axis is off the table centre by
// a few degrees (a hand-held aim). The estimator sees only the frames and the light positions.
#include "capture/spot_aim.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

namespace pif {
namespace {

constexpr int kW = 96, kH = 72;
constexpr double kTableZ = 0.6;             // metres below the camera
constexpr double kInner = 25, kOuter = 45;  // the spot's true cone, degrees
constexpr double kDeg = M_PI / 180;
constexpr double kNoise = 2e-4;      // linear units: ~0.5% of a lit table block
constexpr double kAimJitterDeg = 6;  // σ of the hand's aim error per axis
// Tolerances: thumbnails of 2x2 px blocks see the cone's edge to a fraction of a block (a block
// is about 0.4 deg of a light's view at 0.6 m); measured 0.10 deg (0.17 with the cone fitted) and
// the cone to 0.16 deg, so these leave 2-3x for another seed or a change of solver.
constexpr double kAimTolDeg = 0.3;
constexpr double kConeTolDeg = 0.5;

Rig TestRig() {
  Rig rig;
  rig.camera.width_px = kW, rig.camera.height_px = kH;
  rig.camera.fx_px = rig.camera.fy_px = 90, rig.camera.cx_px = 47.5, rig.camera.cy_px = 35.5;
  RigTable t;
  t.plane = Plane{Eigen::Vector3d(0, 0, -1), kTableZ};
  t.cam_from_table.linear() << 1, 0, 0, 0, -1, 0, 0, 0, -1;
  t.cam_from_table.translation() = Eigen::Vector3d(0, 0, kTableZ);
  rig.table = t;
  return rig;
}

struct TestLight {
  Eigen::Vector3d position_in_cam;
  Eigen::Vector3d aim_in_cam;
};

// Lights 0.5-0.8 m from the table centre at elevations 30-80 deg, aimed at the centre with a
// Gaussian error (seeded).
std::vector<TestLight> Lights(int n, uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0, 1);
  std::normal_distribution<double> g(0, kAimJitterDeg * kDeg);
  const Eigen::Vector3d centre(0, 0, kTableZ);
  std::vector<TestLight> lights;
  for (int i = 0; i < n; ++i) {
    const double el = (30 + 50 * u(rng)) * kDeg, az = 2 * M_PI * u(rng), r = 0.5 + 0.3 * u(rng);
    const Eigen::Vector3d p =
        centre + r * Eigen::Vector3d(std::cos(el) * std::cos(az), std::cos(el) * std::sin(az),
                                     -std::sin(el));
    const Eigen::Vector3d a = (centre - p).normalized();
    const Eigen::Vector3d e1 = a.unitOrthogonal(), e2 = a.cross(e1);
    lights.push_back({p, (a + g(rng) * e1 + g(rng) * e2).normalized()});
  }
  return lights;
}

// The table's albedo: 0.3-0.7 in 6x6 px patches (a texture the estimate must not read as cone).
double Albedo(int x, int y) {
  const uint32_t h = static_cast<uint32_t>((x / 6) * 73856093u ^ (y / 6) * 19349663u);
  return 0.3 + 0.4 * ((h * 2654435761u) >> 8) / double(1u << 24);
}

LinearFrame Render(const Camera& cam, const TestLight& l, std::mt19937_64* rng) {
  std::normal_distribution<float> noise(0, kNoise);
  LinearFrame f;
  f.radiance = PlanarImage(kW, kH, 1);
  f.clipped.assign(kW * kH, 0);
  for (int y = 0; y < kH; ++y)
    for (int x = 0; x < kW; ++x) {
      const ViewRay ray = PixelToRay(cam, {double(x), double(y)});
      const Eigen::Vector3d p = ray.dir_in_cam * (kTableZ / ray.dir_in_cam.z());
      const Eigen::Vector3d v = l.position_in_cam - p;
      const double cos_in = std::max(0.0, v.normalized().dot(Eigen::Vector3d(0, 0, -1)));
      const double t = std::clamp(((-v.normalized()).dot(l.aim_in_cam) - std::cos(kOuter * kDeg)) /
                                      (std::cos(kInner * kDeg) - std::cos(kOuter * kDeg)),
                                  0.0, 1.0);
      f.radiance.at(x, y, 0) = static_cast<float>(
          0.1 * Albedo(x, y) * t * t * (3 - 2 * t) * cos_in / v.squaredNorm() + noise(*rng));
    }
  return f;
}

double Median(std::vector<double> v) {
  std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
  return v[v.size() / 2];
}

// Runs the estimate; the median aim error and the median error of aiming at the table centre.
SpotAimReport Estimate(const SpotAimOptions& o, double* aim_err, double* centre_err) {
  const Rig rig = TestRig();
  const std::vector<TestLight> lights = Lights(60, 3);
  SpotAimEstimator est(rig, o);
  LightLog log;
  std::mt19937_64 rng(5);
  for (size_t i = 0; i < lights.size(); ++i) {
    LightLogEntry e;
    e.accepted = true, e.index = static_cast<int64_t>(i),
    e.position_in_cam = lights[i].position_in_cam;
    log.frames.push_back(e);
    est.Add(static_cast<int>(i), lights[i].position_in_cam, Render(rig.camera, lights[i], &rng),
            nullptr);
  }
  SpotAimReport report;
  EXPECT_TRUE(est.Estimate(&log, &report).ok());
  std::vector<double> err, centre;
  for (size_t i = 0; i < lights.size(); ++i) {
    EXPECT_TRUE(log.frames[i].aim_in_cam.has_value());
    err.push_back(
        std::acos(std::clamp(log.frames[i].aim_in_cam->dot(lights[i].aim_in_cam), -1.0, 1.0)) /
        kDeg);
    const Eigen::Vector3d to_centre =
        (Eigen::Vector3d(0, 0, kTableZ) - lights[i].position_in_cam).normalized();
    centre.push_back(std::acos(std::clamp(to_centre.dot(lights[i].aim_in_cam), -1.0, 1.0)) / kDeg);
  }
  *aim_err = Median(err), *centre_err = Median(centre);
  EXPECT_TRUE(log.spot_cone_deg.has_value());
  return report;
}

TEST(SpotAim, RecoversHandHeldAimsOnATexturedTable) {
  SpotAimOptions o;
  o.thumb_max_px = 48;
  double err = 0, centre = 0;
  const SpotAimReport r = Estimate(o, &err, &centre);
  EXPECT_EQ(r.frames, 60);
  EXPECT_LT(err, kAimTolDeg) << "aiming at the centre is off by " << centre << " deg";
  EXPECT_GT(centre, 4 * err);  // the estimate, not the start, is what is close
}

TEST(SpotAim, FitsTheConeFromAWrongStart) {
  SpotAimOptions o;
  o.thumb_max_px = 48;
  o.fit_cone = true;
  o.cone_inner_deg = 20, o.cone_outer_deg = 50;
  o.rounds = 4;
  double err = 0, centre = 0;
  const SpotAimReport r = Estimate(o, &err, &centre);
  EXPECT_NEAR(r.cone_inner_deg, kInner, kConeTolDeg);
  EXPECT_NEAR(r.cone_outer_deg, kOuter, kConeTolDeg);
  EXPECT_LT(err, kAimTolDeg);
}

TEST(SpotAim, RefusesBadInput) {
  Rig no_table = TestRig();
  no_table.table.reset();
  EXPECT_THROW(SpotAimEstimator(no_table, SpotAimOptions{}), std::invalid_argument);
  SpotAimOptions bad;
  bad.cone_inner_deg = 50, bad.cone_outer_deg = 40;
  EXPECT_THROW(SpotAimEstimator(TestRig(), bad), std::invalid_argument);
  SpotAimEstimator empty(TestRig(), SpotAimOptions{});
  LightLog log;
  SpotAimReport r;
  EXPECT_EQ(empty.Estimate(&log, &r).code(), StatusCode::kInvalidInput);
}

}  // namespace
}  // namespace pif
