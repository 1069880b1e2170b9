#include "pif/relight.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <thread>

#include "pif/sh.h"
#include "pif/util/dispatch.h"

namespace pif {
namespace {

constexpr double kPi = 3.14159265358979323846;
// Accumulator tile: 16 KB of floats, a third of L1. Longer runs per plane let the prefetchers
// follow the 25 streams: 512 px measured 1.5x the streaming time, 4096 px 1.1x.
constexpr int kTilePx = 4096;

// Runs body(t, begin, end) over [0, n) split into at most `threads` contiguous parts t.
template <typename Body>
void ParallelRanges(size_t n, int threads, const Body& body) {
  threads = std::max(1, std::min<int>(threads, static_cast<int>(n / kTilePx) + 1));
  const size_t chunk = (n + threads - 1) / threads;
  std::vector<std::thread> pool;
  for (int t = 1; t < threads; ++t) {
    const size_t b = std::min(n, t * chunk), e = std::min(n, (t + 1) * chunk);
    pool.emplace_back([&body, t, b, e] { body(t, b, e); });
  }
  body(0, size_t{0}, std::min(n, chunk));
  for (std::thread& th : pool) th.join();
}

// acc[0..n) = Σ_k y[k] planes[k][0..n): four planes per pass, so each accumulator load/store
// serves four streams.
PIF_KERNEL_CLONES void DotPlanes(const float* const* planes, const float* y, int k, size_t offset,
                                 int n, float* __restrict acc) {
  int kk = 0;
  {
    const float* p0 = planes[0] + offset;
    const float y0 = y[0];
    for (int i = 0; i < n; ++i) acc[i] = y0 * p0[i];
    kk = 1;
  }
  for (; kk + 4 <= k; kk += 4) {
    const float* __restrict p0 = planes[kk] + offset;
    const float* __restrict p1 = planes[kk + 1] + offset;
    const float* __restrict p2 = planes[kk + 2] + offset;
    const float* __restrict p3 = planes[kk + 3] + offset;
    const float y0 = y[kk], y1 = y[kk + 1], y2 = y[kk + 2], y3 = y[kk + 3];
    for (int i = 0; i < n; ++i) acc[i] += y0 * p0[i] + y1 * p1[i] + y2 * p2[i] + y3 * p3[i];
  }
  for (; kk < k; ++kk) {
    const float* p = planes[kk] + offset;
    const float yk = y[kk];
    for (int i = 0; i < n; ++i) acc[i] += yk * p[i];
  }
}

// Σ src[begin, end) in 8 float lanes (the streaming limit's inner loop, dispatched as the kernels
// are so the limit is measured at the same vector width).
PIF_KERNEL_CLONES double SumRange(const float* src, size_t begin, size_t end) {
  float acc[8] = {0, 0, 0, 0, 0, 0, 0, 0};
  size_t i = begin;
  for (; i + 8 <= end; i += 8)
    for (int j = 0; j < 8; ++j) acc[j] += src[i + j];
  for (; i < end; ++i) acc[0] += src[i];
  double total = 0.0;
  for (float a : acc) total += a;
  return total;
}

void CheckShape(const ShMaps& maps, const Eigen::MatrixXf& y) {
  if (y.rows() != maps.channels || y.cols() != maps.coeff_count())
    throw std::invalid_argument(
        "Relight: light vectors are " + std::to_string(y.rows()) + "x" + std::to_string(y.cols()) +
        ", maps need " + std::to_string(maps.channels) + "x" + std::to_string(maps.coeff_count()));
}

}  // namespace

bool RelightOptions::Check(std::string* why) const {
  if (threads < 1 || threads > 256) {
    if (why) *why = "threads must be in 1..256";
    return false;
  }
  return true;
}

std::vector<double> ShWindowFactors(ShWindow window, int lmax) {
  std::vector<double> s(lmax + 1, 1.0);
  for (int l = 0; l <= lmax; ++l) {
    const double t = static_cast<double>(l) / (lmax + 1);
    if (window == ShWindow::kHanning) s[l] = 0.5 * (1.0 + std::cos(kPi * t));
    if (window == ShWindow::kLanczos) s[l] = l == 0 ? 1.0 : std::sin(kPi * t) / (kPi * t);
  }
  return s;
}

Eigen::MatrixXf FoldLights(const std::vector<DirectionalLight>& lights, int lmax, int channels,
                           ShBasisKind basis, ShWindow window) {
  if (channels < 1) throw std::invalid_argument("FoldLights: channels must be >= 1");
  const int k = ShCount(lmax);
  Eigen::MatrixXd y = Eigen::MatrixXd::Zero(channels, k);
  Eigen::VectorXd basis_values(k);
  for (size_t i = 0; i < lights.size(); ++i) {
    const DirectionalLight& light = lights[i];
    const double n = light.dir_in_light.norm();
    if (!std::isfinite(n) || n <= 0.0)
      throw std::invalid_argument("FoldLights: light " + std::to_string(i) +
                                  " has a zero or non-finite direction");
    if (!light.rgb.allFinite() || light.rgb.minCoeff() < 0.0)
      throw std::invalid_argument("FoldLights: light " + std::to_string(i) +
                                  " needs finite, non-negative RGB intensity");
    EvalSh(lmax, light.dir_in_light / n, basis_values.data());
    for (int c = 0; c < channels; ++c) {
      const double intensity = channels == 1 ? light.rgb.mean() : light.rgb[std::min(c, 2)];
      y.row(c) += intensity * basis_values.transpose();
    }
  }
  const std::vector<double> sigma = ShWindowFactors(window, lmax);
  for (int kk = 0; kk < k; ++kk) y.col(kk) *= sigma[ShBand(kk)];
  if (basis != ShBasisKind::kSh) y = y * ShFromBasis(basis, lmax);  // rows: y_u = T^T y_sh
  return y.cast<float>();
}

void Relight(const ShMaps& maps, const Eigen::MatrixXf& light_vectors,
             const RelightOptions& options, PlanarImage* out) {
  std::string why;
  if (!options.Check(&why)) throw std::invalid_argument("RelightOptions: " + why);
  CheckShape(maps, light_vectors);
  if (out->width() != maps.width() || out->height() != maps.height() ||
      out->planes() != maps.channels)
    *out = PlanarImage(maps.width(), maps.height(), maps.channels);
  const int k = maps.coeff_count();
  const size_t n = maps.coeffs.plane_size();
  std::vector<std::vector<const float*>> planes(maps.channels);
  std::vector<std::vector<float>> y(maps.channels);
  for (int c = 0; c < maps.channels; ++c) {
    for (int kk = 0; kk < k; ++kk) {
      planes[c].push_back(maps.map(c, kk));
      y[c].push_back(light_vectors(c, kk));
    }
  }
  const bool clamp = options.clamp_negative;
  ParallelRanges(n, options.threads, [&](int, size_t begin, size_t end) {
    for (size_t p = begin; p < end; p += kTilePx) {
      const int len = static_cast<int>(std::min<size_t>(kTilePx, end - p));
      for (int c = 0; c < maps.channels; ++c) {
        float* dst = out->plane(c) + p;
        DotPlanes(planes[c].data(), y[c].data(), k, p, len, dst);
        if (clamp)
          for (int i = 0; i < len; ++i) dst[i] = std::max(dst[i], 0.0f);
      }
    }
  });
}

PlanarImage RelightDirectional(const ShMaps& maps, const std::vector<DirectionalLight>& lights,
                               const RelightOptions& options) {
  PlanarImage out;
  Relight(maps, FoldLights(lights, maps.lmax, maps.channels, maps.basis, options.window), options,
          &out);
  return out;
}

PlanarImage RelightReference(const ShMaps& maps, const std::vector<DirectionalLight>& lights,
                             const RelightOptions& options) {
  const int k = maps.coeff_count();
  const Eigen::MatrixXd t = ShFromBasis(maps.basis, maps.lmax);
  const std::vector<double> sigma = ShWindowFactors(options.window, maps.lmax);
  PlanarImage out(maps.width(), maps.height(), maps.channels);
  std::vector<Eigen::VectorXd> yb;
  for (const DirectionalLight& light : lights) {
    Eigen::VectorXd y(k);
    EvalShReference(maps.lmax, light.dir_in_light.normalized(), y.data());
    for (int kk = 0; kk < k; ++kk) y[kk] *= sigma[ShBand(kk)];
    yb.push_back(t.transpose() * y);
  }
  for (int c = 0; c < maps.channels; ++c) {
    for (size_t p = 0; p < maps.coeffs.plane_size(); ++p) {
      double v = 0.0;
      for (size_t i = 0; i < lights.size(); ++i) {
        const double intensity =
            maps.channels == 1 ? lights[i].rgb.mean() : lights[i].rgb[std::min(c, 2)];
        for (int kk = 0; kk < k; ++kk) v += intensity * yb[i][kk] * maps.map(c, kk)[p];
      }
      out.plane(c)[p] = static_cast<float>(options.clamp_negative ? std::max(v, 0.0) : v);
    }
  }
  return out;
}

double StreamMaps(const ShMaps& maps, int threads) {
  const int planes = maps.coeffs.planes();
  const size_t n = maps.coeffs.plane_size();
  std::vector<double> partial(std::max(1, threads), 0.0);
  ParallelRanges(n, threads, [&](int t, size_t begin, size_t end) {
    for (int pl = 0; pl < planes; ++pl) partial[t] += SumRange(maps.coeffs.plane(pl), begin, end);
  });
  double total = 0.0;
  for (double p : partial) total += p;
  return total;
}

}  // namespace pif
