// NearLightShAccumulator::SolveOrdered: the direct route with the SH order chosen per 8x8 block
// (pif/sh_order.h). Each pixel's regularised normal matrix M + λP is nested in band order (the
// penalty is, T is upper triangular), so with its Cholesky factor L and z = L^-1 b, the order-l
// solution is L_l^-T z_l and its penalised residual is E - |z_l|^2 (E = the sum of w y^2): one
// factorisation gives every order's fit and error. Blocks choose their order from the summed
// residuals (ChooseBlockOrders, with each block's mean sample count as the GCV's N).
#include <Eigen/Cholesky>
#include <unordered_map>

#include "capture/near_light_sh.h"
#include "pif/sh.h"
#include "pif/sh_order.h"
#include "pif/util/parallel_for.h"

namespace pif {

ShMaps NearLightShAccumulator::SolveOrdered(std::vector<uint8_t>* mask,
                                            NearLightShReport* report) const {
  const int s = options_.tile_px, L = options_.lmax;
  const int bx_count = (width_ + 7) / 8, by_count = (height_ + 7) / 8;
  const int min_samples = MinSamples();
  BlockOrderStats stats;
  stats.blocks_x = bx_count, stats.blocks_y = by_count, stats.lmax = L;
  stats.coverage_sr = coverage_sr_;
  stats.rss.assign(static_cast<size_t>(bx_count) * by_count * (L + 1), 0.0);
  stats.terms.assign(static_cast<size_t>(bx_count) * by_count, 0);
  stats.block_lights.assign(stats.terms.size(), 0.0);
  std::vector<uint8_t> orders;
  ShMaps maps(width_, height_, channels_, L);
  maps.basis = ShBasisKind::kHemisphereSh;
  mask->assign(points_.size(), 0);
  std::vector<int64_t> masked(by_count, 0), own(by_count, 0), dark(by_count, 0),
      fallback(by_count, 0);
  // Pass 0 gathers each block's residuals per order, pass 1 solves at the chosen orders. A job
  // is a row of blocks: no two jobs touch one block.
  for (int pass = 0; pass < 2; ++pass) {
    if (pass == 1) {
      OrderChoiceOptions choice;
      choice.lmin = std::min(1, L), choice.lmax = L;
      choice.gcv_tolerance = options_.gcv_tolerance, choice.band_floor = options_.band_floor;
      orders = ChooseBlockOrders(stats, choice);
    }
    ParallelFor(by_count, options_.threads, [&](int by) {
      std::unordered_map<size_t, std::pair<Eigen::MatrixXd, Eigen::LLT<Eigen::MatrixXd>>> tiles;
      Eigen::MatrixXd rhs(K_, channels_), own_n;
      for (int y = by * 8; y < std::min(height_, by * 8 + 8); ++y)
        for (int x = 0; x < width_; ++x) {
          const size_t p = static_cast<size_t>(y) * width_ + x;
          if (kept_[p] < min_samples || !(signal_[p] >= options_.min_mean_signal * kept_[p])) {
            if (pass == 1) ++masked[by], dark[by] += kept_[p] >= min_samples;
            continue;
          }
          const int ty = y / s;
          const size_t tile = static_cast<size_t>(ty) * tiles_x_ + x / s;
          auto it = tiles.find(tile);
          if (it == tiles.end()) {
            Eigen::MatrixXd n = TileNormal(tile);
            Eigen::LLT<Eigen::MatrixXd> llt(n);
            it = tiles.emplace(tile, std::make_pair(std::move(n), std::move(llt))).first;
          }
          const Eigen::LLT<Eigen::MatrixXd>* factor = &it->second.second;
          Eigen::LLT<Eigen::MatrixXd> own_llt;
          if (OwnNormal(p, ty, it->second.first, &own_n)) {
            own_llt.compute(own_n);
            factor = &own_llt;
            if (pass == 1) ++own[by], fallback[by] += kept_[p] < K_;
          }
          for (int c = 0; c < channels_; ++c)
            for (int k = 0; k < K_; ++k) rhs(k, c) = rhs_[(p * channels_ + c) * K_ + k];
          const Eigen::MatrixXd z = factor->matrixL().solve(rhs);
          const int b = by * bx_count + x / 8;
          if (pass == 0) {
            for (int c = 0; c < channels_; ++c) {
              double fitted = 0.0;  // |z_l|^2, growing with the order
              double* rss = &stats.rss[static_cast<size_t>(b) * (L + 1)];
              for (int l = 0; l <= L; ++l) {
                for (int k = l * l; k < ShCount(l); ++k) fitted += z(k, c) * z(k, c);
                rss[l] += std::max(0.0, energy_[p * channels_ + c] - fitted);
              }
              ++stats.terms[b];
              stats.block_lights[b] += kept_[p];
            }
            continue;
          }
          const int kl = ShCount(orders[b]);
          // L^T's leading block is L_l^T: back substitution on it.
          const Eigen::MatrixXd lt = factor->matrixLLT().topLeftCorner(kl, kl).transpose();
          const Eigen::MatrixXd u = lt.triangularView<Eigen::Upper>().solve(z.topRows(kl));
          if (!u.allFinite()) {
            ++masked[by];
            continue;
          }
          (*mask)[p] = 1;
          for (int c = 0; c < channels_; ++c)
            for (int k = 0; k < kl; ++k) maps.map(c, k)[p] = static_cast<float>(u(k, c));
        }
    });
  }
  *report = FinishReport(masked, own, dark, fallback);
  report->block_lmax = orders;
  return maps;
}

}  // namespace pif
