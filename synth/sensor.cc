#include "synth/sensor.h"

#include <algorithm>
#include <cmath>

#include "pif/srgb.h"
#include "pif/util/random.h"

namespace pif {

uint64_t MixSeed(uint64_t seed, uint64_t a, uint64_t b) {
  uint64_t z = seed ^ (a * 0x9E3779B97F4A7C15ull) ^ (b * 0xC2B2AE3D27D4EB4Full);
  for (int i = 0; i < 2; ++i) {
    z += 0x9E3779B97F4A7C15ull;
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    z ^= z >> 31;
  }
  return z;
}

double MeanElectrons(const SensorModel& sensor, double radiance) {
  return std::max(radiance, 0.0) * sensor.exposure_s * sensor.electrons_per_unit;
}

double ApplyResponse(const SensorModel& sensor, double v) {
  if (sensor.response == "linear") return v;
  v = std::clamp(v, 0.0, 1.0);
  if (sensor.response == "srgb") {
    return LinearToSrgb(v);
  }
  return std::pow(v, 1.0 / sensor.gamma);
}

double ElectronsToValue(const SensorModel& sensor, const Nuisances& nuisances, double electrons) {
  const double max_value = static_cast<double>((1 << sensor.bit_depth) - 1);
  const double black = nuisances.black_level ? sensor.black_level_dn : 0.0;
  return black + ApplyResponse(sensor, electrons / sensor.full_well_e) * (max_value - black);
}

int BayerChannel(const std::string& pattern, int x, int y) {
  const char c = pattern[(y & 1) * 2 + (x & 1)];
  return c == 'R' ? 0 : (c == 'G' ? 1 : 2);
}

namespace {

// Standard normal variates by Box-Muller in single precision (noise needs no more), two per call
// of the generator; the stream is still a pure function of the seed.
class FastNormal {
 public:
  explicit FastNormal(uint64_t seed) : rng_(seed) {}
  double operator()() {
    if (has_spare_) {
      has_spare_ = false;
      return spare_;
    }
    const uint64_t bits = rng_.Next();
    const float u1 = (static_cast<float>(bits >> 40) + 0.5f) * 0x1.0p-24f;  // (0, 1)
    const float u2 = static_cast<float>((bits >> 16) & 0xFFFFFF) * 0x1.0p-24f;
    const float r = std::sqrt(-2.0f * std::log(u1));
    float sn, cs;
    sincosf(6.2831853f * u2, &sn, &cs);
    spare_ = r * sn;
    has_spare_ = true;
    return r * cs;
  }
  Rng& rng() { return rng_; }

 private:
  Rng rng_;
  bool has_spare_ = false;
  double spare_ = 0.0;
};

}  // namespace

void ApplySensor(const PlanarImage& radiance, const SensorModel& sensor, const Nuisances& nuisances,
                 uint64_t seed, Frame* frame) {
  const int w = radiance.width(), h = radiance.height();
  frame->width = w;
  frame->height = h;
  frame->bit_depth = sensor.bit_depth;
  frame->channels = nuisances.bayer ? 1 : 3;
  frame->bayer = nuisances.bayer ? sensor.bayer : "";
  frame->exposure_s = sensor.exposure_s;
  frame->pixels.assign(static_cast<size_t>(frame->channels) * w * h, 0);
  const double max_value = static_cast<double>((1 << sensor.bit_depth) - 1);
  const double read_sigma = nuisances.read_noise ? sensor.read_noise_e : 0.0;
  const double scale = sensor.exposure_s * sensor.electrons_per_unit;
  for (int y = 0; y < h; ++y) {
    FastNormal normal(MixSeed(seed, static_cast<uint64_t>(y), 0x5E5u));
    for (int x = 0; x < w; ++x) {
      for (int c = 0; c < 3; ++c) {
        if (nuisances.bayer && BayerChannel(sensor.bayer, x, y) != c) continue;
        const double mean = std::max(static_cast<double>(radiance.at(x, y, c)), 0.0) * scale;
        double e = mean;
        if (nuisances.shot_noise && mean > 64.0) {
          // Poisson + read noise, merged into one Gaussian.
          e = mean + std::sqrt(mean + read_sigma * read_sigma) * normal();
        } else {
          if (nuisances.shot_noise) e = static_cast<double>(normal.rng().Poisson(mean));
          if (read_sigma > 0.0) e += read_sigma * normal();
        }
        if (nuisances.saturation) e = std::min(e, sensor.full_well_e);
        const double v =
            std::clamp(std::round(ElectronsToValue(sensor, nuisances, e)), 0.0, max_value);
        const int plane = nuisances.bayer ? 0 : c;
        frame->pixels[plane * frame->plane_size() + static_cast<size_t>(y) * w + x] =
            static_cast<uint16_t>(v);
      }
    }
  }
}

}  // namespace pif
