// The geometry layer's mirror point and ray-sphere distance against independent references kept
// here: the synthetic camera's former bisection on the angle law, and the closed-form chord.
#include "geometry/mirror_sphere.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>

#include "pif/util/random.h"

namespace pif {
namespace {

constexpr double kPointTolM = 1e-12;     // metres: both bisect to ~1e-15 rad on a 5 cm sphere
constexpr double kDistanceTolM = 1e-12;  // metres: double rounding of the quadratic
constexpr double kFrontCos = 0.2;        // lights within ~78 deg of the eye's side of the sphere

// Reference: the point where the angles to the eye and to the light about the normal are equal,
// by bisection on the normal's angle in the plane of eye, centre and light (synth's former copy).
Eigen::Vector3d ReferenceMirrorPoint(const Eigen::Vector3d& c, double r, const Eigen::Vector3d& eye,
                                     const Eigen::Vector3d& light) {
  const Eigen::Vector3d u = (eye - c).normalized();
  const Eigen::Vector3d to_light = light - c;
  const Eigen::Vector3d w = (to_light - to_light.dot(u) * u).normalized();
  const double theta_light = std::atan2(to_light.dot(w), to_light.dot(u));
  auto normal = [&](double th) { return Eigen::Vector3d(std::cos(th) * u + std::sin(th) * w); };
  auto angle = [](const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
    return std::atan2(a.cross(b).norm(), a.dot(b));
  };
  double lo = 0.0, hi = theta_light;
  for (int i = 0; i < 200 && hi - lo > 1e-16; ++i) {
    const double mid = 0.5 * (lo + hi);
    const Eigen::Vector3d n = normal(mid), p = c + r * n;
    (angle(n, eye - p) - angle(n, light - p) < 0.0 ? lo : hi) = mid;
  }
  return c + r * normal(0.5 * (lo + hi));
}

TEST(MirrorSphere, MirrorPointMatchesTheAngleLawReference) {
  Rng rng(3);
  for (int i = 0; i < 300; ++i) {
    // One draw per statement: the order of a call's arguments is unspecified, so draws inside one
    // expression would make other cases in other builds.
    Eigen::Vector3d c, dir;
    for (int k = 0; k < 3; ++k) c[k] = rng.Uniform(-0.3, 0.3);
    c.z() = 0.85 + c.z();  // 0.55 .. 1.15 m in front of the eye
    for (int k = 0; k < 3; ++k) dir[k] = rng.Normal();
    dir.normalize();
    const double r = rng.Uniform(0.01, 0.05);
    const double dist = rng.Uniform(0.2, 2.0);
    const Eigen::Vector3d eye = Eigen::Vector3d::Zero();
    // The light on the eye's side of the sphere: the reference's bracket holds there (behind the
    // sphere the reflection-law point nears the limb, where the two bisections may part).
    if (dir.dot((eye - c).normalized()) < kFrontCos) continue;
    const Eigen::Vector3d light = c + dist * dir;
    const std::optional<Eigen::Vector3d> p = MirrorPoint(c, r, eye, light);
    ASSERT_TRUE(p) << i;
    EXPECT_LT((*p - ReferenceMirrorPoint(c, r, eye, light)).norm(), kPointTolM) << i;
  }
}

TEST(MirrorSphere, NoMirrorPointForALightInsideTheSphere) {
  EXPECT_FALSE(MirrorPoint({0, 0, 1}, 0.05, Eigen::Vector3d::Zero(), {0.01, 0, 1}));
}

TEST(MirrorSphere, RaySphereDistanceIsTheNearestRootInTheInterval) {
  const Eigen::Vector3d c(0.1, -0.05, 1.0);
  const double r = 0.2;
  const Eigen::Vector3d o = Eigen::Vector3d::Zero(), d = c.normalized();
  const double entry = c.norm() - r, exit = c.norm() + r;  // through the centre: the chord
  EXPECT_NEAR(*RaySphereDistance(o, d, c, r), entry, kDistanceTolM);
  EXPECT_NEAR(*RaySphereDistance(o, d, c, r, entry + 1e-6), exit, kDistanceTolM);  // from inside
  EXPECT_FALSE(RaySphereDistance(o, d, c, r, 0, entry - 1e-6));                    // before it
  EXPECT_FALSE(RaySphereDistance(o, -d, c, r));                                    // behind
}

}  // namespace
}  // namespace pif
