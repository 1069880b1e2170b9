// The live session closed over the synthetic person who follows the coverage hints: the session
// stops itself at the target gap, every accepted frame on disk and in the journal.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>

#include "apps/pipeline_eval.h"
#include "capture/capture_session.h"
#include "capture/session_folder.h"
#include "synth/live_person.h"
#include "synth/scene.h"

namespace pif {
namespace {

namespace fs = std::filesystem;

// The closed loop: the session's hint steers the simulated person; the session stops itself at
// the target gap, every accepted frame is on disk and in the journal.
TEST(CaptureSession, SyntheticPersonFollowsHintsToTheTargetGap) {
  constexpr double kTargetGapDeg = 30;  // coarse: keeps the rendered frames few (~0.4 s each)
  const fs::path dir =
      fs::temp_directory_path() / ("pif_capture_loop_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  auto capture = std::make_shared<SyntheticCapture>(DefaultScene(), 400, 7);
  const Rig rig = TruthRigOf(*capture);
  SessionWriter writer;
  SessionInfo info;
  info.source = "synthetic";
  ASSERT_TRUE(writer.Create(dir.string(), info, rig).ok());
  CaptureOptions options;
  options.target_gap_deg = kTargetGapDeg;
  options.min_separation_deg = 6;
  options.drop_when_full = false;  // a replay: no frame may be lost to the machine's load
  CaptureSession session(rig, options, &writer);
  const Eigen::Isometry3d table_from_cam = capture->scene().cam_from_table.inverse();
  // The person reads the screen once it shows every frame so far: the loop, and so the frames
  // it needs, do not depend on how fast the machine tracks (a loaded CI machine lagged by tens).
  LightHint hint = [&]() -> std::optional<Eigen::Vector3d> {
    const CaptureProgress screen = session.ProgressWhenCaughtUp();
    return table_from_cam.linear() * CamDirOfHemisphere(rig, screen.hint_dir);
  };
  LivePersonOptions person;
  person.speed_deg_per_s = 120;  // a brisk person: fewer frames to render
  SyntheticLiveSource source(capture, person, hint);
  CaptureReport report;
  ASSERT_TRUE(session.Run(&source, &report).ok());
  EXPECT_EQ(report.stopped_by, "target gap")
      << report.progress.max_gap_deg << " deg after " << report.progress.grabbed << " frames";
  EXPECT_LT(report.progress.max_gap_deg, kTargetGapDeg);
  EXPECT_EQ(report.progress.dropped, 0);
  LightLog log;
  JournalReadReport jr;
  ASSERT_TRUE(ReadSessionJournal(dir.string(), &log, &jr).ok());
  EXPECT_EQ(jr.accepted, report.progress.accepted);
  EXPECT_EQ(jr.lines, report.progress.tracked);
  for (const LightLogEntry& e : log.frames) {
    if (e.accepted) {
      EXPECT_TRUE(fs::exists(dir / "frames" / e.frame)) << e.frame;
    }
  }
  fs::remove_all(dir);
}

}  // namespace
}  // namespace pif
