// The capture session end to end: the session folder and its journal (torn tails, resume checks),
// a real kill -9 of a `pif capture` child process and its --resume, and `pif build SESSION` on the
// result. The closed coverage loop is in capture_loop_test.cc.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <thread>

#include "apps/pipeline_eval.h"
#include "capture/capture_session.h"
#include "capture/session_folder.h"
#include "pif/io/atomic_file.h"
#include "pif/io/frame_file.h"
#include "synth/scene.h"
#include "tests/apps/cli_runner.h"

namespace pif {
namespace {

namespace fs = std::filesystem;

fs::path TempDir(const std::string& name) {
  const fs::path d =
      fs::temp_directory_path() / ("pif_capture_test_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(d);
  return d;
}

// A small frame and an accepted track pointing at `dir_in_cam`.
Frame SmallFrame(int w, int h, uint16_t value) {
  Frame f;
  f.width = w, f.height = h, f.channels = 3, f.bit_depth = 12;
  f.pixels.assign(f.plane_size() * 3, value);
  return f;
}
FrameTrack TrackOf(const Eigen::Vector3d& dir_in_cam) {
  FrameTrack t;
  t.accepted = true;
  t.light.ok = true;
  t.light.dir_in_cam = dir_in_cam.normalized();
  t.light.dir_std_deg = 0.4;
  return t;
}

std::string Slurp(const fs::path& p) {
  std::ifstream in(p);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

TEST(SessionFolder, MistypedSessionFilesAreOneLine) {
  // Fuzzer finds: a key of another type made nlohmann's value() throw out of the reader.
  for (const char* text : {"{\"format\":{\"width\":640},\"version\":1}", "{\"format\":7}", "[1,2]",
                           "{\"format\":\"pif-capture-session\",\"version\":1,\"source\":3}"}) {
    SessionInfo info;
    const Status s = ParseSessionInfo(text, "session.json", &info);
    EXPECT_EQ(s.code(), StatusCode::kInvalidInput) << text;
    EXPECT_NE(s.message().find("session.json"), std::string::npos) << s.message();
  }
}

TEST(SessionFolder, JournalRoundTripTornTailAndResumeChecks) {
  const fs::path dir = TempDir("folder");
  Rig rig;
  rig.camera.width_px = 8, rig.camera.height_px = 6;
  SessionInfo info;
  info.source = "images:x";
  info.camera = {8, 6, 3, 12, ""};
  SessionWriter w;
  ASSERT_TRUE(w.Create(dir.string(), info, rig).ok());
  EXPECT_FALSE(SessionWriter().Create(dir.string(), info, rig).ok()) << "a second Create";
  JournalEntry e;
  e.light.dir_in_cam = Eigen::Vector3d(0.1, -0.5, -1).normalized();
  ASSERT_TRUE(w.Accept(SmallFrame(8, 6, 100), TrackOf(e.light.dir_in_cam), &e).ok());
  JournalEntry r;
  r.light.why = "no highlight";
  FrameTrack rejected;
  rejected.reason = "no highlight";
  ASSERT_TRUE(w.Reject(rejected, &r).ok());
  JournalEntry e2;
  ASSERT_TRUE(w.Accept(SmallFrame(8, 6, 200), TrackOf({0.4, -0.2, -1}), &e2).ok());
  ASSERT_TRUE(w.Finish().ok());
  EXPECT_TRUE(fs::exists(dir / "frames" / e2.light.frame));

  LightLog log;
  JournalReadReport report;
  ASSERT_TRUE(ReadSessionJournal(dir.string(), &log, &report).ok());
  EXPECT_EQ(report.lines, 3);
  EXPECT_EQ(report.accepted, 2);
  EXPECT_EQ(report.rejected["no highlight"], 1);
  EXPECT_EQ(report.next_sequence, 3);
  EXPECT_LT(log.frames[0].dir_in_cam.dot(e.light.dir_in_cam) - 1, 1e-9);
  LightLog from_track;
  ASSERT_TRUE(ParseLightLog(Slurp(dir / "track.json"), "track.json", &from_track).ok());
  EXPECT_EQ(from_track.accepted(), 2);

  // A kill mid-write leaves a torn line: reading drops it, resuming cuts it and goes on.
  { std::ofstream(dir / "journal.jsonl", std::ios::app) << "{\"file\":\"frame_0000"; }
  ASSERT_TRUE(ReadSessionJournal(dir.string(), &log, &report).ok());
  EXPECT_TRUE(report.torn_tail);
  EXPECT_EQ(report.lines, 3);
  SessionWriter again;
  ASSERT_TRUE(again.Resume(dir.string(), info, rig, &report).ok());
  EXPECT_EQ(again.next_sequence(), 3);
  JournalEntry e3;
  ASSERT_TRUE(again.Accept(SmallFrame(8, 6, 300), TrackOf({-0.3, -0.3, -1}), &e3).ok());
  ASSERT_TRUE(ReadSessionJournal(dir.string(), &log, &report).ok());
  EXPECT_FALSE(report.torn_tail);
  EXPECT_EQ(report.accepted, 3);
  EXPECT_EQ(e3.sequence, 3);

  // Another rig or another camera is refused, with one line.
  Rig other = rig;
  other.camera.fx_px += 1;
  Status s = SessionWriter().Resume(dir.string(), info, other, &report);
  EXPECT_EQ(s.code(), StatusCode::kInvalidInput);
  EXPECT_NE(s.message().find("another rig"), std::string::npos) << s.message();
  SessionInfo other_camera = info;
  other_camera.camera.bit_depth = 8;
  s = SessionWriter().Resume(dir.string(), other_camera, rig, &report);
  EXPECT_NE(s.message().find("camera differs"), std::string::npos) << s.message();

  // A bad line inside the journal (not the tail) is named, never skipped.
  std::string text = Slurp(dir / "journal.jsonl");
  text.insert(text.find('\n') + 1, "garbage\n");
  ASSERT_TRUE(WriteFileAtomically((dir / "journal.jsonl").string(), text).ok());
  s = ReadSessionJournal(dir.string(), &log, &report);
  EXPECT_EQ(s.code(), StatusCode::kInvalidInput);
  EXPECT_NE(s.message().find("line 2"), std::string::npos) << s.message();
  fs::remove_all(dir);
}

// Runs `pif args...` as a child process (the real binary); returns its pid.
pid_t Spawn(const std::vector<std::string>& args) {
  std::vector<char*> argv;
  std::string binary = PIF_BINARY;
  argv.push_back(binary.data());
  std::vector<std::string> copy = args;
  for (std::string& a : copy) argv.push_back(a.data());
  argv.push_back(nullptr);
  const pid_t pid = ::fork();
  if (pid == 0) {
    std::freopen("/dev/null", "w", stdout);
    std::freopen("/dev/null", "w", stderr);
    ::execv(binary.c_str(), argv.data());
    ::_exit(127);
  }
  return pid;
}

int AcceptedLines(const fs::path& journal) {
  int n = 0;
  std::ifstream in(journal);
  for (std::string line; std::getline(in, line);)
    n += line.find("\"accepted\"") != std::string::npos;
  return n;
}

// kill -9 of a real `pif capture` loses at most the frame in flight: every journaled frame is on
// disk and readable, --resume goes on in the same folder, and `pif build SESSION` builds it.
TEST(CaptureCli, SurvivesKillNineAndResumes) {
  const fs::path dir = TempDir("kill");
  const pid_t pid = Spawn({"capture", "--source", "synthetic", "--out", dir.string(), "--headless",
                           "--target-gap-deg", "0", "--min-separation-deg", "8", "--quiet"});
  ASSERT_GT(pid, 0);
  const auto deadline =
      std::chrono::steady_clock::now() + std::chrono::seconds(420);  // ASan: ~2 s a frame
  while (AcceptedLines(dir / "journal.jsonl") < 4 && std::chrono::steady_clock::now() < deadline)
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  ASSERT_EQ(::kill(pid, SIGKILL), 0);
  int status = 0;
  ::waitpid(pid, &status, 0);
  ASSERT_TRUE(WIFSIGNALED(status)) << "the child ended before the kill";
  LightLog log;
  JournalReadReport jr;
  ASSERT_TRUE(ReadSessionJournal(dir.string(), &log, &jr).ok());
  ASSERT_GE(jr.accepted, 4);
  for (const LightLogEntry& e : log.frames) {
    if (!e.accepted) continue;
    Frame f;
    EXPECT_TRUE(LoadSessionFrame(dir.string(), e, &f).ok()) << e.frame;
  }
  const int before = jr.accepted;

  // --resume with another rig is refused with one line; with the session's own it goes on.
  Rig other;
  ASSERT_TRUE(ReadRig((dir / "rig.json").string(), &other).ok());
  other.camera.fx_px *= 1.01;
  ASSERT_TRUE(WriteRig((dir.parent_path() / "other_rig.json").string(), other).ok());
  Result r = RunCli({"capture", "--source", "synthetic", "--out", dir.string(), "--resume",
                     "--headless", "--rig", (dir.parent_path() / "other_rig.json").string()});
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(Lines(r.err), 1) << r.err;
  r = RunCli({"capture", "--source", "synthetic", "--out", dir.string(), "--resume", "--headless",
              "--seed", "2", "--max-frames", "24", "--target-gap-deg", "0", "--quiet"});
  ASSERT_EQ(r.code, 0) << r.err;
  ASSERT_TRUE(ReadSessionJournal(dir.string(), &log, &jr).ok());
  EXPECT_GT(jr.accepted, before);
  EXPECT_FALSE(jr.torn_tail);
  r = RunCli({"build", dir.string(), "--out", (dir / "scene.pif").string(), "--json"});
  ASSERT_EQ(r.code, 0) << r.err;
  const nlohmann::json j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["frames_used"].get<int>() + j["frames_left_out"].get<int>(), jr.accepted);
  fs::remove_all(dir);
  fs::remove(dir.parent_path() / "other_rig.json");
}

// A camera that delivers a few frames, then is unplugged.
class UnpluggedAfter : public FrameSource {
 public:
  explicit UnpluggedAfter(std::vector<Frame> frames) : frames_(std::move(frames)) {}
  Status Next(Frame* frame, bool*) override {
    if (next_ >= frames_.size()) return Status::DeviceError("v4l2 /dev/video0: camera unplugged");
    *frame = frames_[next_++];
    return Status::Ok();
  }
  std::string Describe() const override { return "a camera that is unplugged"; }

 private:
  std::vector<Frame> frames_;
  size_t next_ = 0;
};

// An unplugged camera ends the session cleanly: its status returned, everything captured kept,
// the journal whole and track.json written.
TEST(CaptureSession, AnUnpluggedCameraEndsTheSessionKeepingItsFrames) {
  const fs::path dir = TempDir("unplug");
  const SyntheticCapture capture(DefaultScene(), 6, 3);
  const Rig rig = TruthRigOf(capture);
  SessionWriter writer;
  ASSERT_TRUE(writer.Create(dir.string(), SessionInfo{}, rig).ok());
  CaptureOptions options;
  options.drop_when_full = false;
  options.min_separation_deg = 0;
  CaptureSession session(rig, options, &writer);
  UnpluggedAfter source(capture.RenderFrames(0, 6, 0));
  CaptureReport report;
  const Status s = session.Run(&source, &report);
  EXPECT_EQ(s.code(), StatusCode::kDeviceError);
  EXPECT_EQ(report.stopped_by, "camera failed");
  EXPECT_EQ(report.progress.tracked, 6);
  LightLog log;
  JournalReadReport jr;
  ASSERT_TRUE(ReadSessionJournal(dir.string(), &log, &jr).ok());
  EXPECT_EQ(jr.lines, 6);
  EXPECT_EQ(jr.accepted, report.progress.accepted);
  EXPECT_GT(jr.accepted, 0);
  EXPECT_TRUE(fs::exists(dir / "track.json"));
  fs::remove_all(dir);
}

// Bad sources and a rig of another size: one line each, exit 2 (usage) or 1 (no camera).
TEST(CaptureCli, BadSourcesAndRigsFailWithOneLine) {
  const fs::path dir = TempDir("bad");
  fs::create_directories(dir / "images");
  const Rig rig = TruthRigOf(SyntheticCapture(DefaultScene(), 8, 1));
  ASSERT_TRUE(WriteRig((dir / "rig.json").string(), rig).ok());
  ASSERT_TRUE(WriteFrameFile((dir / "images" / "a.png").string(), SmallFrame(8, 6, 100)).ok());
  const std::string r = (dir / "rig.json").string(), out = (dir / "session").string();
  struct Case {
    std::vector<std::string> args;
    int code;
    std::string says;
  };
  const std::vector<Case> cases = {
      {{"--source", "bogus"}, 2, "v4l2:/dev/videoN"},
      {{"--source", "v4l2:"}, 2, "names nothing"},
      {{"--source", "images:" + (dir / "none").string()}, 2, "no such folder"},
      {{"--source", "images:" + (dir / "images").string()}, 2, "the rig was calibrated at"},
      {{"--source", "video:" + (dir / "none.mp4").string()}, 2, "no such video"},
      {{"--source", "libcamera:"}, 1, "libcamera"},
  };
  for (const Case& c : cases) {
    std::vector<std::string> args = {"capture", "--rig", r, "--out", out, "--headless"};
    args.insert(args.end(), c.args.begin(), c.args.end());
    const Result res = RunCli(args);
    EXPECT_EQ(res.code, c.code) << c.args[1] << ": " << res.err;
    EXPECT_EQ(Lines(res.err), 1) << c.args[1] << ": " << res.err;
    EXPECT_NE(res.err.find(c.says), std::string::npos) << c.args[1] << ": " << res.err;
    EXPECT_FALSE(fs::exists(dir / "session" / "session.json")) << c.args[1];
  }
  fs::remove_all(dir);
}

// Spotlight-off frames in the session's ambient/ folder reach the live tracker on --resume (it
// subtracts the room's reflections); one that cannot be read stops the capture with one line.
TEST(CaptureCli, ResumeTracksWithTheSessionsAmbientFrames) {
  const fs::path dir = TempDir("ambient");
  Result r = RunCli({"capture", "--source", "synthetic", "--out", dir.string(), "--headless",
                     "--max-frames", "6", "--target-gap-deg", "0", "--quiet"});
  ASSERT_EQ(r.code, 0) << r.err;
  fs::create_directories(dir / "ambient");
  const SyntheticCapture capture(DefaultScene(), 2, 1);
  for (int i = 0; i < 2; ++i)
    ASSERT_TRUE(
        WriteFrameFile((dir / "ambient" / ("ambient_" + std::to_string(i) + ".png")).string(),
                       capture.RenderAmbientFrame(i))
            .ok());
  r = RunCli({"capture", "--source", "synthetic", "--out", dir.string(), "--resume", "--headless",
              "--seed", "2", "--max-frames", "6", "--target-gap-deg", "0", "--quiet"});
  EXPECT_EQ(r.code, 0) << r.err;
  ASSERT_TRUE(WriteFileAtomically((dir / "ambient" / "broken.png").string(), "not a png").ok());
  r = RunCli({"capture", "--source", "synthetic", "--out", dir.string(), "--resume", "--headless",
              "--seed", "3", "--max-frames", "6", "--target-gap-deg", "0", "--quiet"});
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(Lines(r.err), 1) << r.err;
  EXPECT_NE(r.err.find("ambient frames"), std::string::npos) << r.err;
  fs::remove_all(dir);
}

}  // namespace
}  // namespace pif
