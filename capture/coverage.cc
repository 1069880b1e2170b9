#include "capture/coverage.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <stdexcept>

namespace pif {
namespace {

constexpr double kDeg = M_PI / 180;
// A local maximum of the nearest angle has no larger one among the grid points this many grid
// spacings around it (the Fibonacci grid's nearest neighbours are ~1 spacing apart).
constexpr double kLocalMaxSpacings = 1.5;

double AngleDeg(double cos_angle) { return std::acos(std::clamp(cos_angle, -1.0, 1.0)) / kDeg; }

// N equal-area points of the hemisphere's zone above z_min: z uniform in (z_min, 1), azimuth by
// the golden angle.
std::vector<Eigen::Vector3d> FibonacciHemisphere(int n, double z_min) {
  const double golden_rad = M_PI * (3 - std::sqrt(5.0));
  std::vector<Eigen::Vector3d> grid(n);
  for (int i = 0; i < n; ++i) {
    const double z = 1 - (1 - z_min) * (i + 0.5) / n, r = std::sqrt(1 - z * z),
                 phi = i * golden_rad;
    grid[i] = Eigen::Vector3d(r * std::cos(phi), r * std::sin(phi), z);
  }
  return grid;
}

}  // namespace

bool CoverageOptions::Check(std::string* why) const {
  if (!(grid_points >= 10 && grid_points <= 1000000))
    return *why = "coverage.grid_points must be in [10, 1e6]", false;
  if (!(covered_within_deg > 0 && covered_within_deg <= 90))
    return *why = "coverage.covered_within_deg must be in (0, 90]", false;
  if (!(min_elevation_deg >= 0 && min_elevation_deg < 60))
    return *why = "coverage.min_elevation_deg must be in [0, 60)", false;
  return true;
}

HemisphereCoverage::HemisphereCoverage(const CoverageOptions& options) : options_(options) {
  std::string why;
  if (!options.Check(&why)) throw std::invalid_argument(why);
  grid_ = FibonacciHemisphere(options.grid_points, std::sin(options.min_elevation_deg * kDeg));
  nearest_cos_.assign(grid_.size(), -1.0);
}

void HemisphereCoverage::Add(const Eigen::Vector3d& dir) {
  const double norm = dir.norm();
  if (!std::isfinite(norm) || norm < 1e-12)
    throw std::invalid_argument("HemisphereCoverage::Add: zero-length or non-finite direction");
  const Eigen::Vector3d d = dir / norm;
  for (size_t i = 0; i < grid_.size(); ++i)
    nearest_cos_[i] = std::max(nearest_cos_[i], grid_[i].dot(d));
  samples_.push_back(d);
}

double HemisphereCoverage::nearest_deg(int i) const { return AngleDeg(nearest_cos_.at(i)); }

double HemisphereCoverage::max_gap_deg() const {
  if (samples_.empty()) return 180;
  return AngleDeg(*std::min_element(nearest_cos_.begin(), nearest_cos_.end()));
}

Eigen::Vector3d HemisphereCoverage::largest_gap_dir() const {
  if (samples_.empty()) return Eigen::Vector3d::UnitZ();
  return grid_[std::min_element(nearest_cos_.begin(), nearest_cos_.end()) - nearest_cos_.begin()];
}

Eigen::Vector3d HemisphereCoverage::NearestLargeGapDir(const Eigen::Vector3d& from,
                                                       double fraction) const {
  if (samples_.empty()) return largest_gap_dir();
  // nearest_cos is the cosine of the gap: a larger gap has a smaller cosine.
  const double max_cos = std::cos(fraction * max_gap_deg() * kDeg);
  const Eigen::Vector3d f = from.normalized();
  int best = -1;
  for (size_t i = 0; i < grid_.size(); ++i)
    if (nearest_cos_[i] <= max_cos && (best < 0 || grid_[i].dot(f) > grid_[best].dot(f)))
      best = static_cast<int>(i);
  return best < 0 ? largest_gap_dir() : grid_[best];
}

double HemisphereCoverage::covered_sr() const {
  const double min_cos = std::cos(options_.covered_within_deg * kDeg);
  const auto covered = std::count_if(nearest_cos_.begin(), nearest_cos_.end(),
                                     [&](double c) { return c >= min_cos; });
  return zone_sr() * double(covered) / double(grid_.size());
}

double HemisphereCoverage::zone_sr() const {
  return 2 * M_PI * (1 - std::sin(options_.min_elevation_deg * kDeg));
}

double HemisphereCoverage::grid_spacing_deg() const {
  return std::sqrt(zone_sr() / double(grid_.size())) / kDeg;
}

std::vector<CoverageGap> HemisphereCoverage::Gaps(int k, double min_deg) const {
  if (k <= 0) return {};
  if (samples_.empty()) return {{Eigen::Vector3d::UnitZ(), 180.0}};
  std::vector<int> order(grid_.size());
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(),
            [&](int a, int b) { return nearest_cos_[a] < nearest_cos_[b]; });
  const double near_cos = std::cos(kLocalMaxSpacings * grid_spacing_deg() * kDeg);
  auto is_local_max = [&](int i) {
    for (size_t j = 0; j < grid_.size(); ++j)
      if (grid_[j].dot(grid_[i]) > near_cos && nearest_cos_[j] < nearest_cos_[i]) return false;
    return true;
  };
  std::vector<CoverageGap> gaps;
  for (int i : order) {
    const double radius_deg = AngleDeg(nearest_cos_[i]);
    if (int(gaps.size()) >= k || radius_deg < min_deg) break;
    const bool inside = std::any_of(gaps.begin(), gaps.end(), [&](const CoverageGap& g) {
      return AngleDeg(g.dir.dot(grid_[i])) < g.radius_deg;
    });
    if (!inside && is_local_max(i)) gaps.push_back({grid_[i], radius_deg});
  }
  return gaps;
}

