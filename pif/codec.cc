#include "pif/codec.h"

#include <Eigen/Dense>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "pif/codec_rate.h"
#include "pif/dct.h"
#include "pif/sh.h"
#include "pif/util/parallel_for.h"

namespace pif {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr int kPeakMaxPixels = 16384;    // pixels sampled for the PSNR peak (a stable maximum)
constexpr int kBisectSteps = 20;         // log-step bisections: 2^-20 of a 2^26 bracket ~ 0.002 dB
constexpr int kExactRetries = 4;         // exact decode checks after the estimated search
constexpr double kMaxQuantum = 1 << 30;  // |q| clamp, keeps int32 and varints bounded
constexpr int kRateChecks = 6;           // real sizes measured after the first (target_bytes)
constexpr double kRateAim = 0.995;       // the model aims this far inside the byte budget
constexpr double kRateUse = 0.98;        // a fitting size above this share of the budget is kept

bool InMask(const PixelMask* mask, size_t i) { return mask == nullptr || (*mask)[i] != 0; }

void CheckMask(const PixelMask* mask, int width, int height) {
  if (mask != nullptr && mask->size() != static_cast<size_t>(width) * height)
    throw std::invalid_argument("codec: mask size does not match the maps");
}

// Gathers block (bx, by) of `plane` into `block` (row-major), replicating the last row/column at
// the edges and filling out-of-mask pixels with the block's scene mean. Returns false if the block
// has no scene pixel.
bool GatherBlock(const float* plane, int width, int height, const PixelMask* mask, int bx, int by,
                 float* block) {
  double sum = 0.0;
  int n = 0;
  for (int y = by * 8; y < std::min(height, by * 8 + 8); ++y)
    for (int x = bx * 8; x < std::min(width, bx * 8 + 8); ++x) {
      const size_t i = static_cast<size_t>(y) * width + x;
      if (InMask(mask, i)) sum += plane[i], ++n;
    }
  if (n == 0) return false;
  const float fill = static_cast<float>(sum / n);
  for (int v = 0; v < 8; ++v) {
    const int y = std::min(height - 1, by * 8 + v);
    for (int u = 0; u < 8; ++u) {
      const int x = std::min(width - 1, bx * 8 + u);
      const size_t i = static_cast<size_t>(y) * width + x;
      block[v * 8 + u] = InMask(mask, i) ? plane[i] : fill;
    }
  }
  return true;
}

// Squared DCT-domain error of quantising one map with `step` (sum over coded values).
double MapDistortion(const std::vector<float>& map, double step, double rounding) {
  const double inv = 1.0 / step;
  double sum = 0.0;
  for (float x : map) {
    const double a = std::abs(x) * inv;
    const double q = std::min(std::floor(a + rounding), kMaxQuantum);
    const double e = (a - q) * step;
    sum += e * e;
  }
  return sum;
}

// Per-map weights of the step rule, mean 1 (all 1 for kCommon).
std::vector<double> RuleWeights(const ShMaps& maps, const PixelMask* mask, StepRule rule) {
  const int n = maps.coeffs.planes();
  std::vector<double> w(n, 1.0);
  if (rule == StepRule::kCommon) return w;
  for (int p = 0; p < n; ++p) {
    const float* plane = maps.coeffs.plane(p);
    double lo = std::numeric_limits<double>::infinity(), hi = -lo, sum = 0, sum2 = 0;
    size_t count = 0;
    for (size_t i = 0; i < maps.coeffs.plane_size(); ++i) {
      if (!InMask(mask, i)) continue;
      lo = std::min(lo, double(plane[i])), hi = std::max(hi, double(plane[i]));
      sum += plane[i], sum2 += double(plane[i]) * plane[i], ++count;
    }
    if (count == 0) continue;
    const double mean = sum / count;
    w[p] = rule == StepRule::kPerMapRange ? hi - lo
                                          : std::sqrt(std::max(0.0, sum2 / count - mean * mean));
  }
  double mean = 0;
  for (double x : w) mean += x / n;
  // A constant map gets the smallest positive weight (its step barely matters: it has no AC).
  double min_pos = std::numeric_limits<double>::infinity();
  for (double x : w)
    if (x > 0) min_pos = std::min(min_pos, x);
  for (double& x : w) x = mean > 0 ? (x > 0 ? x : min_pos) / mean : 1.0;
  return w;
}

size_t SceneCount(const PixelMask* mask, size_t pixels) {
  if (mask == nullptr) return pixels;
  return static_cast<size_t>(
      std::count_if(mask->begin(), mask->end(), [](uint8_t m) { return m; }));
}

}  // namespace

