#include "dataset/lp_export.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "dataset/rti_relight.h"
#include "pif/io/image_file.h"
#include "pif/sh.h"
#include "pif/srgb.h"
#include "pif/util/random.h"

namespace pif {
namespace {

namespace fs = std::filesystem;

constexpr double kPngTol = 0.5 / 255 + 1e-6;  // 8-bit rounding of the written code value

fs::path TempDir(const std::string& tag) {
  const fs::path d = fs::temp_directory_path() / ("pif_lp_" + tag + std::to_string(getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

// Random linear maps, band 0 dominant so relit values stay in a sensible range.
ShMaps RandomMaps(int w, int h, uint64_t seed) {
  Rng rng(seed);
  ShMaps maps(w, h, 3, 2);
  for (int c = 0; c < 3; ++c) {
    for (int k = 0; k < 9; ++k) {
      for (size_t i = 0; i < maps.coeffs.plane_size(); ++i) {
        maps.map(c, k)[i] =
            static_cast<float>(k == 0 ? rng.Uniform(0.8, 1.2) : rng.Uniform(-0.15, 0.15));
      }
    }
  }
  return maps;
}

TEST(LpExport, WritesLpAndRelitImages) {
  const fs::path root = TempDir("ok");
  const ShMaps maps = RandomMaps(9, 7, 3);
  LpExportOptions o;
  o.lights = 5;
  const std::string dir = (root / "capture").string();
  ASSERT_TRUE(WriteLpFolder(dir, maps, PifColourSpace::kLinearRec709, o).ok());
  std::vector<LpLight> lights;
  ASSERT_TRUE(ReadLp(dir + "/lights.lp", &lights).ok());
  ASSERT_EQ(lights.size(), 5u);
  EXPECT_EQ(lights[0].name, "000.png");
  EXPECT_EQ(lights[4].name, "004.png");
  for (const LpLight& l : lights) {
    EXPECT_GT(l.dir_lp.z(), std::cos(o.max_zenith_deg * M_PI / 180) - 1e-6);
    std::string path;
    ASSERT_TRUE(ResolveLpImage(dir, l, "lights.lp", &path).ok());
    LoadedImage img;
    ASSERT_TRUE(ReadImage(path, &img, /*to_linear=*/false).ok());
    // Reference: the relighter under this light, sRGB-encoded.
    DirectionalLight light;
    light.dir_in_light = l.dir_lp;
    const PlanarImage want = RelightLinear(maps, PifColourSpace::kLinearRec709, {light}, 1);
    for (int c = 0; c < 3; ++c) {
      EXPECT_NEAR(img.pixels.at(4, 3, c), LinearToSrgb(std::min(want.at(4, 3, c), 1.0f)), kPngTol);
    }
  }
  fs::remove_all(root);
}

TEST(LpExport, BadOptionsAndBusyFolder) {
  const fs::path root = TempDir("bad");
  const ShMaps maps = RandomMaps(4, 4, 1);
  LpExportOptions o;
  o.lights = 0;
  EXPECT_EQ(WriteLpFolder((root / "a").string(), maps, PifColourSpace::kLinearRec709, o).code(),
            StatusCode::kInvalidInput);
  EXPECT_FALSE(fs::exists(root / "a"));
  fs::create_directories(root / "b");
  std::ofstream(root / "b" / "x") << "x";
  EXPECT_EQ(WriteLpFolder((root / "b").string(), maps, PifColourSpace::kLinearRec709, {}).code(),
            StatusCode::kInvalidInput);
  EXPECT_EQ(std::distance(fs::directory_iterator(root / "b"), fs::directory_iterator()), 1);
  fs::remove_all(root);
}

}  // namespace
}  // namespace pif
