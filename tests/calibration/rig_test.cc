#include "calibration/rig.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <nlohmann/json.hpp>

#include "analytic_images.h"
#include "calibration/board/table_plane.h"

namespace pif {
namespace {

Rig SampleRig() {
  Rig rig;
  rig.camera = testing::TestCamera();
  rig.camera.intrinsics_std = {0.5, 0.5, 0.3, 0.3};
  RigSphere s;
  s.kind = SphereKind::kMirror;
  s.center_in_cam = {0.05, -0.02, 0.6};
  s.radius = 0.025;
  s.ellipse = *SphereImageEllipse(rig.camera.K(), s.center_in_cam, s.radius);
  s.center_cov = Eigen::Matrix3d::Identity() * 1e-10;
  rig.spheres.push_back(s);
  s.kind = SphereKind::kMatteWhite;
  s.radius_known = false;
  s.radius_std = 1e-5;
  s.center_in_cam.x() = -0.05;
  rig.spheres.push_back(s);
  RigTable t;
  t.plane.normal_in_cam = Eigen::Vector3d(0, -0.5, -0.8).normalized();
  t.plane.distance = 0.5;
  t.cam_from_table = CamFromTable(t.plane, Eigen::Vector3d(0, 0, 0.6));
  t.source = "spheres";
  t.normal_std_deg = 0.02;
  rig.table = t;
  rig.response.kind = ResponseKind::kPolynomial;
  rig.response.poly = {{0.5, 0.3, 0.2}};
  rig.response.black_level = {0.01};
  rig.matte = MatteReference{1, 3.5};
  return rig;
}

TEST(Rig, JsonRoundTrip) {
  const Rig rig = SampleRig();
  Rig back;
  const Status st = ParseRigJson(RigToJson(rig), &back);
  ASSERT_TRUE(st.ok()) << st.message();
  EXPECT_EQ(RigToJson(back), RigToJson(rig));
  EXPECT_EQ(back.spheres[1].kind, SphereKind::kMatteWhite);
  EXPECT_FALSE(back.spheres[1].radius_known);
  EXPECT_EQ(back.camera.distortion, rig.camera.distortion);
  EXPECT_TRUE(back.table->cam_from_table.isApprox(rig.table->cam_from_table));
  EXPECT_EQ(back.matte->sphere, 1);
}

TEST(Rig, FileRoundTripIsAtomic) {
  const std::string dir = ::testing::TempDir() + "/rig_test";
  std::filesystem::create_directories(dir);
  const std::string path = dir + "/rig.json";
  ASSERT_TRUE(WriteRig(path, SampleRig()).ok());
  Rig back;
  ASSERT_TRUE(ReadRig(path, &back).ok());
  EXPECT_EQ(back.spheres.size(), 2u);
  EXPECT_EQ(ReadRig(dir + "/missing.json", &back).code(), StatusCode::kNotFound);
}

// Each corruption must give InvalidInput naming the field, never a throw.
TEST(Rig, BadFieldsAreNamed) {
  const nlohmann::json good = nlohmann::json::parse(RigToJson(SampleRig()));
  const std::vector<std::pair<std::function<void(nlohmann::json&)>, std::string>> cases = {
      {[](nlohmann::json& j) { j["version"] = 2; }, "version"},
      {[](nlohmann::json& j) { j.erase("camera"); }, "camera"},
      {[](nlohmann::json& j) { j["camera"]["fx_px"] = -1; }, "fx_px"},
      {[](nlohmann::json& j) { j["camera"]["fx_px"] = "big"; }, "fx_px"},
      {[](nlohmann::json& j) {
         j["camera"]["distortion"] = {1, 2};
       },
       "distortion"},
      {[](nlohmann::json& j) { j["spheres"][0]["radius_m"] = 0; }, "radius_m"},
      {[](nlohmann::json& j) { j["spheres"][1]["kind"] = "glass"; }, "spheres[1].kind"},
      {[](nlohmann::json& j) {
         j["table"]["normal_in_cam"] = {0, 0, 2};
       },
       "normal_in_cam"},
      {[](nlohmann::json& j) { j["table"]["cam_from_table"][0] = 5; }, "cam_from_table"},
      {[](nlohmann::json& j) { j["response"]["kind"] = "log"; }, "response.kind"},
      {[](nlohmann::json& j) { j["matte_reference"]["sphere"] = 7; }, "matte_reference"},
      {[](nlohmann::json& j) { j["spheres"] = 3; }, "spheres"},
  };
  for (const auto& [corrupt, field] : cases) {
    nlohmann::json j = good;
    corrupt(j);
    Rig rig;
    const Status st = ParseRigJson(j.dump(), &rig);
    EXPECT_EQ(st.code(), StatusCode::kInvalidInput) << field;
    EXPECT_NE(st.message().find(field), std::string::npos) << st.message();
  }
  Rig rig;
  EXPECT_EQ(ParseRigJson("{not json", &rig).code(), StatusCode::kInvalidInput);
  EXPECT_EQ(ParseRigJson("[]", &rig).code(), StatusCode::kInvalidInput);
}

TEST(Rig, ImageSizeCheck) {
  const Rig rig = SampleRig();
  EXPECT_TRUE(CheckImageSize(rig, 1280, 960).ok());
  const Status st = CheckImageSize(rig, 640, 480);
  EXPECT_EQ(st.code(), StatusCode::kInvalidInput);
  EXPECT_NE(st.message().find("640x480"), std::string::npos);
}

}  // namespace
}  // namespace pif
