#include "tracker/highlight_core.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <limits>

namespace pif {
namespace {

constexpr float kFar = 1e20f;          // "no outside pixel yet" in the 1-D transform
constexpr double kDeepFraction = 0.5;  // of the inscribed radius: the deep inside
constexpr double kWeightFloor = 1e-3;  // pixels: weight of a pixel just at the deep level

// 1-D squared distance transform of f (n samples) into d: d[q] = min_p (q - p)^2 + f[p], by the
// lower envelope of parabolas.
void Transform1d(const float* f, int n, float* d, std::vector<int>& v, std::vector<float>& z) {
  auto cross = [&](int q, int p) {  // where the parabolas from q and p meet
    return ((f[q] + static_cast<float>(q) * q) - (f[p] + static_cast<float>(p) * p)) /
           (2.0f * static_cast<float>(q - p));
  };
  int k = 0;
  v[0] = 0;
  z[0] = -std::numeric_limits<float>::infinity();
  z[1] = std::numeric_limits<float>::infinity();
  for (int q = 1; q < n; ++q) {
    float s = cross(q, v[k]);
    while (s <= z[k]) s = cross(q, v[--k]);  // z[0] = -inf stops it at k = 0
    ++k;
    v[k] = q;
    z[k] = s;
    z[k + 1] = std::numeric_limits<float>::infinity();
  }
  k = 0;
  for (int q = 0; q < n; ++q) {
    while (z[k + 1] < static_cast<float>(q)) ++k;
    const float dq = static_cast<float>(q - v[k]);
    d[q] = dq * dq + f[v[k]];
  }
}

}  // namespace

std::vector<float> SquaredDistanceToOutside(const std::vector<uint8_t>& inside, int width,
                                            int height) {
  // Pad by one outside pixel on every side, so the border counts as outside.
  const int w = width + 2, h = height + 2;
  std::vector<float> g(static_cast<size_t>(w) * h, 0.0f);
  for (int y = 0; y < height; ++y)
    for (int x = 0; x < width; ++x)
      if (inside[static_cast<size_t>(y) * width + x])
        g[static_cast<size_t>(y + 1) * w + x + 1] = kFar;
  const int n = std::max(w, h);
  std::vector<float> f(n), d(n), z(n + 1);
  std::vector<int> v(n);
  for (int x = 0; x < w; ++x) {  // columns
    for (int y = 0; y < h; ++y) f[y] = g[static_cast<size_t>(y) * w + x];
    Transform1d(f.data(), h, d.data(), v, z);
    for (int y = 0; y < h; ++y) g[static_cast<size_t>(y) * w + x] = d[y];
  }
  for (int y = 0; y < h; ++y) {  // rows
    float* row = &g[static_cast<size_t>(y) * w];
    std::copy(row, row + w, f.begin());
    Transform1d(f.data(), w, row, v, z);
  }
  std::vector<float> out(static_cast<size_t>(width) * height);
  for (int y = 0; y < height; ++y)
    for (int x = 0; x < width; ++x)
      out[static_cast<size_t>(y) * width + x] = g[static_cast<size_t>(y + 1) * w + x + 1];
  return out;
}

bool DeepCoreCenter(const std::vector<uint8_t>& inside, int width, int height,
                    Eigen::Vector2d* center, double* depth_px, double* elongation) {
  const std::vector<float> d2 = SquaredDistanceToOutside(inside, width, height);
  float max_d2 = 0;
  for (size_t i = 0; i < d2.size(); ++i)
    if (inside[i]) max_d2 = std::max(max_d2, d2[i]);
  if (max_d2 <= 0) return false;
  const double max_d = std::sqrt(max_d2), deep = kDeepFraction * max_d;
  double w_sum = 0;
  Eigen::Vector2d m = Eigen::Vector2d::Zero();
  Eigen::Matrix2d mm = Eigen::Matrix2d::Zero();
  for (int y = 0; y < height; ++y)
    for (int x = 0; x < width; ++x) {
      const size_t i = static_cast<size_t>(y) * width + x;
      if (!inside[i]) continue;
      const double depth = std::sqrt(d2[i]);
      if (depth < deep) continue;
      const double w = depth - deep + kWeightFloor;
      const Eigen::Vector2d p(x, y);
      m += w * p;
      mm += w * p * p.transpose();
      w_sum += w;
    }
  *center = m / w_sum;
  *depth_px = max_d;
  // A pixel's own extent (1/12 per axis) keeps a one-pixel core round.
  const Eigen::Matrix2d cov =
      mm / w_sum - *center * center->transpose() + 1.0 / 12 * Eigen::Matrix2d::Identity();
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> eig(cov);
  *elongation =
      std::sqrt(std::max(eig.eigenvalues()(1), 1e-12) / std::max(eig.eigenvalues()(0), 1e-12));
  return true;
}

}  // namespace pif
