#include "calibration/mirror_reflection.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "calibration/sphere_fit.h"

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
  if (!(start_spread_px >= 0) || coarse_subsamples < 1 || !(same_minimum_px > 0))
    return *why = "start_spread_px >= 0, coarse_subsamples >= 1, same_minimum_px > 0", false;
  if (max_rounds < 1 || !(settled_px > 0)) return *why = "max_rounds >= 1, settled_px > 0", false;
  if (max_frames < min_frames) return *why = "max_frames must be >= min_frames", false;
  if (min_frames < 2 || min_pixels < 1) return *why = "min_frames >= 2, min_pixels >= 1", false;
  return true;
}

namespace {

// The first distance t in (0, t_max) at which the ray o + t u (u unit) enters a sphere; false if
// it does not.
bool RayHitsSphere(const Eigen::Vector3d& o, const Eigen::Vector3d& u, const Eigen::Vector3d& c,
                   double r, double t_max, double* t = nullptr) {
  const Eigen::Vector3d oc = c - o;
  const double b = u.dot(oc);
  const double disc = b * b - oc.squaredNorm() + r * r;
  if (disc < 0) return false;
  const double t0 = b - std::sqrt(disc);
  if (!(t0 > 1e-9 && t0 < t_max)) return false;
  if (t) *t = t0;
  return true;
}

// A hypothesised sphere from pixel-scaled parameters: the image centre moved by (p0, p1) pixels
// and the apparent radius grown by p2 pixels, around the guess.
struct SphereFrame {
  Eigen::Vector3d c0, e1, e2, u0;
  double d0 = 0, f = 0, r = 0;

  SphereFrame(const Eigen::Vector3d& guess, double radius, double focal_px)
      : c0(guess), d0(guess.norm()), f(focal_px), r(radius) {
    u0 = guess / d0;
    e1 = (Eigen::Vector3d::UnitX() - u0.x() * u0).normalized();
    e2 = u0.cross(e1);
  }
  Eigen::Vector3d Centre(const Eigen::Vector3d& p) const {
    return c0 + (d0 / f) * (p[0] * e1 + p[1] * e2) - (d0 * d0 / (f * r)) * p[2] * u0;
  }
  // The parameters of a centre (to first order).
  Eigen::Vector3d Params(const Eigen::Vector3d& c) const {
    const Eigen::Vector3d dc = c - c0;
    return {dc.dot(e1) * f / d0, dc.dot(e2) * f / d0, -dc.dot(u0) * f * r / (d0 * d0)};
  }
};

// How to read the table at an image point: directly, or near the mirror extrapolated along the
// radial line from two points beyond the clean distance: (1 + k) F(a) - k F(b).
struct Tap {
  Eigen::Vector2f a = Eigen::Vector2f::Zero(), b = Eigen::Vector2f::Zero();
  float k = 0;
};

// One point of a pixel's square, with its view ray.
struct Subsample {
  Eigen::Vector3d ray_in_cam;
  Eigen::Vector2d px;
  int pixel = 0;
};

// What one subsample sees for a hypothesised sphere.
enum class Sees { kTable, kReflectedTable, kRoom, kUnknown };

class Predictor {
 public:
  Predictor(const Camera& camera, const std::vector<cv::Mat>& frames, const Eigen::Vector3d& guess,
            double radius, const Plane& plane, const std::vector<OccludingSphere>& others,
            const MirrorReflectionOptions& o)
      : camera_(camera),
        frames_(frames),
        frame_(guess, radius, camera.fx_px),
        plane_(plane),
        others_(others),
        o_(o) {
    centre_px_ = ProjectToPixel(camera, guess);
    alpha0_ = std::asin(std::min(1.0, radius / guess.norm()));
    rho_px_ = camera.fx_px * std::tan(alpha0_) * 1.2;
    BuildPixels();
  }

  int pixel_count() const { return static_cast<int>(pixels_.size()); }

