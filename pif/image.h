#pragma once
// Image containers of the core: planar float images, so per-plane loops stream memory.

#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <vector>

namespace pif {

// A planar image of `planes` float planes, each width x height, row-major; plane p at offset
// p * width * height. Pixel values are in the unit the owner states (usually linear radiance).
class PlanarImage {
 public:
  PlanarImage() = default;
  // Allocates planes x height x width floats set to `fill`; throws std::invalid_argument on a
  // negative size.
  PlanarImage(int width, int height, int planes, float fill = 0.0f);

  int width() const { return width_; }
  int height() const { return height_; }
  int planes() const { return planes_; }
  // Number of pixels in one plane.
  size_t plane_size() const { return static_cast<size_t>(width_) * height_; }
  bool empty() const { return data_.empty(); }

  // Pointer to the first pixel of plane p.
  float* plane(int p) { return data_.data() + p * plane_size(); }
  const float* plane(int p) const { return data_.data() + p * plane_size(); }
  // Pixel (x, y) of plane p.
  float& at(int x, int y, int p) { return plane(p)[static_cast<size_t>(y) * width_ + x]; }
  float at(int x, int y, int p) const { return plane(p)[static_cast<size_t>(y) * width_ + x]; }

  std::vector<float>& data() { return data_; }
  const std::vector<float>& data() const { return data_; }

 private:
  int width_ = 0;
  int height_ = 0;
  int planes_ = 0;
  std::vector<float> data_;
};

// Index of the real SH coefficient (l, m), -l <= m <= l, in the order of the paper: k = l^2 + l +
// m.
constexpr int ShIndex(int l, int m) { return l * l + l + m; }
// Number of SH coefficients of bands 0..lmax.
constexpr int ShCount(int lmax) { return (lmax + 1) * (lmax + 1); }

// Basis of stored coefficients: the paper's SH, or the SH orthonormalised on the upper hemisphere
// z >= 0 of the light frame (Gram–Schmidt in ShIndex order; same span, bounded coefficients for
// table-top data; see ShFromBasis in pif/sh.h).
enum class ShBasisKind { kSh = 0, kHemisphereSh = 1 };

// SH coefficient maps of a dataset: for each colour channel c and coefficient k, one map; plane
// index c * ShCount(lmax) + k. Coefficients are in the unit of the fitted radiance.
struct ShMaps {
  int lmax = 0;                          // highest band
  int channels = 0;                      // colour channels (1 grey, 3 RGB)
  ShBasisKind basis = ShBasisKind::kSh;  // basis the coefficients are expressed in
  PlanarImage coeffs;                    // channels * ShCount(lmax) planes

  // Allocates zeroed maps; throws std::invalid_argument for a negative size or lmax.
  ShMaps(int width, int height, int channels_in, int lmax_in);
  ShMaps() = default;

  int width() const { return coeffs.width(); }
  int height() const { return coeffs.height(); }
  int coeff_count() const { return ShCount(lmax); }
  // Map of coefficient k of channel c.
  float* map(int c, int k) { return coeffs.plane(c * coeff_count() + k); }
  const float* map(int c, int k) const { return coeffs.plane(c * coeff_count() + k); }
};

}  // namespace pif
