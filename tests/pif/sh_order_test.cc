// The nested per-order fits (NestedShFit) against a per-order weighted least-squares reference,
// and the per-block order choice on blocks whose true order is known.
#include "pif/sh_order.h"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>

#include "pif/sh.h"
#include "pif/sh_fit.h"
#include "pif/util/random.h"

namespace pif {
namespace {

constexpr double kPi = 3.14159265358979323846;
// Float projections of unit-scale samples against a double reference: a few hundred float
// roundings in the products, relative to the largest coefficient.
constexpr double kFloatRelTol = 1e-4;

std::vector<Eigen::Vector3d> CapLights(int n, double max_theta, uint64_t seed) {
  Rng rng(seed);
  std::vector<Eigen::Vector3d> d;
  for (int i = 0; i < n; ++i) {
    const double z = 1.0 - (1.0 - std::cos(max_theta)) * rng.Uniform();
    const double phi = 2 * kPi * rng.Uniform(), r = std::sqrt(1 - z * z);
    d.emplace_back(r * std::cos(phi), r * std::sin(phi), z);
  }
  return d;
}

TEST(NestedShFit, EveryOrderMatchesItsOwnWeightedLeastSquares) {
  const std::vector<Eigen::Vector3d> lights = CapLights(70, 75 * kPi / 180, 3);
  const int lmax = 4, k = ShCount(lmax);
  const NestedShFit fit(lights, lmax, ShBasisKind::kHemisphereSh, true);
  EXPECT_EQ(fit.supported_lmax(), lmax);
  ShFitOptions wo;
  wo.lmax = 0, wo.max_condition = 0;
  const Eigen::VectorXd w = ShFitter(lights, wo).weights();
  Rng rng(4);
  Eigen::MatrixXf f(70, 5);
  for (int i = 0; i < f.size(); ++i) f.data()[i] = static_cast<float>(rng.Uniform(0, 1));
  Eigen::MatrixXf z;
  Eigen::VectorXf rss_top;
  fit.Project(f, &z, &rss_top);
  BlockOrderStats stats = MakeBlockOrderStats(8, 1, fit);
  AccumulateBlockStats(z, rss_top, 0, 0, 5, 1, &stats);  // 5 pixels of one channel
  const Eigen::MatrixXd basis =
      ShBasisMatrix(lmax, lights) * ShFromBasis(ShBasisKind::kHemisphereSh, lmax);
  for (int l = 0; l <= lmax; ++l) {
    const int kl = ShCount(l);
    const Eigen::MatrixXd a = w.cwiseSqrt().asDiagonal() * basis.leftCols(kl);
    double rss_ref = 0.0;
    for (int col = 0; col < 5; ++col) {
      const Eigen::VectorXd fw = w.cwiseSqrt().asDiagonal() * f.col(col).cast<double>();
      const Eigen::VectorXd ref = a.colPivHouseholderQr().solve(fw);
      rss_ref += (a * ref - fw).squaredNorm();
      std::vector<float> u(k);
      fit.Coefficients(z.col(col).data(), l, u.data());
      for (int j = 0; j < k; ++j) {
        const double want = j < kl ? ref[j] : 0.0;
        EXPECT_NEAR(u[j], want, kFloatRelTol * (1.0 + ref.cwiseAbs().maxCoeff())) << l << " " << j;
      }
    }
    EXPECT_NEAR(stats.rss[l], rss_ref, kFloatRelTol * (1.0 + rss_ref)) << "order " << l;
  }
}

// Images under `lights`: the left half holds an order-1 function, the right half an order-4 one,
// each pixel with its own coefficients, plus Gaussian noise of sigma.
std::vector<PlanarImage> TwoOrderImages(const std::vector<Eigen::Vector3d>& lights, double sigma) {
  constexpr int kW = 32, kH = 16;
  Rng rng(9);
  const Eigen::MatrixXd y = ShBasisMatrix(4, lights);
  std::vector<PlanarImage> images(lights.size(), PlanarImage(kW, kH, 1));
  for (int p = 0; p < kW * kH; ++p) {
    const int order = (p % kW) < kW / 2 ? 1 : 4;
    Eigen::VectorXd c = Eigen::VectorXd::Zero(25);
    for (int j = 0; j < ShCount(order); ++j) c[j] = rng.Normal(0, 0.3) / (1 + ShBand(j));
    c[0] += 1.0;
    const Eigen::VectorXd v = y * c;
    for (size_t i = 0; i < lights.size(); ++i)
      images[i].plane(0)[p] = static_cast<float>(v[i] + rng.Normal(0, sigma));
  }
  return images;
}

TEST(ChooseBlockOrders, FindsEachBlocksOrderAboveTheNoise) {
  const std::vector<Eigen::Vector3d> lights = CapLights(120, 80 * kPi / 180, 5);
  const std::vector<PlanarImage> images = TwoOrderImages(lights, 0.01);
  std::vector<const PlanarImage*> ptrs;
  for (const PlanarImage& im : images) ptrs.push_back(&im);
  const NestedShFit fit(lights, 6, ShBasisKind::kSh, true);
  const NestedProjection proj = ProjectImages(fit, ptrs, 2);
  OrderChoiceOptions o;
  o.lmin = 0, o.lmax = 6;
  const std::vector<uint8_t> orders = ChooseBlockOrders(proj.stats, o);
  ASSERT_EQ(orders.size(), 8u);  // 4 x 2 blocks
  for (int b = 0; b < 8; ++b) EXPECT_EQ(orders[b], (b % 4) < 2 ? 1 : 4) << "block " << b;
  // Each block's coefficients at its order: bands above are 0, the order-1 fit is close.
  const ShMaps c = OrderedCoefficients(fit, proj.z, orders, 2);
  EXPECT_EQ(c.map(0, ShCount(1))[0], 0.0f);
  EXPECT_NE(c.map(0, ShCount(1))[31], 0.0f);
  // A rate term far above the signal leaves every block at lmin.
  o.band_floor = 1e6;
  for (uint8_t l : ChooseBlockOrders(proj.stats, o)) EXPECT_EQ(l, 0);
}

TEST(NestedShFit, RefusesFewerLightsThanCoefficients) {
  EXPECT_THROW(NestedShFit(CapLights(20, 1.0, 1), 4, ShBasisKind::kSh, false),
               std::invalid_argument);
}

// λ by generalised cross-validation: on noisy samples of a glossy lobe the chosen λ's error at
// held-out lights is within 25 % of the best λ of the ladder (the oracle that sees the truth),
// and more noise gets a larger λ.
TEST(ChooseLambdaByGcv, PicksNearTheHeldOutBestAndGrowsWithTheNoise) {
  const std::vector<Eigen::Vector3d> lights = CapLights(60, 75 * kPi / 180, 21);
  const std::vector<Eigen::Vector3d> held = CapLights(200, 70 * kPi / 180, 22);
  auto truth = [](const Eigen::Vector3d& l, int p) {
    const Eigen::Vector3d n = Eigen::Vector3d(0.1 * (p % 4), 0.05 * (p / 4), 1).normalized();
    const double ndh = std::max(0.0, n.dot((l + Eigen::Vector3d::UnitZ()).normalized()));
    return 0.4 * std::max(0.0, n.dot(l)) + 0.3 * std::pow(ndh, 8.0);
  };
  const std::vector<double> ladder = {1e-6, 1e-5, 1e-4, 1e-3, 1e-2, 1e-1};
  ShFitOptions o;
  o.lmax = 6, o.allow_rank_deficient = true, o.max_condition = 0;
  double chosen_at[2] = {0, 0};
  for (int noisy = 0; noisy < 2; ++noisy) {
    Rng rng(30 + noisy);
    std::vector<PlanarImage> images(lights.size(), PlanarImage(8, 8, 1));
    for (size_t i = 0; i < lights.size(); ++i)
      for (int p = 0; p < 64; ++p)
        images[i].plane(0)[p] =
            static_cast<float>(truth(lights[i], p) + rng.Normal(0, noisy ? 0.05 : 0.002));
    std::vector<const PlanarImage*> ptrs;
    for (const PlanarImage& im : images) ptrs.push_back(&im);
    LambdaChoice choice;
    ASSERT_TRUE(ChooseLambdaByGcv(lights, ptrs, o, ladder, 1, &choice).ok());
    EXPECT_EQ(choice.gcv.size(), ladder.size());
    EXPECT_EQ(choice.pixels, 64);
    chosen_at[noisy] = choice.lambda;
    // Held-out RMS of the fit at every λ of the ladder.
    std::vector<double> err;
    double chosen_err = 0;
    for (double lambda : ladder) {
      ShFitOptions at = o;
      at.lambda = lambda;
      ShMaps maps;
      ASSERT_TRUE(FitShMaps(lights, ptrs, at, &maps, nullptr).ok());
      const Eigen::MatrixXd b = ShBasisMatrix(6, held) * ShFromBasis(maps.basis, 6);
      double se = 0;
      for (int p = 0; p < 64; ++p) {
        Eigen::VectorXd u(maps.coeff_count());
        for (int k = 0; k < maps.coeff_count(); ++k) u[k] = maps.map(0, k)[p];
        const Eigen::VectorXd v = b * u;
        for (size_t i = 0; i < held.size(); ++i) se += std::pow(v[i] - truth(held[i], p), 2);
      }
      err.push_back(std::sqrt(se / (64.0 * held.size())));
      if (lambda == choice.lambda) chosen_err = err.back();
    }
    ASSERT_GT(chosen_err, 0) << "the chosen λ is on the ladder";
    EXPECT_LT(chosen_err, 1.25 * *std::min_element(err.begin(), err.end())) << "noisy " << noisy;
  }
  EXPECT_GT(chosen_at[1], chosen_at[0]);
}

}  // namespace
}  // namespace pif
