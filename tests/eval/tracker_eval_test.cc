#include "eval/tracker_eval.h"

#include <gtest/gtest.h>

namespace pif {
namespace {

// A small evaluation: 6 frames at 320x180, the truth rig only, no real photographs.
TrackerEvalOptions SmallRun() {
  TrackerEvalOptions o;
  o.frames = 6, o.width = 320, o.height = 180;
  o.real = "";
  o.estimated_rig = false;
  return o;
}

TEST(TrackerEval, ReportsEveryVariantUnderTheContractsKeys) {
  TrackerReport report;
  ASSERT_TRUE(EvaluateTracker(SmallRun(), &report).ok());
  const nlohmann::ordered_json j = report.ToJson();
  EXPECT_EQ(j["frames"], 6);
  EXPECT_EQ(j["image"], "320x180");
  for (const char* key : {"median_deg", "p95_deg", "ms_per_frame", "accepted_frac", "variants"})
    EXPECT_TRUE(j.contains(key)) << key;
  for (const char* v : {"full", "centroid_only", "subpixel_fit", "orthographic", "stills"})
    EXPECT_TRUE(j["variants"].contains(v)) << v;
  EXPECT_FALSE(j.contains("estimated_rig_calibration"));
  EXPECT_FALSE(j.contains("real"));
  EXPECT_EQ(report.Table().rfind("tracker bench: 6 frames 320x180, 4 glossy_black spheres", 0), 0u);
  EXPECT_TRUE(report.debug_lines.empty());
}

TEST(TrackerEval, DebugLinesListTheChosenVariantsFrames) {
  TrackerEvalOptions o = SmallRun();
  o.debug.variant = "full";
  o.debug.all_frames = true;
  TrackerReport report;
  ASSERT_TRUE(EvaluateTracker(o, &report).ok());
  EXPECT_NE(report.debug_lines.find("full frame "), std::string::npos);
}

TEST(TrackerEval, BadOptionsNameTheirFlag) {
  TrackerEvalOptions o = SmallRun();
  o.kind = "chrome";
  TrackerReport report;
  const Status st = EvaluateTracker(o, &report);
  EXPECT_FALSE(st.ok());
  EXPECT_NE(st.message().find("--kind"), std::string::npos);
}

}  // namespace
}  // namespace pif