  // Signed angular distance of a pixel's ray outside the guessed rim, in pixels.
  double RimDistancePx(const Eigen::Vector2d& px) const {
    const Eigen::Vector3d ray = PixelToRay(camera_, px).dir_in_cam;
    return camera_.fx_px * (std::acos(std::clamp(ray.dot(frame_.u0), -1.0, 1.0)) - alpha0_);
  }

  // The tap reading the table at `px` (extrapolated within clean_px of the guessed rim, on
  // either side: a hypothesis may be smaller than the guess); false if it lies deep inside the
  // guess or outside the image.
  bool MakeTap(const Eigen::Vector2d& px, Tap* tap) const {
    const double w = frames_[0].cols, h = frames_[0].rows;
    const auto inside = [&](const Eigen::Vector2d& p) {
      return p.x() >= 0 && p.y() >= 0 && p.x() <= w - 1 && p.y() <= h - 1;
    };
    tap->a = px.cast<float>();
    tap->k = 0;
    const Eigen::Vector2d radial = px - centre_px_;
    if (radial.norm() < rho_px_ + o_.clean_px + 3) {
      const double d = RimDistancePx(px);
      if (d < -o_.clean_px) return false;  // well inside the guess: no table to extrapolate
      if (d < o_.clean_px) {
        const Eigen::Vector2d dir = radial.normalized();
        const Eigen::Vector2d a = px + (o_.clean_px - d) * dir;
        tap->a = a.cast<float>();
        tap->b = (a + dir).cast<float>();
        tap->k = static_cast<float>(o_.clean_px - d);
        if (!inside(a + dir)) return false;
      }
    }
    return inside(tap->a.cast<double>());
  }

  // What subsample `s` sees for the sphere centred at `c`, and where to read it.
  Sees Trace(const Subsample& s, const Eigen::Vector3d& c, Tap* tap) const {
    const Eigen::Vector3d o = Eigen::Vector3d::Zero();
    double t;
    if (!RayHitsSphere(o, s.ray_in_cam, c, frame_.r, 1e9, &t)) {
      return MakeTap(s.px, tap) ? Sees::kTable : Sees::kUnknown;
    }
    const Eigen::Vector3d p = t * s.ray_in_cam;
    const Eigen::Vector3d n = (p - c) / frame_.r;
    const Eigen::Vector3d v = s.ray_in_cam - 2 * s.ray_in_cam.dot(n) * n;
    const double nv = plane_.normal_in_cam.dot(v);
    if (nv >= -1e-9) return Sees::kRoom;  // never meets the table
    const double dist = (-plane_.distance - plane_.normal_in_cam.dot(p)) / nv;
    if (!(dist > 0)) return Sees::kRoom;
    const Eigen::Vector3d q = p + dist * v;
    for (const OccludingSphere& other : others_) {
      if (RayHitsSphere(p, v, other.center_in_cam, other.radius, dist)) return Sees::kUnknown;
    }
    const double qn = q.norm();
    const Eigen::Vector3d to_q = q / qn;
    if (q.z() <= 0 || RayHitsSphere(o, to_q, c, frame_.r, qn * (1 - 1e-9))) return Sees::kUnknown;
    for (const OccludingSphere& other : others_) {
      if (RayHitsSphere(o, to_q, other.center_in_cam, other.radius, qn)) return Sees::kUnknown;
    }
    return MakeTap(ProjectToPixel(camera_, q), tap) ? Sees::kReflectedTable : Sees::kUnknown;
  }

  // The table read through a tap in frame f.
  double Read(const Tap& t, int f) const {
    double a = 0, b = 0;
    SampleBilinear(frames_[f], t.a.x(), t.a.y(), &a);
    if (t.k == 0) return a;
    SampleBilinear(frames_[f], t.b.x(), t.b.y(), &b);
    return (1 + t.k) * a - t.k * b;
  }

