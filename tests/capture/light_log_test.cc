// track.json back into a light log: the per-frame fields the build needs, and one clear line for
// each malformed one.
#include "capture/light_log.h"

#include <gtest/gtest.h>

namespace pif {
namespace {

constexpr const char* kLog = R"({"spot_cone_deg":[25.0,45.0],"frames":[
  {"file":"a.png","status":"accepted","dir_lp":[0,0,1],"position_in_cam_m":[0.1,-0.4,0.2],
   "matte_intensity":0.21,"aim_in_cam":[0,3,4]},
  {"file":"b.png","status":"rejected","reason":"no highlight"}]})";

TEST(LightLog, ReadsAimsConeAndMatteReading) {
  LightLog log;
  ASSERT_TRUE(ParseLightLog(kLog, "track.json", &log).ok());
  ASSERT_EQ(log.frames.size(), 2u);
  ASSERT_TRUE(log.spot_cone_deg.has_value());
  EXPECT_DOUBLE_EQ(log.spot_cone_deg->x(), 25.0);
  EXPECT_DOUBLE_EQ(log.spot_cone_deg->y(), 45.0);
  ASSERT_TRUE(log.frames[0].aim_in_cam.has_value());
  EXPECT_NEAR(log.frames[0].aim_in_cam->y(), 0.6, 1e-12);  // normalised
  EXPECT_DOUBLE_EQ(log.frames[0].matte_intensity, 0.21);
  EXPECT_FALSE(log.frames[1].accepted);
  EXPECT_EQ(log.frames[1].why, "no highlight");
  EXPECT_EQ(log.accepted(), 1);
  EXPECT_EQ(log.with_position(), 1);
}

TEST(LightLog, ABadConeOrAimSaysWhich) {
  LightLog log;
  std::string bad_cone = kLog;
  bad_cone.replace(bad_cone.find("[25.0,45.0]"), 11, "[45.0,25.0]");
  Status s = ParseLightLog(bad_cone, "track.json", &log);
  EXPECT_EQ(s.code(), StatusCode::kInvalidInput);
  EXPECT_NE(s.message().find("spot_cone_deg"), std::string::npos) << s.message();
  std::string bad_aim = kLog;
  bad_aim.replace(bad_aim.find("[0,3,4]"), 7, "[0,0,0]");
  s = ParseLightLog(bad_aim, "track.json", &log);
  EXPECT_EQ(s.code(), StatusCode::kInvalidInput);
  EXPECT_NE(s.message().find("aim_in_cam"), std::string::npos) << s.message();
}

TEST(LightLog, APositionIsTrustedWhenItsSigmaIsSmallAgainstItsDistance) {
  LightLogEntry e;
  const Eigen::Vector3d scene(0, 0, 0.7);
  EXPECT_FALSE(PositionTrusted(e, scene, kMaxPositionStdRel));  // no position
  e.position_in_cam = Eigen::Vector3d(0, 0, -0.3);              // 1 m from the scene
  EXPECT_TRUE(PositionTrusted(e, scene, kMaxPositionStdRel));   // σ unknown
  e.position_std_mm = 99;
  EXPECT_TRUE(PositionTrusted(e, scene, kMaxPositionStdRel));
  e.position_std_mm = 101;
  EXPECT_FALSE(PositionTrusted(e, scene, kMaxPositionStdRel));
}

}  // namespace
}  // namespace pif
