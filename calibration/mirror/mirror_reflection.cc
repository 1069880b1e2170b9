#include "calibration/mirror/mirror_reflection.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <opencv2/core.hpp>
#include <stdexcept>
#include <utility>

#include "calibration/internal/mirror_prediction.h"
#include "calibration/internal/mirror_residuals.h"
#include "pif/util/format.h"
#include "pif/util/median.h"

namespace pif {

bool MirrorReflectionOptions::Check(std::string* why) const {
  if (!(band_in_px > 0) || !(band_out_px > 0)) return *why = "band_in/out_px must be > 0", false;
  if (!(clean_px >= band_out_px)) return *why = "clean_px must be >= band_out_px", false;
  if (subsamples < 1 || subsamples > 32) return *why = "subsamples must be in 1..32", false;
  if (!(final_step_px > 0) || !(first_step_px > final_step_px))
    return *why = "first_step_px must be > final_step_px > 0", false;
  if (!(max_shift_px > 0)) return *why = "max_shift_px must be > 0", false;
  if (!(cauchy_sigmas > 0)) return *why = "cauchy_sigmas must be > 0", false;
  if (!(clip_level > 0)) return *why = "clip_level must be > 0", false;
  if (!(scan_turn_deg >= 0)) return *why = "scan_turn_deg must be >= 0", false;
  if (!(disturbed_frame_ratio == 0 || disturbed_frame_ratio >= 1))
    return *why = "disturbed_frame_ratio must be 0 (off) or >= 1", false;
  if (!(max_clipped_fraction >= 0 && max_clipped_fraction <= 1)) {
    return *why = "max_clipped_fraction must be in [0, 1]", false;
  }
  if (!(scan_step_deg > 0)) return *why = "scan_step_deg must be > 0", false;
  if (!(start_spread_px >= 0) || coarse_subsamples < 1 || !(same_minimum_px > 0))
    return *why = "start_spread_px >= 0, coarse_subsamples >= 1, same_minimum_px > 0", false;
  if (max_rounds < 1 || !(settled_px > 0)) return *why = "max_rounds >= 1, settled_px > 0", false;
  if (max_frames < min_frames) return *why = "max_frames must be >= min_frames", false;
  if (min_frames < 2 || min_pixels < 1) return *why = "min_frames >= 2, min_pixels >= 1", false;
  if (!(min_reflectance >= 0 && min_reflectance < 1))
    return *why = "min_reflectance must be in [0, 1)", false;
  return true;
}

namespace {

using mirror_detail::Predictor;
using mirror_detail::Residuals;
using mirror_detail::SphereFrame;

// The weighted cost of a prediction with R solved in closed form.
struct Cost {
  double value = 0, reflectance = 0;
};

// The Cauchy cost sum sigma^2 log(1 + (r / sigma)^2) of the residuals (Residuals) over the
// entries marked `usable` (0 or 1), by iteratively reweighted least squares; `w` returns the
// final weights and `r` (if non-null) the residuals.
Cost CauchyCost(const Eigen::MatrixXd& a, const Eigen::MatrixXd& m, const Eigen::VectorXd& g,
                const Eigen::MatrixXd& usable, double sigma, Eigen::MatrixXd* w,
                Eigen::MatrixXd* r = nullptr) {
  *w = usable;
  Cost c;
  for (int iteration = 0; iteration < 4; ++iteration) {
    const Eigen::MatrixXd res = Residuals(a, m, g, *w, &c.reflectance);
    const Eigen::ArrayXXd z2 = (res.array() / sigma).square();
    *w = (usable.array() / (1.0 + z2)).matrix();
    c.value = sigma * sigma * (usable.array() * (1.0 + z2).log()).sum();
    if (r) *r = res;
  }
  return c;
}

// The robust scale of the least-squares residuals over the `usable` entries.
double ResidualScale(const Eigen::MatrixXd& a, const Eigen::MatrixXd& m, const Eigen::VectorXd& g,
                     const Eigen::MatrixXd& usable) {
  double reflectance = 0;
  const Eigen::MatrixXd res = Residuals(a, m, g, usable, &reflectance);
  std::vector<double> abs;
  for (Eigen::Index k = 0; k < res.size(); ++k) {
    if (usable.data()[k] != 0) abs.push_back(std::abs(res.data()[k]));
  }
  return std::max(1e-9, 1.4826 * Median(std::move(abs)));
}

// Per frame, the median absolute residual of the Cauchy fit over its usable entries (-1 if none).
std::vector<double> FrameMedianResiduals(const Eigen::MatrixXd& a, const Eigen::MatrixXd& m,
                                         const Eigen::VectorXd& g, const Eigen::MatrixXd& usable,
                                         double sigma) {
  Eigen::MatrixXd w, r;
  CauchyCost(a, m, g, usable, sigma, &w, &r);
  std::vector<double> medians(r.cols(), -1.0), abs;
  for (Eigen::Index f = 0; f < r.cols(); ++f) {
    abs.clear();
    for (Eigen::Index i = 0; i < r.rows(); ++i) {
      if (usable(i, f) != 0) abs.push_back(std::abs(r(i, f)));
    }
    if (!abs.empty()) medians[f] = Median(abs);
  }
  return medians;
}

// The frames (as 0/1 per frame) whose median residual is at most `ratio` times the median of
// the frames' medians (-1: a frame without entries, which does not count); all when ratio is 0
// or fewer than `min_frames` would be left.
std::vector<char> UndisturbedFrames(const std::vector<double>& medians, double ratio,
                                    int min_frames) {
  std::vector<char> keep(medians.size(), 1);
  std::vector<double> known;  // the medians of frames with entries
  for (double m : medians) {
    if (m >= 0) known.push_back(m);
  }
  if (!(ratio > 0) || known.empty()) return keep;
  const double typical = Median(std::move(known));
  int kept = 0;
  for (size_t f = 0; f < medians.size(); ++f) kept += keep[f] = medians[f] <= ratio * typical;
  if (kept < min_frames) keep.assign(medians.size(), 1);
  return keep;
}

}  // namespace

namespace {

// One search with the band of pixels around `guess`: the best parameters (pixel-scaled, about the
// guess), their cost and standard deviations; nullopt with `why` if it cannot be done.
struct Search {
  Eigen::Vector3d p = Eigen::Vector3d::Zero();
  Eigen::Vector3d std_px = Eigen::Vector3d::Zero();
  Eigen::Vector3d center_in_cam = Eigen::Vector3d::Zero();
  Plane table;
  Cost best;
  double rms = 0;
  int pixels = 0, evaluations = 0;
  std::vector<int> disturbed_frames;  // columns of the frames searched
};

// The robust cost of hypotheses over one band of pixels: the predictor with its unusable pixels
// dropped and the Cauchy scale fixed, from the pixels wholly outside the first rim (the frames'
// noise and the table's extrapolation, whatever the hypothesis). Costs of one objective compare;
// costs of two (other pixels, another scale) do not.
class Objective {
 public:
  Objective(const Camera& camera, const std::vector<cv::Mat>& frames,
            const std::vector<cv::Mat>& clipped, const Eigen::Vector3d& guess, double radius,
            const Plane& plane, const std::optional<TableHinge>& hinge,
            const std::vector<OccludingSphere>& others, const MirrorReflectionOptions& options)
      : pred_(camera, frames, clipped, guess, radius, plane, hinge, others, options),
        sheen_(options.fit_sheen) {
    std::vector<char> valid;
    pred_.Predict(Eigen::Vector3d::Zero(), &a_, &m_, &valid);
    pred_.KeepPixels(valid);
    usable_ = pred_.pixel_count() >= options.min_pixels;
    if (!usable_) return;
    pred_.Predict(Eigen::Vector3d::Zero(), &a_, &m_, nullptr, &usable_entries_, sheen());
    // A frame with something in front of the mirror or its table (a hand) biases every pixel's
    // mean over the frames, which the Cauchy weights do not undo: such frames are left out.
    const std::vector<char> keep = UndisturbedFrames(
        FrameMedianResiduals(a_, m_, g_, usable_entries_,
                             options.cauchy_sigmas * ResidualScale(a_, m_, g_, usable_entries_)),
        options.disturbed_frame_ratio, options.min_frames);
    for (size_t f = 0; f < keep.size(); ++f) {
      if (!keep[f]) usable_entries_.col(f).setZero(), disturbed_frames_.push_back(f);
    }
    std::vector<int> outside;
    for (int i = 0; i < pred_.pixel_count(); ++i) {
      if (pred_.RimDistancePx(pred_.pixels()[i].cast<double>()) > options.scale_outside_px)
        outside.push_back(i);
    }
    sigma_ = options.cauchy_sigmas * ResidualScale(a_, m_, g_, usable_entries_);
    if (outside.size() >= 20) {
      Eigen::MatrixXd ao(outside.size(), a_.cols()), mo(outside.size(), a_.cols()),
          uo(outside.size(), a_.cols());
      Eigen::VectorXd go(g_.size() == 0 ? 0 : outside.size());
      for (size_t k = 0; k < outside.size(); ++k) {
        ao.row(k) = a_.row(outside[k]), mo.row(k) = m_.row(outside[k]);
        uo.row(k) = usable_entries_.row(outside[k]);
        if (go.size() > 0) go(k) = g_(outside[k]);
      }
      sigma_ = options.cauchy_sigmas * ResidualScale(ao, mo, go, uo);
    }
  }
  // Whether enough pixels are usable (else the cost means nothing).
  bool usable() const { return usable_; }
  // Frames (columns) left out as disturbed (UndisturbedFrames).
  const std::vector<int>& disturbed_frames() const { return disturbed_frames_; }
  // The cost of parameters p (of the predictor's frame).
  Cost operator()(const Eigen::Vector3d& p) {
    ++evaluations;
    pred_.Predict(p, &a_, &m_, nullptr, nullptr, sheen());
    return CauchyCost(a_, m_, g_, usable_entries_, sigma_, &w_);
  }
  const Predictor& predictor() const { return pred_; }
  double weight_sum() const { return w_.sum(); }  // of the last cost's residuals
  // The residuals used (pixel and frame, neither clipped).
  int residuals() const { return static_cast<int>(usable_entries_.sum()); }
  int evaluations = 0;

