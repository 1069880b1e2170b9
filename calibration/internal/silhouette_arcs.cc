#include "calibration/internal/silhouette_arcs.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "calibration/internal/sphere_residuals.h"
#include "pif/util/median.h"

namespace pif {

bool ArcTrimOptions::Check(std::string* why) const {
  if (sectors < 8) return *why = "sphere.arc_trim.sectors must be >= 8", false;
  if (!(outlier_px > 0)) return *why = "sphere.arc_trim.outlier_px must be > 0", false;
  if (!(max_dropped_fraction >= 0 && max_dropped_fraction < 1)) {
    return *why = "sphere.arc_trim.max_dropped_fraction must be in [0, 1)", false;
  }
  if (min_arc_sectors < 1) return *why = "sphere.arc_trim.min_arc_sectors must be >= 1", false;
  if (!(min_ratio > 1)) return *why = "sphere.arc_trim.min_ratio must be > 1", false;
  return true;
}

std::vector<double> SilhouetteResiduals(const Camera& camera, const SphereState& sphere,
                                        const std::vector<Eigen::Vector2d>& edges_px) {
  std::vector<double> out;
  out.reserve(edges_px.size());
  for (const Eigen::Vector2d& p : edges_px) {
    double r = 0;
    SilhouetteResidual(PixelToRay(camera, p).dir_in_cam, camera.fx_px)(sphere.center_in_cam.data(),
                                                                       &sphere.radius, &r);
    out.push_back(r);
  }
  return out;
}

namespace {

// The sector (0..n-1) of a point about `center_px`.
int SectorOf(const Eigen::Vector2d& p, const Eigen::Vector2d& center_px, int n) {
  const double a = std::atan2(p.y() - center_px.y(), p.x() - center_px.x());
  return std::clamp(static_cast<int>((a + std::numbers::pi) / (2 * std::numbers::pi) * n), 0,
                    n - 1);
}

}  // namespace

bool ArcDisagrees(const Camera& camera, const SphereState& sphere, const Eigen::Vector2d& center_px,
                  const ArcTrimOptions& options, const std::vector<Eigen::Vector2d>& edges_px) {
  const int n = options.sectors;
  const std::vector<double> residual = SilhouetteResiduals(camera, sphere, edges_px);
  std::vector<std::vector<double>> by_sector(n);
  for (size_t i = 0; i < edges_px.size(); ++i) {
    by_sector[SectorOf(edges_px[i], center_px, n)].push_back(residual[i]);
  }
  for (const auto& r : by_sector) {
    if (r.size() >= 3 && std::abs(Median(r)) > options.outlier_px) return true;
  }
  return false;
}

namespace {

// How well one sphere fits `kept` when refined alone (the plane held if its radius is unknown):
// the median |residual| of `kept` and the median signed residual of `left_out`.
std::pair<double, double> FitWithout(const Camera& camera, const SphereState& start,
                                     const Plane& plane, const SphereRefineOptions& refine,
                                     const std::vector<Eigen::Vector2d>& kept,
                                     const std::vector<Eigen::Vector2d>& left_out) {
  SphereRefineOptions one = refine;
  one.compute_covariance = false;
  // The plane only when it alone fixes the size: a plane still leaning on this sphere's wrong
  // arc would make the other arcs disagree.
  one.plane_mode = !start.radius_known && refine.plane_mode != PlaneMode::kNone && start.on_plane
                       ? PlaneMode::kFixed
                       : PlaneMode::kNone;
  std::vector<SphereState> s = {start};
  s[0].on_plane = one.plane_mode == PlaneMode::kFixed;
  Plane p = plane;
  RefineSpheres(camera, {kept}, one, &s, &p);
  std::vector<double> in = SilhouetteResiduals(camera, s[0], kept);
  for (double& r : in) r = std::abs(r);
  return {Median(in), Median(SilhouetteResiduals(camera, s[0], left_out))};
}

}  // namespace

int DropDisagreeingArc(const Camera& camera, const SphereState& sphere, const Plane& plane,
                       const SphereRefineOptions& refine, const Eigen::Vector2d& center_px,
                       const ArcTrimOptions& options, std::vector<Eigen::Vector2d>* edges_px) {
  if (!sphere.radius_known && (refine.plane_mode == PlaneMode::kNone || !sphere.on_plane)) {
    return 0;  // refined alone, its size would be free
  }
  const int n = options.sectors;
  std::vector<int> sector(edges_px->size());
  for (size_t i = 0; i < edges_px->size(); ++i) {
    sector[i] = SectorOf((*edges_px)[i], center_px, n);
  }
  const int max_width = static_cast<int>(options.max_dropped_fraction * n);
  double best_ratio = 0;
  std::vector<std::pair<double, std::pair<int, int>>> windows;  // ratio, (first, width)
  for (int width = options.min_arc_sectors; width <= max_width; ++width) {
    for (int first = 0; first < n; ++first) {
      std::vector<Eigen::Vector2d> kept, left_out;
      for (size_t i = 0; i < edges_px->size(); ++i) {
        const bool in_window = ((sector[i] - first) % n + n) % n < width;
        (in_window ? left_out : kept).push_back((*edges_px)[i]);
      }
      if (left_out.size() < 3 || kept.size() < 5) continue;
      const auto [kept_px, left_px] = FitWithout(camera, sphere, plane, refine, kept, left_out);
      if (std::abs(left_px) <= options.outlier_px) continue;
      const double ratio = std::abs(left_px) / std::max(kept_px, 1e-6);
      windows.push_back({ratio, {first, width}});
      best_ratio = std::max(best_ratio, ratio);
    }
  }
  // The narrowest window explaining nearly as well as the best (a wider one always fits the
  // rest a little better).
  const std::pair<int, int>* chosen = nullptr;
  for (const auto& [ratio, w] : windows) {
    if (ratio >= options.min_ratio && ratio >= 0.8 * best_ratio &&
        (!chosen || w.second < chosen->second)) {
      chosen = &w;
    }
  }
  if (!chosen) return 0;
  std::vector<Eigen::Vector2d> kept;
  for (size_t i = 0; i < edges_px->size(); ++i) {
    if (((sector[i] - chosen->first) % n + n) % n >= chosen->second) kept.push_back((*edges_px)[i]);
  }
  const int dropped = static_cast<int>(edges_px->size() - kept.size());
  *edges_px = std::move(kept);
  return dropped;
}

SphereRefineSummary RefineWithoutDisagreeingArcs(
    const Camera& camera, const std::vector<Eigen::Vector2d>& centers_px,
    const std::vector<bool>& trim, const std::vector<int>& min_points,
    const SphereRefineOptions& refine, const ArcTrimOptions& options,
    std::vector<std::vector<Eigen::Vector2d>>* edges_px, std::vector<SphereState>* spheres,
    Plane* plane, std::vector<int>* dropped) {
  dropped->assign(spheres->size(), 0);
  SphereRefineSummary summary = RefineSpheres(camera, *edges_px, refine, spheres, plane);
  if (!options.enabled) return summary;
  // Trimmed even when the refinement ran out of iterations: a coherent wrong arc slows it down.
  bool changed = false;
  for (size_t i = 0; i < spheres->size(); ++i) {
    if (!trim[i] || !ArcDisagrees(camera, (*spheres)[i], centers_px[i], options, (*edges_px)[i]))
      continue;
    std::vector<Eigen::Vector2d> candidate = (*edges_px)[i];
    const int d = DropDisagreeingArc(camera, (*spheres)[i], *plane, refine, centers_px[i], options,
                                     &candidate);
    if (d == 0 || static_cast<int>(candidate.size()) < min_points[i]) continue;
    (*edges_px)[i] = std::move(candidate);
    (*dropped)[i] = d;
    changed = true;
  }
  if (changed) summary = RefineSpheres(camera, *edges_px, refine, spheres, plane);
  return summary;
}

}  // namespace pif
