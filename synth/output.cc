#include "synth/output.h"

#include <OpenEXR/ImfChannelList.h>
#include <OpenEXR/ImfFrameBuffer.h>
#include <OpenEXR/ImfHeader.h>
#include <OpenEXR/ImfOutputFile.h>
#include <OpenEXR/ImfStdIO.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <mutex>
#include <nlohmann/json.hpp>

#include "pif/io/atomic_file.h"
#include "pif/util/progress.h"
#include "pif/util/random.h"
#include "synth/scene_json.h"

namespace pif {

Status EncodeExr(const PlanarImage& image, const std::vector<std::string>& channels,
                 std::string* bytes) {
  if (static_cast<int>(channels.size()) != image.planes())
    return Status::InvalidInput("EXR channel names must match the image planes");
  try {
    Imf::Header header(image.width(), image.height());
    header.compression() = Imf::ZIP_COMPRESSION;
    Imf::FrameBuffer fb;
    for (int p = 0; p < image.planes(); ++p) {
      header.channels().insert(channels[p], Imf::Channel(Imf::FLOAT));
      fb.insert(channels[p], Imf::Slice(Imf::FLOAT, (char*)image.plane(p), sizeof(float),
                                        sizeof(float) * image.width()));
    }
    Imf::StdOSStream stream;
    {
      Imf::OutputFile file(stream, header);
      file.setFrameBuffer(fb);
      file.writePixels(image.height());
    }
    *bytes = stream.str();
  } catch (const std::exception& e) {
    return Status::Internal(std::string("EXR encoding failed: ") + e.what());
  }
  return Status::Ok();
}

Status EncodeFrameExr(const Frame& frame, std::string* bytes) {
  PlanarImage image(frame.width, frame.height, frame.channels);
  for (size_t i = 0; i < frame.pixels.size(); ++i) image.data()[i] = frame.pixels[i];
  return EncodeExr(
      image,
      frame.channels == 3 ? std::vector<std::string>{"R", "G", "B"} : std::vector<std::string>{"Y"},
      bytes);
}

bool CaptureWriteOptions::Check(std::string* why) const {
  if (out_dir.empty()) {
    *why = "--out must name a folder";
    return false;
  }
  if (format != "png" && format != "exr") {
    *why = "--format must be png or exr";
    return false;
  }
  if (threads < 0) {
    *why = "--threads must be >= 0";
    return false;
  }
  return true;
}

namespace {

std::string FrameName(int i, const std::string& ext) {
  char name[64];
  std::snprintf(name, sizeof(name), "frame_%04d.%s", i, ext.c_str());
  return name;
}

Status WriteMaps(const Renderer& renderer, const std::string& dir) {
  std::string bytes;
  Status st = EncodeExr(renderer.depth(), {"Z"}, &bytes);
  if (st.ok()) st = WriteFileAtomically(dir + "/depth.exr", bytes);
  if (st.ok()) st = EncodeExr(renderer.normals(), {"X", "Y", "Z"}, &bytes);
  if (st.ok()) st = WriteFileAtomically(dir + "/normals.exr", bytes);
  return st;
}

}  // namespace

Status WriteBoardViews(const Camera& camera, int views, uint64_t seed, const std::string& out_dir,
                       bool quiet) {
  std::error_code ec;
  std::filesystem::create_directories(out_dir, ec);
  if (ec) return Status::IoError("cannot create folder " + out_dir + ": " + ec.message());
  const Chessboard board;
  Rng rng(seed ^ 0xB0A4Dull);
  nlohmann::json j;
  j["format"] = "pif-synth-board/1";
  j["camera"] = CameraToJson(camera);
  j["board"] = {{"squares_x", board.grid.cols + 1},
                {"squares_y", board.grid.rows + 1},
                {"square_m", board.grid.square_m},
                {"inner_corners_x", board.grid.cols},
                {"inner_corners_y", board.grid.rows}};
  j["views"] = nlohmann::json::array();
  ProgressReporter progress("board", views, quiet);
  for (int v = 0; v < views; ++v) {
    const double distance = rng.Uniform(0.3, 0.6);
    const Eigen::Isometry3d pose =
        PlaceBoard(board, distance, rng.Uniform(-0.5, 0.5), rng.Uniform(-0.5, 0.5),
                   rng.Uniform(-0.08, 0.08) * distance, rng.Uniform(-0.06, 0.06) * distance);
    const RenderedBoard view = RenderBoard(camera, board, pose);
    Frame f;
    f.width = camera.width_px;
    f.height = camera.height_px;
    f.channels = 1;
    f.bit_depth = 16;
    for (float value : view.radiance.data())
      f.pixels.push_back(
          static_cast<uint16_t>(std::lround(std::clamp(value, 0.0f, 1.0f) * 65535.0f)));
    char name[64];
    std::snprintf(name, sizeof(name), "board_%04d.png", v);
    std::string bytes;
    Status st = EncodeFramePng(f, &bytes);
    if (st.ok()) st = WriteFileAtomically(out_dir + "/" + name, bytes);
    if (!st.ok()) return st;
    nlohmann::json corners = nlohmann::json::array();
    for (const Eigen::Vector2d& c : view.corners_px) corners.push_back({c.x(), c.y()});
    nlohmann::json m = nlohmann::json::array();
    for (int r = 0; r < 4; ++r)
      m.push_back(
          {pose.matrix()(r, 0), pose.matrix()(r, 1), pose.matrix()(r, 2), pose.matrix()(r, 3)});
    j["views"].push_back({{"file", name}, {"cam_from_board", m}, {"corners_px", corners}});
    progress.Update();
  }
  progress.Done();
  return WriteFileAtomically(out_dir + "/board.json", j.dump(1));
}

Status WriteCapture(const SyntheticCapture& capture, const CaptureWriteOptions& options) {
  std::string why;
  if (!options.Check(&why)) return Status::InvalidInput(why);
  std::error_code ec;
  std::filesystem::create_directories(options.out_dir, ec);
  if (ec) return Status::IoError("cannot create folder " + options.out_dir + ": " + ec.message());
  ProgressReporter progress("render", capture.frames(), options.quiet);
  std::mutex mutex;
  Status first_error;
  ParallelFor(capture.frames(), options.threads, [&](int i) {
    const Frame frame = capture.RenderFrame(i);
    std::string bytes;
    Status st =
        options.format == "png" ? EncodeFramePng(frame, &bytes) : EncodeFrameExr(frame, &bytes);
    if (st.ok())
      st = WriteFileAtomically(options.out_dir + "/" + FrameName(i, options.format), bytes);
    std::lock_guard<std::mutex> lock(mutex);
    if (!st.ok() && first_error.ok()) first_error = st;
    progress.Update();
  });
  progress.Done();
  if (!first_error.ok()) return first_error;
  // The calibration frames a user takes once per session: lens capped, and the spotlight off.
  for (int i = 0; i < kCaptureCalibrationFrames && first_error.ok(); ++i) {
    for (const bool dark : {true, false}) {
      const Frame frame = dark ? capture.RenderDarkFrame(i) : capture.RenderAmbientFrame(i);
      std::string bytes;
      Status st =
          options.format == "png" ? EncodeFramePng(frame, &bytes) : EncodeFrameExr(frame, &bytes);
      char name[64];
      std::snprintf(name, sizeof(name), "%s_%04d.%s", dark ? "dark" : "ambient", i,
                    options.format.c_str());
      if (st.ok()) {
        std::error_code ec;
        std::filesystem::create_directories(options.out_dir + "/calibration", ec);
        st = WriteFileAtomically(options.out_dir + "/calibration/" + name, bytes);
      }
      if (!st.ok()) return st;
    }
  }
  Status st = WriteMaps(capture.renderer(), options.out_dir);
  if (!st.ok()) return st;
  nlohmann::json truth = TruthToJson(capture.Truth());
  truth["seed"] = capture.seed();
  truth["frame_format"] = options.format;
  truth["bit_depth"] = capture.scene().sensor.bit_depth;
  truth["png_msb_aligned"] = options.format == "png";
  truth["bayer"] = capture.scene().nuisances.bayer ? capture.scene().sensor.bayer : "";
  truth["depth_file"] = "depth.exr";
  truth["normals_file"] = "normals.exr";
  truth["dark_frames"] = kCaptureCalibrationFrames;  // calibration/dark_NNNN: lens capped
  truth["ambient_frames"] =
      kCaptureCalibrationFrames;  // calibration/ambient_NNNN: the spotlight off
  for (auto& f : truth["frames"]) f["file"] = FrameName(f["index"].get<int>(), options.format);
  st = WriteFileAtomically(options.out_dir + "/truth.json", truth.dump(1));
  if (!st.ok()) return st;
  return WriteFileAtomically(options.out_dir + "/scene.json", SceneToJson(capture.scene()).dump(2));
}

}  // namespace pif
