#pragma once
// The pinhole camera with OpenCV's lens distortion (k1 k2 p1 p2 k3), in the OpenCV camera frame
// (x right, y down, z forward); pixel (0, 0) is the centre of the top-left pixel.

#include <Eigen/Core>

namespace pif {

// Intrinsics and distortion of a camera of width x height pixels.
struct CameraModel {
  int width = 640;                                          // pixels
  int height = 480;                                         // pixels
  double fx = 560.0;                                        // focal length, pixels
  double fy = 560.0;                                        // focal length, pixels
  double cx = 319.5;                                        // principal point, pixels
  double cy = 239.5;                                        // principal point, pixels
  double k1 = 0.0, k2 = 0.0, p1 = 0.0, p2 = 0.0, k3 = 0.0;  // OpenCV distortion coefficients

  // Names the violated rule in `why`.
  bool Check(std::string* why) const;
  // True if any distortion coefficient is non-zero.
  bool distorted() const { return k1 != 0 || k2 != 0 || p1 != 0 || p2 != 0 || k3 != 0; }
  // Applies the distortion to ideal normalized coordinates (x/z, y/z).
  Eigen::Vector2d Distort(const Eigen::Vector2d& ideal) const;
  // Inverts Distort() by Newton's method (to 1e-14); the inverse of the OpenCV model.
  Eigen::Vector2d Undistort(const Eigen::Vector2d& distorted) const;
  // Pixel of a point in the camera frame, through the distortion (z must be > 0).
  Eigen::Vector2d Project(const Eigen::Vector3d& x_in_cam) const;
  // Pixel of a point in the camera frame under the ideal (undistorted) pinhole.
  Eigen::Vector2d ProjectPinhole(const Eigen::Vector3d& x_in_cam) const;
  // Unit ray direction in the camera frame of a (distorted) pixel position.
  Eigen::Vector3d PixelRay(const Eigen::Vector2d& pixel) const;
};

// An ellipse in the image: the exact pinhole projection of a sphere's silhouette cone.
struct ImageEllipse {
  Eigen::Vector2d center_px = Eigen::Vector2d::Zero();  // centre of the ellipse (not the
                                                        // projection of the sphere's centre)
  double semi_major_px = 0.0;                           // half the long axis
  double semi_minor_px = 0.0;                           // half the short axis
  double angle_rad = 0.0;  // angle of the long axis from +x towards +y, in (-pi/2, pi/2]
  Eigen::Matrix3d conic = Eigen::Matrix3d::Identity();  // p^T C p = 0 for homogeneous pixels p
};

// The silhouette ellipse of a sphere (centre in camera frame, radius) under the undistorted
// pinhole of `camera`. Throws std::invalid_argument if the camera is inside or behind the sphere.
ImageEllipse SphereImageEllipse(const CameraModel& camera, const Eigen::Vector3d& center_in_cam,
                                double radius);

}  // namespace pif
