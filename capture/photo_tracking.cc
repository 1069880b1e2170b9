#include "capture/photo_tracking.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <filesystem>
#include <memory>
#include <stdexcept>

#include "capture/frame_radiometry.h"
#include "pif/io/frame_file.h"
#include "pif/io/image_file.h"
#include "pif/srgb.h"

namespace pif {
namespace {

namespace fs = std::filesystem;

constexpr int kJpegClipCode = 250;  // 8-bit codes at or above: clipped (JPEG rings 250..255)

bool IsImageFile(const fs::path& p) {
  std::string e = p.extension().string();
  std::transform(e.begin(), e.end(), e.begin(), [](unsigned char c) { return std::tolower(c); });
  return e == ".png" || e == ".jpg" || e == ".jpeg" || e == ".tif" || e == ".tiff";
}

std::string SizeText(int w, int h) { return std::to_string(w) + "x" + std::to_string(h); }

}  // namespace

Status ReadTrackerImage(const std::string& path, TrackerImage* image) {
  LoadedImage im;
  if (Status s = ReadImage(path, &im); !s.ok()) return s;
  if (im.bit_depth == 8) SrgbToLinear(&im.pixels);  // 8-bit photographs are sRGB
  const PlanarImage& p = im.pixels;
  image->width = p.width(), image->height = p.height(), image->bit_depth = im.bit_depth;
  // A highlight clips in its brightest channel first: the maximum over channels.
  image->grey.assign(p.plane(0), p.plane(0) + p.plane_size());
  for (int c = 1; c < p.planes(); ++c)
    for (size_t i = 0; i < image->grey.size(); ++i)
      image->grey[i] = std::max(image->grey[i], p.plane(c)[i]);
  return Status::Ok();
}

TrackerImageReader RigRadiometryReader(const Response& response) {
  // One linearizer per bit depth and channel count met, made on first use.
  auto linearizers = std::make_shared<std::vector<FrameLinearizer>>();
  return [response, linearizers](const std::string& path, TrackerImage* image) {
    Frame frame;
    if (Status s = ReadFrameFile(path, &frame); !s.ok()) return s;
    const FrameLinearizer* lin = nullptr;
    for (const FrameLinearizer& l : *linearizers)
      if (l.bit_depth() == frame.bit_depth && l.channels() == frame.channels) lin = &l;
    if (lin == nullptr) {
      FrameLinearizer made;
      if (Status s = FrameLinearizer::Make(response, frame.bit_depth, frame.channels, &made);
          !s.ok())
        return s;
      linearizers->push_back(std::move(made));
      lin = &linearizers->back();
    }
    image->width = frame.width, image->height = frame.height, image->bit_depth = frame.bit_depth;
    if (Status s = lin->ChannelMax(frame, &image->grey); !s.ok())
      return Status::InvalidInput(path + ": " + s.message());
    return Status::Ok();
  };
}

Status ListPhotographs(const std::string& folder, const std::string& exclude,
                       std::vector<std::string>* files) {
  files->clear();
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(folder, ec)) {
    if (!e.is_regular_file() || !IsImageFile(e.path())) continue;
    std::error_code eq;
    if (!exclude.empty() && fs::equivalent(e.path(), exclude, eq)) continue;
    files->push_back(e.path().string());
  }
  if (ec) return Status::NotFound(folder + ": " + ec.message());
  std::sort(files->begin(), files->end());
  if (files->empty())
    return Status::InvalidInput(folder +
                                " holds no images (png, jpg, tif); give a folder of photographs");
  return Status::Ok();
}

TrackerSetup OrthographicSetup(int w, int h, const std::vector<ImageCircle>& circles) {
  TrackerSetup s;
  s.camera = OrthographicCamera(w, h, 1.0);
  for (size_t i = 0; i < circles.size(); ++i) {
    if (!(circles[i].radius_px > 0))
      throw std::invalid_argument("OrthographicSetup: a circle's radius must be > 0");
    const Eigen::Vector2d xy = PixelToNormalized(s.camera, circles[i].center_px);
    s.spheres.push_back(
        {"sphere" + std::to_string(i),
         {Eigen::Vector3d(xy.x(), xy.y(), 0), circles[i].radius_px / s.camera.fx_px}});
  }
  return s;
}

