// The Tracker on frames of the synthetic camera (noise, blur, saturation, distortion, environment
// reflections on), against the capture's ground truth; and the degenerate frames.
#include <gtest/gtest.h>

#include <cmath>
#include <optional>

#include "synth/synthetic_source.h"
#include "tracker/light_solver.h"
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
  const double k = 480.0 / s.camera.width_px;
  s.camera.width_px = 480, s.camera.height_px = 360;
  s.camera.fx_px *= k, s.camera.fy_px *= k, s.camera.cx_px = 239.5, s.camera.cy_px = 179.5;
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
  s.camera = t.camera;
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
  for (const SphereTrack& s : f.spheres) EXPECT_EQ(s.status, SphereStatus::kOccluded);
}

TEST(Tracker, DarkFrameHasNoHighlight) {
  Scene scene = TestScene();
  const SyntheticCapture cap(scene, 1, 3);
  Tracker tracker(SetupOf(cap.Truth()), OptionsOf(scene));
  Frame dark = cap.RenderFrame(0);
  std::fill(dark.pixels.begin(), dark.pixels.end(), uint16_t(scene.sensor.black_level_dn + 3));
  const FrameTrack f = tracker.Track(dark);
  EXPECT_FALSE(f.accepted);
  EXPECT_EQ(f.reason, "too dark: nothing above black on any sphere (open the exposure)");
  for (const SphereTrack& s : f.spheres) EXPECT_EQ(s.status, SphereStatus::kDark);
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

// Analytic frames: three spheres, a point light's saturated highlight and a dim lamp reflection
// (a far light, so it agrees on every sphere) drawn as Gaussian blobs on a dark disc.
class AnalyticRig {
 public:
  AnalyticRig() {
    setup_.camera.width_px = 480, setup_.camera.height_px = 360;
    setup_.camera.fx_px = setup_.camera.fy_px = 420;
    setup_.camera.cx_px = 239.5, setup_.camera.cy_px = 179.5;
    const Eigen::Vector3d at[3] = {{-0.15, -0.05, 0.6}, {0.15, -0.05, 0.6}, {0.0, 0.1, 0.55}};
    for (int i = 0; i < 3; ++i) setup_.spheres.push_back({"s" + std::to_string(i), {at[i], 0.03}});
  }
  const TrackerSetup& setup() const { return setup_; }

  // The image with the light at `light_in_cam`; the highlight on sphere `hidden` is left out.
  std::vector<float> Image(const Eigen::Vector3d& light_in_cam, int hidden = -1) const {
    const Camera& c = setup_.camera;
    std::vector<float> img(c.width_px * c.height_px, 0.f);
    const ViewModel vm{false, c.fx_px, c.fy_px};
    for (size_t i = 0; i < setup_.spheres.size(); ++i) {
      const MirrorSphere& s = setup_.spheres[i].sphere;
      const Eigen::Vector2d ctr = ProjectToPixel(c, s.center_in_cam);
      const double r = c.fx_px * s.radius / s.center_in_cam.z();
      auto blob = [&](const Eigen::Vector3d& l, bool far, double amp, double sigma) {
        const std::optional<Eigen::Vector2d> xy = PredictHighlight(s, vm, l, far);
        if (!xy) return;
        const Eigen::Vector2d px = ProjectToPixel(c, Eigen::Vector3d(xy->x(), xy->y(), 1));
        for (int y = 0; y < c.height_px; ++y)
          for (int x = 0; x < c.width_px; ++x) {
            const double d2 = (Eigen::Vector2d(x, y) - px).squaredNorm();
            if (d2 < 100)
              img[y * c.width_px + x] +=
                  static_cast<float>(amp * std::exp(-d2 / (2 * sigma * sigma)));
          }
      };
      for (int y = 0; y < c.height_px; ++y)
        for (int x = 0; x < c.width_px; ++x)
          if ((Eigen::Vector2d(x, y) - ctr).norm() < r) img[y * c.width_px + x] += 0.02f;
      blob(kLampDir, true, 0.12, 1.2);
      if (static_cast<int>(i) != hidden && hidden != kAllHidden)
        blob(light_in_cam, false, 3.0, 1.5);
    }
    for (float& v : img) v = std::min(v, 1.0f);
    return img;
  }

  static constexpr int kAllHidden = -2;
  inline static const Eigen::Vector3d kLampDir = Eigen::Vector3d(0.5, -0.6, -0.6).normalized();

 private:
  TrackerSetup setup_;
};

TEST(Tracker, ALampSeenOnEverySphereDoesNotBeatTheHighlightOnTwo) {
  // One sphere's highlight is hidden (a hand's shadow): the lamp's reflection then agrees on three
  // spheres, the real highlight on two; the real one is ten times as strong and must win.
  // A first frame: no prediction from earlier frames helps.
  const AnalyticRig rig;
  Tracker tracker(rig.setup(), TrackerOptions{});
  const Eigen::Vector3d light(-0.3, -0.4, 0.1);
  const FrameTrack lamp_only =
      tracker.Track(rig.Image(light, AnalyticRig::kAllHidden).data(), 480, 360, 0);
  ASSERT_TRUE(lamp_only.accepted) << "the lamp alone is a consistent light: " << lamp_only.reason;
  tracker.Reset();
  const FrameTrack f = tracker.Track(rig.Image(light, 2).data(), 480, 360, 0);
  ASSERT_TRUE(f.accepted) << f.reason;
  EXPECT_TRUE(f.spheres[0].used && f.spheres[1].used);
  EXPECT_FALSE(f.spheres[2].used);
  EXPECT_LT(AngleDeg(f.light.dir_in_cam, light - f.light.reference_in_cam), 1.0);
}

TEST(Tracker, AWrongPredictionDoesNotLockTheTrackerOntoTheLamp) {
  // The light jumps far between frames (a fast sweep): the prediction windows then miss it, and
  // the tracker must find it again on the whole discs instead of following the lamp.
  const AnalyticRig rig;
  Tracker tracker(rig.setup(), TrackerOptions{});
  const Eigen::Vector3d a(-0.3, -0.4, 0.1), b(0.35, -0.45, 0.15);
  for (int k = 0; k < 3; ++k) ASSERT_TRUE(tracker.Track(rig.Image(a).data(), 480, 360, k).accepted);
  for (int k = 3; k < 6; ++k) {
    const FrameTrack f = tracker.Track(rig.Image(b).data(), 480, 360, k);
    ASSERT_TRUE(f.accepted) << f.reason;
    EXPECT_LT(AngleDeg(f.light.dir_in_cam, b - f.light.reference_in_cam), 1.0) << k;
  }
}

TEST(Tracker, StillsAreJudgedEachOnItsOwn) {
  // Stills mode carries nothing from one image to the next: any order gives the same result.
  Scene scene = TestScene();
  const SyntheticCapture cap(scene, 6, 11);
  TrackerOptions o = OptionsOf(scene);
  o.mode = TrackMode::kStills;
  Tracker in_order(SetupOf(cap.Truth()), o), shuffled(SetupOf(cap.Truth()), o);
  std::vector<Frame> frames;
  for (int i = 0; i < cap.frames(); ++i) frames.push_back(cap.RenderFrame(i));
  std::vector<FrameTrack> a(frames.size()), b(frames.size());
  for (size_t i = 0; i < frames.size(); ++i) a[i] = in_order.Track(frames[i]);
  const int order[6] = {4, 1, 5, 0, 3, 2};
  for (int i : order) b[i] = shuffled.Track(frames[i]);
  int accepted = 0;
  for (size_t i = 0; i < frames.size(); ++i) {
    ASSERT_EQ(a[i].accepted, b[i].accepted) << "frame " << i;
    accepted += a[i].accepted;
    if (a[i].light.ok) {
      EXPECT_EQ(a[i].light.dir_in_cam, b[i].light.dir_in_cam) << "frame " << i;
    }
  }
  EXPECT_GE(accepted, 5);
}

TEST(Tracker, StillsDoNotRejectALoneSpheresJump) {
  // Two images whose lights are far apart, seen by one sphere: a sequence rejects the second as a
  // jump from the previous frame, stills take each image as it comes.
  Scene scene = TestScene();
  scene.nuisances.hand = false;
  const SyntheticCapture cap(scene, 1, 5);
  TrackerSetup one = SetupOf(cap.Truth());
  one.spheres.resize(1);
  TrackerOptions seq_options = OptionsOf(scene);
  seq_options.max_dir_std_deg = 10;  // one ~25 px sphere: a direction good to a few degrees
  TrackerOptions stills_options = seq_options;
  stills_options.mode = TrackMode::kStills;
  // A second capture of the same rig (another seed: another path of the light) whose first light,
  // seen from the sphere, is far from this one's.
  const Eigen::Vector3d at = one.spheres[0].sphere.center_in_cam;
  const Eigen::Vector3d first = cap.FrameTruthOf(0).light_in_cam - at;
  std::optional<Frame> far;
  for (uint64_t seed = 6; seed < 40 && !far; ++seed) {
    const SyntheticCapture other(scene, 1, seed);
    ASSERT_EQ(other.Truth().spheres[0].center_in_cam, at);  // the same rig
    if (AngleDeg(other.FrameTruthOf(0).light_in_cam - at, first) > seq_options.max_jump_deg + 10)
      far = other.RenderFrame(0);
  }
  ASSERT_TRUE(far.has_value()) << "no seed put the light far enough away";
  far->index = 1;  // the next frame of the sequence
  const std::vector<Frame> frames = {cap.RenderFrame(0), *far};
  const int a = 0, b = 1;
  Tracker sequence(one, seq_options), stills(one, stills_options);
  const FrameTrack start = sequence.Track(frames[a]);
  ASSERT_TRUE(start.accepted) << start.reason;
  const FrameTrack jumped = sequence.Track(frames[b]);
  EXPECT_FALSE(jumped.accepted);
  EXPECT_EQ(jumped.reason, "one sphere and a jump from the previous frames");
  ASSERT_TRUE(stills.Track(frames[a]).accepted);
  EXPECT_TRUE(stills.Track(frames[b]).accepted);
  EXPECT_EQ(std::string(TrackModeName(TrackMode::kStills)), "stills");
}

}  // namespace
}  // namespace pif
