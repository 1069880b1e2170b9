#pragma once
// What the person holding the light sees during `pif capture`: a progress line on the terminal
// (accepted, rejected by reason, the largest gap and where it is, the rate), and, with a display,
// an OpenCV window with the camera image, the current light and the hemisphere of covered and
// missing directions.
#include <Eigen/Core>
#include <memory>
#include <string>

#include "apps/view_plugin.h"
#include "capture/capture_session.h"
#include "pif/io/frame_source.h"
#include "pif/util/status.h"

namespace pif {

// One line of progress, e.g. "212 frames, 48 accepted, 160 rejected (within 3 deg of a held
// light 150, ...), 0 dropped, largest gap 31.5 deg at azimuth 120, elevation 40 deg, 29.7 fps".
std::string ProgressLine(const CaptureProgress& p);

// The live window (OpenCV highgui, in the view plugin). Show() is called from the thread that
// created it.
class CaptureWindow {
 public:
  // False when no display is available (then the session runs headless).
  static bool DisplayAvailable();
  CaptureWindow();
  ~CaptureWindow();
  // Loads the view plugin and opens the window; NotFound without the plugin. Before Show().
  Status Open();
  // Draws the last frame (tone-mapped, scaled to at most 960 px wide) beside the hemisphere of
  // held directions (equal-area), the current light and the largest gap. Returns false when the
  // person closed the window or pressed q / Esc.
  bool Show(const Frame& frame, const CaptureProgress& progress,
            const std::vector<Eigen::Vector3d>& held);

 private:
  std::string name_;
  PifViewShowFn show_ = nullptr;  // the plugin's, after Open()
  PifViewCloseFn close_ = nullptr;
};

}  // namespace pif
