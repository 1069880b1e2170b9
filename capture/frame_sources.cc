#include "capture/frame_sources.h"

#include <algorithm>
#include <filesystem>
#include <opencv2/core.hpp>
#include <utility>

#include "capture/frame_radiometry.h"
#include "capture/libcamera_source.h"
#include "capture/plugin.h"
#include "capture/v4l2_source.h"
#include "capture/video_plugin.h"
#include "pif/io/frame_file.h"

namespace pif {
namespace {

namespace fs = std::filesystem;

bool IsImageFile(const fs::path& p) {
  std::string ext = p.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), ::tolower);
  for (const char* e : {".png", ".tif", ".tiff", ".jpg", ".jpeg", ".ppm", ".pgm"})
    if (ext == e) return true;
  return false;
}

// A video file through OpenCV videoio in the video plugin (8-bit frames; a lossy codec is no
// radiometric record, said in Describe()).
class VideoFileSource : public FrameSource {
 public:
  explicit VideoFileSource(std::string path) : path_(std::move(path)) {}
  ~VideoFileSource() override {
    if (video_) close_(video_);
  }
  Status Open() {
    if (!fs::exists(path_)) return Status::NotFound(path_ + ": no such video file");
    void *open = nullptr, *read = nullptr, *close = nullptr;
    if (Status s = LoadPluginSymbols(
            "video",
            {{"pif_video_open", &open}, {"pif_video_read", &read}, {"pif_video_close", &close}});
        !s.ok())
      return Status(s.code(), path_ + ": video files need " + s.message());
    read_ = reinterpret_cast<PifVideoReadFn>(read);
    close_ = reinterpret_cast<PifVideoCloseFn>(close);
    video_ = reinterpret_cast<PifVideoOpenFn>(open)(path_.c_str(), &fps_);
    if (!video_)
      return Status::InvalidInput(path_ + ": OpenCV's FFmpeg backend cannot decode this video");
    return Status::Ok();
  }
  Status Next(Frame* frame, bool* end_of_stream) override {
    cv::Mat bgr;
    double position_ms = 0;
    if (!read_(video_, &bgr, &position_ms)) return *end_of_stream = true, Status::Ok();
    if (bgr.depth() != CV_8U || (bgr.channels() != 3 && bgr.channels() != 1))
      return Status::InvalidInput(path_ + ": want 8-bit grey or colour video frames");
    frame->width = bgr.cols, frame->height = bgr.rows, frame->channels = bgr.channels();
    frame->bit_depth = 8;
    frame->bayer.clear();
    frame->index = index_++;
    frame->timestamp_s = position_ms / 1000;
    frame->exposure_s = 0;
    frame->pixels.resize(frame->plane_size() * frame->channels);
    for (int y = 0; y < bgr.rows; ++y) {
      const uint8_t* row = bgr.ptr<uint8_t>(y);
      for (int x = 0; x < bgr.cols; ++x)
        for (int c = 0; c < frame->channels; ++c) {
          const int in_c = frame->channels == 3 ? 2 - c : 0;  // OpenCV stores BGR
          frame->pixels[c * frame->plane_size() + static_cast<size_t>(y) * bgr.cols + x] =
              row[x * frame->channels + in_c];
        }
    }
    return Status::Ok();
  }
  std::string Describe() const override {
    return "video: " + path_ + " (" + std::to_string(fps_) + " fps, 8-bit decoded frames)";
  }

 private:
  std::string path_;
  void* video_ = nullptr;  // the plugin's decoder
  PifVideoReadFn read_ = nullptr;
  PifVideoCloseFn close_ = nullptr;
  double fps_ = 0;
  int64_t index_ = 0;
};

