// `pif coverage` end to end on a small generated .lp and a session folder's track.json, and its
// bad-input paths.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include "capture/coverage.h"
#include "pif/io/lp_file.h"
#include "tests/apps/cli_runner.h"

namespace pif {
namespace {

namespace fs = std::filesystem;

constexpr double kDeg = M_PI / 180;

class CoverageCliTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("pif_coverage_cli_" + std::to_string(getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_ / "session");
    fs::create_directories(dir_ / "empty");
    // The pole and a ring of four at 30 deg elevation.
    lights_.push_back({"p.png", Eigen::Vector3d::UnitZ(), 0});
    for (int az = 0; az < 360; az += 90) {
      const double c = std::cos(30 * kDeg), s = std::sin(30 * kDeg);
      lights_.push_back({std::to_string(az) + "_ring.png",
                         Eigen::Vector3d(c * std::cos(az * kDeg), c * std::sin(az * kDeg), s), 0});
    }
    std::ofstream(Path("dirs.lp")) << FormatLp(lights_);
    std::ofstream(Path("bad.lp")) << "3\nimg1.png 0 0 1\nimg2.png zero\n";
    std::ofstream(Path("session/track.json")) << R"({"frames": [
      {"file": "a.png", "status": "accepted", "dir_lp": [0, 0, 1], "dir_std_deg": 0.3},
      {"file": "b.png", "status": "accepted", "dir_lp": [0.6, 0, 0.8]},
      {"file": "c.png", "status": "rejected", "reason": "no highlight"},
      {"file": "d.png", "status": "rejected", "reason": "no highlight"},
      {"file": "e.png", "status": "rejected", "reason": "saturated"}]})";
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string Path(const std::string& name) const { return (dir_ / name).string(); }

  fs::path dir_;
  std::vector<LpLight> lights_;
};

TEST_F(CoverageCliTest, LpFileGivesTheLibrarysFiguresAndAPng) {
  // The whole hemisphere, as the library's default and the brute-force reference count.
  const Result r = RunCli({"coverage", Path("dirs.lp"), "--out", Path("cov.png"), "--json",
                           "--coverage.min_elevation_deg", "0"});
  ASSERT_EQ(r.code, 0) << r.err;
  const nlohmann::json j = nlohmann::json::parse(r.out);
  std::vector<LpLight> written;  // as read back: 6 decimals
  ASSERT_TRUE(ReadLp(Path("dirs.lp"), &written).ok());
  HemisphereCoverage expected;
  for (const LpLight& l : written) expected.Add(l.dir_lp);
  EXPECT_EQ(j["samples"], 5);
  EXPECT_EQ(j["frame"], "rti");
  EXPECT_DOUBLE_EQ(j["max_gap_deg"].get<double>(), expected.max_gap_deg());
  EXPECT_DOUBLE_EQ(j["covered_sr"].get<double>(), expected.covered_sr());
  // The gaps lie between the ring's lights, towards the horizon: 60 deg from the nearest.
  EXPECT_NEAR(j["max_gap_deg"].get<double>(), BruteForceMaxGapDeg(expected.samples(), 0.5),
              expected.grid_spacing_deg());
  EXPECT_TRUE(j["rejected"].is_object() && j["rejected"].empty());
  EXPECT_GT(j["gaps"].size(), 0u);
  const cv::Mat png = cv::imread(Path("cov.png"));
  ASSERT_FALSE(png.empty());
  EXPECT_EQ(png.cols, 800);
}

TEST_F(CoverageCliTest, SessionFolderCountsRejectionsByReason) {
  const Result r = RunCli({"coverage", Path("session"), "--out", Path("s.png"), "--json",
                           "--coverage.min_elevation_deg", "0"});
  ASSERT_EQ(r.code, 0) << r.err;
  const nlohmann::json j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["samples"], 2);
  EXPECT_EQ(j["frame"], "rti");  // no rig.json: the .lp frame
  EXPECT_EQ(j["rejected"], nlohmann::json({{"no highlight", 2}, {"saturated", 1}}));
  HemisphereCoverage expected;
  expected.Add(Eigen::Vector3d::UnitZ()), expected.Add(Eigen::Vector3d(0.6, 0, 0.8));
  EXPECT_DOUBLE_EQ(j["max_gap_deg"].get<double>(), expected.max_gap_deg());
  EXPECT_TRUE(fs::exists(Path("s.png")));
}

TEST_F(CoverageCliTest, HumanOutputIsOneLine) {
  const Result r = RunCli({"coverage", Path("dirs.lp"), "--out", Path("cov.png")});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(Lines(r.out), 1) << r.out;
  EXPECT_NE(r.out.find("max gap"), std::string::npos);
}

TEST_F(CoverageCliTest, BadInputIsOneLineAndExitTwo) {
  for (const std::string& input : {Path("missing.lp"), Path("bad.lp"), Path("empty")}) {
    const Result r = RunCli({"coverage", input, "--out", Path("x.png")});
    EXPECT_EQ(r.code, 2) << input;
    EXPECT_EQ(Lines(r.err), 1) << r.err;
    EXPECT_FALSE(fs::exists(Path("x.png")));
  }
  const Result r = RunCli(
      {"coverage", Path("dirs.lp"), "--out", Path("x.png"), "--coverage.covered_within_deg", "0"});
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("covered_within_deg"), std::string::npos) << r.err;
}

}  // namespace
}  // namespace pif