const char* StepRuleName(StepRule rule) {
  switch (rule) {
    case StepRule::kCommon:
      return "common";
    case StepRule::kPerMapRange:
      return "per_map_range";
    case StepRule::kPerMapStd:
      return "per_map_std";
  }
  return "unknown";
}

bool CodecOptions::Check(std::string* why) const {
  auto fail = [&](const char* rule) {
    if (why) *why = rule;
    return false;
  };
  if (!(quality >= 1.0 && quality <= 100.0)) return fail("quality must be in [1, 100]");
  if (!(target_psnr_db >= 0.0 && target_psnr_db <= 200.0))
    return fail("target_psnr_db must be in [0, 200] dB (0 = off)");
  if (target_bytes < 0) return fail("target_bytes must be >= 0 (0 = off)");
  if (target_bytes > 0 && target_psnr_db > 0)
    return fail("target_bytes and target_psnr_db are exclusive: give one");
  if (!(rounding >= 0.0 && rounding <= 0.5)) return fail("rounding must be in [0, 0.5] steps");
  if (!(peak >= 0.0 && std::isfinite(peak))) return fail("peak must be finite and >= 0");
  if (threads < 1 || threads > 256) return fail("threads must be in [1, 256]");
  return true;
}

BlockMaps<float> TransformMaps(const ShMaps& maps, const PixelMask* mask, int threads) {
  CheckMask(mask, maps.width(), maps.height());
  BlockMaps<float> out;
  out.width = maps.width(), out.height = maps.height();
  out.channels = maps.channels, out.lmax = maps.lmax;
  const int nb = out.block_count();
  out.coded_blocks.assign(nb, 0);
  out.maps.assign(out.map_count(), {});
  const auto& zz = ZigZagOrder();
  ParallelFor(out.map_count(), threads, [&](int p) {
    std::vector<float>& dst = out.maps[p];
    dst.assign(static_cast<size_t>(nb) * kDctBlockCoeffs, 0.0f);
    float block[kDctBlockCoeffs], coef[kDctBlockCoeffs];
    for (int b = 0; b < nb; ++b) {
      const int bx = b % out.blocks_x(), by = b / out.blocks_x();
      if (!GatherBlock(maps.coeffs.plane(p), out.width, out.height, mask, bx, by, block)) continue;
      if (p == 0) out.coded_blocks[b] = 1;  // the same for every map
      ForwardDct8x8(block, coef);
      float* d = dst.data() + static_cast<size_t>(b) * kDctBlockCoeffs;
      for (int i = 0; i < kDctBlockCoeffs; ++i) d[i] = coef[zz[i]];
    }
  });
  return out;
}

QuantisedMaps QuantiseMaps(const BlockMaps<float>& dct, const std::vector<float>& steps,
                           double rounding, int threads) {
  if (steps.size() != static_cast<size_t>(dct.map_count()))
    throw std::invalid_argument("QuantiseMaps: one step per map is needed");
  QuantisedMaps q;
  q.width = dct.width, q.height = dct.height, q.channels = dct.channels, q.lmax = dct.lmax;
  q.coded_blocks = dct.coded_blocks;
  q.steps = steps;
  q.maps.assign(dct.map_count(), {});
  ParallelFor(dct.map_count(), threads, [&](int p) {
    if (!(steps[p] > 0.0f) || !std::isfinite(steps[p]))
      throw std::invalid_argument("QuantiseMaps: steps must be finite and > 0");
    const double inv = 1.0 / steps[p];
    const std::vector<float>& src = dct.maps[p];
    std::vector<int32_t>& dst = q.maps[p];
    dst.resize(src.size());
    for (size_t i = 0; i < src.size(); ++i) {
      const double a = std::min(std::floor(std::abs(src[i]) * inv + rounding), kMaxQuantum);
      dst[i] = static_cast<int32_t>(src[i] < 0 ? -a : a);
    }
  });
  return q;
}

