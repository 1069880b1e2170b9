#include "calibration/internal/sphere_residuals.h"

#include <ceres/gradient_checker.h>
#include <ceres/manifold.h>
#include <gtest/gtest.h>

#include <cmath>
#include <memory>

namespace pif {
namespace {

constexpr double kGradientTol = 1e-7;  // relative; autodiff vs Ridders' extrapolation

// GradientChecker differentiates by Ridders' method; its default first step (1e-2 relative to the
// parameter block's norm, ~6 mm here) steps across the cone's boundary, so start far smaller.
ceres::NumericDiffOptions SmallSteps() {
  ceres::NumericDiffOptions nd;
  nd.ridders_relative_initial_step_size = 1e-4;
  return nd;
}

TEST(SilhouetteResidual, ZeroOnTheCone) {
  const Eigen::Vector3d c(0.1, -0.05, 0.6);
  const double r = 0.025;
  const double a = std::asin(r / c.norm());
  const Eigen::Vector3d axis = c.normalized(), u = axis.unitOrthogonal();
  const Eigen::Vector3d ray = std::cos(a) * axis + std::sin(a) * u;
  double res;
  SilhouetteResidual(ray, 1500)(c.data(), &r, &res);
  EXPECT_NEAR(res, 0, 1e-9);
  const Eigen::Vector3d outside = std::cos(a + 0.001) * axis + std::sin(a + 0.001) * u;
  SilhouetteResidual(outside, 1500)(c.data(), &r, &res);
  EXPECT_NEAR(res, 1.5, 1e-6);  // 1 mrad at 1500 px/rad
}

TEST(SilhouetteResidual, GradientCheck) {
  std::unique_ptr<ceres::CostFunction> f(
      SilhouetteResidual::Create(Eigen::Vector3d(0.2, 0.1, 1.0), 1500));
  Eigen::Vector3d c(0.15, 0.05, 0.62);
  double r = 0.03;
  std::vector<double*> params = {c.data(), &r};
  ceres::NumericDiffOptions nd = SmallSteps();
  ceres::GradientChecker checker(f.get(),
                                 static_cast<std::vector<const ceres::Manifold*>*>(nullptr), nd);
  ceres::GradientChecker::ProbeResults results;
  EXPECT_TRUE(checker.Probe(params.data(), kGradientTol, &results)) << results.error_log;
}

// The eroded residual is the plain one plus the erosion (pixels), with exact derivatives.
TEST(ErodedSilhouetteResidual, AddsTheErosionAndGradientCheck) {
  const Eigen::Vector3d ray(0.2, 0.1, 1.0);
  Eigen::Vector3d c(0.15, 0.05, 0.62);
  double r = 0.03, erosion = 0.8, plain, eroded;
  SilhouetteResidual(ray, 1500)(c.data(), &r, &plain);
  ErodedSilhouetteResidual(ray, 1500)(c.data(), &r, &erosion, &eroded);
  EXPECT_NEAR(eroded, plain + erosion, 1e-12);
  std::unique_ptr<ceres::CostFunction> f(ErodedSilhouetteResidual::Create(ray, 1500));
  std::vector<double*> params = {c.data(), &r, &erosion};
  ceres::NumericDiffOptions nd = SmallSteps();
  ceres::GradientChecker checker(f.get(),
                                 static_cast<std::vector<const ceres::Manifold*>*>(nullptr), nd);
  ceres::GradientChecker::ProbeResults results;
  EXPECT_TRUE(checker.Probe(params.data(), kGradientTol, &results)) << results.error_log;
}

TEST(ContactResidual, ZeroAtContactAndGradientCheck) {
  Eigen::Vector3d n = Eigen::Vector3d(0, -0.6, -0.8);
  double h = 0.5, r = 0.03;
  Eigen::Vector3d c = Eigen::Vector3d(0.1, 0.2, 0.3);
  c += (-h + r - n.dot(c)) * n;  // put the centre r above the plane
  double res;
  ContactResidual(1e-4)(n.data(), &h, c.data(), &r, &res);
  EXPECT_NEAR(res, 0, 1e-9);
  std::unique_ptr<ceres::CostFunction> f(ContactResidual::Create(1e-4));
  ceres::SphereManifold<3> sphere;
  std::vector<const ceres::Manifold*> manifolds = {&sphere, nullptr, nullptr, nullptr};
  std::vector<double*> params = {n.data(), &h, c.data(), &r};
  ceres::NumericDiffOptions nd = SmallSteps();
  ceres::GradientChecker checker(f.get(), &manifolds, nd);
  ceres::GradientChecker::ProbeResults results;
  EXPECT_TRUE(checker.Probe(params.data(), kGradientTol, &results)) << results.error_log;
}

}  // namespace
}  // namespace pif
