#pragma once
// The chain's calibration stage, once per rig, typed: the camera from chessboard or ChArUco views,
// the black level from dark frames, the spheres and the table plane from frames of the static
// scene. `pif calibrate camera|spheres|response` wrap these; `pif run` calls them directly.
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "calibration/board/board.h"
#include "calibration/rig.h"
#include "calibration/spheres/sphere_calibration.h"
#include "calibration/spheres/sphere_detect.h"
#include "pif/util/status.h"

namespace pif {

// Reads grey frames (0..1 floats) of one size, each checked for a usable exposure; with `clipped`
// also where a colour channel clipped (ReadGrayImage). One line naming the file on failure.
Status ReadGrayFrames(const std::vector<std::string>& paths, std::vector<cv::Mat>* frames,
                      std::vector<cv::Mat>* clipped = nullptr);

// What the camera calibration did with each board view (indices into the views given).
struct BoardViewsReport {
  struct View {
    int index = 0;       // into the views
    double rms_px = 0;   // the view's reprojection rms
    size_t corners = 0;  // corners detected
  };
  std::vector<View> used;      // views in the solve
  std::vector<int> rejected;   // views the solve left out (their residual)
  std::vector<int> not_found;  // views where no board was detected
};

// Detects the board in every grey view (0..1 floats, one size; `names` label the views in
// messages) and calibrates the camera. InvalidInput when the sizes differ or no view shows it.
Status CalibrateCameraFromViews(const std::vector<cv::Mat>& gray,
                                const std::vector<std::string>& names, const BoardSpec& board,
                                const CameraCalibrationOptions& options,
                                CameraCalibrationResult* result, BoardViewsReport* report);

// CalibrateCameraFromViews on grey images read from files (ReadGrayImage).
Status CalibrateCameraFromFiles(const std::vector<std::string>& paths, const BoardSpec& board,
                                const CameraCalibrationOptions& options,
                                CameraCalibrationResult* result, BoardViewsReport* report);

// The black level of `response` from dark frames (lens capped) read raw from files.
Status CalibrateBlackLevelFromFiles(const std::vector<std::string>& dark_paths, Response* response);

// Options of the sphere stage.
struct RigSpheresOptions {
  std::vector<double> radius_m;    // one for all, or one per sphere left to right; 0: unknown
  std::vector<std::string> kinds;  // kinds left to right (SphereKindName); empty: detected
  int spheres = 0;                 // spheres the scene holds; 0: from radius_m/kinds if > 1
  cv::Mat mask;                    // CV_8U, non-zero around each sphere; empty: the whole frame
  bool keep_table = false;         // hold the rig's table plane fixed
  SphereDetectOptions detect;      // detection
  SphereCalibrationOptions fit;    // edges and refinement
};

// What the sphere stage found besides the rig.
struct RigSpheresResult {
  SphereCalibration calibration;  // the fit, its notes and reflection fits
  int dropped = 0;                // weaker candidates left out (more than `spheres`)
};

// Detects and locates the spheres (and the table plane unless kept) in grey frames of the static
// scene (`clipped` as ReadGrayFrames gives, may be empty) with the rig's camera and response;
// writes rig->spheres and rig->table. InvalidInput for options that disagree with what was found.
Status CalibrateRigSpheres(const std::vector<cv::Mat>& frames, const std::vector<cv::Mat>& clipped,
                           const RigSpheresOptions& options, Rig* rig, RigSpheresResult* result);

}  // namespace pif