ShMaps DecodeShMapsReference(const QuantisedMaps& q, const PixelMask* mask, int threads) {
  CheckMask(mask, q.width, q.height);
  ShMaps out(q.width, q.height, q.channels, q.lmax);
  const auto& zz = ZigZagOrder();
  const int nb = q.block_count();
  ParallelFor(q.map_count(), threads, [&](int p) {
    float* plane = out.coeffs.plane(p);
    const float step = q.steps[p];
    float coef[kDctBlockCoeffs], block[kDctBlockCoeffs];
    for (int b = 0; b < nb; ++b) {
      if (!q.coded_blocks[b]) continue;
      const int32_t* src = q.maps[p].data() + static_cast<size_t>(b) * kDctBlockCoeffs;
      int last = -1;  // last nonzero zig-zag index
      for (int i = 0; i < kDctBlockCoeffs; ++i)
        if (src[i] != 0) last = i;
      if (last < 0) continue;  // an all-zero block decodes to 0: the plane is already 0
      if (last == 0) {
        std::fill(block, block + kDctBlockCoeffs, src[0] * step / 8.0f);  // DC only: a constant
      } else {
        std::fill(coef, coef + kDctBlockCoeffs, 0.0f);
        for (int i = 0; i <= last; ++i) coef[zz[i]] = src[i] * step;
        InverseDct8x8(coef, block);
      }
      const int bx = b % q.blocks_x(), by = b / q.blocks_x();
      for (int v = 0; v < 8 && by * 8 + v < q.height; ++v)
        for (int u = 0; u < 8 && bx * 8 + u < q.width; ++u)
          plane[static_cast<size_t>(by * 8 + v) * q.width + bx * 8 + u] = block[v * 8 + u];
    }
  });
  if (!q.colour_matrix.empty()) ApplyColourMatrix(q.colour_matrix, true, &out, threads);
  if (!q.coeff_matrix.empty()) {
    const int k = q.lmax >= 0 ? ShCount(q.lmax) : 0;
    if (q.coeff_matrix.size() != static_cast<size_t>(k) * k)
      throw std::invalid_argument("DecodeShMaps: coefficient matrix is not K x K");
    ApplyCoeffMatrix(Eigen::Map<const Eigen::Matrix<float, -1, -1, Eigen::RowMajor>>(
                         q.coeff_matrix.data(), k, k),
                     &out, threads);
  }
  if (mask != nullptr)
    for (int p = 0; p < out.coeffs.planes(); ++p)
      for (size_t i = 0; i < out.coeffs.plane_size(); ++i)
        if (!(*mask)[i]) out.coeffs.plane(p)[i] = 0.0f;
  return out;
}

void WhiteningMatrices(const Eigen::MatrixXd& gram, double floor, std::vector<float>* decode,
                       Eigen::MatrixXd* encode) {
  const int k = static_cast<int>(gram.rows());
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(gram);
  const double top = std::max(eig.eigenvalues().maxCoeff(), 1e-300);
  Eigen::MatrixXd d = eig.eigenvectors();
  for (int j = 0; j < k; ++j) d.col(j) /= std::sqrt(std::max(eig.eigenvalues()[j], floor * top));
  decode->resize(static_cast<size_t>(k) * k);
  Eigen::MatrixXd d_float(k, k);
  for (int r = 0; r < k; ++r)
    for (int c = 0; c < k; ++c) d_float(r, c) = (*decode)[r * k + c] = static_cast<float>(d(r, c));
  *encode = d_float.inverse();
}

