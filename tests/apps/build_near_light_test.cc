// `pif build --near-light`: photographs of `pif render` with a rig and a track report made from
// the capture's truth; every photograph is normalised, the per-pixel spread of the light's
// direction is reported, and bad combinations of options fail with one line.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>

#include "calibration/rig.h"
#include "pif/io/atomic_file.h"
#include "pif/io/lp_file.h"
#include "tests/apps/cli_runner.h"

namespace pif {
namespace {

namespace fs = std::filesystem;

class BuildNearLight : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    // One folder per process: ctest runs this suite's cases in parallel processes.
    dir_ = fs::temp_directory_path() /
           ("pif_build_near_light_test_" + std::to_string(static_cast<long>(::getpid())));
    fs::remove_all(dir_);
    const Result r = RunCli({"render", "--out", (dir_ / "frames").string(), "--frames", "6",
                             "--seed", "2", "--threads", "2", "--quiet"});
    ASSERT_EQ(r.code, 0) << r.err;
    std::string text;
    ASSERT_TRUE(ReadFile((dir_ / "frames" / "truth.json").string(), &text).ok());
    const nlohmann::json t = nlohmann::json::parse(text);
    // The rig: the true camera and table plane.
    Rig rig;
    const auto& c = t["camera"];
    rig.camera.width_px = c["width"], rig.camera.height_px = c["height"];
    rig.camera.fx_px = c["fx"], rig.camera.fy_px = c["fy"];
    rig.camera.cx_px = c["cx"], rig.camera.cy_px = c["cy"];
    for (int k = 0; k < 5; ++k) rig.camera.distortion[k] = c["distortion"][k];
    ASSERT_TRUE(WriteRig((dir_ / "no_table.json").string(), rig).ok());
    RigTable table;
    const auto& p = t["table_plane_in_cam"];
    table.plane.normal_in_cam = Eigen::Vector3d(p["normal"][0], p["normal"][1], p["normal"][2]);
    table.plane.distance = p["d"];
    table.source = "board";
    rig.table = table;
    ASSERT_TRUE(WriteRig((dir_ / "rig.json").string(), rig).ok());
    // The track report and the .lp: true light positions, and directions from the table's origin.
    const auto& m = t["cam_from_table"];
    const Eigen::Vector3d origin(m[0][3], m[1][3], m[2][3]);
    nlohmann::ordered_json report;
    std::vector<LpLight> lights;
    for (const auto& f : t["frames"]) {
      const Eigen::Vector3d l(f["light_in_cam"][0], f["light_in_cam"][1], f["light_in_cam"][2]);
      report["frames"].push_back({{"file", f["file"]},
                                  {"status", "accepted"},
                                  {"position_in_cam_m", {l.x(), l.y(), l.z()}}});
      const Eigen::Vector3d d = (l - origin).normalized();  // lp: y up, z towards the camera
      lights.push_back({f["file"].get<std::string>(), Eigen::Vector3d(d.x(), -d.y(), -d.z())});
    }
    ASSERT_TRUE(WriteFileAtomically((dir_ / "track.json").string(), report.dump()).ok());
    ASSERT_TRUE(WriteFileAtomically((dir_ / "lights.lp").string(), FormatLp(lights)).ok());
  }
  static void TearDownTestSuite() { fs::remove_all(dir_); }
  static std::vector<std::string> Build(std::vector<std::string> extra) {
    std::vector<std::string> a = {"build",
                                  "--images",
                                  (dir_ / "frames").string(),
                                  "--lp",
                                  (dir_ / "lights.lp").string(),
                                  "--out",
                                  (dir_ / "scene.pif").string(),
                                  "--lmax",
                                  "2",
                                  "--json"};
    a.insert(a.end(), extra.begin(), extra.end());
    return a;
  }
  inline static fs::path dir_;
};

TEST_F(BuildNearLight, NormalisesEveryPhotograph) {
  const Result r = RunCli(
      Build({"--fit-space", "linear", "--near-light", (dir_ / "track.json").string(), "--rig",
             (dir_ / "rig.json").string(), "--cone-inner-deg", "25", "--cone-outer-deg", "45"}));
  ASSERT_EQ(r.code, 0) << r.err;
  const nlohmann::json j = nlohmann::json::parse(r.out);
  const auto& n = j["near_light"];
  EXPECT_EQ(n["normalised"], 6);
  EXPECT_EQ(n["not_normalised"], 0);
  // A light about 1.5 m from a 0.8 m wide table: 1/r^2 varies by over 30 % across the frames and
  // the direction by well over the 6°.
  EXPECT_GT(n["factor_range"][1].get<double>(), 1.3 * n["factor_range"][0].get<double>());
  EXPECT_GT(n["dir_spread_deg_max"].get<double>(), 6.0);
}

TEST_F(BuildNearLight, BadCombinationsFailWithOneLine) {
  const std::string track = (dir_ / "track.json").string(), rig = (dir_ / "rig.json").string();
  for (const std::vector<std::string>& extra :
       {std::vector<std::string>{"--fit-space", "linear", "--near-light", track},
        std::vector<std::string>{"--fit-space", "srgb", "--near-light", track, "--rig", rig},
        std::vector<std::string>{"--fit-space", "linear", "--near-light", track, "--rig",
                                 (dir_ / "no_table.json").string()},
        std::vector<std::string>{"--fit-space", "linear", "--near-light", rig, "--rig", rig},
        std::vector<std::string>{"--fit-space", "linear", "--near-light", track, "--rig", rig,
                                 "--cone-inner-deg", "25"}}) {
    const Result r = RunCli(Build(extra));
    EXPECT_EQ(r.code, 2) << r.out;
    EXPECT_EQ(Lines(r.err), 1) << r.err;
  }
}

}  // namespace
}  // namespace pif
