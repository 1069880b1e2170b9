// Tests of the dataset's own surface: normals from band-1 SH coefficients of Lambertian pixels,
// and the least-squares integration of gradients (a known field recovered, weights respected).
#include "pif/height_field.h"

#include <gtest/gtest.h>

#include <cmath>

#include "pif/sh.h"

namespace pif {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kCgTol = 1e-4;      // CG to 1e-7 relative residual on a 40x30 grid, heights ~1
constexpr double kNormalTol = 1e-5;  // float maps of an exact projection

// Maps whose pixel i holds the SH projection of max(0, n_i . l) (the clamped cosine: band l
// scaled by its zonal factor: π, 2π/3, π/4 for l = 0, 1, 2).
ShMaps LambertMaps(const std::vector<Eigen::Vector3d>& normals) {
  ShMaps maps(static_cast<int>(normals.size()), 1, 3, 2);
  const double zonal[3] = {kPi, 2 * kPi / 3, kPi / 4};
  std::vector<double> y(ShCount(2));
  for (size_t i = 0; i < normals.size(); ++i) {
    EvalSh(2, normals[i], y.data());
    for (int c = 0; c < 3; ++c)
      for (int k = 0; k < ShCount(2); ++k)
        maps.map(c, k)[i] = static_cast<float>((c + 1) * zonal[ShBand(k)] * y[k]);
  }
  return maps;
}

TEST(HeightField, NormalsComeBackFromLambertianCoefficients) {
  const std::vector<Eigen::Vector3d> normals = {
      Eigen::Vector3d::UnitZ(), Eigen::Vector3d(0.3, -0.2, 0.93).normalized(),
      Eigen::Vector3d(-0.6, 0.1, 0.79).normalized(), Eigen::Vector3d(0.0, 0.7, 0.71).normalized()};
  const std::vector<Eigen::Vector3f> got = NormalsFromShMaps(LambertMaps(normals), {});
  for (size_t i = 0; i < normals.size(); ++i)
    EXPECT_LT((got[i].cast<double>() - normals[i]).norm(), kNormalTol) << i;
  EXPECT_EQ(NormalsFromShMaps(LambertMaps(normals), {1, 0, 1, 1})[1], Eigen::Vector3f::Zero());
}

TEST(HeightField, AKnownFieldIsRecoveredFromItsDifferences) {
  const int w = 40, h = 30;
  std::vector<double> truth(w * h), gx(w * h, 0), gy(w * h, 0), weight(w * h, 1.0);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) truth[y * w + x] = 0.002 * (x - 20) * (x - 20) + 0.05 * y;
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      if (x + 1 < w) gx[y * w + x] = truth[y * w + x + 1] - truth[y * w + x];
      if (y + 1 < h) gy[y * w + x] = truth[(y + 1) * w + x] - truth[y * w + x];
    }
  double mean = 0;
  for (double v : truth) mean += v / truth.size();
  const std::vector<double> got = IntegrateGradients(w, h, gx, gy, weight);
  for (size_t i = 0; i < truth.size(); ++i) EXPECT_NEAR(got[i], truth[i] - mean, kCgTol) << i;
  // A pixel of weight 0 cuts its edges: a wrong gradient there changes nothing.
  weight[5] = 0, gx[5] = 100, gx[4] = 100;
  const std::vector<double> cut = IntegrateGradients(w, h, gx, gy, weight);
  EXPECT_NEAR(cut[100] - cut[101], got[100] - got[101], kCgTol);
  EXPECT_THROW(IntegrateGradients(w, h, gx, {}, weight), std::invalid_argument);
}

}  // namespace
}  // namespace pif
