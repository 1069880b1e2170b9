#pragma once
// The capture's frame sources by spec: `v4l2:/dev/videoN`, `libcamera:ID`, `video:FILE`,
// `images:DIR` (the synthetic camera, `synthetic[:SCENE.json]`, is opened by the command layer,
// which knows synth/). Recorded captures: a folder of stills in name order, or a video file.
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "pif/io/frame_source.h"
#include "pif/util/status.h"

namespace pif {

// A source spec split: kind ("v4l2", "libcamera", "video", "images", "synthetic") and argument.
struct SourceSpec {
  std::string kind;
  std::string arg;  // device, camera id, file, folder or scene (may be empty)
};

// Parses `spec`; InvalidInput naming the kinds for one that names nothing.
Status ParseSourceSpec(const std::string& spec, SourceSpec* out);

// Settings a camera source is opened with (what the session locks and records).
struct CameraSettings {
  int width = 0, height = 0;  // requested size, pixels (0: the rig's)
  double fps = 30;            // requested frame rate
  double exposure_s = 0.01;   // locked exposure, seconds
  double gain = 0;            // locked gain (device units; libcamera: analogue gain, 0 = 1)
  bool allow_mjpeg = false;   // V4L2: accept a lossy MJPEG stream
};

// A folder of stills (PNG, TIFF, JPEG, PPM/PGM) in name order, as 8- or 16-bit frames.
class ImageFolderSource : public FrameSource {
 public:
  // NotFound/InvalidInput for a missing folder or one with no image.
  static Status Open(const std::string& dir, std::unique_ptr<FrameSource>* out);
  Status Next(Frame* frame, bool* end_of_stream) override;
  std::string Describe() const override;

 private:
  std::string dir_;
  std::vector<std::string> files_;
  size_t next_ = 0;
};

// Opens the source a spec names (synthetic excepted). `controls` (may be null) receives what a
// camera reported of its locked controls. Usage errors are InvalidInput; a missing or failing
// device is DeviceError.
Status OpenFrameSource(const SourceSpec& spec, const CameraSettings& settings,
                       std::unique_ptr<FrameSource>* out,
                       std::map<std::string, std::string>* controls = nullptr);

}  // namespace pif
