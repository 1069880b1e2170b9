#pragma once
// YUYV (Y0 U Y1 V per pixel pair) to R, G, B, BT.601 full range: the one conversion both camera
// sources (V4L2, libcamera) use. The values stay gamma-encoded 8-bit codes; the rig's response
// linearises them.
#include <cstddef>
#include <cstdint>

namespace pif {

// One row of `width` YUYV pixels into three planes `plane_stride` values apart from `rgb`.
inline void YuyvRowToRgb(const uint8_t* row, int width, size_t plane_stride, uint16_t* rgb) {
  const auto clamp8 = [](double v) -> uint16_t {
    return v <= 0.0 ? 0 : v >= 255.0 ? 255 : static_cast<uint16_t>(v + 0.5);
  };
  for (int x = 0; x < width; ++x) {
    const uint8_t* pair = row + 4 * (x / 2);
    const double luma = row[2 * x], cb = pair[1] - 128.0, cr = pair[3] - 128.0;
    rgb[x] = clamp8(luma + 1.402 * cr);
    rgb[plane_stride + x] = clamp8(luma - 0.344136 * cb - 0.714136 * cr);
    rgb[2 * plane_stride + x] = clamp8(luma + 1.772 * cb);
  }
}

}  // namespace pif