void ApplyCoeffMatrix(const Eigen::MatrixXf& m, ShMaps* maps, int threads) {
  const int k = maps->coeff_count();
  if (m.rows() != k || m.cols() != k)
    throw std::invalid_argument("ApplyCoeffMatrix: matrix is not K x K");
  // Planes c*K .. c*K+K-1 form a column-major (pixels x K) matrix X; the result is X m^T.
  constexpr size_t kChunk = 8192;
  const size_t pixels = maps->coeffs.plane_size();
  const int chunks = static_cast<int>((pixels + kChunk - 1) / kChunk);
  ParallelFor(maps->channels * chunks, threads, [&](int job) {
    const int c = job / chunks;
    const size_t start = static_cast<size_t>(job % chunks) * kChunk;
    const size_t n = std::min(kChunk, pixels - start);
    Eigen::Map<Eigen::MatrixXf, 0, Eigen::OuterStride<>> x(maps->map(c, 0) + start, n, k,
                                                           Eigen::OuterStride<>(pixels));
    const Eigen::MatrixXf y = x * m.transpose();
    x = y;
  });
}

std::vector<float> KltColourMatrix(const ShMaps& maps, const PixelMask* mask) {
  CheckMask(mask, maps.width(), maps.height());
  const int n = maps.channels;
  Eigen::MatrixXd moment = Eigen::MatrixXd::Zero(n, n);
  for (int k = 0; k < maps.coeff_count(); ++k)
    for (size_t i = 0; i < maps.coeffs.plane_size(); ++i) {
      if (!InMask(mask, i)) continue;
      for (int a = 0; a < n; ++a)
        for (int b = 0; b <= a; ++b) moment(a, b) += double(maps.map(a, k)[i]) * maps.map(b, k)[i];
    }
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(moment.selfadjointView<Eigen::Lower>());
  std::vector<float> m(n * n);
  for (int r = 0; r < n; ++r) {  // eigenvalues ascend: row 0 = the largest
    Eigen::VectorXd v = eig.eigenvectors().col(n - 1 - r);
    if (v.sum() < 0) v = -v;  // a deterministic sign
    for (int c = 0; c < n; ++c) m[r * n + c] = static_cast<float>(v[c]);
  }
  return m;
}

void ApplyColourMatrix(const std::vector<float>& m, bool transpose, ShMaps* maps, int threads) {
  const int n = maps->channels;
  if (m.size() != static_cast<size_t>(n) * n)
    throw std::invalid_argument("ApplyColourMatrix: matrix is not channels x channels");
  ParallelFor(maps->coeff_count(), threads, [&](int k) {
    std::vector<float> in(n);
    for (size_t i = 0; i < maps->coeffs.plane_size(); ++i) {
      for (int c = 0; c < n; ++c) in[c] = maps->map(c, k)[i];
      for (int r = 0; r < n; ++r) {
        float acc = 0;
        for (int c = 0; c < n; ++c) acc += (transpose ? m[c * n + r] : m[r * n + c]) * in[c];
        maps->map(r, k)[i] = acc;
      }
    }
  });
}

Eigen::MatrixXd RelitGram(const Eigen::MatrixXd* test_basis, int coeff_count) {
  if (test_basis == nullptr) return Eigen::MatrixXd::Identity(coeff_count, coeff_count) / (4 * kPi);
  if (test_basis->cols() != coeff_count || test_basis->rows() == 0)
    throw std::invalid_argument("codec: the test basis must be n_lights x ShCount(lmax), n > 0");
  return test_basis->transpose() * *test_basis / static_cast<double>(test_basis->rows());
}

double RelitMse(const ShMaps& a, const ShMaps& b, const Eigen::MatrixXd& gram,
                const PixelMask* mask) {
  if (a.width() != b.width() || a.height() != b.height() || a.channels != b.channels ||
      a.lmax != b.lmax || gram.rows() != a.coeff_count())
    throw std::invalid_argument("RelitMse: map sets or Gram matrix differ in size");
  CheckMask(mask, a.width(), a.height());
  const int k_count = a.coeff_count();
  const size_t pixels = a.coeffs.plane_size();
  constexpr size_t kChunk = 4096;
  double total = 0.0;
  Eigen::MatrixXd e(kChunk, k_count);
  for (int c = 0; c < a.channels; ++c)
    for (size_t start = 0; start < pixels; start += kChunk) {
      const size_t n = std::min(kChunk, pixels - start);
      for (int k = 0; k < k_count; ++k) {
        const float* pa = a.map(c, k) + start;
        const float* pb = b.map(c, k) + start;
        for (size_t i = 0; i < n; ++i)
          e(i, k) = InMask(mask, start + i) ? double(pa[i]) - pb[i] : 0.0;
      }
      const auto block = e.topRows(n);
      total += (block * gram).cwiseProduct(block).sum();
    }
  const size_t scene = SceneCount(mask, pixels);
  return scene == 0 ? 0.0 : total / (static_cast<double>(scene) * a.channels);
}

