// Mirror geometry, ray intersection and the Ceres light refinement against analytic ground truth.
#include <ceres/gradient_checker.h>
#include <ceres/sphere_manifold.h>
#include <gtest/gtest.h>

#include <cmath>

#include "geometry/mirror_sphere.h"
#include "pif/util/random.h"
#include "tracker/light_solver.h"
#include "tracker/triangulate.h"

namespace pif {
namespace {

constexpr double kDeg = M_PI / 180.0;
constexpr double kExactTol = 1e-9;  // closed-form round trips: double rounding only
constexpr double kFocalPx = 1400;   // a 1920x1080 camera with a ~70 deg horizontal field

double AngleDeg(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::atan2(a.cross(b).norm(), a.dot(b)) / kDeg;
}

// Four spheres 0.9 m in front of the camera, spread over the field.
std::vector<MirrorSphere> FourSpheres() {
  return {{{-0.25, -0.12, 0.9}, 0.03},
          {{0.25, -0.12, 0.95}, 0.03},
          {{-0.2, 0.15, 0.85}, 0.025},
          {{0.22, 0.14, 0.9}, 0.025}};
}

ViewModel Perspective() { return {false, kFocalPx, kFocalPx}; }

// The exact observation of a light on a sphere (undistorted image coordinates).
HighlightObservation Observe(const MirrorSphere& s, const Eigen::Vector3d& light, double sigma_px,
                             Rng* rng) {
  const std::optional<Eigen::Vector2d> xy = PredictHighlight(s, Perspective(), light, false);
  EXPECT_TRUE(xy.has_value());
  HighlightObservation o;
  o.sphere = s;
  o.image_xy = xy.value_or(Eigen::Vector2d::Zero());
  if (rng) {
    o.image_xy += Eigen::Vector2d(rng->Normal(), rng->Normal()) * sigma_px / kFocalPx;
  }
  o.sigma_px = sigma_px > 0 ? sigma_px : 0.3;
  return o;
}

TEST(MirrorGeometry, ForwardAndInverseModelsAgree) {
  Rng rng(7);
  for (int i = 0; i < 200; ++i) {
    const MirrorSphere s{{rng.Uniform(-0.3, 0.3), rng.Uniform(-0.2, 0.2), rng.Uniform(0.6, 1.2)},
                         rng.Uniform(0.01, 0.05)};
    const Eigen::Vector3d light =
        s.center_in_cam +
        Eigen::Vector3d(rng.Uniform(-1, 1), rng.Uniform(-1, 1), rng.Uniform(-1.2, -0.1));
    const MirrorPointSolution m =
        SolveMirrorPoint(s, RayEnd::Point(Eigen::Vector3d::Zero()), RayEnd::Point(light));
    if (m.status != MirrorPointStatus::kOk) continue;
    const std::optional<MirrorReflection> r =
        ReflectViewRay(Eigen::Vector3d::Zero(), m.point_in_cam, s);
    ASSERT_TRUE(r);
    EXPECT_LT((r->point_in_cam - m.point_in_cam).norm(), kExactTol);
    EXPECT_LT(AngleDeg(r->light_dir_in_cam, light - m.point_in_cam), 1e-6);
  }
}

TEST(MirrorGeometry, DirectionalLightAndOrthographicEye) {
  const MirrorSphere s{{0, 0, 0}, 1.0};
  const Eigen::Vector3d d = Eigen::Vector3d(0.3, -0.4, -1).normalized();
  const MirrorPointSolution m =
      SolveMirrorPoint(s, RayEnd::Direction(-Eigen::Vector3d::UnitZ()), RayEnd::Direction(d));
  ASSERT_EQ(m.status, MirrorPointStatus::kOk);
  // Orthographic: the normal bisects the view-back direction and the light direction.
  EXPECT_LT(AngleDeg(m.normal_in_cam, d - Eigen::Vector3d::UnitZ()), 1e-6);
  const Eigen::Vector3d l = OrthographicLightDir(m.point_in_cam.head<2>(), {0, 0}, 1.0);
  EXPECT_LT(AngleDeg(l, d), 1e-6);
}

TEST(MirrorGeometry, OrthographicShortcutIsOffByTheSphereAngle) {
  // A sphere 17 deg off the optical axis: the shortcut misses by about that angle.
  const MirrorSphere s{{0.3, 0, 1.0}, 0.03};
  const Eigen::Vector3d light = s.center_in_cam + Eigen::Vector3d(-0.2, -0.6, -0.8) * 2;
  const Eigen::Vector2d xy = *PredictHighlight(s, Perspective(), light, false);
  const Eigen::Vector2d c_px = kFocalPx * s.center_in_cam.head<2>() / s.center_in_cam.z();
  const double r_px = kFocalPx * s.radius / s.center_in_cam.z();
  const Eigen::Vector3d ortho = OrthographicLightDir(kFocalPx * xy, c_px, r_px);
  const double off_axis_deg = AngleDeg(s.center_in_cam, Eigen::Vector3d::UnitZ());
  const double err = AngleDeg(ortho, light - s.center_in_cam);
  EXPECT_GT(err, 0.5 * off_axis_deg);
  EXPECT_LT(err, 1.5 * off_axis_deg);
  const std::optional<MirrorReflection> r = ReflectObservation({s, xy, 0.3}, Perspective());
  ASSERT_TRUE(r);
  EXPECT_LT(AngleDeg(r->light_dir_in_cam, light - r->point_in_cam), 1e-6);
}

TEST(MirrorGeometry, LightBehindTheSphereHasNoVisibleHighlight) {
  const MirrorSphere s{{0, 0, 1.0}, 0.03};
  const MirrorPointSolution m =
      SolveMirrorPoint(s, RayEnd::Point(Eigen::Vector3d::Zero()), RayEnd::Point({0, 0, 3.0}));
  EXPECT_NE(m.status, MirrorPointStatus::kOk);
}

TEST(MirrorGeometry, HighlightNearTheRimStillInverts) {
  // A light almost behind the sphere: the highlight sits a few degrees inside the limb.
  const MirrorSphere s{{0, 0, 1.0}, 0.03};
  const Eigen::Vector3d light(0.6, 0, 1.8);  // 143 deg from the eye direction
  const MirrorPointSolution m =
      SolveMirrorPoint(s, RayEnd::Point(Eigen::Vector3d::Zero()), RayEnd::Point(light));
  ASSERT_EQ(m.status, MirrorPointStatus::kOk);
  EXPECT_GT(m.t_rad / kDeg, 60);  // near the rim
  const std::optional<MirrorReflection> r =
      ReflectViewRay(Eigen::Vector3d::Zero(), m.point_in_cam, s);
  ASSERT_TRUE(r);
  EXPECT_LT(AngleDeg(r->light_dir_in_cam, light - m.point_in_cam), 1e-5);
}

TEST(Triangulate, ExactRaysMeetAtThePoint) {
  const Eigen::Vector3d p(0.1, -0.7, 0.2);
  std::vector<Ray3> rays;
  for (const MirrorSphere& s : FourSpheres())
    rays.push_back({s.center_in_cam, p - s.center_in_cam});
  const RayIntersection x = IntersectRays(rays);
  ASSERT_TRUE(x.ok);
  EXPECT_LT((x.point - p).norm(), kExactTol);
  EXPECT_LT(x.rms_distance, kExactTol);
  EXPECT_GT(x.min_ray_t, 0);
}

TEST(Triangulate, CollinearRaysAreDegenerate) {
  const Eigen::Vector3d u(0.2, -0.9, -0.3);
  const RayIntersection x = IntersectRays({{{0, 0, 1}, u}, {Eigen::Vector3d(0, 0, 1) + u, u}});
  EXPECT_FALSE(x.ok);
  EXPECT_FALSE(IntersectRays({{{0, 0, 1}, u}}).ok);
}

TEST(SolveLight, ExactHighlightsGiveTheExactPosition) {
  const Eigen::Vector3d light(0.3, -0.8, 0.3);
  std::vector<HighlightObservation> obs;
  for (const MirrorSphere& s : FourSpheres()) obs.push_back(Observe(s, light, 0, nullptr));
  const LightEstimate e = SolveLight(obs, Perspective(), LightSolveOptions());
  ASSERT_TRUE(e.ok) << e.note;
  EXPECT_EQ(e.model, LightModel::kPoint);
  EXPECT_LT((e.position_in_cam - light).norm(), 1e-7);
  EXPECT_LT(e.rms_px, 1e-5);
}

TEST(SolveLight, LightBehindTheCamera) {
  const Eigen::Vector3d light(0.1, -0.3, -0.5);  // z < 0: behind the camera plane
  std::vector<HighlightObservation> obs;
  for (const MirrorSphere& s : FourSpheres()) obs.push_back(Observe(s, light, 0, nullptr));
  const LightEstimate e = SolveLight(obs, Perspective(), LightSolveOptions());
  ASSERT_TRUE(e.ok) << e.note;
  EXPECT_LT((e.position_in_cam - light).norm(), 1e-6);
}

TEST(SolveLight, NoiseGivesAnHonestUncertainty) {
  // Monte Carlo: the reported position std matches the scatter of the estimates.
  constexpr double kSigmaPx = 0.3;
  constexpr double kStdRatioTol = 0.35;  // 200 trials: the RMS of a std estimate is ~5-10 %
  const Eigen::Vector3d light(-0.2, -0.7, 0.1);
  Rng rng(3);
  double sq_err = 0, sq_std = 0, sq_dir = 0, sq_dir_std = 0;
  const int n = 200;
  for (int i = 0; i < n; ++i) {
    std::vector<HighlightObservation> obs;
    for (const MirrorSphere& s : FourSpheres()) obs.push_back(Observe(s, light, kSigmaPx, &rng));
    const LightEstimate e = SolveLight(obs, Perspective(), LightSolveOptions());
    ASSERT_TRUE(e.ok && e.model == LightModel::kPoint);
    sq_err += (e.position_in_cam - light).squaredNorm();
    sq_std += std::pow(e.position_std_mm * 1e-3, 2);
    sq_dir += std::pow(AngleDeg(e.dir_in_cam, light - e.reference_in_cam), 2);
    sq_dir_std += e.dir_std_deg * e.dir_std_deg;
  }
  EXPECT_NEAR(std::sqrt(sq_err / sq_std), 1.0, kStdRatioTol);
  EXPECT_NEAR(std::sqrt(sq_dir / sq_dir_std), 1.0, kStdRatioTol);
}

TEST(SolveLight, CollinearSpheresFallBackToADirection) {
  // The light on the line through two sphere centres: both reflected rays lie on that line.
  const MirrorSphere a{{-0.1, 0, 1.0}, 0.03}, b{{0.1, -0.05, 1.1}, 0.03};
  const Eigen::Vector3d u = (a.center_in_cam - b.center_in_cam).normalized();
  const Eigen::Vector3d light = a.center_in_cam + 0.8 * u;
  std::vector<HighlightObservation> obs = {Observe(a, light, 0, nullptr),
                                           Observe(b, light, 0, nullptr)};
  const LightEstimate e = SolveLight(obs, Perspective(), LightSolveOptions());
  ASSERT_TRUE(e.ok);
  EXPECT_EQ(e.model, LightModel::kDirectional) << e.note;
  // A directional fit to a near light is a compromise; it still points within a few degrees.
  EXPECT_LT(AngleDeg(e.dir_in_cam, u), 5.0);
}

TEST(SolveLight, OneSphereIsDirectional) {
  const MirrorSphere s = FourSpheres()[0];
  const Eigen::Vector3d d = Eigen::Vector3d(0.2, -0.8, -0.5).normalized();
  HighlightObservation o;
  o.sphere = s;
  o.image_xy = *PredictHighlight(s, Perspective(), d, true);
  const LightEstimate e = SolveLight({o}, Perspective(), LightSolveOptions());
  ASSERT_TRUE(e.ok);
  EXPECT_EQ(e.model, LightModel::kDirectional);
  EXPECT_LT(AngleDeg(e.dir_in_cam, d), 1e-6);
  EXPECT_GT(e.dir_std_deg, 0);
}

TEST(SolveLight, NoObservationsIsNotOk) {
  const LightEstimate e = SolveLight({}, Perspective(), LightSolveOptions());
  EXPECT_FALSE(e.ok);
  EXPECT_EQ(e.note, "no highlight");
}

TEST(SolveLight, RobustLossResistsOneWrongHighlight) {
  const Eigen::Vector3d light(0.3, -0.8, 0.3);
  std::vector<HighlightObservation> obs;
  for (const MirrorSphere& s : FourSpheres()) obs.push_back(Observe(s, light, 0, nullptr));
  obs[2].image_xy += Eigen::Vector2d(4, -3) / kFocalPx;  // a 5 px outlier
  const LightEstimate e = SolveLight(obs, Perspective(), LightSolveOptions());
  ASSERT_TRUE(e.ok);
  EXPECT_GT(e.residual_px[2], 3.0);  // the outlier stands out in its residual
}

TEST(SolveLight, OrthographicView) {
  const ViewModel ortho{true, 1000, 1000};
  const MirrorSphere s{{0.01, -0.02, 0}, 0.05};
  const Eigen::Vector3d d = Eigen::Vector3d(-0.5, -0.3, -0.8).normalized();
  HighlightObservation o;
  o.sphere = s;
  o.image_xy = *PredictHighlight(s, ortho, d, true);
  const LightEstimate e = SolveLight({o}, ortho, LightSolveOptions());
  ASSERT_TRUE(e.ok);
  EXPECT_LT(AngleDeg(e.dir_in_cam, d), 1e-6);
}

TEST(HighlightResidual, GradientsMatchNumericDifferentiation) {
  const ceres::NumericDiffOptions nd;
  for (bool inf : {false, true}) {
    const MirrorSphere s = FourSpheres()[1];
    const Eigen::Vector3d light =
        inf ? Eigen::Vector3d(0.3, -0.7, -0.6).normalized() : Eigen::Vector3d(0.2, -0.6, 0.4);
    HighlightObservation o;
    o.sphere = s;
    o.image_xy = *PredictHighlight(s, Perspective(), light, inf) + Eigen::Vector2d(1e-3, -2e-3);
    std::unique_ptr<ceres::CostFunction> cost(HighlightResidual::Create(o, Perspective(), inf));
    ceres::SphereManifold<3> sphere_manifold;
    std::vector<const ceres::Manifold*> manifolds = {inf ? &sphere_manifold : nullptr};
    ceres::GradientChecker checker(cost.get(), &manifolds, nd);
    double x[3] = {light.x(), light.y(), light.z()};
    double* params[] = {x};
    ceres::GradientChecker::ProbeResults results;
    EXPECT_TRUE(checker.Probe(params, 1e-6, &results)) << results.error_log;
  }
}

}  // namespace
}  // namespace pif
