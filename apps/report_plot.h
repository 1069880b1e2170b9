#pragma once
// Line plots for bench reports (`pif bench all`): PNG files drawn with OpenCV, written atomically.

#include <string>
#include <utility>
#include <vector>

#include "pif/util/status.h"

namespace pif {

// One curve: a name for the legend and its (x, y) points, drawn in order.
struct PlotSeries {
  std::string name;
  std::vector<std::pair<double, double>> points;
};

// What a plot shows.
struct PlotSpec {
  std::string title;
  std::string x_label, y_label;
  bool log_x = false;  // logarithmic x axis (bytes, seconds)
  int width_px = 800, height_px = 500;
};

// Draws the series (each its own colour, with markers and a legend) and writes a PNG. Points with
// a non-finite coordinate (or x <= 0 on a log axis) are left out.
Status WriteLinePlot(const std::string& path, const PlotSpec& spec,
                     const std::vector<PlotSeries>& series);

}  // namespace pif
