#pragma once
// The 8x8 orthonormal DCT-II of the inter-pixel codec (JPEG's transform, scaled so that it is
// orthonormal: sum of squares is preserved, so quantisation error in the DCT domain equals the
// error in the pixel domain, Parseval). Blocks are row-major 64-float arrays.

#include <array>
#include <cstdint>

namespace pif {

// Side of a DCT block, in pixels.
constexpr int kDctSize = 8;
// Coefficients per block.
constexpr int kDctBlockCoeffs = kDctSize * kDctSize;

// Fast separable 8x8 DCT-II: out[v*8+u] = sum_xy a(u) a(v) cos(..x..u) cos(..y..v) in[y*8+x],
// a(0) = sqrt(1/8), a(u>0) = sqrt(2/8). `in` and `out` may not alias.
void ForwardDct8x8(const float* in, float* out);
// Fast separable inverse (DCT-III) of ForwardDct8x8. `in` and `out` may not alias.
void InverseDct8x8(const float* in, float* out);

// Slow reference: the direct quadruple sum in double, for tests of the fast kernels.
void ForwardDct8x8Reference(const double* in, double* out);
// Slow reference inverse: the direct quadruple sum in double.
void InverseDct8x8Reference(const double* in, double* out);

// The 1-D orthonormal DCT-II matrix of the fast kernels, C[u][x] at [u * 8 + x] (float): a 1-D
// inverse is x_i = sum_u C[u][i] y_u.
const float* DctBasisMatrix();

// Zig-zag scan of an 8x8 block (JPEG order): ZigZagOrder()[i] is the raster index (v*8+u) of the
// i-th coefficient, low frequencies first.
const std::array<uint8_t, kDctBlockCoeffs>& ZigZagOrder();

}  // namespace pif
