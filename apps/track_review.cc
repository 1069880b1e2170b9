#include "apps/track_review.h"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>

#include "pif/io/atomic_file.h"
#include "pif/io/image_codec.h"
#include "pif/io/image_file.h"
#include "pif/srgb.h"

namespace pif {
namespace {

constexpr int kCropPx = 400;         // each sphere's crop is scaled to about this size
constexpr int kCaptionPx = 28;       // height of the caption strip
constexpr double kMarginRel = 0.12;  // crop margin around the disc, of its radius

// Linear grey to an 8-bit sRGB BGR image.
cv::Mat ToSrgbBgr(const std::vector<float>& grey, int w, int h) {
  cv::Mat u8(h, w, CV_8UC1);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const float v = std::clamp(grey[static_cast<size_t>(y) * w + x], 0.0f, 1.0f);
      u8.at<uint8_t>(y, x) = static_cast<uint8_t>(std::lround(255 * LinearToSrgb(v)));
    }
  cv::Mat bgr;
  cv::cvtColor(u8, bgr, cv::COLOR_GRAY2BGR);
  return bgr;
}

// One sphere's crop with its marks.
cv::Mat SphereCrop(const cv::Mat& image, const Tracker& tracker, const SphereTrack& st, int i) {
  const Eigen::Vector2d c = tracker.disc_center_px(i);
  const double r = tracker.disc_radius_px(i);
  const int half = static_cast<int>(std::ceil(r * (1 + kMarginRel)));
  const cv::Rect want(static_cast<int>(c.x()) - half, static_cast<int>(c.y()) - half, 2 * half + 1,
                      2 * half + 1);
  const cv::Rect box = want & cv::Rect(0, 0, image.cols, image.rows);
  cv::Mat crop(want.size(), CV_8UC3, cv::Scalar(0, 0, 0));
  if (box.area() > 0) image(box).copyTo(crop(box - want.tl()));
  const double scale = static_cast<double>(kCropPx) / crop.cols;
  cv::resize(crop, crop, cv::Size(), scale, scale, scale < 1 ? cv::INTER_AREA : cv::INTER_LINEAR);
  auto to_crop = [&](const Eigen::Vector2d& p) {
    return cv::Point(static_cast<int>(std::lround((p.x() - want.x) * scale)),
                     static_cast<int>(std::lround((p.y() - want.y) * scale)));
  };
  cv::circle(crop, to_crop(c), static_cast<int>(std::lround(r * scale)), cv::Scalar(0, 200, 0), 1,
             cv::LINE_AA);
  if (st.status == SphereStatus::kOk || st.status == SphereStatus::kSpurious) {
    const cv::Scalar colour = st.used ? cv::Scalar(0, 230, 255) : cv::Scalar(0, 0, 255);
    const cv::Point p = to_crop(st.highlight_px);
    const double blob_r = std::sqrt(std::max(1, st.blob_px) / M_PI) * scale;
    cv::circle(crop, p, std::max(8, static_cast<int>(blob_r) + 4), colour, 1, cv::LINE_AA);
    cv::drawMarker(crop, p, colour, cv::MARKER_CROSS, 14, 1, cv::LINE_AA);
  }
  cv::putText(crop, "sphere " + std::to_string(i) + ": " + SphereStatusName(st.status),
              cv::Point(6, 18), cv::FONT_HERSHEY_SIMPLEX, 0.5, cv::Scalar(255, 255, 255), 1,
              cv::LINE_AA);
  return crop;
}

}  // namespace

Status WriteTrackReview(const std::string& path, const std::vector<float>& grey, int width,
                        int height, const Tracker& tracker, const FrameTrack& frame,
                        const std::string& caption) {
  const cv::Mat image = ToSrgbBgr(grey, width, height);
  std::vector<cv::Mat> crops;
  for (size_t i = 0; i < frame.spheres.size(); ++i)
    crops.push_back(SphereCrop(image, tracker, frame.spheres[i], static_cast<int>(i)));
  cv::Mat row;
  if (crops.empty()) return Status::InvalidInput("review: the tracker has no sphere");
  cv::hconcat(crops, row);
  cv::Mat page(row.rows + kCaptionPx, row.cols, CV_8UC3, cv::Scalar(40, 40, 40));
  row.copyTo(page(cv::Rect(0, kCaptionPx, row.cols, row.rows)));
  cv::putText(page, caption, cv::Point(6, 19), cv::FONT_HERSHEY_SIMPLEX, 0.5,
              frame.accepted ? cv::Scalar(200, 255, 200) : cv::Scalar(150, 150, 255), 1,
              cv::LINE_AA);
  std::vector<uint8_t> png;
  if (Status s = EncodePng(page, kFigurePngLevel, &png); !s.ok())
    return Status::IoError("review: could not encode " + path + ": " + s.message());
  return WriteFileAtomically(path, std::string(png.begin(), png.end()));
}

}  // namespace pif
