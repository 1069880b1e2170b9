// The Tracker on frames of the synthetic camera (noise, blur, saturation, distortion, environment
// reflections on), against the capture's ground truth; and the degenerate frames.
#include <gtest/gtest.h>

#include <cmath>

#include "synth/synthetic_source.h"
#include "tracker/tracker.h"

namespace pif {
namespace {

constexpr double kDeg = M_PI / 180.0;

double AngleDeg(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::atan2(a.cross(b).norm(), a.dot(b)) / kDeg;
}

// A 480x360 tabletop with three glossy black spheres (the default's objects otherwise).
Scene TestScene() {
  Scene s = DefaultScene();
  const double k = 480.0 / s.camera.width;
  s.camera.width = 480, s.camera.height = 360;
  s.camera.fx *= k, s.camera.fy *= k, s.camera.cx = 239.5, s.camera.cy = 179.5;
  std::vector<SphereObject> keep;
  const Eigen::Vector3d at[3] = {{-0.16, 0.08, 0.03}, {0.16, 0.08, 0.03}, {0.0, -0.12, 0.03}};
  for (int i = 0; i < 3; ++i) {
    SphereObject o;
    o.name = "gb" + std::to_string(i);
    o.kind = SphereKind::kGlossyBlack;
    o.center_in_table = at[i];
    o.radius = 0.03;
    o.material = MaterialOfKind(o.kind);
    keep.push_back(o);
  }
  s.spheres = keep;
  s.boxes.clear();
  s.reliefs.clear();
  return s;
}

TrackerSetup SetupOf(const SceneTruth& t) {
  TrackerSetup s;
  const CameraModel& m = t.camera;
  s.camera.width_px = m.width, s.camera.height_px = m.height;
  s.camera.fx_px = m.fx, s.camera.fy_px = m.fy, s.camera.cx_px = m.cx, s.camera.cy_px = m.cy;
  s.camera.distortion = {m.k1, m.k2, m.p1, m.p2, m.k3};
  for (const SphereTruth& st : t.spheres)
    s.spheres.push_back({st.name, {st.center_in_cam, st.radius}});
  return s;
}

TrackerOptions OptionsOf(const Scene& scene) {
  TrackerOptions o;
  o.black_level = scene.sensor.black_level_dn / ((1 << scene.sensor.bit_depth) - 1.0);
  return o;
}

TEST(Tracker, TracksSyntheticFramesAgainstTruth) {
  constexpr double kMedianTolDeg = 0.6;  // a 480x360 rig (spheres ~25 px): ~0.1 px highlights
  constexpr double kWrongDeg = 3.0;      // the "wrong direction" threshold
  Scene scene = TestScene();
  scene.nuisances.hand = false;
  const SyntheticCapture cap(scene, 8, 5);
  Tracker tracker(SetupOf(cap.Truth()), OptionsOf(scene));
  std::vector<double> errs;
  for (int i = 0; i < cap.frames(); ++i) {
    const FrameTrack f = tracker.Track(cap.RenderFrame(i));
    const FrameTruth t = cap.FrameTruthOf(i);
    if (!f.accepted) continue;
    const double e = AngleDeg(f.light.dir_in_cam, t.light_in_cam - f.light.reference_in_cam);
    EXPECT_LT(e, kWrongDeg) << "frame " << i;
    errs.push_back(e);
    EXPECT_GT(f.light.dir_std_deg, 0);
  }
  ASSERT_GE(errs.size(), 6u);
  std::sort(errs.begin(), errs.end());
  EXPECT_LT(errs[errs.size() / 2], kMedianTolDeg);
}

TEST(Tracker, AllSpheresOccludedIsRejectedWithAReason) {
  Scene scene = TestScene();
  const SyntheticCapture cap(scene, 3, 2);
  Tracker tracker(SetupOf(cap.Truth()), OptionsOf(scene));
  const Frame good = cap.RenderFrame(0);
  ASSERT_TRUE(tracker.Track(good).accepted);
  // The next frame: every sphere covered by something bright and flat (a hand, a sleeve).
  Frame covered = cap.RenderFrame(1);
  for (int i = 0; i < 3; ++i) {
    const Eigen::Vector2d c = tracker.disc_center_px(i);
    const double r = tracker.disc_radius_px(i) + 2;
    for (int y = 0; y < covered.height; ++y)
      for (int x = 0; x < covered.width; ++x)
        if (std::hypot(x - c.x(), y - c.y()) < r)
          for (int ch = 0; ch < covered.channels; ++ch)
            covered.pixels[ch * covered.plane_size() + y * covered.width + x] = 2000;
  }
  const FrameTrack f = tracker.Track(covered);
  EXPECT_FALSE(f.accepted);
  EXPECT_EQ(f.reason, "all spheres occluded");
  for (const SphereTrack& s : f.spheres) EXPECT_EQ(s.status, "occluded");
}

TEST(Tracker, DarkFrameHasNoHighlight) {
  Scene scene = TestScene();
  const SyntheticCapture cap(scene, 1, 3);
  Tracker tracker(SetupOf(cap.Truth()), OptionsOf(scene));
  Frame dark = cap.RenderFrame(0);
  std::fill(dark.pixels.begin(), dark.pixels.end(), uint16_t(scene.sensor.black_level_dn + 3));
  const FrameTrack f = tracker.Track(dark);
  EXPECT_FALSE(f.accepted);
  EXPECT_EQ(f.reason, "no highlight on any sphere");
}

TEST(Tracker, SpuriousBlobOnOneSphereIsNotUsed) {
  Scene scene = TestScene();
  scene.nuisances.hand = false;
  const SyntheticCapture cap(scene, 1, 4);
  Tracker tracker(SetupOf(cap.Truth()), OptionsOf(scene));
  Frame f0 = cap.RenderFrame(0);
  // Paint a brighter, compact fake highlight on sphere 0, away from the real one.
  const FrameTruth t = cap.FrameTruthOf(0);
  const Eigen::Vector2d real = t.spheres[0].highlight_px;
  const Eigen::Vector2d c = tracker.disc_center_px(0);
  const Eigen::Vector2d fake = c + 0.6 * tracker.disc_radius_px(0) * (c - real).normalized();
  for (int dy = -1; dy <= 1; ++dy)
    for (int dx = -1; dx <= 1; ++dx)
      for (int ch = 0; ch < f0.channels; ++ch)
        f0.pixels[ch * f0.plane_size() + (int(fake.y()) + dy) * f0.width + int(fake.x()) + dx] =
            static_cast<uint16_t>(f0.max_value());
  const FrameTrack f = tracker.Track(f0);
  ASSERT_TRUE(f.accepted) << f.reason;
  EXPECT_LT((f.spheres[0].highlight_px - real).norm(), 2.0);
  EXPECT_LT(AngleDeg(f.light.dir_in_cam, t.light_in_cam - f.light.reference_in_cam), 3.0);
}

}  // namespace
}  // namespace pif
