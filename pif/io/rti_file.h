#pragma once
// Cultural Heritage Imaging's "universal" `.rti` file with hemispherical-harmonic (HSH) terms, the
// file RTIViewer opens (docs/formats.md):
//   #HSH1.2                 first line; further '#' lines are comments (we keep metadata there)
//   3                       RTI type (3 = HSH)
//   W H 3                   width, height, colour channels
//   T 2 1                   terms per channel (4, 9 or 16), basis type, element size (1 = byte)
//   float32 scale[T], float32 bias[T]   little endian, straight after the text
//   W*H pixels, rows bottom to top: R[T] G[T] B[T] bytes; value = byte / 255 * scale + bias
// (RTIViewer 1.1 Hsh::loadData with urti = true; Relight LRti::loadHSH). The reader is safe on any
// input: a bad header gives one kInvalidInput line, allocations are bounded by the file size.

#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>

#include "pif/image.h"
#include "pif/util/status.h"

namespace pif {

// Terms per channel a `.rti` HSH file may hold: orders 2, 3 and 4 of Gautron et al. 2004.
constexpr int kHshTerms4 = 4;
constexpr int kHshTerms9 = 9;
constexpr int kHshTerms16 = 16;
// Whether `terms` is 4, 9 or 16.
bool IsHshTermCount(int terms);

// Evaluates the HSH basis (the terms of hshfitter, RTIViewer and Relight, with the
// mathematically correct s^3 in terms 9 and 15) at a unit light direction in the RTI frame (x
// right, y up in the image, z towards the camera): θ = acos(z), φ = atan2(y, x). out[0 .. terms).
// No zenith clamp (viewers clamp θ; fit only inside their clamp). Throws std::invalid_argument
// for a term count other than 4, 9, 16.
void EvalHsh(int terms, const Eigen::Vector3d& dir_rti, double* out);

// The content of an HSH `.rti` file, decoded: coefficients in the unit of the displayed code
// value (a viewer shows clamp(Σ c_k H_k, 0, 1) * 255).
struct RtiHshImage {
  int terms = kHshTerms9;             // 4, 9 or 16
  PlanarImage coeffs;                 // 3 * terms planes, plane c * terms + k; row 0 = image top
  std::vector<std::string> comments;  // '#' lines after the first, without the '#'

  int width() const { return coeffs.width(); }
  int height() const { return coeffs.height(); }
};

// One term's quantisation: value = byte / 255 * scale + bias (shared by R, G and B).
struct RtiTermQuant {
  float scale = 1.0f;  // max - min over pixels and channels (1 if constant)
  float bias = 0.0f;   // min over pixels and channels
};

// The writer's per-term quantisation of `image` (hshfitter's min/max rule).
std::vector<RtiTermQuant> RtiQuantisation(const RtiHshImage& image);

// The file bytes of `image`. Fails (kInvalidInput) for a bad term count, an empty or non-3-colour
// image, non-finite coefficients or a comment holding a line break.
Status SerializeRti(const RtiHshImage& image, std::string* bytes);

// Parses a whole `.rti` file held in memory; `name` prefixes the one-line error message.
Status ParseRti(std::string_view bytes, const std::string& name, RtiHshImage* image);

// Writes `image` atomically (pif/io/atomic_file.h).
Status WriteRtiFile(const std::string& path, const RtiHshImage& image);

// Reads and parses a `.rti` file (kNotFound if missing).
Status ReadRtiFile(const std::string& path, RtiHshImage* image);

// The code value a viewer shows for channel c at pixel (x, y) under a light (RTI frame), before
// the clamp to [0, 1].
double EvalRtiPixel(const RtiHshImage& image, int x, int y, int c, const Eigen::Vector3d& dir_rti);

}  // namespace pif
