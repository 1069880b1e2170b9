#pragma once
// Photographs in and relit images out: 8/16-bit PNG, JPEG and TIFF through OpenCV imgcodecs, EXR
// through OpenEXR. Pixels are planar floats (plane 0 = R, 1 = G, 2 = B; or one grey plane).

#include <string>

#include "pif/image.h"
#include "pif/util/status.h"

namespace pif {

// How an image's values relate to light: sRGB-encoded code values or linear radiance.
enum class ColorEncoding { kSrgb, kLinear };

// Name used in metadata and messages: "srgb" or "linear".
const char* ColorEncodingName(ColorEncoding e);

// A decoded image file.
struct LoadedImage {
  PlanarImage pixels;  // 1 or 3 planes; integer files scaled to [0, 1], EXR as stored (linear)
  int bit_depth = 8;   // 8 or 16 for integer files, 16 (half) or 32 for EXR
  ColorEncoding encoding = ColorEncoding::kSrgb;  // integer files: sRGB; EXR: linear
};

// Reads one image file. Alpha is dropped, grey stays one plane. With `to_linear`, sRGB integer
// files are decoded to linear light through a lookup table (encoding becomes kLinear). Fails with
// kNotFound (missing file) or kInvalidInput (not decodable, or a pixel format other than 8/16-bit
// or float), one line naming the file.
Status ReadImage(const std::string& path, LoadedImage* image, bool to_linear = false);

// Reads only the size of an image (width, height, channels after dropping alpha), decoding it.
Status ReadImageSize(const std::string& path, int* width, int* height, int* channels);

// Writes `image` (1 or 3 planes) atomically. `.png`: 8-bit (16-bit if `png16`) code values, the
// input clamped to [0, 1]; `.exr`: 32-bit float (ZIP), values as given; other extensions
// kInvalidInput.
Status WriteImage(const std::string& path, const PlanarImage& image, bool png16 = false);

}  // namespace pif
