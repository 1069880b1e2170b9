#pragma once
// The inter-pixel codec of the SH maps (Wong et al.: neighbouring pixels have similar SH
// coefficients, so each map is an image): 8x8 orthonormal DCT, uniform quantisation with a step per
// map chosen by rate control, zig-zag order. Entropy coding (zstd) and the file are in pif/io.
//
// Why one common step: with an orthonormal SH basis over the relighting domain and an orthonormal
// DCT, the relit MSE averaged over lights is the coefficient MSE summed over maps (Parseval), so at
// high rate the MSE-optimal allocation is one step for every map and frequency (reverse
// water-filling). kCommon is the default; the per-map rules exist to measure that claim.

#include <Eigen/Core>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "pif/image.h"

namespace pif {

// How the per-map quantisation steps relate to the common scale s.
enum class StepRule {
  kCommon,       // step_k = s for every map (MSE-optimal for an orthonormal basis)
  kPerMapRange,  // step_k = s * range_k / mean range (per-plane 8-bit scaling of RTI files)
  kPerMapStd,    // step_k = s * std_k / mean std
};

// Name of a step rule ("common", "per_map_range", "per_map_std").
const char* StepRuleName(StepRule rule);

// Decorrelation of the colour channels before the DCT.
enum class ColourTransform {
  kNone,  // code the channels as they are
  kKlt,   // rotate the channels by the eigenvectors of their second-moment matrix (orthonormal, so
          // the relit MSE and the optimality of one common step are unchanged)
};

// How target_bytes finds its step.
enum class RateSearch {
  kModel,      // a rate model from the DCT values, fitted to a few real sizes (the default)
  kBisection,  // bisection over real sizes: 15 compressions (the slow reference)
};

// Options of the codec's encoder and rate control.
struct CodecOptions {
  // 1..100: common step s = peak * 0.01 * 2^((50 - quality) / 6); +6 halves the step (~ +6 dB).
  double quality = 50.0;
  // > 0: search s so the relit PSNR at the test lights reaches this (dB); overrides quality.
  double target_psnr_db = 0.0;
  // > 0: search s so the encoded size is at most this (bytes); needs a size function. Overrides
  // quality; exclusive with target_psnr_db.
  int64_t target_bytes = 0;
  // How target_bytes searches (kModel: about 3 compressions; kBisection: 15).
  RateSearch rate_search = RateSearch::kModel;
  // Step of each map relative to the common scale.
  StepRule step_rule = StepRule::kCommon;
  // Quantiser rounding offset in steps: q = sign(x) floor(|x|/step + rounding); 0.5 = nearest.
  double rounding = 0.5;
  // Peak for PSNR (radiance unit); 0 = the largest relit value of the input at the test lights.
  double peak = 0.0;
  // Colour decorrelation (used when there are 2 or more channels).
  ColourTransform colour_transform = ColourTransform::kKlt;
  // With a test basis: code the coefficients in the basis that is orthonormal over the test lights
  // (whitening by the Gram matrix G = V L V^T: c' = L^1/2 V^T c), where one common step is again
  // MSE-optimal. A raw SH basis is not orthonormal on a hemisphere of lights.
  bool whiten = true;
  // Whitening floor: eigenvalues of G below this fraction of the largest are raised to it, which
  // bounds the decoder's amplification of quantisation error in directions the lights barely see.
  double whiten_floor = 1e-4;
  // Worker threads (over maps).
  int threads = 2;
  // Per 8x8 block (raster order), the highest SH band coded there; empty = lmax in every block.
  // Coefficients of higher bands are dropped (coded as nothing, decoded as 0). With a per-block
  // order the whitening is triangular (TriangularWhiteningMatrices), so truncation survives it.
  std::vector<uint8_t> block_lmax;

  // False with the violated rule in *why.
  bool Check(std::string* why) const;
};

// A per-pixel mask: width * height bytes, nonzero = the pixel belongs to the scene. Blocks with no
// scene pixel are not coded at all; scene-less pixels of partial blocks are filled with the block's
// scene mean before the DCT (cheap to code) and decode to 0.
using PixelMask = std::vector<uint8_t>;

// DCT coefficients (float) or quantised values (int32) of every map, in one layout: map index
// c * ShCount(lmax) + k; per map blocks_x * blocks_y blocks in raster order, 64 values per block in
// zig-zag order. Edge blocks are padded by replicating the last row/column.
template <typename T>
struct BlockMaps {
  int width = 0;
  int height = 0;
  int channels = 0;
  int lmax = 0;
  std::vector<uint8_t> coded_blocks;  // per block: 1 = coded; 0 = outside the mask, all values 0
  std::vector<std::vector<T>> maps;   // per map: blocks * 64 values

