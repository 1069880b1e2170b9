#pragma once
// Ceres residuals of the sphere calibration (templated functors with a static Create(), tested with
// ceres::GradientChecker in tests/calibration/sphere_residuals_test.cc).

#include <ceres/autodiff_cost_function.h>
#include <ceres/ceres.h>

#include <Eigen/Geometry>

namespace pif {

// One silhouette edge point: the angle between its (undistorted, unit) view ray and the sphere
// centre minus the cone half-angle asin(r / |C|), times `px_per_rad` so the residual is in pixels.
// Parameters: centre_in_cam[3] (metres), radius[1] (metres).
struct SilhouetteResidual {
  SilhouetteResidual(const Eigen::Vector3d& ray_dir_in_cam, double px_per_rad)
      : ray_(ray_dir_in_cam.normalized()), px_per_rad_(px_per_rad) {}

  template <typename T>
  bool operator()(const T* center, const T* radius, T* residual) const {
    const T cx = T(ray_.y()) * center[2] - T(ray_.z()) * center[1];
    const T cy = T(ray_.z()) * center[0] - T(ray_.x()) * center[2];
    const T cz = T(ray_.x()) * center[1] - T(ray_.y()) * center[0];
    const T cross = ceres::sqrt(cx * cx + cy * cy + cz * cz);
    const T dot = T(ray_.x()) * center[0] + T(ray_.y()) * center[1] + T(ray_.z()) * center[2];
    const T dist =
        ceres::sqrt(center[0] * center[0] + center[1] * center[1] + center[2] * center[2]);
    residual[0] = T(px_per_rad_) * (ceres::atan2(cross, dot) - ceres::asin(radius[0] / dist));
    return true;
  }

  static ceres::CostFunction* Create(const Eigen::Vector3d& ray_dir_in_cam, double px_per_rad) {
    return new ceres::AutoDiffCostFunction<SilhouetteResidual, 1, 3, 1>(
        new SilhouetteResidual(ray_dir_in_cam, px_per_rad));
  }

 private:
  Eigen::Vector3d ray_;
  double px_per_rad_;
};

// A silhouette edge point of an outline seen shrunk by an unknown erosion (pixels, > 0 inside):
// a mirror's visible edge lies inside its rim, where it stops reflecting what is behind it.
// SilhouetteResidual + erosion. Parameters: centre_in_cam[3], radius[1], erosion_px[1].
struct ErodedSilhouetteResidual {
  ErodedSilhouetteResidual(const Eigen::Vector3d& ray_dir_in_cam, double px_per_rad)
      : silhouette_(ray_dir_in_cam, px_per_rad) {}

  template <typename T>
  bool operator()(const T* center, const T* radius, const T* erosion, T* residual) const {
    silhouette_(center, radius, residual);
    residual[0] += erosion[0];
    return true;
  }

  static ceres::CostFunction* Create(const Eigen::Vector3d& ray_dir_in_cam, double px_per_rad) {
    return new ceres::AutoDiffCostFunction<ErodedSilhouetteResidual, 1, 3, 1, 1>(
        new ErodedSilhouetteResidual(ray_dir_in_cam, px_per_rad));
  }

 private:
  SilhouetteResidual silhouette_;
};

// A zero-mean prior on one parameter: value / sigma. Parameters: value[1].
struct GaussianPrior {
  explicit GaussianPrior(double sigma) : inv_sigma_(1.0 / sigma) {}

  template <typename T>
  bool operator()(const T* value, T* residual) const {
    residual[0] = value[0] * inv_sigma_;
    return true;
  }

  static ceres::CostFunction* Create(double sigma) {
    return new ceres::AutoDiffCostFunction<GaussianPrior, 1, 1>(new GaussianPrior(sigma));
  }

 private:
  double inv_sigma_;
};

// A sphere resting on the table plane n . x = -h: its centre is r above the plane,
// (n . C + h - r) / sigma. Parameters: normal_in_cam[3] (unit, on a SphereManifold), distance[1],
// centre_in_cam[3], radius[1].
struct ContactResidual {
  explicit ContactResidual(double sigma_m) : inv_sigma_(1.0 / sigma_m) {}

  template <typename T>
  bool operator()(const T* normal, const T* distance, const T* center, const T* radius,
                  T* residual) const {
    const T nc = normal[0] * center[0] + normal[1] * center[1] + normal[2] * center[2];
    residual[0] = T(inv_sigma_) * (nc + distance[0] - radius[0]);
    return true;
  }

  static ceres::CostFunction* Create(double sigma_m) {
    return new ceres::AutoDiffCostFunction<ContactResidual, 1, 3, 1, 3, 1>(
        new ContactResidual(sigma_m));
  }

 private:
  double inv_sigma_;
};

}  // namespace pif
