// The JSON and text of the calibration evaluation (eval/calibration_eval.h): the keys, their
// order and their meaning are a contract (scripts and `pif bench all` parse them).
#include <sstream>

#include "eval/calibration_eval.h"

namespace pif {
namespace {

using Json = nlohmann::ordered_json;

// What the keys mean (the JSON's "note").
constexpr const char* kNote =
    "errors are the worst over the spheres; detection keeps as many spheres as the scene "
    "holds (as `pif calibrate spheres` with one --radius-mm value per sphere; "
    "detect_candidates_dropped counts the rest); the matte_white radius is solved from the "
    "table plane of the others; *_calibrated_camera use the board calibration; "
    "*_board_plane: the plane from a chessboard lying on the table (PnP, true camera), held "
    "fixed; *_radii_known: every radius given (the plane from the non-mirror spheres, the "
    "mirror's outline erosion solved); wherever a plane is known the mirror's outline comes "
    "from its reflection of the table (calibration/mirror_reflection); spheres[]."
    "*_silhouette_only: the same run's baseline without it; spheres[].*_mirror_rim: the "
    "mirror's rim from calibration/mirror_rim with its reflectance given (off by default, no "
    "reflection fit); spheres[].reflection_std_px and reflection_reflectance are the board "
    "run's, reflection_frames and reflection_disturbed_frames (frame indices) the headline "
    "run's; hand_over: per frame, the sphere the synthetic hand is over; "
    "*_charuco: the "
    "camera from ChArUco views (some partly out of view); --edge-offsets prints "
    "each sphere's edge offsets from the true silhouette per 15-degree sector";

// The ChArUco keys, merged into the top level.
Json CharucoJson(const CharucoFigures& c) {
  Json j;
  j["charuco_views_found"] = c.views_found;
  j["charuco_views_partial"] = c.views_partial;
  j["charuco_corner_mean_err_px"] = c.corner_mean_err_px;
  j["charuco_corner_max_err_px"] = c.corner_max_err_px;
  if (!c.error.empty()) {
    j["charuco_error"] = c.error;
    return j;
  }
  j["focal_rel_err_charuco"] = c.focal_rel_err;
  j["principal_point_err_px_charuco"] = c.principal_point_err_px;
  j["camera_rms_px_charuco"] = c.camera_rms_px;
  return j;
}

}  // namespace

nlohmann::ordered_json SphereFigures::ToJson() const {
  return {{"truth", truth},
          {"kind", kind},
          {"center_px_err", center_px_err},
          {"center_mm_err", center_mm_err},
          {"center_depth_mm_signed", center_depth_mm_signed},
          {"center_mm_err_radii_known", center_mm_err_radii_known},
          {"center_px_err_board_plane", center_px_err_board_plane},
          {"center_mm_err_board_plane", center_mm_err_board_plane},
          {"center_px_err_board_plane_silhouette_only", center_px_err_board_plane_silhouette_only},
          {"center_mm_err_board_plane_silhouette_only", center_mm_err_board_plane_silhouette_only},
          {"reflection_fit", reflection_fit},
          {"reflection_std_px", reflection_std_px},
          {"reflection_reflectance", reflection_reflectance},
          {"reflection_frames", reflection_frames},
          {"reflection_disturbed_frames", reflection_disturbed_frames},
          {"center_px_err_mirror_rim", center_px_err_mirror_rim},
          {"center_mm_err_mirror_rim", center_mm_err_mirror_rim},
          {"center_px_err_board_plane_mirror_rim", center_px_err_board_plane_mirror_rim},
          {"center_mm_err_board_plane_mirror_rim", center_mm_err_board_plane_mirror_rim},
          {"radius_mm_board_plane", radius_mm_board_plane},
          {"radius_mm", radius_mm},
          {"true_radius_mm", true_radius_mm},
          {"fit_rms_px", fit_rms_px},
          {"edge_fraction", edge_fraction},
          {"detect_vs_truth_outline_px", detect_vs_truth_outline_px},
          {"detect_radius_px", detect_radius_px},
          {"truth_radius_px", truth_radius_px},
          {"fit_vs_truth_outline_px", fit_vs_truth_outline_px}};
}

nlohmann::ordered_json CalibrationReport::ToJson() const {
  Json j;
  j["data"] = data;
  j["render_s"] = times.render_s;
  j["light_in_table"] = Json::array();
  for (const Eigen::Vector3d& l : light_in_table)
    j["light_in_table"].push_back({l.x(), l.y(), l.z()});
  j["hand_over"] = hand_over;
  j["detect_candidates_dropped"] = detect_candidates_dropped;
  j["detect_s"] = times.detect_s;
  j["spheres_true"] = spheres_true;
  j["spheres_found"] = spheres_found;
  j["kinds_right"] = kinds_right;
  j["sphere_fit_s"] = times.sphere_fit_s;
  j["sphere_fit_notes"] = sphere_fit_notes;
  j["sphere_fit_s_board_plane"] = times.sphere_fit_s_board_plane;
  j["sphere_fit_notes_board_plane"] = sphere_fit_notes_board_plane;
  j["sphere_fit_s_board_plane_silhouette_only"] = times.sphere_fit_s_board_plane_silhouette_only;
  j["spheres"] = Json::array();
  for (const SphereFigures& s : spheres) j["spheres"].push_back(s.ToJson());
  j["board_corner_max_err_px"] = board_corner_max_err_px;
  j["board_views_found"] = board_views_found;
  j["camera_calib_s"] = times.camera_calib_s;
  j["sphere_center_px_err"] = headline.center_px;
  j["sphere_center_mm_err"] = headline.center_mm;
  j["radius_rel_err"] = headline.radius_rel;
  j["focal_rel_err"] = focal_rel_err;
  j["principal_point_err_px"] = principal_point_err_px;
  j.update(CharucoJson(charuco));
  j["charuco_calib_s"] = times.charuco_calib_s;
  j["plane_normal_deg_err"] = headline.normal_deg;
  j["plane_normal_std_deg"] = plane_normal_std_deg;
  j["camera_rms_px"] = camera_rms_px;
  j["sphere_center_mm_err_calibrated_camera"] = calibrated_camera.center_mm;
  j["radius_rel_err_calibrated_camera"] = calibrated_camera.radius_rel;
  j["plane_normal_deg_err_calibrated_camera"] = calibrated_camera.normal_deg;
  j["sphere_center_px_err_radii_known"] = radii_known.center_px;
  j["sphere_center_mm_err_radii_known"] = radii_known.center_mm;
  j["plane_normal_deg_err_radii_known"] = radii_known.normal_deg;
  j["sphere_center_px_err_board_plane"] = board_plane.center_px;
  j["sphere_center_mm_err_board_plane"] = board_plane.center_mm;
  j["radius_rel_err_board_plane"] = board_plane.radius_rel;
  j["plane_normal_deg_err_board_plane"] = board_plane.normal_deg;
  j["sphere_fit_rms_px"] = sphere_fit_rms_px;
  j["sphere_fit_report"] = sphere_fit_report;
  j["sphere_fit_report_radii_known"] = sphere_fit_report_radii_known;
  j["sphere_center_std_mm"] = headline.center_std_mm;
  j["note"] = kNote;
  return j;
}

std::string CalibrationReport::Table() const {
  std::ostringstream out;
  const Json j = ToJson();  // named: items() refers into it
  for (const auto& [k, v] : j.items()) out << k << ": " << v.dump() << "\n";
  return out.str();
}

}  // namespace pif
