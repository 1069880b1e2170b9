#pragma once
// The grid of a calibration board, counted one way everywhere: inner corners (OpenCV's count), not
// squares. The synthetic camera draws it, calibration detects it. Board frame: origin at the first
// inner corner, x along a row, y down a column, z into the board; metres.

#include <Eigen/Core>
#include <vector>

namespace pif {

// cols x rows inner corners (squares: cols + 1 by rows + 1) of side square_m.
struct BoardGrid {
  int cols = 9;             // inner corners along a row
  int rows = 6;             // inner corners along a column
  double square_m = 0.025;  // square side, metres

  // The inner corners in the board frame (z = 0), row by row.
  std::vector<Eigen::Vector3d> InnerCorners() const;
  // The centre of the inner corners in the board frame.
  Eigen::Vector3d Centre() const;
};

}  // namespace pif
