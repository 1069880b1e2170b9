#pragma once
// The end-to-end score of a relightable dataset of the synthetic rig: the dataset relit at
// held-out light directions (not the capture's) and compared with the renderer's true plenoptic
// function (Renderer::RenderDirectional) at the same directions. Used by `pif run` and
// `pif bench pipeline`.
#include <Eigen/Core>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "calibration/rig.h"
#include "capture/light_log.h"
#include "capture/near_light_sh.h"
#include "pif/image.h"
#include "pif/util/angle.h"
#include "pif/util/process_stats.h"
#include "pif/util/status.h"
#include "synth/synthetic_source.h"

namespace pif {

// The rig as the truth has it: camera, table, every sphere with its kind, the sensor's black level.
Rig TruthRigOf(const SyntheticCapture& capture);

// The scene's centre: the table point seen at the image centre (truth), table frame.
Eigen::Vector3d SceneCentreInTable(const SyntheticCapture& capture);

// Held-out light directions in the true table frame: half inside the region the capture
// covered, half outside it, by the angle to the nearest captured direction.
struct HeldOutLights {
  std::vector<Eigen::Vector3d> dirs_in_table;  // unit
  std::vector<bool> covered;                   // inside the covered region
  std::vector<double> nearest_deg;             // angle to the nearest captured direction
};

// Angles (degrees) that split covered from uncovered candidates.
constexpr double kCoveredMaxDeg = 5.0;     // covered: the nearest captured direction within 5 deg
constexpr double kCoveredMinDeg = 1.5;     // (and not on top of one: 1.5 deg away at least)
constexpr double kUncoveredMinDeg = 15.0;  // uncovered: none within 15 deg
constexpr double kMinElevationDeg = 10.0;  // every held-out light this high over the table

// Chooses `per_group` covered and `per_group` uncovered directions from a Fibonacci set over the
// upper hemisphere, spread by farthest-point sampling (deterministic).
HeldOutLights ChooseHeldOutLights(const std::vector<Eigen::Vector3d>& captured_in_table,
                                  int per_group);

// The true renders at the held-out directions and the display white (99th percentile).
struct TruthRenders {
  std::vector<PlanarImage> images;
  double white = 1;
};
TruthRenders RenderTruth(const SyntheticCapture& capture, const HeldOutLights& lights, int threads);

// How close a dataset's relit images come to the truth.
struct RelitScore {
  double psnr_db = 0, psnr_min_db = 0, psnr_covered_db = 0, psnr_uncovered_db = 0;
  double gain = 0;                   // the one exposure gain for all images (least squares)
  std::vector<double> per_light_db;  // per held-out light
};

// Relights `maps` (coefficients in their light frame; `maps_from_table` turns a true table-frame
// direction into it) at every held-out direction and scores it against `truth`: one linear gain
// g = sum(t r) / sum(r^2) over the covered lights' images (the dataset's unit is relative to the
// light's unknown power, and defined only where the capture sampled; the same g then scales the
// uncovered lights too), then 8-bit sRGB of value / white (clamped) and the
// PSNR per image and per group (from the group's mean squared error). Pixels outside `mask`
// (1 = fitted; empty: all) are relit as 0, as a viewer shows them.
RelitScore ScoreRelit(const ShMaps& maps, const std::vector<uint8_t>& mask,
                      const Eigen::Matrix3d& maps_from_table, const HeldOutLights& lights,
                      const TruthRenders& truth);

// The q-quantile of `v` (nearest rank); -1 when empty.
double Quantile(std::vector<double> v, double q);

// The oracle row: the same fit as the build's from true directional renders at the capture's true
// light directions (from `centre`, table frame), scored like the dataset: what the model can do
// with a perfect capture.
RelitScore OracleScore(const SyntheticCapture& capture, const Eigen::Vector3d& centre,
                       const HeldOutLights& held, const TruthRenders& truth,
                       const NearLightShOptions& fit);

// The tracker's directions against the truth for the accepted frames of a light log: from the
// scene's centre (the position minus the centre when the frame has one), in degrees.
struct TrackerDirErrors {
  std::vector<double> deg;                        // per accepted frame
  std::vector<Eigen::Vector3d> tracked_in_table;  // unit, true table frame
  std::vector<Eigen::Vector3d> true_in_table;     // unit, true table frame
  double median_deg = -1, p95_deg = -1;
};
TrackerDirErrors TrackerDirErrorsOf(const SyntheticCapture& capture,
                                    const Eigen::Vector3d& centre_in_table, const LightLog& log);

// A child process's run: its exit code, wall time, peak resident memory and what it printed.
struct ChildRun {
  int exit_code = -1;  // -1: killed by a signal
  double wall_s = 0;   // from spawn to exit (its memory: ask it, see PeakRssMb)
  std::string stdout_text;
};

// Runs `argv` (argv[0] a path, no shell) with its stdout in a temporary file; IoError when it
// cannot start. The exit code is the caller's to judge.
Status RunChildProcess(const std::vector<std::string>& argv, ChildRun* run);

// The path of this process's executable (/proc/self/exe), empty where unknown.
std::string SelfExecutablePath();

}  // namespace pif
