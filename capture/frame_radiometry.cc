#include "capture/frame_radiometry.h"

#include "pif/io/frame_file.h"
#include "pif/io/image_codec.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

namespace pif {

Status FrameLinearizer::Make(const Response& response, int bit_depth, int channels,
                             FrameLinearizer* out) {
  if (bit_depth < 8 || bit_depth > 16)
    return Status::InvalidInput("frames of " + std::to_string(bit_depth) + " bits: want 8 to 16");
  if (channels != 1 && channels != 3)
    return Status::InvalidInput("frames of " + std::to_string(channels) + " channels: want 1 or 3");
  FrameLinearizer f;
  f.bit_depth_ = bit_depth, f.channels_ = channels;
  const int codes = 1 << bit_depth;
  const double max_code = codes - 1;
  for (int c = 0; c < channels; ++c) {
    const double black =
        c < static_cast<int>(response.black_level.size()) ? response.black_level[c] : 0.0;
    // Below the black level the values go on negative along the curve's slope at black, so the
    // noise of dark pixels averages to zero instead of a positive bias.
    const double step = 1.0 / max_code;
    const double slope = (response.ToLinear(black + step, c) - response.ToLinear(black, c)) / step;
    std::vector<float> lut(codes);
    double last = -INFINITY;
    for (int k = 0; k < codes; ++k) {
      const double code = k / max_code;
      const double v = code < black ? (code - black) * slope : response.ToLinear(code, c);
      if (!std::isfinite(v) || v < last - 1e-9)
        return Status::InvalidInput(
            "the rig's response curve does not increase with the code (channel " +
            std::to_string(c) + ", code " + std::to_string(k) +
            "): it cannot be inverted; calibrate the response again");
      last = std::max(last, v);
      lut[k] = static_cast<float>(v);
    }
    f.lut_.push_back(std::move(lut));
    f.clip_code_.push_back(static_cast<uint16_t>(
        std::clamp(std::ceil(response.saturation * max_code), 1.0, max_code)));
  }
  *out = std::move(f);
  return Status::Ok();
}

Status FrameLinearizer::Apply(const Frame& frame, double reference_exposure_s, LinearFrame* out,
                              std::vector<float>* channel_max) const {
  if (!frame.bayer.empty())
    return Status::InvalidInput("a Bayer mosaic frame: demosaic it first (not supported yet)");
  if (frame.bit_depth != bit_depth_ || frame.channels != channels_)
    return Status::InvalidInput("frame " + std::to_string(frame.index) + " has " +
                                std::to_string(frame.channels) + " channels of " +
                                std::to_string(frame.bit_depth) + " bits, the others " +
                                std::to_string(channels_) + " of " + std::to_string(bit_depth_));
  if (frame.pixels.size() != frame.plane_size() * frame.channels)
    return Status::InvalidInput("frame " + std::to_string(frame.index) + ": pixel buffer size");
  const float scale = frame.exposure_s > 0 && reference_exposure_s > 0
                          ? static_cast<float>(reference_exposure_s / frame.exposure_s)
                          : 1.0f;
  // The buffers are kept from frame to frame (a live session: no 24 MB of fresh pages per frame).
  PlanarImage& r = out->radiance;
  if (r.width() != frame.width || r.height() != frame.height || r.planes() != frame.channels)
    r = PlanarImage(frame.width, frame.height, frame.channels);
  out->clipped.assign(frame.plane_size(), 0);
  out->exposure_s = frame.exposure_s;
  if (channel_max) channel_max->resize(frame.plane_size());
  const int top = (1 << bit_depth_) - 1;
  for (int c = 0; c < frame.channels; ++c) {
    const uint16_t* in = frame.pixels.data() + c * frame.plane_size();
    float* o = r.plane(c);
    const std::vector<float>& lut = lut_[c];
    const uint16_t clip = clip_code_[c];
    uint8_t* clipped = out->clipped.data();
    for (size_t i = 0; i < frame.plane_size(); ++i) {
      const uint16_t v = std::min<int>(in[i], top);
      o[i] = lut[v] * scale;
      clipped[i] |= v >= clip;
    }
    if (!channel_max) continue;
    float* m = channel_max->data();
    if (c == 0)
      std::copy(o, o + frame.plane_size(), m);
    else
      for (size_t i = 0; i < frame.plane_size(); ++i) m[i] = std::max(m[i], o[i]);
  }
  return Status::Ok();
}

Status MeanLinearFrame(const std::vector<Frame>& frames, const FrameLinearizer& linearizer,
                       PlanarImage* mean, double reference_exposure_s) {
  if (frames.empty()) return Status::InvalidInput("no frames to average");
  LinearFrame lin;
  for (size_t i = 0; i < frames.size(); ++i) {
    if (Status s = linearizer.Apply(frames[i], reference_exposure_s, &lin); !s.ok()) return s;
    if (i == 0)
      *mean = PlanarImage(lin.radiance.width(), lin.radiance.height(), lin.radiance.planes());
    if (lin.radiance.width() != mean->width() || lin.radiance.height() != mean->height())
      return Status::InvalidInput("frame " + std::to_string(i) + " differs in size");
    for (int c = 0; c < mean->planes(); ++c)
      for (size_t k = 0; k < mean->plane_size(); ++k)
        mean->plane(c)[k] += lin.radiance.plane(c)[k] / static_cast<float>(frames.size());
  }
  return Status::Ok();
}

Eigen::AlignedBox2i MatteBox(const Camera& camera, const Eigen::Vector3d& center_in_cam,
                             double radius) {
  Eigen::AlignedBox2i box;  // empty
  if (!(center_in_cam.z() > radius)) return box;
  // MatteLightIntensity reads 1.2 radii + 2 px about the centre: a margin over that.
  const Eigen::Vector2d c_px = ProjectToPixel(camera, center_in_cam);
  const double r_px = 1.3 * camera.fx_px * radius / center_in_cam.z() + 4;
  const Eigen::Vector2i lo(std::max(0, static_cast<int>(c_px.x() - r_px)),
                           std::max(0, static_cast<int>(c_px.y() - r_px)));
  const Eigen::Vector2i hi(std::min(camera.width_px - 1, static_cast<int>(c_px.x() + r_px)),
                           std::min(camera.height_px - 1, static_cast<int>(c_px.y() + r_px)));
  if (lo.x() <= hi.x() && lo.y() <= hi.y()) box = Eigen::AlignedBox2i(lo, hi);
  return box;
}

double MatteIntensityOf(const LinearFrame& frame, const PlanarImage* ambient, const Camera& camera,
                        const Eigen::Vector3d& center_in_cam, double radius,
                        const Eigen::Vector3d& light_in_cam) {
  const PlanarImage& im = frame.radiance;
  // Only the sphere's box is read: the rest of the image is left unset.
  cv::Mat grey(im.height(), im.width(), CV_32F);
  const Eigen::AlignedBox2i box = MatteBox(camera, center_in_cam, radius);
  if (box.isEmpty()) return 0;
  for (int y = box.min().y(); y <= box.max().y(); ++y)
    for (int x = box.min().x(); x <= box.max().x(); ++x) {
      const size_t k = static_cast<size_t>(y) * im.width() + x;
      float sum = 0;
      for (int c = 0; c < im.planes(); ++c)
        sum += im.plane(c)[k] - (ambient ? ambient->plane(c)[k] : 0.0f);
      grey.at<float>(y, x) = frame.clipped[k] ? NAN : sum / im.planes();
    }
  return MatteLightIntensity(grey, camera, center_in_cam, radius, light_in_cam);
}

Status MeanLinearFrameOfFiles(const std::vector<std::string>& files, const Response& response,
                              PlanarImage* mean) {
  std::vector<Frame> frames(files.size());
  for (size_t i = 0; i < files.size(); ++i)
    if (Status s = ReadFrameFile(files[i], &frames[i]); !s.ok()) return s;
  if (frames.empty()) return Status::InvalidInput("no frames to average");
  FrameLinearizer lin;
  if (Status s = FrameLinearizer::Make(response, frames[0].bit_depth, frames[0].channels, &lin);
      !s.ok())
    return s;
  return MeanLinearFrame(frames, lin, mean);
}

Status FrameLinearizer::ChannelMax(const Frame& frame, std::vector<float>* channel_max) const {
  if (!frame.bayer.empty() || frame.bit_depth != bit_depth_ || frame.channels != channels_ ||
      frame.pixels.size() != frame.plane_size() * frame.channels)
    return Status::InvalidInput("frame " + std::to_string(frame.index) +
                                ": not the linearizer's format (bit depth, channels, mosaic)");
  const size_t n = frame.plane_size();
  channel_max->resize(n);
  float* m = channel_max->data();
  const int top = (1 << bit_depth_) - 1;
  const uint16_t* in = frame.pixels.data();
  const float* lut0 = lut_[0].data();
  if (channels_ == 1) {
    for (size_t i = 0; i < n; ++i) m[i] = lut0[std::min<int>(in[i], top)];
    return Status::Ok();
  }
  const float *lut1 = lut_[1].data(), *lut2 = lut_[2].data();
  for (size_t i = 0; i < n; ++i)
    m[i] = std::max({lut0[std::min<int>(in[i], top)], lut1[std::min<int>(in[n + i], top)],
                     lut2[std::min<int>(in[2 * n + i], top)]});
  return Status::Ok();
}

Status FrameLinearizer::ApplyBox(const Frame& frame, const Eigen::AlignedBox2i& box,
                                 LinearFrame* out) const {
  if (!frame.bayer.empty() || frame.bit_depth != bit_depth_ || frame.channels != channels_ ||
      frame.pixels.size() != frame.plane_size() * frame.channels)
    return Status::InvalidInput("frame " + std::to_string(frame.index) +
                                ": not the linearizer's format (bit depth, channels, mosaic)");
  PlanarImage& r = out->radiance;
  if (r.width() != frame.width || r.height() != frame.height || r.planes() != frame.channels)
    r = PlanarImage(frame.width, frame.height, frame.channels);
  out->clipped.resize(frame.plane_size());
  out->exposure_s = frame.exposure_s;
  if (box.isEmpty()) return Status::Ok();
  const int top = (1 << bit_depth_) - 1;
  for (int y = std::max(0, box.min().y()); y <= std::min(frame.height - 1, box.max().y()); ++y)
    for (int x = std::max(0, box.min().x()); x <= std::min(frame.width - 1, box.max().x()); ++x) {
      const size_t i = static_cast<size_t>(y) * frame.width + x;
      uint8_t clipped = 0;
      for (int c = 0; c < frame.channels; ++c) {
        const uint16_t v = std::min<int>(frame.pixels[c * frame.plane_size() + i], top);
        r.plane(c)[i] = lut_[c][v];
        clipped |= v >= clip_code_[c];
      }
      out->clipped[i] = clipped;
    }
  return Status::Ok();
}

Status DemosaicFrame(const Frame& m, Frame* rgb) {
  // OpenCV names a pattern by the 2x2 block that starts at pixel (1, 1): a sensor's RGGB is its
  // "BayerBG" (tests/capture/frame_radiometry_test.cc pins this).
  int code = -1;
  if (m.bayer == "RGGB") code = cv::COLOR_BayerBG2RGB;
  if (m.bayer == "BGGR") code = cv::COLOR_BayerRG2RGB;
  if (m.bayer == "GRBG") code = cv::COLOR_BayerGB2RGB;
  if (m.bayer == "GBRG") code = cv::COLOR_BayerGR2RGB;
  if (code < 0 || m.channels != 1 || m.width < 2 || m.height < 2)
    return Status::InvalidInput("not a Bayer mosaic (pattern '" + m.bayer +
                                "'; want RGGB, BGGR, GRBG or GBRG, one plane)");
  const cv::Mat in(m.height, m.width, CV_16UC1, const_cast<uint16_t*>(m.pixels.data()));
  cv::Mat out;
  cv::cvtColor(in, out, code);
  Frame f = m;
  f.channels = 3;
  f.bayer.clear();
  f.pixels.resize(f.plane_size() * 3);
  std::vector<cv::Mat> planes;
  cv::split(out, planes);
  for (int c = 0; c < 3; ++c)
    std::copy(planes[c].begin<uint16_t>(), planes[c].end<uint16_t>(),
              f.pixels.begin() + c * f.plane_size());
  *rgb = std::move(f);
  return Status::Ok();
}

}  // namespace pif
