// The parts of the libcamera source that need no libcamera (built with and without it): the
// options' rules and the unpacking of libcamera pixel formats into Frames.
#include <algorithm>
#include <cmath>

#include "capture/yuyv.h"

#include "capture/libcamera_source.h"

namespace pif {
namespace {

// How the values of a format lie in memory.
enum class Packing { k8Bit, k16BitLe, kCsi2p10, kCsi2p12, kRgb24, kRgb32, kYuyv };

// One supported libcamera format.
struct FormatInfo {
  std::string name;   // libcamera PixelFormat name, e.g. "SRGGB10_CSI2P"
  Packing packing;    // memory layout
  int bit_depth;      // bits per value
  std::string bayer;  // 2x2 mosaic pattern, "" for none
  int r, g, b;        // byte offsets of red, green and blue in an RGB pixel
};

constexpr double kMaxExposure_s = 2147.0;  // controls::ExposureTime is int32 microseconds
constexpr double kMinExposure_s = 1e-6;    // one microsecond, the control's unit
constexpr double kMaxGain = 1e4;           // far above any sensor; catches unit mix-ups (dB)

// The Bayer formats of one bit depth and packing, in libcamera's names.
void AddBayer(int bits, Packing packing, std::vector<FormatInfo>* table) {
  const std::string suffix =
      packing == Packing::k8Bit || packing == Packing::k16BitLe ? "" : "_CSI2P";
  for (const char* pattern : {"RGGB", "GRBG", "GBRG", "BGGR"}) {
    std::string name = "S";  // appended piecewise: GCC 12 warns (-Wrestrict) on "S" + string
    name.append(pattern).append(std::to_string(bits)).append(suffix);
    table->push_back({name, packing, bits, pattern, 0, 0, 0});
  }
}

// Every supported format, best first: more bits, unpacked before packed, raw before processed.
std::vector<FormatInfo> BuildTable() {
  std::vector<FormatInfo> t;
  AddBayer(16, Packing::k16BitLe, &t);
  AddBayer(12, Packing::k16BitLe, &t);
  AddBayer(12, Packing::kCsi2p12, &t);
  AddBayer(10, Packing::k16BitLe, &t);
  AddBayer(10, Packing::kCsi2p10, &t);
  AddBayer(8, Packing::k8Bit, &t);
  t.push_back({"R12", Packing::k16BitLe, 12, "", 0, 0, 0});
  t.push_back({"R10", Packing::k16BitLe, 10, "", 0, 0, 0});
  t.push_back({"R8", Packing::k8Bit, 8, "", 0, 0, 0});
  t.push_back({"RGB888", Packing::kRgb24, 8, "", 2, 1, 0});  // memory B, G, R
  t.push_back({"BGR888", Packing::kRgb24, 8, "", 0, 1, 2});  // memory R, G, B
  t.push_back({"XRGB8888", Packing::kRgb32, 8, "", 2, 1, 0});
  t.push_back({"XBGR8888", Packing::kRgb32, 8, "", 0, 1, 2});
  t.push_back({"YUYV", Packing::kYuyv, 8, "", 0, 0, 0});
  return t;
}

const std::vector<FormatInfo>& Table() {
  static const std::vector<FormatInfo> table = BuildTable();
  return table;
}

const FormatInfo* FindFormat(const std::string& name) {
  for (const FormatInfo& f : Table()) {
    if (f.name == name) return &f;
  }
  return nullptr;
}

// Bytes of one row of `width` pixels without padding.
size_t RowBytes(Packing packing, int width) {
  const size_t w = static_cast<size_t>(width);
  switch (packing) {
    case Packing::k8Bit:
      return w;
    case Packing::k16BitLe:
      return 2 * w;
    case Packing::kCsi2p10:
      return (w + 3) / 4 * 5;
    case Packing::kCsi2p12:
      return (w + 1) / 2 * 3;
    case Packing::kRgb24:
      return 3 * w;
    case Packing::kRgb32:
      return 4 * w;
    case Packing::kYuyv:
      return (w + 1) / 2 * 4;
  }
  return 0;
}

// One row of single-plane values (8-bit, 16-bit little-endian or MIPI CSI-2 packed).
void UnpackMonoRow(const FormatInfo& f, const uint8_t* row, int width, uint16_t* out) {
  const uint16_t mask = static_cast<uint16_t>((1u << f.bit_depth) - 1);
  for (int x = 0; x < width; ++x) {
    switch (f.packing) {
      case Packing::k8Bit:
        out[x] = row[x];
        break;
      case Packing::k16BitLe:
        out[x] = (row[2 * x] | (row[2 * x + 1] << 8)) & mask;
        break;
      case Packing::kCsi2p10: {  // 4 pixels in 5 bytes: 4 high bytes, then 2 low bits each
        const uint8_t* group = row + 5 * (x / 4);
        out[x] = static_cast<uint16_t>((group[x % 4] << 2) | ((group[4] >> (2 * (x % 4))) & 3));
        break;
      }
      case Packing::kCsi2p12: {  // 2 pixels in 3 bytes: 2 high bytes, then 4 low bits each
        const uint8_t* group = row + 3 * (x / 2);
        out[x] = static_cast<uint16_t>((group[x % 2] << 4) | ((group[2] >> (4 * (x % 2))) & 15));
        break;
      }
      default:
        break;
    }
  }
}

// One row of RGB (24 or 32 bits a pixel) or YUYV into three planes `n` values apart from `rgb`.
void UnpackColourRow(const FormatInfo& f, const uint8_t* row, int width, size_t n, uint16_t* rgb) {
  const int step = f.packing == Packing::kRgb24 ? 3 : 4;
  for (int x = 0; x < width; ++x) {
    if (f.packing == Packing::kYuyv) {
      YuyvRowToRgb(row, width, n, rgb);  // capture/yuyv.h
      return;
    } else {
      const uint8_t* px = row + static_cast<size_t>(step) * x;
      rgb[x] = px[f.r], rgb[n + x] = px[f.g], rgb[2 * n + x] = px[f.b];
    }
  }
}

}  // namespace

bool LibcameraOptions::Check(std::string* why) const {
  auto fail = [why](const char* rule) {
    if (why != nullptr) *why = rule;
    return false;
  };
  if (width < 0 || height < 0 || (width == 0) != (height == 0)) {
    return fail("width and height must both be positive (pixels), or both 0 for the default");
  }
  if (!(exposure_s >= kMinExposure_s && exposure_s <= kMaxExposure_s)) {
    return fail("exposure_s must be in [1e-6, 2147] seconds");
  }
  if (!(analogue_gain >= 1.0 && analogue_gain <= kMaxGain)) {
    return fail("analogue_gain must be a multiplier in [1, 10000]");
  }
  if (colour_gains && !((*colour_gains)[0] > 0.0 && (*colour_gains)[1] > 0.0 &&
                        std::isfinite((*colour_gains)[0]) && std::isfinite((*colour_gains)[1]))) {
    return fail("colour_gains must be two positive finite gains {red, blue}");
  }
  if (buffer_count < 2 || buffer_count > 32) return fail("buffer_count must be in [2, 32]");
  if (timeout_ms <= 0) return fail("timeout_ms must be positive");
  if (timeout_ms <= exposure_s * 1000.0) return fail("timeout_ms must exceed exposure_s");
  return true;
}

bool LibcameraFormatSupported(const std::string& format) { return FindFormat(format) != nullptr; }

const std::vector<std::string>& LibcameraFormatsBestFirst() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> n;
    for (const FormatInfo& f : Table()) n.push_back(f.name);
    return n;
  }();
  return names;
}