  // Per pixel and frame: a = observed - direct table, m = reflected table (times R it should
  // equal a up to a constant per pixel). `valid` marks pixels all of whose
  // subsamples were known (only filled when non-null).
  void Predict(const Eigen::Vector3d& p, Eigen::MatrixXd* a, Eigen::MatrixXd* m,
               std::vector<char>* valid) const {
    const int nf = static_cast<int>(frames_.size()), np = pixel_count();
    const Eigen::Vector3d c = frame_.Centre(p);
    const double w = 1.0 / (o_.subsamples * o_.subsamples);
    a->setZero(np, nf);
    m->setZero(np, nf);
    if (valid) valid->assign(np, 1);
    Tap tap;
    for (const Subsample& s : subs_) {
      const Sees sees = Trace(s, c, &tap);
      if (sees == Sees::kUnknown && valid) (*valid)[s.pixel] = 0;
      if (sees == Sees::kTable) {
        for (int f = 0; f < nf; ++f) (*a)(s.pixel, f) -= w * Read(tap, f);
      } else if (sees == Sees::kReflectedTable) {
        for (int f = 0; f < nf; ++f) (*m)(s.pixel, f) += w * Read(tap, f);
      }
    }
    for (int i = 0; i < np; ++i) {
      for (int f = 0; f < nf; ++f) (*a)(i, f) += observed_(i, f);
    }
  }

  // Keeps only the pixels marked in `keep`.
  void KeepPixels(const std::vector<char>& keep) {
    std::vector<int> new_index(pixels_.size(), -1);
    std::vector<Eigen::Vector2i> pixels;
    for (size_t i = 0; i < pixels_.size(); ++i) {
      if (!keep[i]) continue;
      new_index[i] = static_cast<int>(pixels.size());
      pixels.push_back(pixels_[i]);
    }
    std::vector<Subsample> subs;
    for (Subsample s : subs_) {
      if (new_index[s.pixel] < 0) continue;
      s.pixel = new_index[s.pixel];
      subs.push_back(s);
    }
    Eigen::MatrixXd observed(pixels.size(), frames_.size());
    for (size_t i = 0; i < pixels_.size(); ++i) {
      if (new_index[i] >= 0) observed.row(new_index[i]) = observed_.row(i);
    }
    pixels_.swap(pixels);
    subs_.swap(subs);
    observed_.swap(observed);
  }

  const SphereFrame& frame() const { return frame_; }
  const std::vector<Eigen::Vector2i>& pixels() const { return pixels_; }

 private:
  // The pixels of the band around the guessed rim, unclipped in every frame, and their
  // subsamples.
  void BuildPixels() {
    const int n = o_.subsamples;
    const int x0 = std::max(1, static_cast<int>(centre_px_.x() - rho_px_ - 4));
    const int x1 = std::min(frames_[0].cols - 2, static_cast<int>(centre_px_.x() + rho_px_ + 4));
    const int y0 = std::max(1, static_cast<int>(centre_px_.y() - rho_px_ - 4));
    const int y1 = std::min(frames_[0].rows - 2, static_cast<int>(centre_px_.y() + rho_px_ + 4));
    std::vector<double> values;
    for (int y = y0; y <= y1; ++y) {
      for (int x = x0; x <= x1; ++x) {
        const double d = RimDistancePx(Eigen::Vector2d(x, y));
        if (d < -o_.band_in_px || d > o_.band_out_px) continue;
        values.clear();
        for (const cv::Mat& f : frames_) values.push_back(f.at<float>(y, x));
        if (*std::max_element(values.begin(), values.end()) >= o_.clip_level) continue;
        const int index = static_cast<int>(pixels_.size());
        pixels_.emplace_back(x, y);
        observed_.conservativeResize(index + 1, static_cast<Eigen::Index>(frames_.size()));
        for (size_t f = 0; f < values.size(); ++f) observed_(index, f) = values[f];
        for (int j = 0; j < n; ++j) {
          for (int i = 0; i < n; ++i) {
            Subsample s;
            s.px = Eigen::Vector2d(x - 0.5 + (i + 0.5) / n, y - 0.5 + (j + 0.5) / n);
            s.ray_in_cam = PixelToRay(camera_, s.px).dir_in_cam;
            s.pixel = index;
            subs_.push_back(s);
          }
        }
      }
    }
  }

