#pragma once
// The calibration Camera of a synth CameraModel: the glue between two layers that do not know each
// other (the bench, tests).

#include "calibration/camera.h"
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

}  // namespace pif
