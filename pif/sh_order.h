#pragma once
// Model only what a scene needs: the SH order chosen per 8x8 block from the data.
//
// For light directions shared by every pixel (far lights), the weighted design W^1/2 A (A = the SH
// basis at the lights, in the output basis, columns in band order) is factored once, A_w = Q R, so
// the least-squares fits of every order are nested: with z = Q^T W^1/2 f the order-l fit is
// u_l = R_l^-1 z_l (R_l the leading K_l x K_l block, K_l = (l+1)^2) and its weighted residual is
// RSS_l = RSS_L + sum_{j >= K_l} z_j^2, exactly. One projection gives every order's fit and error.
//
// The rule (ChooseBlockOrders), per block, over its pixels and channels:
//  1. cross-validation: GCV_l = RSS_l / (1 - K_l / N)^2 (N lights), an estimate of the held-out
//     error; the best GCV over the orders is the capture's own noise plus what no order fits. The
//     smallest order whose GCV is within (1 + gcv_tolerance) of the block's best is kept.
//  2. rate: each coded coefficient costs band_floor of relit MSE (radiance^2) in the comparison,
//     so a band that removes less than that per coefficient is not worth its bytes. The codec's
//     floor is QuantiserBandFloor(step): one quantised DCT value (step^2 / 12) spread over the 64
//     pixels of its block, the least a coded coefficient adds.
// The order minimises GCV_l / (coverage * terms) + band_floor * K_l, the expected relit MSE after
// coding; the smallest order within (1 + gcv_tolerance) of that minimum is kept.

#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "pif/image.h"
#include "pif/sh_fit.h"

namespace pif {

// The nested fits of one set of shared light directions.
class NestedShFit {
 public:
  // Factors the design for `light_dirs` (light frame, normalised here) up to band lmax in `basis`,
  // with the sample weights of ShFitter (density_weights: local solid angle; else equal), summing
  // to the solid angle the lights cover. Throws std::invalid_argument for no lights, lmax outside
  // 0..15, or fewer lights than coefficients.
  NestedShFit(const std::vector<Eigen::Vector3d>& light_dirs, int lmax, ShBasisKind basis,
              bool density_weights);

  int lmax() const { return lmax_; }
  int coeff_count() const { return static_cast<int>(r_.rows()); }
  int light_count() const { return static_cast<int>(sqrt_w_.size()); }
  ShBasisKind basis() const { return basis_; }
  // Solid angle the sample weights sum to (sr): RSS / coverage_sr is a mean over the lights.
  double coverage_sr() const { return coverage_sr_; }
  // Largest order whose R diagonal stays above 1e-6 of its largest entry (the lights resolve it).
  int supported_lmax() const { return supported_lmax_; }

  // Projections z = Q^T W^1/2 f (K x P) and the top order's weighted residual ||W^1/2 f - Q z||^2
  // per column (P) of samples f (lights x P columns). Float, two matrix products.
  void Project(const Eigen::Ref<const Eigen::MatrixXf>& f, Eigen::MatrixXf* z,
               Eigen::VectorXf* rss_top) const;

  // Coefficients of order l from projections (first K_l entries used) into out (K floats; those
  // beyond K_l set to 0): u_l = R_l^-1 z_l.
  void Coefficients(const float* z, int l, float* out) const;

 private:
  int lmax_ = 0;
  ShBasisKind basis_ = ShBasisKind::kSh;
  double coverage_sr_ = 0.0;
  int supported_lmax_ = 0;
  Eigen::VectorXd sqrt_w_;  // sqrt of the sample weights
  Eigen::MatrixXf qt_w_;    // Q^T W^1/2 (K x N)
  Eigen::MatrixXf q_;       // Q (N x K), for the residual
  Eigen::MatrixXd r_;       // R (K x K), upper triangular
  Eigen::MatrixXf r_inv_;   // R^-1, upper triangular: its leading K_l block is R_l^-1
};

// Per-block error of every order, accumulated over the block's pixels and channels.
struct BlockOrderStats {
  int blocks_x = 0, blocks_y = 0;
  int lmax = 0;
  int lights = 0;              // N of the GCV
  double coverage_sr = 0.0;    // sample weights' sum (RSS / coverage_sr = relit MSE over lights)
  std::vector<double> rss;     // per block, per order 0..lmax: weighted RSS summed (radiance^2 sr)
  std::vector<int64_t> terms;  // per block: pixels x channels summed
  // Per block: the sum over its terms of their sample counts, when pixels have their own (the
  // GCV's N is then its mean); empty = `lights` everywhere.
  std::vector<double> block_lights;

