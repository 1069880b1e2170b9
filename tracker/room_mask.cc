#include "tracker/room_mask.h"

#include <algorithm>
#include <stdexcept>

namespace pif {

std::vector<uint8_t> RoomReflectionMask(const float* grey, int width, int height, double level,
                                        int grow_px) {
  if (width < 0 || height < 0 || grow_px < 0)
    throw std::invalid_argument("RoomReflectionMask: negative size or growth");
  const size_t n = static_cast<size_t>(width) * height;
  std::vector<uint8_t> mask(n, 0);
  for (size_t i = 0; i < n; ++i) mask[i] = grey[i] >= level;
  // Grow by one pixel per pass (a 3x3 dilation), grow_px passes.
  std::vector<uint8_t> grown(n);
  for (int pass = 0; pass < grow_px; ++pass) {
    for (int y = 0; y < height; ++y) {
      const int y0 = std::max(0, y - 1), y1 = std::min(height - 1, y + 1);
      for (int x = 0; x < width; ++x) {
        const int x0 = std::max(0, x - 1), x1 = std::min(width - 1, x + 1);
        uint8_t any = 0;
        for (int yy = y0; yy <= y1 && !any; ++yy)
          for (int xx = x0; xx <= x1; ++xx) any |= mask[static_cast<size_t>(yy) * width + xx];
        grown[static_cast<size_t>(y) * width + x] = any;
      }
    }
    mask.swap(grown);
  }
  return mask;
}

}  // namespace pif
