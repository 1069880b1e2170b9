#pragma once
// The sRGB transfer function (IEC 61966-2-1) and its inverse: the one definition for the whole
// project (photographs, the synthetic sensor, the response curves, the scores).
#include "pif/image.h"

namespace pif {

// Linear value of an sRGB code in [0, 1]; values outside are mirrored through 0 and extended with
// the same curve (so dark noise keeps its sign).
double SrgbToLinear(double code);
float SrgbToLinear(float code);
// sRGB code of a linear value, with the same extension outside [0, 1].
double LinearToSrgb(double linear);
float LinearToSrgb(float linear);

// Converts every value of `image` in place.
void SrgbToLinear(PlanarImage* image);
void LinearToSrgb(PlanarImage* image);

}  // namespace pif
