// Tracking real photographs: the PSBox light probes (../shared/data/real-spheres-psbox, two dark
// mirror spheres under 12 lights, JPEG, saturated highlights with lens streaks, the figurine's
// reflection and a faint second dot on the sphere). Skipped when the shared data is absent (a
// user's clone has none). And the bad inputs of a folder of stills, on images made here.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "capture/frame_radiometry.h"
#include "capture/image_circle_detect.h"
#include "capture/photo_tracking.h"
#include "pif/image.h"
#include "pif/io/frame_file.h"
#include "pif/io/image_file.h"
#include "pif/srgb.h"

namespace pif {
namespace {

namespace fs = std::filesystem;

const fs::path kPsbox = fs::path(PIF_SHARED_DIR) / "data" / "real-spheres-psbox";

double AngleDeg(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::atan2(a.cross(b).norm(), a.dot(b)) * 180 / M_PI;
}

// The probe's circle from circle_data.txt (x, y 1-based with y up from the bottom row).
ImageCircle ProbeCircle(int probe, int height_px) {
  std::ifstream in(kPsbox / ("LightProbe-" + std::to_string(probe)) / "circle_data.txt");
  double x = 0, y = 0, r = 0;
  in >> x >> y >> r;
  return {{x - 1, height_px - y}, r};
}

// The toolbox's direction of image i (1-based) of a probe, converted to the camera frame
// (x right, y down, z forward).
Eigen::Vector3d ToolboxDirInCam(int probe, int i) {
  std::ifstream in(kPsbox / ("LightProbe-" + std::to_string(probe)) / "light_directions.txt");
  double v[3][12];
  for (auto& row : v)
    for (double& e : row) in >> e;
  return {v[0][i - 1], -v[1][i - 1], -v[2][i - 1]};
}

// Tracks images `which` of a probe with its circle; the camera-frame directions (zero: rejected).
std::vector<Eigen::Vector3d> TrackProbe(int probe, const std::vector<int>& which) {
  std::vector<std::string> files;
  for (int i : which) {
    char name[32];
    std::snprintf(name, sizeof name, "Image_%02d.JPG", i);
    files.push_back((kPsbox / ("LightProbe-" + std::to_string(probe)) / name).string());
  }
  TrackerImage first;
  EXPECT_TRUE(ReadTrackerImage(files[0], &first).ok());
  Tracker tracker(OrthographicSetup(first.width, first.height, {ProbeCircle(probe, first.height)}),
                  PhotoTrackerOptions(TrackMode::kStills, first.bit_depth));
  std::vector<Eigen::Vector3d> dirs;
  for (const PhotoTrack& t : TrackPhotographs(files, &tracker))
    dirs.push_back(t.accepted() ? t.track.light.dir_in_cam : Eigen::Vector3d::Zero());
  return dirs;
}

TEST(PhotoTracking, RealPhotographsOfTwoProbesAgree) {
  if (!fs::exists(kPsbox)) GTEST_SKIP() << "no " << kPsbox << " (the shared data is absent)";
  // Both probes are crops of the same frames: their directions differ by the centre error of two
  // highlights and the small parallax between them. The toolbox's own method differs by 0.95 deg
  // on average (1.75 at most); ours by 0.6 (measured on all 12, `pif bench tracker`).
  constexpr double kAgreeDeg = 1.5;
  // The toolbox's directions are a simple estimate (the median of the saturated pixels), not
  // the truth: they differ from ours by about half a degree.
  constexpr double kToolboxDeg = 2.0;
  const std::vector<int> which = {1, 4, 7, 10};
  const std::vector<Eigen::Vector3d> a = TrackProbe(1, which), b = TrackProbe(2, which);
  for (size_t k = 0; k < which.size(); ++k) {
    ASSERT_GT(a[k].norm(), 0) << "probe 1 image " << which[k] << " rejected";
    ASSERT_GT(b[k].norm(), 0) << "probe 2 image " << which[k] << " rejected";
    EXPECT_LT(AngleDeg(a[k], b[k]), kAgreeDeg) << "image " << which[k];
    EXPECT_LT(AngleDeg(a[k], ToolboxDirInCam(1, which[k])), kToolboxDeg) << "image " << which[k];
    EXPECT_LT(AngleDeg(b[k], ToolboxDirInCam(2, which[k])), kToolboxDeg) << "image " << which[k];
  }
}

TEST(PhotoTracking, TheSphereIsFoundInRealPhotographs) {
  if (!fs::exists(kPsbox)) GTEST_SKIP() << "no " << kPsbox << " (the shared data is absent)";
  // Against the circles fitted to hand-clicked rim points (circle_data.txt); measured 2.2 and
  // 1.5 px, a direction error of about half a degree.
  constexpr double kCentreTolPx = 4, kRadiusTolPx = 4;
  for (int probe = 1; probe <= 2; ++probe) {
    std::vector<TrackerImage> images(12);
    for (int i = 0; i < 12; ++i) {
      char name[32];
      std::snprintf(name, sizeof name, "Image_%02d.JPG", i + 1);
      ASSERT_TRUE(
          ReadTrackerImage((kPsbox / ("LightProbe-" + std::to_string(probe)) / name).string(),
                           &images[i])
              .ok());
    }
    std::vector<ImageCircle> found;
    ASSERT_TRUE(DetectImageCircles(images, 1, &found).ok()) << "probe " << probe;
    const ImageCircle hand = ProbeCircle(probe, images[0].height);
    EXPECT_LT((found[0].center_px - hand.center_px).norm(), kCentreTolPx) << "probe " << probe;
    EXPECT_NEAR(found[0].radius_px, hand.radius_px, kRadiusTolPx) << "probe " << probe;
  }
}

// A folder of synthetic stills: a dark sphere with a highlight, and the bad cases beside it.
class BadStills : public ::testing::Test {
 protected:
  void SetUp() override {
    // One folder per process: ctest runs this suite's cases in parallel processes.
    dir_ = fs::temp_directory_path() /
           ("pif_photo_tracking_bad_" + std::to_string(static_cast<long>(::getpid())));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  // A 200x160 8-bit photograph: grey background, a dark sphere at (100, 80) r 60, a highlight
  // at `hl` (or none), everything at `fill` when fill >= 0.
  std::string Write(const std::string& name, Eigen::Vector2d hl, float fill = -1, int w = 200,
                    Eigen::Vector2d hl2 = {-100, -100}, float amp2 = 0) {
    PlanarImage im(w, 160, 1);
    for (int y = 0; y < 160; ++y)
      for (int x = 0; x < w; ++x) {
        float v = std::hypot(x - 100.0, y - 80.0) < 60 ? 0.02f : 0.3f;
        v += 0.9f * static_cast<float>(std::exp(-(hl - Eigen::Vector2d(x, y)).squaredNorm() / 8.0));
        v +=
            amp2 * static_cast<float>(std::exp(-(hl2 - Eigen::Vector2d(x, y)).squaredNorm() / 8.0));
        im.at(x, y, 0) = fill >= 0 ? fill : std::min(v, 1.0f);
      }
    const std::string path = (dir_ / name).string();
    EXPECT_TRUE(WriteImage(path, im).ok());
    return path;
  }
  fs::path dir_;
};

TEST_F(BadStills, TheSphereIsFoundInSyntheticStills) {
  constexpr double kTolPx = 1.0;  // a sharp synthetic silhouette: the edge fit's own error
  std::vector<TrackerImage> images(4);
  const Eigen::Vector2d hl[4] = {{110, 70}, {90, 95}, {100, 60}, {75, 80}};
  for (int i = 0; i < 4; ++i)
    ASSERT_TRUE(ReadTrackerImage(Write("s" + std::to_string(i) + ".png", hl[i]), &images[i]).ok());
  std::vector<ImageCircle> found;
  ASSERT_TRUE(DetectImageCircles(images, 1, &found).ok());
  ASSERT_EQ(found.size(), 1u);
  EXPECT_LT((found[0].center_px - Eigen::Vector2d(100, 80)).norm(), kTolPx);
  EXPECT_NEAR(found[0].radius_px, 60, kTolPx);
}

TEST_F(BadStills, TwoLightsOnTheOnlySphereAreRejected) {
  // Room lights on: two highlights as strong on one sphere, and nothing else to tell them apart.
  const std::vector<std::string> files = {Write("two.png", {110, 70}, -1, 200, {85, 95}, 0.9f),
                                          Write("faint.png", {110, 70}, -1, 200, {85, 95}, 0.15f)};
  Tracker tracker(OrthographicSetup(200, 160, {{{100, 80}, 60}}),
                  PhotoTrackerOptions(TrackMode::kStills, 8));
  const std::vector<PhotoTrack> t = TrackPhotographs(files, &tracker);
  EXPECT_FALSE(t[0].accepted());
  EXPECT_NE(t[0].reason.find("two highlights"), std::string::npos) << t[0].reason;
  EXPECT_TRUE(t[1].accepted()) << t[1].reason;  // a faint second dot is no rival
}

TEST_F(BadStills, EachBadImageIsRejectedWithItsReasonAndTheOthersTracked) {
  const std::vector<std::string> files = {
      Write("a_good.png", {110, 70}), Write("b_other_size.png", {110, 70}, -1, 240),
      Write("c_saturated.png", {0, 0}, 1.0f), Write("d_dark.png", {0, 0}, 0.0f),
      Write("e_good.png", {90, 95})};
  { std::ofstream(dir_ / "f_broken.png") << "not a png"; }
  std::vector<std::string> listed;
  ASSERT_TRUE(ListPhotographs(dir_.string(), "", &listed).ok());
  ASSERT_EQ(listed.size(), 6u);
  Tracker tracker(OrthographicSetup(200, 160, {{{100, 80}, 60}}),
                  PhotoTrackerOptions(TrackMode::kStills, 8));
  const std::vector<PhotoTrack> t = TrackPhotographs(listed, &tracker);
  ASSERT_EQ(t.size(), 6u);
  EXPECT_TRUE(t[0].accepted()) << t[0].reason;
  EXPECT_FALSE(t[1].read);
  EXPECT_NE(t[1].reason.find("differs"), std::string::npos) << t[1].reason;
  EXPECT_FALSE(t[2].accepted());
  EXPECT_NE(t[2].reason.find("saturated"), std::string::npos) << t[2].reason;
  EXPECT_FALSE(t[3].accepted());
  EXPECT_NE(t[3].reason.find("dark"), std::string::npos) << t[3].reason;
  EXPECT_TRUE(t[4].accepted()) << t[4].reason;
  EXPECT_FALSE(t[5].read);
  EXPECT_FALSE(t[5].reason.empty());
}

TEST_F(BadStills, TheRigsRadiometryLinearisesEachFile) {
  // 16-bit grey frame, code 0.05 + 0.5 of the range: with a linear response and black level
  // 0.05 the tracker reads (0.55 - 0.05) / 0.95; a 3-channel 8-bit frame under the sRGB curve
  // reads the decoded maximum over its channels.
  constexpr float kTol = 1e-4f;  // 16-bit quantisation is 1.5e-5 of the range
  Frame grey;
  grey.width = 4, grey.height = 2, grey.channels = 1, grey.bit_depth = 16;
  grey.pixels.assign(8, static_cast<uint16_t>(std::lround(0.55 * 65535)));
  const std::string grey_path = (dir_ / "grey16.png").string();
  ASSERT_TRUE(WriteFrameFile(grey_path, grey).ok());
  Response linear;
  linear.black_level = {0.05};
  TrackerImage im;
  ASSERT_TRUE(RigRadiometryReader(linear)(grey_path, &im).ok());
  ASSERT_EQ(im.grey.size(), 8u);
  EXPECT_EQ(im.bit_depth, 16);
  EXPECT_NEAR(im.grey[3], 0.5f / 0.95f, kTol);

  // An 8-bit photograph (WriteFrameFile stores frames as high-aligned 16-bit PNG; a camera's
  // JPEG or PNG is 8-bit): codes (10, 60, 128) and (200, 250, 20).
  PlanarImage rgb(2, 1, 3);
  const int codes[2][3] = {{10, 60, 128}, {200, 250, 20}};
  for (int x = 0; x < 2; ++x)
    for (int c = 0; c < 3; ++c) rgb.at(x, 0, c) = codes[x][c] / 255.0f;
  const std::string rgb_path = (dir_ / "rgb8.png").string();
  ASSERT_TRUE(WriteImage(rgb_path, rgb).ok());
  Response srgb;
  srgb.kind = ResponseKind::kSrgb;
  ASSERT_TRUE(RigRadiometryReader(srgb)(rgb_path, &im).ok());
  EXPECT_NEAR(im.grey[0], SrgbToLinear(128 / 255.0), kTol);
  EXPECT_NEAR(im.grey[1], SrgbToLinear(250 / 255.0), kTol);
  EXPECT_EQ(im.bit_depth, 8);

  Response falling;  // a table that falls: it cannot be inverted, one line
  falling.kind = ResponseKind::kTable;
  falling.table = {std::vector<double>(256)};
  for (int k = 0; k < 256; ++k) falling.table[0][k] = 1.0 - k / 255.0;
  const Status s = RigRadiometryReader(falling)(grey_path, &im);
  EXPECT_EQ(s.code(), StatusCode::kInvalidInput);
  EXPECT_NE(s.message().find("cannot be inverted"), std::string::npos) << s.message();
}

}  // namespace
}  // namespace pif
