#pragma once
// The calibration evaluation (`pif bench calibration`): accuracy of the rig calibration on the
// synthetic tabletop (synth/): the spheres detected automatically in rendered frames (all nuisances
// on), fitted with the true camera and with the board-calibrated one, with the table plane from the
// spheres, from a board lying on the table, or with every radius known; the camera calibrated from
// chessboard and ChArUco views rendered by synth (RenderBoard, RenderTexturedBoard) through the
// same distorted camera.

#include <Eigen/Core>
#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "pif/util/status.h"

namespace pif {

// Options of the calibration evaluation.
struct CalibrationEvalOptions {
  int frames = 9;             // rendered frames of the static scene (median/max for detection)
  int stride = 60;            // path frames between two calibration frames (60: 2 s at 30 fps)
  int views = 15;             // chessboard views for the camera calibration
  int scale = 1;              // camera resolution multiplier over the default 640x480 scene
  uint64_t seed = 1;          // light path, sensor noise and board poses
  double board_noise = 0.01;  // board images: Gaussian noise sigma, fraction of full scale
  bool channel_clip = true;   // clipped-channel masks for the limb and reflection fits (as the CLI)
  bool sheen = true;          // the mirror's reflection fit takes up the table's sheen (as the CLI)
  std::string review;         // optional review PNG of the sphere fit (true camera)
  bool edge_offsets = false;  // CalibrationReport::edge_offsets: edge offsets per sector
  double edge_offsets_rim_reflectance = 0;  // > 0: those edges from the mirror-rim fit with this R

  // Names the violated rule (by its CLI flag) in `why`.
  bool Check(std::string* why) const;
};

// The worst errors over the spheres of one sphere calibration against the truth.
struct CalibrationErrors {
  double center_px = 0;      // image centre, px
  double center_mm = 0;      // 3-D centre, mm
  double radius_rel = 0;     // |r / r_true - 1| over the solved radii
  double normal_deg = 0;     // table normal, degrees (0 without a table)
  double center_std_mm = 0;  // reported 3-D centre std (sqrt of the covariance's trace), mm
};

// One sphere's figures ("spheres" in the JSON; runs as in CalibrationReport).
struct SphereFigures {
  std::string truth;                     // name of the matched truth sphere
  std::string kind;                      // kind as calibrated
  double center_px_err = 0;              // headline run: image centre error, px
  double center_mm_err = 0;              // headline run: 3-D centre error, mm
  double center_depth_mm_signed = 0;     // distance from the camera, fitted - true, mm
  double center_mm_err_radii_known = 0;  // every radius given, mm
  double center_px_err_board_plane = 0;  // the plane from the board on the table, px
  double center_mm_err_board_plane = 0;  // mm
  double center_px_err_board_plane_silhouette_only = 0;  // same, no reflection fit, px
  double center_mm_err_board_plane_silhouette_only = 0;  // mm
  bool reflection_fit = false;                           // board run: a reflection fit was used
  double reflection_std_px = 0;                          // board run: its image centre std, px
  double reflection_reflectance = 0;                     // board run: its fitted reflectance
  int reflection_frames = 0;                     // headline run: frames the reflection fit used...
  std::vector<int> reflection_disturbed_frames;  // ...and those left out as disturbed
  double center_px_err_mirror_rim = 0;           // mirror rim fit, px
  double center_mm_err_mirror_rim = 0;           // mm
  double center_px_err_board_plane_mirror_rim = 0;  // mirror rim fit, board plane, px
  double center_mm_err_board_plane_mirror_rim = 0;  // mm
  double radius_mm_board_plane = 0;                 // radius of the board run, mm
  double radius_mm = 0;                             // radius of the headline run, mm
  double true_radius_mm = 0;                        // mm
  double fit_rms_px = 0;                            // headline run's edge fit rms, px
  double edge_fraction = 0;                         // detection: search lines that found the edge
  double detect_vs_truth_outline_px = 0;  // detected outline centre against the truth's, px
  double detect_radius_px = 0;            // detected outline's semi-major axis, px
  double truth_radius_px = 0;             // true outline's semi-major axis, px
  double fit_vs_truth_outline_px = 0;     // fitted sphere's outline centre against truth, px

  // The JSON object of this sphere (keys in the contract's order).
  nlohmann::ordered_json ToJson() const;
};

// The camera from ChArUco views (keys *_charuco of the JSON).
struct CharucoFigures {
  int views_found = 0;                // views in which the board was detected
  int views_partial = 0;              // of them, views with some corners missing
  double corner_mean_err_px = 0;      // detected corners against the truth, px
  double corner_max_err_px = 0;       // px
  std::string error;                  // the calibration's failure; "" when it ran
  double focal_rel_err = 0;           // max |f / f_true - 1| over fx, fy
  double principal_point_err_px = 0;  // px
  double camera_rms_px = 0;           // reprojection rms, px
};

// Wall-clock times of the steps, seconds (the only figures that change from run to run).
struct CalibrationTimes {
  double render_s = 0, detect_s = 0, sphere_fit_s = 0, sphere_fit_s_board_plane = 0,
         sphere_fit_s_board_plane_silhouette_only = 0, camera_calib_s = 0, charuco_calib_s = 0;
};

// The figures of one calibration evaluation. Runs: headline (spheres' own plane, true camera),
// radii_known, board_plane (the plane from a board on the table), calibrated_camera (the camera
// from the chessboard views).
struct CalibrationReport {
  std::string data;                             // what was rendered
  CalibrationTimes times;                       // seconds
  std::vector<Eigen::Vector3d> light_in_table;  // per calibration frame, metres
  std::vector<std::string> hand_over;  // per frame: the sphere kind the hand is over, or ""
  int detect_candidates_dropped = 0;   // detected beyond the scene's sphere count
  int spheres_true = 0, spheres_found = 0, kinds_right = 0;  // detection
  std::vector<std::string> sphere_fit_notes;                 // headline run's notes
  std::vector<std::string> sphere_fit_notes_board_plane;     // board run's notes
  std::vector<SphereFigures> spheres;                        // per detected sphere
  double board_corner_max_err_px = 0;  // chessboard views: worst corner error, px
  int board_views_found = 0;           // chessboard views detected
  CalibrationErrors headline, radii_known, board_plane, calibrated_camera;  // per run
  double focal_rel_err = 0;                   // chessboard camera: max |f / f_true - 1|
  double principal_point_err_px = 0;          // chessboard camera, px
  double camera_rms_px = 0;                   // chessboard camera reprojection rms, px
  CharucoFigures charuco;                     // the ChArUco camera
  double plane_normal_std_deg = 0;            // headline run's table normal std as reported
  double sphere_fit_rms_px = 0;               // headline run's refinement rms, px
  std::string sphere_fit_report;              // headline run's one-line summary
  std::string sphere_fit_report_radii_known;  // radii-known run's
  std::string edge_offsets;  // CalibrationEvalOptions::edge_offsets' text; "" when off

  // The JSON of `pif bench calibration --json` (a contract: scripts parse its keys).
  nlohmann::ordered_json ToJson() const;
  // The text of `pif bench calibration`: one "key: value" line per JSON key (a contract too).
  std::string Table() const;
};

// Renders the scene and the board views, detects and calibrates, and scores every run against the
// truth. Fails when the options are invalid or a detection or calibration the figures need fails.
Status EvaluateCalibration(const CalibrationEvalOptions& options, CalibrationReport* report);

}  // namespace pif
