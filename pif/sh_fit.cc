#include "pif/sh_fit.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <exception>
#include <mutex>
#include <stdexcept>
#include <thread>
#include <unordered_map>

#include <Eigen/Geometry>
#include <Eigen/QR>
#include <Eigen/SVD>

#include "pif/sh.h"
#include "pif/util/median.h"
#include "pif/util/status.h"

namespace pif {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kUpperZTol = 1e-9;         // z >= -this counts as upper hemisphere (rounding)
constexpr int kDensityNeighbours = 4;       // k of the k-nearest-neighbour solid-angle estimate
constexpr size_t kMaskCacheSize = 1 << 14;  // distinct per-pixel masks cached per thread

double Angle(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::atan2(a.cross(b).norm(), a.dot(b));
}

// Per light: angle to its nearest and k-th nearest other light (radians); 0.1 rad for one light.
void NeighbourAngles(const std::vector<Eigen::Vector3d>& d, std::vector<double>* nearest,
                     std::vector<double>* kth) {
  const int n = static_cast<int>(d.size());
  const int k = std::min(kDensityNeighbours, n - 1);
  std::vector<double> ang;
  for (int i = 0; i < n; ++i) {
    ang.clear();
    for (int j = 0; j < n; ++j)
      if (j != i) ang.push_back(Angle(d[i], d[j]));
    if (ang.empty()) {
      nearest->push_back(0.1);
      kth->push_back(0.1);
      continue;
    }
    std::sort(ang.begin(), ang.end());
    nearest->push_back(ang[0]);
    kth->push_back(ang[k - 1]);
  }
}

// Solid angle of the cap around the lights' mean direction that holds them all, widened by half a
// light spacing; 4π when the lights surround the origin.
double CoverageSr(const std::vector<Eigen::Vector3d>& d, double spacing) {
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  for (const Eigen::Vector3d& v : d) sum += v;
  if (sum.norm() < 1e-3 * d.size()) return 4.0 * kPi;
  const Eigen::Vector3d c = sum.normalized();
  double alpha = 0.0;
  for (const Eigen::Vector3d& v : d) alpha = std::max(alpha, Angle(v, c));
  return 2.0 * kPi * (1.0 - std::cos(std::min(kPi, alpha + 0.5 * spacing)));
}

Eigen::VectorXd SampleWeights(const std::vector<Eigen::Vector3d>& d, bool density,
                              double coverage) {
  const int n = static_cast<int>(d.size());
  Eigen::VectorXd raw = Eigen::VectorXd::Ones(n);
  if (density && n > 1) {
    std::vector<double> nearest, kth;
    NeighbourAngles(d, &nearest, &kth);
    for (int i = 0; i < n; ++i) raw[i] = kth[i] * kth[i];
    const double floor = 1e-3 * Median(std::vector<double>(raw.data(), raw.data() + n));
    if (!(floor > 0.0)) raw.setOnes();
    raw = raw.cwiseMax(floor);
  }
  return raw * (coverage / raw.sum());
}

double Condition(const Eigen::MatrixXd& m) {
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(m);
  const Eigen::VectorXd& s = svd.singularValues();
  if (s.size() < m.cols() || s[s.size() - 1] <= 0.0) return std::numeric_limits<double>::infinity();
  return s[0] / s[s.size() - 1];
}

int Rank(const Eigen::MatrixXd& m, double tol) {
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(m);
  const Eigen::VectorXd& s = svd.singularValues();
  int r = 0;
  for (int i = 0; i < s.size(); ++i) r += s[i] > tol * s[0] ? 1 : 0;
  return r;
}

Eigen::MatrixXd Stack(const Eigen::MatrixXd& top, const Eigen::MatrixXd& bottom) {
  Eigen::MatrixXd s(top.rows() + bottom.rows(), top.cols());
  s << top, bottom;
  return s;
}

}  // namespace

