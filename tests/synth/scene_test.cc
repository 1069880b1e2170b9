#include <gtest/gtest.h>

#include <filesystem>
#include <nlohmann/json.hpp>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>
#include <sstream>

#include "apps/command.h"
#include "pif/io/atomic_file.h"
#include "synth/board.h"
#include "synth/output.h"
#include "synth/scene_json.h"
#include "synth/synthetic_source.h"

namespace pif {
namespace {

constexpr double kCornerRmsTol =
    0.15;  // px: measured 0.11 RMS (cornerSubPix under tilt + distortion)
constexpr double kCornerMaxTol = 0.3;  // px: its worst corner (perspective and distortion bias)

TEST(SceneJson, RoundTripsTheDefaultScene) {
  const Scene a = DefaultScene();
  Scene b;
  ASSERT_TRUE(SceneFromJson(SceneToJson(a), &b).ok());
  EXPECT_EQ(SceneToJson(a).dump(), SceneToJson(b).dump());
}

TEST(SceneJson, FixtureIsTheDefaultScene) {
  Scene s;
  const Status st = LoadScene(std::string(PIF_SOURCE_DIR) + "/fixtures/tabletop.json", &s);
  ASSERT_TRUE(st.ok()) << st.message();
  const nlohmann::json a = SceneToJson(s), b = SceneToJson(DefaultScene());
  EXPECT_EQ(a.dump(), b.dump());
}

TEST(SceneJson, RejectsUnknownKeysAndBadValues) {
  Scene s;
  Status st = SceneFromJson(nlohmann::json::parse(R"({"nuisances": {"shadow": false}})"), &s);
  EXPECT_FALSE(st.ok());
  EXPECT_NE(st.message().find("nuisances.shadow"), std::string::npos) << st.message();
  st = SceneFromJson(nlohmann::json::parse(R"({"sensor": {"bit_depth": 20}})"), &s);
  EXPECT_NE(st.message().find("bit_depth"), std::string::npos) << st.message();
  st = SceneFromJson(nlohmann::json::parse(R"({"spheres": [{"kind": "gold"}]})"), &s);
  EXPECT_NE(st.message().find("kind"), std::string::npos) << st.message();
}

TEST(SyntheticSource, DeliversFramesThenEnds) {
  Scene scene = DefaultScene();
  scene.camera.width_px = 64;
  scene.camera.height_px = 48;
  scene.camera.fx_px = scene.camera.fy_px = 56;
  scene.camera.cx_px = 31.5;
  scene.camera.cy_px = 23.5;
  SyntheticSource source(std::make_shared<SyntheticCapture>(scene, 2, 1));
  Frame f;
  bool end = false;
  for (int i = 0; i < 2; ++i) {
    ASSERT_TRUE(source.Next(&f, &end).ok());
    EXPECT_FALSE(end);
    EXPECT_EQ(f.index, i);
    EXPECT_EQ(f.bit_depth, 12);
    EXPECT_EQ(f.pixels.size(), 3u * 64 * 48);
  }
  ASSERT_TRUE(source.Next(&f, &end).ok());
  EXPECT_TRUE(end);
  EXPECT_NE(source.Describe().find("64x48"), std::string::npos);
}

TEST(Output, PngRoundTripsValues) {
  Frame f;
  f.width = 5;
  f.height = 3;
  f.channels = 3;
  f.bit_depth = 12;
  for (int i = 0; i < 45; ++i) f.pixels.push_back(static_cast<uint16_t>(i * 91));
  std::string bytes;
  ASSERT_TRUE(EncodeFramePng(f, &bytes).ok());
  Frame g;
  ASSERT_TRUE(DecodeFramePng(bytes, 12, &g).ok());
  EXPECT_EQ(g.pixels, f.pixels);
}

TEST(Board, CornersMatchOpenCvDetection) {
  Camera cam = DefaultScene().camera;
  cam.width_px = 320;
  cam.height_px = 240;
  cam.fx_px = cam.fy_px = 280;
  cam.cx_px = 159.5;
  cam.cy_px = 119.5;
  Chessboard board;
  const RenderedBoard view = RenderBoard(cam, board, PlaceBoard(board, 0.35, 0.3, -0.2, 0.01, 0.0));
  cv::Mat image(cam.height_px, cam.width_px, CV_8UC1);
  for (int y = 0; y < cam.height_px; ++y)
    for (int x = 0; x < cam.width_px; ++x)
      image.at<uint8_t>(y, x) = cv::saturate_cast<uint8_t>(255.0 * view.radiance.at(x, y, 0));
  std::vector<cv::Point2f> found;
  ASSERT_TRUE(cv::findChessboardCorners(image, {board.grid.cols, board.grid.rows}, found));
  cv::Mat fine(cam.height_px, cam.width_px, CV_32FC1, const_cast<float*>(view.radiance.plane(0)));
  cv::cornerSubPix(fine, found, {5, 5}, {-1, -1},
                   {cv::TermCriteria::EPS + cv::TermCriteria::COUNT, 50, 1e-4});
  ASSERT_EQ(found.size(), view.corners_px.size());
  // OpenCV may list the corners from either end.
  const bool reversed =
      std::hypot(found[0].x - view.corners_px[0].x(), found[0].y - view.corners_px[0].y()) > 5;
  double sum2 = 0.0;
  for (size_t i = 0; i < found.size(); ++i) {
    const Eigen::Vector2d truth = view.corners_px[reversed ? found.size() - 1 - i : i];
    const double err = (Eigen::Vector2d(found[i].x, found[i].y) - truth).norm();
    EXPECT_LT(err, kCornerMaxTol) << i;
    sum2 += err * err;
  }
  EXPECT_LT(std::sqrt(sum2 / found.size()), kCornerRmsTol);
}

TEST(Board, RandomPosesInViewKeepTheBoardInTheImage) {
  const Camera cam = DefaultScene().camera;
  const Chessboard board;
  const BoardPoseRange range;
  Rng rng(7);
  for (int v = 0; v < 20; ++v) {
    const Eigen::Isometry3d cam_from_board = RandomBoardPoseInView(cam, board, range, &rng);
    const Eigen::Vector3d centre_in_cam = cam_from_board * board.grid.Centre();
    EXPECT_GE(centre_in_cam.z(), range.min_distance_m - 1e-12) << v;
    EXPECT_LT(centre_in_cam.z(), range.max_distance_m) << v;
    const double tilt_rad = Eigen::AngleAxisd(cam_from_board.linear()).angle();
    EXPECT_GE(tilt_rad, range.min_tilt_rad - 1e-9) << v;
    EXPECT_LT(tilt_rad, range.max_tilt_rad + 1e-9) << v;
    for (const Eigen::Vector2d& px : RenderBoard(cam, board, cam_from_board).corners_px) {
      EXPECT_GT(px.x(), 5) << v;
      EXPECT_LT(px.y(), cam.height_px - 6) << v;
    }
  }
}

TEST(Scene, SphereRadiiAndKindsAreLeftToRightInTheImage) {
  const Scene scene = DefaultScene();
  const std::vector<std::pair<double, std::string>> spheres = SphereRadiiAndKinds(scene);
  ASSERT_EQ(spheres.size(), scene.spheres.size());
  std::vector<double> x_px;
  for (const SphereObject& s : scene.spheres)
    x_px.push_back(
        ProjectToPixel(scene.EffectiveCamera(), scene.cam_from_table * s.center_in_table).x());
  const size_t leftmost = std::min_element(x_px.begin(), x_px.end()) - x_px.begin();
  EXPECT_EQ(spheres.front().first, scene.spheres[leftmost].radius);
  EXPECT_EQ(spheres.front().second, SphereKindName(RigKindOf(scene.spheres[leftmost].kind)));
}

TEST(RenderCommand, WritesFramesAndTruth) {
  const std::string dir = ::testing::TempDir() + "/pif_render_test";
  std::filesystem::remove_all(dir);
  const std::string scene_path = ::testing::TempDir() + "/small_scene.json";
  ASSERT_TRUE(WriteFileAtomically(scene_path, R"({"camera": {"width": 64, "height": 48, "fx": 56,
      "fy": 56, "cx": 31.5, "cy": 23.5}})")
                  .ok());
  std::ostringstream out, err;
  ASSERT_EQ(RunPif({"pif", "--quiet", "render", scene_path, "--out", dir, "--frames", "2",
                    "--board-views", "1"},
                   out, err),
            0)
      << err.str();
  for (const char* name : {"frame_0000.png", "frame_0001.png", "depth.exr", "normals.exr",
                           "truth.json", "scene.json", "board_0000.png", "board.json"}) {
    EXPECT_TRUE(std::filesystem::exists(dir + "/" + name)) << name;
  }
  std::string bytes;
  ASSERT_TRUE(ReadFile(dir + "/truth.json", &bytes).ok());
  const nlohmann::json truth = nlohmann::json::parse(bytes);
  EXPECT_EQ(truth["frames"].size(), 2u);
  EXPECT_EQ(truth["spheres"][0]["kind"], "mirror");
  EXPECT_EQ(truth["frames"][1]["file"], "frame_0001.png");
}

TEST(RenderCommand, BadInputIsOneLine) {
  std::ostringstream out, err;
  EXPECT_EQ(RunPif({"pif", "render", "/nonexistent/scene.json", "--out", "/tmp/x"}, out, err), 2);
  const std::string message = err.str();
  EXPECT_EQ(std::count(message.begin(), message.end(), '\n'), 1) << message;
  std::ostringstream out2, err2;
  EXPECT_EQ(RunPif({"pif", "render"}, out2, err2), 2);
}

}  // namespace
}  // namespace pif
