// Per-pixel near light: direction, 1/r^2, the spot's cone and the matte normalisation, on the
// table plane and from a depth map, against closed-form geometry.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>

#include "tracker/near_light.h"

namespace pif {
namespace {

constexpr double kDeg = M_PI / 180.0;

Camera SmallCamera() {
  Camera c;
  c.width_px = 64, c.height_px = 48;
  c.fx_px = c.fy_px = 56;
  c.cx_px = 31.5, c.cy_px = 23.5;
  c.distortion = {-0.12, 0.05, 0.0005, -0.0003, 0.0};
  return c;
}

// The table 0.6 m in front of the camera, tilted 30° about x (normal towards the camera side).
Plane TiltedTable() {
  Plane p;
  p.normal_in_cam = Eigen::Vector3d(0, -std::sin(30 * kDeg), -std::cos(30 * kDeg));
  p.distance = 0.6 * std::cos(30 * kDeg);  // the optical axis meets it 0.6 m away
  return p;
}

TEST(NearLight, PointUnderAnIsotropicLight) {
  NearLight light;
  light.position_in_cam = Eigen::Vector3d(0.1, -0.2, 0.3);
  const PointLight p = LightAtPoint(light, Eigen::Vector3d(0.1, -0.2, 0.8));
  EXPECT_NEAR(p.distance_m, 0.5, 1e-12);
  EXPECT_NEAR(p.factor_per_m2, 4.0, 1e-12);  // 1 / 0.5^2
  EXPECT_LT((p.dir_in_cam - Eigen::Vector3d(0, 0, -1)).norm(), 1e-12);
}

TEST(NearLight, NearLightParallaxAcrossTheTable) {
  // The example: at 1 m, points 10 cm apart see the light about 6° apart (atan(0.1)).
  NearLight light;
  light.position_in_cam = Eigen::Vector3d(0, 0, 0);
  const PointLight a = LightAtPoint(light, Eigen::Vector3d(0, 0, 1));
  const PointLight b = LightAtPoint(light, Eigen::Vector3d(0.1, 0, 1));
  const double deg = std::acos(a.dir_in_cam.dot(b.dir_in_cam)) / kDeg;
  EXPECT_NEAR(deg, std::atan(0.1) / kDeg, 1e-9);
  EXPECT_GT(deg, 5.5);
}

TEST(NearLight, SpotConeProfile) {
  SpotCone cone;
  cone.axis_in_cam = Eigen::Vector3d(0, 0, 1);
  std::string why;
  EXPECT_TRUE(cone.Check(&why)) << why;
  auto at = [&](double deg) {
    return cone.Factor(Eigen::Vector3d(std::sin(deg * kDeg), 0, std::cos(deg * kDeg)));
  };
  EXPECT_DOUBLE_EQ(at(0), 1.0);
  EXPECT_DOUBLE_EQ(at(24.9), 1.0);
  EXPECT_DOUBLE_EQ(at(45.1), 0.0);
  EXPECT_GT(at(30), at(40));
  // Half way in cosine is half intensity (the smoothstep's midpoint).
  const double cmid = 0.5 * (std::cos(25 * kDeg) + std::cos(45 * kDeg));
  EXPECT_NEAR(cone.Factor(Eigen::Vector3d(std::sqrt(1 - cmid * cmid), 0, cmid)), 0.5, 1e-12);
  cone.inner_deg = 50;
  EXPECT_FALSE(cone.Check(&why));
}

TEST(NearLight, PlaneMapsMatchDepthMapsAndClosedForm) {
  constexpr double kTol = 2e-6;  // float maps of metre-scale values
  const Camera cam = SmallCamera();
  const Plane table = TiltedTable();
  NearLight light;
  light.position_in_cam = Eigen::Vector3d(-0.3, -0.4, 0.2);
  light.cone = SpotCone{Eigen::Vector3d(0.3, 0.5, 0.4).normalized(), 20, 40};
  light.relative_power = 1.7;
  const NearLightMaps on_plane = NearLightMapsOnPlane(cam, table, light);
  // The same surface as a depth map.
  std::vector<float> depth(cam.width_px * cam.height_px, 0.f);
  for (int y = 0; y < cam.height_px; ++y)
    for (int x = 0; x < cam.width_px; ++x) {
      const ViewRay r = PixelToRay(cam, Eigen::Vector2d(x, y));
      const double t = -table.distance / table.normal_in_cam.dot(r.dir_in_cam);
      depth[y * cam.width_px + x] = static_cast<float>(t * r.dir_in_cam.z());
    }
  const NearLightMaps from_depth = NearLightMapsFromDepth(cam, depth, light);
  int checked = 0;
  for (size_t i = 0; i < depth.size(); ++i) {
    ASSERT_GT(on_plane.distance_m[i], 0.f);
    // Closed form at the plane point.
    const int x = static_cast<int>(i % cam.width_px), y = static_cast<int>(i / cam.width_px);
    const ViewRay r = PixelToRay(cam, Eigen::Vector2d(x, y));
    const Eigen::Vector3d p =
        r.dir_in_cam * (-table.distance / table.normal_in_cam.dot(r.dir_in_cam));
    const Eigen::Vector3d l = light.position_in_cam - p;
    const double expect = 1.7 * light.cone->Factor(-l.normalized()) / l.squaredNorm();
    EXPECT_NEAR(on_plane.factor_per_m2[i], expect, kTol * std::max(1.0, expect));
    EXPECT_NEAR(on_plane.distance_m[i], l.norm(), kTol);
    EXPECT_NEAR(on_plane.dir_x[i], l.normalized().x(), kTol);
    EXPECT_NEAR(from_depth.factor_per_m2[i], on_plane.factor_per_m2[i],
                1e-4 * std::max(1.0f, on_plane.factor_per_m2[i]));  // float depth rounding
    EXPECT_NEAR(from_depth.dir_z[i], on_plane.dir_z[i], 1e-5);
    checked += expect > 0;
  }
  EXPECT_GT(checked, 100);  // the cone lights a good part of the table
}

TEST(NearLight, HorizonAndMissingDepthGiveNoLight) {
  const Camera cam = SmallCamera();
  Plane wall;  // a plane seen edge-on from the top half of the image: rays above miss it
  wall.normal_in_cam = Eigen::Vector3d(0, -1, 0);
  wall.distance = 0.1;  // y = 0.1 m below the camera
  NearLight light;
  light.position_in_cam = Eigen::Vector3d(0, 0, 0.5);
  const NearLightMaps m = NearLightMapsOnPlane(cam, wall, light);
  EXPECT_EQ(m.factor_per_m2[0], 0.f);  // top-left: above the horizon
  EXPECT_GT(m.factor_per_m2[(cam.height_px - 1) * cam.width_px], 0.f);  // bottom-left: on it
  std::vector<float> depth(cam.width_px * cam.height_px, NAN);
  depth[5] = 0.7f;
  const NearLightMaps d = NearLightMapsFromDepth(cam, depth, light);
  EXPECT_EQ(d.factor_per_m2[4], 0.f);
  EXPECT_GT(d.factor_per_m2[5], 0.f);
  EXPECT_THROW(NearLightMapsFromDepth(cam, std::vector<float>(3, 1.f), light),
               std::invalid_argument);
}

TEST(NearLight, RelativePowerFromTheMatteSphere) {
  NearLight light;
  light.position_in_cam = Eigen::Vector3d(0, 0, 0);
  const Eigen::Vector3d matte(0, 0, 0.6);
  // Isotropic: the ratio of the matte intensities.
  EXPECT_NEAR(RelativePowerFromMatte(3.0, 1.5, light, matte), 2.0, 1e-12);
  // A cone aimed 35° away from the matte sphere (in its falloff): the matte saw only part of the
  // light's on-axis intensity, so the power is larger by 1 / cone.
  const double a = 35 * kDeg;
  light.cone = SpotCone{Eigen::Vector3d(std::sin(a), 0, std::cos(a)), 25, 45};
  const double cone_at_matte = light.cone->Factor(Eigen::Vector3d(0, 0, 1));
  ASSERT_GT(cone_at_matte, 0.1);
  ASSERT_LT(cone_at_matte, 0.9);
  EXPECT_NEAR(RelativePowerFromMatte(3.0, 1.5, light, matte), 2.0 / cone_at_matte, 1e-12);
  // Outside the cone nothing can be said.
  light.cone->axis_in_cam = Eigen::Vector3d(1, 0, 0);
  EXPECT_EQ(RelativePowerFromMatte(3.0, 1.5, light, matte), 0.0);
  EXPECT_THROW(RelativePowerFromMatte(1, 0, light, matte), std::invalid_argument);
}

}  // namespace
}  // namespace pif
