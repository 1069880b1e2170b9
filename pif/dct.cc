#include "pif/dct.h"

#include <cmath>

namespace pif {
namespace {

constexpr double kPi = 3.14159265358979323846;

// Basis value a(u) cos((2x+1) u pi / 16) of the orthonormal 1-D DCT-II, in double.
double DctBasis(int u, int x) {
  const double a = u == 0 ? std::sqrt(1.0 / kDctSize) : std::sqrt(2.0 / kDctSize);
  return a * std::cos((2 * x + 1) * u * kPi / (2 * kDctSize));
}

// The 8x8 1-D DCT matrix C[u][x], in float, built once.
struct DctMatrix {
  float c[kDctSize][kDctSize];
  DctMatrix() {
    for (int u = 0; u < kDctSize; ++u)
      for (int x = 0; x < kDctSize; ++x) c[u][x] = static_cast<float>(DctBasis(u, x));
  }
};

const DctMatrix& Matrix() {
  static const DctMatrix m;
  return m;
}

// out = M * in (rows of the block) for transpose=false; out = M^T * in for transpose=true, where in
// and out are 8x8 row-major and the product acts on columns. Written as fixed-size loops the
// compiler vectorises across the 8 columns.
template <bool kTranspose>
void Pass(const float* in, float* out) {
  const auto& c = Matrix().c;
  for (int r = 0; r < kDctSize; ++r) {
    float acc[kDctSize] = {};
    for (int k = 0; k < kDctSize; ++k) {
      const float w = kTranspose ? c[k][r] : c[r][k];
      const float* row = in + k * kDctSize;
      for (int j = 0; j < kDctSize; ++j) acc[j] += w * row[j];
    }
    for (int j = 0; j < kDctSize; ++j) out[r * kDctSize + j] = acc[j];
  }
}

// 8x8 transpose, out = in^T.
void Transpose(const float* in, float* out) {
  for (int r = 0; r < kDctSize; ++r)
    for (int j = 0; j < kDctSize; ++j) out[j * kDctSize + r] = in[r * kDctSize + j];
}

}  // namespace

void ForwardDct8x8(const float* in, float* out) {
  // Y = C X C^T: columns first (C X), then rows via a transpose.
  float t[kDctBlockCoeffs], u[kDctBlockCoeffs], v[kDctBlockCoeffs];
  Pass<false>(in, t);  // t = C X
  Transpose(t, u);     // u = (C X)^T
  Pass<false>(u, v);   // v = C X^T C^T = Y^T
  Transpose(v, out);
}

void InverseDct8x8(const float* in, float* out) {
  // X = C^T Y C.
  float t[kDctBlockCoeffs], u[kDctBlockCoeffs], v[kDctBlockCoeffs];
  Pass<true>(in, t);  // t = C^T Y
  Transpose(t, u);
  Pass<true>(u, v);  // v = C^T (C^T Y)^T = X^T
  Transpose(v, out);
}

void ForwardDct8x8Reference(const double* in, double* out) {
  for (int v = 0; v < kDctSize; ++v)
    for (int u = 0; u < kDctSize; ++u) {
      double sum = 0.0;
      for (int y = 0; y < kDctSize; ++y)
        for (int x = 0; x < kDctSize; ++x)
          sum += DctBasis(u, x) * DctBasis(v, y) * in[y * kDctSize + x];
      out[v * kDctSize + u] = sum;
    }
}

void InverseDct8x8Reference(const double* in, double* out) {
  for (int y = 0; y < kDctSize; ++y)
    for (int x = 0; x < kDctSize; ++x) {
      double sum = 0.0;
      for (int v = 0; v < kDctSize; ++v)
        for (int u = 0; u < kDctSize; ++u)
          sum += DctBasis(u, x) * DctBasis(v, y) * in[v * kDctSize + u];
      out[y * kDctSize + x] = sum;
    }
}

const float* DctBasisMatrix() { return &Matrix().c[0][0]; }

const std::array<uint8_t, kDctBlockCoeffs>& ZigZagOrder() {
  static const std::array<uint8_t, kDctBlockCoeffs> order = [] {
    std::array<uint8_t, kDctBlockCoeffs> o{};
    int i = 0;
    // Walk the anti-diagonals s = u + v, alternating direction as JPEG does.
    for (int s = 0; s < 2 * kDctSize - 1; ++s) {
      for (int t = 0; t <= s; ++t) {
        const int v = (s % 2 == 0) ? s - t : t;  // even diagonals run up-right
        const int u = s - v;
        if (u < kDctSize && v < kDctSize) o[i++] = static_cast<uint8_t>(v * kDctSize + u);
      }
    }
    return o;
  }();
  return order;
}

}  // namespace pif
