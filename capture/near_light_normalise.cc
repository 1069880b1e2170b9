#include "capture/near_light_normalise.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <limits>
#include <map>
#include <opencv2/core.hpp>

#include "calibration/radiometry/radiometry.h"
#include "pif/io/atomic_file.h"
#include "tracker/track_report.h"

namespace pif {
namespace {

constexpr double kDeg = M_PI / 180.0;
constexpr double kMinFactorFraction = 1e-3;  // darker than this fraction of the peak: masked

// Light positions (camera frame, metres) by image file name, from a track.json report.
Status ReadPositions(const std::string& path, std::map<std::string, Eigen::Vector3d>* out) {
  std::string text;
  if (Status s = ReadFile(path, &text); !s.ok()) return s;
  return ParseTrackPositions(text, path, out);
}

// The table point seen at the image centre (the reference the samples are normalised to).
std::optional<Eigen::Vector3d> CentreOnTable(const Camera& camera, const Plane& table) {
  const ViewRay r = PixelToRay(camera, {0.5 * (camera.width_px - 1), 0.5 * (camera.height_px - 1)});
  const double nd = table.normal_in_cam.dot(r.dir_in_cam);
  if (!(std::abs(nd) > 1e-12)) return std::nullopt;
  const double t = (-table.distance - table.normal_in_cam.dot(r.origin_in_cam)) / nd;
  if (!(t > 0)) return std::nullopt;
  return r.origin_in_cam + t * r.dir_in_cam;
}

// MatteLightIntensity of one photograph (mean of its linear channels) on the rig's matte sphere.
double MatteOf(const PlanarImage& image, const Rig& rig, const Eigen::Vector3d& light_in_cam) {
  cv::Mat grey(image.height(), image.width(), CV_32F, cv::Scalar(0));
  for (int c = 0; c < image.planes(); ++c) {
    const cv::Mat plane(image.height(), image.width(), CV_32F, const_cast<float*>(image.plane(c)));
    grey += plane / image.planes();
  }
  const RigSphere& s = rig.spheres[rig.matte->sphere];
  return MatteLightIntensity(grey, rig.camera, s.center_in_cam, s.radius, light_in_cam);
}

}  // namespace

Status NormaliseNearLight(const NearLightBuildOptions& o, RtiCapture* capture,
                          nlohmann::ordered_json* report) {
  if (capture->fit_space != ColorEncoding::kLinear)
    return Status::InvalidInput("--near-light scales light: use it with --fit-space linear");
  if (o.cone_inner_deg.has_value() != o.cone_outer_deg.has_value())
    return Status::InvalidInput("give both --cone-inner-deg and --cone-outer-deg, or neither");
  Rig rig;
  if (Status s = ReadRig(o.rig_path, &rig); !s.ok()) return s;
  if (!rig.table)
    return Status::InvalidInput(o.rig_path +
                                ": no table plane (calibrate spheres with 3+ resting spheres or a "
                                "board on the table)");
  if (Status s = CheckImageSize(rig, capture->width, capture->height); !s.ok()) return s;
  std::map<std::string, Eigen::Vector3d> positions;
  if (Status s = ReadPositions(o.track_json, &positions); !s.ok()) return s;
  const std::optional<Eigen::Vector3d> ref = CentreOnTable(rig.camera, rig.table->plane);
  if (!ref) return Status::InvalidInput("the image centre does not see the table plane");
  const double ref_d2 = ref->squaredNorm();  // scale: a light at the camera's distance reads ~1
  const bool matte = rig.matte && rig.matte->sphere >= 0 &&
                     rig.matte->sphere < static_cast<int>(rig.spheres.size()) &&
                     rig.matte->intensity > 0;
  int normalised = 0, not_normalised = 0, matte_used = 0;
  double f_lo = std::numeric_limits<double>::infinity(), f_hi = 0, spread_max = 0;
  for (size_t k = 0; k < capture->images.size(); ++k) {
    const auto it = positions.find(std::filesystem::path(capture->files[k]).filename().string());
    if (it == positions.end()) {
      ++not_normalised;
      continue;
    }
    NearLight light;
    light.position_in_cam = it->second;
    if (o.cone_inner_deg) {
      SpotCone cone{(*ref - light.position_in_cam).normalized(), *o.cone_inner_deg,
                    *o.cone_outer_deg};
      std::string why;
      if (!cone.Check(&why)) return Status::InvalidInput("spot cone: " + why);
      light.cone = cone;
    }
    if (matte) {
      const double m = MatteOf(capture->images[k], rig, light.position_in_cam);
      const double p = m > 0 ? RelativePowerFromMatte(m, rig.matte->intensity, light,
                                                      rig.spheres[rig.matte->sphere].center_in_cam)
                             : 0;
      if (p > 0) light.relative_power = p, ++matte_used;
    }
    const NearLightMaps maps = NearLightMapsOnPlane(rig.camera, rig.table->plane, light);
    const float peak = *std::max_element(maps.factor_per_m2.begin(), maps.factor_per_m2.end());
    const Eigen::Vector3d ref_dir = (light.position_in_cam - *ref).normalized();
    PlanarImage& img = capture->images[k];
    for (size_t i = 0; i < img.plane_size(); ++i) {
      const double f = maps.factor_per_m2[i];
      const float scale = f > kMinFactorFraction * peak ? static_cast<float>(1.0 / (f * ref_d2))
                                                        : std::numeric_limits<float>::quiet_NaN();
      for (int c = 0; c < img.planes(); ++c) img.plane(c)[i] *= scale;
      if (f > kMinFactorFraction * peak) {
        f_lo = std::min(f_lo, f * ref_d2), f_hi = std::max(f_hi, f * ref_d2);
        const Eigen::Vector3d d(maps.dir_x[i], maps.dir_y[i], maps.dir_z[i]);
        spread_max = std::max(spread_max, std::acos(std::clamp(d.dot(ref_dir), -1.0, 1.0)) / kDeg);
      }
    }
    ++normalised;
  }
  (*report)["normalised"] = normalised;
  (*report)["not_normalised"] = not_normalised;
  (*report)["matte_used"] = matte_used;
  (*report)["factor_range"] = {normalised ? f_lo : 0.0, f_hi};
  (*report)["dir_spread_deg_max"] = spread_max;
  return Status::Ok();
}

}  // namespace pif
