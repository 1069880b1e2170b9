#include "pif/sh_order.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "pif/sh.h"
#include "pif/sh_fit.h"
#include "pif/util/parallel_for.h"

namespace pif {
namespace {

constexpr double kSupportTolerance = 1e-6;  // R diagonal below this of its largest: not resolved

// Pixels and channels of block (bx, by) as columns: column j = pixel * channels + c.
struct BlockColumns {
  std::vector<size_t> pixels;  // pixel indices (y * width + x) of the block's pixels
};

BlockColumns ColumnsOf(int width, int height, int bx, int by) {
  BlockColumns out;
  for (int y = by * 8; y < std::min(height, by * 8 + 8); ++y)
    for (int x = bx * 8; x < std::min(width, bx * 8 + 8); ++x)
      out.pixels.push_back(static_cast<size_t>(y) * width + x);
  return out;
}

}  // namespace

NestedShFit::NestedShFit(const std::vector<Eigen::Vector3d>& light_dirs, int lmax,
                         ShBasisKind basis, bool density_weights)
    : lmax_(lmax), basis_(basis) {
  if (lmax < 0 || lmax > 15) throw std::invalid_argument("NestedShFit: lmax must be in 0..15");
  const int k = ShCount(lmax), n = static_cast<int>(light_dirs.size());
  if (n < k)
    throw std::invalid_argument("NestedShFit: " + std::to_string(n) + " lights cannot fit " +
                                std::to_string(k) + " coefficients (lmax " + std::to_string(lmax) +
                                ")");
  // The weights ShFitter gives these lights (its order does not change them).
  ShFitOptions weight_options;
  weight_options.lmax = 0;
  weight_options.density_weights = density_weights;
  weight_options.max_condition = 0.0;
  const ShFitter weighting(light_dirs, weight_options);
  coverage_sr_ = weighting.summary().coverage_sr;
  sqrt_w_ = weighting.weights().cwiseSqrt();
  std::vector<Eigen::Vector3d> dirs;
  for (const Eigen::Vector3d& d : light_dirs) dirs.push_back(d.normalized());
  const Eigen::MatrixXd a =
      sqrt_w_.asDiagonal() * (ShBasisMatrix(lmax, dirs) * ShFromBasis(basis, lmax));
  const Eigen::HouseholderQR<Eigen::MatrixXd> qr(a);
  Eigen::MatrixXd q = qr.householderQ() * Eigen::MatrixXd::Identity(n, k);
  r_ = qr.matrixQR().topRows(k).triangularView<Eigen::Upper>();
  for (int j = 0; j < k; ++j)
    if (r_(j, j) < 0.0) r_.row(j) *= -1.0, q.col(j) *= -1.0;
  const double top = r_.diagonal().cwiseAbs().maxCoeff();
  supported_lmax_ = -1;
  for (int l = 0; l <= lmax; ++l) {
    bool ok = true;
    for (int j = l * l; j < ShCount(l); ++j) ok = ok && r_(j, j) > kSupportTolerance * top;
    if (!ok) break;
    supported_lmax_ = l;
  }
  supported_lmax_ = std::max(supported_lmax_, 0);
  qt_w_ = (q.transpose() * sqrt_w_.asDiagonal()).cast<float>();
  q_ = q.cast<float>();
  r_inv_ = r_.triangularView<Eigen::Upper>().solve(Eigen::MatrixXd::Identity(k, k)).cast<float>();
  r_inv_ = r_inv_.triangularView<Eigen::Upper>();
}

void NestedShFit::Project(const Eigen::Ref<const Eigen::MatrixXf>& f, Eigen::MatrixXf* z,
                          Eigen::VectorXf* rss_top) const {
  if (f.rows() != light_count())
    throw std::invalid_argument("NestedShFit::Project: one row per light is needed");
  z->noalias() = qt_w_ * f;
  Eigen::MatrixXf residual = sqrt_w_.cast<float>().asDiagonal() * f;
  residual.noalias() -= q_ * *z;
  *rss_top = residual.colwise().squaredNorm().transpose();
}

void NestedShFit::Coefficients(const float* z, int l, float* out) const {
  const int k = coeff_count(), kl = ShCount(std::clamp(l, 0, lmax_));
  const Eigen::Map<const Eigen::VectorXf> zv(z, kl);
  Eigen::Map<Eigen::VectorXf> u(out, k);
  u.setZero();
  u.head(kl).noalias() = r_inv_.topLeftCorner(kl, kl) * zv;
}

BlockOrderStats MakeBlockOrderStats(int width, int height, const NestedShFit& fit) {
  BlockOrderStats s;
  s.blocks_x = (width + 7) / 8, s.blocks_y = (height + 7) / 8;
  s.lmax = fit.lmax(), s.lights = fit.light_count(), s.coverage_sr = fit.coverage_sr();
  s.rss.assign(static_cast<size_t>(s.block_count()) * (s.lmax + 1), 0.0);
  s.terms.assign(s.block_count(), 0);
  return s;
}

void AccumulateBlockStats(const Eigen::MatrixXf& z, const Eigen::VectorXf& rss_top, int x0, int y,
                          int count, int channels, BlockOrderStats* stats) {
  const int lmax = stats->lmax;
  std::vector<double> band(lmax + 1);
  for (int i = 0; i < count; ++i)
    for (int c = 0; c < channels; ++c) {
      const int col = i * channels + c;
      for (int l = 0; l <= lmax; ++l) {
        double e = 0.0;
        for (int k = l * l; k < ShCount(l); ++k) e += double(z(k, col)) * z(k, col);
        band[l] = e;
      }
      const int b = (y / 8) * stats->blocks_x + (x0 + i) / 8;
      double* rss = stats->rss.data() + static_cast<size_t>(b) * (lmax + 1);
      double above = rss_top[col];  // RSS_l = RSS_L + energy of the bands above l
      for (int l = lmax; l >= 0; --l) {
        rss[l] += above;
        above += band[l];
      }
      ++stats->terms[b];
    }
}

NestedProjection ProjectImages(const NestedShFit& fit,
                               const std::vector<const PlanarImage*>& images, int threads) {
  if (images.size() != static_cast<size_t>(fit.light_count()) || images.empty())
    throw std::invalid_argument("ProjectImages: one image per light is needed");
  const int w = images[0]->width(), h = images[0]->height(), ch = images[0]->planes();
  for (const PlanarImage* im : images)
    if (im->width() != w || im->height() != h || im->planes() != ch)
      throw std::invalid_argument("ProjectImages: the images differ in size or channels");
  NestedProjection out;
  out.z = ShMaps(w, h, ch, fit.lmax());
  out.z.basis = fit.basis();
  out.stats = MakeBlockOrderStats(w, h, fit);
  const int n = fit.light_count(), k = fit.coeff_count();
  // One job per row of blocks: no two jobs touch the same block's statistics.
  ParallelFor(out.stats.blocks_y, threads, [&](int by) {
    Eigen::MatrixXf f(n, static_cast<Eigen::Index>(w) * ch), z;
    Eigen::VectorXf rss;
    for (int y = by * 8; y < std::min(h, by * 8 + 8); ++y) {
      for (int i = 0; i < n; ++i)
        for (int c = 0; c < ch; ++c) {
          const float* row = images[i]->plane(c) + static_cast<size_t>(y) * w;
          for (int x = 0; x < w; ++x) f(i, x * ch + c) = row[x];
        }
      fit.Project(f, &z, &rss);
      for (int c = 0; c < ch; ++c)
        for (int kk = 0; kk < k; ++kk) {
          float* dst = out.z.map(c, kk) + static_cast<size_t>(y) * w;
          for (int x = 0; x < w; ++x) dst[x] = z(kk, x * ch + c);
        }
      AccumulateBlockStats(z, rss, 0, y, w, ch, &out.stats);
    }
  });
  return out;
}

double MeanCoeffs(const std::vector<uint8_t>& orders) {
  double sum = 0;
  for (uint8_t l : orders) sum += ShCount(l);
  return orders.empty() ? 0.0 : sum / orders.size();
}

std::vector<uint8_t> ChooseBlockOrders(const BlockOrderStats& s, const OrderChoiceOptions& o) {
  const int top = std::min(o.lmax, s.lmax), bottom = std::clamp(o.lmin, 0, top);
  std::vector<uint8_t> orders(s.block_count(), static_cast<uint8_t>(bottom));
  for (int b = 0; b < s.block_count(); ++b) {
    if (s.terms[b] == 0) continue;
    const double* rss = s.rss.data() + static_cast<size_t>(b) * (s.lmax + 1);
    // Expected relit MSE per term after coding at order l: held-out model error (GCV) plus the
    // noise of the K_l coded coefficients.
    std::vector<double> cost(top + 1, std::numeric_limits<double>::infinity());
    double best = std::numeric_limits<double>::infinity();
    const double n = s.block_lights.empty() ? s.lights : s.block_lights[b] / s.terms[b];
    for (int l = bottom; l <= top; ++l) {
      const double dof = 1.0 - double(ShCount(l)) / n;
      if (dof <= 0.0) break;
      cost[l] = rss[l] / (dof * dof) / (s.coverage_sr * s.terms[b]) + o.band_floor * ShCount(l);
      best = std::min(best, cost[l]);
    }
    for (int l = bottom; l <= top; ++l)
      if (cost[l] <= (1.0 + o.gcv_tolerance) * best) {
        orders[b] = static_cast<uint8_t>(l);
        break;
      }
  }
  return orders;
}

ShMaps OrderedCoefficients(const NestedShFit& fit, const ShMaps& z,
                           const std::vector<uint8_t>& orders, int threads) {
  const int w = z.width(), h = z.height(), k = fit.coeff_count();
  const int bx = (w + 7) / 8, by = (h + 7) / 8;
  if (z.lmax != fit.lmax()) throw std::invalid_argument("OrderedCoefficients: lmax differs");
  if (orders.size() != static_cast<size_t>(bx) * by)
    throw std::invalid_argument("OrderedCoefficients: one order per 8x8 block is needed");
  ShMaps out(w, h, z.channels, z.lmax);
  out.basis = fit.basis();
  ParallelFor(by, threads, [&](int row) {
    std::vector<float> zi(k), u(k);
    for (int col = 0; col < bx; ++col) {
      const int l = std::min<int>(orders[row * bx + col], fit.lmax());
      for (size_t p : ColumnsOf(w, h, col, row).pixels)
        for (int c = 0; c < z.channels; ++c) {
          for (int kk = 0; kk < k; ++kk) zi[kk] = z.map(c, kk)[p];
          fit.Coefficients(zi.data(), l, u.data());
          for (int kk = 0; kk < k; ++kk) out.map(c, kk)[p] = u[kk];
        }
    }
  });
  return out;
}

Status FitShMapsPerBlockOrder(const std::vector<Eigen::Vector3d>& light_dirs,
                              const std::vector<const PlanarImage*>& images,
                              const ShFitOptions& options, const std::vector<uint8_t>& orders,
                              ShMaps* out, ShFitSummary* top_summary) {
  if (images.empty()) return Status::InvalidInput("SH fit: no images");
  const int w = images[0]->width(), h = images[0]->height(), bx = (w + 7) / 8;
  if (orders.size() != static_cast<size_t>(bx) * ((h + 7) / 8))
    throw std::invalid_argument("FitShMapsPerBlockOrder: one order per 8x8 block is needed");
  const int top = *std::max_element(orders.begin(), orders.end());
  *out = ShMaps();
  for (int l = 0; l <= top; ++l) {
    if (std::find(orders.begin(), orders.end(), l) == orders.end()) continue;
    ShFitOptions at = options;
    at.lmax = l;
    ShFitSummary summary;
    ShMaps maps;
    if (Status s = FitShMaps(light_dirs, images, at, &maps, &summary); !s.ok()) return s;
    if (out->coeffs.empty()) {
      *out = ShMaps(w, h, maps.channels, top);
      out->basis = maps.basis;
    }
    if (l == top && top_summary) *top_summary = summary;
    for (int c = 0; c < maps.channels; ++c)
      for (int k = 0; k < maps.coeff_count(); ++k) {
        const float* src = maps.map(c, k);
        float* dst = out->map(c, k);
        for (int y = 0; y < h; ++y)
          for (int x = 0; x < w; ++x)
            if (orders[(y / 8) * bx + x / 8] == l) dst[size_t(y) * w + x] = src[size_t(y) * w + x];
      }
  }
  return Status::Ok();
}

Status ChooseLambdaByGcv(const std::vector<Eigen::Vector3d>& light_dirs,
                         const std::vector<const PlanarImage*>& images, const ShFitOptions& options,
                         const std::vector<double>& ladder, int pixel_stride, LambdaChoice* out) {
  if (images.empty() || images.size() != light_dirs.size())
    return Status::InvalidInput("SH fit: give one image per light direction");
  if (ladder.empty() || pixel_stride < 1)
    throw std::invalid_argument("ChooseLambdaByGcv: an empty ladder or a stride below 1");
  const int w = images[0]->width(), h = images[0]->height(), ch = images[0]->planes();
  const int n = static_cast<int>(light_dirs.size());
  *out = LambdaChoice{};
  out->ladder = ladder;
  // The scored samples: pixels on the stride whose samples the fitter keeps, one column each.
  ShFitOptions probe = options;
  probe.lambda = ladder.front();
  std::vector<float> columns;
  {
    const ShFitter keep(light_dirs, probe);
    for (int y = pixel_stride / 2; y < h; y += pixel_stride)
      for (int x = pixel_stride / 2; x < w; x += pixel_stride)
        for (int c = 0; c < ch; ++c) {
          bool ok = true;
          for (int i = 0; i < n && ok; ++i) ok = keep.KeepSample(images[i]->at(x, y, c));
          if (!ok) continue;
          for (int i = 0; i < n; ++i) columns.push_back(images[i]->at(x, y, c));
        }
  }
  const Eigen::Map<const Eigen::MatrixXf> f(columns.data(), n, columns.size() / n);
  out->pixels = f.cols() / std::max(1, ch);
  std::vector<Eigen::Vector3d> dirs;
  for (const Eigen::Vector3d& d : light_dirs) dirs.push_back(d.normalized());
  double best = std::numeric_limits<double>::infinity();
  for (double lambda : ladder) {
    ShFitOptions at = options;
    at.lambda = lambda;
    const ShFitter fitter(light_dirs, at);
    if (!fitter.usable()) return Status::InvalidInput("SH fit: " + fitter.summary().message);
    const Eigen::MatrixXd a = ShBasisMatrix(at.lmax, dirs) *
                              ShFromBasis(fitter.summary().basis, at.lmax);  // unweighted design
    const Eigen::MatrixXd hat = a * fitter.solve_matrix();                   // N x N
    const Eigen::MatrixXf residual = (Eigen::MatrixXd::Identity(n, n) - hat).cast<float>() * f;
    const Eigen::VectorXf wt = fitter.weights().cast<float>();
    const double rss = (wt.asDiagonal() * residual.cwiseAbs2()).sum();
    const double dof = hat.trace(), denom = 1.0 - dof / n;
    const double score = denom > 0 ? rss / (denom * denom) / std::max<Eigen::Index>(1, f.cols())
                                   : std::numeric_limits<double>::infinity();
    out->gcv.push_back(score);
    out->dof.push_back(dof);
    if (score < best) best = score, out->lambda = fitter.summary().lambda;
  }
  return Status::Ok();
}

}  // namespace pif
