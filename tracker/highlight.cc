#include "tracker/highlight.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>

#include "tracker/highlight_core.h"

namespace pif {
namespace {

constexpr double kMadToSigma = 1.4826;  // MAD of a normal variate times this is its sigma
constexpr int kMinContourBlobPx = 12;   // smaller unclipped blobs keep no contour (too few points)
constexpr double kGlowFraction = 0.1;   // a blob's glow: down to this fraction of its contrast

// Median of every second disc pixel (a quarter of the disc: enough samples), and the noise sigma
// from the MAD of horizontal neighbour differences (blind to smooth shading across the disc).
void DiscStats(const GreyRoi& roi, const std::vector<uint8_t>& allowed, double* median,
               double* sigma) {
  std::vector<float> s, diff;
  s.reserve(roi.v.size() / 4 + 1);
  diff.reserve(roi.v.size() / 4 + 1);
  for (int y = 0; y < roi.height; y += 2) {
    for (int x = (y / 2) & 1; x + 1 < roi.width; x += 2) {
      const size_t i = static_cast<size_t>(y) * roi.width + x;
      if (!allowed[i]) continue;
      s.push_back(roi.v[i]);
      if (allowed[i + 1]) diff.push_back(std::abs(roi.v[i + 1] - roi.v[i]));
    }
  }
  *median = *sigma = 0;
  if (s.empty()) return;
  auto mid = s.begin() + s.size() / 2;
  std::nth_element(s.begin(), mid, s.end());
  *median = *mid;
  if (diff.empty()) return;
  auto dmid = diff.begin() + diff.size() / 2;
  std::nth_element(diff.begin(), dmid, diff.end());
  *sigma = kMadToSigma * *dmid / std::sqrt(2.0);
}

// Appends to `pixels` the 4-connected pixels from `seed` at or above `level`, up to `limit` of
// them.
void GlowPixels(const GreyRoi& roi, const Eigen::Vector2i& seed, double level, int limit,
                std::vector<int>* pixels) {
  const int w = roi.width, h = roi.height;
  std::vector<uint8_t> seen(roi.v.size(), 0);
  std::vector<int> stack = {seed.y() * w + seed.x()};
  seen[stack[0]] = 1;
  int count = 0;
  while (!stack.empty() && count < limit) {
    const int i = stack.back();
    stack.pop_back();
    pixels->push_back(i);
    ++count;
    const int x = i % w, y = i / w;
    const int nx[4] = {x - 1, x + 1, x, x}, ny[4] = {y, y, y - 1, y + 1};
    for (int k = 0; k < 4; ++k) {
      if (nx[k] < 0 || ny[k] < 0 || nx[k] >= w || ny[k] >= h) continue;
      const int j = ny[k] * w + nx[k];
      if (seen[j] || roi.v[j] < level) continue;
      seen[j] = 1;
      stack.push_back(j);
    }
  }
}

// The weighted centroid of the blob, with its second moments' elongation.
Eigen::Vector2d Centroid(const GreyRoi& roi, const std::vector<int>& blob, double bg,
                         double* elongation) {
  double w_sum = 0;
  Eigen::Vector2d m = Eigen::Vector2d::Zero();
  for (int i : blob) {
    const double w = std::max(0.0, roi.v[i] - bg);
    m += w * Eigen::Vector2d(i % roi.width, i / roi.width);
    w_sum += w;
  }
  m /= w_sum;
  Eigen::Matrix2d c = Eigen::Matrix2d::Zero();
  for (int i : blob) {
    const double w = std::max(0.0, roi.v[i] - bg);
    const Eigen::Vector2d d = Eigen::Vector2d(i % roi.width, i / roi.width) - m;
    c += w * d * d.transpose();
  }
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> eig(c / w_sum +
                                                           1.0 / 12 * Eigen::Matrix2d::Identity());
  *elongation = std::sqrt(eig.eigenvalues()(1) / eig.eigenvalues()(0));
  return m + Eigen::Vector2d(roi.x0, roi.y0);
}

// Weighted least squares of ln(v - bg) = quadratic in (x, y) on a 5x5 window around `peak`; the
// vertex is the Gaussian's centre (Caruana's method with weights (v - bg)^2).
bool GaussianFit(const GreyRoi& roi, const Eigen::Vector2i& peak, double bg, double contrast,
                 Eigen::Vector2d* center) {
  Eigen::Matrix<double, 6, 6> ata = Eigen::Matrix<double, 6, 6>::Zero();
  Eigen::Matrix<double, 6, 1> atb = Eigen::Matrix<double, 6, 1>::Zero();
  int n = 0;
  for (int dy = -2; dy <= 2; ++dy) {
    for (int dx = -2; dx <= 2; ++dx) {
      const int x = peak.x() + dx, y = peak.y() + dy;
      if (x < 0 || y < 0 || x >= roi.width || y >= roi.height) continue;
      const size_t i = static_cast<size_t>(y) * roi.width + x;
      if (roi.is_room(i)) continue;
      const double a = roi.v[i] - bg;
      if (a < 0.1 * contrast) continue;
      Eigen::Matrix<double, 6, 1> row;
      row << 1, dx, dy, dx * dx, dy * dy, dx * dy;
      const double w = a * a;
      ata += w * row * row.transpose();
      atb += w * row * std::log(a);
      ++n;
    }
  }
  if (n < 6) return false;
  const Eigen::Matrix<double, 6, 1> p = ata.ldlt().solve(atb);
  Eigen::Matrix2d h;
  h << 2 * p(3), p(5), p(5), 2 * p(4);
  if (!(h(0, 0) < 0 && h.determinant() > 0)) return false;
  const Eigen::Vector2d off = h.ldlt().solve(-Eigen::Vector2d(p(1), p(2)));
  if (!(off.norm() < 1.5)) return false;
  *center = (peak.cast<double>() + off) + Eigen::Vector2d(roi.x0, roi.y0);
  return true;
}

// Sub-pixel crossings of `level` between 4-neighbours inside the box [x0, x1] x [y0, y1]; none
// between pixels of which one is the room's reflection (that edge is the room's, not the blob's).
std::vector<Eigen::Vector2d> LevelCrossings(const GreyRoi& roi, double level, int x0, int y0,
                                            int x1, int y1) {
  std::vector<Eigen::Vector2d> pts;
  auto idx = [&](int x, int y) { return static_cast<size_t>(y) * roi.width + x; };
  for (int y = y0; y <= y1; ++y) {
    for (int x = x0; x <= x1; ++x) {
      const double a = roi.v[idx(x, y)];
      if (roi.is_room(idx(x, y))) continue;
      if (x < x1 && !roi.is_room(idx(x + 1, y))) {
        const double b = roi.v[idx(x + 1, y)];
        if ((a >= level) != (b >= level)) pts.emplace_back(x + (level - a) / (b - a), y);
      }
      if (y < y1 && !roi.is_room(idx(x, y + 1))) {
        const double b = roi.v[idx(x, y + 1)];
        if ((a >= level) != (b >= level)) pts.emplace_back(x, y + (level - a) / (b - a));
      }
    }
  }
  return pts;
}

// The centre of a conic A x^2 + B xy + C y^2 + D x + E y = 1 fitted to the points (centred), or of
// a circle when there are too few points for an ellipse; `rms_px` the points' RMS (Sampson)
// distance from it.
bool ContourCenter(const std::vector<Eigen::Vector2d>& pts, Eigen::Vector2d* center,
                   double* rms_px) {
  if (pts.size() < 4) return false;
  Eigen::Vector2d mean = Eigen::Vector2d::Zero();
  for (const auto& p : pts) mean += p;
  mean /= static_cast<double>(pts.size());
  if (pts.size() >= 10) {
    Eigen::MatrixXd a(pts.size(), 5);
    for (size_t i = 0; i < pts.size(); ++i) {
      const Eigen::Vector2d d = pts[i] - mean;
      a.row(i) << d.x() * d.x(), d.x() * d.y(), d.y() * d.y(), d.x(), d.y();
    }
    const Eigen::VectorXd q = a.colPivHouseholderQr().solve(Eigen::VectorXd::Ones(pts.size()));
    Eigen::Matrix2d m;
    m << 2 * q(0), q(1), q(1), 2 * q(2);
    if (m.determinant() > 0 && q(0) > 0) {
      *center = mean + m.ldlt().solve(-Eigen::Vector2d(q(3), q(4)));
      double sq = 0;
      for (const auto& p : pts) {
        const Eigen::Vector2d d = p - mean;
        const double value = q(0) * d.x() * d.x() + q(1) * d.x() * d.y() + q(2) * d.y() * d.y() +
                             q(3) * d.x() + q(4) * d.y() - 1;
        const Eigen::Vector2d grad(2 * q(0) * d.x() + q(1) * d.y() + q(3),
                                   q(1) * d.x() + 2 * q(2) * d.y() + q(4));
        sq += value * value / std::max(grad.squaredNorm(), 1e-12);
      }
      *rms_px = std::sqrt(sq / static_cast<double>(pts.size()));
      return true;
    }
  }
  // Kasa circle: x^2 + y^2 + D x + E y + F = 0.
  Eigen::MatrixXd a(pts.size(), 3);
  Eigen::VectorXd b(pts.size());
  for (size_t i = 0; i < pts.size(); ++i) {
    const Eigen::Vector2d d = pts[i] - mean;
    a.row(i) << d.x(), d.y(), 1;
    b(i) = -d.squaredNorm();
  }
  const Eigen::Vector3d q = a.colPivHouseholderQr().solve(b);
  const Eigen::Vector2d off = -0.5 * Eigen::Vector2d(q(0), q(1));
  *center = mean + off;
  const double r = std::sqrt(std::max(0.0, off.squaredNorm() - q(2)));
  double sq = 0;
  for (const auto& p : pts) sq += std::pow((p - *center).norm() - r, 2);
  *rms_px = std::sqrt(sq / static_cast<double>(pts.size()));
  return true;
}

// The clipped pixels of `blob` as a mask of its box [x0, x1] x [y0, y1]; the deep-core centre
// (full-image pixels), the core's inscribed radius and its deep inside's elongation.
bool ClippedCoreCenter(const GreyRoi& roi, const std::vector<int>& blob, double clip_level, int x0,
                       int y0, int x1, int y1, Eigen::Vector2d* center, double* depth_px,
                       double* elongation) {
  const int bw = x1 - x0 + 1, bh = y1 - y0 + 1;
  std::vector<uint8_t> core(static_cast<size_t>(bw) * bh, 0);
  for (int i : blob) {
    if (roi.v[i] < clip_level) continue;
    core[static_cast<size_t>(i / roi.width - y0) * bw + (i % roi.width - x0)] = 1;
  }
  if (!DeepCoreCenter(core, bw, bh, center, depth_px, elongation)) return false;
  *center += Eigen::Vector2d(roi.x0 + x0, roi.y0 + y0);
  return true;
}

// Of the edges between blob pixels (`in`) and the rest, the share whose other side is the
// room's reflection: how much of the blob's outline the room hides.
double RoomEdgeFraction(const GreyRoi& roi, const std::vector<uint8_t>& in) {
  if (roi.room.empty()) return 0;
  const int w = roi.width, h = roi.height;
  int edges = 0, hidden = 0;
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      if (!in[y * w + x]) continue;
      const int nx[4] = {x - 1, x + 1, x, x}, ny[4] = {y, y, y - 1, y + 1};
      for (int k = 0; k < 4; ++k) {
        if (nx[k] < 0 || ny[k] < 0 || nx[k] >= w || ny[k] >= h) continue;
        const int j = ny[k] * w + nx[k];
        if (in[j]) continue;
        ++edges;
        hidden += roi.room[j] != 0;
      }
    }
  return edges ? static_cast<double>(hidden) / edges : 0.0;
}

}  // namespace

