#pragma once
// Least-squares SH fitting from irregular light directions (a handheld light never lands on grid
// points): min ||W^1/2 (A T u - f)||^2 + λ Σ l(l+1) c_lm^2 with c = T u, solved by SVD of the
// stacked system (never normal equations), with rank detection, an automatic conditioning λ, a
// hemisphere-orthonormal output basis for table-top data, and per-pixel sample masks
// (sh-numerics.md §2). The system is factored once for an image set's shared light directions;
// only pixels with masked samples (saturated, black, NaN/Inf) get their own solve.

#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "pif/image.h"
#include "pif/util/status.h"

namespace pif {

// Which coefficient basis the fit returns.
enum class ShFitBasis {
  kAuto,          // kHemisphereSh when every light has z >= 0, else kSh
  kSh,            // the paper's SH
  kHemisphereSh,  // SH orthonormalised on the upper hemisphere (bounded coefficients)
};

// Options of the SH fitter.
struct ShFitOptions {
  int lmax = 4;                          // highest SH band fitted (0..30)
  ShFitBasis basis = ShFitBasis::kAuto;  // output coefficient basis
  // Tikhonov weight λ on Σ l(l+1) c_lm^2 (SH coefficients), with sample weights summing to the
  // solid angle covered by the lights (sr); the automatic λ below may raise it.
  double lambda = 0.0;
  // Conditioning target: if cond(W^1/2 A T) exceeds it, λ is raised to the smallest value on a
  // 10^(k/4) ladder meeting it (or the best one). 0 disables.
  double max_condition = 1e3;
  // Singular values below rank_tolerance * σ_max of the unregularised design count as zero.
  double rank_tolerance = 1e-9;
  // Fit anyway (regularised or minimum-norm) when the lights span fewer than all coefficients;
  // otherwise the fitter is not usable and says which lmax the lights support.
  bool allow_rank_deficient = false;
  // Weight each light by its local solid angle (k-nearest-neighbour spacing) instead of equally.
  bool density_weights = true;
  // Samples >= saturation_level in any channel are masked for that pixel (radiance units).
  double saturation_level = std::numeric_limits<double>::infinity();
  // Samples <= black_level in any channel are masked for that pixel (radiance units).
  double black_level = -std::numeric_limits<double>::infinity();
  // λ added for a masked pixel whose kept samples are rank deficient (same units as lambda;
  // sh-numerics.md §2 measures 1e-4 as a good dome value). 0: minimum-norm solution instead.
  double masked_fallback_lambda = 1e-4;
  // Worker threads for FitShMaps (>= 1).
  int threads = 2;

  // False, with the violated rule in *why, if an option is out of range.
  bool Check(std::string* why) const;
};

// What the fitter did, for logs and notes (Ceres-style summary).
struct ShFitSummary {
  int lmax = 0;
  int coeffs = 0;                        // ShCount(lmax)
  int lights = 0;                        // shared light directions
  ShBasisKind basis = ShBasisKind::kSh;  // output basis
  bool upper_hemisphere_only = false;    // every light has z >= 0
  double coverage_sr = 0.0;              // solid angle of the cap holding the lights, sr
  int rank = 0;                          // numerical rank of the unregularised design
  int supported_lmax = -1;               // largest lmax whose bands the lights fully span
  double condition = 0.0;                // cond(W^1/2 A T), unregularised (inf if deficient)
  double condition_regularized = 0.0;    // cond of the stacked system actually solved
  double lambda = 0.0;                   // λ used
  bool lambda_raised = false;            // λ was raised to meet max_condition
  bool usable = false;                   // false: rank deficient and not allowed
  std::string message;                   // why not usable, or empty
  // Image statistics (FitShMaps only).
  int64_t pixels = 0;
  int64_t masked_pixels = 0;      // pixels with at least one masked sample (own solve)
  int64_t empty_pixels = 0;       // pixels with every sample masked (coefficients 0)
  int64_t deficient_pixels = 0;   // masked pixels whose kept samples were rank deficient
                                  // (regularised with masked_fallback_lambda)
  int64_t nonfinite_samples = 0;  // NaN/Inf pixel samples (masked)
  int64_t clipped_samples = 0;    // samples at/above saturation or at/below black (masked)

  // One line: rank, condition, λ, basis, masking counts.
  std::string BriefReport() const;
};

// Per-pixel result of a single fit.
struct PixelFitInfo {
  int kept = 0;            // samples used
  bool masked = false;     // some samples were masked
  bool deficient = false;  // kept samples were rank deficient (fallback λ or minimum norm)
};

// The factored system for one set of light directions.
class ShFitter {
 public:
  // Factors the weighted, regularised system for `light_dirs` (light frame; normalised here).
  // Throws std::invalid_argument for bad options, no lights, or a zero/non-finite direction.
  ShFitter(const std::vector<Eigen::Vector3d>& light_dirs, const ShFitOptions& options);

  const ShFitSummary& summary() const { return summary_; }
  bool usable() const { return summary_.usable; }
  int coeff_count() const { return static_cast<int>(solve_.rows()); }
  int light_count() const { return static_cast<int>(solve_.cols()); }
  const ShFitOptions& options() const { return options_; }
  // S (coeffs x lights): u = S f for a pixel with no masked samples.
  const Eigen::MatrixXd& solve_matrix() const { return solve_; }
  // Sample weights (sr, summing to coverage_sr).
  const Eigen::VectorXd& weights() const { return weights_; }

  // Whether a sample is kept under the options' masks (finite and inside the levels).
  bool KeepSample(double value) const;

  // Fits samples (lights x channels) sharing one per-pixel mask into coeffs (coeffs x channels).
  // Throws std::logic_error if !usable(), std::invalid_argument on a size mismatch.
  PixelFitInfo FitPixel(const Eigen::MatrixXd& samples, Eigen::MatrixXd* coeffs) const;

  // Solves the system of the kept samples for right-hand sides f (lights x C; masked rows are
  // ignored but must be finite): coefficients (coeffs x C). *deficient is set if the kept samples
  // are rank deficient (minimum-norm solution).
  Eigen::MatrixXd MaskedSolve(const std::vector<bool>& keep, const Eigen::MatrixXd& f,
                              bool* deficient) const;

  // Solve matrix for the kept samples only (keep has one entry per light); *deficient is set if
  // they are rank deficient (minimum-norm rows).
  Eigen::MatrixXd MaskedSolveMatrix(const std::vector<bool>& keep, bool* deficient) const;

 private:
  ShFitOptions options_;
  ShFitSummary summary_;
  Eigen::MatrixXd design_;        // W^1/2 A T (lights x coeffs)
  Eigen::MatrixXd penalty_;       // sqrt(λ) Γ T (coeffs x coeffs)
  Eigen::MatrixXd penalty_unit_;  // Γ T (coeffs x coeffs)
  Eigen::VectorXd weights_;       // w_i
  Eigen::MatrixXd solve_;         // S
};

// Fits every pixel of an image set sharing light directions: images[i] is the photo under light
// i (all the same size and plane count; planes are colour channels, linear radiance), into *maps.
// Runs on options.threads threads over rows. InvalidInput, with one line saying what to do, for
// bad options, mismatched images or rank-deficient lights (unless allowed).
Status FitShMaps(const std::vector<Eigen::Vector3d>& light_dirs,
                 const std::vector<const PlanarImage*>& images, const ShFitOptions& options,
                 ShMaps* maps, ShFitSummary* summary);

}  // namespace pif
