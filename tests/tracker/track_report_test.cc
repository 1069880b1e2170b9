// Reading light positions back from a pif track report.
#include <gtest/gtest.h>

#include "tracker/track_report.h"

namespace pif {
namespace {

TEST(TrackReport, PositionsByFileName) {
  const std::string text = R"({"camera": "x", "frames": [
    {"file": "dir/frame_0000.png", "status": "accepted", "position_in_cam_m": [0.1, -0.2, 0.3]},
    {"file": "frame_0001.png", "status": "accepted", "model": "directional"},
    {"file": "frame_0002.png", "status": "rejected", "reason": "no highlight on any sphere"}]})";
  std::map<std::string, Eigen::Vector3d> p;
  ASSERT_TRUE(ParseTrackPositions(text, "t.json", &p).ok());
  ASSERT_EQ(p.size(), 1u);
  EXPECT_EQ(p.at("frame_0000.png"), Eigen::Vector3d(0.1, -0.2, 0.3));
}

TEST(TrackReport, BadInputNamesTheProblem) {
  std::map<std::string, Eigen::Vector3d> p;
  for (const char* text :
       {"", "[]", "{\"frames\": 3}", "not json",
        R"({"frames": [{"file": "a.png", "position_in_cam_m": [1, 2]}]})",
        R"({"frames": [{"file": "a.png", "position_in_cam_m": [1, "x", 3]}]})",
        R"({"frames": [{"file": "a.png", "position_in_cam_m": [1, 2, 1e999]}]})"}) {
    const Status s = ParseTrackPositions(text, "t.json", &p);
    EXPECT_EQ(s.code(), StatusCode::kInvalidInput) << text;
    EXPECT_NE(s.message().find("t.json"), std::string::npos) << s.message();
  }
}

}  // namespace
}  // namespace pif