  const Camera& camera_;
  const std::vector<cv::Mat>& frames_;
  SphereFrame frame_;
  Plane plane_;
  std::vector<OccludingSphere> others_;
  MirrorReflectionOptions o_;
  Eigen::Vector2d centre_px_;
  double alpha0_ = 0, rho_px_ = 0;
  std::vector<Eigen::Vector2i> pixels_;
  std::vector<Subsample> subs_;
  Eigen::MatrixXd observed_;  // pixels x frames
};

// The weighted cost of a prediction with R solved in closed form.
struct Cost {
  double value = 0, reflectance = 0;
};

// Subtracts from each row its mean weighted by `w`.
void CentreRows(const Eigen::MatrixXd& w, Eigen::MatrixXd* x) {
  const Eigen::VectorXd sum_w = w.rowwise().sum().cwiseMax(1e-12);
  const Eigen::VectorXd mean =
      (w.array() * x->array()).rowwise().sum().matrix().cwiseQuotient(sum_w);
  x->colwise() -= mean;
}

// The weighted cost of a prediction, each pixel about its weighted mean over the frames, with R
// solved in closed form.
Cost WeightedCost(Eigen::MatrixXd a, Eigen::MatrixXd m, const Eigen::MatrixXd& w) {
  CentreRows(w, &a);
  CentreRows(w, &m);
  const double am = (w.array() * a.array() * m.array()).sum();
  const double mm = (w.array() * m.array().square()).sum();
  const double aa = (w.array() * a.array().square()).sum();
  Cost c;
  c.reflectance = mm > 0 ? am / mm : 0;
  c.value = mm > 0 ? aa - am * am / mm : aa;
  return c;
}

// The Cauchy cost sum sigma^2 log(1 + (r / sigma)^2) of the residuals a - R m, each pixel about its
// weighted mean, with R and the means found by iteratively reweighted least squares; `w` returns
// the final weights.
Cost CauchyCost(const Eigen::MatrixXd& a, const Eigen::MatrixXd& m, double sigma,
                Eigen::MatrixXd* w) {
  w->setOnes(a.rows(), a.cols());
  Cost c;
  for (int iteration = 0; iteration < 4; ++iteration) {
    Eigen::MatrixXd ac = a, mc = m;
    CentreRows(*w, &ac);
    CentreRows(*w, &mc);
    c.reflectance = WeightedCost(a, m, *w).reflectance;
    const Eigen::ArrayXXd z2 = ((ac - c.reflectance * mc).array() / sigma).square();
    *w = (1.0 + z2).inverse().matrix();
    c.value = sigma * sigma * (1.0 + z2).log().sum();
  }
  return c;
}

// The robust scale of the least-squares residuals, pixels about their means.
double ResidualScale(Eigen::MatrixXd a, Eigen::MatrixXd m) {
  const Eigen::MatrixXd ones = Eigen::MatrixXd::Ones(a.rows(), a.cols());
  const double r = WeightedCost(a, m, ones).reflectance;
  CentreRows(ones, &a);
  CentreRows(ones, &m);
  const Eigen::MatrixXd res = a - r * m;
  std::vector<double> abs(res.data(), res.data() + res.size());
  for (double& x : abs) x = std::abs(x);
  std::nth_element(abs.begin(), abs.begin() + abs.size() / 2, abs.end());
  return std::max(1e-9, 1.4826 * abs[abs.size() / 2]);
}

}  // namespace

