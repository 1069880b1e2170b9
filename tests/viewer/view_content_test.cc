#include "viewer/view_content.h"

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "pif/relight.h"
#include "tests/pif/codec_test_util.h"

namespace pif {
namespace {

// Half floats keep 11 significant bits: a relit value of coefficients of magnitude <= ~1.5
// (hemisphere basis converted to SH) moves by well under this after rounding each to half.
constexpr double kHalfRelitTolerance = 2e-3;

std::vector<DirectionalLight> SomeLights() {
  std::vector<DirectionalLight> lights(2);
  lights[0].dir_in_light = Eigen::Vector3d(0.3, 0.2, 0.9).normalized();
  lights[0].rgb = Eigen::Vector3d(1.0, 0.8, 0.6);
  lights[1].dir_in_light = Eigen::Vector3d(-0.6, 0.1, 0.5).normalized();
  lights[1].rgb = Eigen::Vector3d(0.2, 0.4, 1.2);
  return lights;
}

TEST(ViewContent, MapsBinaryRelightsLikeTheStoredBasis) {
  ShMaps maps = testing::SmoothMaps(13, 9, 3, 3, 7);
  maps.basis = ShBasisKind::kHemisphereSh;
  const std::string bin = EncodeViewMaps(maps);
  EXPECT_EQ(bin.size(), kViewMapsHeaderBytes + 3u * 4 * 13 * 9 * 8);  // K = 16: 4 groups
  EXPECT_EQ(bin.substr(0, 8), "PIFVIEW1");
  ShMaps back;
  const Status s = DecodeViewMaps(bin, &back);
  ASSERT_TRUE(s.ok()) << s.message();
  EXPECT_EQ(back.basis, ShBasisKind::kSh);
  const PlanarImage want = RelightDirectional(maps, SomeLights());
  const PlanarImage got = RelightDirectional(back, SomeLights());
  double worst = 0;
  for (size_t i = 0; i < want.data().size(); ++i)
    worst = std::max(worst, static_cast<double>(std::fabs(want.data()[i] - got.data()[i])));
  EXPECT_LT(worst, kHalfRelitTolerance);
}

TEST(ViewContent, TruncatedOrForeignBinaryIsRefused) {
  const std::string bin = EncodeViewMaps(testing::SmoothMaps(5, 4, 1, 1, 3));
  ShMaps back;
  EXPECT_FALSE(DecodeViewMaps(bin.substr(0, bin.size() - 2), &back).ok());
  EXPECT_FALSE(DecodeViewMaps("PIFVIEW0" + bin.substr(8), &back).ok());
  EXPECT_TRUE(DecodeViewMaps(bin, &back).ok());
}

TEST(ViewContent, CoverageDirectionsAreNormalisedAndBadEntriesSkipped) {
  const auto dirs = CoverageLightDirs(
      R"({"light_dirs": [[0, 0, 2], [1, 1, 0], [0, 0, 0], [1, "a", 2], [1, 2], 5]})");
  ASSERT_EQ(dirs.size(), 2u);
  EXPECT_NEAR(dirs[0].z(), 1.0, 1e-12);
  EXPECT_NEAR(dirs[1].norm(), 1.0, 1e-12);
  EXPECT_TRUE(CoverageLightDirs("").empty());
  EXPECT_TRUE(CoverageLightDirs("not json").empty());
  EXPECT_TRUE(CoverageLightDirs(R"({"capture": {}})").empty());
}

TEST(ViewContent, DatasetJsonDescribesTheMaps) {
  PifDataset ds;
  ds.header.width = 8, ds.header.height = 6, ds.header.channels = 3, ds.header.lmax = 2;
  ds.header.colour_space = PifColourSpace::kSrgbRec709;
  ds.metadata_json = R"({"source": "test"})";
  nlohmann::json j = nlohmann::json::parse(ViewDatasetJson(ds, "a.pif"));
  EXPECT_EQ(j["name"], "a.pif");
  EXPECT_EQ(j["coeff_count"], 9);
  EXPECT_TRUE(j["srgb_maps"].get<bool>());
  EXPECT_TRUE(j["light_dirs"].is_null());  // the page says "no coverage record"
  EXPECT_EQ(j["metadata"]["source"], "test");
  EXPECT_EQ(j["maps"]["groups"], 3);
  EXPECT_EQ(j["maps"]["layers"], 9);
  EXPECT_EQ(j["maps"]["bytes"], kViewMapsHeaderBytes + 9 * 8 * 6 * 8);
  ds.metadata_json = R"({"light_dirs": [[0, 0, 1]]})";
  j = nlohmann::json::parse(ViewDatasetJson(ds, "a.pif"));
  EXPECT_EQ(j["light_dirs"].size(), 1u);
}

}  // namespace
}  // namespace pif
