#include "calibration/internal/mirror_rim.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <opencv2/core.hpp>
#include <stdexcept>

#include "calibration/spheres/sphere_fit.h"

namespace pif {

bool MirrorRimOptions::Check(std::string* why) const {
  if (rays < 8) return *why = "mirror_rim.rays must be >= 8", false;
  if (!(search_in_px >= 0 && search_out_px >= 0 && search_in_px + search_out_px > 0)) {
    return *why = "mirror_rim.search_in_px/search_out_px must be >= 0, not both 0", false;
  }
  if (!(search_step_px > 0)) return *why = "mirror_rim.search_step_px must be > 0", false;
  if (!(fit_inside_px > 0 && fit_outside_px > 0)) {
    return *why = "mirror_rim.fit_inside_px/fit_outside_px must be > 0", false;
  }
  if (!(band_px > 0)) return *why = "mirror_rim.band_px must be > 0", false;
  if (!(clean_outside_px >= 0)) return *why = "mirror_rim.clean_outside_px must be >= 0", false;
  if (!(reach_px > clean_outside_px)) {
    return *why = "mirror_rim.reach_px must exceed clean_outside_px", false;
  }
  if (!(max_spread_px > 1) || spreads < 1) {
    return *why = "mirror_rim.max_spread_px must be > 1 and spreads >= 1", false;
  }
  if (!(reflectance >= 0 && reflectance <= 1)) {
    return *why = "mirror_rim.reflectance must be in [0, 1] (0: estimated)", false;
  }
  if (!(robust_rel >= 0)) return *why = "mirror_rim.robust_rel must be >= 0", false;
  if (!(black_level >= 0)) return *why = "mirror_rim.black_level must be >= 0", false;
  if (subsamples < 1) return *why = "mirror_rim.subsamples must be >= 1", false;
  return true;
}

namespace {

constexpr double kTableStepPx = 0.2;    // background table spacing along a line, pixels
constexpr double kExtrapolatePx = 2;    // length of the background fitted for the extrapolation, px
constexpr double kMinRelLevel = 0.03;   // a line needs a background this bright (x frame range)
constexpr double kSharpnessPx = 0.5;    // a line's rim must cost kMinSharpness times less than
constexpr double kMinSharpness = 1.2;   // the rim this far to either side (else it is dropped)
constexpr int kDescentIterations = 16;  // of the per-line refinement after the grid
constexpr double kMinGridReflectance = 0.5;   // the estimated reflectance's grid: [this, 1]...
constexpr double kReflectanceStep = 0.05;     // ...in these steps
constexpr size_t kReflectanceLineStride = 4;  // it is estimated on every this many lines

// One search line: the pixels of a band around it over all frames, each with the background
// along its own radial line (what its part inside the rim reflects).
class RimLine {
 public:
  // False if the line leaves the image or sees no bright background.
  bool Build(const std::vector<cv::Mat>& frames, const std::vector<double>& range, double black,
             const Ellipse& guess, int k, const MirrorRimOptions& o) {
    o_ = &o;
    black_ = black;
    tau_.clear();
    for (double v : range) tau_.push_back(o.robust_rel * v);
    p0_ = guess.PointAt(2 * std::numbers::pi * k / o.rays);
    normal_ = (guess.Conic() * Eigen::Vector3d(p0_.x(), p0_.y(), 1)).head<2>().normalized().eval();
    const Eigen::Vector2d perp(-normal_.y(), normal_.x());
    const double rho = std::sqrt(guess.semi_major_px * guess.semi_minor_px);
    const Eigen::Vector2d centre = p0_ - rho * normal_;
    frames_ = static_cast<int>(frames.size());
    start_ = -o.search_in_px - o.fit_inside_px - 1;
    const int n =
        static_cast<int>(std::ceil((o.search_out_px + o.reach_px - start_) / kTableStepPx));
    const double needed = o.search_out_px + o.clean_outside_px + kExtrapolatePx + 1;
    const double lo = -o.search_in_px - o.fit_inside_px - 0.5;
    const double hi = o.search_out_px + o.fit_outside_px + 0.5;
    Eigen::Vector2d bmin = Eigen::Vector2d::Constant(1e300), bmax = -bmin;
    for (double t : {lo, hi}) {
      for (double v : {-o.band_px, o.band_px}) {
        const Eigen::Vector2d q = p0_ + normal_ * t + perp * v;
        bmin = bmin.cwiseMin(q), bmax = bmax.cwiseMax(q);
      }
    }
    const int s = o.subsamples;
    pixels_.clear();
    bool bright = false;
    for (int y = static_cast<int>(std::floor(bmin.y())); y <= static_cast<int>(std::ceil(bmax.y()));
         ++y) {
      for (int x = static_cast<int>(std::floor(bmin.x()));
           x <= static_cast<int>(std::ceil(bmax.x())); ++x) {
        const Eigen::Vector2d q(x, y);
        const double tc = (q - centre).norm() - rho;
        if (std::abs((q - p0_).dot(perp)) > o.band_px || tc < lo || tc > hi) continue;
        if (x < 0 || y < 0 || x >= frames[0].cols || y >= frames[0].rows) return false;
        Pixel p;
        p.t = tc;
        for (int iy = 0; iy < s; ++iy) {
          for (int ix = 0; ix < s; ++ix) {
            const Eigen::Vector2d sub =
                q + Eigen::Vector2d((ix + 0.5) / s - 0.5, (iy + 0.5) / s - 0.5);
            p.sub_t.push_back((sub - centre).norm() - rho);
          }
        }
        const Eigen::Vector2d dir = (q - centre).normalized();
        p.frames.resize(frames_);
        for (int f = 0; f < frames_; ++f) {
          PixelFrame& pf = p.frames[f];
          pf.value = frames[f].at<float>(y, x);
          for (int j = 0; j <= n; ++j) {
            const Eigen::Vector2d b = centre + dir * (rho + start_ + j * kTableStepPx);
            double v;
            if (!SampleBilinear(frames[f], b.x(), b.y(), &v)) break;
            pf.table.push_back(static_cast<float>(v));
          }
          if (start_ + pf.table.size() * kTableStepPx < needed) return false;
          pf.sum_b.push_back(0), pf.sum_jb.push_back(0);
          for (size_t j = 0; j < pf.table.size(); ++j) {
            pf.sum_b.push_back(pf.sum_b.back() + pf.table[j]);
            pf.sum_jb.push_back(pf.sum_jb.back() + j * pf.table[j]);
          }
          bright |= Table(pf, o.search_out_px + o.clean_outside_px) > kMinRelLevel * range[f];
        }
        pixels_.push_back(std::move(p));
      }
    }
    return bright && pixels_.size() >= 3;
  }

