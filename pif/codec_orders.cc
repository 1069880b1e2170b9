// Per-block SH orders in the codec (CodecOptions::block_lmax): which blocks carry which maps, the
// truncation, and the triangular whitening that keeps a truncation exact.
#include <Eigen/Cholesky>
#include <Eigen/Dense>
#include <stdexcept>

#include "pif/codec.h"
#include "pif/sh.h"

namespace pif {

void TriangularWhiteningMatrices(const Eigen::MatrixXd& gram, double floor,
                                 std::vector<float>* decode, Eigen::MatrixXd* encode) {
  const int k = static_cast<int>(gram.rows());
  const double top = std::max(gram.diagonal().maxCoeff(), 1e-300);
  const Eigen::MatrixXd g = gram + floor * top * Eigen::MatrixXd::Identity(k, k);
  const Eigen::LLT<Eigen::MatrixXd> llt(g);
  if (llt.info() != Eigen::Success)
    throw std::invalid_argument("codec: the test lights' Gram matrix is not positive definite");
  const Eigen::MatrixXd u = llt.matrixU();
  const Eigen::MatrixXd d = u.triangularView<Eigen::Upper>().solve(Eigen::MatrixXd::Identity(k, k));
  decode->assign(static_cast<size_t>(k) * k, 0.0f);
  Eigen::MatrixXd d_float = Eigen::MatrixXd::Zero(k, k);
  for (int r = 0; r < k; ++r)
    for (int c = r; c < k; ++c) d_float(r, c) = (*decode)[r * k + c] = static_cast<float>(d(r, c));
  // The inverse of an upper-triangular matrix is upper triangular: solve, do not invert.
  *encode = d_float.triangularView<Eigen::Upper>().solve(Eigen::MatrixXd::Identity(k, k));
  *encode = encode->triangularView<Eigen::Upper>();
}

bool CarriesMap(const QuantisedMaps& q, int block, int map) {
  if (!q.coded_blocks[block]) return false;
  return q.block_lmax.empty() || ShBand(map % ShCount(q.lmax)) <= q.block_lmax[block];
}

void TruncateBlockOrders(const std::vector<uint8_t>& block_lmax, ShMaps* maps) {
  if (block_lmax.empty()) return;
  const int w = maps->width(), h = maps->height(), bx = (w + 7) / 8, by = (h + 7) / 8;
  if (block_lmax.size() != static_cast<size_t>(bx) * by)
    throw std::invalid_argument("codec: block orders do not match the maps' 8x8 blocks");
  for (uint8_t l : block_lmax)
    if (l > maps->lmax) throw std::invalid_argument("codec: a block order exceeds the maps' lmax");
  const int k_count = maps->coeff_count();
  for (int c = 0; c < maps->channels; ++c)
    for (int k = 1; k < k_count; ++k) {
      const int band = ShBand(k);
      float* plane = maps->map(c, k);
      for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x)
          if (band > block_lmax[(y / 8) * bx + x / 8]) plane[static_cast<size_t>(y) * w + x] = 0;
    }
}

}  // namespace pif
