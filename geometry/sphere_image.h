#pragma once
// The perspective image of a sphere and its inverse. A sphere of radius r with centre C (camera
// frame) is seen inside the cone of rays u with angle(u, C) <= asin(r / |C|); in undistorted pixels
// p = K x the cone's boundary is the conic
//   p^T K^-T (C C^T - (|C|^2 - r^2) I) K^-1 p = 0,
// an ellipse whose centre is NOT the projection of C (the offset grows towards the image border).
// See R. Hartley, A. Zisserman, "Multiple View Geometry", 2nd ed., sec. 8.3 (the absolute conic and
// quadrics), and the sphere-calibration literature (e.g. Wong, Mendonca, Cipolla 2003).

#include <Eigen/Core>
#include <optional>
#include <vector>

namespace pif {

// An ellipse in pixels: centre, semi-axes (major >= minor) and the major axis angle from +x.
struct Ellipse {
  Eigen::Vector2d center_px = Eigen::Vector2d::Zero();
  double semi_major_px = 0;
  double semi_minor_px = 0;
  double angle_rad = 0;  // direction of the major axis, in [0, pi)

  // The point at parameter t (radians) on the ellipse.
  Eigen::Vector2d PointAt(double t) const;
  // The conic matrix A with p^T A p = 0 on the ellipse and < 0 inside (homogeneous p).
  Eigen::Matrix3d Conic() const;
};

// The ellipse of a conic matrix (any scale or sign); nullopt if the conic is not a real ellipse.
std::optional<Ellipse> EllipseFromConic(const Eigen::Matrix3d& conic);

// The image conic of a sphere (centre_in_cam, radius in metres) under the pinhole K, undistorted
// pixels, normalised to unit Frobenius norm and positive inside. Throws std::invalid_argument if
// the camera is inside the sphere.
Eigen::Matrix3d SphereImageConic(const Eigen::Matrix3d& K, const Eigen::Vector3d& center_in_cam,
                                 double radius);
// The image ellipse of a sphere; nullopt when the silhouette is not bounded (the sphere reaches
// behind the camera plane).
std::optional<Ellipse> SphereImageEllipse(const Eigen::Matrix3d& K,
                                          const Eigen::Vector3d& center_in_cam, double radius);

// The unit direction to the sphere centre and the sine of the cone half-angle (r / |C|), recovered
// from an image conic (undistorted pixels) by the eigen-decomposition of K^T A K. nullopt if the
// conic is not the image of a sphere in front of the camera.
struct SphereCone {
  Eigen::Vector3d dir_in_cam = Eigen::Vector3d::UnitZ();  // unit direction to the centre
  double sin_half_angle = 0;                              // r / |C|
};
std::optional<SphereCone> SphereConeFromConic(const Eigen::Matrix3d& K,
                                              const Eigen::Matrix3d& conic);
// The sphere centre from its cone and a known radius (metres).
Eigen::Vector3d SphereCenterFromCone(const SphereCone& cone, double radius);

// A plane n . x = -distance in camera coordinates, n the unit normal pointing from the table
// towards the camera side, distance > 0 the camera centre's height above the plane (metres).
struct Plane {
  Eigen::Vector3d normal_in_cam = -Eigen::Vector3d::UnitZ();
  double distance = 1.0;
};

// The radius of a sphere resting on `plane` whose cone is `cone` (the centre is at distance r above
// the plane); nullopt if the cone does not meet the plane in front of the camera.
std::optional<double> SphereRadiusOnPlane(const SphereCone& cone, const Plane& plane);

// Direct least-squares ellipse fit (Fitzgibbon, Pilu, Fisher 1999, in the numerically stable form
// of Halir and Flusser 1998), on centred and scaled points; nullopt for fewer than 5 points or a
// degenerate set.
std::optional<Ellipse> FitEllipseDirect(const std::vector<Eigen::Vector2d>& points_px);

// The geometric distance of a point to the ellipse in pixels, approximated by the algebraic
// distance over the gradient norm (Sampson); exact on the ellipse, first order near it.
double EllipseSampsonDistance(const Ellipse& e, const Eigen::Vector2d& point_px);

}  // namespace pif