double BruteForceMaxGapDeg(const std::vector<Eigen::Vector3d>& samples, double step_deg) {
  if (samples.empty()) return 180;
  const int rows = int(std::ceil(90 / step_deg)), cols = int(std::ceil(360 / step_deg));
  double worst_deg = 0;
  for (int r = 0; r <= rows; ++r) {
    const double theta = std::min(90.0, r * step_deg) * kDeg;
    for (int c = 0; c < (r == 0 ? 1 : cols); ++c) {
      const double phi = c * step_deg * kDeg;
      const Eigen::Vector3d p(std::sin(theta) * std::cos(phi), std::sin(theta) * std::sin(phi),
                              std::cos(theta));
      double nearest_cos = -1;
      for (const Eigen::Vector3d& s : samples)
        nearest_cos = std::max(nearest_cos, p.dot(s.normalized()));
      worst_deg = std::max(worst_deg, AngleDeg(nearest_cos));
    }
  }
  return worst_deg;
}

Eigen::Vector2d HemisphereToDisk(const Eigen::Vector3d& dir) {
  const Eigen::Vector3d d = dir.normalized();
  return Eigen::Vector2d(d.x(), d.y()) / std::sqrt(1 + d.z());
}

Eigen::Vector3d DiskToHemisphere(const Eigen::Vector2d& p) {
  const double rho2 = p.squaredNorm(), s = std::sqrt(std::max(0.0, 2 - rho2));
  return Eigen::Vector3d(p.x() * s, p.y() * s, 1 - rho2);
}

CoveragePlotInput PlotInputOf(const HemisphereCoverage& coverage, int gaps) {
  CoveragePlotInput in;
  in.dirs = coverage.samples();
  in.max_gap_deg = coverage.max_gap_deg();
  in.covered_sr = coverage.covered_sr();
  in.covered_within_deg = coverage.options().covered_within_deg;
  in.zone_sr = coverage.zone_sr();
  in.min_elevation_deg = coverage.options().min_elevation_deg;
  in.gaps = coverage.Gaps(gaps, in.covered_within_deg);
  return in;
}

Eigen::Vector2d AzimuthElevationDeg(const Eigen::Vector3d& d) {
  const double az = std::atan2(d.y(), d.x()) * 180 / M_PI;
  const double el = std::asin(std::clamp(d.normalized().z(), -1.0, 1.0)) * 180 / M_PI;
  return {az < 0 ? az + 360 : az, el};
}

}  // namespace pif
