#pragma once
// HP's Polynomial Texture Map, `PTM_FORMAT_LRGB` (Malzbender et al. 2001; PtmFormat12.pdf; read
// as RTIViewer 1.1 LRGBPtm and Relight LRti::loadPTM do, docs/formats.md):
//   PTM_1.2 / PTM_FORMAT_LRGB / width / height     one per line
//   s0 .. s5        6 float scales;   b0 .. b5     6 integer biases (0..255)
//   W*H*6 coefficient bytes, then W*H*3 RGB bytes, each block rows bottom to top
//   (PTM_1.1: 9 bytes a0..a5 R G B per pixel, interleaved)
// with a_i = s_i (byte - b_i), L(lu, lv) = a0 lu^2 + a1 lv^2 + a2 lu lv + a3 lu + a4 lv + a5 and a
// displayed code value of RGB/255 * L/255. The reader is safe on any input (one kInvalidInput
// line, allocations bounded by the file size).

#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>

#include "pif/image.h"
#include "pif/util/status.h"

namespace pif {

// Polynomial terms of an LRGB PTM.
constexpr int kPtmTerms = 6;

// The 6 PTM terms (lu^2, lv^2, lu lv, lu, lv, 1) of a unit light direction in the RTI frame (x
// right, y up in the image, z towards the camera): lu = x, lv = y.
void EvalPtmBasis(const Eigen::Vector3d& dir_rti, double* out);

// The content of an LRGB PTM file, decoded.
struct PtmLrgbImage {
  PlanarImage coeffs;  // 6 planes a0..a5 (file order); L = 255 is a gain of 1; row 0 = image top
  PlanarImage rgb;     // 3 planes, the RGB bytes / 255, in [0, 1]

  int width() const { return coeffs.width(); }
  int height() const { return coeffs.height(); }
};

// One coefficient's quantisation: a = scale * (byte - bias).
struct PtmCoeffQuant {
  float scale = 1.0f;  // > 0
  int bias = 0;        // 0..255
};

// The writer's quantisation: per coefficient, the smallest scale whose byte range (with an integer
// bias) holds every pixel's value.
std::vector<PtmCoeffQuant> PtmQuantisation(const PtmLrgbImage& image);

// The PTM_1.2 LRGB file bytes of `image`. Fails (kInvalidInput) for an empty image, mismatched
// planes or non-finite values.
Status SerializePtm(const PtmLrgbImage& image, std::string* bytes);

// Parses a whole PTM_1.2 (or PTM_1.1) LRGB file held in memory; `name` prefixes the message.
Status ParsePtm(std::string_view bytes, const std::string& name, PtmLrgbImage* image);

// Writes `image` atomically.
Status WritePtmFile(const std::string& path, const PtmLrgbImage& image);

// Reads and parses a `.ptm` file (kNotFound if missing).
Status ReadPtmFile(const std::string& path, PtmLrgbImage* image);

// The code value a viewer shows for channel c at pixel (x, y) under a light (RTI frame), before
// the clamp to [0, 1]: rgb_c * L / 255.
double EvalPtmPixel(const PtmLrgbImage& image, int x, int y, int c, const Eigen::Vector3d& dir_rti);

}  // namespace pif