  // The mean cost (squares, or Cauchy of scale tau_ in image units) of the band's pixels within
  // [t0 - fit_inside_px, t0 + fit_outside_px] for the rim at t0 with spread C and reflectance r.
  double Cost(double t0, double spread, double r) const {
    double sum = 0;
    int count = 0;
    const double clean = t0 + o_->clean_outside_px;
    const double inv_s = 1.0 / pixels_[0].sub_t.size();
    for (const Pixel& p : pixels_) {
      if (p.t < t0 - o_->fit_inside_px || p.t > t0 + o_->fit_outside_px) continue;
      for (size_t f = 0; f < p.frames.size(); ++f) {
        const PixelFrame& pf = p.frames[f];
        double a, b;
        Extrapolation(pf, clean, t0, &a, &b);
        auto background = [&](double t) { return t >= clean ? Table(pf, t) : a + b * (t - t0); };
        double out = 0, in = 0;
        for (double ts : p.sub_t) {
          if (ts >= t0) {
            out += background(ts);
          } else {
            in += black_ + r * (background(t0 + spread * std::sqrt(t0 - ts)) - black_);
          }
        }
        const double e = pf.value - (out + in) * inv_s;
        sum += tau_[f] > 0 ? tau_[f] * tau_[f] * std::log1p(e * e / (tau_[f] * tau_[f])) : e * e;
        ++count;
      }
    }
    return count >= 3 * frames_ ? sum / count : std::numeric_limits<double>::infinity();
  }

