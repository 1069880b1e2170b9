#pragma once
// The sensor model: linear radiance -> exposure -> electrons -> shot noise (Poisson) and read noise
// (Gaussian) -> saturation at full well -> black level -> response (linear, sRGB, gamma) -> integer
// values at the bit depth -> optional Bayer mosaic. Each step switchable through Nuisances.

#include <cstdint>

#include "pif/image.h"
#include "pif/io/frame_source.h"
#include "synth/scene.h"

namespace pif {

// Mean electrons of a pixel of radiance L (W/(m^2 sr)): L * exposure_s * electrons_per_unit.
double MeanElectrons(const SensorModel& sensor, double radiance);
// The response curve applied to v = electrons / full_well (linear: v; srgb: the sRGB OETF;
// gamma: v^(1/gamma)); v is clamped to [0, 1] for the non-linear curves.
double ApplyResponse(const SensorModel& sensor, double v);
// Output value (before rounding) of `electrons` with the black level and response applied, not
// clamped to the range of the bit depth.
double ElectronsToValue(const SensorModel& sensor, const Nuisances& nuisances, double electrons);

// Converts a 3-plane radiance image into a frame at the sensor's bit depth. Noise comes from one
// seeded stream per image row (derived from `seed`), so the result does not depend on threading.
void ApplySensor(const PlanarImage& radiance, const SensorModel& sensor, const Nuisances& nuisances,
                 uint64_t seed, Frame* frame);

// Colour channel (0 R, 1 G, 2 B) of pixel (x, y) of a Bayer pattern such as "RGGB".
int BayerChannel(const std::string& pattern, int x, int y);

// A well-mixed 64-bit seed from a base seed and two indices (SplitMix64 finalizer).
uint64_t MixSeed(uint64_t seed, uint64_t a, uint64_t b);

}  // namespace pif
