// Tests of the SH basis: golden values and conventions, fast path against the reference, high
// order against 50-digit values, poles, and orthonormality under exact quadrature.
#include "pif/sh.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "pif/util/random.h"

namespace pif {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kGoldenTol = 1e-15;      // golden values are given to 17 digits; |Y| <= 1 here
constexpr double kFastDoubleTol = 1e-14;  // two recurrences in double, l <= 8: a few ulps
constexpr double kFastFloatTol = 3e-6;    // float32 recurrence, l <= 8, |Y| <= 1.6
constexpr double kHighOrderTol = 1e-12;   // relative to sup|Y_l| = sqrt((2l+1)/4π), l <= 100
constexpr double kGramTol = 1e-12;        // Gauss–Legendre x uniform-φ is exact for l <= 30

Eigen::Vector3d RandomUnit(Rng& rng) {
  const double z = rng.Uniform(-1.0, 1.0);
  const double phi = rng.Uniform(0.0, 2.0 * kPi);
  const double s = std::sqrt(1.0 - z * z);
  return {s * std::cos(phi), s * std::sin(phi), z};
}

std::vector<double> Eval(int lmax, const Eigen::Vector3d& d) {
  std::vector<double> v(ShCount(lmax));
  EvalSh(lmax, d, v.data());
  return v;
}

std::vector<double> EvalRef(int lmax, const Eigen::Vector3d& d) {
  std::vector<double> v(ShCount(lmax));
  EvalShReference(lmax, d, v.data());
  return v;
}

TEST(ShBasis, GoldenConventions) {
  for (auto eval : {Eval, EvalRef}) {
    const std::vector<double> x = eval(1, {1, 0, 0});
    const std::vector<double> y = eval(1, {0, 1, 0});
    const std::vector<double> z = eval(1, {0, 0, 1});
    EXPECT_NEAR(x[ShIndex(0, 0)], 0.28209479177387814, kGoldenTol);
    EXPECT_NEAR(x[ShIndex(1, 1)], -0.4886025119029199, kGoldenTol);  // CS phase at +x
    EXPECT_NEAR(y[ShIndex(1, -1)], -0.4886025119029199, kGoldenTol);
    EXPECT_NEAR(z[ShIndex(1, 0)], 0.4886025119029199, kGoldenTol);
    EXPECT_NEAR(x[ShIndex(1, -1)], 0.0, kGoldenTol);
  }
}

TEST(ShBasis, EnokiVectorAtNormalized123) {
  // enoki's documented output of Sloan's code at normalize(1, 2, 3), 6 digits.
  const double expected[9] = {0.282095,  -0.261169, 0.391754,  -0.130585, 0.156078,
                              -0.468235, 0.292864,  -0.234118, -0.117059};
  constexpr double kSixDigitTol = 6e-7;  // the reference vector is printed to 6 decimals
  const Eigen::Vector3d d = Eigen::Vector3d(1, 2, 3).normalized();
  const std::vector<double> v = Eval(2, d);
  const std::vector<double> r = EvalRef(2, d);
  for (int k = 0; k < 9; ++k) {
    EXPECT_NEAR(v[k], expected[k], kSixDigitTol) << "k=" << k;
    EXPECT_NEAR(r[k], expected[k], kSixDigitTol) << "k=" << k;
  }
}

TEST(ShBasis, FastMatchesReferenceUpToFastLmax) {
  Rng rng(11);
  for (int trial = 0; trial < 200; ++trial) {
    const Eigen::Vector3d d = RandomUnit(rng);
    for (int lmax = 0; lmax <= kShFastLmax; ++lmax) {
      const std::vector<double> v = Eval(lmax, d);
      const std::vector<double> r = EvalRef(lmax, d);
      std::vector<float> f(ShCount(lmax));
      EvalSh(lmax, Eigen::Vector3f(d.cast<float>()), f.data());
      for (int k = 0; k < ShCount(lmax); ++k) {
        ASSERT_NEAR(v[k], r[k], kFastDoubleTol) << "lmax=" << lmax << " k=" << k;
        ASSERT_NEAR(f[k], r[k], kFastFloatTol) << "lmax=" << lmax << " k=" << k;
      }
    }
  }
}

struct Golden {
  Eigen::Vector3d dir;
  int l, m;
  double value;
};

TEST(ShBasis, HighOrderAgainstFiftyDigitValues) {
  // From tests/pif/golden/sh_golden.py (mpmath, 50 digits, factorials in exact arithmetic).
  const Eigen::Vector3d d123 = Eigen::Vector3d(1, 2, 3).normalized();
  const Eigen::Vector3d dtilt = Eigen::Vector3d(0.3, -0.5, 0.2).normalized();
  const Eigen::Vector3d dpole(std::sin(1e-3), 0.0, std::cos(1e-3));
  const Golden cases[] = {
      {d123, 30, 0, 0.40943221128955292},      {d123, 30, 17, -0.79025761290503358},
      {d123, 30, -29, -1.2971675753981231e-6}, {d123, 30, 30, -4.4198563723439752e-8},
      {dtilt, 60, 0, 0.13615733984563625},     {dtilt, 60, 35, -0.014493403710722035},
      {dtilt, 60, -60, 0.03560207866330786},   {d123, 60, -7, 0.42361516549940101},
      {dtilt, 100, 0, -0.07179960495615841},   {dtilt, 100, 50, 0.14708665838138974},
      {dtilt, 100, -85, -0.23325739704908307}, {d123, 100, 100, -4.2721514654464242e-23},
      {dpole, 30, 3, -1.8329898453659058e-6},  {dpole, 60, 1, -0.13268280045274425},
  };
  for (const Golden& g : cases) {
    const double scale = std::sqrt((2.0 * g.l + 1.0) / (4.0 * kPi));
    const int k = ShIndex(g.l, g.m);
    EXPECT_NEAR(Eval(g.l, g.dir)[k], g.value, kHighOrderTol * scale) << g.l << "," << g.m;
    EXPECT_NEAR(EvalRef(g.l, g.dir)[k], g.value, kHighOrderTol * scale) << g.l << "," << g.m;
  }
}

TEST(ShBasis, HighOrderFastMatchesReferenceAndIsNeverSilentlyZero) {
  Rng rng(12);
  for (int lmax : {30, 60, 100}) {
    const double scale = std::sqrt((2.0 * lmax + 1.0) / (4.0 * kPi));
    for (int trial = 0; trial < 5; ++trial) {
      const Eigen::Vector3d d = RandomUnit(rng);
      const std::vector<double> v = Eval(lmax, d);
      const std::vector<double> r = EvalRef(lmax, d);
      for (int k = 0; k < ShCount(lmax); ++k) {
        ASSERT_TRUE(std::isfinite(v[k]));
        ASSERT_NEAR(v[k], r[k], kHighOrderTol * scale) << "lmax=" << lmax << " k=" << k;
      }
    }
  }
  // The factorial route gives exactly 0 at l + |m| >= 171; the recurrence must not.
  const Eigen::Vector3d equator(1.0, 0.0, 0.0);
  const std::vector<double> v = Eval(100, equator);
  EXPECT_GT(std::abs(v[ShIndex(100, 100)]), 0.1);
  EXPECT_GT(std::abs(v[ShIndex(100, 80)]), 1e-3);
}

TEST(ShBasis, PolesAreExactAndFinite) {
  for (int lmax : {4, 8, 30}) {
    for (double sign : {1.0, -1.0}) {
      for (auto eval : {Eval, EvalRef}) {
        const std::vector<double> v = eval(lmax, {0.0, 0.0, sign});
        for (int l = 0; l <= lmax; ++l) {
          const double expected = std::sqrt((2.0 * l + 1.0) / (4.0 * kPi)) * std::pow(sign, l);
          EXPECT_NEAR(v[ShIndex(l, 0)], expected, 1e-13 * std::abs(expected));
          for (int m = 1; m <= l; ++m) {
            EXPECT_EQ(v[ShIndex(l, m)], 0.0);
            EXPECT_EQ(v[ShIndex(l, -m)], 0.0);
          }
        }
      }
    }
  }
  // z slightly above 1 (a rounding artefact of normalisation) is clamped, never NaN.
  for (const Eigen::Vector3d& d :
       {Eigen::Vector3d(0, 0, 1 + 1e-16), Eigen::Vector3d(1e-20, 0, 1).normalized(),
        Eigen::Vector3d(0, 0, 1.0000000000000002)}) {
    for (auto eval : {Eval, EvalRef}) {
      const std::vector<double> v = eval(30, d);
      for (double x : v) ASSERT_TRUE(std::isfinite(x));
      EXPECT_NEAR(v[ShIndex(30, 0)], std::sqrt(61.0 / (4.0 * kPi)), 1e-12);
    }
  }
}

TEST(ShBasis, FloatNearPoleKeepsPrecision) {
  // θ = 1e-3: sqrt(1 - z^2) in float would lose ~600x; the Cartesian form has no such loss.
  constexpr double kNearPoleFloatTol = 1e-5;  // sh-numerics.md §6.3
  const double theta = 1e-3;
  const Eigen::Vector3d d(std::sin(theta) * std::cos(0.7), std::sin(theta) * std::sin(0.7),
                          std::cos(theta));
  const std::vector<double> r = EvalRef(8, d);
  std::vector<float> f(ShCount(8));
  EvalSh(8, Eigen::Vector3f(d.cast<float>()), f.data());
  for (int k = 0; k < ShCount(8); ++k) EXPECT_NEAR(f[k], r[k], kNearPoleFloatTol) << k;
}

// Gauss–Legendre nodes and weights on [-1, 1] by Newton's method on P_n (test-local, independent
// of the Fejér weights of pif/sph_grid).
void GaussLegendre(int n, std::vector<double>* x, std::vector<double>* w) {
  x->resize(n);
  w->resize(n);
  for (int i = 0; i < n; ++i) {
    double t = std::cos(kPi * (i + 0.75) / (n + 0.5));
    double dp = 0.0;
    for (int it = 0; it < 100; ++it) {
      double p0 = 1.0, p1 = t;
      for (int k = 2; k <= n; ++k) {
        const double p2 = ((2.0 * k - 1.0) * t * p1 - (k - 1.0) * p0) / k;
        p0 = p1;
        p1 = p2;
      }
      dp = n * (t * p1 - p0) / (t * t - 1.0);
      const double dt = p1 / dp;
      t -= dt;
      if (std::abs(dt) < 1e-16) break;
    }
    (*x)[i] = t;
    (*w)[i] = 2.0 / ((1.0 - t * t) * dp * dp);
  }
}

TEST(ShBasis, GramIsIdentityUnderExactQuadratureToL30) {
  const int lmax = 30;
  std::vector<double> gx, gw;
  GaussLegendre(lmax + 1, &gx, &gw);
  const int n_phi = 2 * lmax + 2;
  std::vector<Eigen::Vector3d> dirs;
  std::vector<double> weights;
  for (size_t i = 0; i < gx.size(); ++i) {
    const double s = std::sqrt(1.0 - gx[i] * gx[i]);
    for (int j = 0; j < n_phi; ++j) {
      const double phi = 2.0 * kPi * j / n_phi;
      dirs.emplace_back(s * std::cos(phi), s * std::sin(phi), gx[i]);
      weights.push_back(gw[i] * 2.0 * kPi / n_phi);
    }
  }
  Eigen::MatrixXd a = ShBasisMatrix(lmax, dirs);
  const Eigen::VectorXd sw =
      Eigen::Map<Eigen::VectorXd>(weights.data(), weights.size()).cwiseSqrt();
  a = sw.asDiagonal() * a;
  Eigen::MatrixXd gram = Eigen::MatrixXd::Zero(a.cols(), a.cols());
  gram.selfadjointView<Eigen::Lower>().rankUpdate(a.transpose());
  gram = gram.selfadjointView<Eigen::Lower>();
  const double err = (gram - Eigen::MatrixXd::Identity(a.cols(), a.cols())).cwiseAbs().maxCoeff();
  EXPECT_LT(err, kGramTol);
}

TEST(ShBasis, BatchMatchesSingleAndHelpers) {
  Rng rng(13);
  std::vector<Eigen::Vector3d> dirs;
  for (int i = 0; i < 7; ++i) dirs.push_back(RandomUnit(rng));
  const Eigen::MatrixXd a = ShBasisMatrix(4, dirs);
  ASSERT_EQ(a.rows(), 7);
  ASSERT_EQ(a.cols(), 25);
  for (int i = 0; i < 7; ++i) {
    const std::vector<double> v = Eval(4, dirs[i]);
    for (int k = 0; k < 25; ++k) EXPECT_EQ(a(i, k), v[k]);
  }
  for (int l = 0; l <= 40; ++l)
    for (int m = -l; m <= l; ++m) ASSERT_EQ(ShBand(ShIndex(l, m)), l);
  EXPECT_THROW(Eval(-1, dirs[0]), std::invalid_argument);
  const Eigen::Vector3d d = ShDirection(0.4, 1.1);
  EXPECT_NEAR(d.norm(), 1.0, 1e-15);
  EXPECT_NEAR(std::acos(d.z()), 0.4, 1e-14);
  EXPECT_NEAR(std::atan2(d.y(), d.x()), 1.1, 1e-14);
}

}  // namespace
}  // namespace pif
