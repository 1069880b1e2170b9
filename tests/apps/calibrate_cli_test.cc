#include <gtest/gtest.h>

#include <filesystem>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <sstream>

#include "analytic_images.h"
#include "apps/command.h"
#include "calibration/board/board.h"
#include "calibration/image_io.h"
#include "calibration/rig.h"
#include "pif/io/atomic_file.h"
#include "synth/board.h"
#include "synth/scene.h"
#include "tests/apps/cli_runner.h"

namespace pif {
namespace {

std::string TempDir(const std::string& name) {
  const std::string dir = ::testing::TempDir() + "/calibrate_cli_" + name;
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

// A 16-bit PNG of three spheres on a grey table seen by `camera`, with noise.
std::string WriteSphereImage(const Camera& camera, const std::string& path, uint64_t seed) {
  cv::Mat img(camera.height_px, camera.width_px, CV_32FC1, cv::Scalar(0.35));
  testing::PaintSphere(camera, {-0.12, 0.0, 0.6}, 0.025, 0.85f, 6, &img);
  testing::PaintSphere(camera, {0.0, 0.06, 0.62}, 0.025, 0.06f, 6, &img);
  testing::PaintSphere(camera, {0.12, -0.02, 0.58}, 0.025, 0.7f, 6, &img);
  Rng rng(seed);
  testing::AddNoise(0.005, &rng, &img);
  cv::Mat u16;
  img.convertTo(u16, CV_16UC1, 65535.0);
  std::vector<uint8_t> buf;
  cv::imencode(".png", u16, buf);
  EXPECT_TRUE(WriteFileAtomically(path, std::string(buf.begin(), buf.end())).ok());
  return path;
}

TEST(CalibrateCli, NeedsASubcommand) {
  const Result r = RunCli({"calibrate"});
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(Lines(r.err), 1) << r.err;
}

TEST(CalibrateCli, CameraFromFocalLengthAndResponseCurve) {
  const std::string rig = TempDir("focal") + "/rig.json";
  Result r = RunCli({"calibrate", "camera", "--rig", rig, "--focal-mm", "35", "--sensor-mm",
                     "36x24", "--size", "600x400"});
  ASSERT_EQ(r.code, 0) << r.err;
  r = RunCli({"calibrate", "response", "--rig", rig, "--curve", "srgb", "--json"});
  ASSERT_EQ(r.code, 0) << r.err;
  Rig back;
  ASSERT_TRUE(ReadRig(rig, &back).ok());
  EXPECT_NEAR(back.camera.fx_px, 35.0 * 600 / 36, 1e-9);
  EXPECT_EQ(back.response.kind, ResponseKind::kSrgb);
}

TEST(CalibrateCli, BadInputIsOneLine) {
  const std::string dir = TempDir("bad");
  const std::string blank = dir + "/blank.png", black = dir + "/black.png";
  ASSERT_TRUE(WritePng(blank, cv::Mat(480, 640, CV_8UC1, cv::Scalar(128))).ok());
  ASSERT_TRUE(WritePng(black, cv::Mat(480, 640, CV_8UC1, cv::Scalar(0))).ok());
  struct Case {
    std::vector<std::string> args;
    std::string says;
  };
  const std::vector<Case> cases = {
      {{"calibrate", "camera", "--rig", dir + "/r.json", "--board-images", blank}, "no 9x6"},
      {{"calibrate", "camera", "--rig", dir + "/r.json", "--focal-mm", "35"}, "--size"},
      {{"calibrate", "spheres", "--rig", dir + "/none.json", "--images", blank, "--radius-mm",
        "25"},
       "not found"},
      {{"calibrate", "response", "--rig", dir + "/r.json", "--curve", "log"}, "--curve"},
      {{"calibrate", "camera", "--rig", dir + "/r.json", "--board-images", blank, "--board-type",
        "dots"},
       "--board-type"},
      {{"calibrate", "camera", "--rig", dir + "/r.json", "--board-images", blank, "--board-type",
        "charuco", "--dictionary", "DICT_9X9_1"},
       "unknown ArUco dictionary"},
      {{"calibrate", "camera", "--rig", dir + "/r.json", "--board-images", blank, "--board-type",
        "charuco", "--marker-mm", "30"},
       "marker size"},
      {{"calibrate", "camera", "--rig", dir + "/r.json", "--board-images", blank, "--board-type",
        "charuco"},
       "no 9x6 charuco found"},
  };
  for (const Case& c : cases) {
    const Result r = RunCli(c.args);
    EXPECT_EQ(r.code, 2) << c.says;
    EXPECT_EQ(Lines(r.err), 1) << r.err;
    EXPECT_NE(r.err.find(c.says), std::string::npos) << r.err;
  }
  // With a rig: the wrong image size and a black frame.
  const std::string rig = dir + "/rig.json";
  ASSERT_EQ(RunCli({"calibrate", "camera", "--rig", rig, "--focal-mm", "35", "--sensor-mm", "36x24",
                    "--size", "1280x960"})
                .code,
            0);
  Result r = RunCli({"calibrate", "spheres", "--rig", rig, "--images", blank, "--radius-mm", "25"});
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("rig's camera is 1280x960"), std::string::npos) << r.err;
  r = RunCli({"calibrate", "spheres", "--rig", rig, "--images", black, "--radius-mm", "25"});
  EXPECT_NE(r.err.find("is black"), std::string::npos) << r.err;
}

TEST(CalibrateCli, CharucoViewsCalibrateTheCamera) {
  // 15 views of a ChArUco board (OpenCV's drawing, rendered by the synthetic camera), one of them
  // with part of the board outside the image, through `pif calibrate camera --board-type charuco`.
  constexpr double kFocalRelTol = 0.003;  // the target from 15 views
  const std::string dir = TempDir("charuco");
  BoardSpec spec;
  spec.type = BoardType::kCharuco;
  spec.square_m = 0.025, spec.marker_m = 0.01875;  // the CLI's default marker: 0.75 square
  const TexturedBoard printed = TexturedBoardFromPrint(DrawCharuco(spec, 8000), 8000);
  const Camera camera = DefaultScene().camera;
  Rng rng(41);
  std::vector<std::string> args = {"calibrate",    "camera",  "--rig",  dir + "/rig.json",
                                   "--board-type", "charuco", "--json", "--board-images"};
  for (int v = 0; v < 15; ++v) {
    const Eigen::Vector3d axis(rng.Uniform(-1, 1), rng.Uniform(-1, 1), rng.Uniform(-0.2, 0.2));
    Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
    pose.linear() = Eigen::AngleAxisd(rng.Uniform(0.15, 0.6), axis.normalized()).toRotationMatrix();
    const double z = rng.Uniform(0.35, 0.6);
    const double dx = v == 0 ? 0.45 * z : rng.Uniform(-0.15, 0.15) * z;  // view 0: partly out
    pose.translation() = Eigen::Vector3d(dx, rng.Uniform(-0.1, 0.1) * z, z) -
                         pose.linear() * Eigen::Vector3d(0.125, 0.0875, 0);
    const PlanarImage radiance = RenderTexturedBoard(camera, printed, pose);
    cv::Mat img(camera.height_px, camera.width_px, CV_8UC1);
    for (int y = 0; y < camera.height_px; ++y) {
      for (int x = 0; x < camera.width_px; ++x) {
        const double value = radiance.at(x, y, 0) + rng.Normal(0, 0.01);
        img.at<uint8_t>(y, x) =
            static_cast<uint8_t>(std::clamp(std::lround(value * 255), 0L, 255L));
      }
    }
    args.push_back(dir + "/view_" + std::to_string(v) + ".png");
    ASSERT_TRUE(WritePng(args.back(), img).ok());
  }
  const Result r = RunCli(args);
  ASSERT_EQ(r.code, 0) << r.err;
  const nlohmann::json report = nlohmann::json::parse(r.out);
  EXPECT_EQ(report["board_type"], "charuco");
  EXPECT_EQ(report["views_used"].size(), 15u) << r.out;
  EXPECT_LT(report["views_used"][0]["corners"].get<int>(), 54);  // the partial view is used
  EXPECT_NEAR(report["fx_px"].get<double>() / camera.fx_px, 1.0, kFocalRelTol);
  EXPECT_NEAR(report["fy_px"].get<double>() / camera.fy_px, 1.0, kFocalRelTol);
}

TEST(CalibrateCli, SpheresEndToEnd) {
  const std::string dir = TempDir("spheres");
  Rig rig;
  rig.camera = testing::TestCamera();
  ASSERT_TRUE(WriteRig(dir + "/rig.json", rig).ok());
  const std::string a = WriteSphereImage(rig.camera, dir + "/a.png", 1);
  const std::string b = WriteSphereImage(rig.camera, dir + "/b.png", 2);
  const Result r = RunCli({"calibrate", "spheres", "--rig", dir + "/rig.json", "--images", a, b,
                           "--radius-mm", "25", "--review", dir + "/review.png"});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("3 spheres"), std::string::npos) << r.out;
  Rig back;
  ASSERT_TRUE(ReadRig(dir + "/rig.json", &back).ok());
  ASSERT_EQ(back.spheres.size(), 3u);
  constexpr double kCentreTolM = 1e-3;  // 1 mm at 0.6 m; the bench measures the real figure
  EXPECT_LT((back.spheres[0].center_in_cam - Eigen::Vector3d(-0.12, 0.0, 0.6)).norm(), kCentreTolM);
  EXPECT_LT((back.spheres[2].center_in_cam - Eigen::Vector3d(0.12, -0.02, 0.58)).norm(),
            kCentreTolM);
  EXPECT_EQ(back.spheres[1].kind, SphereKind::kGlossyBlack);
  EXPECT_EQ(back.spheres[0].kind, SphereKind::kMatteWhite);
  ASSERT_TRUE(back.table);  // three known radii: the plane under them is estimated
  EXPECT_TRUE(std::filesystem::exists(dir + "/review.png"));
}

// The user says how many spheres the scene holds (--spheres, or one --radius-mm value per
// sphere): detection keeps that many of its best candidates and the report says it left some out.
TEST(CalibrateCli, SpheresCountKeepsTheBestCandidates) {
  const std::string dir = TempDir("count");
  Rig rig;
  rig.camera = testing::TestCamera();
  ASSERT_TRUE(WriteRig(dir + "/rig.json", rig).ok());
  const std::string a = WriteSphereImage(rig.camera, dir + "/a.png", 4);
  for (const std::vector<std::string>& count :
       {std::vector<std::string>{"--radius-mm", "25", "--spheres", "2"},
        std::vector<std::string>{"--radius-mm", "25,25"}}) {
    std::vector<std::string> args = {"calibrate",       "spheres",  "--rig",
                                     dir + "/rig.json", "--images", a};
    args.insert(args.end(), count.begin(), count.end());
    const Result r = RunCli(args);
    ASSERT_EQ(r.code, 0) << r.err;
    EXPECT_NE(r.out.find("1 weaker candidate(s) left out"), std::string::npos) << r.out;
    Rig back;
    ASSERT_TRUE(ReadRig(dir + "/rig.json", &back).ok());
    EXPECT_EQ(back.spheres.size(), 2u);
  }
  const Result bad = RunCli({"calibrate", "spheres", "--rig", dir + "/rig.json", "--images", a,
                             "--radius-mm", "25", "--spheres", "-1"});
  EXPECT_EQ(bad.code, 2);
  EXPECT_NE(bad.err.find("--spheres must be >= 0"), std::string::npos) << bad.err;
}

// Approximate positions (a few pixels and 20 % of the radius off) guide the detection to exactly
// the spheres guessed; a malformed guess is one clear line.
TEST(CalibrateCli, SpheresFromGuesses) {
  const std::string dir = TempDir("guess");
  Rig rig;
  rig.camera = testing::TestCamera();
  ASSERT_TRUE(WriteRig(dir + "/rig.json", rig).ok());
  const std::string a = WriteSphereImage(rig.camera, dir + "/a.png", 3);
  const Eigen::Vector2d left = ProjectToPixel(rig.camera, {-0.12, 0.0, 0.6});
  const Eigen::Vector2d right = ProjectToPixel(rig.camera, {0.12, -0.02, 0.58});
  const double r_px = rig.camera.fx_px * 0.025 / 0.6;
  auto guess = [&](const Eigen::Vector2d& p) {
    return std::to_string(p.x() + 3) + "," + std::to_string(p.y() - 2) + "," +
           std::to_string(1.2 * r_px);
  };
  Result r = RunCli({"calibrate", "spheres", "--rig", dir + "/rig.json", "--images", a,
                     "--radius-mm", "25", "--guess", guess(left), "--guess", guess(right)});
  ASSERT_EQ(r.code, 0) << r.err;
  Rig back;
  ASSERT_TRUE(ReadRig(dir + "/rig.json", &back).ok());
  ASSERT_EQ(back.spheres.size(), 2u);
  constexpr double kCentreTolM = 1e-3;  // 1 mm at 0.6 m, as in SpheresEndToEnd
  EXPECT_LT((back.spheres[0].center_in_cam - Eigen::Vector3d(-0.12, 0.0, 0.6)).norm(), kCentreTolM);
  EXPECT_LT((back.spheres[1].center_in_cam - Eigen::Vector3d(0.12, -0.02, 0.58)).norm(),
            kCentreTolM);
  r = RunCli({"calibrate", "spheres", "--rig", dir + "/rig.json", "--images", a, "--radius-mm",
              "25", "--guess", "10,20"});
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("--guess '10,20': want x,y,r"), std::string::npos) << r.err;
}

}  // namespace
}  // namespace pif
