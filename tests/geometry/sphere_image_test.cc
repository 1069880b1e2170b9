#include "geometry/sphere_image.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <numbers>

#include "pif/util/random.h"

namespace pif {
namespace {

constexpr double kExactTol = 1e-9;  // relative; double rounding through eigen-decompositions

Eigen::Matrix3d TestK() {
  Eigen::Matrix3d k;
  k << 1500, 0, 640, 0, 1500, 480, 0, 0, 1;
  return k;
}

// Points on the silhouette: rays on the cone of half-angle asin(r/|C|) around C, projected.
std::vector<Eigen::Vector2d> ConePoints(const Eigen::Matrix3d& k, const Eigen::Vector3d& c,
                                        double r, int n) {
  const Eigen::Vector3d axis = c.normalized();
  const Eigen::Vector3d u = axis.unitOrthogonal(), v = axis.cross(u);
  const double a = std::asin(r / c.norm());
  std::vector<Eigen::Vector2d> pts;
  for (int i = 0; i < n; ++i) {
    const double t = 2 * std::numbers::pi * i / n;
    const Eigen::Vector3d d =
        std::cos(a) * axis + std::sin(a) * (std::cos(t) * u + std::sin(t) * v);
    pts.push_back((k * d).hnormalized());
  }
  return pts;
}

TEST(SphereImage, ConePointsLieOnTheImageConic) {
  const Eigen::Vector3d c(0.15, -0.08, 0.6);
  const Eigen::Matrix3d a = SphereImageConic(TestK(), c, 0.025);
  for (const auto& p : ConePoints(TestK(), c, 0.025, 36)) {
    EXPECT_NEAR(p.homogeneous().dot(a * p.homogeneous()), 0, kExactTol);
  }
  const Eigen::Vector2d centre_px = (TestK() * c).hnormalized();
  EXPECT_GT(centre_px.homogeneous().dot(a * centre_px.homogeneous()), 0);  // positive inside
}

TEST(SphereImage, EllipseConicRoundTrip) {
  Ellipse e;
  e.center_px = {320.5, 211.25};
  e.semi_major_px = 63;
  e.semi_minor_px = 61.5;
  e.angle_rad = 0.7;
  const std::optional<Ellipse> back = EllipseFromConic(-3.0 * e.Conic());
  ASSERT_TRUE(back);
  EXPECT_NEAR((back->center_px - e.center_px).norm(), 0, 1e-9);
  EXPECT_NEAR(back->semi_major_px, e.semi_major_px, 1e-9);
  EXPECT_NEAR(back->semi_minor_px, e.semi_minor_px, 1e-9);
  EXPECT_NEAR(back->angle_rad, e.angle_rad, 1e-9);
  for (int i = 0; i < 8; ++i) {
    EXPECT_NEAR(EllipseSampsonDistance(e, e.PointAt(i)), 0, 1e-9);
  }
}

TEST(SphereImage, EllipseCentreIsNotTheProjectedCentre) {
  const Eigen::Vector3d c(0.25, 0.15, 0.6);  // far off axis
  const Ellipse e = *SphereImageEllipse(TestK(), c, 0.03);
  const Eigen::Vector2d proj = (TestK() * c).hnormalized();
  EXPECT_GT((e.center_px - proj).norm(), 0.5);  // the perspective offset is real
  EXPECT_GT(e.semi_major_px, e.semi_minor_px);
}

TEST(SphereImage, ConeFromConicRecoversTheCentre) {
  for (const Eigen::Vector3d& c : {Eigen::Vector3d(0, 0, 0.6), Eigen::Vector3d(0.2, -0.1, 0.55),
                                   Eigen::Vector3d(-0.3, 0.2, 0.9)}) {
    const std::optional<SphereCone> cone =
        SphereConeFromConic(TestK(), SphereImageConic(TestK(), c, 0.025));
    ASSERT_TRUE(cone);
    EXPECT_NEAR((SphereCenterFromCone(*cone, 0.025) - c).norm(), 0, kExactTol * c.norm());
  }
}

TEST(SphereImage, RadiusFromPlane) {
  Plane plane;
  plane.normal_in_cam = Eigen::Vector3d(0, -0.6, -0.8);
  plane.distance = 0.5;
  const double r = 0.0318;
  // A point on the plane (a guess projected onto it), then the centre r above it.
  const Eigen::Vector3d q(0.05, 0.1, 0.5);
  const Eigen::Vector3d p = q - (plane.normal_in_cam.dot(q) + plane.distance) * plane.normal_in_cam;
  const Eigen::Vector3d c = p + r * plane.normal_in_cam;
  const std::optional<SphereCone> cone =
      SphereConeFromConic(TestK(), SphereImageConic(TestK(), c, r));
  ASSERT_TRUE(cone);
  const std::optional<double> got = SphereRadiusOnPlane(*cone, plane);
  ASSERT_TRUE(got);
  EXPECT_NEAR(*got, r, kExactTol);
}

TEST(SphereImage, DirectFitExactAndNoisy) {
  const Eigen::Vector3d c(0.1, 0.05, 0.6);
  const Ellipse truth = *SphereImageEllipse(TestK(), c, 0.025);
  std::vector<Eigen::Vector2d> pts = ConePoints(TestK(), c, 0.025, 100);
  const Ellipse exact = *FitEllipseDirect(pts);
  EXPECT_NEAR((exact.center_px - truth.center_px).norm(), 0, 1e-7);
  EXPECT_NEAR(exact.semi_major_px, truth.semi_major_px, 1e-7);
  Rng rng(3);
  for (auto& p : pts) p += Eigen::Vector2d(rng.Normal(0, 0.1), rng.Normal(0, 0.1));
  const Ellipse noisy = *FitEllipseDirect(pts);
  constexpr double kNoisyTol = 0.05;  // px; 0.1 px noise over 100 points, ~4 sigma
  EXPECT_NEAR((noisy.center_px - truth.center_px).norm(), 0, kNoisyTol);
  EXPECT_FALSE(FitEllipseDirect({{0, 0}, {1, 1}, {2, 2}, {3, 3}}));
}

TEST(SphereImage, BehindOrInsideIsRejected) {
  EXPECT_THROW(SphereImageConic(TestK(), Eigen::Vector3d(0, 0, 0.01), 0.02), std::invalid_argument);
}

}  // namespace
}  // namespace pif
