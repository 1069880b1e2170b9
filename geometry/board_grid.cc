#include "geometry/board_grid.h"

namespace pif {

std::vector<Eigen::Vector3d> BoardGrid::InnerCorners() const {
  std::vector<Eigen::Vector3d> corners;
  corners.reserve(static_cast<size_t>(cols) * rows);
  for (int r = 0; r < rows; ++r) {
    for (int c = 0; c < cols; ++c) corners.emplace_back(c * square_m, r * square_m, 0.0);
  }
  return corners;
}

Eigen::Vector3d BoardGrid::Centre() const {
  return {0.5 * (cols - 1) * square_m, 0.5 * (rows - 1) * square_m, 0.0};
}

}  // namespace pif