  int blocks_x() const { return (width + 7) / 8; }
  int blocks_y() const { return (height + 7) / 8; }
  int block_count() const { return blocks_x() * blocks_y(); }
  int map_count() const { return channels * ShCount(lmax); }
};

// Quantised maps plus their steps: the codec's lossless payload.
struct QuantisedMaps : BlockMaps<int32_t> {
  std::vector<float> steps;  // per map: radiance unit per quantum
  // Orthonormal colour rotation M (channels x channels, row-major) applied before the DCT: coded
  // channel i = sum_j M(i, j) input channel j; the decoder applies M^T. Empty = identity.
  std::vector<float> colour_matrix;
  // Coefficient decode matrix D (K x K, row-major, K = ShCount(lmax)): the decoder's SH
  // coefficients are c_k = sum_j D(k, j) c'_j of the coded ones. Empty = identity.
  std::vector<float> coeff_matrix;
  // Per block: the highest SH band coded (maps of higher bands carry nothing there); empty = lmax
  // everywhere. With it, coeff_matrix must be upper triangular (see CarriesMap).
  std::vector<uint8_t> block_lmax;
};

// Whether block b of q carries map `map` (c * K + k): the block is coded and band(k) is at most
// the block's order.
bool CarriesMap(const QuantisedMaps& q, int block, int map);

// Zeroes, in every block, the SH coefficients of bands above the block's order (block_lmax as in
// CodecOptions; empty = nothing to do). Throws std::invalid_argument on a size or band mismatch.
void TruncateBlockOrders(const std::vector<uint8_t>& block_lmax, ShMaps* maps);

// The whitening pair of a Gram matrix (pif/codec.h CodecOptions::whiten): decode matrix D =
// V L^-1/2 as float (row-major) and the encode matrix W = D^-1 (computed from the float D, so
// encoder and decoder agree exactly). Eigenvalues are floored at floor * the largest.
void WhiteningMatrices(const Eigen::MatrixXd& gram, double floor, std::vector<float>* decode,
                       Eigen::MatrixXd* encode);

// The common step s of a quality (CodecOptions::quality) for a PSNR peak: peak * 0.01 *
// 2^((50 - quality) / 6), so +6 halves the step.
double QualityStep(double quality, double peak);

// Whitening by an upper-triangular factor, for per-block orders: G + floor * max(diag G) I =
// U^T U (Cholesky), encode W = U, decode D = U^-1 (both upper triangular, so coefficients of a
// truncated order stay 0 in the coded domain and after decoding). Same outputs as above.
void TriangularWhiteningMatrices(const Eigen::MatrixXd& gram, double floor,
                                 std::vector<float>* decode, Eigen::MatrixXd* encode);

// Applies a K x K coefficient matrix to every pixel and channel: c_k <- sum_j m(k, j) c_j.
void ApplyCoeffMatrix(const Eigen::MatrixXf& m, ShMaps* maps, int threads);

// The KLT colour rotation of maps (channels x channels, row-major, rows = eigenvectors of the
// channels' second-moment matrix over scene pixels and all coefficients, largest first).
std::vector<float> KltColourMatrix(const ShMaps& maps, const PixelMask* mask);

// Applies a colour matrix (row-major channels x channels) to every pixel and coefficient:
// out channel i = sum_j m(i, j) in channel j; transpose = true applies m^T.
void ApplyColourMatrix(const std::vector<float>& m, bool transpose, ShMaps* maps, int threads);

// What the encoder chose and reached.
struct CodecReport {
  std::string mode;             // "quality", "target_psnr" or "target_bytes"
  std::string step_rule;        // StepRuleName of the rule used
  double step = 0.0;            // common scale s (radiance unit)
  double peak = 0.0;            // PSNR peak used (radiance unit)
  double mse = 0.0;             // relit MSE at the test lights, decoded vs input (radiance^2)
  double psnr_db = 0.0;         // 10 log10(peak^2 / mse); +inf if mse == 0
  double nonzero_fraction = 0;  // quantised values != 0, over coded values
  int64_t bytes = -1;           // size from the size function, -1 if none was given
  int iterations = 0;           // rate-control evaluations
  bool target_reached = true;   // false if a PSNR or byte target could not be met
  int test_lights = 0;          // rows of the test basis (0 = sphere mean, no basis)
};

// Encoded size of quantised maps in bytes (pif/io provides the zstd one).
using SizeFunction = std::function<int64_t(const QuantisedMaps&)>;

// Forward 8x8 DCT of every map (threads over maps). `mask` may be null (all pixels coded).
// Throws std::invalid_argument if the mask size does not match.
BlockMaps<float> TransformMaps(const ShMaps& maps, const PixelMask* mask, int threads);

// Quantises DCT maps with one step per map (steps.size() == map_count(), each > 0).
QuantisedMaps QuantiseMaps(const BlockMaps<float>& dct, const std::vector<float>& steps,
                           double rounding, int threads);

// Dequantises, inverse-transforms and undoes the colour rotation; pixels outside `mask` (may be
// null) are set to 0. Fast path (pif/codec_decode.cc): threads over blocks, the colour and
// coefficient matrices applied to each block's nonzero DCT values, one inverse DCT for all maps.
ShMaps DecodeShMaps(const QuantisedMaps& q, const PixelMask* mask, int threads);
// Slow reference of DecodeShMaps, for tests: per map dequantise and InverseDct8x8, then
// ApplyColourMatrix, ApplyCoeffMatrix and the mask over the pixels.
ShMaps DecodeShMapsReference(const QuantisedMaps& q, const PixelMask* mask, int threads);

// One nonzero quantised value of a block, as the fast decoder takes it.
struct BlockValue {
  uint16_t map = 0;    // coded map index c * K + k
  uint8_t zigzag = 0;  // zig-zag index in the block, 0..63
  int32_t value = 0;   // quantised value (nonzero)
};

// DecodeShMaps block by block, for readers that entropy-decode straight into it (pif/io): made
// from the size, steps and matrices of `q` (q.maps and q.coded_blocks are not used).
class BlockDecoder {
 public:
  // Throws std::invalid_argument if the steps, matrices or mask do not match q's size.
  BlockDecoder(const QuantisedMaps& q, const PixelMask* mask);
  ~BlockDecoder();
  // Writes block (bx, by) of every map of *out (q's size) from its nonzero values, zero outside
  // the mask; none = leaves it as it is (0). Values ordered by map, then zig-zag index, give
  // DecodeShMaps' result exactly. Thread-safe for distinct blocks.
  void Decode(int bx, int by, const BlockValue* values, size_t count, ShMaps* out) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// Gram matrix G = B^T B / n of a test basis B (n_lights x K, row i = SH values at light i), so
// that the relit MSE of a coefficient error e is e^T G e. With no basis (null), G = I / (4 pi): the
// mean over the sphere for an orthonormal basis.
Eigen::MatrixXd RelitGram(const Eigen::MatrixXd* test_basis, int coeff_count);

// Relit MSE between two map sets of equal size: mean over scene pixels, channels and test lights
// of the squared difference of the relit values, e^T G e. Throws std::invalid_argument on a size
// mismatch.
double RelitMse(const ShMaps& a, const ShMaps& b, const Eigen::MatrixXd& gram,
                const PixelMask* mask);

// Largest relit value of `maps` at the test lights, over (up to 65536 evenly strided) scene pixels
// and all channels.
double RelitPeak(const ShMaps& maps, const Eigen::MatrixXd& test_basis, const PixelMask* mask);

// Encodes SH maps: DCT, rate control (quality, target PSNR or target bytes), quantisation.
// test_basis: n_lights x ShCount(lmax) SH values at the lights the PSNR is measured at (null: the
// sphere mean; then options.peak must be > 0). size_fn is needed for target_bytes and fills
// report->bytes. Throws std::invalid_argument for bad options or mismatched sizes.
QuantisedMaps EncodeShMaps(const ShMaps& maps, const CodecOptions& options,
                           const Eigen::MatrixXd* test_basis, const PixelMask* mask,
                           const SizeFunction& size_fn, CodecReport* report);

// Zeroth-order entropy of the quantised values in bits (sum over maps of count * H(map)): a rate
// estimate without an entropy coder.
double EntropyBits(const QuantisedMaps& q);

}  // namespace pif