bool ShFitOptions::Check(std::string* why) const {
  auto fail = [why](const char* rule) {
    if (why) *why = rule;
    return false;
  };
  if (lmax < 0 || lmax > 30) return fail("lmax must be in 0..30");
  if (!(lambda >= 0.0) || !std::isfinite(lambda)) return fail("lambda must be finite and >= 0");
  if (!(max_condition == 0.0 || (max_condition >= 1.0 && std::isfinite(max_condition))))
    return fail("max_condition must be 0 (off) or finite and >= 1");
  if (!(rank_tolerance > 0.0 && rank_tolerance <= 1e-2))
    return fail("rank_tolerance must be in (0, 1e-2]");
  if (std::isnan(saturation_level) || std::isnan(black_level) || !(saturation_level > black_level))
    return fail("saturation_level must exceed black_level");
  if (threads < 1 || threads > 256) return fail("threads must be in 1..256");
  if (!(masked_fallback_lambda >= 0.0) || !std::isfinite(masked_fallback_lambda))
    return fail("masked_fallback_lambda must be finite and >= 0");
  return true;
}

std::string ShFitSummary::BriefReport() const {
  char buf[512];
  std::snprintf(buf, sizeof buf,
                "SH fit: lmax %d (%d coeffs, %s), %d lights on %.2f sr%s, rank %d/%d "
                "(supports lmax %d), cond %.3g, solved cond %.3g, lambda %.3g%s; pixels %lld, "
                "masked %lld (empty %lld, deficient %lld), nonfinite samples %lld, clipped %lld",
                lmax, coeffs, basis == ShBasisKind::kSh ? "SH" : "hemisphere-SH", lights,
                coverage_sr, upper_hemisphere_only ? " (upper hemisphere)" : "", rank, coeffs,
                supported_lmax, condition, condition_regularized, lambda,
                lambda_raised ? " (raised)" : "", static_cast<long long>(pixels),
                static_cast<long long>(masked_pixels), static_cast<long long>(empty_pixels),
                static_cast<long long>(deficient_pixels), static_cast<long long>(nonfinite_samples),
                static_cast<long long>(clipped_samples));
  std::string s = buf;
  if (!usable) s += "; NOT USABLE: " + message;
  return s;
}

ShFitter::ShFitter(const std::vector<Eigen::Vector3d>& light_dirs, const ShFitOptions& options)
    : options_(options) {
  std::string why;
  if (!options.Check(&why)) throw std::invalid_argument("ShFitOptions: " + why);
  if (light_dirs.empty()) throw std::invalid_argument("ShFitter: no light directions");
  std::vector<Eigen::Vector3d> d;
  for (size_t i = 0; i < light_dirs.size(); ++i) {
    const double n = light_dirs[i].norm();
    if (!std::isfinite(n) || n <= 0.0)
      throw std::invalid_argument("ShFitter: light " + std::to_string(i) +
                                  " has a zero or non-finite direction");
    d.push_back(light_dirs[i] / n);
  }
  const int n = static_cast<int>(d.size());
  const int lmax = options.lmax;
  const int k = ShCount(lmax);
  ShFitSummary& s = summary_;
  s.lmax = lmax;
  s.coeffs = k;
  s.lights = n;
  s.upper_hemisphere_only = std::all_of(
      d.begin(), d.end(), [](const Eigen::Vector3d& v) { return v.z() >= -kUpperZTol; });
  s.basis = options.basis == ShFitBasis::kSh ? ShBasisKind::kSh
            : options.basis == ShFitBasis::kHemisphereSh
                ? ShBasisKind::kHemisphereSh
                : (s.upper_hemisphere_only ? ShBasisKind::kHemisphereSh : ShBasisKind::kSh);

  std::vector<double> nearest, kth;
  NeighbourAngles(d, &nearest, &kth);
  s.coverage_sr = CoverageSr(d, Median(nearest));
  weights_ = SampleWeights(d, options.density_weights, s.coverage_sr);

  const Eigen::MatrixXd t = ShFromBasis(s.basis, lmax);
  design_ = weights_.cwiseSqrt().asDiagonal() * (ShBasisMatrix(lmax, d) * t);
  Eigen::VectorXd gamma(k);
  for (int i = 0; i < k; ++i) gamma[i] = std::sqrt(ShBand(i) * (ShBand(i) + 1.0));
  penalty_unit_ = gamma.asDiagonal() * t;
  const Eigen::MatrixXd& penalty_unit = penalty_unit_;

  // Rank and the largest fully supported order (T is upper triangular, so leading columns span
  // the leading SH bands).
  s.rank = Rank(design_, options.rank_tolerance);
  for (int l = 0; l <= lmax; ++l) {
    if (Rank(design_.leftCols(ShCount(l)), options.rank_tolerance) < ShCount(l)) break;
    s.supported_lmax = l;
  }
  s.condition = s.rank < k ? std::numeric_limits<double>::infinity() : Condition(design_);
  if (s.rank < k && !options.allow_rank_deficient) {
    s.usable = false;
    s.message = "the " + std::to_string(n) + " light directions span only rank " +
                std::to_string(s.rank) + " of " + std::to_string(k) + " SH coefficients at lmax " +
                std::to_string(lmax) + " (too few lights, or lights on one ring/arc): use lmax " +
                std::to_string(std::max(0, s.supported_lmax)) +
                " or add lights at other elevations";
    solve_ = Eigen::MatrixXd::Zero(k, n);
    return;
  }

  // λ: the requested one, raised along a ladder until the stacked system meets max_condition.
  double lambda = options.lambda;
  auto stacked_cond = [&](double lam) {
    return Condition(Stack(design_, std::sqrt(lam) * penalty_unit));
  };
  if (options.max_condition > 0.0 && s.condition > options.max_condition) {
    double best_lam = lambda, best_cond = lambda > 0.0 ? stacked_cond(lambda) : s.condition;
    for (int e = -48; e <= 8 && best_cond > options.max_condition; ++e) {
      const double lam = std::pow(10.0, e / 4.0);
      if (lam <= lambda) continue;
      const double c = stacked_cond(lam);
      if (c < best_cond) {
        best_cond = c;
        best_lam = lam;
      }
    }
    s.lambda_raised = best_lam != lambda;
    lambda = best_lam;
  }
  s.lambda = lambda;
  penalty_ = std::sqrt(lambda) * penalty_unit;

  // S = pinv([W^1/2 A T; sqrt(λ) Γ T]) restricted to the data rows, times W^1/2.
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(Stack(design_, penalty_),
                                              Eigen::ComputeThinU | Eigen::ComputeThinV);
  const Eigen::VectorXd& sv = svd.singularValues();
  Eigen::VectorXd inv = Eigen::VectorXd::Zero(sv.size());
  for (int i = 0; i < sv.size(); ++i)
    inv[i] = sv[i] > options.rank_tolerance * sv[0] ? 1.0 / sv[i] : 0.0;
  s.condition_regularized = inv.minCoeff() > 0.0 && sv.size() == k
                                ? sv[0] / sv[sv.size() - 1]
                                : std::numeric_limits<double>::infinity();
  solve_ = svd.matrixV() * inv.asDiagonal() * svd.matrixU().topRows(n).transpose() *
           weights_.cwiseSqrt().asDiagonal();
  s.usable = true;
}

