#include "calibration/spheres/robust_outline.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <map>

#include "pif/util/random.h"

namespace pif {
namespace {

struct Circle {
  Eigen::Vector2d c = Eigen::Vector2d::Zero();
  double r = 0;
};

// The circle through three points; nullopt when they are (nearly) collinear.
std::optional<Circle> Circumcircle(const Eigen::Vector2d& a, const Eigen::Vector2d& b,
                                   const Eigen::Vector2d& c) {
  const Eigen::Vector2d ab = b - a, ac = c - a;
  const double d = 2 * (ab.x() * ac.y() - ab.y() * ac.x());
  if (std::abs(d) < 1e-9) return std::nullopt;
  const Eigen::Vector2d u((ac.y() * ab.squaredNorm() - ab.y() * ac.squaredNorm()) / d,
                          (ab.x() * ac.squaredNorm() - ac.x() * ab.squaredNorm()) / d);
  return Circle{a + u, u.norm()};
}

// Per line, the candidate nearest to `dist(p)` = 0 within `tol` (index into the line's list).
template <typename Dist>
std::vector<Eigen::Vector2d> Nearest(const std::vector<std::vector<EdgeCandidate>>& by_line,
                                     double tol, Dist dist) {
  std::vector<Eigen::Vector2d> out;
  for (const auto& line : by_line) {
    const EdgeCandidate* best = nullptr;
    double best_d = tol;
    for (const EdgeCandidate& c : line) {
      const double d = std::abs(dist(c.point_px));
      if (d <= best_d) best_d = d, best = &c;
    }
    if (best) out.push_back(best->point_px);
  }
  return out;
}

}  // namespace

std::optional<RobustOutlineResult> RobustOutline(const std::vector<EdgeCandidate>& candidates,
                                                 const Ellipse& guess,
                                                 const RobustOutlineOptions& options) {
  std::map<int, std::vector<EdgeCandidate>> grouped;
  for (const EdgeCandidate& c : candidates) grouped[c.line].push_back(c);
  std::vector<std::vector<EdgeCandidate>> by_line;
  for (auto& [line, list] : grouped) by_line.push_back(std::move(list));
  const int lines = static_cast<int>(by_line.size());
  if (lines < 5) return std::nullopt;
  const double guess_r = 0.5 * (guess.semi_major_px + guess.semi_minor_px);
  auto support = [&](const Circle& h) {
    int n = 0;
    for (const auto& line : by_line) {
      for (const EdgeCandidate& c : line) {
        if (std::abs((c.point_px - h.c).norm() - h.r) <= options.inlier_px) {
          ++n;
          break;
        }
      }
    }
    return n;
  };
  Rng rng(options.seed);
  auto pick = [&](int line) {
    const auto& l = by_line[line];
    return l[std::min<size_t>(l.size() - 1, static_cast<size_t>(rng.Uniform() * l.size()))];
  };
  std::vector<std::pair<int, Circle>> hypotheses;
  int best = 0;
  for (int it = 0; it < options.iterations; ++it) {
    // Three random lines at least an eighth of the lines apart keep the circle well conditioned.
    auto draw = [&] { return std::min(lines - 1, static_cast<int>(rng.Uniform() * lines)); };
    const int a = draw(), b = draw(), c = draw();
    auto apart = [&](int i, int j) {
      const int d = std::abs(i - j);
      return std::min(d, lines - d) >= lines / 8;
    };
    if (!apart(a, b) || !apart(b, c) || !apart(a, c)) continue;
    const auto h = Circumcircle(pick(a).point_px, pick(b).point_px, pick(c).point_px);
    if (!h || h->r < options.min_radius_rel * guess_r || h->r > options.max_radius_rel * guess_r ||
        (h->c - guess.center_px).norm() > 0.5 * guess_r) {
      continue;
    }
    const int n = support(*h);
    hypotheses.emplace_back(n, *h);
    best = std::max(best, n);
  }
  if (best < 5) return std::nullopt;
  const Circle* chosen = nullptr;
  for (const auto& [n, h] : hypotheses) {
    if (n == best && !chosen) chosen = &h;
  }
  if (options.prefer_outer_support > 0) {
    for (const auto& [n, h] : hypotheses) {
      if (n >= options.prefer_outer_support * best && h.r > chosen->r) chosen = &h;
    }
  }
  const Circle circle = *chosen;
  std::vector<Eigen::Vector2d> pts = Nearest(
      by_line, options.inlier_px, [&](const auto& p) { return (p - circle.c).norm() - circle.r; });
  std::optional<Ellipse> e = FitEllipseDirect(pts);
  if (!e) return std::nullopt;
  pts = Nearest(by_line, options.inlier_px,
                [&](const auto& p) { return EllipseSampsonDistance(*e, p); });
  e = FitEllipseDirect(pts);
  if (!e) return std::nullopt;
  RobustOutlineResult out;
  out.outline_px = *e;
  out.points_px = std::move(pts);
  out.support = static_cast<int>(out.points_px.size());
  return out;
}

}  // namespace pif
