// Tests of the spherical grid: exact quadrature weights, aliasing flags, projection.
#include "pif/sph_grid.h"

#include <gtest/gtest.h>

#include <cmath>

#include "pif/sh.h"
#include "pif/util/random.h"

namespace pif {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kQuadTol = 1e-12;  // exact rules: only rounding of K^2 sums of ~1e3 terms

double GramError(const SphGrid& grid, int lmax, const std::vector<double>& weights) {
  const Eigen::MatrixXd a = ShBasisMatrix(lmax, grid.dirs);
  const Eigen::Map<const Eigen::VectorXd> w(weights.data(), weights.size());
  const Eigen::MatrixXd gram = a.transpose() * w.asDiagonal() * a;
  return (gram - Eigen::MatrixXd::Identity(a.cols(), a.cols())).cwiseAbs().maxCoeff();
}

TEST(SphGrid, WeightsSumToSphere) {
  for (SphGridKind kind :
       {SphGridKind::kFejer, SphGridKind::kDriscollHealy, SphGridKind::kGaussLegendre}) {
    const SphGrid g = MakeSphGrid(16, 20, kind);
    double sum = 0.0;
    for (double w : g.weights) sum += w;
    EXPECT_NEAR(sum, 4.0 * kPi, kQuadTol);
    for (const Eigen::Vector3d& d : g.dirs) EXPECT_NEAR(d.norm(), 1.0, 1e-15);
  }
}

TEST(SphGrid, GramIsIdentityAtTheExactBand) {
  struct Case {
    int n_theta, n_phi;
    SphGridKind kind;
    int expected_lmax;
  };
  const Case cases[] = {{15, 20, SphGridKind::kFejer, 7},
                        {20, 40, SphGridKind::kFejer, 9},
                        {33, 34, SphGridKind::kFejer, 16},
                        {16, 32, SphGridKind::kDriscollHealy, 7},
                        {9, 19, SphGridKind::kGaussLegendre, 8}};
  for (const Case& c : cases) {
    const SphGrid g = MakeSphGrid(c.n_theta, c.n_phi, c.kind);
    ASSERT_EQ(g.MaxExactLmax(), c.expected_lmax);
    EXPECT_TRUE(CheckGridOrder(g, c.expected_lmax).exact);
    EXPECT_LT(GramError(g, c.expected_lmax, g.weights), kQuadTol)
        << c.n_theta << "x" << c.n_phi << " L=" << c.expected_lmax;
  }
}

TEST(SphGrid, NaiveSinWeightsLeakButExactOnesDoNot) {
  // The seed's w = sin θ Δθ Δφ on the 15x20 capture grid leaks ~2 % between coefficients at L=4.
  const SphGrid g = MakeSphGrid(15, 20, SphGridKind::kFejer);
  std::vector<double> naive;
  for (int i = 0; i < g.n_theta; ++i)
    for (int j = 0; j < g.n_phi; ++j)
      naive.push_back(std::sin(g.theta[i]) * (kPi / g.n_theta) * (2.0 * kPi / g.n_phi));
  EXPECT_GT(GramError(g, 4, naive), 1e-2);
  EXPECT_LT(GramError(g, 4, g.weights), kQuadTol);
}

TEST(SphGrid, CoarseGridsAreFlagged) {
  const SphGrid g = MakeSphGrid(15, 20, SphGridKind::kFejer);
  const GridOrderCheck ok = CheckGridOrder(g, 7);
  EXPECT_TRUE(ok.exact);
  EXPECT_TRUE(ok.reason.empty());
  const GridOrderCheck bad = CheckGridOrder(g, 8);
  EXPECT_FALSE(bad.exact);
  EXPECT_EQ(bad.max_exact_lmax, 7);
  EXPECT_NE(bad.reason.find("theta"), std::string::npos);
  EXPECT_GT(GramError(g, 8, g.weights), 1e-3);  // the flag is real: the Gram is off
  const SphGrid thin_phi = MakeSphGrid(15, 8, SphGridKind::kFejer);
  const GridOrderCheck phi = CheckGridOrder(thin_phi, 4);
  EXPECT_FALSE(phi.exact);
  EXPECT_NE(phi.reason.find("n_phi"), std::string::npos);
  EXPECT_GT(GramError(thin_phi, 4, thin_phi.weights), 1e-3);
  EXPECT_THROW(MakeSphGrid(15, 20, SphGridKind::kDriscollHealy), std::invalid_argument);
  EXPECT_THROW(MakeSphGrid(0, 20), std::invalid_argument);
}

TEST(SphGrid, ProjectionRecoversBandLimitedCoefficients) {
  Rng rng(21);
  const int lmax = 4;
  Eigen::VectorXd c(ShCount(lmax));
  for (int k = 0; k < c.size(); ++k) c[k] = rng.Normal();
  const SphGrid g = MakeSphGrid(15, 20);
  const Eigen::VectorXd f = ShBasisMatrix(lmax, g.dirs) * c;
  const Eigen::VectorXd got = ProjectOnGrid(g, lmax, f);
  EXPECT_LT((got - c).cwiseAbs().maxCoeff(), kQuadTol * 10);
  EXPECT_THROW(ProjectOnGrid(g, lmax, Eigen::VectorXd(3)), std::invalid_argument);
}

}  // namespace
}  // namespace pif
