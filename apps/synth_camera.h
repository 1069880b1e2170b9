#pragma once
// The calibration Camera of a synth CameraModel: the glue between two layers that do not know each
// other (the bench, tests).

#include "calibration/board.h"
#include "calibration/camera.h"
#include "synth/board.h"
#include "synth/camera_model.h"

namespace pif {

// The same intrinsics and distortion as the synth camera, no uncertainty.
inline Camera CameraFromSynth(const CameraModel& m) {
  Camera c;
  c.width_px = m.width, c.height_px = m.height;
  c.fx_px = m.fx, c.fy_px = m.fy, c.cx_px = m.cx, c.cy_px = m.cy;
  c.distortion = {m.k1, m.k2, m.p1, m.p2, m.k3};
  return c;
}

// The calibration board description of the chessboard synth renders: its inner corners (synth
// counts squares) and square side.
inline BoardSpec BoardSpecOfChessboard(const Chessboard& chess) {
  BoardSpec spec;
  spec.cols = chess.squares_x - 1, spec.rows = chess.squares_y - 1;
  spec.square_m = chess.square_m;
  return spec;
}

}  // namespace pif
