// Tests of relighting with local lights and environments: the fast SoA kernel against the double
// reference for every light kind and band count, the basis conversion, a far point light against
// the directional relighter, the spot's cone and the projector's slide, an environment's exact
// hemisphere integrals, and bad input.
#include "pif/relight_local.h"

#include <gtest/gtest.h>

#include <cmath>

#include "pif/sh.h"
#include "pif/util/random.h"
#include "tests/pif/codec_test_util.h"

namespace pif {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kFloatTol = 5e-5;  // float recurrence and accumulation of <= 49 terms of size ~1
constexpr double kQuadTol = 2e-3;   // midpoint quadrature of a 256x128 equirect map
constexpr double kFarLightTol = 1e-3;  // a light at 1 km: directions differ by < 1e-3 rad

using testing::RandomMaps;

// Points on a 0.4 m square of table (z = 0) with a few raised and one unknown.
PixelPoints TablePoints(int w, int h, uint64_t seed) {
  Rng rng(seed);
  PixelPoints p;
  p.Resize(w, h);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      p.Set(static_cast<size_t>(y) * w + x,
            Eigen::Vector3d(0.4 * x / w - 0.2, 0.2 - 0.4 * y / h, rng.Uniform(0, 0.05)));
  p.valid[3] = 0;
  return p;
}

double MaxAbs(const PlanarImage& a) {
  double m = 0;
  for (float v : a.data()) m = std::max(m, std::fabs(static_cast<double>(v)));
  return m;
}

double MaxDiff(const PlanarImage& a, const PlanarImage& b) {
  double m = 0;
  for (size_t i = 0; i < a.data().size(); ++i)
    m = std::max(m, std::fabs(static_cast<double>(a.data()[i]) - b.data()[i]));
  return m;
}

PlanarImage Slide(int w, int h) {  // left half white, right half red
  PlanarImage s(w, h, 3);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      s.at(x, y, 0) = 1.0f;
      s.at(x, y, 1) = s.at(x, y, 2) = x < w / 2 ? 1.0f : 0.0f;
    }
  return s;
}

std::vector<LocalLight> EveryKind(const PlanarImage* slide) {
  LocalLight point;
  point.position_m = {0.3, -0.2, 0.5};
  point.rgb = {1.0, 0.5, 2.0};
  LocalLight spot;
  spot.kind = LocalLightKind::kSpot;
  spot.position_m = {-0.2, 0.1, 0.6};
  spot.axis = {0.3, -0.1, -1.0};
  spot.cone_inner_deg = 10, spot.cone_outer_deg = 20;
  LocalLight proj;
  proj.kind = LocalLightKind::kProjector;
  proj.position_m = {0.0, -0.5, 0.5};
  proj.axis = {0.0, 1.0, -1.0};
  proj.fov_x_deg = 30;
  proj.slide = slide;
  return {point, spot, proj};
}

TEST(RelightLocal, FastKernelMatchesTheReferenceForEveryKindAndBand) {
  const PlanarImage slide = Slide(16, 12);
  for (int lmax : {0, 1, 2, 4, 6}) {
    for (int channels : {1, 3}) {
      // The hemisphere basis's conversion to SH cancels large terms from lmax 5 on (|T| grows),
      // so beyond the default lmax 4 the kernel is checked on plain SH maps.
      const ShBasisKind basis = lmax <= 4 ? ShBasisKind::kHemisphereSh : ShBasisKind::kSh;
      const ShMaps maps = RandomMaps(37, 11, channels, lmax, basis, lmax);
      const PixelPoints pts = TablePoints(37, 11, 7);
      LocalRelightOptions o;
      o.unit_distance_m = 0.7;
      o.threads = 2;
      const std::vector<LocalLight> lights = EveryKind(&slide);
      PlanarImage fast;
      RelightLocal(ToShBasis(maps, 2), pts, lights, o, &fast);
      const PlanarImage ref = RelightLocalReference(maps, pts, lights, o);
      EXPECT_LT(MaxDiff(fast, ref), kFloatTol * std::max(1.0, MaxAbs(ref)))
          << "lmax " << lmax << " channels " << channels;
      EXPECT_EQ(fast.at(3, 0, 0), 0.0f) << "an unknown point stays dark";
    }
  }
}

TEST(RelightLocal, AFarPointLightIsTheDirectionalLight) {
  const ShMaps maps = RandomMaps(20, 10, 3, 4, ShBasisKind::kHemisphereSh, 3);
  const PixelPoints pts = TablePoints(20, 10, 4);
  const Eigen::Vector3d dir = Eigen::Vector3d(0.3, 0.2, 0.9).normalized();
  LocalLight far;
  far.position_m = 1000.0 * dir;
  LocalRelightOptions o;
  o.unit_distance_m = 1000.0;  // colour 1 at 1 km = a unit directional light
  PlanarImage local;
  RelightLocal(ToShBasis(maps), pts, {far}, o, &local);
  RelightOptions ro;
  ro.clamp_negative = false;
  const PlanarImage directional = RelightDirectional(maps, {DirectionalLight{dir}}, ro);
  local.data()[3] = directional.data()[3];  // the unknown point
  local.data()[3 + 200] = directional.data()[3 + 200];
  local.data()[3 + 400] = directional.data()[3 + 400];
  EXPECT_LT(MaxDiff(local, directional), kFarLightTol * std::max(1.0, MaxAbs(directional)));
}