double RelitPeak(const ShMaps& maps, const Eigen::MatrixXd& test_basis, const PixelMask* mask) {
  CheckMask(mask, maps.width(), maps.height());
  if (test_basis.cols() != maps.coeff_count())
    throw std::invalid_argument("RelitPeak: test basis columns != ShCount(lmax)");
  std::vector<size_t> picks;
  const size_t pixels = maps.coeffs.plane_size();
  const size_t stride = std::max<size_t>(1, SceneCount(mask, pixels) / kPeakMaxPixels);
  for (size_t i = 0, seen = 0; i < pixels; ++i)
    if (InMask(mask, i) && seen++ % stride == 0) picks.push_back(i);
  if (picks.empty()) return 0.0;
  Eigen::MatrixXd coef(maps.coeff_count(), picks.size());
  double peak = -std::numeric_limits<double>::infinity();
  for (int c = 0; c < maps.channels; ++c) {
    for (int k = 0; k < maps.coeff_count(); ++k)
      for (size_t j = 0; j < picks.size(); ++j) coef(k, j) = maps.map(c, k)[picks[j]];
    peak = std::max(peak, (test_basis * coef).maxCoeff());
  }
  return peak;
}

double EntropyBits(const QuantisedMaps& q) {
  double bits = 0.0;
  for (const std::vector<int32_t>& map : q.maps) {
    std::vector<int32_t> sorted;
    sorted.reserve(map.size());
    for (int b = 0; b < q.block_count(); ++b)
      if (q.coded_blocks[b])
        sorted.insert(sorted.end(), map.begin() + size_t(b) * 64, map.begin() + size_t(b + 1) * 64);
    std::sort(sorted.begin(), sorted.end());
    const double n = static_cast<double>(sorted.size());
    for (size_t i = 0; i < sorted.size();) {
      size_t j = i;
      while (j < sorted.size() && sorted[j] == sorted[i]) ++j;
      const double count = static_cast<double>(j - i);
      bits -= count * std::log2(count / n);
      i = j;
    }
  }
  return bits;
}

double QualityStep(double quality, double peak) {
  return peak * 0.01 * std::exp2((50.0 - quality) / 6.0);
}