Status UnpackLibcameraPixels(const std::string& format, const uint8_t* data, size_t bytes,
                             int width, int height, int stride_bytes, Frame* frame) {
  const FormatInfo* f = FindFormat(format);
  if (f == nullptr) {
    return Status::DeviceError(
        "libcamera pixel format " + format +
        " is not supported (use raw Bayer, R8-R12, RGB888/XRGB8888 or YUYV)");
  }
  const size_t row_bytes = RowBytes(f->packing, width);
  const size_t stride = stride_bytes > 0 ? static_cast<size_t>(stride_bytes) : row_bytes;
  if (width <= 0 || height <= 0 || stride < row_bytes ||
      bytes < stride * (static_cast<size_t>(height) - 1) + row_bytes) {
    return Status::DeviceError("libcamera buffer of " + std::to_string(bytes) +
                               " bytes is too short for " + format + " " + std::to_string(width) +
                               "x" + std::to_string(height));
  }
  const bool colour = f->packing == Packing::kRgb24 || f->packing == Packing::kRgb32 ||
                      f->packing == Packing::kYuyv;
  frame->width = width, frame->height = height, frame->channels = colour ? 3 : 1;
  frame->bit_depth = f->bit_depth, frame->bayer = f->bayer;
  frame->pixels.assign(frame->channels * frame->plane_size(), 0);
  for (int y = 0; y < height; ++y) {
    const uint8_t* row = data + stride * y;
    uint16_t* out = frame->pixels.data() + static_cast<size_t>(y) * width;
    if (colour) {
      UnpackColourRow(*f, row, width, frame->plane_size(), out);
    } else {
      UnpackMonoRow(*f, row, width, out);
    }
  }
  return Status::Ok();
}

}  // namespace pif