bool HighlightOptions::Check(std::string* why) const {
  if (!(max_rim_rms_px > 0)) return *why = "max_rim_rms_px must be > 0", false;
  if (!(clip_level > 0 && clip_level <= 1)) return *why = "clip_level must be in (0, 1]", false;
  if (!(min_contrast > 0)) return *why = "min_contrast must be > 0", false;
  if (!(min_snr > 0)) return *why = "min_snr must be > 0", false;
  if (max_blob_px < 1) return *why = "max_blob_px must be >= 1", false;
  if (!(max_blob_disc_fraction >= 0 && max_blob_disc_fraction < 1))
    return *why = "max_blob_disc_fraction must be in [0, 1)", false;
  if (!(core_depth_px > 0)) return *why = "core_depth_px must be > 0", false;
  if (max_candidates < 1) return *why = "max_candidates must be >= 1", false;
  if (!(disc_margin > 0 && disc_margin <= 1)) return *why = "disc_margin must be in (0, 1]", false;
  return true;
}

const char* HighlightStatusName(HighlightStatus s) {
  switch (s) {
    case HighlightStatus::kFound:
      return "found";
    case HighlightStatus::kNoHighlight:
      return "no_highlight";
    case HighlightStatus::kBlobTooLarge:
      return "blob_too_large";
    case HighlightStatus::kOutOfImage:
      return "out_of_image";
    case HighlightStatus::kSaturated:
      return "saturated";
  }
  return "?";
}

