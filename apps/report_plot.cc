#include "apps/report_plot.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <opencv2/imgproc.hpp>

#include "pif/io/atomic_file.h"
#include "pif/io/image_codec.h"

namespace pif {
namespace {

// Distinct colours (BGR) for up to 10 series (the tableau palette), then repeated.
const cv::Scalar kColours[] = {{180, 119, 31},  {14, 127, 255}, {44, 160, 44},   {40, 39, 214},
                               {189, 103, 148}, {75, 86, 140},  {194, 119, 227}, {127, 127, 127},
                               {34, 189, 188},  {207, 190, 23}};
constexpr int kColourCount = sizeof(kColours) / sizeof(kColours[0]);
const cv::Scalar kInk(40, 40, 40), kGrid(225, 225, 225);
constexpr int kLeft = 80, kRight = 20, kTop = 40, kBottom = 60;  // margins (px)

std::string Label(double v) {
  char buf[32];
  const double a = std::abs(v);
  if (a != 0 && (a >= 1e5 || a < 1e-2)) {
    std::snprintf(buf, sizeof(buf), "%.0e", v);
  } else {
    std::snprintf(buf, sizeof(buf), a >= 100 ? "%.0f" : "%.3g", v);
  }
  return buf;
}

// A value range widened to round ends and its tick positions.
struct Axis {
  double lo = 0, hi = 1;
  bool log = false;
  std::vector<double> ticks;

  double Map(double v) const {  // 0..1 along the axis
    const double t = log ? std::log10(v) : v, a = log ? std::log10(lo) : lo;
    const double b = log ? std::log10(hi) : hi;
    return (t - a) / (b - a);
  }
};

Axis MakeAxis(double lo, double hi, bool log) {
  Axis ax;
  ax.log = log;
  if (!(hi > lo)) hi = lo + (log ? lo : 1.0), lo = log ? lo / 2 : lo - 1.0;
  if (log) {
    ax.lo = std::pow(10, std::floor(std::log10(lo))),
    ax.hi = std::pow(10, std::ceil(std::log10(hi)));
    for (double d = ax.lo; d <= ax.hi * 1.0001; d *= 10) ax.ticks.push_back(d);
    return ax;
  }
  const double raw = (hi - lo) / 5, mag = std::pow(10, std::floor(std::log10(raw)));
  const double step = raw / mag < 2 ? 2 * mag : raw / mag < 5 ? 5 * mag : 10 * mag;
  ax.lo = std::floor(lo / step) * step, ax.hi = std::ceil(hi / step) * step;
  for (double v = ax.lo; v <= ax.hi + step * 1e-6; v += step) ax.ticks.push_back(v);
  return ax;
}

bool Usable(const std::pair<double, double>& p, bool log_x) {
  return std::isfinite(p.first) && std::isfinite(p.second) && (!log_x || p.first > 0);
}

}  // namespace

Status WriteLinePlot(const std::string& path, const PlotSpec& spec,
                     const std::vector<PlotSeries>& series) {
  double x0 = std::numeric_limits<double>::infinity(), x1 = -x0, y0 = x0, y1 = -x0;
  for (const PlotSeries& s : series)
    for (const auto& p : s.points)
      if (Usable(p, spec.log_x)) {
        x0 = std::min(x0, p.first), x1 = std::max(x1, p.first);
        y0 = std::min(y0, p.second), y1 = std::max(y1, p.second);
      }
  if (!std::isfinite(x0)) return Status::InvalidInput("plot '" + spec.title + "' has no points");
  const Axis ax = MakeAxis(x0, x1, spec.log_x), ay = MakeAxis(y0, y1, false);
  const int w = spec.width_px, h = spec.height_px, pw = w - kLeft - kRight, ph = h - kTop - kBottom;
  cv::Mat img(h, w, CV_8UC3, cv::Scalar(255, 255, 255));
  auto px = [&](double x, double y) {
    return cv::Point(kLeft + int(std::lround(ax.Map(x) * pw)),
                     kTop + ph - int(std::lround(ay.Map(y) * ph)));
  };
  const int font = cv::FONT_HERSHEY_SIMPLEX;
  for (double t : ax.ticks) {
    cv::line(img, px(t, ay.lo), px(t, ay.hi), kGrid, 1);
    const cv::Point at = px(t, ay.lo);
    const std::string text = Label(t);
    int base = 0;
    const int tw = cv::getTextSize(text, font, 0.45, 1, &base).width;
    const int left = std::clamp(at.x - tw / 2, 0, w - tw - 2);  // inside the image at the edges
    cv::putText(img, text, {left, at.y + 20}, font, 0.45, kInk, 1, cv::LINE_AA);
  }
  for (double t : ay.ticks) {
    cv::line(img, px(ax.lo, t), px(ax.hi, t), kGrid, 1);
    const cv::Point at = px(ax.lo, t);
    cv::putText(img, Label(t), {8, at.y + 5}, font, 0.45, kInk, 1, cv::LINE_AA);
  }
  cv::rectangle(img, {kLeft, kTop}, {kLeft + pw, kTop + ph}, kInk, 1);
  cv::putText(img, spec.title, {kLeft, 18}, font, 0.6, kInk, 1, cv::LINE_AA);
  cv::putText(img, spec.x_label, {kLeft + pw / 2 - 60, h - 15}, font, 0.5, kInk, 1, cv::LINE_AA);
  cv::putText(img, spec.y_label, {kLeft, kTop - 6}, font, 0.45, kInk, 1, cv::LINE_AA);  // above
  for (size_t i = 0; i < series.size(); ++i) {
    const cv::Scalar colour = kColours[i % kColourCount];
    std::vector<cv::Point> pts;
    for (const auto& p : series[i].points)
      if (Usable(p, spec.log_x)) pts.push_back(px(p.first, p.second));
    if (pts.size() > 1) cv::polylines(img, pts, false, colour, 2, cv::LINE_AA);
    for (const cv::Point& p : pts) cv::circle(img, p, 4, colour, cv::FILLED, cv::LINE_AA);
    const int ly = kTop + 18 + 20 * int(i);
    cv::line(img, {kLeft + 12, ly - 4}, {kLeft + 36, ly - 4}, colour, 3);
    cv::putText(img, series[i].name, {kLeft + 42, ly}, font, 0.45, kInk, 1, cv::LINE_AA);
  }
  std::vector<uint8_t> png;
  if (Status s = EncodePng(img, kFigurePngLevel, &png); !s.ok())
    return Status::Internal("could not encode " + path + ": " + s.message());
  return WriteFileAtomically(path, std::string(png.begin(), png.end()));
}

}  // namespace pif
