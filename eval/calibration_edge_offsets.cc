#include "eval/calibration_edge_offsets.h"

#include <cmath>
#include <cstdio>

namespace pif {

void PrintEdgeOffsets(const SceneTruth& truth, const std::vector<cv::Mat>& frames,
                      const std::vector<SphereGuess>& guesses, const std::vector<int>& match,
                      double rim_reflectance, std::ostream& out) {
  constexpr int kSectors = 24;  // 15 degrees each, from -180 degrees
  SphereCalibrationOptions options;
  if (rim_reflectance > 0) {
    options.mirror_rim = true;
    options.rim.reflectance = rim_reflectance;
  }
  for (size_t k = 0; k < guesses.size(); ++k) {
    const SphereTruth& t = truth.spheres[match[k]];
    const Ellipse te = *FitEllipseDirect(t.silhouette_px);
    Ellipse e = guesses[k].outline_px;
    const std::vector<Eigen::Vector2d> pts =
        CollectSphereEdges(frames, options, &e, guesses[k].kind, &truth.camera);
    std::vector<double> sum(kSectors, 0);
    std::vector<int> n(kSectors, 0);
    for (const Eigen::Vector2d& p : pts) {
      const Eigen::Vector2d d = p - te.center_px;
      const double th = std::atan2(d.y(), d.x());
      const double a = th - te.angle_rad;
      const double r = 1 / std::sqrt(std::pow(std::cos(a) / te.semi_major_px, 2) +
                                     std::pow(std::sin(a) / te.semi_minor_px, 2));
      const int bin = static_cast<int>(std::floor((th + M_PI) / (2 * M_PI) * kSectors)) % kSectors;
      sum[bin] += d.norm() - r, ++n[bin];
    }
    out << t.name << " (sector from -180 deg, image y down):";
    for (int b = 0; b < kSectors; ++b) {
      char buf[32];
      std::snprintf(buf, sizeof buf, " %+.2f/%d", n[b] ? sum[b] / n[b] : 0.0, n[b]);
      out << buf;
    }
    out << "\n";
  }
}

}  // namespace pif
