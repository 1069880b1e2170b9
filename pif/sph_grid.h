#pragma once
// The spherical (θ, φ) grid of light directions of the plenoptic illumination function, with exact
// quadrature weights, and SH projection by quadrature (eq. 3 of Wong et al.). The naive
// sin θ Δθ Δφ weights leak 1–4 % between coefficients on capture-sized grids; these do not
// (sh-numerics.md §2).

#include <string>
#include <vector>

#include <Eigen/Core>

namespace pif {

// Node placement and weights in θ; φ is always uniform, φ_j = 2π j / n_phi.
enum class SphGridKind {
  kFejer,  // θ_i = (i + 1/2) π / n_theta, Fejér's first rule: exact for L <= (n_theta-1)/2
  kDriscollHealy,  // θ_i = i π / n_theta (n_theta even), DH weights: exact for L <= n_theta/2 - 1
  kGaussLegendre,  // cos θ_i = Gauss–Legendre nodes: exact for L <= n_theta - 1
};

// A full-sphere grid in the light frame (θ from +z, φ from +x). Node (i, j) has flat index
// i * n_phi + j; weights are solid angles in steradians and sum to 4π.
struct SphGrid {
  SphGridKind kind = SphGridKind::kFejer;
  int n_theta = 0;
  int n_phi = 0;
  std::vector<double> theta;          // n_theta polar angles, radians
  std::vector<double> theta_weights;  // n_theta weights in cos θ (sum 2)
  std::vector<Eigen::Vector3d> dirs;  // n_theta * n_phi unit directions
  std::vector<double> weights;        // n_theta * n_phi solid angles, sr

  int size() const { return n_theta * n_phi; }
  // Largest band L for which the discrete Gram matrix of bands 0..L is exactly the identity.
  int MaxExactLmax() const;
};

// Builds a grid; throws std::invalid_argument for n_theta < 1, n_phi < 1, or an odd n_theta for
// kDriscollHealy.
SphGrid MakeSphGrid(int n_theta, int n_phi, SphGridKind kind = SphGridKind::kFejer);

// Whether a grid resolves bands 0..lmax without aliasing.
struct GridOrderCheck {
  bool exact = false;       // Gram of bands 0..lmax is the identity under the grid's quadrature
  int max_exact_lmax = -1;  // largest such band
  std::string reason;       // which rule is violated (empty when exact)
};

// Flags a grid too coarse for lmax (aliasing in θ or in φ, e.g. n_phi <= 2 lmax).
GridOrderCheck CheckGridOrder(const SphGrid& grid, int lmax);

// Projection matrix P (ShCount(lmax) x grid.size()): coefficients c = P f for samples f at the
// grid nodes, c_k = Σ_i w_i f_i Y_k(dir_i).
Eigen::MatrixXd GridProjectionMatrix(const SphGrid& grid, int lmax);

// Projects samples at the grid nodes (size grid.size()) on bands 0..lmax. Throws
// std::invalid_argument on a size mismatch. Content above the grid's exact band aliases into the
// low coefficients: check CheckGridOrder first.
Eigen::VectorXd ProjectOnGrid(const SphGrid& grid, int lmax, const Eigen::VectorXd& samples);

// Gauss–Legendre nodes and weights on [a, b] (n >= 1), by Newton's method on P_n.
void GaussLegendreNodes(int n, double a, double b, std::vector<double>* nodes,
                        std::vector<double>* weights);

}  // namespace pif
