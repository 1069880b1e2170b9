#pragma once
// Writing a synthetic capture to a folder: frames as 16-bit PNG (OpenCV) or EXR (OpenEXR), depth
// and normal maps as EXR, truth.json and scene.json; every file written atomically.

#include <string>
#include <vector>

#include "pif/image.h"
#include "pif/io/frame_file.h"
#include "pif/io/frame_source.h"
#include "pif/util/status.h"
#include "synth/board.h"
#include "synth/synthetic_source.h"

namespace pif {

// Encodes float planes as an EXR with the given channel names (FLOAT, ZIP compression).
Status EncodeExr(const PlanarImage& image, const std::vector<std::string>& channels,
                 std::string* bytes);
// Encodes a frame's values (as floats, not rescaled) as an EXR: R, G, B or Y.
Status EncodeFrameExr(const Frame& frame, std::string* bytes);

// Dark and ambient frames WriteCapture() writes into calibration/.
constexpr int kCaptureCalibrationFrames = 4;

// How WriteCapture() writes.
struct CaptureWriteOptions {
  std::string out_dir;         // folder, created if missing
  std::string format = "png";  // frames as "png" (16-bit) or "exr"
  int threads = 0;             // render threads (0: hardware concurrency)
  bool quiet = false;          // no progress lines

  // Names the violated rule in `why`.
  bool Check(std::string* why) const;
};

// Renders `views` chessboard views at poses drawn from `seed` (distance 0.3-0.6 m, tilts up to
// 0.5 rad, centred within the image) through `camera`, writes board_NNNN.png (16-bit, radiance x
// 65535) and board.json {camera, board, views[] {file, cam_from_board, corners_px}} into out_dir.
Status WriteBoardViews(const Camera& camera, int views, uint64_t seed, const std::string& out_dir,
                       bool quiet);

// Renders every frame of the capture and writes frame_NNNN.png|exr, four dark frames
// calibration/dark_NNNN (lens capped) and four ambient frames calibration/ambient_NNNN (the
// spotlight off; in their own folder, so the capture folder holds only the frames), depth.exr (Z,
// metres, camera z), normals.exr (X, Y, Z, camera frame), truth.json and scene.json into
// options.out_dir.
Status WriteCapture(const SyntheticCapture& capture, const CaptureWriteOptions& options);

}  // namespace pif