  int block_count() const { return blocks_x * blocks_y; }
};

// The rate term of a codec step (radiance): step^2 / (12 * 64).
inline double QuantiserBandFloor(double step) { return step * step / (12.0 * 64.0); }

// Options of the choice.
struct OrderChoiceOptions {
  int lmin = 1;                 // no block below this order
  int lmax = 8;                 // nor above this one (capped at the stats' and the fit's lmax)
  double gcv_tolerance = 0.05;  // rule 1: within (1 + tol) of the block's best GCV
  double band_floor = 0.0;      // rule 2: relit MSE per coefficient a band must remove (radiance^2)
};

// The projections of a whole image set at one order (the z maps) and their block statistics: the
// input of ChooseBlockOrders and OrderedCoefficients. images[i] is the photo under light i.
struct NestedProjection {
  ShMaps z;  // K_L projections per pixel and channel, in ShMaps' layout
  BlockOrderStats stats;
};
NestedProjection ProjectImages(const NestedShFit& fit,
                               const std::vector<const PlanarImage*>& images, int threads);

// Accumulates the block statistics of one run of pixels: z and rss_top from Project for pixels
// (x0 .. x0 + count - 1, y) of `channels` channels, column = pixel * channels + channel.
void AccumulateBlockStats(const Eigen::MatrixXf& z, const Eigen::VectorXf& rss_top, int x0, int y,
                          int count, int channels, BlockOrderStats* stats);

// Empty statistics for a width x height image (8x8 blocks) at `fit`'s order and lights.
BlockOrderStats MakeBlockOrderStats(int width, int height, const NestedShFit& fit);

// Mean coefficients per pixel and channel of an order map (0 for an empty one).
double MeanCoeffs(const std::vector<uint8_t>& orders);

// The order of each block by the rule above (blocks with no terms get lmin).
std::vector<uint8_t> ChooseBlockOrders(const BlockOrderStats& stats,
                                       const OrderChoiceOptions& options);

// Coefficient maps from projections, each block at its order (bands above it are 0): the maps the
// codec takes with CodecOptions::block_lmax = orders. A uniform order: orders of one value.
ShMaps OrderedCoefficients(const NestedShFit& fit, const ShMaps& z,
                           const std::vector<uint8_t>& orders, int threads);

// Fits every pixel with the product's fitter (FitShMaps: its λ, conditioning and sample masks) at
// its block's order, into *maps: one FitShMaps per distinct order, each block taken from its own.
// The result has lmax = the largest order used (options.lmax is ignored); bands above a block's
// order are 0. The hemisphere basis is nested (ShFromBasis is a QR in band order), so the orders
// share one basis. Fails as FitShMaps does.
Status FitShMapsPerBlockOrder(const std::vector<Eigen::Vector3d>& light_dirs,
                              const std::vector<const PlanarImage*>& images,
                              const ShFitOptions& options, const std::vector<uint8_t>& orders,
                              ShMaps* maps, ShFitSummary* top_summary);

// The Tikhonov weight chosen from the data: for each λ of a ladder, the shared-direction fit's
// generalised cross-validation score GCV(λ) = RSS(λ) / (1 - tr H(λ) / N)^2 (H the hat matrix of
// the regularised fit, RSS weighted as the fit is), summed over a strided subset of the pixels
// whose samples are all kept; the λ of the smallest score wins.
struct LambdaChoice {
  double lambda = 0.0;         // the chosen λ (as the fitter applies it: raised for conditioning)
  std::vector<double> ladder;  // the λ tried
  std::vector<double> gcv;     // their scores (radiance^2 sr per term)
  std::vector<double> dof;     // tr H: the fit's effective degrees of freedom
  int64_t pixels = 0;          // pixels scored
};

// options.lambda is ignored; options.max_condition still raises a λ too small to be conditioned.
// pixel_stride: every pixel_stride-th pixel in x and in y is scored (>= 1). Fails as FitShMaps
// does for bad options or images.
Status ChooseLambdaByGcv(const std::vector<Eigen::Vector3d>& light_dirs,
                         const std::vector<const PlanarImage*>& images, const ShFitOptions& options,
                         const std::vector<double>& ladder, int pixel_stride, LambdaChoice* choice);

}  // namespace pif
