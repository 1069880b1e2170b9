#pragma once
// Ground truth of a synthetic capture: the camera, table plane, every sphere's centre, radius,
// kind and exact image ellipse, and per frame the light position, its direction at each sphere and
// the mirror highlight pixel by the reflection law. Per-pixel depth and normals: Renderer::depth(),
// Renderer::normals() (static scene, no hand). Written as truth.json by synth/output.h.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <nlohmann/json_fwd.hpp>
#include <string>
#include <vector>

#include "geometry/camera.h"
#include "geometry/sphere_image.h"
#include "synth/light_path.h"
#include "synth/renderer.h"
#include "synth/scene.h"

namespace pif {

// A sphere as the calibration must find it.
struct SphereTruth {
  std::string name;
  SphereKind kind = SphereKind::kDiffuse;
  Eigen::Vector3d center_in_table = Eigen::Vector3d::Zero();  // metres
  Eigen::Vector3d center_in_cam = Eigen::Vector3d::Zero();    // metres
  double radius = 0.0;                                        // metres
  Ellipse ellipse;  // exact silhouette under the undistorted pinhole (long axis in [0, pi))
  Eigen::Vector2d center_px = Eigen::Vector2d::Zero();  // projection of the centre, distorted
  std::vector<Eigen::Vector2d> silhouette_px;  // 72 points of the exact distorted silhouette
};

// What one sphere sees in one frame.
struct SphereFrameTruth {
  Eigen::Vector3d light_dir_in_table = Eigen::Vector3d::Zero();  // unit, centre -> light
  Eigen::Vector3d light_dir_in_cam = Eigen::Vector3d::Zero();    // unit, centre -> light
  bool has_highlight = false;      // mirror or glossy_black: the reflection-law point exists
  bool highlight_visible = false;  // seen by the camera and lit (not blocked, not on the limb)
  Eigen::Vector3d highlight_in_table = Eigen::Vector3d::Zero();  // point on the sphere
  Eigen::Vector2d highlight_px = Eigen::Vector2d::Zero();  // its pixel, through the distortion
  Eigen::Vector2d highlight_pinhole_px = Eigen::Vector2d::Zero();  // its ideal pinhole pixel
  double hand_occluded = 0.0;  // fraction of the sphere's visible disc the hand hides, [0, 1]
};

// One frame's truth. The light position is at mid-exposure (the mean of the blur samples).
struct FrameTruth {
  int index = 0;
  double timestamp_s = 0.0;  // start of exposure
  double exposure_s = 0.0;
  Eigen::Vector3d light_in_table = Eigen::Vector3d::Zero();  // metres
  Eigen::Vector3d light_in_cam = Eigen::Vector3d::Zero();    // metres
  Eigen::Vector3d aim_in_table = Eigen::Vector3d::Zero();    // unit spot axis
  std::vector<Eigen::Vector3d> blur_positions_in_table;      // the light samples rendered
  std::vector<SphereFrameTruth> spheres;                     // in Scene::spheres order
  bool hand_active = false;
  int hand_sphere = -1;  // sphere the hand was placed over, or -1
};

// The static truth of a scene.
struct SceneTruth {
  Camera camera;  // as rendered (distortion zeroed when that nuisance is off)
  Eigen::Isometry3d cam_from_table = Eigen::Isometry3d::Identity();
  Eigen::Vector3d table_normal_in_cam = Eigen::Vector3d::Zero();  // table plane: n.x + d = 0
  double table_d_in_cam = 0.0;                                    // metres
  std::vector<SphereTruth> spheres;
  std::vector<FrameTruth> frames;  // filled by the caller, one per rendered frame
};

// The static truth of the renderer's scene (frames empty).
SceneTruth ComputeSceneTruth(const Renderer& renderer);
// The truth of frame i of a path.
FrameTruth ComputeFrameTruth(const Renderer& renderer, const LightPath& path, int frame);

// JSON of the truth (schema in docs/synth.md).
nlohmann::json TruthToJson(const SceneTruth& truth);

}  // namespace pif
