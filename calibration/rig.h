#pragma once
// The calibrated rig and its file, rig.json (format: docs/rig-format.md): camera, spheres, table
// plane, radiometry, each with its uncertainty. Calibrated once per setup, reused by every capture.

#include <Eigen/Geometry>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "calibration/radiometry/radiometry.h"
#include "geometry/camera.h"
#include "geometry/sphere_image.h"
#include "geometry/sphere_kind.h"
#include "pif/util/status.h"

namespace pif {

// One calibration sphere.
struct RigSphere {
  SphereKind kind = SphereKind::kUnknown;                   // never kDiffuse
  Eigen::Vector3d center_in_cam = Eigen::Vector3d::Zero();  // metres (orthographic: z = 0)
  double radius = 0;                                        // metres
  bool radius_known = true;                                 // given by the user, not solved for
  Ellipse ellipse;  // exact image conic of the fitted sphere, undistorted pixels (K * x/z)
  Eigen::Matrix3d center_cov = Eigen::Matrix3d::Zero();  // covariance of the centre, m^2
  double radius_std = 0;                                 // metres (0 when known)
  double fit_rms_px = 0;                                 // RMS silhouette residual
};

// The table the spheres rest on.
struct RigTable {
  Plane plane;  // camera frame
  Eigen::Isometry3d cam_from_table = Eigen::Isometry3d::Identity();
  double normal_std_deg = 0;  // direction uncertainty
  double distance_std = 0;    // metres
  std::string source;         // "spheres" or "board"
};

// The light-intensity reference: the matte sphere used and the value measured on it in a
// reference frame (MatteLightIntensity), so frames lit from other distances can be normalised.
struct MatteReference {
  int sphere = -1;       // index into Rig::spheres
  double intensity = 0;  // MatteLightIntensity of the reference frame (linear units * m^2)
};

// Everything calibration knows about a rig.
struct Rig {
  static constexpr int kFormatVersion = 1;  // rig.json "version"
  Camera camera;
  std::vector<RigSphere> spheres;
  std::optional<RigTable> table;
  Response response;
  std::optional<MatteReference> matte;
};

// rig.json text of a rig (pretty-printed JSON).
std::string RigToJson(const Rig& rig);
// Parses rig.json text; InvalidInput naming the first bad field (never throws on any input).
Status ParseRigJson(std::string_view text, Rig* rig);
// Reads / writes (atomically) a rig file.
Status ReadRig(const std::string& path, Rig* rig);
Status WriteRig(const std::string& path, const Rig& rig);

// InvalidInput unless an image of width x height matches the rig's camera.
Status CheckImageSize(const Rig& rig, int width_px, int height_px);

// The mean of the rig's sphere centres (camera frame, metres; the origin without spheres): the
// scene point that light distances are measured from.
Eigen::Vector3d SpheresCentroid(const Rig& rig);

}  // namespace pif