  Eigen::Vector2d Point(double offset_px) const { return p0_ + normal_ * offset_px; }

 private:
  struct PixelFrame {
    double value = 0;
    std::vector<float> table;           // background along the pixel's radial line
    std::vector<double> sum_b, sum_jb;  // prefix sums of table[j] and j table[j]
  };
  struct Pixel {
    double t = 0;               // radial offset of its centre from the guess, pixels
    std::vector<double> sub_t;  // radial offsets of its sub-samples
    std::vector<PixelFrame> frames;
  };

  // The background at offset t (linear in the table, clamped at its ends).
  double Table(const PixelFrame& pf, double t) const {
    const std::vector<float>& tb = pf.table;
    const double u = (t - start_) / kTableStepPx;
    if (u <= 0) return tb.front();
    const size_t j = static_cast<size_t>(u);
    if (j + 1 >= tb.size()) return tb.back();
    const double w = u - j;
    return (1 - w) * tb[j] + w * tb[j + 1];
  }

  // The least-squares line a + b (t - t0) through the table on [from, from + kExtrapolatePx].
  void Extrapolation(const PixelFrame& pf, double from, double t0, double* a, double* b) const {
    const int n = static_cast<int>(pf.table.size());
    const int j0 =
        std::clamp(static_cast<int>(std::ceil((from - start_) / kTableStepPx)), 0, n - 1);
    const int j1 =
        std::min(n - 1, j0 + static_cast<int>(std::lround(kExtrapolatePx / kTableStepPx)));
    const double m = j1 - j0 + 1;
    const double sb = pf.sum_b[j1 + 1] - pf.sum_b[j0];
    const double sjb = pf.sum_jb[j1 + 1] - pf.sum_jb[j0];
    const double mean_j = 0.5 * (j0 + j1);
    const double var = m * (m * m - 1) / 12;                         // sum of (j - mean_j)^2
    const double slope_j = var > 0 ? (sjb - mean_j * sb) / var : 0;  // per table step
    *b = slope_j / kTableStepPx;
    *a = sb / m + *b * (t0 - (start_ + mean_j * kTableStepPx));
  }