QuantisedMaps EncodeShMaps(const ShMaps& input, const CodecOptions& options,
                           const Eigen::MatrixXd* test_basis, const PixelMask* mask,
                           const SizeFunction& size_fn, CodecReport* report) {
  const ShMaps& maps = input;  // the decoder output is compared with this
  std::string why;
  if (!options.Check(&why)) throw std::invalid_argument("codec options: " + why);
  if (options.target_bytes > 0 && !size_fn)
    throw std::invalid_argument("codec: target_bytes needs a size function");
  if (test_basis == nullptr && options.peak <= 0)
    throw std::invalid_argument("codec: without a test basis the PSNR peak must be given");
  CheckMask(mask, maps.width(), maps.height());
  const bool per_block = !options.block_lmax.empty();
  ShMaps truncated;  // the input with each block's higher bands dropped (what is coded)
  if (per_block) {
    truncated = input;
    TruncateBlockOrders(options.block_lmax, &truncated);
  }
  const ShMaps& source = per_block ? truncated : input;
  const Eigen::MatrixXd gram = RelitGram(test_basis, maps.coeff_count());
  double peak = options.peak > 0 ? options.peak : RelitPeak(maps, *test_basis, mask);
  if (!(peak > 0) || !std::isfinite(peak)) peak = 1.0;  // black or empty scene: any scale works
  // The colour rotation is orthonormal: the relit MSE of the rotated maps is that of the input.
  std::vector<float> colour;
  ShMaps rotated;
  if (options.colour_transform == ColourTransform::kKlt && maps.channels > 1) {
    colour = KltColourMatrix(source, mask);
    rotated = source;
    ApplyColourMatrix(colour, false, &rotated, options.threads);
  }
  // Whitening by the test lights' Gram matrix: the coded coefficients are orthonormal there.
  std::vector<float> coeff_decode;
  Eigen::MatrixXd coded_gram = gram;  // relit MSE of an error in the coded coefficients
  if (options.whiten && test_basis != nullptr) {
    Eigen::MatrixXd encode;
    if (per_block)
      TriangularWhiteningMatrices(gram, options.whiten_floor, &coeff_decode, &encode);
    else
      WhiteningMatrices(gram, options.whiten_floor, &coeff_decode, &encode);
    if (colour.empty()) rotated = source;
    ApplyCoeffMatrix(encode.cast<float>(), &rotated, options.threads);
    const Eigen::MatrixXd d = Eigen::Map<const Eigen::Matrix<float, -1, -1, Eigen::RowMajor>>(
                                  coeff_decode.data(), gram.rows(), gram.rows())
                                  .cast<double>();
    coded_gram = d.transpose() * gram * d;
  }
  const ShMaps& to_code = colour.empty() && coeff_decode.empty() ? source : rotated;
  BlockMaps<float> dct = TransformMaps(to_code, mask, options.threads);
  if (per_block) {  // exact zeros where a block carries no map (the file codes nothing there)
    const int k = maps.coeff_count();
    for (int p = 0; p < dct.map_count(); ++p)
      for (int b = 0; b < dct.block_count(); ++b)
        if (ShBand(p % k) > options.block_lmax[b])
          std::fill_n(dct.maps[p].begin() + static_cast<size_t>(b) * 64, 64, 0.0f);
  }
  const std::vector<double> w = RuleWeights(to_code, mask, options.step_rule);
  const int k_count = maps.coeff_count();
  const double norm =
      static_cast<double>(std::max<size_t>(1, SceneCount(mask, maps.coeffs.plane_size()))) *
      std::max(1, maps.channels);

  auto steps_for = [&](double s) {
    std::vector<float> steps(w.size());
    for (size_t p = 0; p < w.size(); ++p) steps[p] = static_cast<float>(s * w[p]);
    return steps;
  };
  auto quantise = [&](double s) {
    QuantisedMaps q = QuantiseMaps(dct, steps_for(s), options.rounding, options.threads);
    q.colour_matrix = colour;
    q.coeff_matrix = coeff_decode;
    q.block_lmax = options.block_lmax;
    return q;
  };
  // DCT-domain estimate of the relit MSE (Gram diagonal: rounding errors of maps are uncorrelated).
  auto estimate_mse = [&](double s) {
    std::vector<double> d(dct.map_count());
    ParallelFor(dct.map_count(), options.threads, [&](int p) {
      d[p] = MapDistortion(dct.maps[p], s * w[p], options.rounding) *
             coded_gram(p % k_count, p % k_count);
    });
    double sum = 0;
    for (double x : d) sum += x;
    return sum / norm;
  };
  auto exact = [&](const QuantisedMaps& q) {
    return RelitMse(maps, DecodeShMaps(q, mask, options.threads), gram, mask);
  };
  auto psnr = [&](double mse) {
    return mse > 0 ? 10.0 * std::log10(peak * peak / mse) : std::numeric_limits<double>::infinity();
  };

  CodecReport rep;
  rep.step_rule = StepRuleName(options.step_rule);
  rep.test_lights = test_basis ? static_cast<int>(test_basis->rows()) : 0;
  double s = QualityStep(options.quality, peak);
  QuantisedMaps q;
  double mse = 0;
  double lo = std::log(peak * 1e-7), hi = std::log(peak * 10.0);  // log-step bracket
  if (options.target_psnr_db > 0) {
    rep.mode = "target_psnr";
    const double target_mse = peak * peak / std::pow(10.0, options.target_psnr_db / 10.0);
    for (int i = 0; i < kBisectSteps; ++i, ++rep.iterations) {
      const double mid = 0.5 * (lo + hi);
      (estimate_mse(std::exp(mid)) <= target_mse ? lo : hi) = mid;
    }
    s = std::exp(lo);
    for (int r = 0;; ++r) {
      q = quantise(s);
      mse = exact(q), ++rep.iterations;
      const double got = psnr(mse);
      if (got >= options.target_psnr_db || r == kExactRetries) {
        rep.target_reached = got >= options.target_psnr_db;
        break;
      }
      s *= std::pow(10.0, (got - options.target_psnr_db) / 20.0) * 0.995;
    }
  } else if (options.target_bytes > 0 && options.rate_search == RateSearch::kBisection) {
    rep.mode = "target_bytes";
    lo = std::log(peak * 1e-5);
    // Smallest step whose size fits: bytes fall as the step grows.
    auto fits = [&](double log_s) {
      ++rep.iterations;
      return size_fn(quantise(std::exp(log_s))) <= options.target_bytes;
    };
    rep.target_reached = fits(hi);
    if (rep.target_reached) {
      for (int i = 0; i < 14; ++i) {  // 14 halvings of a 13.8-e-fold bracket: ~0.1% in step
        const double mid = 0.5 * (lo + hi);
        (fits(mid) ? hi : lo) = mid;
      }
    }
    s = std::exp(hi);
    q = quantise(s);
    mse = exact(q);
  } else if (options.target_bytes > 0) {
    rep.mode = "target_bytes";
    // A rate model from the DCT values (one pass per step, no entropy coder), scaled to real bytes
    // by the size function: bytes(s) ~ empty + alpha * RateProxy(s). Each real size re-fits alpha
    // at the step tried, and the model is solved again: a few compressions instead of a bisection
    // over real sizes. The answer is the smallest step whose real size fits.
    auto real_bytes = [&](double step) {
      ++rep.iterations;
      return static_cast<double>(size_fn(quantise(step)));
    };
    const double empty_step = peak * 1e3;
    const double empty = real_bytes(empty_step);  // every value quantised to 0: the overhead
    rep.target_reached = empty <= options.target_bytes;
    double best_fit = empty_step;  // smallest step measured to fit
    if (rep.target_reached) {
      const MagnitudeHistogram histogram(dct, w, options.threads);
      // A safeguarded model search: the model's step, kept inside the bracket of the real sizes
      // measured so far (fitting: best_fit; too large: over), else the bracket's midpoint.
      double over = 0.0, step = s, bytes = real_bytes(step);
      for (int check = 0;; ++check) {
        if (bytes <= options.target_bytes) {
          best_fit = std::min(best_fit, step);
          if (bytes >= kRateUse * options.target_bytes) break;
        } else {
          over = std::max(over, step);
        }
        if (check == kRateChecks) break;
        const double alpha = (bytes - empty) / std::max(histogram.RateProxy(step), 1.0);
        const double want = (options.target_bytes * kRateAim - empty) / std::max(alpha, 1e-12);
        double a = over > 0 ? std::log(over) : lo, b = std::log(best_fit);
        const double bracket_lo = a, bracket_hi = b;
        for (int i = 0; i < kBisectSteps; ++i) {  // the proxy falls as the step grows
          const double mid = 0.5 * (a + b);
          (histogram.RateProxy(std::exp(mid)) > want ? a : b) = mid;
        }
        const double margin = 0.02 * (bracket_hi - bracket_lo);
        if (over > 0 && (b <= bracket_lo + margin || b >= bracket_hi - margin))
          b = 0.5 * (bracket_lo + bracket_hi);  // the model left the bracket: bisect
        step = std::exp(b);
        bytes = real_bytes(step);
      }
    }
    s = best_fit;
    q = quantise(s);
    mse = exact(q);
  } else {
    rep.mode = "quality";
    q = quantise(s);
    mse = exact(q);
  }
  size_t nonzero = 0, coded = 0;
  for (int p = 0; p < q.map_count(); ++p)
    for (int b = 0; b < q.block_count(); ++b) {
      if (!CarriesMap(q, b, p)) continue;
      coded += 64;
      for (int i = 0; i < 64; ++i) nonzero += q.maps[p][size_t(b) * 64 + i] != 0;
    }
  rep.step = s, rep.peak = peak, rep.mse = mse, rep.psnr_db = psnr(mse);
  rep.nonzero_fraction = coded ? double(nonzero) / coded : 0.0;
  if (size_fn) rep.bytes = size_fn(q);
  if (report) *report = rep;
  return q;
}

}  // namespace pif
