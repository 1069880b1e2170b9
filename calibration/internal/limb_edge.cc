#include "calibration/internal/limb_edge.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <numbers>
#include <stdexcept>

namespace pif {

namespace {

constexpr double kTablePx = 0.01;     // spacing of the tabulated basis, pixels
constexpr int kAngleBins = 24;        // line directions folded into [0, 45] degrees, this many bins
constexpr int kGaussPoints = 16;      // Gauss-Legendre points per smooth piece of the integrand
constexpr int kCoarseGridFactor = 4;  // the rim search's coarse grid, in fine grid steps

// The density of the pixel footprint projected on a line: box(a) * box(b), a >= b >= 0 (a
// trapezoid; a box when b = 0).
double Footprint(double s, double a, double b) {
  const double top = 0.5 * (a - b), base = 0.5 * (a + b);
  if (std::abs(s) >= base) return 0;
  if (std::abs(s) <= top) return 1 / a;
  return (base - std::abs(s)) / (a * b);
}

// Gauss-Legendre nodes and weights on [-1, 1] (Newton on the Legendre polynomial).
void GaussLegendre(int n, std::vector<double>* x, std::vector<double>* w) {
  x->resize(n), w->resize(n);
  for (int i = 0; i < n; ++i) {
    double z = std::cos(std::numbers::pi * (i + 0.75) / (n + 0.5)), dp = 0;
    for (int it = 0; it < 100; ++it) {
      double p0 = 1, p1 = z;
      for (int k = 2; k <= n; ++k) {
        const double p2 = ((2 * k - 1) * z * p1 - (k - 1) * p0) / k;
        p0 = p1, p1 = p2;
      }
      dp = n * (z * p1 - p0) / (z * z - 1);
      const double dz = p1 / dp;
      z -= dz;
      if (std::abs(dz) < 1e-15) break;
    }
    (*x)[i] = z, (*w)[i] = 2 / ((1 - z * z) * dp * dp);
  }
}

// The folded line direction of a normal: the smoothing depends on |cos| and |sin| only.
int AngleBin(double normal_angle_rad) {
  const double c = std::abs(std::cos(normal_angle_rad)), s = std::abs(std::sin(normal_angle_rad));
  const double folded = std::atan2(std::min(c, s), std::max(c, s));  // [0, pi/4]
  return std::min(kAngleBins - 1, static_cast<int>(folded / (std::numbers::pi / 4) * kAngleBins));
}

double BinCentre(int bin) { return (bin + 0.5) / kAngleBins * std::numbers::pi / 4; }

}  // namespace

bool LimbEdgeOptions::Check(std::string* why) const {
  if (!(inside_px > 0 && outside_px > 0)) return *why = "limb.inside/outside_px must be > 0", false;
  if (!(band_px > 0)) return *why = "limb.band_px must be > 0", false;
  if (!(search_px > 0) || search_px >= std::min(inside_px, outside_px)) {
    return *why = "limb.search_px must be > 0 and below inside_px and outside_px", false;
  }
  if (!(grid_px > 0) || grid_px > search_px) {
    return *why = "limb.grid_px must be in (0, search_px]", false;
  }
  if (!(saturated > 0)) return *why = "limb.saturated must be > 0", false;
  if (!(clip_guard_px >= 0)) return *why = "limb.clip_guard_px must be >= 0", false;
  if (min_side_pixels < 3) return *why = "limb.min_side_pixels must be >= 3", false;
  if (!(min_std_px > 0 && max_std_px > min_std_px)) {
    return *why = "limb: need 0 < min_std_px < max_std_px", false;
  }
  if (rays < 8) return *why = "limb.rays must be >= 8", false;
  if (max_frames < 1) return *why = "limb.max_frames must be >= 1", false;
  return true;
}

LimbProfileBasis::LimbProfileBasis(double normal_angle_rad, double half_range_px)
    : half_range_px_(half_range_px) {
  const double c = std::abs(std::cos(normal_angle_rad)), s = std::abs(std::sin(normal_angle_rad));
  const double a = std::max(c, s), b = std::min(c, s);
  const double top = 0.5 * (a - b), base = 0.5 * (a + b);
  std::vector<double> gx, gw;
  GaussLegendre(kGaussPoints, &gx, &gw);
  const int n = static_cast<int>(std::ceil(2 * half_range_px / kTablePx)) + 1;
  table_.resize(n);
  for (int i = 0; i < n; ++i) {
    const double u = -half_range_px + i * kTablePx;
    // The integral over the footprint of Raw(u - s), split where the integrand is not smooth: the
    // footprint's corners and the rim (s = u).
    std::vector<double> cuts = {-base, -top, top, base};
    if (u > -base && u < base) cuts.push_back(u);
    std::sort(cuts.begin(), cuts.end());
    std::array<double, kTerms> acc{};
    for (size_t k = 0; k + 1 < cuts.size(); ++k) {
      const double mid = 0.5 * (cuts[k] + cuts[k + 1]), half = 0.5 * (cuts[k + 1] - cuts[k]);
      if (half <= 0) continue;
      for (int q = 0; q < kGaussPoints; ++q) {
        const double sq = mid + half * gx[q];
        const double weight = half * gw[q] * Footprint(sq, a, b);
        const std::array<double, kTerms> g = Raw(u - sq);
        for (int t = 0; t < kTerms; ++t) acc[t] += weight * g[t];
      }
    }
    table_[i] = acc;
  }
}

std::array<double, LimbProfileBasis::kTerms> LimbProfileBasis::Raw(double u) {
  if (u < 0) return {1.0, std::sqrt(-u), -u, 0.0, 0.0};
  return {0.0, 0.0, 0.0, 1.0, u};
}

std::array<double, LimbProfileBasis::kTerms> LimbProfileBasis::At(double u) const {
  const double x = std::clamp((u + half_range_px_) / kTablePx, 0.0, table_.size() - 1.001);
  const int i = static_cast<int>(x);
  const double f = x - i;
  std::array<double, kTerms> out;
  for (int t = 0; t < kTerms; ++t) out[t] = (1 - f) * table_[i][t] + f * table_[i + 1][t];
  return out;
}

namespace {

using Vec5 = Eigen::Matrix<double, LimbProfileBasis::kTerms, 1>;

// The least-squares fit of the model with the rim at `rim_px`: residual sum of squares (infinite
// when a side has too few pixels) and the coefficients.
double FitAt(const LimbProfileBasis& basis, const std::vector<double>& u_px,
             const std::vector<double>& y, const LimbEdgeOptions& o, bool with_sqrt, double rim_px,
             Vec5* coef) {
  Eigen::Matrix<double, 5, 5> ata = Eigen::Matrix<double, 5, 5>::Zero();
  Vec5 aty = Vec5::Zero();
  int in = 0, out = 0;
  for (size_t j = 0; j < y.size(); ++j) {
    const double u = u_px[j] - rim_px;
    const Vec5 a = Eigen::Map<const Vec5>(basis.At(u).data());
    ata.selfadjointView<Eigen::Lower>().rankUpdate(a);
    aty += a * y[j];
    (u < 0 ? in : out) += 1;
  }
  if (in < o.min_side_pixels || out < o.min_side_pixels) {
    return std::numeric_limits<double>::infinity();
  }
  // The limb model has the sqrt term and no inside ramp, the step model the ramp and no sqrt term
  // (both: the ramp would trade with the rim position in a single frame's few pixels).
  const int unused = with_sqrt ? 2 : 1;
  ata.row(unused).setZero(), ata.col(unused).setZero(), ata(unused, unused) = 1, aty(unused) = 0;
  const Eigen::LDLT<Eigen::Matrix<double, 5, 5>> ldlt(ata.selfadjointView<Eigen::Lower>());
  if (ldlt.info() != Eigen::Success || !ldlt.isPositive()) {
    return std::numeric_limits<double>::infinity();
  }
  *coef = ldlt.solve(aty);
  double rss = 0;
  for (size_t j = 0; j < y.size(); ++j) {
    const Vec5 a = Eigen::Map<const Vec5>(basis.At(u_px[j] - rim_px).data());
    rss += std::pow(y[j] - a.dot(*coef), 2);
  }
  return std::isfinite(rss) ? rss : std::numeric_limits<double>::infinity();
}

// The grid search and parabola of one model (with or without the sqrt term); the fit and its
// residual sum of squares.
std::optional<std::pair<LimbFit, double>> SearchRim(const LimbProfileBasis& basis,
                                                    const std::vector<double>& u_px,
                                                    const std::vector<double>& value,
                                                    const LimbEdgeOptions& options,
                                                    bool with_sqrt) {
  // A coarse grid over the search range, then the fine grid around its best (the residual is
  // smooth in the rim position), then a parabola through the fine grid's best three.
  const double coarse_px = kCoarseGridFactor * options.grid_px;
  const int coarse_steps = static_cast<int>(std::round(options.search_px / coarse_px));
  Vec5 coef;
  int coarse_best = 0;
  double coarse_rss = std::numeric_limits<double>::infinity();
  for (int i = -coarse_steps; i <= coarse_steps; ++i) {
    const double r = FitAt(basis, u_px, value, options, with_sqrt, i * coarse_px, &coef);
    if (r < coarse_rss) coarse_rss = r, coarse_best = i;
  }
  if (!std::isfinite(coarse_rss) || std::abs(coarse_best) == coarse_steps) {
    return std::nullopt;  // the rim is not inside the search range
  }
  const int steps = kCoarseGridFactor;  // fine steps on each side of the coarse best
  std::vector<double> rss(2 * steps + 1);
  int best = -1;
  for (int i = -steps; i <= steps; ++i) {
    rss[i + steps] = FitAt(basis, u_px, value, options, with_sqrt,
                           coarse_best * coarse_px + i * options.grid_px, &coef);
    if (best < 0 || rss[i + steps] < rss[best]) best = i + steps;
  }
  if (best <= 0 || best >= 2 * steps || !std::isfinite(rss[best - 1]) ||
      !std::isfinite(rss[best + 1])) {
    return std::nullopt;
  }
  const double denom = rss[best - 1] - 2 * rss[best] + rss[best + 1];
  if (!(denom > 0)) return std::nullopt;
  const double delta = std::clamp(0.5 * (rss[best - 1] - rss[best + 1]) / denom, -0.5, 0.5);
  LimbFit fit;
  fit.offset_px = coarse_best * coarse_px + ((best - steps) + delta) * options.grid_px;
  const int n = static_cast<int>(value.size());
  const double rss_min = FitAt(basis, u_px, value, options, with_sqrt, fit.offset_px, &coef);
  if (!std::isfinite(rss_min)) return std::nullopt;
  const int params = LimbProfileBasis::kTerms;  // four coefficients and the rim
  const double noise2 = rss_min / std::max(1, n - params);
  const double curvature = denom / (options.grid_px * options.grid_px);
  fit.std_px = std::sqrt(2 * noise2 / curvature);
  fit.step = coef[3] - coef[0];
  fit.rms = std::sqrt(rss_min / std::max(1, n));
  fit.with_sqrt = with_sqrt;
  return std::make_pair(fit, rss_min);
}

}  // namespace

std::optional<LimbFit> FitLimbPixels(const LimbProfileBasis& basis, const std::vector<double>& u_px,
                                     const std::vector<double>& value,
                                     const LimbEdgeOptions& options) {
  const auto step = SearchRim(basis, u_px, value, options, false);
  const auto limb = SearchRim(basis, u_px, value, options, true);
  if (!limb) return step ? std::optional<LimbFit>(step->first) : std::nullopt;
  if (!step) return limb->first;
  return limb->second < step->second ? limb->first : step->first;  // as many parameters each
}

namespace {

// The weighted median of `values` (weights > 0).
double WeightedMedian(std::vector<std::pair<double, double>> values_weights) {
  std::sort(values_weights.begin(), values_weights.end());
  double total = 0;
  for (const auto& [v, w] : values_weights) total += w;
  double acc = 0;
  for (const auto& [v, w] : values_weights) {
    acc += w;
    if (acc >= 0.5 * total) return v;
  }
  return values_weights.back().first;
}

}  // namespace

namespace {

// The signed distance of `p` from the ellipse of `conic` (negative inside), by projecting `p` on it
// with three first-order (Sampson) steps.
double SignedDistance(const Eigen::Matrix3d& conic, const Eigen::Vector2d& p) {
  const auto value = [&](const Eigen::Vector2d& q) {
    const Eigen::Vector3d h(q.x(), q.y(), 1);
    return std::pair<double, Eigen::Vector2d>(h.dot(conic * h), 2 * (conic * h).head<2>());
  };
  Eigen::Vector2d q = p;
  for (int i = 0; i < 3; ++i) {
    const auto [f, g] = value(q);
    if (!(g.squaredNorm() > 0)) break;
    q -= f / g.squaredNorm() * g;
  }
  return (value(p).first < 0 ? -1 : 1) * (p - q).norm();
}

// A pixel of a search line's band and its signed distance from the outline (pixels).
struct BandPixel {
  int x, y;
  double u_px;
};

// The band of search line (p0, normal): the pixels within the options' reach of it, with their
// signed distances from the outline (the same in every frame). False when it leaves the image.
bool LineBand(const cv::Size& size, const Eigen::Matrix3d& conic, const Eigen::Vector2d& p0,
              const Eigen::Vector2d& normal, const LimbEdgeOptions& o,
              std::vector<BandPixel>* band) {
  band->clear();
  const Eigen::Vector2d across(-normal.y(), normal.x());
  const double reach = std::max(o.inside_px, o.outside_px) + o.band_px;
  const int x0 = static_cast<int>(std::floor(p0.x() - reach)),
            x1 = static_cast<int>(p0.x() + reach) + 1;
  const int y0 = static_cast<int>(std::floor(p0.y() - reach)),
            y1 = static_cast<int>(p0.y() + reach) + 1;
  if (x0 < 0 || y0 < 0 || x1 >= size.width || y1 >= size.height) return false;
  for (int y = y0; y <= y1; ++y) {
    for (int x = x0; x <= x1; ++x) {
      const Eigen::Vector2d d = Eigen::Vector2d(x, y) - p0;
      const double along = d.dot(normal);
      if (along < -o.inside_px || along > o.outside_px || std::abs(d.dot(across)) > o.band_px) {
        continue;
      }
      band->push_back({x, y, SignedDistance(conic, Eigen::Vector2d(x, y))});
    }
  }
  return true;
}

// One frame's values on a band, pixels at or above the saturation level left out; the distances
// of those and of the pixels marked in `clipped` (a colour channel clipped) in `clipped_u_px`.
void BandValues(const cv::Mat& frame, const cv::Mat* clipped, const std::vector<BandPixel>& band,
                double saturated, std::vector<double>* u_px, std::vector<double>* value,
                std::vector<double>* clipped_u_px) {
  u_px->clear(), value->clear(), clipped_u_px->clear();
  for (const BandPixel& b : band) {
    const float v = frame.at<float>(b.y, b.x);
    const bool over = !(v < saturated);
    if (over || (clipped && clipped->at<uint8_t>(b.y, b.x) != 0)) clipped_u_px->push_back(b.u_px);
    if (over) continue;
    u_px->push_back(b.u_px);
    value->push_back(v);
  }
}

// True when clipped pixels (saturated, or a colour channel marked) lie within `guard_px` beyond the
// rim at `rim_px` and none within it inside: the pixels across the rim then mix a level above the
// clip with one below, and their mean is not linear in the rim's position (a dark sphere before a
// table clipping in red reads eroded: bench seed 20, 0.04-0.07 px). Clipped on both sides, the
// channel is flat across the rim.
bool ClippedBeyondRimOnly(const std::vector<double>& clipped_u_px, double rim_px, double guard_px) {
  bool inside = false, outside = false;
  for (double u : clipped_u_px) {
    if (std::abs(u - rim_px) >= guard_px) continue;
    (u < rim_px ? inside : outside) = true;
  }
  return outside && !inside;
}

}  // namespace

namespace {

// One frame's accepted fit on one line.
struct FrameRim {
  double offset_px, weight, step;
  bool clipped_beyond;  // clipped pixels beyond the rim only (ClippedBeyondRimOnly)
};

// The line's rim from its frames' fits whose step reaches `min_step`, those with a channel
// clipped beyond the rim only when no other is left: inverse-variance mean of those near the
// weighted median. False when none is left.
bool CombineFrames(const std::vector<FrameRim>& fits, double min_step, double* offset_px,
                   double* std_px, int* used, bool* clipped_only) {
  bool clean = false;
  for (const FrameRim& f : fits) clean |= std::abs(f.step) >= min_step && !f.clipped_beyond;
  *clipped_only = !clean;
  std::vector<std::pair<double, double>> kept;
  for (const FrameRim& f : fits) {
    if (std::abs(f.step) >= min_step && !(clean && f.clipped_beyond))
      kept.emplace_back(f.offset_px, f.weight);
  }
  if (kept.empty()) return false;
  const double median = WeightedMedian(kept);
  double sum_w = 0, sum_wt = 0;
  *used = 0;
  for (const auto& [t, w] : kept) {
    if (std::abs(t - median) > std::max(3 / std::sqrt(w), 0.25)) continue;
    sum_w += w, sum_wt += w * t, ++*used;
  }
  *offset_px = sum_wt / sum_w;
  *std_px = 1 / std::sqrt(sum_w);
  return true;
}

}  // namespace

std::vector<LimbEdgePoint> FindLimbEdges(const std::vector<cv::Mat>& frames, const Ellipse& outline,
                                         const LimbEdgeOptions& options,
                                         const std::vector<cv::Mat>* clipped) {
  for (size_t i = 0; clipped && i < frames.size(); ++i) {
    if (clipped->size() != frames.size() || (*clipped)[i].type() != CV_8UC1 ||
        (*clipped)[i].size() != frames[i].size()) {
      throw std::invalid_argument("FindLimbEdges: one CV_8UC1 clip mask of each frame's size");
    }
  }
  const Eigen::Matrix3d conic = outline.Conic();
  std::vector<std::optional<LimbProfileBasis>> bases(kAngleBins);
  std::vector<std::vector<FrameRim>> lines(options.rays);
  std::vector<Eigen::Vector2d> origin(options.rays), normal(options.rays);
  std::vector<double> u_px, value, clipped_u_px, line_steps;
  std::vector<BandPixel> band;
  const int stride =
      std::max<int>(1, (frames.size() + options.max_frames - 1) / options.max_frames);
  for (int k = 0; k < options.rays; ++k) {
    const Eigen::Vector2d p0 = outline.PointAt(2 * std::numbers::pi * k / options.rays);
    const Eigen::Vector2d n = (conic * Eigen::Vector3d(p0.x(), p0.y(), 1)).head<2>().normalized();
    origin[k] = p0, normal[k] = n;
    const int bin = AngleBin(std::atan2(n.y(), n.x()));
    if (!bases[bin]) bases[bin].emplace(BinCentre(bin));
    double strongest = 0;
    if (frames.empty() || !LineBand(frames[0].size(), conic, p0, n, options, &band)) continue;
    for (size_t fi = 0; fi < frames.size(); fi += stride) {
      if (frames[fi].size() != frames[0].size()) continue;  // the band is in frame 0's pixels
      BandValues(frames[fi], clipped ? &(*clipped)[fi] : nullptr, band, options.saturated, &u_px,
                 &value, &clipped_u_px);
      if (value.empty() || *std::max_element(value.begin(), value.end()) -
                                   *std::min_element(value.begin(), value.end()) <
                               options.min_step) {
        continue;  // no contrast: no limb to find
      }
      const std::optional<LimbFit> fit = FitLimbPixels(*bases[bin], u_px, value, options);
      if (!fit || std::abs(fit->step) < options.min_step || fit->std_px > options.max_std_px) {
        continue;
      }
      const double s = std::max(fit->std_px, options.min_std_px);
      lines[k].push_back(
          {fit->offset_px, 1 / (s * s), fit->step,
           ClippedBeyondRimOnly(clipped_u_px, fit->offset_px, options.clip_guard_px)});
      strongest = std::max(strongest, std::abs(fit->step));
    }
    if (strongest > 0) line_steps.push_back(strongest);
  }
  if (line_steps.empty()) return {};
  // A limb much fainter than the sphere's typical one is a dark-on-dark stretch (a sphere's rim
  // against its own shadow) where reflections inside the rim, not the rim, make the edge.
  std::nth_element(line_steps.begin(), line_steps.begin() + line_steps.size() / 2,
                   line_steps.end());
  const double min_step =
      std::max(options.min_step, options.min_step_rel * line_steps[line_steps.size() / 2]);
  std::vector<LimbEdgePoint> points;
  for (int k = 0; k < options.rays; ++k) {
    LimbEdgePoint pt;
    double offset_px;
    if (!CombineFrames(lines[k], min_step, &offset_px, &pt.std_px, &pt.frames,
                       &pt.clipped_beyond)) {
      continue;
    }
    pt.point_px = origin[k] + normal[k] * offset_px;
    pt.line = k;
    points.push_back(pt);
  }
  return points;
}

}  // namespace pif
