// The chain end to end on a small synthetic capture: sensor frames written as the camera gives
// them (16-bit PNG), the black level measured from dark frames, the light tracked through the
// rig's radiometry into the light log, the dataset built with the per-pixel near light and the
// ambient frames subtracted, and the result relit at held-out lights against the renderer's true
// plenoptic function. A broken joint between the stages (radiometry dropped, positions lost, the
// light frame wrong) costs several dB and fails here. The rig's geometry is the truth: the
// calibration stages have their own tests, and `pif bench pipeline` runs them in the chain.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>

#include "apps/pipeline_eval.h"
#include "calibration/image_io.h"
#include "calibration/radiometry/radiometry.h"
#include "capture/chain_build.h"
#include "capture/chain_track.h"
#include "capture/frame_radiometry.h"
#include "pif/io/atomic_file.h"
#include "synth/output.h"
#include "synth/scene.h"

namespace pif {
namespace {

namespace fs = std::filesystem;

constexpr int kFrames = 30;
constexpr int kCalibrationFrames = 4;

// Writes a frame as `pif render` does; returns its path.
std::string WriteFrame(const Frame& f, const fs::path& path) {
  std::string bytes;
  EXPECT_TRUE(EncodeFramePng(f, &bytes).ok());
  EXPECT_TRUE(WriteFileAtomically(path.string(), bytes).ok());
  return path.string();
}

TEST(Chain, ASmallCaptureRelightsCloseToTheTruth) {
  const fs::path dir = fs::temp_directory_path() / "pif_chain_test";
  fs::remove_all(dir);
  fs::create_directories(dir);
  const SyntheticCapture capture(DefaultScene(), kFrames, 5);
  std::vector<std::string> files;
  const std::vector<Frame> frames = capture.RenderFrames(0, kFrames, 2);
  for (int i = 0; i < kFrames; ++i)
    files.push_back(WriteFrame(frames[i], dir / ("frame_" + std::to_string(1000 + i) + ".png")));
  // The black level from dark frames, as `pif calibrate response --dark` measures it.
  Rig rig = TruthRigOf(capture);
  const double true_black = rig.response.black_level.at(0);
  rig.response.black_level.clear();
  std::vector<cv::Mat> dark;
  std::vector<Frame> ambient;
  for (int i = 0; i < kCalibrationFrames; ++i) {
    cv::Mat m;
    ASSERT_TRUE(ReadRawImage(WriteFrame(capture.RenderDarkFrame(i), dir / "dark.png"), &m).ok());
    dark.push_back(m);
    ambient.emplace_back();
    ASSERT_TRUE(ReadFrameFile(WriteFrame(capture.RenderAmbientFrame(i), dir / "ambient.png"),
                              &ambient.back())
                    .ok());
  }
  ASSERT_TRUE(BlackLevelFromDarkFrames(dark, &rig.response).ok());
  constexpr double kBlackTolerance = 2e-4;  // 16-bit PNG of 12-bit codes: 1/4096 is one code
  EXPECT_NEAR(rig.response.black_level.at(0), true_black, kBlackTolerance);

  LightLog log;
  ASSERT_TRUE(TrackFrameFiles(files, rig, ChainTrackOptions{}, &log).ok());
  EXPECT_GE(log.accepted(), kFrames * 3 / 4);
  EXPECT_EQ(log.with_position(), log.accepted());

  // 16-bit PNG frames as the loader reads them: same values as the sensor gave.
  const FrameLoader load = [&](const LightLogEntry& e, Frame* f) {
    return ReadFrameFile((dir / e.frame).string(), f);
  };
  ChainBuildOptions options;
  ChainBuildResult built;
  const Status st = BuildChainDataset(rig, log, load, ambient, options, &built);
  ASSERT_TRUE(st.ok()) << st.message();
  EXPECT_EQ(built.model, BuildLightModel::kSpot);
  // Every accepted frame is used, or left out with the matte sphere's reason.
  EXPECT_EQ(built.frames_used + static_cast<int>(built.left_out.size()), log.accepted());
  EXPECT_GE(built.frames_used, log.accepted() * 2 / 3);

  std::vector<Eigen::Vector3d> captured;
  const Eigen::Vector3d centre = SceneCentreInTable(capture);
  for (int i = 0; i < kFrames; ++i)
    captured.push_back((capture.FrameTruthOf(i).light_in_table - centre).normalized());
  const HeldOutLights held = ChooseHeldOutLights(captured, 3);
  const TruthRenders truth = RenderTruth(capture, held, 2);
  const RelitScore score =
      ScoreRelit(built.maps, built.mask, Eigen::Matrix3d::Identity(), held, truth);
  // Measured 20.8 dB here (seed 5, 30 frames); the margin is below what a broken joint costs.
  constexpr double kMinCoveredPsnrDb = 19.5;
  EXPECT_GE(score.psnr_covered_db, kMinCoveredPsnrDb);

  // The same frames read as 8-bit sRGB photographs would be (the joint this issue found
  // broken): the response decoded twice.
  Rig srgb = rig;
  srgb.response.kind = ResponseKind::kSrgb;
  ChainBuildResult wrong;
  ASSERT_TRUE(BuildChainDataset(srgb, log, load, ambient, options, &wrong).ok());
  const RelitScore bad =
      ScoreRelit(wrong.maps, wrong.mask, Eigen::Matrix3d::Identity(), held, truth);
  EXPECT_LT(bad.psnr_covered_db, score.psnr_covered_db - 1.0);  // measured -2.8 dB
  fs::remove_all(dir);
}

// The default rig's chrome sphere reflects the room's ceiling lamp, which clips as hard as the
// spotlight's emitter. In frames 85-88 of seed 1 the two touch and merge into one blob; the
// ambient frames (the spotlight off) tell the lamp's pixels, and the highlight keeps its own
// outline (the light's position was 42 % off in these frames without it: `pif bench pipeline`).
TEST(Chain, TheRoomsLampBesideTheHighlightIsLeftOut) {
  constexpr double kMergedErrPx = 2.0;  // merged: 2.6-3.0 px off on the chrome sphere (measured)
  constexpr double kMaskedErrPx = 0.6;  // masked, the median of the 4 frames (measured 0.03-0.32)
  constexpr double kTouchPx = 8;        // the precondition: the lamp's reflection is this near
  const SyntheticCapture capture(DefaultScene(), 120, 1);
  const Rig rig = TruthRigOf(capture);
  int chrome = -1;
  for (size_t i = 0; i < rig.spheres.size(); ++i)
    if (rig.spheres[i].kind == SphereKind::kMirror) chrome = static_cast<int>(i);
  ASSERT_GE(chrome, 0);
  std::vector<Frame> off;
  for (int i = 0; i < kCalibrationFrames; ++i) off.push_back(capture.RenderAmbientFrame(i));
  FrameLinearizer lin;
  ASSERT_TRUE(FrameLinearizer::Make(rig.response, off[0].bit_depth, off[0].channels, &lin).ok());
  PlanarImage ambient;
  ASSERT_TRUE(MeanLinearFrame(off, lin, &ambient).ok());
  ChainTrackOptions plain, masked;
  plain.mode = masked.mode = TrackMode::kStills;
  plain.ambient = masked.ambient = &ambient;
  plain.mask_room = false;
  std::unique_ptr<ChainFrameTracker> a, b;
  ASSERT_TRUE(ChainFrameTracker::Make(rig, plain, &a).ok());
  ASSERT_TRUE(ChainFrameTracker::Make(rig, masked, &b).ok());
  std::vector<double> plain_px, masked_px;
  for (int f = 85; f <= 88; ++f) {
    Frame frame = capture.RenderFrame(f);
    const Eigen::Vector2d truth = capture.FrameTruthOf(f).spheres[chrome].highlight_px;
    FrameTrack ta, tb;
    LightLogEntry ea, eb;
    ASSERT_TRUE(a->Track(frame, "a", &ta, &ea).ok());
    ASSERT_TRUE(b->Track(frame, "b", &tb, &eb).ok());
    // The lamp's clipped reflection lies beside the highlight (else this tests nothing).
    double nearest = 1e9;
    for (int y = 0; y < ambient.height(); ++y)
      for (int x = 0; x < ambient.width(); ++x)
        if (ambient.at(x, y, 1) >= 0.9)
          nearest = std::min(nearest, (Eigen::Vector2d(x, y) - truth).norm());
    ASSERT_LT(nearest, kTouchPx) << "frame " << f;
    plain_px.push_back((ta.spheres[chrome].highlight_px - truth).norm());
    ASSERT_EQ(tb.spheres[chrome].status, SphereStatus::kOk) << "frame " << f;
    masked_px.push_back((tb.spheres[chrome].highlight_px - truth).norm());
    // The hidden part of its outline raises the highlight's σ, and the light's with it.
    EXPECT_GT(tb.spheres[chrome].room_edge_fraction, 0.2) << "frame " << f;
    EXPECT_GT(eb.position_std_mm, ea.position_std_mm) << "frame " << f;
  }
  std::sort(plain_px.begin(), plain_px.end());
  std::sort(masked_px.begin(), masked_px.end());
  EXPECT_GT(plain_px.front(), kMergedErrPx);
  EXPECT_LT(0.5 * (masked_px[1] + masked_px[2]), kMaskedErrPx);
}

}  // namespace
}  // namespace pif