Status OpenV4l2(const std::string& device, const CameraSettings& settings,
                std::unique_ptr<FrameSource>* out, std::map<std::string, std::string>* controls) {
  V4l2Options o;
  o.device = device;
  if (settings.width > 0) o.width = settings.width, o.height = settings.height;
  o.fps = settings.fps;
  o.exposure_s = settings.exposure_s;
  o.gain = static_cast<int>(settings.gain);
  o.allow_mjpeg = settings.allow_mjpeg;
  std::string why;
  if (!o.Check(&why)) return Status::InvalidInput("v4l2: " + why);
  auto source = std::make_unique<V4l2Source>(o);
  if (Status s = source->Open(); !s.ok()) return s;
  if (Status s = source->Start(); !s.ok()) return s;
  if (controls) *controls = source->controls();
  *out = std::move(source);
  return Status::Ok();
}

}  // namespace

Status ParseSourceSpec(const std::string& spec, SourceSpec* out) {
  const size_t colon = spec.find(':');
  out->kind = spec.substr(0, colon);
  out->arg = colon == std::string::npos ? "" : spec.substr(colon + 1);
  const std::string kinds =
      "v4l2:/dev/videoN, libcamera:ID, video:FILE, images:DIR or synthetic[:SCENE.json]";
  for (const char* k : {"v4l2", "libcamera", "video", "images", "synthetic"})
    if (out->kind == k) {
      const bool needs_arg = out->kind == "v4l2" || out->kind == "video" || out->kind == "images";
      if (needs_arg && out->arg.empty())
        return Status::InvalidInput("--source " + spec + " names nothing: give " + out->kind +
                                    (out->kind == "v4l2"    ? ":/dev/videoN"
                                     : out->kind == "video" ? ":FILE"
                                                            : ":DIR"));
      return Status::Ok();
    }
  return Status::InvalidInput("--source '" + spec + "' is no source: give " + kinds);
}

Status ImageFolderSource::Open(const std::string& dir, std::unique_ptr<FrameSource>* out) {
  if (!fs::is_directory(dir)) return Status::NotFound(dir + ": no such folder of images");
  auto s = std::unique_ptr<ImageFolderSource>(new ImageFolderSource());
  s->dir_ = dir;
  for (const fs::directory_entry& e : fs::directory_iterator(dir))
    if (e.is_regular_file() && IsImageFile(e.path())) s->files_.push_back(e.path().string());
  std::sort(s->files_.begin(), s->files_.end());
  if (s->files_.empty())
    return Status::InvalidInput(dir + " holds no image (PNG, TIFF, JPEG, PNM)");
  *out = std::move(s);
  return Status::Ok();
}

Status ImageFolderSource::Next(Frame* frame, bool* end_of_stream) {
  if (next_ >= files_.size()) return *end_of_stream = true, Status::Ok();
  if (Status s = ReadFrameFile(files_[next_], frame); !s.ok()) return s;
  frame->index = static_cast<int64_t>(next_++);
  frame->timestamp_s = 0;
  frame->exposure_s = 0;
  return Status::Ok();
}

std::string ImageFolderSource::Describe() const {
  return "images: " + dir_ + " (" + std::to_string(files_.size()) + " files in name order)";
}

Status OpenFrameSource(const SourceSpec& spec, const CameraSettings& settings,
                       std::unique_ptr<FrameSource>* out,
                       std::map<std::string, std::string>* controls) {
  if (spec.kind == "images") return ImageFolderSource::Open(spec.arg, out);
  if (spec.kind == "video") {
    auto v = std::make_unique<VideoFileSource>(spec.arg);
    if (Status s = v->Open(); !s.ok()) return s;
    *out = std::move(v);
    return Status::Ok();
  }
  if (spec.kind == "v4l2") return OpenV4l2(spec.arg, settings, out, controls);
  if (spec.kind == "libcamera") {
    LibcameraOptions o;
    o.camera_id = spec.arg;
    o.width = settings.width, o.height = settings.height;
    o.exposure_s = settings.exposure_s;
    o.analogue_gain = settings.gain > 0 ? settings.gain : 1.0;
    std::string why;
    if (!o.Check(&why)) return Status::InvalidInput("libcamera: " + why);
    return OpenLibcameraSource(o, out);
  }
  return Status::InvalidInput("source kind '" + spec.kind + "' is opened by the command layer");
}

}  // namespace pif
