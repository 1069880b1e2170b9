#include "calibration/internal/mirror_rim.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <opencv2/core.hpp>

#include "calibration/spheres/sphere_calibration.h"
#include "pif/util/random.h"

namespace pif {
namespace {

constexpr double kNoise = 0.002;  // image units: ~8 counts of 12 bits
// The background next to the rim is extrapolated linearly from 1.5-3.5 px outside: on these
// stripes (curvature ~0.02 / px^2) and shadow edges that leaves ~0.1 px, not averaging out.
constexpr double kMeanOffsetTol = 0.15;   // px
constexpr double kCentreTol = 0.2;        // px
constexpr double kRadiusTol = 0.15;       // px
constexpr double kReflectanceTol = 0.02;  // the profiled R over every 4th line

// An analytic mirror disc over a textured background with moving shadows: outside it each frame
// shows B_f; at δ = r - d inside it R B_f at the same direction, C(phi) sqrt(δ) outside the rim.
// Each pixel is the mean of the signal over an 8 x 8 grid of its square.
struct MirrorScene {
  Eigen::Vector2d centre{61.3, 58.7};
  double radius = 27.2;
  double reflectance = 0.85;

  double Spread(double phi) const { return 9 + 6 * std::cos(phi - 0.4); }

  bool plain = false;  // a smooth background (a gentle gradient per frame) instead

  double Background(int f, const Eigen::Vector2d& q) const {
    if (plain) return 0.3 + 0.05 * f + 0.002 * (std::cos(f) * q.x() + std::sin(f) * q.y());
    const double stripes =
        0.35 + 0.12 * std::sin(0.31 * q.x() + f) * std::cos(0.23 * q.y() - 0.7 * f);
    const double a = 1.1 * f;  // a soft shadow edge, moving with the frame
    const double s = std::cos(a) * (q.x() - 61) + std::sin(a) * (q.y() - 59) - 20 - 2 * f;
    return stripes * (0.35 + 0.65 / (1 + std::exp(-s / 1.5)));
  }

  double Signal(int f, const Eigen::Vector2d& q) const {
    const Eigen::Vector2d d = q - centre;
    const double r = d.norm();
    if (r >= radius) return Background(f, q);
    const Eigen::Vector2d dir = d / r;
    const double u = Spread(std::atan2(d.y(), d.x())) * std::sqrt(radius - r);
    return reflectance * Background(f, centre + dir * (radius + u));
  }

  std::vector<cv::Mat> Render(int frames, Rng* rng) const {
    std::vector<cv::Mat> out;
    constexpr int kSs = 8;
    for (int f = 0; f < frames; ++f) {
      cv::Mat img(120, 124, CV_32FC1);
      for (int y = 0; y < img.rows; ++y) {
        for (int x = 0; x < img.cols; ++x) {
          double sum = 0;
          for (int i = 0; i < kSs * kSs; ++i) {
            const Eigen::Vector2d q(x + (i % kSs + 0.5) / kSs - 0.5,
                                    y + (i / kSs + 0.5) / kSs - 0.5);
            sum += Signal(f, q);
          }
          img.at<float>(y, x) = static_cast<float>(sum / (kSs * kSs) + rng->Normal(0, kNoise));
        }
      }
      out.push_back(img);
    }
    return out;
  }

  // The visible outline a first edge search would give: shrunk and a little off-centre.
  Ellipse Guess() const {
    Ellipse e;
    e.center_px = centre + Eigen::Vector2d(0.3, -0.2);
    e.semi_major_px = e.semi_minor_px = radius - 0.8;
    return e;
  }
};

// The mean signed offset of the rim points from the true circle, and the fitted circle.
void Check(const MirrorScene& scene, const MirrorRimResult& r) {
  ASSERT_GT(r.points.size(), 170u);
  double mean = 0;
  std::vector<Eigen::Vector2d> pts;
  for (const MirrorRimPoint& p : r.points) {
    mean += (p.point_px - scene.centre).norm() - scene.radius;
    pts.push_back(p.point_px);
  }
  EXPECT_NEAR(mean / r.points.size(), 0, kMeanOffsetTol);
  const std::optional<Ellipse> fit = FitEllipseDirect(pts);
  ASSERT_TRUE(fit);
  EXPECT_LT((fit->center_px - scene.centre).norm(), kCentreTol);
  EXPECT_NEAR(0.5 * (fit->semi_major_px + fit->semi_minor_px), scene.radius, kRadiusTol);
}

TEST(MirrorRim, FindsTheRimAndTheReflectance) {
  Rng rng(11);
  const MirrorScene scene;
  const std::vector<cv::Mat> frames = scene.Render(6, &rng);
  MirrorRimOptions options;
  options.rays = 180;
  const MirrorRimResult r = FindMirrorRim(frames, scene.Guess(), options);
  Check(scene, r);
  EXPECT_NEAR(r.reflectance, scene.reflectance, kReflectanceTol);
}

TEST(MirrorRim, GivenReflectance) {
  Rng rng(12);
  MirrorScene scene;
  scene.reflectance = 0.6;
  MirrorRimOptions options;
  options.reflectance = 0.6;
  options.rays = 180;
  const MirrorRimResult r = FindMirrorRim(scene.Render(4, &rng), scene.Guess(), options);
  Check(scene, r);
  EXPECT_EQ(r.reflectance, 0.6);
}

// The hook in CollectSphereEdges: a mirror's outline becomes the ellipse of its fitted rim.
TEST(MirrorRim, CollectSphereEdgesUsesTheRim) {
  Rng rng(13);
  MirrorScene scene;
  scene.plain = true;
  SphereCalibrationOptions options;
  options.mirror_rim = true;
  options.rim.reflectance = scene.reflectance;
  Ellipse e = scene.Guess();
  const std::vector<Eigen::Vector2d> pts =
      CollectSphereEdges(scene.Render(4, &rng), options, &e, SphereKind::kMirror);
  EXPECT_GT(pts.size(), 250u);
  EXPECT_LT((e.center_px - scene.centre).norm(), kCentreTol);
  EXPECT_NEAR(0.5 * (e.semi_major_px + e.semi_minor_px), scene.radius, kRadiusTol);
}

TEST(MirrorRim, RejectsBadInput) {
  MirrorRimOptions options;
  options.reflectance = 1.5;
  std::string why;
  EXPECT_FALSE(options.Check(&why));
  EXPECT_NE(why.find("reflectance"), std::string::npos);
  const std::vector<cv::Mat> frames = {cv::Mat(50, 50, CV_8UC1, cv::Scalar(0))};
  EXPECT_THROW(FindMirrorRim(frames, MirrorScene().Guess(), MirrorRimOptions()),
               std::invalid_argument);
}

}  // namespace
}  // namespace pif
