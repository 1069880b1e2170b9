#pragma once
// What the person holding the light sees during `pif capture`: a progress line on the terminal
// (accepted, rejected by reason, the largest gap and where it is, the rate), and, with a display,
// an OpenCV window with the camera image, the current light and the hemisphere of covered and
// missing directions.
#include <Eigen/Core>
#include <memory>
#include <string>

#include "capture/capture_session.h"
#include "pif/io/frame_source.h"

namespace pif {

// One line of progress, e.g. "212 frames, 48 accepted, 160 rejected (within 3 deg of a held
// light 150, ...), 0 dropped, largest gap 31.5 deg at azimuth 120, elevation 40 deg, 29.7 fps".
std::string ProgressLine(const CaptureProgress& p);

// The live window (OpenCV highgui). Show() is called from the thread that created it.
class CaptureWindow {
 public:
  // False when no display is available (then the session runs headless).
  static bool DisplayAvailable();
  CaptureWindow();
  ~CaptureWindow();
  // Draws the last frame (tone-mapped, scaled to at most 960 px wide) beside the hemisphere of
  // held directions (equal-area), the current light and the largest gap. Returns false when the
  // person closed the window or pressed q / Esc.
  bool Show(const Frame& frame, const CaptureProgress& progress,
            const std::vector<Eigen::Vector3d>& held);

 private:
  std::string name_;
};

}  // namespace pif