  const MirrorRimOptions* o_ = nullptr;
  Eigen::Vector2d p0_, normal_;
  int frames_ = 0;
  double start_ = 0;
  double black_ = 0;         // the black level, image units
  std::vector<double> tau_;  // per frame: the robust loss scale, image units
  std::vector<Pixel> pixels_;
};

// The best rim of one line for reflectance r: grid over the offset and the spread, then the
// offset refined on a 5x finer grid and a parabola.
struct LineFit {
  double offset = 0, spread = 0, cost = std::numeric_limits<double>::infinity();
};

LineFit FitLine(const RimLine& line, const std::vector<double>& spreads, double r,
                const MirrorRimOptions& o) {
  LineFit best;
  int best_c = 0;
  const int steps =
      static_cast<int>(std::lround((o.search_in_px + o.search_out_px) / o.search_step_px));
  for (size_t c = 0; c < spreads.size(); ++c) {
    for (int i = 0; i <= steps; ++i) {
      const double t0 = -o.search_in_px + i * o.search_step_px;
      const double cost = line.Cost(t0, spreads[c], r);
      if (cost < best.cost) best = {t0, spreads[c], cost}, best_c = static_cast<int>(c);
    }
  }
  if (!std::isfinite(best.cost)) return best;
  // Coordinate descent on the offset and log C (C = 0 stays), halving the steps when stuck.
  double dt = o.search_step_px / 2;
  double dl = best_c > 0 && spreads.size() > 2 ? 0.5 * std::log(spreads[2] / spreads[1]) : 0;
  for (int iter = 0; iter < kDescentIterations; ++iter) {
    bool moved = false;
    for (int s : {-1, 1}) {
      const double cost = line.Cost(best.offset + s * dt, best.spread, r);
      if (cost < best.cost) best = {best.offset + s * dt, best.spread, cost}, moved = true;
    }
    for (int s : {-1, 1}) {
      if (dl == 0) break;
      const double c = best.spread * std::exp(s * dl);
      const double cost = line.Cost(best.offset, c, r);
      if (cost < best.cost) best = {best.offset, c, cost}, moved = true;
    }
    if (!moved) dt *= 0.5, dl *= 0.5;
  }
  const double cm = line.Cost(best.offset - dt, best.spread, r);
  const double cp = line.Cost(best.offset + dt, best.spread, r);
  const double denom = cm - 2 * best.cost + cp;
  if (denom > 0 && std::isfinite(cm) && std::isfinite(cp)) {
    best.offset += std::clamp(0.5 * (cm - cp) / denom, -0.5, 0.5) * dt;
  }
  return best;
}

}  // namespace

MirrorRimResult FindMirrorRim(const std::vector<cv::Mat>& frames, const Ellipse& guess,
                              const MirrorRimOptions& options) {
  std::string why;
  if (!options.Check(&why)) throw std::invalid_argument("FindMirrorRim: " + why);
  if (frames.empty()) throw std::invalid_argument("FindMirrorRim: no frames");
  std::vector<double> range;
  for (const cv::Mat& f : frames) {
    if (f.type() != CV_32FC1) throw std::invalid_argument("FindMirrorRim: need CV_32FC1 frames");
    double lo, hi;
    cv::minMaxLoc(f, &lo, &hi);
    range.push_back(hi - lo);
  }
  std::vector<double> spreads = {0};
  for (int i = 0; i < options.spreads; ++i) {
    spreads.push_back(
        std::pow(options.max_spread_px, options.spreads > 1 ? i / (options.spreads - 1.0) : 1.0));
  }
  std::vector<RimLine> lines(options.rays);
  std::vector<int> valid;
  for (int k = 0; k < options.rays; ++k) {
    if (lines[k].Build(frames, range, options.black_level, guess, k, options)) valid.push_back(k);
  }
  MirrorRimResult result;
  result.reflectance = options.reflectance;
  std::vector<LineFit> fits(options.rays);
  if (options.reflectance == 0) {
    // The reflectance minimising the summed cost of every few lines' best rims (a profile over a
    // grid of R, refined by a parabola).
    std::vector<double> rs, total;
    for (double r = kMinGridReflectance; r <= 1 + 1e-9; r += kReflectanceStep) {
      double sum = 0;
      for (size_t i = 0; i < valid.size(); i += kReflectanceLineStride) {
        const double c = FitLine(lines[valid[i]], spreads, r, options).cost;
        if (std::isfinite(c)) sum += c;
      }
      rs.push_back(r), total.push_back(sum);
    }
    if (rs.empty()) return result;
    const size_t i = std::min_element(total.begin(), total.end()) - total.begin();
    result.reflectance = rs[i];
    if (i > 0 && i + 1 < rs.size()) {
      const double denom = total[i - 1] - 2 * total[i] + total[i + 1];
      if (denom > 0)
        result.reflectance += 0.5 * (total[i - 1] - total[i + 1]) / denom * kReflectanceStep;
    }
  }
  for (int k : valid) fits[k] = FitLine(lines[k], spreads, result.reflectance, options);
  for (int k : valid) {
    if (!std::isfinite(fits[k].cost)) continue;
    const double side =
        std::min(lines[k].Cost(fits[k].offset - kSharpnessPx, fits[k].spread, result.reflectance),
                 lines[k].Cost(fits[k].offset + kSharpnessPx, fits[k].spread, result.reflectance));
    if (!(side >= kMinSharpness * fits[k].cost)) continue;  // not a clear minimum
    MirrorRimPoint p;
    p.offset_px = fits[k].offset;
    p.point_px = lines[k].Point(p.offset_px);
    p.spread_px = fits[k].spread;
    p.rms = std::sqrt(fits[k].cost);
    p.line = k;
    result.points.push_back(p);
  }
  return result;
}

}  // namespace pif
