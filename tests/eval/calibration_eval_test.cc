#include "eval/calibration_eval.h"

#include <gtest/gtest.h>

namespace pif {
namespace {

TEST(CalibrationEval, BadOptionsNameTheirFlag) {
  CalibrationEvalOptions o;
  o.views = 2;
  std::string why;
  EXPECT_FALSE(o.Check(&why));
  EXPECT_NE(why.find("--views"), std::string::npos);
  o = CalibrationEvalOptions();
  o.edge_offsets_rim_reflectance = 2;
  EXPECT_FALSE(o.Check(&why));
  EXPECT_NE(why.find("--edge-offsets-rim"), std::string::npos);
  CalibrationReport report;
  EXPECT_FALSE(EvaluateCalibration(o, &report).ok());
}

TEST(CalibrationEval, JsonKeepsTheContractsKeysInOrder) {
  CalibrationReport report;
  report.spheres.resize(1);
  const nlohmann::ordered_json j = report.ToJson();
  std::vector<std::string> keys;
  for (const auto& [k, v] : j.items()) keys.push_back(k);
  ASSERT_GE(keys.size(), 4u);
  EXPECT_EQ(keys.front(), "data");
  EXPECT_EQ(keys[1], "render_s");
  EXPECT_EQ(keys.back(), "note");
  EXPECT_TRUE(j.contains("focal_rel_err_charuco"));  // no charuco_error: the calibration ran
  EXPECT_EQ(j["spheres"][0].size(), 28u);
  EXPECT_EQ(report.Table().rfind("data: \"\"\nrender_s: 0.0", 0), 0u);
}

}  // namespace
}  // namespace pif
