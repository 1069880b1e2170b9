#include "calibration/board/table_plane.h"

#include <gtest/gtest.h>

#include "pif/util/random.h"

namespace pif {
namespace {

constexpr double kExactDeg = 1e-7;  // degrees; double rounding

Plane TiltedTable() {
  Plane p;
  p.normal_in_cam = Eigen::Vector3d(0, -0.5, -0.8).normalized();
  p.distance = 0.55;
  return p;
}

// Centre of a sphere of radius r resting on `plane` near the point `q`.
Eigen::Vector3d Resting(const Plane& plane, const Eigen::Vector3d& q, double r) {
  const Eigen::Vector3d& n = plane.normal_in_cam;
  return q - (n.dot(q) + plane.distance) * n + r * n;
}

TEST(TablePlane, FromSpheresOfDifferentRadii) {
  const Plane truth = TiltedTable();
  const std::vector<double> radii = {0.02, 0.03, 0.025, 0.04};
  const std::vector<Eigen::Vector3d> q = {
      {-0.1, 0.1, 0.6}, {0.1, 0.1, 0.6}, {0.0, -0.1, 0.7}, {0.12, -0.05, 0.65}};
  std::vector<Eigen::Vector3d> centres;
  for (size_t i = 0; i < q.size(); ++i) centres.push_back(Resting(truth, q[i], radii[i]));
  const std::optional<Plane> got = FitPlaneToSpheres(centres, radii);
  ASSERT_TRUE(got);
  EXPECT_LT(PlaneNormalAngleDeg(*got, truth), kExactDeg);
  EXPECT_NEAR(got->distance, truth.distance, 1e-9);
}

TEST(TablePlane, TooFewOrCollinearSpheres) {
  EXPECT_FALSE(FitPlaneToSpheres({{0, 0, 1}, {1, 0, 1}}, {0.1, 0.1}));
  EXPECT_FALSE(FitPlaneToSpheres({{0, 0, 1}, {1, 0, 1}, {2, 0, 1}}, {0.1, 0.1, 0.1}));
}

TEST(TablePlane, FromBoardPoseAndCamFromTable) {
  Eigen::Isometry3d cam_from_board = Eigen::Isometry3d::Identity();
  cam_from_board.linear() = Eigen::AngleAxisd(2.5, Eigen::Vector3d::UnitX()).toRotationMatrix();
  cam_from_board.translation() = Eigen::Vector3d(-0.1, 0.05, 0.6);
  const Plane p = PlaneFromBoardPose(cam_from_board, 0.003);
  EXPECT_LT(p.normal_in_cam.dot(cam_from_board.translation()), 0);  // faces the camera
  const Eigen::Isometry3d cam_from_table = CamFromTable(p, Eigen::Vector3d(0, 0, 0.6));
  const Eigen::Vector3d origin = cam_from_table.translation();
  EXPECT_NEAR(p.normal_in_cam.dot(origin) + p.distance, 0, 1e-12);  // origin on the table
  EXPECT_NEAR((cam_from_table.linear().col(2) - p.normal_in_cam).norm(), 0, 1e-12);
  EXPECT_NEAR(cam_from_table.linear().determinant(), 1, 1e-12);
  // The board is 3 mm above the table: its origin is at height 0.003 in the table frame.
  const Eigen::Vector3d board_in_table = cam_from_table.inverse() * cam_from_board.translation();
  EXPECT_NEAR(board_in_table.z(), 0.003, 1e-12);
}

}  // namespace
}  // namespace pif
