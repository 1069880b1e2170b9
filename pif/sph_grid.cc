#include "pif/sph_grid.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "pif/image.h"
#include "pif/sh.h"

namespace pif {
namespace {

constexpr double kPi = 3.14159265358979323846;

// Fejér's first rule on x = cos θ at θ_i = (i + 1/2) π / n (weights sum to 2).
void FejerWeights(int n, std::vector<double>* theta, std::vector<double>* w) {
  for (int i = 0; i < n; ++i) {
    const double t = (i + 0.5) * kPi / n;
    double sum = 0.0;
    for (int k = 1; k <= n / 2; ++k) sum += std::cos(2.0 * k * t) / (4.0 * k * k - 1.0);
    theta->push_back(t);
    w->push_back(2.0 / n * (1.0 - 2.0 * sum));
  }
}

// Driscoll & Healy (1994, eq. 9) weights at θ_i = i π / n, n even (zero at the pole).
void DriscollHealyWeights(int n, std::vector<double>* theta, std::vector<double>* w) {
  for (int i = 0; i < n; ++i) {
    const double t = i * kPi / n;
    double sum = 0.0;
    for (int k = 0; k < n / 2; ++k) sum += std::sin((2.0 * k + 1.0) * t) / (2.0 * k + 1.0);
    theta->push_back(t);
    w->push_back(4.0 / n * std::sin(t) * sum);
  }
}

}  // namespace

void GaussLegendreNodes(int n, double a, double b, std::vector<double>* nodes,
                        std::vector<double>* weights) {
  if (n < 1) throw std::invalid_argument("GaussLegendreNodes: n must be >= 1");
  nodes->assign(n, 0.0);
  weights->assign(n, 0.0);
  for (int i = 0; i < n; ++i) {
    double t = std::cos(kPi * (i + 0.75) / (n + 0.5));
    double dp = 1.0;
    for (int it = 0; it < 100; ++it) {
      double p0 = 1.0, p1 = t;
      for (int k = 2; k <= n; ++k) {
        const double p2 = ((2.0 * k - 1.0) * t * p1 - (k - 1.0) * p0) / k;
        p0 = p1;
        p1 = p2;
      }
      dp = n == 1 ? 1.0 : n * (t * p1 - p0) / (t * t - 1.0);
      const double dt = p1 / dp;
      t -= dt;
      if (std::abs(dt) < 1e-16) break;
    }
    // Map [-1, 1] to [a, b]; nodes in increasing order.
    (*nodes)[n - 1 - i] = 0.5 * (a + b) + 0.5 * (b - a) * t;
    (*weights)[n - 1 - i] = (b - a) / ((1.0 - t * t) * dp * dp);
  }
}

int SphGrid::MaxExactLmax() const {
  int l_theta = 0;
  switch (kind) {
    case SphGridKind::kFejer:
      l_theta = (n_theta - 1) / 2;
      break;
    case SphGridKind::kDriscollHealy:
      l_theta = n_theta / 2 - 1;
      break;
    case SphGridKind::kGaussLegendre:
      l_theta = n_theta - 1;
      break;
  }
  const int l_phi = (n_phi - 1) / 2;
  return std::min(l_theta, l_phi);
}

SphGrid MakeSphGrid(int n_theta, int n_phi, SphGridKind kind) {
  if (n_theta < 1 || n_phi < 1)
    throw std::invalid_argument("MakeSphGrid: n_theta and n_phi must be >= 1");
  if (kind == SphGridKind::kDriscollHealy && n_theta % 2 != 0)
    throw std::invalid_argument("MakeSphGrid: a Driscoll-Healy grid needs an even n_theta");
  SphGrid g;
  g.kind = kind;
  g.n_theta = n_theta;
  g.n_phi = n_phi;
  switch (kind) {
    case SphGridKind::kFejer:
      FejerWeights(n_theta, &g.theta, &g.theta_weights);
      break;
    case SphGridKind::kDriscollHealy:
      DriscollHealyWeights(n_theta, &g.theta, &g.theta_weights);
      break;
    case SphGridKind::kGaussLegendre: {
      std::vector<double> x;
      GaussLegendreNodes(n_theta, -1.0, 1.0, &x, &g.theta_weights);
      std::reverse(x.begin(), x.end());  // θ increasing
      std::reverse(g.theta_weights.begin(), g.theta_weights.end());
      for (double xi : x) g.theta.push_back(std::acos(xi));
      break;
    }
  }
  const double w_phi = 2.0 * kPi / n_phi;
  for (int i = 0; i < n_theta; ++i) {
    for (int j = 0; j < n_phi; ++j) {
      g.dirs.push_back(ShDirection(g.theta[i], w_phi * j));
      g.weights.push_back(g.theta_weights[i] * w_phi);
    }
  }
  return g;
}

GridOrderCheck CheckGridOrder(const SphGrid& grid, int lmax) {
  GridOrderCheck check;
  check.max_exact_lmax = grid.MaxExactLmax();
  check.exact = lmax <= check.max_exact_lmax;
  if (!check.exact) {
    const bool phi_short = grid.n_phi <= 2 * lmax;
    check.reason = "grid " + std::to_string(grid.n_theta) + "x" + std::to_string(grid.n_phi) +
                   " aliases at lmax " + std::to_string(lmax) + " (" +
                   (phi_short ? "n_phi must exceed 2*lmax" : "too few theta rings") +
                   "); exact up to lmax " + std::to_string(check.max_exact_lmax);
  }
  return check;
}

Eigen::MatrixXd GridProjectionMatrix(const SphGrid& grid, int lmax) {
  Eigen::MatrixXd a = ShBasisMatrix(lmax, grid.dirs);
  const Eigen::Map<const Eigen::VectorXd> w(grid.weights.data(), grid.weights.size());
  return (w.asDiagonal() * a).transpose();
}

Eigen::VectorXd ProjectOnGrid(const SphGrid& grid, int lmax, const Eigen::VectorXd& samples) {
  if (samples.size() != grid.size())
    throw std::invalid_argument("ProjectOnGrid: " + std::to_string(samples.size()) +
                                " samples for a grid of " + std::to_string(grid.size()));
  return GridProjectionMatrix(grid, lmax) * samples;
}

}  // namespace pif
