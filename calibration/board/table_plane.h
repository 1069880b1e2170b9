#pragma once
// The table plane: from the spheres resting on it (each centre minus its radius along the normal)
// or from a board lying on it, and the table frame cam_from_table (origin on the table, z up).

#include <Eigen/Geometry>
#include <optional>
#include <vector>

#include "geometry/sphere_image.h"

namespace pif {

// The least-squares plane under spheres resting on it: minimises sum (n . C_i + h - r_i)^2 over
// the unit normal n (pointing towards the camera) and h, by alternating a total-least-squares fit
// of the contact points C_i - r_i n with the update of n. nullopt for fewer than 3 spheres or
// collinear centres.
std::optional<Plane> FitPlaneToSpheres(const std::vector<Eigen::Vector3d>& centers_in_cam,
                                       const std::vector<double>& radii);

// The plane of a board from its pose (board points have z = 0 in the board frame), moved down by
// the board's thickness (metres) onto the table. The normal is oriented towards the camera.
Plane PlaneFromBoardPose(const Eigen::Isometry3d& cam_from_board, double board_thickness_m);

// The table frame: z = the plane normal (up, towards the camera), x = the camera's x axis projected
// onto the plane, origin = the point of the plane nearest to `origin_hint_in_cam`.
Eigen::Isometry3d CamFromTable(const Plane& plane, const Eigen::Vector3d& origin_hint_in_cam);

// The angle between two planes' normals, in degrees.
double PlaneNormalAngleDeg(const Plane& a, const Plane& b);

}  // namespace pif
