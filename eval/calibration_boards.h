#pragma once
// The board views of the calibration evaluation (eval/calibration_eval.h), rendered by synth
// (RenderBoard, RenderTexturedBoard) at random poses (synth RandomBoardPose) and detected as a
// user's camera would see them: 8-bit with Gaussian noise.

#include <opencv2/core/mat.hpp>
#include <optional>

#include "calibration/board/board.h"
#include "calibration/board/table_plane.h"
#include "eval/calibration_eval.h"
#include "pif/util/random.h"
#include "synth/truth.h"

namespace pif {

// A synth board view as an 8-bit camera image: radiance scaled so `white` is 85 % of full scale,
// Gaussian noise of `noise` (fraction of full scale), quantised.
cv::Mat BoardImage(const PlanarImage& radiance, double white, double noise, Rng* rng);

// The table plane from one view of the synth chessboard lying face up on the table (its inner
// corners centred on the table's origin), detected in an 8-bit noisy image, posed by PnP with
// `camera`; nullopt when the board is not found.
std::optional<Plane> PlaneFromBoardOnTable(const Camera& camera, const SceneTruth& truth,
                                           double noise, Rng* rng);

// The camera calibrated from `views` chessboard views at random poses fully in view (seeded by
// `seed`); fills the board figures of `report` (corner error, views found).
Status ChessboardCamera(const SceneTruth& truth, int views, double noise, uint64_t seed,
                        CameraCalibrationResult* result, CalibrationReport* report);

// The camera from ChArUco views (OpenCV's board drawn at 8 texels/mm, rendered through the true
// camera at poses that leave up to half the board outside the image, 8-bit with `noise`).
CharucoFigures CharucoCamera(const SceneTruth& truth, int views, double noise, uint64_t seed);

}  // namespace pif