bool ShFitter::KeepSample(double v) const {
  return std::isfinite(v) && v < options_.saturation_level && v > options_.black_level;
}

Eigen::MatrixXd ShFitter::MaskedSolve(const std::vector<bool>& keep, const Eigen::MatrixXd& f,
                                      bool* deficient) const {
  const int n = light_count(), k = coeff_count();
  if (static_cast<int>(keep.size()) != n || f.rows() != n)
    throw std::invalid_argument("MaskedSolve: one keep flag and one sample row per light expected");
  std::vector<int> rows;
  for (int i = 0; i < n; ++i)
    if (keep[i]) rows.push_back(i);
  if (deficient) *deficient = rows.empty();
  if (rows.empty()) return Eigen::MatrixXd::Zero(k, f.cols());
  const int m = static_cast<int>(rows.size());
  Eigen::MatrixXd a(m + k, k);
  Eigen::MatrixXd rhs = Eigen::MatrixXd::Zero(m + k, f.cols());
  for (int r = 0; r < m; ++r) {
    a.row(r) = design_.row(rows[r]);
    rhs.row(r) = std::sqrt(weights_[rows[r]]) * f.row(rows[r]);
  }
  a.bottomRows(k) = penalty_;
  Eigen::CompleteOrthogonalDecomposition<Eigen::MatrixXd> cod;
  cod.setThreshold(options_.rank_tolerance);
  cod.compute(a);
  if (deficient) *deficient = cod.rank() < k;
  if (cod.rank() < k && options_.masked_fallback_lambda > 0.0) {
    // Too few kept samples for all coefficients: regularise rather than extrapolate wildly.
    a.bottomRows(k) = std::sqrt(summary_.lambda + options_.masked_fallback_lambda) * penalty_unit_;
    cod.compute(a);
  }
  return cod.solve(rhs);
}

