#include "pif/srgb.h"

#include <cmath>

namespace pif {
namespace {

template <typename T>
T SrgbToLinearT(T v) {
  const T a = std::fabs(v);
  const T lin = a <= T(0.04045) ? a / T(12.92) : std::pow((a + T(0.055)) / T(1.055), T(2.4));
  return std::copysign(lin, v);
}

template <typename T>
T LinearToSrgbT(T v) {
  const T a = std::fabs(v);
  const T enc = a <= T(0.0031308) ? a * T(12.92) : T(1.055) * std::pow(a, T(1) / T(2.4)) - T(0.055);
  return std::copysign(enc, v);
}

}  // namespace

double SrgbToLinear(double code) { return SrgbToLinearT(code); }
float SrgbToLinear(float code) { return SrgbToLinearT(code); }
double LinearToSrgb(double linear) { return LinearToSrgbT(linear); }
float LinearToSrgb(float linear) { return LinearToSrgbT(linear); }

void SrgbToLinear(PlanarImage* image) {
  for (float& v : image->data()) v = SrgbToLinear(v);
}

void LinearToSrgb(PlanarImage* image) {
  for (float& v : image->data()) v = LinearToSrgb(v);
}

}  // namespace pif