bool MeasureBlob(const GreyRoi& roi, const Eigen::Vector2i& seed, double bg,
                 const HighlightOptions& options, const std::vector<uint8_t>* allowed,
                 HighlightCandidate* out, std::vector<int>* blob) {
  const int w = roi.width, h = roi.height;
  auto idx = [w](int x, int y) { return y * w + x; };
  const double peak = roi.v[idx(seed.x(), seed.y())];
  const double level = bg + 0.5 * (peak - bg);
  // 4-connected flood fill above the half level.
  std::vector<uint8_t> seen(roi.v.size(), 0);
  blob->clear();
  std::vector<int> stack = {idx(seed.x(), seed.y())};
  seen[stack[0]] = 1;
  int x_lo = seed.x(), x_hi = seed.x(), y_lo = seed.y(), y_hi = seed.y();
  double blob_peak = peak;
  while (!stack.empty() && static_cast<int>(blob->size()) <= options.max_blob_px) {
    const int i = stack.back();
    stack.pop_back();
    blob->push_back(i);
    const int x = i % w, y = i / w;
    x_lo = std::min(x_lo, x), x_hi = std::max(x_hi, x), y_lo = std::min(y_lo, y),
    y_hi = std::max(y_hi, y);
    blob_peak = std::max<double>(blob_peak, roi.v[i]);
    const int nx[4] = {x - 1, x + 1, x, x}, ny[4] = {y, y, y - 1, y + 1};
    for (int k = 0; k < 4; ++k) {
      if (nx[k] < 0 || ny[k] < 0 || nx[k] >= w || ny[k] >= h) continue;
      const int j = idx(nx[k], ny[k]);
      if (seen[j] || roi.v[j] < level || (allowed && !(*allowed)[j]) || roi.is_room(j)) continue;
      seen[j] = 1;
      stack.push_back(j);
    }
  }
  if (blob->empty()) return false;
  out->peak = blob_peak;
  out->contrast = blob_peak - bg;
  out->blob_px = static_cast<int>(blob->size());
  out->clipped_px = 0;
  out->flux = 0;
  for (int i : *blob) {
    out->clipped_px += roi.v[i] >= options.clip_level;
    out->flux += roi.v[i] - bg;
  }
  out->touches_border = x_lo == 0 || y_lo == 0 || x_hi == w - 1 || y_hi == h - 1;
  out->room_edge_fraction = RoomEdgeFraction(roi, seen);
  out->center_px = Centroid(roi, *blob, bg, &out->elongation);
  out->fitted = false;
  if (options.method == HighlightMethod::kCentroid) return true;
  Eigen::Vector2d c;
  const int x0 = std::max(0, x_lo - 2), x1 = std::min(w - 1, x_hi + 2);
  const int y0 = std::max(0, y_lo - 2), y1 = std::min(h - 1, y_hi + 2);
  out->contour_px.clear();
  if (out->clipped_px == 0) {
    if (GaussianFit(roi, seed, bg, out->contrast, &c)) out->center_px = c, out->fitted = true;
    // The half-maximum contour, for the tracker's fit on the sphere (a blob this size has one).
    if (out->blob_px >= kMinContourBlobPx) {
      out->contour_px = LevelCrossings(roi, level, x0, y0, x1, y1);
      for (Eigen::Vector2d& p : out->contour_px) p += Eigen::Vector2d(roi.x0, roi.y0);
    }
    return true;
  }
  // Clipped core: the half level between the background and the clip level on the unclipped
  // rim, an ellipse around the core; unless the core is large and that contour is no ellipse
  // (lens streaks, stars, bloom reach out of it): then the core's deep inside, where they have no
  // depth.
  const double rim_level = bg + 0.5 * (std::min(blob_peak, 1.0) - bg);
  std::vector<Eigen::Vector2d> pts = LevelCrossings(roi, rim_level, x0, y0, x1, y1);
  out->contour_px = pts;
  for (Eigen::Vector2d& p : out->contour_px) p += Eigen::Vector2d(roi.x0, roi.y0);
  double rim_rms = 0;
  bool rim_ok = ContourCenter(pts, &c, &rim_rms);
  c += Eigen::Vector2d(roi.x0, roi.y0);
  // Accept only a centre inside the blob's box (a bad conic can fly away).
  rim_ok = rim_ok && c.x() >= roi.x0 + x_lo - 0.5 && c.x() <= roi.x0 + x_hi + 0.5 &&
           c.y() >= roi.y0 + y_lo - 0.5 && c.y() <= roi.y0 + y_hi + 0.5;
  out->from_core = false;
  const bool rim_ellipse = rim_ok && rim_rms <= options.max_rim_rms_px;
  // A core as deep as core_depth_px holds every pixel nearer than that to its deepest one: more
  // than a disc of one pixel less in radius.
  const double r_in = std::max(0.0, options.core_depth_px - 1);
  const bool may_be_deep = out->clipped_px >= M_PI * r_in * r_in;
  if (rim_ellipse || !may_be_deep) {
    if (rim_ok) out->center_px = c, out->fitted = true;
    return true;
  }
  Eigen::Vector2d core_c;
  double depth = 0, core_elongation = 1;
  if (ClippedCoreCenter(roi, *blob, options.clip_level, x_lo, y_lo, x_hi, y_hi, &core_c, &depth,
                        &core_elongation) &&
      depth >= options.core_depth_px) {
    out->center_px = core_c;
    out->elongation = core_elongation;  // the streaks are no motion
    out->fitted = out->from_core = true;
    out->contour_px.clear();  // the rim is no cap's outline
    return true;
  }
  if (rim_ok) out->center_px = c, out->fitted = true;
  return true;
}

