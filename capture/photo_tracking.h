#pragma once
// Tracking the light in a folder of photographs (the Highlight-RTI practice: stills with a handheld
// flash, a glossy black or chrome sphere in view; or a recorded sequence). The spheres come from a
// calibrated rig (perspective), or, for an unknown camera, from image circles (given, from a mask,
// or detected) under the orthographic model. Every image is read, linearised and tracked on its
// own; an unreadable image or one of another size is rejected with its reason and the others go on.

#include <Eigen/Core>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "calibration/rig.h"
#include "pif/util/status.h"
#include "tracker/tracker.h"

namespace pif {

// A sphere's image circle in a photograph (full-image pixels, x right, y down, 0-based).
struct ImageCircle {
  Eigen::Vector2d center_px = Eigen::Vector2d::Zero();
  double radius_px = 0;
};

// A photograph as the tracker reads it.
struct TrackerImage {
  std::vector<float> grey;  // normalised linear grey (max over channels; 1 = white), row-major
  int width = 0, height = 0;
  int bit_depth = 8;  // of the file: 8-bit files are sRGB-decoded, 16-bit taken as linear
};

// Reads one photograph for the tracker. kNotFound / kInvalidInput with one line naming the file.
Status ReadTrackerImage(const std::string& path, TrackerImage* image);

// Reads one image file into a TrackerImage; ReadTrackerImage is the reader without a rig.
using TrackerImageReader = std::function<Status(const std::string& path, TrackerImage* image)>;

// A reader through a calibrated rig's radiometry (capture/frame_radiometry.h, as the chain and
// the live session read frames): black level removed, the response inverted, the maximum over
// channels. 8- or 16-bit PNG/TIFF/JPEG; kInvalidInput for a response that does not invert.
TrackerImageReader RigRadiometryReader(const Response& response);

// The image files (png, jpg, jpeg, tif, tiff; any case) of a folder in name order, leaving out
// `exclude` (a mask stored beside the photographs). kNotFound for a missing folder, kInvalidInput
// for one without images.
Status ListPhotographs(const std::string& folder, const std::string& exclude,
                       std::vector<std::string>* files);

// The tracker setup of an unknown camera: an orthographic camera looking straight at spheres of
// the given image circles. Throws std::invalid_argument for a circle with radius <= 0.
TrackerSetup OrthographicSetup(int width_px, int height_px,
                               const std::vector<ImageCircle>& circles);

// The tracker setup of a calibrated rig: its camera and its chrome and glossy black spheres.
// kInvalidInput when the rig has none or its camera's size differs from width x height.
Status RigSetup(const Rig& rig, int width_px, int height_px, TrackerSetup* setup);

// The sphere circle marked by a mask image (white pixels): the centroid and the radius of a disc
// of the same area. kInvalidInput for a mask of another size or with fewer than 20 pixels.
Status CircleFromMask(const std::string& path, int width_px, int height_px, ImageCircle* circle);

// The tracker options for photographs of `bit_depth` in `mode`; for 8-bit (lossy, sRGB) files a
// clip level at code 250 (JPEG ringing keeps a saturated core between 250 and 255).
TrackerOptions PhotoTrackerOptions(TrackMode mode, int bit_depth);

// One photograph's outcome.
struct PhotoTrack {
  std::string file;    // path as given
  bool read = false;   // false: unreadable or of another size (`reason` says which)
  std::string reason;  // why rejected (empty when accepted)
  FrameTrack track;    // valid when read
  bool accepted() const { return read && track.accepted; }
};

// Called after each photograph with its image (empty when unread) and outcome; for a review.
using PhotoTrackCallback = std::function<void(const TrackerImage&, const PhotoTrack&)>;

// Tracks `files` in order with one tracker (stills: each on its own). The first file's size, or
// the setup camera's, is the size every image must have. `read` null: ReadTrackerImage.
std::vector<PhotoTrack> TrackPhotographs(const std::vector<std::string>& files, Tracker* tracker,
                                         const PhotoTrackCallback& on_image = nullptr,
                                         const TrackerImageReader& read = nullptr);

}  // namespace pif
