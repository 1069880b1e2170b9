// Tests of directional relighting: fast kernel against the reference, linearity, clamping,
// ringing windows on a shadow edge, threads, bad input.
#include "pif/relight.h"

#include <gtest/gtest.h>

#include <cmath>

#include "pif/sh.h"
#include "pif/sph_grid.h"
#include "pif/util/random.h"
#include "tests/pif/codec_test_util.h"

namespace pif {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kFloatKernelTol = 2e-5;  // float accumulation of 25 terms of size ~1

using testing::RandomMaps;

std::vector<DirectionalLight> RandomLights(int n, uint64_t seed) {
  Rng rng(seed);
  std::vector<DirectionalLight> lights;
  for (int i = 0; i < n; ++i) {
    DirectionalLight l;
    l.dir_in_light = ShDirection(rng.Uniform(0, 1.5), rng.Uniform(0, 2 * kPi));
    l.rgb = Eigen::Vector3d(rng.Uniform(0, 2), rng.Uniform(0, 2), rng.Uniform(0, 2));
    lights.push_back(l);
  }
  return lights;
}

double MaxDiff(const PlanarImage& a, const PlanarImage& b) {
  double m = 0.0;
  for (size_t i = 0; i < a.data().size(); ++i)
    m = std::max(m, std::abs(double(a.data()[i]) - b.data()[i]));
  return m;
}

TEST(Relight, FastMatchesReference) {
  // 37x13 pixels: the last tile is partial; 25 planes: the 4-plane loop has a remainder.
  for (ShBasisKind basis : {ShBasisKind::kSh, ShBasisKind::kHemisphereSh}) {
    for (ShWindow window : {ShWindow::kNone, ShWindow::kHanning, ShWindow::kLanczos}) {
      const ShMaps maps = RandomMaps(37, 13, 3, 4, basis, 41);
      const std::vector<DirectionalLight> lights = RandomLights(8, 42);
      RelightOptions o;
      o.window = window;
      const PlanarImage fast = RelightDirectional(maps, lights, o);
      const PlanarImage ref = RelightReference(maps, lights, o);
      double scale = 0.0;
      for (float v : ref.data()) scale = std::max(scale, double(std::abs(v)));
      EXPECT_LT(MaxDiff(fast, ref), kFloatKernelTol * std::max(1.0, scale));
    }
  }
}

TEST(Relight, LinearInLightsAndClampedAtZero) {
  const ShMaps maps = RandomMaps(20, 7, 3, 3, ShBasisKind::kSh, 43);
  const std::vector<DirectionalLight> a = RandomLights(3, 44), b = RandomLights(5, 45);
  std::vector<DirectionalLight> ab = a;
  ab.insert(ab.end(), b.begin(), b.end());
  RelightOptions raw;
  raw.clamp_negative = false;
  const PlanarImage ia = RelightDirectional(maps, a, raw), ib = RelightDirectional(maps, b, raw);
  const PlanarImage iab = RelightDirectional(maps, ab, raw);
  double err = 0.0;
  bool any_negative = false;
  for (size_t i = 0; i < iab.data().size(); ++i) {
    err = std::max(err, std::abs(double(iab.data()[i]) - ia.data()[i] - ib.data()[i]));
    any_negative = any_negative || iab.data()[i] < 0.0f;
  }
  EXPECT_LT(err, kFloatKernelTol * 10);
  EXPECT_TRUE(any_negative);  // random coefficients do go negative
  const PlanarImage clamped = RelightDirectional(maps, ab);
  for (size_t i = 0; i < clamped.data().size(); ++i)
    EXPECT_EQ(clamped.data()[i], std::max(0.0f, iab.data()[i]));
}

TEST(Relight, OneChannelMapsUseMeanIntensityAndThreadsAgree) {
  const ShMaps grey = RandomMaps(2000, 3, 1, 4, ShBasisKind::kSh, 46);
  std::vector<DirectionalLight> lights = RandomLights(4, 47);
  const PlanarImage out = RelightDirectional(grey, lights);
  EXPECT_EQ(out.planes(), 1);
  EXPECT_LT(MaxDiff(out, RelightReference(grey, lights)), kFloatKernelTol);
  RelightOptions two;
  two.threads = 2;
  EXPECT_EQ(RelightDirectional(grey, lights, two).data(), out.data());
}

TEST(Relight, BadInputIsRejected) {
  const ShMaps maps = RandomMaps(4, 4, 3, 2, ShBasisKind::kSh, 48);
  DirectionalLight bad;
  bad.dir_in_light = Eigen::Vector3d::Zero();
  EXPECT_THROW(RelightDirectional(maps, {bad}), std::invalid_argument);
  DirectionalLight neg;
  neg.rgb = Eigen::Vector3d(1, -1, 1);
  EXPECT_THROW(RelightDirectional(maps, {neg}), std::invalid_argument);
  PlanarImage out;
  EXPECT_THROW(Relight(maps, Eigen::MatrixXf::Zero(3, 4), RelightOptions(), &out),
               std::invalid_argument);
  RelightOptions o;
  o.threads = 0;
  EXPECT_THROW(RelightDirectional(maps, {DirectionalLight()}, o), std::invalid_argument);
}

TEST(Relight, WindowReducesTheNegativeLobeOfAShadowEdge) {
  // A pixel lit only from a 60-degree cap around +z (a cast-shadow edge), projected at L = 4 on
  // a fine exact grid; relit by one light swept from the pole to the nadir.
  const int lmax = 4;
  const SphGrid grid = MakeSphGrid(200, 40, SphGridKind::kGaussLegendre);
  Eigen::VectorXd f(grid.size());
  for (int i = 0; i < grid.size(); ++i) f[i] = grid.dirs[i].z() > std::cos(kPi / 3) ? 1.0 : 0.0;
  const Eigen::VectorXd c = ProjectOnGrid(grid, lmax, f);
  ShMaps maps(1, 1, 1, lmax);
  for (int k = 0; k < ShCount(lmax); ++k) maps.map(0, k)[0] = static_cast<float>(c[k]);
  auto min_over_sweep = [&](ShWindow w) {
    RelightOptions o;
    o.window = w;
    o.clamp_negative = false;
    double lo = 1e9;
    for (int s = 0; s <= 180; ++s) {
      DirectionalLight l;
      l.dir_in_light = ShDirection(s * kPi / 180, 0.0);
      lo = std::min(lo, double(RelightDirectional(maps, {l}, o).data()[0]));
    }
    return lo;
  };
  const double none = min_over_sweep(ShWindow::kNone);
  const double hanning = min_over_sweep(ShWindow::kHanning);
  const double lanczos = min_over_sweep(ShWindow::kLanczos);
  EXPECT_LT(none, -0.05);          // Gibbs: negative radiance without a window
  EXPECT_GT(hanning, 0.2 * none);  // measured -2.4 % against -19 % (sh-numerics.md §6.8)
  EXPECT_GT(lanczos, 0.2 * none);  // measured -2.8 %
  RecordProperty("lobe_none", std::to_string(none));
  RecordProperty("lobe_hanning", std::to_string(hanning));
  RecordProperty("lobe_lanczos", std::to_string(lanczos));
  // Clamping removes what is left.
  DirectionalLight below;
  below.dir_in_light = ShDirection(kPi * 0.75, 0.0);
  EXPECT_GE(RelightDirectional(maps, {below}).data()[0], 0.0f);
}

TEST(Relight, StreamReadsEveryValue) {
  ShMaps maps(1000, 3, 3, 2);
  double expect = 0.0;
  for (size_t i = 0; i < maps.coeffs.data().size(); ++i) {
    maps.coeffs.data()[i] = static_cast<float>(i % 7);
    expect += i % 7;
  }
  EXPECT_NEAR(StreamMaps(maps, 1), expect, 1e-6 * expect);
  EXPECT_NEAR(StreamMaps(maps, 2), expect, 1e-6 * expect);
  const std::vector<double> h = ShWindowFactors(ShWindow::kHanning, 4);
  EXPECT_DOUBLE_EQ(h[0], 1.0);
  EXPECT_NEAR(h[4], 0.5 * (1 + std::cos(kPi * 0.8)), 1e-15);
}

}  // namespace
}  // namespace pif
