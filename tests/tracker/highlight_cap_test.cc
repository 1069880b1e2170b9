// The highlight cap fitted on the sphere: exact on analytic caps (perspective with distortion,
// orthographic), robust to contour noise, unbiased where the image-plane centre is foreshortened,
// and refusing what is no cap.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>

#include "pif/util/random.h"
#include "tracker/highlight_cap.h"

namespace pif {
namespace {

constexpr double kDeg = M_PI / 180.0;

// A 1080p camera with a real lens' distortion (the bench's synthetic camera, scaled).
Camera TestCamera() {
  Camera c;
  c.width_px = 1920, c.height_px = 1080;
  c.fx_px = c.fy_px = 1680;
  c.cx_px = 959.5, c.cy_px = 539.5;
  c.distortion = {-0.12, 0.05, 0.0005, -0.0003, 0.0};
  return c;
}

const MirrorSphere kSphere{{-0.18, -0.1, 0.62}, 0.03};  // off-axis, 30 mm at 0.65 m

// The unit normal at angle `from_view_deg` from the direction back to the camera, turned by `phi`.
Eigen::Vector3d AxisFromView(const MirrorSphere& s, double from_view_deg, double phi) {
  const Eigen::Vector3d to_eye = -s.center_in_cam.normalized();
  const Eigen::Vector3d e1 = to_eye.unitOrthogonal(), e2 = to_eye.cross(e1);
  const double t = from_view_deg * kDeg;
  return std::cos(t) * to_eye + std::sin(t) * (std::cos(phi) * e1 + std::sin(phi) * e2);
}

// `count` pixels of the rim of the cap of angular radius `radius_deg` around `axis`.
std::vector<Eigen::Vector2d> CapContour(const Camera& cam, const MirrorSphere& s,
                                        const Eigen::Vector3d& axis, double radius_deg, int count) {
  const Eigen::Vector3d e1 = axis.unitOrthogonal(), e2 = axis.cross(e1);
  std::vector<Eigen::Vector2d> px;
  for (int k = 0; k < count; ++k) {
    const double phi = 2 * M_PI * k / count;
    const Eigen::Vector3d n =
        std::cos(radius_deg * kDeg) * axis +
        std::sin(radius_deg * kDeg) * (std::cos(phi) * e1 + std::sin(phi) * e2);
    px.push_back(ProjectToPixel(cam, s.center_in_cam + s.radius * n));
  }
  return px;
}

TEST(HighlightCap, ExactOnAnalyticCapNearTheLimb) {
  constexpr double kTolPx = 1e-6;  // exact model: only the distortion inversion's 1e-12
  const Camera cam = TestCamera();
  for (double from_view : {0.0, 30.0, 55.0, 70.0}) {
    const Eigen::Vector3d axis = AxisFromView(kSphere, from_view, 0.7);
    const std::optional<HighlightCap> cap =
        FitHighlightCap(cam, kSphere, CapContour(cam, kSphere, axis, 6.0, 48));
    ASSERT_TRUE(cap) << from_view;
    const Eigen::Vector2d truth =
        ProjectToPixel(cam, kSphere.center_in_cam + kSphere.radius * axis);
    EXPECT_LT((cap->center_px - truth).norm(), kTolPx) << from_view;
    EXPECT_NEAR(cap->radius_deg, 6.0, 1e-6);
    EXPECT_LT(cap->rms_deg, 1e-6);
  }
}

TEST(HighlightCap, TheImageCentreIsForeshortenedTheCapCentreIsNot) {
  // Near the limb the mean of the contour's pixels misses the cap's centre by more than the
  // tracker's 0.15 px budget; the cap fit does not.
  constexpr double kBiasAtLeastPx = 0.15;
  const Camera cam = TestCamera();
  const Eigen::Vector3d axis = AxisFromView(kSphere, 65.0, 2.0);
  const std::vector<Eigen::Vector2d> contour = CapContour(cam, kSphere, axis, 8.0, 64);
  Eigen::Vector2d mean = Eigen::Vector2d::Zero();
  for (const Eigen::Vector2d& p : contour) mean += p;
  mean /= contour.size();
  const Eigen::Vector2d truth = ProjectToPixel(cam, kSphere.center_in_cam + kSphere.radius * axis);
  EXPECT_GT((mean - truth).norm(), kBiasAtLeastPx);
  const std::optional<HighlightCap> cap = FitHighlightCap(cam, kSphere, contour);
  ASSERT_TRUE(cap);
  EXPECT_LT((cap->center_px - truth).norm(), 1e-6);
}

TEST(HighlightCap, NoisyContour) {
  // 0.05 px contour noise (sub-pixel level crossings on a noisy sensor), 40 points, 5° cap: the
  // centre averages the noise down to ~0.05 / sqrt(40 / 2) px; 0.05 px is a 4-sigma bound.
  constexpr double kNoisePx = 0.05, kTolPx = 0.05;
  const Camera cam = TestCamera();
  Rng rng(7);
  for (int trial = 0; trial < 20; ++trial) {
    const Eigen::Vector3d axis = AxisFromView(kSphere, rng.Uniform(0, 60), rng.Uniform(0, 6.28));
    std::vector<Eigen::Vector2d> contour = CapContour(cam, kSphere, axis, 5.0, 40);
    for (Eigen::Vector2d& p : contour) p += kNoisePx * Eigen::Vector2d(rng.Normal(), rng.Normal());
    const std::optional<HighlightCap> cap = FitHighlightCap(cam, kSphere, contour);
    ASSERT_TRUE(cap);
    const Eigen::Vector2d truth =
        ProjectToPixel(cam, kSphere.center_in_cam + kSphere.radius * axis);
    EXPECT_LT((cap->center_px - truth).norm(), kTolPx) << trial;
  }
}

TEST(HighlightCap, Orthographic) {
  const Camera cam = OrthographicCamera(800, 600, 4000.0);  // 4 px per mm
  const MirrorSphere s{{0.01, -0.02, 0.0}, 0.03};
  const Eigen::Vector3d axis = Eigen::Vector3d(0.5, -0.3, -1.0).normalized();  // faces -z
  const std::optional<HighlightCap> cap = FitHighlightCap(cam, s, CapContour(cam, s, axis, 7, 36));
  ASSERT_TRUE(cap);
  EXPECT_LT((cap->center_px - ProjectToPixel(cam, s.center_in_cam + s.radius * axis)).norm(), 1e-6);
}

TEST(HighlightCap, RefusesWhatIsNoCap) {
  const Camera cam = TestCamera();
  const Eigen::Vector3d axis = AxisFromView(kSphere, 20.0, 1.0);
  // Too few points.
  EXPECT_FALSE(FitHighlightCap(cam, kSphere, CapContour(cam, kSphere, axis, 5.0, 5)));
  // A window's reflection: far larger than a highlight.
  EXPECT_FALSE(FitHighlightCap(cam, kSphere, CapContour(cam, kSphere, axis, 35.0, 60)));
  // Points off the sphere's disc are dropped, leaving too few.
  std::vector<Eigen::Vector2d> off(20, Eigen::Vector2d(5, 5));
  EXPECT_FALSE(FitHighlightCap(cam, kSphere, off));
}

}  // namespace
}  // namespace pif