Status RigSetup(const Rig& rig, int w, int h, TrackerSetup* setup) {
  if (Status s = CheckImageSize(rig, w, h); !s.ok()) return s;
  setup->camera = rig.camera;
  setup->spheres.clear();
  for (size_t i = 0; i < rig.spheres.size(); ++i) {
    const RigSphere& rs = rig.spheres[i];
    if (rs.kind != SphereKind::kMirror && rs.kind != SphereKind::kGlossyBlack) continue;
    setup->spheres.push_back({"sphere" + std::to_string(i), {rs.center_in_cam, rs.radius}});
  }
  if (setup->spheres.empty())
    return Status::InvalidInput("the rig has no chrome or glossy black sphere to track");
  return Status::Ok();
}

Status CircleFromMask(const std::string& path, int w, int h, ImageCircle* circle) {
  LoadedImage m;
  if (Status s = ReadImage(path, &m); !s.ok()) return s;
  if (m.pixels.width() != w || m.pixels.height() != h)
    return Status::InvalidInput("mask " + path + " is " +
                                SizeText(m.pixels.width(), m.pixels.height()) + ", the images " +
                                SizeText(w, h) + ": give a mask of their size");
  double n = 0;
  Eigen::Vector2d sum = Eigen::Vector2d::Zero();
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      if (m.pixels.at(x, y, 0) > 0.5f) sum += Eigen::Vector2d(x, y), n += 1;
  if (n < 20)
    return Status::InvalidInput("mask " + path +
                                " marks fewer than 20 pixels: paint the sphere white");
  circle->center_px = sum / n;
  circle->radius_px = std::sqrt(n / M_PI);
  return Status::Ok();
}

TrackerOptions PhotoTrackerOptions(TrackMode mode, int bit_depth) {
  TrackerOptions to;
  to.mode = mode;
  // No occlusion reference: the files of a folder may differ in exposure as a whole (a sequence's
  // reference would call every sphere occluded); stills keep none anyway.
  to.occlusion_fraction = 1.0;
  if (bit_depth == 8) to.highlight.clip_level = SrgbToLinear(kJpegClipCode / 255.0f);
  return to;
}

std::vector<PhotoTrack> TrackPhotographs(const std::vector<std::string>& files, Tracker* tracker,
                                         const PhotoTrackCallback& on_image,
                                         const TrackerImageReader& read) {
  const TrackerImageReader reader = read ? read : TrackerImageReader(ReadTrackerImage);
  std::vector<PhotoTrack> out;
  const Camera& cam = tracker->setup().camera;
  int bit_depth = 0;
  for (size_t i = 0; i < files.size(); ++i) {
    PhotoTrack pt;
    pt.file = files[i];
    TrackerImage im;
    if (Status s = reader(files[i], &im); !s.ok()) {
      pt.reason = s.message();
    } else if (im.width != cam.width_px || im.height != cam.height_px) {
      pt.reason = "size " + SizeText(im.width, im.height) + " differs from the camera's " +
                  SizeText(cam.width_px, cam.height_px);
    } else if (bit_depth != 0 && im.bit_depth != bit_depth) {
      pt.reason = std::to_string(im.bit_depth) + "-bit, the first image " +
                  std::to_string(bit_depth) + "-bit: one radiometry per capture";
    } else {
      bit_depth = im.bit_depth;
      pt.read = true;
      pt.track = tracker->Track(im.grey.data(), im.width, im.height, static_cast<int64_t>(i));
      pt.reason = pt.track.reason;
    }
    if (!pt.read) im = TrackerImage();
    if (on_image) on_image(im, pt);
    out.push_back(std::move(pt));
  }
  return out;
}

}  // namespace pif
