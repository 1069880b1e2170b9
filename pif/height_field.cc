#include "pif/height_field.h"

#include <Eigen/IterativeLinearSolvers>
#include <Eigen/SparseCore>
#include <algorithm>
#include <stdexcept>
#include <string>

namespace pif {
namespace {

constexpr double kAnchorWeight = 1e-6;  // ε relative to the mean weight: fixes the constant only
constexpr double kCgTolerance = 1e-7;   // relative residual of the conjugate gradients
constexpr int kCgMaxIterations = 3000;  // a 640x480 grid converges in a few hundred

}  // namespace

std::vector<Eigen::Vector3f> NormalsFromShMaps(const ShMaps& maps,
                                               const std::vector<uint8_t>& mask) {
  if (maps.basis != ShBasisKind::kSh)
    throw std::invalid_argument("NormalsFromShMaps: maps must be in the SH basis (ToShBasis)");
  if (maps.lmax < 1) throw std::invalid_argument("NormalsFromShMaps: needs band 1 (lmax >= 1)");
  const size_t n = maps.coeffs.plane_size();
  std::vector<Eigen::Vector3f> normals(n, Eigen::Vector3f::Zero());
  for (size_t i = 0; i < n; ++i) {
    if (!mask.empty() && !mask[i]) continue;
    Eigen::Vector3f v = Eigen::Vector3f::Zero();
    for (int c = 0; c < maps.channels; ++c)
      v += Eigen::Vector3f(-maps.map(c, ShIndex(1, 1))[i], -maps.map(c, ShIndex(1, -1))[i],
                           maps.map(c, ShIndex(1, 0))[i]);
    const float norm = v.norm();
    if (norm > 0 && std::isfinite(norm)) normals[i] = v / norm;
  }
  return normals;
}

std::vector<double> IntegrateGradients(int width, int height, const std::vector<double>& gx,
                                       const std::vector<double>& gy,
                                       const std::vector<double>& weight) {
  const size_t n = static_cast<size_t>(width) * height;
  if (width < 1 || height < 1 || gx.size() != n || gy.size() != n || weight.size() != n)
    throw std::invalid_argument("IntegrateGradients: gradients and weights need width*height");
  std::vector<Eigen::Triplet<double>> t;
  t.reserve(5 * n);
  Eigen::VectorXd b = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(n));
  double weight_sum = 0;
  int weighted = 0;
  for (double w : weight)
    if (w > 0) weight_sum += w, ++weighted;
  if (weighted == 0) return std::vector<double>(n, 0.0);
  const double anchor = kAnchorWeight * weight_sum / weighted;
  auto edge = [&](size_t i, size_t j, double g) {  // w (h_j - h_i - g)^2
    const double w = std::min(weight[i], weight[j]);
    if (!(w > 0)) return;
    t.emplace_back(i, i, w), t.emplace_back(j, j, w);
    t.emplace_back(i, j, -w), t.emplace_back(j, i, -w);
    b[i] -= w * g, b[j] += w * g;
  };
  for (int y = 0; y < height; ++y)
    for (int x = 0; x < width; ++x) {
      const size_t i = static_cast<size_t>(y) * width + x;
      t.emplace_back(i, i, anchor);
      if (x + 1 < width) edge(i, i + 1, gx[i]);
      if (y + 1 < height) edge(i, i + width, gy[i]);
    }
  Eigen::SparseMatrix<double> a(static_cast<Eigen::Index>(n), static_cast<Eigen::Index>(n));
  a.setFromTriplets(t.begin(), t.end());
  Eigen::ConjugateGradient<Eigen::SparseMatrix<double>, Eigen::Lower | Eigen::Upper> cg;
  cg.setTolerance(kCgTolerance);
  cg.setMaxIterations(kCgMaxIterations);
  cg.compute(a);
  const Eigen::VectorXd h = cg.solve(b);
  double mean = 0;
  for (size_t i = 0; i < n; ++i)
    if (weight[i] > 0) mean += h[static_cast<Eigen::Index>(i)];
  mean /= weighted;
  std::vector<double> out(n);
  for (size_t i = 0; i < n; ++i) out[i] = h[static_cast<Eigen::Index>(i)] - mean;
  return out;
}

}  // namespace pif
