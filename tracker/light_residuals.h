#pragma once
// Ceres residuals of the light refinement: for a candidate light (a 3-D position, or a unit
// direction on ceres::SphereManifold<3>), the predicted highlight on a sphere is the point where
// the reflection law holds (solved inside the residual, tracker/mirror_point.h); the residual is
// its image minus the measured highlight, in pixels over the highlight's standard deviation.

#include <ceres/autodiff_cost_function.h>

#include <Eigen/Core>

#include "geometry/mirror_point.h"
#include "geometry/mirror_sphere.h"

namespace pif {

// How the camera sees (undistorted coordinates: the tracker undistorts measured pixels once).
struct ViewModel {
  bool orthographic = false;  // true: rays along +z, image = (x, y) metres; false: (x/z, y/z)
  double fx_px = 1;           // pixels per unit of the image coordinate (focal or px per metre)
  double fy_px = 1;
};

// One highlight seen on one sphere.
struct HighlightObservation {
  MirrorSphere sphere;                                 // camera frame, metres
  Eigen::Vector2d image_xy = Eigen::Vector2d::Zero();  // undistorted (x/z, y/z), or (x, y) metres
  double sigma_px = 0.3;                               // standard deviation of the highlight
};

// The undistorted image coordinates of a camera-frame point under the view model.
template <typename T>
Eigen::Matrix<T, 2, 1> ViewProject(const ViewModel& view, const Eigen::Matrix<T, 3, 1>& p) {
  if (view.orthographic) return p.template head<2>();
  return Eigen::Matrix<T, 2, 1>(p.x() / p.z(), p.y() / p.z());
}

// The residual of one observation for a point light (light_at_infinity false: parameter block
// is the position in the camera frame, metres) or a far light (true: a unit direction).
class HighlightResidual {
 public:
  HighlightResidual(const HighlightObservation& obs, const ViewModel& view, bool light_at_infinity)
      : obs_(obs), view_(view), light_inf_(light_at_infinity) {}

  template <typename T>
  bool operator()(const T* light, T* residual) const {
    const Eigen::Matrix<T, 3, 1> c = obs_.sphere.center_in_cam.cast<T>();
    const Eigen::Matrix<T, 3, 1> l(light[0], light[1], light[2]);
    // The eye: the camera centre, or the direction back towards an orthographic camera.
    const Eigen::Matrix<T, 3, 1> eye = view_.orthographic
                                           ? Eigen::Matrix<T, 3, 1>(T(0), T(0), T(-1))
                                           : Eigen::Matrix<T, 3, 1>::Zero();
    Eigen::Matrix<T, 3, 1> point;
    T t;
    if (!internal::MirrorPointT<T>(c, T(obs_.sphere.radius), eye, view_.orthographic, l, light_inf_,
                                   &point, &t)) {
      return false;
    }
    if (!view_.orthographic && !(point.z() > T(0))) return false;
    const Eigen::Matrix<T, 2, 1> xy = ViewProject<T>(view_, point);
    residual[0] = T(view_.fx_px / obs_.sigma_px) * (xy.x() - T(obs_.image_xy.x()));
    residual[1] = T(view_.fy_px / obs_.sigma_px) * (xy.y() - T(obs_.image_xy.y()));
    return true;
  }

  // An autodiff cost function with 2 residuals and one 3-parameter block (position or direction).
  static ceres::CostFunction* Create(const HighlightObservation& obs, const ViewModel& view,
                                     bool light_at_infinity) {
    return new ceres::AutoDiffCostFunction<HighlightResidual, 2, 3>(
        new HighlightResidual(obs, view, light_at_infinity));
  }

 private:
  HighlightObservation obs_;
  ViewModel view_;
  bool light_inf_;
};

}  // namespace pif
