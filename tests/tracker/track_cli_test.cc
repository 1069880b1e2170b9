// `pif track` on an image folder rendered by `pif render`, with a sphere mask (no rig): the .lp and
// the report are written, and the directions agree with the truth within the orthographic model.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <sstream>

#include "apps/command.h"
#include "pif/image.h"
#include "pif/io/atomic_file.h"
#include "pif/io/image_file.h"
#include "pif/io/lp_file.h"

namespace pif {
namespace {

namespace fs = std::filesystem;

int RunCli(std::vector<std::string> args, std::string* out, std::string* err) {
  args.insert(args.begin(), "pif");
  std::ostringstream o, e;
  const int code = RunPif(args, o, e);
  *out = o.str(), *err = e.str();
  return code;
}

TEST(TrackCli, ImageFolderWithMaskGivesAnLpFile) {
  // The orthographic model of an unknown camera is off by about the sphere's angle from the
  // optical axis (~15 deg for the default tabletop's glossy sphere) plus the near-light parallax.
  constexpr double kOrthoTolDeg = 30.0;
  const fs::path dir = fs::temp_directory_path() / "pif_track_cli_test";
  fs::remove_all(dir);
  std::string out, err;
  ASSERT_EQ(RunCli({"render", "--out", (dir / "frames").string(), "--frames", "4", "--seed", "3",
                    "--threads", "2", "--quiet"},
                   &out, &err),
            0)
      << err;
  std::string text;
  ASSERT_TRUE(ReadFile((dir / "frames" / "truth.json").string(), &text).ok());
  const nlohmann::json truth = nlohmann::json::parse(text);
  // The mask: the glossy black sphere's silhouette disc.
  const int w = truth["camera"]["width"], h = truth["camera"]["height"];
  int gb = -1;
  for (size_t i = 0; i < truth["spheres"].size(); ++i)
    if (truth["spheres"][i]["kind"] == "glossy_black") gb = static_cast<int>(i);
  ASSERT_GE(gb, 0);
  const auto& e = truth["spheres"][gb]["ellipse_pinhole"];
  const double cx = e["center_px"][0], cy = e["center_px"][1], r = e["semi_minor_px"];
  PlanarImage mask(w, h, 1);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) mask.at(x, y, 0) = std::hypot(x - cx, y - cy) < r ? 1.0f : 0.0f;
  ASSERT_TRUE(WriteImage((dir / "mask.png").string(), mask).ok());
  const std::string lp = (dir / "lights.lp").string(), report = (dir / "track.json").string();
  ASSERT_EQ(RunCli({"track", "--images", (dir / "frames").string(), "--mask",
                    (dir / "mask.png").string(), "--out", lp, "--report", report},
                   &out, &err),
            0)
      << err;
  EXPECT_NE(out.find("orthographic"), std::string::npos) << out;
  std::vector<LpLight> lights;
  ASSERT_TRUE(ReadLp(lp, &lights).ok());
  EXPECT_GE(lights.size(), 3u);
  ASSERT_TRUE(ReadFile(report, &text).ok());
  const nlohmann::json rep = nlohmann::json::parse(text);
  ASSERT_EQ(rep["frames"].size(), 4u);
  for (const LpLight& l : lights) {
    const int i = std::stoi(l.name.substr(l.name.find_first_of("0123456789")));
    const auto& d = truth["frames"][i]["spheres"][gb]["light_dir_in_cam"];
    const Eigen::Vector3d cam(d[0], d[1], d[2]);
    const Eigen::Vector3d lp_truth(cam.x(), -cam.y(), -cam.z());
    const double err_deg =
        std::acos(std::clamp(lp_truth.normalized().dot(l.dir_lp.normalized()), -1.0, 1.0)) * 180 /
        M_PI;
    EXPECT_LT(err_deg, kOrthoTolDeg) << l.name;
  }
  EXPECT_EQ(rep["mode"], "stills");  // a folder of images is a set of stills by default
  // The same sphere as a circle, with review images: one per image, and the same directions.
  char circle[80];
  std::snprintf(circle, sizeof circle, "%.3f,%.3f,%.3f", cx, cy, r);
  const std::string lp2 = (dir / "circle.lp").string();
  ASSERT_EQ(RunCli({"track", "--images", (dir / "frames").string(), "--circle", circle, "--out",
                    lp2, "--review", (dir / "review").string()},
                   &out, &err),
            0)
      << err;
  std::vector<LpLight> lights2;
  ASSERT_TRUE(ReadLp(lp2, &lights2).ok());
  EXPECT_EQ(lights2.size(), lights.size());
  int reviews = 0;
  for (const auto& e : fs::directory_iterator(dir / "review"))
    reviews += e.path().extension() == ".png";
  EXPECT_EQ(reviews, 4);
  // Bad input: one line, exit 2.
  EXPECT_EQ(RunCli({"track", "--images", (dir / "nope").string(), "--out", lp}, &out, &err), 2);
  EXPECT_EQ(RunCli({"track", "--images", (dir / "frames").string(), "--circle", "1,2", "--out", lp},
                   &out, &err),
            2);
  EXPECT_NE(err.find("--circle"), std::string::npos) << err;
  // Nothing tracked (every image black): exit 1, one line, no light file written.
  fs::create_directories(dir / "black");
  PlanarImage black(64, 48, 1);
  for (int i = 0; i < 3; ++i)
    ASSERT_TRUE(
        WriteImage((dir / "black" / ("b" + std::to_string(i) + ".png")).string(), black).ok());
  const std::string lp3 = (dir / "black.lp").string();
  EXPECT_EQ(
      RunCli({"track", "--images", (dir / "black").string(), "--circle", "32,24,20", "--out", lp3},
             &out, &err),
      1);
  EXPECT_NE(err.find("no image of 3"), std::string::npos) << err;
  EXPECT_FALSE(fs::exists(lp3));
  fs::remove_all(dir);
}

}  // namespace
}  // namespace pif