namespace {

// One search with the band of pixels around `guess`: the best parameters (pixel-scaled, about the
// guess), their cost and standard deviations; nullopt with `why` if it cannot be done.
struct Search {
  Eigen::Vector3d p = Eigen::Vector3d::Zero();
  Eigen::Vector3d std_px = Eigen::Vector3d::Zero();
  Eigen::Vector3d center_in_cam = Eigen::Vector3d::Zero();
  Cost best;
  double rms = 0;
  int pixels = 0, evaluations = 0;
};

std::optional<Search> SearchAround(const Camera& camera, const std::vector<cv::Mat>& frames,
                                   const Eigen::Vector3d& guess, double radius, const Plane& plane,
                                   const std::vector<OccludingSphere>& others,
                                   const MirrorReflectionOptions& options, double first_step,
                                   std::string* why) {
  Predictor pred(camera, frames, guess, radius, plane, others, options);
  Eigen::MatrixXd a, m;
  std::vector<char> valid;
  pred.Predict(Eigen::Vector3d::Zero(), &a, &m, &valid);
  pred.KeepPixels(valid);
  if (pred.pixel_count() < options.min_pixels) {
    *why = "only " + std::to_string(pred.pixel_count()) + " usable pixels around the mirror";
    return std::nullopt;
  }
  Search out;
  out.pixels = pred.pixel_count();
  Eigen::MatrixXd w;
  pred.Predict(Eigen::Vector3d::Zero(), &a, &m, nullptr);
  // The scale from the pixels wholly outside the rim: the frames' noise and the table's
  // extrapolation, whatever the guess.
  std::vector<int> outside;
  for (int i = 0; i < pred.pixel_count(); ++i) {
    if (pred.RimDistancePx(pred.pixels()[i].cast<double>()) > options.scale_outside_px)
      outside.push_back(i);
  }
  double sigma = options.cauchy_sigmas * ResidualScale(a, m);
  if (outside.size() >= 20) {
    Eigen::MatrixXd ao(outside.size(), a.cols()), mo(outside.size(), a.cols());
    for (size_t k = 0; k < outside.size(); ++k)
      ao.row(k) = a.row(outside[k]), mo.row(k) = m.row(outside[k]);
    sigma = options.cauchy_sigmas * ResidualScale(ao, mo);
  }
  const auto cost = [&](const Eigen::Vector3d& p) {
    ++out.evaluations;
    pred.Predict(p, &a, &m, nullptr);
    return CauchyCost(a, m, sigma, &w);
  };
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
      for (int axis = 0; axis < 3; ++axis) {
        for (double sign : {1.0, -1.0}) {
          Eigen::Vector3d q = p;
          q[axis] += sign * step;
          const Cost c = cost(q);
          if (c.value < best.value) best = c, p = q, moved = true;
        }
      }
      if (p.norm() > options.max_shift_px) {
        *why = "the reflection fit found no minimum within " +
               std::to_string(options.max_shift_px) + " px of the outline";
        return std::nullopt;
      }
    }
  }
  // A parabola per axis: the sub-step minimum and the curvature (the standard deviation).
  const double h = 2 * options.final_step_px;
  const double dof = std::max(1.0, static_cast<double>(a.size()) - 4 - pred.pixel_count());
  const double s2 = best.value / dof;
  Eigen::Vector3d shift = Eigen::Vector3d::Zero();
  for (int axis = 0; axis < 3; ++axis) {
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
  out.center_in_cam = pred.frame().Centre(p);
  out.rms = std::sqrt(best.value / std::max(1.0, w.sum()));
  return out;
}

}  // namespace

