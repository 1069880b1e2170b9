#pragma once
// The one camera model of the project (the synthetic camera renders with it, calibration and the
// tracker estimate with it): pinhole intrinsics with OpenCV's radial-tangential distortion (k1, k2,
// p1, p2, k3), or an orthographic model for old image sets without any calibration. Camera frame =
// OpenCV (x right, y down, z forward); pixel centres are at integer coordinates.

#include <Eigen/Core>
#include <array>
#include <string>

namespace pif {

// How the camera projects.
enum class Projection {
  kPerspective,   // pinhole with distortion
  kOrthographic,  // parallel rays along +z; fx/fy are pixels per metre (1 when the scale is
                  // unknown)
};

// "perspective" / "orthographic", and back; ParseProjection returns false on an unknown name.
const char* ProjectionName(Projection p);
bool ParseProjection(const std::string& name, Projection* p);

// Intrinsics, distortion and their uncertainty.
struct Camera {
  int width_px = 0;   // image width the intrinsics belong to
  int height_px = 0;  // image height
  Projection projection = Projection::kPerspective;
  double fx_px = 0, fy_px = 0;             // focal lengths in pixels (orthographic: px per metre)
  double cx_px = 0, cy_px = 0;             // principal point in pixels
  std::array<double, 5> distortion{};      // OpenCV order k1, k2, p1, p2, k3 (dimensionless)
  std::array<double, 4> intrinsics_std{};  // standard deviations of fx, fy, cx, cy in pixels
  std::array<double, 5> distortion_std{};  // standard deviations of k1, k2, p1, p2, k3
  double rms_px = 0;                       // RMS reprojection error of the calibration

  // The 3x3 matrix [fx 0 cx; 0 fy cy; 0 0 1].
  Eigen::Matrix3d K() const;
  // True if every distortion coefficient is zero.
  bool undistorted() const;
};

// A view ray in camera coordinates: origin (0 for perspective) and unit direction.
struct ViewRay {
  Eigen::Vector3d origin_in_cam = Eigen::Vector3d::Zero();
  Eigen::Vector3d dir_in_cam = Eigen::Vector3d::UnitZ();
};

// Applies the distortion to normalised image coordinates (x/z, y/z).
Eigen::Vector2d Distort(const std::array<double, 5>& d, const Eigen::Vector2d& xy);
// Inverts Distort by Gauss–Newton (converges to 1e-12 for distortions a real lens has).
Eigen::Vector2d Undistort(const std::array<double, 5>& d, const Eigen::Vector2d& xy_distorted);

// Projects a point in camera coordinates to a distorted pixel. Throws std::invalid_argument for a
// perspective point with z <= 0.
Eigen::Vector2d ProjectToPixel(const Camera& camera, const Eigen::Vector3d& x_in_cam);
// The normalised, undistorted coordinates (x/z, y/z) of the ray through a distorted pixel.
Eigen::Vector2d PixelToNormalized(const Camera& camera, const Eigen::Vector2d& pixel);
// The view ray through a distorted pixel, in camera coordinates.
ViewRay PixelToRay(const Camera& camera, const Eigen::Vector2d& pixel);
// The pixel a distortion-free camera with the same K would see: K * undistorted normalised point.
Eigen::Vector2d UndistortPixel(const Camera& camera, const Eigen::Vector2d& pixel);
// The undistorted pixel K x / z of a perspective point in camera coordinates (z must be > 0).
Eigen::Vector2d ProjectPinhole(const Camera& camera, const Eigen::Vector3d& x_in_cam);

// A distortion-free perspective camera of width x height pixels with square pixels of focal
// length `focal_px` and the principal point at the image centre.
Camera PinholeCamera(int width_px, int height_px, double focal_px);
// A camera from a lens focal length and the sensor size (the sensor spans the full image), with the
// principal point at the image centre and no distortion. Throws std::invalid_argument on sizes <=
// 0.
Camera CameraFromFocalLength(double focal_mm, double sensor_width_mm, double sensor_height_mm,
                             int width_px, int height_px);
// An orthographic camera centred on the image: `px_per_metre` = 1 when the scale is unknown.
Camera OrthographicCamera(int width_px, int height_px, double px_per_metre = 1.0);

}  // namespace pif
