#pragma once
// Synthetic SH maps for codec and relighting tests: smooth random fields whose energy falls with
// the band l, like fitted radiance maps (seeded, so every run sees the same maps).

#include <Eigen/Dense>
#include <cmath>

#include "pif/image.h"
#include "pif/util/random.h"

namespace pif::testing {

// Maps of independent N(0, 0.3) coefficients in `basis` (relighting kernels against references).
inline ShMaps RandomMaps(int w, int h, int channels, int lmax, ShBasisKind basis, uint64_t seed) {
  Rng rng(seed);
  ShMaps maps(w, h, channels, lmax);
  maps.basis = basis;
  for (float& v : maps.coeffs.data()) v = static_cast<float>(rng.Normal(0.0, 0.3));
  return maps;
}

// Maps of width x height, `channels` colours, bands 0..lmax; amplitude 0.5^l, a few sinusoids plus
// pixel noise of `noise` (radiance units).
inline ShMaps SmoothMaps(int width, int height, int channels, int lmax, uint64_t seed,
                         double noise = 0.002) {
  Rng rng(seed);
  ShMaps maps(width, height, channels, lmax);
  for (int p = 0; p < maps.coeffs.planes(); ++p) {
    const int k = p % maps.coeff_count();
    const int l = static_cast<int>(std::sqrt(static_cast<double>(k)));
    const double amp = std::pow(0.5, l);
    double fx[3], fy[3], ph[3];
    for (int j = 0; j < 3; ++j)
      fx[j] = rng.Uniform(0, 0.3), fy[j] = rng.Uniform(0, 0.3), ph[j] = rng.Uniform(0, 6.28);
    const double offset = k == 0 ? 1.0 : 0.0;
    for (int y = 0; y < height; ++y)
      for (int x = 0; x < width; ++x) {
        double v = offset;
        for (int j = 0; j < 3; ++j) v += amp / 3 * std::sin(fx[j] * x + fy[j] * y + ph[j]);
        maps.coeffs.at(x, y, p) = static_cast<float>(v + rng.Normal(0, noise));
      }
  }
  return maps;
}

// n x k matrix sqrt(n) Q, Q with orthonormal columns (from a random Gaussian matrix): an
// "orthonormal basis sampled at n lights", whose Gram matrix B^T B / n is exactly I.
inline Eigen::MatrixXd OrthonormalBasis(int n, int k, uint64_t seed) {
  Rng rng(seed);
  Eigen::MatrixXd a(n, k);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < k; ++j) a(i, j) = rng.Normal();
  Eigen::HouseholderQR<Eigen::MatrixXd> qr(a);
  return std::sqrt(static_cast<double>(n)) * (qr.householderQ() * Eigen::MatrixXd::Identity(n, k));
}

}  // namespace pif::testing