HighlightDetection DetectHighlight(const GreyRoi& roi, const Eigen::Vector2d& disc_center_px,
                                   double disc_radius_px, const HighlightOptions& options) {
  HighlightDetection d;
  if (roi.width < 3 || roi.height < 3) {
    d.status = HighlightStatus::kOutOfImage;
    return d;
  }
  const int w = roi.width, h = roi.height;
  const double r2 = std::pow(options.disc_margin * disc_radius_px, 2);
  std::vector<uint8_t> allowed(roi.v.size(), 0);
  int n_allowed = 0;
  for (int y = 0; y < h; ++y) {
    const double dy = roi.y0 + y - disc_center_px.y();
    for (int x = 0; x < w; ++x) {
      const double dx = roi.x0 + x - disc_center_px.x();
      const size_t i = static_cast<size_t>(y) * w + x;
      if (dx * dx + dy * dy <= r2 && !roi.is_room(i)) allowed[i] = 1, ++n_allowed;
    }
  }
  if (n_allowed < 9) {
    d.status = HighlightStatus::kOutOfImage;
    return d;
  }
  DiscStats(roi, allowed, &d.background, &d.noise);
  for (size_t i = 0; i < roi.v.size(); ++i)
    if (allowed[i]) d.peak = std::max<double>(d.peak, roi.v[i]);
  if (d.background >= options.clip_level) {
    d.status = HighlightStatus::kSaturated;
    return d;
  }
  HighlightOptions o = options;  // the blob limit grows with a large disc
  o.max_blob_px = std::max(
      options.max_blob_px,
      static_cast<int>(options.max_blob_disc_fraction * M_PI * disc_radius_px * disc_radius_px));
  const double need = std::max(options.min_contrast, options.min_snr * d.noise);
  std::vector<int> blob;
  for (int k = 0; k < options.max_candidates; ++k) {
    // The brightest 3x3 mean among the allowed pixels (robust to single noisy pixels).
    double best = -1;
    Eigen::Vector2i seed(-1, -1);
    for (int y = 1; y + 1 < h; ++y) {
      for (int x = 1; x + 1 < w; ++x) {
        const size_t i = static_cast<size_t>(y) * w + x;
        if (!allowed[i] || roi.v[i] <= best) continue;
        double s = 0;
        if (roi.room.empty()) {
          const float* r0 = &roi.v[i - w - 1];
          const float* r1 = &roi.v[i - 1];
          const float* r2p = &roi.v[i + w - 1];
          s = (r0[0] + r0[1] + r0[2] + r1[0] + r1[1] + r1[2] + r2p[0] + r2p[1] + r2p[2]) / 9.0;
        } else {
          for (int dy = -1; dy <= 1; ++dy)  // the room's pixels count as the background
            for (int dx = -1; dx <= 1; ++dx) {
              const size_t j = static_cast<size_t>(static_cast<int64_t>(i) + dy * w + dx);
              s += roi.is_room(j) ? d.background : roi.v[j];
            }
          s /= 9.0;
        }
        if (s > best) best = s, seed = {x, y};
      }
    }
    if (seed.x() < 0) break;
    // The brightest pixel of that 3x3 neighbourhood seeds the blob.
    Eigen::Vector2i s = seed;
    for (int dy = -1; dy <= 1; ++dy)
      for (int dx = -1; dx <= 1; ++dx)
        if (!roi.is_room((seed.y() + dy) * w + seed.x() + dx) &&
            roi.v[(seed.y() + dy) * w + seed.x() + dx] > roi.v[s.y() * w + s.x()])
          s = {seed.x() + dx, seed.y() + dy};
    if (roi.v[s.y() * w + s.x()] - d.background < need) break;
    HighlightCandidate c;
    if (!MeasureBlob(roi, s, d.background, o, &allowed, &c, &blob)) break;
    c.snr = d.noise > 0 ? c.contrast / d.noise : 1e9;
    // Mask the blob, its glow down to a tenth of its contrast and 2 pixels around both for the
    // next candidate (else the lobe's tail would give ghost candidates beside it).
    GlowPixels(roi, s, d.background + kGlowFraction * (c.peak - d.background), 4 * o.max_blob_px,
               &blob);
    for (int i : blob) {
      const int bx = i % w, by = i / w;
      for (int dy = -2; dy <= 2; ++dy)
        for (int dx = -2; dx <= 2; ++dx) {
          const int x = bx + dx, y = by + dy;
          if (x >= 0 && y >= 0 && x < w && y < h) allowed[static_cast<size_t>(y) * w + x] = 0;
        }
    }
    if (c.blob_px > o.max_blob_px) {
      if (k > 0) continue;
      d.status = HighlightStatus::kBlobTooLarge;  // the brightest thing is no point highlight
      return d;
    }
    d.candidates.push_back(c);
  }
  // Clipped candidates all peak at the clip level: the larger clipped core first.
  std::stable_sort(d.candidates.begin(), d.candidates.end(),
                   [&](const HighlightCandidate& a, const HighlightCandidate& b) {
                     return a.clipped_px > b.clipped_px;
                   });
  if (!d.candidates.empty()) d.status = HighlightStatus::kFound;
  return d;
}

}  // namespace pif