Eigen::MatrixXd ShFitter::MaskedSolveMatrix(const std::vector<bool>& keep, bool* deficient) const {
  const int n = light_count();
  Eigen::MatrixXd id = Eigen::MatrixXd::Identity(n, n);
  for (int i = 0; i < static_cast<int>(keep.size()) && i < n; ++i)
    if (!keep[i]) id(i, i) = 0.0;
  return MaskedSolve(keep, id, deficient);
}

PixelFitInfo ShFitter::FitPixel(const Eigen::MatrixXd& samples, Eigen::MatrixXd* coeffs) const {
  if (!usable()) throw std::logic_error("ShFitter::FitPixel: " + summary_.message);
  if (samples.rows() != light_count())
    throw std::invalid_argument("FitPixel: one sample row per light expected");
  PixelFitInfo info;
  std::vector<bool> keep(light_count(), true);
  for (int i = 0; i < light_count(); ++i) {
    for (int c = 0; c < samples.cols(); ++c) keep[i] = keep[i] && KeepSample(samples(i, c));
    info.kept += keep[i] ? 1 : 0;
  }
  info.masked = info.kept < light_count();
  if (!info.masked) {
    *coeffs = solve_ * samples;
    return info;
  }
  // Masked rows may hold NaN/Inf: zero them so they cannot leak through the zero weights.
  Eigen::MatrixXd f = samples;
  for (int i = 0; i < light_count(); ++i)
    if (!keep[i]) f.row(i).setZero();
  *coeffs = MaskedSolve(keep, f, &info.deficient);
  return info;
}

namespace {

// A cached solve matrix for one mask pattern.
struct MaskedSolver {
  Eigen::MatrixXd s;       // coeffs x lights, zero columns for masked lights
  bool deficient = false;  // kept samples were rank deficient
};

// Statistics of one worker.
struct FitCounts {
  int64_t masked = 0, empty = 0, deficient = 0, nonfinite = 0, clipped = 0;
};

// Fits rows [y0, y1) of the image set into maps.
void FitRows(const ShFitter& fitter, const std::vector<const PlanarImage*>& images, int y0, int y1,
             ShMaps* maps, FitCounts* counts, std::unordered_map<uint64_t, MaskedSolver>* cache) {
  const int n = fitter.light_count(), k = fitter.coeff_count();
  const int w = images[0]->width(), ch = images[0]->planes();
  using RowMat = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
  RowMat f(n, static_cast<Eigen::Index>(ch) * w), u(k, static_cast<Eigen::Index>(ch) * w);
  std::vector<bool> keep(n);
  for (int y = y0; y < y1; ++y) {
    for (int i = 0; i < n; ++i)
      for (int c = 0; c < ch; ++c) {
        const float* src = images[i]->plane(c) + static_cast<size_t>(y) * w;
        for (int x = 0; x < w; ++x) f(i, c * w + x) = src[x];
      }
    u.noalias() = fitter.solve_matrix() * f;
    for (int x = 0; x < w; ++x) {
      int kept = 0;
      uint64_t key = 0;
      for (int i = 0; i < n; ++i) {
        bool ok = true;
        for (int c = 0; c < ch; ++c) {
          const double v = f(i, c * w + x);
          if (!std::isfinite(v)) {
            ++counts->nonfinite;
            ok = false;
          } else if (!fitter.KeepSample(v)) {
            ++counts->clipped;
            ok = false;
          }
        }
        keep[i] = ok;
        kept += ok ? 1 : 0;
        if (ok && i < 64) key |= uint64_t{1} << i;
      }
      if (kept == n) continue;
      ++counts->masked;
      for (int c = 0; c < ch; ++c) u.col(c * w + x).setZero();
      if (kept == 0) {
        ++counts->empty;
        continue;
      }
      if (n > 64) {  // no mask cache: solve this pixel alone
        Eigen::MatrixXd fp = Eigen::MatrixXd::Zero(n, ch);
        for (int i = 0; i < n; ++i)
          if (keep[i])
            for (int c = 0; c < ch; ++c) fp(i, c) = f(i, c * w + x);
        bool deficient = false;
        const Eigen::MatrixXd up = fitter.MaskedSolve(keep, fp, &deficient);
        counts->deficient += deficient ? 1 : 0;
        for (int c = 0; c < ch; ++c) u.col(c * w + x) = up.col(c);
        continue;
      }
      // Shared masks (e.g. one saturated light over a highlight) reuse a cached solve matrix.
      const MaskedSolver* solver = nullptr;
      MaskedSolver local;
      auto it = cache->find(key);
      if (it != cache->end()) {
        solver = &it->second;
      } else {
        local.s = fitter.MaskedSolveMatrix(keep, &local.deficient);
        if (cache->size() < kMaskCacheSize)
          solver = &cache->emplace(key, std::move(local)).first->second;
        else
          solver = &local;
      }
      counts->deficient += solver->deficient ? 1 : 0;
      for (int i = 0; i < n; ++i)
        if (keep[i])
          for (int c = 0; c < ch; ++c) u.col(c * w + x) += solver->s.col(i) * f(i, c * w + x);
    }
    for (int c = 0; c < ch; ++c)
      for (int kk = 0; kk < k; ++kk) {
        float* dst = maps->map(c, kk) + static_cast<size_t>(y) * w;
        for (int x = 0; x < w; ++x) dst[x] = static_cast<float>(u(kk, c * w + x));
      }
  }
}

Status CheckImages(const std::vector<Eigen::Vector3d>& dirs,
                   const std::vector<const PlanarImage*>& images) {
  if (images.empty()) return Status::InvalidInput("SH fit: no images");
  if (images.size() != dirs.size())
    return Status::InvalidInput("SH fit: " + std::to_string(images.size()) + " images for " +
                                std::to_string(dirs.size()) +
                                " light directions; give one direction per image");
  for (size_t i = 0; i < images.size(); ++i) {
    if (!images[i] || images[i]->empty())
      return Status::InvalidInput("SH fit: image " + std::to_string(i) + " is empty");
    if (images[i]->width() != images[0]->width() || images[i]->height() != images[0]->height() ||
        images[i]->planes() != images[0]->planes())
      return Status::InvalidInput("SH fit: image " + std::to_string(i) +
                                  " differs in size or channels from image 0");
  }
  return Status::Ok();
}

}  // namespace

