#include "apps/capture_view.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <opencv2/imgproc.hpp>
#include <sstream>
#include <utility>

#include "capture/coverage.h"
#include "capture/plugin.h"

namespace pif {
namespace {

constexpr int kDiskPx = 480;  // the hemisphere view's size

cv::Point DiskPixel(const Eigen::Vector3d& dir) {
  const Eigen::Vector2d p = HemisphereToDisk(dir);  // unit disk, pole at the centre
  return {static_cast<int>(kDiskPx / 2 + p.x() * (kDiskPx / 2 - 10)),
          static_cast<int>(kDiskPx / 2 - p.y() * (kDiskPx / 2 - 10))};
}

// The frame as 8-bit BGR, its brightest 0.1 % at white.
cv::Mat Preview(const Frame& f) {
  cv::Mat out(f.height, f.width, CV_8UC3);
  const double scale = 255.0 / std::max(1, f.max_value());
  for (int y = 0; y < f.height; ++y)
    for (int x = 0; x < f.width; ++x)
      for (int c = 0; c < 3; ++c) {
        const int in_c = f.channels == 3 ? c : 0;
        const double v = 255 * std::sqrt(f.at(x, y, in_c) * scale / 255);  // a viewing gamma
        out.at<cv::Vec3b>(y, x)[2 - c] = static_cast<uint8_t>(std::min(255.0, v));
      }
  if (f.width > 960) cv::resize(out, out, cv::Size(960, 960 * f.height / f.width));
  return out;
}

}  // namespace

std::string ProgressLine(const CaptureProgress& p) {
  std::ostringstream s;
  s.precision(3);
  int64_t rejected = 0;
  for (const auto& [why, n] : p.rejected) rejected += n;
  s << p.grabbed << " frames, " << p.accepted << " accepted, " << rejected << " rejected";
  if (rejected > 0) {
    s << " (";
    bool first = true;
    for (const auto& [why, n] : p.rejected)
      s << (first ? "" : ", ") << why << " " << n, first = false;
    s << ")";
  }
  const Eigen::Vector2d ae = AzimuthElevationDeg(p.hint_dir);
  s << ", " << p.dropped << " dropped, largest gap " << p.max_gap_deg
    << " deg; move the light to azimuth " << std::lround(ae.x()) << ", elevation "
    << std::lround(ae.y()) << " deg; " << p.fps << " fps";
  return s.str();
}

bool CaptureWindow::DisplayAvailable() {
  const char* d = std::getenv("DISPLAY");
  const char* w = std::getenv("WAYLAND_DISPLAY");
  return (d && *d) || (w && *w);
}

CaptureWindow::CaptureWindow() : name_("pif capture (q: stop)") {}

CaptureWindow::~CaptureWindow() {
  if (close_) close_(name_.c_str());
}

Status CaptureWindow::Open() {
  void *open = nullptr, *show = nullptr, *close = nullptr;
  if (Status s = LoadPluginSymbols(
          "view", {{"pif_view_open", &open}, {"pif_view_show", &show}, {"pif_view_close", &close}});
      !s.ok())
    return s;
  show_ = reinterpret_cast<PifViewShowFn>(show);
  close_ = reinterpret_cast<PifViewCloseFn>(close);
  reinterpret_cast<PifViewOpenFn>(open)(name_.c_str());
  return Status::Ok();
}

bool CaptureWindow::Show(const Frame& frame, const CaptureProgress& p,
                         const std::vector<Eigen::Vector3d>& held) {
  if (!show_) return false;  // never opened: nothing to show on
  cv::Mat disk(kDiskPx, kDiskPx, CV_8UC3, cv::Scalar(30, 30, 30));
  const cv::Point c(kDiskPx / 2, kDiskPx / 2);
  cv::circle(disk, c, kDiskPx / 2 - 10, cv::Scalar(120, 120, 120), 1, cv::LINE_AA);
  for (const Eigen::Vector3d& h : held)
    cv::circle(disk, DiskPixel(h), 3, cv::Scalar(80, 200, 80), -1);
  const int gap_px = static_cast<int>(p.max_gap_deg / 90 * (kDiskPx / 2 - 10));
  cv::circle(disk, DiskPixel(p.largest_gap_dir), std::max(4, gap_px), cv::Scalar(60, 60, 255), 2,
             cv::LINE_AA);
  cv::drawMarker(disk, DiskPixel(p.hint_dir), cv::Scalar(60, 60, 255), cv::MARKER_TRIANGLE_UP, 16,
                 2);
  if (p.last_dir)
    cv::drawMarker(disk, DiskPixel(*p.last_dir), cv::Scalar(0, 255, 255), cv::MARKER_CROSS, 18, 2);
  std::ostringstream t;
  t.precision(3);
  t << "gap " << p.max_gap_deg << " deg, " << p.accepted << " held";
  cv::putText(disk, t.str(), {10, 24}, cv::FONT_HERSHEY_SIMPLEX, 0.6, cv::Scalar(255, 255, 255), 1);
  cv::Mat view = Preview(frame);
  cv::Mat canvas(std::max(view.rows, disk.rows), view.cols + disk.cols, CV_8UC3,
                 cv::Scalar(0, 0, 0));
  view.copyTo(canvas(cv::Rect(0, 0, view.cols, view.rows)));
  disk.copyTo(canvas(cv::Rect(view.cols, 0, disk.cols, disk.rows)));
  const int key = show_(name_.c_str(), &canvas);
  return key != 'q' && key != 27 && key != -2;
}

}  // namespace pif