std::optional<MirrorReflectionFit> FitMirrorByReflection(const Camera& camera,
                                                         const std::vector<cv::Mat>& all_frames,
                                                         const Eigen::Vector3d& guess_center_in_cam,
                                                         double radius, const Plane& plane,
                                                         const std::vector<OccludingSphere>& others,
                                                         const MirrorReflectionOptions& options,
                                                         std::string* why) {
  std::string bad;
  if (!options.Check(&bad)) throw std::invalid_argument("FitMirrorByReflection: " + bad);
  for (const cv::Mat& f : all_frames) {
    if (f.type() != CV_32FC1 || f.size() != all_frames[0].size())
      throw std::invalid_argument("FitMirrorByReflection: frames must be CV_32FC1, one size");
  }
  std::vector<cv::Mat> frames;  // at most max_frames, evenly spread over the capture
  const size_t n = std::min(all_frames.size(), static_cast<size_t>(options.max_frames));
  for (size_t i = 0; i < n; ++i) frames.push_back(all_frames[i * all_frames.size() / n]);
  if (static_cast<int>(frames.size()) < options.min_frames) {
    *why = "too few frames for the reflection fit (" + std::to_string(frames.size()) + ")";
    return std::nullopt;
  }
  if (!(radius > 0) || !(guess_center_in_cam.z() > radius)) {
    *why = "the mirror's guess is not in front of the camera";
    return std::nullopt;
  }
  // The band is laid around the guess; a guess off by a fraction of a pixel leaves more pixels
  // on one side, so the search is run again around its result until it stays. A guess a pixel
  // off can settle in a false minimum, so the search starts from the guess and from points
  // around it (with fewer subsamples), and the lowest mean cost per pixel and frame wins.
  const auto settle = [&](Eigen::Vector3d centre, const MirrorReflectionOptions& o,
                          double first_step, MirrorReflectionFit* fit) -> bool {
    for (int round = 0; round < o.max_rounds; ++round) {
      const auto s =
          SearchAround(camera, frames, centre, radius, plane, others, o, first_step, why);
      if (!s) return false;
      fit->evaluations += s->evaluations;
      centre = s->center_in_cam;
      fit->center_in_cam = centre;
      fit->std_px = s->std_px;
      fit->reflectance = s->best.reflectance;
      fit->rms = s->rms;
      fit->pixels = s->pixels;
      fit->rounds += 1;
      fit->mean_cost = s->best.value / (s->pixels * static_cast<double>(frames.size()));
      if (s->p.head<2>().norm() < o.settled_px) break;
      first_step = std::max(2 * o.final_step_px, std::min(first_step, 2 * s->p.norm()));
    }
    return true;
  };
  const SphereFrame guess_frame(guess_center_in_cam, radius, camera.fx_px);
  std::vector<Eigen::Vector3d> starts = {Eigen::Vector3d::Zero()};
  if (options.start_spread_px > 0) {
    for (int axis = 0; axis < 2; ++axis) {
      for (double sign : {1.0, -1.0}) {
        Eigen::Vector3d p = Eigen::Vector3d::Zero();
        p[axis] = sign * options.start_spread_px;
        starts.push_back(p);
      }
    }
  }
  MirrorReflectionOptions coarse = options;
  coarse.subsamples = std::min(options.subsamples, options.coarse_subsamples);
  coarse.final_step_px = std::max(options.final_step_px, 0.04);
  MirrorReflectionFit best;
  best.mean_cost = std::numeric_limits<double>::infinity();
  int evaluations = 0;
  std::vector<Eigen::Vector3d> settled;
  for (const Eigen::Vector3d& start : starts) {
    MirrorReflectionFit f;
    if (!settle(guess_frame.Centre(start), coarse, coarse.first_step_px, &f)) continue;
    evaluations += f.evaluations;
    settled.push_back(f.center_in_cam);
    if (f.mean_cost < best.mean_cost) best = f;
  }
  if (!std::isfinite(best.mean_cost)) return std::nullopt;
  MirrorReflectionFit fit;
  if (!settle(best.center_in_cam, options, 4 * options.final_step_px, &fit)) return std::nullopt;
  fit.evaluations += evaluations;
  const Eigen::Vector3d centre = fit.center_in_cam;
  // The curvature's deviation assumes independent pixels; the spread of the starts that settled
  // in the same minimum measures what the band and the subsamples leave.
  const SphereFrame final_frame(centre, radius, camera.fx_px);
  Eigen::Vector3d spread2 = Eigen::Vector3d::Zero();
  int same = 0;
  for (const Eigen::Vector3d& c : settled) {
    const Eigen::Vector3d q = final_frame.Params(c);
    if (q.head<2>().norm() > options.same_minimum_px) continue;
    spread2 += q.cwiseAbs2();
    ++same;
  }
  if (same > 1) fit.std_px = fit.std_px.cwiseMax((spread2 / (same - 1)).cwiseSqrt());
  const Eigen::Vector2d moved =
      ProjectToPixel(camera, centre) - ProjectToPixel(camera, guess_center_in_cam);
  if (moved.norm() > options.max_shift_px) {
    *why = "the reflection fit found no minimum within " + std::to_string(options.max_shift_px) +
           " px of the outline";
    return std::nullopt;
  }
  fit.center_in_cam = centre;
  fit.shift_px = moved.norm();
  return fit;
}

}  // namespace pif