Status FitShMaps(const std::vector<Eigen::Vector3d>& light_dirs,
                 const std::vector<const PlanarImage*>& images, const ShFitOptions& options,
                 ShMaps* out, ShFitSummary* summary) {
  std::string why;
  if (!options.Check(&why)) return Status::InvalidInput("SH fit options: " + why);
  if (Status s = CheckImages(light_dirs, images); !s.ok()) return s;
  const ShFitter fitter(light_dirs, options);
  if (!fitter.usable()) return Status::InvalidInput("SH fit: " + fitter.summary().message);
  const int w = images[0]->width(), h = images[0]->height(), ch = images[0]->planes();
  ShMaps& maps = *out;
  maps = ShMaps(w, h, ch, options.lmax);
  maps.basis = fitter.summary().basis;

  const int threads = std::max(1, std::min(options.threads, h));
  constexpr int kRowsPerTask = 4;  // rows per work item: small enough to balance two cores
  std::atomic<int> next_row{0};
  std::vector<FitCounts> counts(threads);
  std::vector<std::exception_ptr> errors(threads);
  auto work = [&](int t) {
    try {
      std::unordered_map<uint64_t, MaskedSolver> cache;
      for (int y0; (y0 = next_row.fetch_add(kRowsPerTask)) < h;)
        FitRows(fitter, images, y0, std::min(h, y0 + kRowsPerTask), &maps, &counts[t], &cache);
    } catch (...) {
      errors[t] = std::current_exception();
    }
  };
  std::vector<std::thread> pool;
  for (int t = 1; t < threads; ++t) pool.emplace_back(work, t);
  work(0);
  for (std::thread& th : pool) th.join();
  for (const std::exception_ptr& e : errors)
    if (e) std::rethrow_exception(e);

  if (summary) {
    *summary = fitter.summary();
    summary->pixels = static_cast<int64_t>(w) * h;
    for (const FitCounts& c : counts) {
      summary->masked_pixels += c.masked;
      summary->empty_pixels += c.empty;
      summary->deficient_pixels += c.deficient;
      summary->nonfinite_samples += c.nonfinite;
      summary->clipped_samples += c.clipped;
    }
  }
  return Status::Ok();
}

}  // namespace pif
