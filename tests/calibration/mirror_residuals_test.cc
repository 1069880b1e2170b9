#include "calibration/internal/mirror_residuals.h"

#include <gtest/gtest.h>

#include <Eigen/Dense>

#include "pif/util/random.h"

namespace pif::mirror_detail {
namespace {

constexpr int kPixels = 40, kFrames = 7;

// A seeded problem: a reflected table m, a sheen term g, weights in [0.1, 1) with a fifth of the
// entries after the first two frames 0 (clipped), so every pixel keeps some.
struct Problem {
  Eigen::MatrixXd a, m, w;
  Eigen::VectorXd g;
};

Problem RandomProblem(uint64_t seed, double noise) {
  Rng rng(seed);
  Problem p;
  p.m.resize(kPixels, kFrames), p.w.resize(kPixels, kFrames), p.a.resize(kPixels, kFrames);
  p.g.resize(kPixels);
  Eigen::VectorXd c(kPixels), s(kFrames);
  for (int f = 0; f < kFrames; ++f) s(f) = rng.Normal(0, 0.2);
  for (int i = 0; i < kPixels; ++i) {
    p.g(i) = i % 4 == 0 ? 0 : rng.Uniform(0, 0.4);  // a quarter outside the rim: no sheen
    c(i) = rng.Uniform();
    for (int f = 0; f < kFrames; ++f) {
      p.m(i, f) = rng.Uniform();
      p.w(i, f) = f > 1 && rng.Uniform() < 0.2 ? 0 : rng.Uniform(0.1, 1);
    }
  }
  constexpr double kReflectance = 0.85;
  for (int i = 0; i < kPixels; ++i)
    for (int f = 0; f < kFrames; ++f)
      p.a(i, f) = kReflectance * p.m(i, f) + c(i) + s(f) * p.g(i) + rng.Normal(0, noise);
  return p;
}

// The slow reference: weighted least squares over every unknown (R, c per pixel, s per frame)
// at once, by a rank-revealing solve (the s's common offset and the c trade places).
Eigen::MatrixXd DenseResiduals(const Problem& p, bool sheen, double* reflectance) {
  const int unknowns = 1 + kPixels + (sheen ? kFrames : 0);
  Eigen::MatrixXd design = Eigen::MatrixXd::Zero(kPixels * kFrames, unknowns);
  Eigen::VectorXd rhs(kPixels * kFrames);
  for (int i = 0; i < kPixels; ++i) {
    for (int f = 0; f < kFrames; ++f) {
      const int row = i * kFrames + f;
      const double sw = std::sqrt(p.w(i, f));
      design(row, 0) = sw * p.m(i, f);
      design(row, 1 + i) = sw;
      if (sheen) design(row, 1 + kPixels + f) = sw * p.g(i);
      rhs(row) = sw * p.a(i, f);
    }
  }
  const Eigen::VectorXd x = design.completeOrthogonalDecomposition().solve(rhs);
  *reflectance = x(0);
  Eigen::MatrixXd r(kPixels, kFrames);
  for (int i = 0; i < kPixels; ++i) {
    for (int f = 0; f < kFrames; ++f) {
      r(i, f) = p.a(i, f) - x(0) * p.m(i, f) - x(1 + i) - (sheen ? x(1 + kPixels + f) * p.g(i) : 0);
    }
  }
  return r;
}

// The normal equations after eliminating c agree with the dense solve, with and without sheen.
TEST(MirrorResiduals, MatchTheDenseLeastSquares) {
  constexpr double kTol = 1e-9;  // two exact solves of one problem: rounding only
  for (uint64_t seed : {1, 2, 3}) {
    const Problem p = RandomProblem(seed, 0.05);
    for (bool sheen : {false, true}) {
      double r_fast = 0, r_dense = 0;
      const Eigen::MatrixXd fast =
          Residuals(p.a, p.m, sheen ? p.g : Eigen::VectorXd(), p.w, &r_fast);
      const Eigen::MatrixXd dense = DenseResiduals(p, sheen, &r_dense);
      EXPECT_NEAR(r_fast, r_dense, kTol) << seed << " " << sheen;
      // Entries of weight 0 do not constrain the fit; compare those that do.
      const double diff =
          ((fast - dense).array() * (p.w.array() > 0).cast<double>()).abs().maxCoeff();
      EXPECT_LT(diff, kTol) << seed << " " << sheen;
    }
  }
}

// Without noise the sheen is taken up exactly and R recovered; without the sheen term it is not.
TEST(MirrorResiduals, TakeUpASheenPerFrame) {
  constexpr double kExactTol = 1e-9;  // the model holds exactly: rounding only
  const Problem p = RandomProblem(7, 0);
  double reflectance = 0;
  const Eigen::MatrixXd with = Residuals(p.a, p.m, p.g, p.w, &reflectance);
  EXPECT_NEAR(reflectance, 0.85, kExactTol);
  EXPECT_LT((with.array() * p.w.array().sqrt()).abs().maxCoeff(), kExactTol);
  const Eigen::MatrixXd without = Residuals(p.a, p.m, Eigen::VectorXd(), p.w, &reflectance);
  EXPECT_GT((without.array() * p.w.array().sqrt()).abs().maxCoeff(), 0.01);
}

}  // namespace
}  // namespace pif::mirror_detail
