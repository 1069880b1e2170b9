// RenderCoveragePlot: the hemisphere in the equal-area projection, drawn with OpenCV.
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <opencv2/imgproc.hpp>

#include "capture/coverage.h"
#include "pif/io/atomic_file.h"
#include "pif/io/image_codec.h"

namespace pif {
namespace {

constexpr double kDeg = M_PI / 180;
const cv::Scalar kBlack(0, 0, 0), kGrey(150, 150, 150), kLight(215, 215, 215), kRed(30, 30, 210);

// Where the drawing goes, in pixels of a plot `image_px` wide (laid out for 800).
struct Layout {
  double s;            // scale from the 800 px layout
  cv::Point2d centre;  // the pole
  double radius_px;    // the horizon
  int text_top_px;     // first line of the text block
  int line_px;         // text line height

  explicit Layout(int image_px) : s(image_px / 800.0) {
    centre = cv::Point2d(370 * s, 385 * s), radius_px = 300 * s;
    text_top_px = int(745 * s), line_px = int(24 * s);
  }
  // Pixel of a disk point (x right, y up).
  cv::Point Px(const Eigen::Vector2d& p) const {
    return cv::Point(int(std::lround(centre.x + p.x() * radius_px)),
                     int(std::lround(centre.y - p.y() * radius_px)));
  }
};

std::string Fmt(const char* format, double v) {
  char buf[64];
  std::snprintf(buf, sizeof(buf), format, v);
  return buf;
}

void Text(cv::Mat& img, const std::string& text, cv::Point at, double scale,
          const cv::Scalar& colour = kBlack, int thickness = 1) {
  cv::putText(img, text, at, cv::FONT_HERSHEY_SIMPLEX, scale, colour, thickness, cv::LINE_AA);
}

// Text on a white box, readable over lines and dots.
void BoxedText(cv::Mat& img, const std::string& text, cv::Point at, double scale,
               const cv::Scalar& colour) {
  int base = 0;
  const cv::Size size = cv::getTextSize(text, cv::FONT_HERSHEY_SIMPLEX, scale, 1, &base);
  cv::rectangle(img, at + cv::Point(-2, base), at + cv::Point(size.width + 2, -size.height - 2),
                cv::Scalar(255, 255, 255), cv::FILLED);
  Text(img, text, at, scale, colour);
}

// Text centred on `at`.
void TextCentred(cv::Mat& img, const std::string& text, cv::Point at, double scale,
                 const cv::Scalar& colour = kBlack) {
  int base = 0;
  const cv::Size size = cv::getTextSize(text, cv::FONT_HERSHEY_SIMPLEX, scale, 1, &base);
  Text(img, text, at + cv::Point(-size.width / 2, size.height / 2), scale, colour);
}

// Rim, elevation circles at 30 and 60 deg, azimuth spokes and labels every 30 deg.
void DrawGrid(cv::Mat& img, const Layout& ly) {
  for (int az = 0; az < 360; az += 30) {
    const Eigen::Vector2d u(std::cos(az * kDeg), std::sin(az * kDeg));
    cv::line(img, ly.Px(Eigen::Vector2d::Zero()), ly.Px(u), kLight, 1, cv::LINE_AA);
    TextCentred(img, std::to_string(az), ly.Px(u * (1 + 26 * ly.s / ly.radius_px)), 0.5 * ly.s);
  }
  for (int el : {30, 60}) {
    const double rho = std::sqrt(1 - std::sin(el * kDeg));
    cv::circle(img, ly.centre, int(rho * ly.radius_px), kGrey, 1, cv::LINE_AA);
    BoxedText(img, "el " + std::to_string(el), ly.Px({0.02, rho + 0.015}), 0.42 * ly.s, kGrey);
  }
  cv::circle(img, ly.centre, int(ly.radius_px), kBlack, 2, cv::LINE_AA);
  cv::drawMarker(img, ly.Px(Eigen::Vector2d::Zero()), kGrey, cv::MARKER_CROSS, int(10 * ly.s));
}

// The σ range of the known values; false when none is known.
bool SigmaRange(const CoveragePlotInput& in, double* lo, double* hi) {
  *lo = 1e300, *hi = -1e300;
  for (size_t i = 0; i < in.dirs.size() && i < in.dir_std_deg.size(); ++i)
    if (in.dir_std_deg[i] >= 0)
      *lo = std::min(*lo, in.dir_std_deg[i]), *hi = std::max(*hi, in.dir_std_deg[i]);
  return *lo <= *hi;
}

// Viridis colour of t in [0, 1].
cv::Scalar Viridis(double t) {
  cv::Mat v(1, 1, CV_8UC1, cv::Scalar(std::clamp(t, 0.0, 1.0) * 255));
  cv::Mat c;
  cv::applyColorMap(v, c, cv::COLORMAP_VIRIDIS);
  const cv::Vec3b b = c.at<cv::Vec3b>(0, 0);
  return cv::Scalar(b[0], b[1], b[2]);
}

// The samples: dots coloured by σ (grey unknown); below the horizon, a cross on the rim.
void DrawSamples(cv::Mat& img, const Layout& ly, const CoveragePlotInput& in, double lo, double hi,
                 bool known) {
  for (size_t i = 0; i < in.dirs.size(); ++i) {
    const double sigma = i < in.dir_std_deg.size() ? in.dir_std_deg[i] : -1;
    const cv::Scalar colour =
        known && sigma >= 0 ? Viridis(hi > lo ? (sigma - lo) / (hi - lo) : 0.5) : kGrey;
    Eigen::Vector2d p = HemisphereToDisk(in.dirs[i]);
    if (in.dirs[i].z() < 0) {
      cv::drawMarker(img, ly.Px(p.normalized()), colour, cv::MARKER_TILTED_CROSS, int(12 * ly.s),
                     2);
      continue;
    }
    cv::circle(img, ly.Px(p), int(6 * ly.s), colour, cv::FILLED, cv::LINE_AA);
    cv::circle(img, ly.Px(p), int(6 * ly.s), kBlack, 1, cv::LINE_AA);
  }
}

// A vertical colour bar of the σ range on the right.
void DrawColourBar(cv::Mat& img, const Layout& ly, double lo, double hi) {
  const int x0 = int(712 * ly.s), x1 = int(730 * ly.s), y0 = int(235 * ly.s), y1 = int(535 * ly.s);
  for (int y = y0; y <= y1; ++y)
    cv::line(img, {x0, y}, {x1, y}, Viridis(double(y1 - y) / (y1 - y0)));
  cv::rectangle(img, {x0, y0}, {x1, y1}, kBlack, 1);
  Text(img, "sigma", {x0 - int(8 * ly.s), y0 - int(26 * ly.s)}, 0.45 * ly.s);
  Text(img, "(deg)", {x0 - int(8 * ly.s), y0 - int(10 * ly.s)}, 0.45 * ly.s);
  Text(img, Fmt("%.2f", hi), {x1 + int(5 * ly.s), y0 + int(5 * ly.s)}, 0.42 * ly.s);
  Text(img, Fmt("%.2f", lo), {x1 + int(5 * ly.s), y1 + int(5 * ly.s)}, 0.42 * ly.s);
}

// The outline of a cap of radius r about `c` on the upper hemisphere, as polyline runs.
std::vector<std::vector<cv::Point>> CapOutline(const Layout& ly, const CoverageGap& g) {
  const Eigen::Vector3d c = g.dir.normalized();
  const Eigen::Vector3d e1 = c.unitOrthogonal(), e2 = c.cross(e1);
  const double r = g.radius_deg * kDeg;
  std::vector<std::vector<cv::Point>> runs(1);
  for (int t = 0; t <= 360; t += 2) {
    const Eigen::Vector3d p =
        std::cos(r) * c + std::sin(r) * (std::cos(t * kDeg) * e1 + std::sin(t * kDeg) * e2);
    if (p.z() < 0) {
      if (!runs.back().empty()) runs.emplace_back();
      continue;
    }
    runs.back().push_back(ly.Px(HemisphereToDisk(p)));
  }
  return runs;
}

// The gaps: cap outlines, the centre marked and labelled "n: radius deg".
void DrawGaps(cv::Mat& img, const Layout& ly, const std::vector<CoverageGap>& gaps) {
  for (size_t i = 0; i < gaps.size(); ++i) {
    const int thickness = i == 0 ? 3 : 2;  // the largest: where the light should go next
    for (const auto& run : CapOutline(ly, gaps[i]))
      if (run.size() > 1) cv::polylines(img, run, false, kRed, thickness, cv::LINE_AA);
  }
  for (size_t i = 0; i < gaps.size(); ++i) {  // labels over all outlines
    const cv::Point at = ly.Px(HemisphereToDisk(gaps[i].dir));
    cv::drawMarker(img, at, kRed, cv::MARKER_STAR, int(14 * ly.s), 2);
    BoxedText(img, std::to_string(i + 1) + ": " + Fmt("%.1f", gaps[i].radius_deg),
              at + cv::Point(int(10 * ly.s), int(-8 * ly.s)), 0.5 * ly.s, kRed);
  }
}

// The text block: samples, max gap, covered solid angle, rejections by reason.
std::vector<std::string> TextLines(const CoveragePlotInput& in) {
  int below = 0, rejected = 0;
  for (const Eigen::Vector3d& d : in.dirs) below += d.z() < 0;
  std::string reasons;
  for (const auto& [why, n] : in.rejected) {
    rejected += n;
    reasons += (reasons.empty() ? " (" : ", ") + why + " " + std::to_string(n);
  }
  if (!reasons.empty()) reasons += ")";
  std::vector<std::string> lines = {
      std::to_string(in.dirs.size()) + " samples" +
          (below ? ", " + std::to_string(below) + " below the horizon (x on the rim)" : ""),
      Fmt("max gap %.1f deg", in.max_gap_deg) +
          (in.gaps.empty() ? "" : " (gap 1: where the light should go next)"),
      Fmt("covered %.2f sr", in.covered_sr) + Fmt(" = %.1f%%", 100 * in.covered_sr / in.zone_sr) +
          (in.min_elevation_deg > 0 ? Fmt(" of the sky above %.0f deg", in.min_elevation_deg)
                                    : std::string(" of the hemisphere")) +
          Fmt(" (within %.0f deg of a sample)", in.covered_within_deg),
      "rejected frames: " + std::to_string(rejected) + reasons};
  return lines;
}

// Splits lines longer than `max_chars` at spaces.
std::vector<std::string> Wrap(const std::vector<std::string>& lines, size_t max_chars) {
  std::vector<std::string> out;
  for (std::string line : lines) {
    while (line.size() > max_chars) {
      size_t cut = line.rfind(' ', max_chars);
      if (cut == std::string::npos || cut == 0) cut = max_chars;
      out.push_back(line.substr(0, cut));
      line = "    " + line.substr(cut + 1);
    }
    out.push_back(line);
  }
  return out;
}

}  // namespace

Status RenderCoveragePlot(const CoveragePlotInput& in, const std::string& png_path) {
  const Layout ly(std::max(200, in.image_px));
  const std::vector<std::string> lines = Wrap(TextLines(in), 80);
  const int height_px = ly.text_top_px + ly.line_px * int(lines.size()) + int(8 * ly.s);
  cv::Mat img(height_px, int(800 * ly.s), CV_8UC3, cv::Scalar(255, 255, 255));
  Text(img, in.title, {int(12 * ly.s), int(26 * ly.s)}, 0.6 * ly.s, kBlack, 1);
  Text(img, "frame: " + in.frame, {int(12 * ly.s), int(48 * ly.s)}, 0.45 * ly.s, kGrey);
  Text(img, "equal-area; pole at the centre", {int(560 * ly.s), int(690 * ly.s)}, 0.42 * ly.s,
       kGrey);
  Text(img, "azimuth deg from +x", {int(560 * ly.s), int(708 * ly.s)}, 0.42 * ly.s, kGrey);
  Text(img, "red: empty caps, radius deg", {int(560 * ly.s), int(726 * ly.s)}, 0.42 * ly.s, kRed);
  DrawGrid(img, ly);
  double lo = 0, hi = 0;
  const bool known = SigmaRange(in, &lo, &hi);
  DrawSamples(img, ly, in, lo, hi, known);
  if (known) DrawColourBar(img, ly, lo, hi);
  if (!known) Text(img, "sigma unknown", {int(680 * ly.s), int(235 * ly.s)}, 0.42 * ly.s, kGrey);
  DrawGaps(img, ly, in.gaps);
  for (size_t i = 0; i < lines.size(); ++i)
    Text(img, lines[i], {int(12 * ly.s), ly.text_top_px + ly.line_px * int(i)}, 0.5 * ly.s);
  std::vector<uint8_t> png;
  if (Status s = EncodePng(img, kFigurePngLevel, &png); !s.ok()) return s;
  return WriteFileAtomically(
      png_path, std::string_view(reinterpret_cast<const char*>(png.data()), png.size()));
}

}  // namespace pif