TEST(RelightLocal, TheSpotsConeAndTheProjectorsSlideShapeTheLight) {
  LocalLight spot;
  spot.kind = LocalLightKind::kSpot;
  spot.axis = -Eigen::Vector3d::UnitZ();
  spot.cone_inner_deg = 10, spot.cone_outer_deg = 20;
  const auto at_deg = [](double a) {
    return Eigen::Vector3d(std::sin(a * kPi / 180), 0, -std::cos(a * kPi / 180));
  };
  EXPECT_DOUBLE_EQ(LocalEmission(spot, at_deg(5)).x(), 1.0);
  EXPECT_DOUBLE_EQ(LocalEmission(spot, at_deg(25)).x(), 0.0);
  const double mid = LocalEmission(spot, at_deg(15)).x();
  EXPECT_GT(mid, 0.3);
  EXPECT_LT(mid, 0.7);

  const PlanarImage slide = Slide(16, 12);
  LocalLight proj;
  proj.kind = LocalLightKind::kProjector;
  proj.axis = Eigen::Vector3d::UnitX();  // right = x cross z = -y, up = +z
  proj.fov_x_deg = 40;
  proj.slide = &slide;
  const double t = std::tan(10 * kPi / 180);  // 10 deg: inside the 20-deg half field
  EXPECT_EQ(LocalEmission(proj, Eigen::Vector3d(1, t, 0).normalized()),
            Eigen::Vector3d(1, 1, 1));  // -right side: the slide's left half, white
  EXPECT_EQ(LocalEmission(proj, Eigen::Vector3d(1, -t, 0).normalized()),
            Eigen::Vector3d(1, 0, 0));  // right half: red
  EXPECT_EQ(LocalEmission(proj, Eigen::Vector3d(1, 0.5, 0).normalized()),
            Eigen::Vector3d::Zero());  // 26.6 deg: off the slide
  EXPECT_EQ(LocalEmission(proj, Eigen::Vector3d(-1, 0, 0)), Eigen::Vector3d::Zero());
}

TEST(RelightLocal, AConstantSkyGivesTheHemisphereIntegralsOfTheBasis) {
  PlanarImage sky(256, 128, 3, 1.0f);
  const Eigen::MatrixXf y = FoldEnvironment(sky, 2, 1, ShBasisKind::kSh);
  EXPECT_NEAR(y(0, ShIndex(0, 0)), std::sqrt(kPi), kQuadTol);  // ∫ Y00 over z > 0
  EXPECT_NEAR(y(0, ShIndex(1, 0)), std::sqrt(3.0 / (4 * kPi)) * kPi, kQuadTol);
  EXPECT_NEAR(y(0, ShIndex(1, 1)), 0.0, kQuadTol);
  EXPECT_NEAR(y(0, ShIndex(2, 0)), 0.0, kQuadTol);  // ∫ (3 z^2 - 1) over the hemisphere is 0
}

TEST(RelightLocal, ASmallBrightPatchOfSkyIsADirectionalLight) {
  PlanarImage sky(512, 256, 3, 0.0f);
  const int row = 40, col = 100;  // θ = 28.5 deg, φ = 70.7 deg
  sky.at(col, row, 0) = sky.at(col, row, 1) = sky.at(col, row, 2) = 1.0f;
  const double theta = (row + 0.5) * kPi / 256, phi = (col + 0.5) * 2 * kPi / 512;
  const double d_omega = std::sin(theta) * (kPi / 256) * (2 * kPi / 512);
  const Eigen::MatrixXf env = FoldEnvironment(sky, 3, 3, ShBasisKind::kHemisphereSh);
  DirectionalLight sun{ShDirection(theta, phi), Eigen::Vector3d::Constant(d_omega)};
  const Eigen::MatrixXf dir = FoldLights({sun}, 3, 3, ShBasisKind::kHemisphereSh);
  EXPECT_LT((env - dir).cwiseAbs().maxCoeff(), 1e-6 * std::max(1.0f, dir.cwiseAbs().maxCoeff()));
}

TEST(RelightLocal, BadInputThrows) {
  const ShMaps maps = RandomMaps(8, 8, 3, 2, ShBasisKind::kHemisphereSh, 1);
  const PixelPoints pts = TablePoints(8, 8, 1);
  PlanarImage out;
  LocalLight light;
  EXPECT_THROW(RelightLocal(maps, pts, {light}, {}, &out), std::invalid_argument);  // basis
  const ShMaps sh = ToShBasis(maps);
  EXPECT_THROW(RelightLocal(sh, TablePoints(7, 8, 1), {light}, {}, &out), std::invalid_argument);
  light.rgb = {-1, 0, 0};
  EXPECT_THROW(RelightLocal(sh, pts, {light}, {}, &out), std::invalid_argument);
  LocalLight proj;
  proj.kind = LocalLightKind::kProjector;
  EXPECT_THROW(RelightLocal(sh, pts, {proj}, {}, &out), std::invalid_argument);  // no slide
  LocalLight spot;
  spot.kind = LocalLightKind::kSpot;
  spot.cone_inner_deg = 30, spot.cone_outer_deg = 20;
  EXPECT_THROW(RelightLocal(sh, pts, {spot}, {}, &out), std::invalid_argument);
  EXPECT_THROW(FoldEnvironment(PlanarImage(), 2, 3, ShBasisKind::kSh), std::invalid_argument);
}

}  // namespace
}  // namespace pif
