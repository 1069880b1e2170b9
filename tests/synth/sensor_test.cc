#include <gtest/gtest.h>

#include <cmath>

#include "synth/sensor.h"

namespace pif {
namespace {

constexpr double kStatTol = 0.03;  // relative: 19200 samples give ~1% standard error on a variance

struct Stats {
  double mean = 0, var = 0;
};

// Renders a uniform radiance through the sensor and returns the statistics of plane 1.
Stats Measure(const SensorModel& sensor, const Nuisances& n, double radiance,
              Frame* out = nullptr) {
  PlanarImage image(160, 120, 3, static_cast<float>(radiance));
  Frame f;
  ApplySensor(image, sensor, n, 42, &f);
  Stats s;
  const size_t count = f.plane_size();
  const int plane = f.channels == 3 ? 1 : 0;
  for (size_t i = 0; i < count; ++i) s.mean += f.pixels[plane * count + i];
  s.mean /= count;
  for (size_t i = 0; i < count; ++i) s.var += std::pow(f.pixels[plane * count + i] - s.mean, 2);
  s.var /= count - 1;
  if (out) *out = f;
  return s;
}

Nuisances Quiet() {
  Nuisances n;
  n.shot_noise = n.read_noise = n.black_level = false;
  return n;
}

double DnPerElectron(const SensorModel& s, bool black) {
  return ((1 << s.bit_depth) - 1 - (black ? s.black_level_dn : 0)) / s.full_well_e;
}

TEST(Sensor, ShotNoiseIsPoissonInElectrons) {
  SensorModel s;
  s.bit_depth = 16;
  Nuisances n = Quiet();
  n.shot_noise = true;
  const double radiance = 0.1;
  const double electrons = MeanElectrons(s, radiance);
  const Stats st = Measure(s, n, radiance);
  const double g = DnPerElectron(s, false);
  EXPECT_NEAR(st.mean, electrons * g, electrons * g * 0.005);
  EXPECT_NEAR(st.var, electrons * g * g, electrons * g * g * kStatTol);
  // Small means take the exact Poisson path.
  const double low = 20.0 / (s.exposure_s * s.electrons_per_unit);
  s.full_well_e = (1 << 16) - 1;  // one DN per electron
  const Stats lo = Measure(s, n, low);
  EXPECT_NEAR(lo.mean, 20.0, 0.2);
  EXPECT_NEAR(lo.var, 20.0, 20.0 * kStatTol);
}

TEST(Sensor, ReadNoiseAndBlackLevel) {
  SensorModel s;
  s.bit_depth = 16;
  s.black_level_dn = 1000;
  s.read_noise_e = 5.0;
  Nuisances n = Quiet();
  n.read_noise = true;
  n.black_level = true;
  const Stats st = Measure(s, n, 0.0);
  const double g = DnPerElectron(s, true);
  EXPECT_NEAR(st.mean, 1000.0, 1.0);  // 5 standard errors of the mean
  EXPECT_NEAR(std::sqrt(st.var), 5.0 * g, 5.0 * g * kStatTol);
  n.black_level = false;
  n.read_noise = false;
  EXPECT_EQ(Measure(s, n, 0.0).mean, 0.0);
}

TEST(Sensor, SaturationClipsAtFullWell) {
  SensorModel s;
  Nuisances n;
  Frame f;
  Measure(s, n, 1e3, &f);
  EXPECT_EQ(f.pixels[0], (1 << s.bit_depth) - 1);
  n.saturation = false;  // no full-well clip; the integer range still clips
  Measure(s, n, 1e3, &f);
  EXPECT_EQ(f.pixels[0], (1 << s.bit_depth) - 1);
  s.full_well_e = 1e12;
  const Stats st = Measure(s, Quiet(), 1.0);
  EXPECT_LT(st.mean, 10.0);
}

TEST(Sensor, BitDepthAndResponses) {
  SensorModel s;
  const Nuisances n = Quiet();
  const double half = 0.4 * s.full_well_e / (s.exposure_s * s.electrons_per_unit);
  for (int bits : {8, 10, 12, 16}) {
    s.bit_depth = bits;
    s.response = "linear";
    EXPECT_EQ(Measure(s, n, half).mean, std::round(0.4 * ((1 << bits) - 1))) << bits;
    s.response = "srgb";
    EXPECT_EQ(Measure(s, n, half).mean,
              std::round((1.055 * std::pow(0.4, 1 / 2.4) - 0.055) * ((1 << bits) - 1)));
    s.response = "gamma";
    EXPECT_EQ(Measure(s, n, half).mean, std::round(std::pow(0.4, 1 / 2.2) * ((1 << bits) - 1)));
  }
}

TEST(Sensor, BayerMosaicKeepsOneChannelPerPixel) {
  SensorModel s;
  Nuisances n = Quiet();
  n.bayer = true;
  PlanarImage image(4, 4, 3);
  for (int y = 0; y < 4; ++y)
    for (int x = 0; x < 4; ++x)
      for (int c = 0; c < 3; ++c) image.at(x, y, c) = 0.05f * (c + 1);
  Frame f;
  ApplySensor(image, s, n, 1, &f);
  ASSERT_EQ(f.channels, 1);
  EXPECT_EQ(f.bayer, "RGGB");
  EXPECT_LT(f.at(0, 0, 0), f.at(1, 0, 0));  // R < G
  EXPECT_EQ(f.at(1, 0, 0), f.at(0, 1, 0));  // both G
  EXPECT_LT(f.at(1, 0, 0), f.at(1, 1, 0));  // G < B
}

TEST(Sensor, SameSeedSameNoise) {
  SensorModel s;
  Nuisances n;
  PlanarImage image(32, 8, 3, 0.1f);
  Frame a, b, c;
  ApplySensor(image, s, n, 9, &a);
  ApplySensor(image, s, n, 9, &b);
  ApplySensor(image, s, n, 10, &c);
  EXPECT_EQ(a.pixels, b.pixels);
  EXPECT_NE(a.pixels, c.pixels);
}

}  // namespace
}  // namespace pif