 private:
  // Where the table's sheen is fitted, the matrix Predict fills with its pixels' terms.
  Eigen::VectorXd* sheen() { return sheen_ ? &g_ : nullptr; }

  Predictor pred_;
  bool sheen_ = false;
  Eigen::MatrixXd a_, m_, w_;
  Eigen::VectorXd g_;               // the sheen's term per pixel, empty without
  Eigen::MatrixXd usable_entries_;  // pixels x frames, 1 where neither pixel nor table clips
  double sigma_ = 1;
  bool usable_ = false;
  std::vector<int> disturbed_frames_;
};

// The parameters searched: the image centre, and the apparent radius (or with a hinge the
// table's turn) unless the sphere rests on a known table.
int Axes(const MirrorReflectionOptions& options) { return options.rest_on_table ? 2 : 3; }

std::optional<Search> SearchAround(const Camera& camera, const std::vector<cv::Mat>& frames,
                                   const std::vector<cv::Mat>& clipped,
                                   const Eigen::Vector3d& guess, double radius, const Plane& plane,
                                   const std::optional<TableHinge>& hinge,
                                   const std::vector<OccludingSphere>& others,
                                   const MirrorReflectionOptions& options, double first_step,
                                   std::string* why) {
  Objective cost(camera, frames, clipped, guess, radius, plane, hinge, others, options);
  const Predictor& pred = cost.predictor();
  if (!cost.usable()) {
    *why = "only " + std::to_string(pred.pixel_count()) + " usable pixels around the mirror";
    return std::nullopt;
  }
  Search out;
  out.pixels = pred.pixel_count();
  out.disturbed_frames = cost.disturbed_frames();
  Eigen::Vector3d& p = out.p;
  Cost& best = out.best;
  best = cost(p);
  if (!(best.reflectance > 0)) {
    *why = "the table does not change between the frames near the mirror; move the light";
    return std::nullopt;
  }
  for (double step = first_step; step >= options.final_step_px; step /= 2) {
    for (bool moved = true; moved;) {
      moved = false;
      for (int axis = 0; axis < Axes(options); ++axis) {
        for (double sign : {1.0, -1.0}) {
          Eigen::Vector3d q = p;
          q[axis] += sign * step;
          const Cost c = cost(q);
          if (c.value < best.value) best = c, p = q, moved = true;
        }
      }
      if (p.head<2>().norm() > options.max_shift_px) {
        *why = "the reflection fit found no minimum within " +
               FormatFixed(options.max_shift_px, 1) + " px of the outline";
        return std::nullopt;
      }
    }
  }
  // A parabola per axis: the sub-step minimum and the curvature (the standard deviation).
  const double h = 2 * options.final_step_px;
  const double dof = std::max(1.0, static_cast<double>(cost.residuals()) - 4 - out.pixels);
  const double s2 = best.value / dof;
  Eigen::Vector3d shift = Eigen::Vector3d::Zero();
  for (int axis = 0; axis < Axes(options); ++axis) {
    Eigen::Vector3d q = p;
    q[axis] += h;
    const double up = cost(q).value;
    q[axis] -= 2 * h;
    const double down = cost(q).value;
    const double curv = (up + down - 2 * best.value) / (h * h);
    if (curv > 0) {
      shift[axis] = std::clamp(0.5 * h * (down - up) / (up + down - 2 * best.value), -h, h);
      out.std_px[axis] = std::sqrt(2 * s2 / curv);
    }
  }
  p += shift;
  best = cost(p);
  pred.frame().Pose(p, &out.center_in_cam, &out.table);
  out.rms = std::sqrt(best.value / std::max(1.0, cost.weight_sum()));
  out.evaluations = cost.evaluations;
  return out;
}

// The candidate of lowest cost over one band laid around their mean centre, with one Cauchy
// scale: each search's own band and scale followed its result, so their costs do not compare.
MirrorReflectionFit BestCandidate(const Camera& camera, const std::vector<cv::Mat>& frames,
                                  const std::vector<cv::Mat>& clipped, double radius,
                                  const Plane& plane, const std::optional<TableHinge>& hinge,
                                  const std::vector<OccludingSphere>& others,
                                  const MirrorReflectionOptions& options,
                                  const std::vector<MirrorReflectionFit>& candidates) {
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (const MirrorReflectionFit& c : candidates) mean += c.center_in_cam / candidates.size();
  Objective judge(camera, frames, clipped, mean, radius, plane, hinge, others, options);
  size_t best = 0;
  double best_cost = std::numeric_limits<double>::infinity();
  for (size_t i = 0; i < candidates.size(); ++i) {
    const Eigen::Vector3d p =
        judge.predictor().frame().ParamsOf(candidates[i].center_in_cam, candidates[i].table);
    // Without enough pixels in the common band, each search's own cost is all there is.
    const double c = judge.usable() ? judge(p).value : candidates[i].mean_cost;
    if (c < best_cost) best_cost = c, best = i;
  }
  return candidates[best];
}

// Whether more than options.max_clipped_fraction of the pixels about the rim of the guessed
// sphere (within its band, measured in the image) reach options.clip_level in `frame`.
bool ClipsAroundRim(const Camera& camera, const cv::Mat& frame, const Eigen::Vector3d& guess,
                    double radius, const MirrorReflectionOptions& options) {
  const Eigen::Vector2d c = ProjectToPixel(camera, guess);
  const double rho = camera.fx_px * std::tan(std::asin(std::min(1.0, radius / guess.norm())));
  const double outer = rho + options.band_out_px, inner = rho - options.band_in_px;
  const int x0 = std::max(0, static_cast<int>(c.x() - outer)),
            x1 = std::min(frame.cols - 1, static_cast<int>(c.x() + outer) + 1);
  const int y0 = std::max(0, static_cast<int>(c.y() - outer)),
            y1 = std::min(frame.rows - 1, static_cast<int>(c.y() + outer) + 1);
  int band = 0, clipped = 0;
  for (int y = y0; y <= y1; ++y) {
    for (int x = x0; x <= x1; ++x) {
      const double d = std::hypot(x - c.x(), y - c.y());
      if (d < inner || d > outer) continue;
      ++band;
      clipped += frame.at<float>(y, x) >= options.clip_level;
    }
  }
  return clipped > options.max_clipped_fraction * band;
}

// The table's turn about `hinge` (degrees, p[2]) of lowest cost over options.scan_turn_deg on
// either side, in options.scan_step_deg steps, the image centre held, on the guess's band: the
// first plane leans on the mirror's eroded silhouette and lies several degrees off (bench: 3-7,
// seed 19 14), farther than the pattern search reliably travels. 0 when the scan is off or the
// band has too few pixels.
double ScanTurn(const Camera& camera, const std::vector<cv::Mat>& frames,
                const std::vector<cv::Mat>& clipped, const Eigen::Vector3d& guess, double radius,
                const Plane& plane, const TableHinge& hinge,
                const std::vector<OccludingSphere>& others,
                const MirrorReflectionOptions& options) {
  if (!(options.scan_turn_deg > 0)) return 0;
  Objective scan(camera, frames, clipped, guess, radius, plane, hinge, others, options);
  if (!scan.usable()) return 0;
  double best_turn = 0, best_cost = scan(Eigen::Vector3d::Zero()).value;
  const int steps = static_cast<int>(std::floor(options.scan_turn_deg / options.scan_step_deg));
  for (int k = -steps; k <= steps; ++k) {
    const double turn = k * options.scan_step_deg;
    const double c = scan(Eigen::Vector3d(0, 0, turn)).value;
    if (c < best_cost) best_cost = c, best_turn = turn;
  }
  return best_turn;
}

}  // namespace

std::optional<MirrorReflectionFit> FitMirrorByReflection(
    const Camera& camera, const std::vector<cv::Mat>& all_frames,
    const Eigen::Vector3d& guess_center_in_cam, double radius, const Plane& plane,
    const std::vector<OccludingSphere>& others, const MirrorReflectionOptions& given,
    std::string* why, const std::optional<TableHinge>& given_hinge,
    const std::vector<cv::Mat>* channel_clipped) {
  MirrorReflectionOptions options = given;
  std::string bad;
  if (!options.Check(&bad)) throw std::invalid_argument("FitMirrorByReflection: " + bad);
  for (const cv::Mat& f : all_frames) {
    if (f.type() != CV_32FC1 || f.size() != all_frames[0].size())
      throw std::invalid_argument("FitMirrorByReflection: frames must be CV_32FC1, one size");
  }
  if (channel_clipped) {
    bool fits = channel_clipped->size() == all_frames.size();
    for (size_t i = 0; fits && i < all_frames.size(); ++i)
      fits = (*channel_clipped)[i].type() == CV_8UC1 &&
             (*channel_clipped)[i].size() == all_frames[i].size();
    if (!fits)
      throw std::invalid_argument("FitMirrorByReflection: one CV_8UC1 clip mask per frame");
  }
  if (!(radius > 0) || !(guess_center_in_cam.z() > radius)) {
    *why = "the mirror's guess is not in front of the camera";
    return std::nullopt;
  }
  // Resting on a known table: a hinge through the sphere's foot, its turn held at 0, poses it.
  std::optional<TableHinge> hinge = given_hinge;
  if (hinge) options.rest_on_table = false;
  if (options.rest_on_table) {
    const Eigen::Vector3d& n = plane.normal_in_cam;
    TableHinge foot;
    foot.a_in_cam = guess_center_in_cam - (n.dot(guess_center_in_cam) + plane.distance) * n;
    foot.b_in_cam = foot.a_in_cam + n.unitOrthogonal() * radius;
    hinge = foot;
  }
  // Frames that saturate around the rim (the light close by) are left out: their clipped pixels
  // would not be used in them anyway (keeping them, max_clipped_fraction 1, was neutral on the
  // bench: 23 of 24 seeds either way).
  std::vector<size_t> unclipped;
  for (size_t i = 0; i < all_frames.size(); ++i) {
    if (!ClipsAroundRim(camera, all_frames[i], guess_center_in_cam, radius, options))
      unclipped.push_back(i);
  }
  std::vector<cv::Mat> frames;   // at most max_frames, evenly spread over the capture, linear
  std::vector<cv::Mat> clipped;  // theirs: saturated, or a colour channel clipped
  std::vector<int> selected;     // their indices in all_frames
  const size_t n = std::min(unclipped.size(), static_cast<size_t>(options.max_frames));
  for (size_t i = 0; i < n; ++i) {
    const size_t index = unclipped[i * unclipped.size() / n];
    const cv::Mat& f = all_frames[index];
    selected.push_back(static_cast<int>(index));
    clipped.push_back(f >= options.clip_level);
    if (channel_clipped) cv::bitwise_or(clipped.back(), (*channel_clipped)[index], clipped.back());
    if (!options.to_linear) {
      frames.push_back(f);
      continue;
    }
    cv::Mat lin(f.size(), CV_32FC1);
    for (int y = 0; y < f.rows; ++y) {
      for (int x = 0; x < f.cols; ++x)
        lin.at<float>(y, x) = static_cast<float>(options.to_linear(f.at<float>(y, x)));
    }
    frames.push_back(lin);
  }
  if (options.to_linear) options.clip_level = options.to_linear(options.clip_level);
  if (static_cast<int>(frames.size()) < options.min_frames) {
    *why = "too few frames for the reflection fit (" + std::to_string(frames.size()) + ", and " +
           std::to_string(all_frames.size() - unclipped.size()) + " saturated around the mirror)";
    return std::nullopt;
  }
  // The band is laid around the guess; a guess off by a fraction of a pixel leaves more pixels
  // on one side, so the search is run again around its result until it stays. A guess a pixel
  // off can settle in a false minimum, so the search starts from the guess and from points
  // around it (with fewer subsamples), and the lowest cost on one common band wins.
  const auto settle = [&](Eigen::Vector3d centre, Plane table, const MirrorReflectionOptions& o,
                          double first_step, MirrorReflectionFit* fit) -> bool {
    for (int round = 0; round < o.max_rounds; ++round) {
      const auto s = SearchAround(camera, frames, clipped, centre, radius, table, hinge, others, o,
                                  first_step, why);
      if (!s) return false;
      fit->evaluations += s->evaluations;
      centre = s->center_in_cam;
      table = s->table;
      fit->center_in_cam = centre;
      fit->table = table;
      fit->std_px = s->std_px;
      fit->reflectance = s->best.reflectance;
      fit->rms = s->rms;
      fit->pixels = s->pixels;
      fit->disturbed_frames.clear();
      for (int f : s->disturbed_frames) fit->disturbed_frames.push_back(selected[f]);
      fit->frames = static_cast<int>(frames.size());
      fit->rounds += 1;
      fit->mean_cost = s->best.value / (s->pixels * static_cast<double>(frames.size()));
      if (s->p.head<2>().norm() < o.settled_px) break;
      first_step = std::max(2 * o.final_step_px, std::min(first_step, 2 * s->p.norm()));
    }
    return true;
  };
  const SphereFrame guess_frame(guess_center_in_cam, radius, camera.fx_px, plane, hinge);
  MirrorReflectionOptions coarse = options;
  coarse.subsamples = std::min(options.subsamples, options.coarse_subsamples);
  coarse.final_step_px = std::max(options.final_step_px, 0.04);
  const double scanned_turn = hinge && !options.rest_on_table
                                  ? ScanTurn(camera, frames, clipped, guess_center_in_cam, radius,
                                             plane, *hinge, others, coarse)
                                  : 0.0;
  std::vector<Eigen::Vector3d> starts = {Eigen::Vector3d::Zero()};
  if (scanned_turn != 0) starts.push_back(Eigen::Vector3d(0, 0, scanned_turn));
  if (options.start_spread_px > 0) {
    for (int axis = 0; axis < (hinge && !options.rest_on_table ? 3 : 2); ++axis) {
      for (double sign : {1.0, -1.0}) {
        Eigen::Vector3d p(0, 0, scanned_turn);
        p[axis] += sign * (axis == 2 ? options.start_turn_deg : options.start_spread_px);
        starts.push_back(p);
      }
    }
  }
  int evaluations = 0;
  std::vector<MirrorReflectionFit> candidates;
  for (const Eigen::Vector3d& start : starts) {
    MirrorReflectionFit f;
    Eigen::Vector3d centre;
    Plane table;
    guess_frame.Pose(start, &centre, &table);
    if (!settle(centre, table, coarse, coarse.first_step_px, &f)) continue;
    evaluations += f.evaluations;
    candidates.push_back(f);
  }
  if (candidates.empty()) return std::nullopt;
  const MirrorReflectionFit best =
      BestCandidate(camera, frames, clipped, radius, plane, hinge, others, options, candidates);
  MirrorReflectionFit fit;
  if (!settle(best.center_in_cam, best.table, options, 4 * options.final_step_px, &fit))
    return std::nullopt;
  fit.evaluations += evaluations;
  const Eigen::Vector3d centre = fit.center_in_cam;
  // The curvature's deviation assumes independent pixels; the spread of the starts that settled
  // in the same minimum measures what the band and the subsamples leave.
  const SphereFrame final_frame(centre, radius, camera.fx_px);
  Eigen::Vector3d spread2 = Eigen::Vector3d::Zero();
  int same = 0;
  for (const MirrorReflectionFit& c : candidates) {
    const Eigen::Vector3d q = final_frame.Params(c.center_in_cam);
    if (q.head<2>().norm() > options.same_minimum_px) continue;
    spread2 += q.cwiseAbs2();
    ++same;
  }
  if (same > 1) {
    const Eigen::Vector3d spread = (spread2 / (same - 1)).cwiseSqrt();
    fit.std_px.head<2>() = fit.std_px.head<2>().cwiseMax(spread.head<2>());
    if (!hinge) fit.std_px.z() = std::max(fit.std_px.z(), spread.z());  // else a turn, degrees
  }
  const Eigen::Vector2d moved =
      ProjectToPixel(camera, centre) - ProjectToPixel(camera, guess_center_in_cam);
  if (moved.norm() > options.max_shift_px) {
    *why = "the reflection fit found no minimum within " + FormatFixed(options.max_shift_px, 1) +
           " px of the outline";
    return std::nullopt;
  }
  if (fit.reflectance < options.min_reflectance) {
    *why = "its best match reflects only " + FormatFixed(100 * fit.reflectance, 0) +
           " % of the table (a mirror ball: over 50 %), so the outline found is not its rim "
           "(perhaps a reflection inside it); give the mirror's outline (--guess x,y,r or a mask)";
    return std::nullopt;
  }
  fit.center_in_cam = centre;
  fit.shift_px = moved.norm();
  return fit;
}

}  // namespace pif
