#pragma once
// The tracker bench's estimated rig: what the calibration stage (capture/chain_calibrate.h) makes
// of the same synthetic capture, so the bench reports the tracker fed by the previous stage next
// to the tracker fed by the truth.
#include <string>

#include "eval/tracker_variants.h"
#include "pif/util/status.h"
#include "synth/synthetic_source.h"

namespace pif {

// How the estimated rig came out.
struct EstimatedRigReport {
  double seconds = 0;                   // the whole calibration, wall clock
  double camera_rms_px = 0;             // the board calibration's reprojection rms
  int board_views_used = 0;             // of the views rendered
  double sphere_center_mm_err_max = 0;  // highlight spheres: fitted centre against the truth
  double fx_rel_err = 0;                // |fx - fx_true| / fx_true
};

// Calibrates the rig of `capture` as a user would, nothing taken from the truth: the camera from
// `board_views` chessboard views, the black level from four dark frames (both through files in a
// temporary folder, removed after), the spheres and the table from the first 40 frames
// (FrameToGray, the live session's route), with the radii and kinds the person who set up the rig
// knows. Keeps the first `spheres` chrome or glossy black spheres left to right, as the tracker
// bench uses.
Status EstimateTrackerBenchRig(const SyntheticCapture& capture, int board_views, int spheres,
                               int threads, TrackerBenchRig* rig, EstimatedRigReport* report);

}  // namespace pif
