#include "calibration/internal/limb_edge.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <functional>
#include <numbers>
#include <opencv2/core.hpp>

#include "calibration/spheres/sphere_fit.h"
#include "pif/util/random.h"

namespace pif {
namespace {

constexpr int kSize = 64;              // test image side, pixels
constexpr int kSupersample = 240;      // sub-pixel samples per side of a rim pixel (slow reference)
constexpr int kFitSupersample = 48;    // ...in the fit tests (rim error of the image < 0.01 px)
constexpr int kSmoothSupersample = 8;  // ...of a pixel farther than 2 px from the rim
constexpr double kDeg = std::numbers::pi / 180;

// A radiance along the edge normal: u = signed distance outside the rim, pixels.
using Radiance = std::function<double(double u)>;

// The slow reference: an image of a straight rim through the image centre with outward normal at
// `angle`, each pixel the mean of kSupersample^2 sub-pixel samples, clipped at `clip`.
cv::Mat StraightRim(double angle, double rim_px, const Radiance& radiance, double clip = 1e9,
                    int supersample = kSupersample) {
  const Eigen::Vector2d n(std::cos(angle), std::sin(angle));
  const Eigen::Vector2d c(kSize / 2.0, kSize / 2.0);
  cv::Mat img(kSize, kSize, CV_32FC1);
  for (int y = 0; y < kSize; ++y) {
    for (int x = 0; x < kSize; ++x) {
      const bool near = std::abs(n.dot(Eigen::Vector2d(x, y) - c) - rim_px) < 2;
      const int ss = near ? supersample : kSmoothSupersample;
      double sum = 0;
      for (int j = 0; j < ss; ++j) {
        for (int i = 0; i < ss; ++i) {
          const Eigen::Vector2d p(x - 0.5 + (i + 0.5) / ss, y - 0.5 + (j + 0.5) / ss);
          sum += radiance(n.dot(p - c) - rim_px);
        }
      }
      img.at<float>(y, x) = static_cast<float>(std::min(clip, sum / (ss * ss)));
    }
  }
  return img;
}

// The pixels of `img` in FindLimbEdges's band around the line through the centre along the normal
// at `angle`: their distances along the normal from the centre and values (clipped ones left out).
void BandPixels(const cv::Mat& img, double angle, const LimbEdgeOptions& o, std::vector<double>* u,
                std::vector<double>* value, double clip = 1e9) {
  const Eigen::Vector2d n(std::cos(angle), std::sin(angle)), across(-n.y(), n.x());
  const Eigen::Vector2d c(kSize / 2.0, kSize / 2.0);
  for (int y = 0; y < kSize; ++y) {
    for (int x = 0; x < kSize; ++x) {
      const Eigen::Vector2d d = Eigen::Vector2d(x, y) - c;
      if (d.dot(n) < -o.inside_px || d.dot(n) > o.outside_px || std::abs(d.dot(across)) > o.band_px)
        continue;
      if (img.at<float>(y, x) >= clip) continue;
      u->push_back(d.dot(n));
      value->push_back(img.at<float>(y, x));
    }
  }
}

// The model radiance with coefficients (inside step, sqrt, ramp, outside step, ramp).
Radiance Model(std::array<double, 5> coef) {
  return [coef](double u) {
    const std::array<double, 5> g = LimbProfileBasis::Raw(u);
    double v = 0;
    for (int t = 0; t < 5; ++t) v += coef[t] * g[t];
    return v;
  };
}

TEST(LimbEdge, TabulatedSmoothingMatchesTheSupersampledImage) {
  // The basis (the pixel footprint sampled every 0.02 px, the direction binned) against pixels.
  constexpr double kTol = 2e-3;  // the kernel's tabulation and angle bin, and the reference's own
                                 // sampling (a 0.6 jump over 240 samples: 1.3e-3 at worst)
  const std::array<double, 5> coef = {0.2, 0.5, -0.05, 0.8, 0.02};
  for (double deg : {0.0, 11.0, 30.0, 45.0, 62.0, 90.0, 135.0, 200.0}) {
    const double angle = deg * kDeg;
    const cv::Mat img = StraightRim(angle, 0.3, Model(coef));
    std::vector<double> u, value;
    BandPixels(img, angle, LimbEdgeOptions(), &u, &value);
    ASSERT_GT(u.size(), 8u);
    const LimbProfileBasis basis(angle);
    for (size_t j = 0; j < u.size(); ++j) {
      const std::array<double, 5> a = basis.At(u[j] - 0.3);
      double predicted = 0;
      for (int t = 0; t < 5; ++t) predicted += coef[t] * a[t];
      EXPECT_NEAR(value[j], predicted, kTol) << deg << " deg, u " << u[j];
    }
  }
}

// Fits one straight-rim band with seeded noise; returns the offset error (pixels).
double FitError(double deg, double rim_px, const Radiance& radiance, double noise, Rng* rng,
                double clip = 1e9) {
  const LimbEdgeOptions o;
  const double angle = deg * kDeg;
  cv::Mat img = StraightRim(angle, rim_px, radiance, clip, kFitSupersample);
  for (int y = 0; y < kSize; ++y) {
    for (int x = 0; x < kSize; ++x)
      img.at<float>(y, x) += static_cast<float>(rng->Normal(0, noise));
  }
  std::vector<double> u, value;
  BandPixels(img, angle, o, &u, &value, clip - 3 * noise);
  const std::optional<LimbFit> fit = FitLimbPixels(LimbProfileBasis(angle), u, value, o);
  if (!fit) return 1e9;
  return fit->offset_px - rim_px;
}

TEST(LimbEdge, FindsTheRimOfAStepAShadedLimbAndAKink) {
  // Straight rims at oblique angles (an axis-aligned straight rim repeats one pixel phase in every
  // row; a sphere's curved rim does not, see FindsTheCentreOfAShadedDisc), within half a pixel of
  // the outline as after CollectSphereEdges's rounds, 0.5 % noise. Per case: the bias and RMS of
  // one frame's offset on one line over angles, rims and noise draws.
  constexpr double kBiasTol = 0.02;  // px: the model is exact; what is left is noise (40 fits)
  struct Case {
    const char* name;
    Radiance radiance;
    double rms_tol;  // px: one line's precision at this contrast
  };
  const std::vector<Case> cases = {
      {"step", Model({0.1, 0, 0, 0.7, 0}), 0.02},
      {"step with ramps", Model({0.1, 0, 0.02, 0.7, -0.03}), 0.03},
      {"shaded limb", Model({0.2, 0.4, 0, 0.6, 0.01}), 0.04},
      {"dark limb on brighter table", Model({0.05, 0.35, 0, 0.45, 0}), 0.04},
      {"kink, no step", Model({0.5, 0.3, 0, 0.5, -0.02}), 0.10}};  // a slope change only
  Rng rng(11);
  for (const Case& c : cases) {
    double sum = 0, sum2 = 0;
    int n = 0;
    for (double deg : {23.0, 37.0, 61.0, 113.0, 251.0}) {
      for (double rim : {-0.5, -0.1, 0.0, 0.37}) {
        for (int draw = 0; draw < 2; ++draw) {
          const double e = FitError(deg, rim, c.radiance, 0.005, &rng);
          ASSERT_LT(std::abs(e), 0.5) << c.name << " at " << deg << " deg, rim " << rim;
          sum += e, sum2 += e * e, ++n;
        }
      }
    }
    EXPECT_NEAR(sum / n, 0.0, kBiasTol) << c.name;
    EXPECT_LT(std::sqrt(sum2 / n), c.rms_tol) << c.name;
  }
}

TEST(LimbEdge, ClippedPixelsAreLeftOut) {
  // A bright limb that clips from 2 px inside the rim: the clipped pixels are left out and the
  // rest still pins the rim. A limb clipped up to the rim has no pixels inside: no fit.
  constexpr double kTol = 0.08;  // px: one line, one frame, half the pixels inside left out
  Rng rng(12);
  for (double deg : {17.0, 30.0, 75.0}) {
    for (double rim : {-0.4, 0.2, 0.45}) {
      EXPECT_NEAR(FitError(deg, rim, Model({0.6, 0.25, 0, 0.3, 0}), 0.005, &rng, 0.95), 0.0, kTol)
          << deg << " deg, rim " << rim;
    }
  }
  EXPECT_GT(std::abs(FitError(30.0, 0.0, Model({0.99, 0.6, 0, 0.3, 0}), 0.005, &rng, 1.0)), 1e8);
}

TEST(LimbEdge, DerivativePeakIsBiasedWhereTheModelIsNot) {
  // Why the model exists: on a shaded limb the derivative peak leaves the rim.
  constexpr double kBiasMin = 0.15;  // px: the derivative peak's bias on this limb
  const Radiance limb = Model({0.1, 0.6, 0, 0.3, 0});
  const cv::Mat img = StraightRim(0.0, 0.0, limb);  // the derivative peak on an axis-aligned rim
  Ellipse line;  // a huge circle whose rightmost point is the image centre: a straight rim there
  line.center_px = Eigen::Vector2d(kSize / 2.0 - 1e4, kSize / 2.0);
  line.semi_major_px = line.semi_minor_px = 1e4;
  EdgeOptions e;
  e.rays = 8;  // line 0 is the rightmost point; the others leave the image
  e.search_px = 2.0;
  std::vector<int> lines;
  const std::vector<Eigen::Vector2d> pts = FindSilhouetteEdges(img, line, e, &lines);
  ASSERT_FALSE(pts.empty());
  ASSERT_EQ(lines[0], 0);
  EXPECT_GT(std::abs(pts[0].x() - kSize / 2.0), kBiasMin);
  Rng rng(13);
  constexpr double kTol = 0.01;  // px: noise-free, the model is exact
  EXPECT_NEAR(FitError(20.0, 0.0, limb, 0.0, &rng), 0.0, kTol);
}

TEST(LimbEdge, FindsTheCentreOfAShadedDisc) {
  // A disc of radius 20 px lit from the upper left: Lambertian shading of a sphere's normal.
  constexpr double kTol = 0.04;  // px: one frame; the limb's d / R shading term is not modelled
  constexpr double kDerivativeMin = 0.06;  // px: the derivative peaks' error here (0.10 measured)
  const Eigen::Vector2d c(32.3, 31.8);
  const double r = 20.0;
  const Eigen::Vector3d light = Eigen::Vector3d(-0.6, -0.3, 0.4).normalized();
  cv::Mat img(kSize, kSize, CV_32FC1);
  for (int y = 0; y < kSize; ++y) {
    for (int x = 0; x < kSize; ++x) {
      double sum = 0;
      const int ss = std::abs((Eigen::Vector2d(x, y) - c).norm() - r) < 2 ? 32 : 4;
      for (int j = 0; j < ss; ++j) {
        for (int i = 0; i < ss; ++i) {
          const Eigen::Vector2d d =
              (Eigen::Vector2d(x - 0.5 + (i + 0.5) / ss, y - 0.5 + (j + 0.5) / ss) - c) / r;
          if (d.squaredNorm() >= 1) {
            sum += 0.35;  // table
          } else {
            const Eigen::Vector3d n(d.x(), d.y(), std::sqrt(1 - d.squaredNorm()));
            sum += 0.03 + 0.9 * std::max(0.0, n.dot(light));
          }
        }
      }
      img.at<float>(y, x) = static_cast<float>(sum / (ss * ss));
    }
  }
  Rng rng(14);
  for (int y = 0; y < kSize; ++y) {
    for (int x = 0; x < kSize; ++x) img.at<float>(y, x) += static_cast<float>(rng.Normal(0, 0.005));
  }
  Ellipse guess;
  guess.center_px = c + Eigen::Vector2d(0.4, -0.3);
  guess.semi_major_px = guess.semi_minor_px = r + 0.5;
  const std::vector<LimbEdgePoint> pts = FindLimbEdges({img}, guess, LimbEdgeOptions());
  ASSERT_GT(pts.size(), 200u);  // most lines: the terminator crosses the rim on a few
  std::vector<Eigen::Vector2d> xy;
  for (const LimbEdgePoint& p : pts) xy.push_back(p.point_px);
  const std::optional<Ellipse> e = FitEllipseDirect(xy);
  ASSERT_TRUE(e);
  EXPECT_NEAR((e->center_px - c).norm(), 0.0, kTol);
  EXPECT_NEAR(e->semi_major_px, r, 0.05);
  // The derivative peaks on the same frame, for comparison.
  const std::optional<Ellipse> d = FitEllipseDirect(FindSilhouetteEdges(img, guess, EdgeOptions()));
  ASSERT_TRUE(d);
  std::printf("shaded disc centre error: limb model %.4f px, derivative peaks %.4f px\n",
              (e->center_px - c).norm(), (d->center_px - c).norm());
  EXPECT_GT((d->center_px - c).norm(), kDerivativeMin);
}

TEST(LimbEdge, OptionsAreChecked) {
  LimbEdgeOptions o;
  std::string why;
  EXPECT_TRUE(o.Check(&why));
  o.search_px = 5;
  EXPECT_FALSE(o.Check(&why));
  EXPECT_NE(why.find("search_px"), std::string::npos);
}

}  // namespace
}  // namespace pif
