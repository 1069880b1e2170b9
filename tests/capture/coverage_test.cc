// HemisphereCoverage against known sets and the brute-force reference, the equal-area projection's
// round trip and area property, and the plot's PNG.
#include "capture/coverage.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <Eigen/Geometry>
#include <cmath>
#include <filesystem>
#include <opencv2/imgcodecs.hpp>

#include "pif/util/random.h"

namespace pif {
namespace {

constexpr double kDeg = M_PI / 180;
// The brute-force reference's sweep step; its own error is below it.
constexpr double kBruteStepDeg = 0.5;
// Round trips of the projection: a few ulps of the square roots.
constexpr double kRoundTripTol = 1e-12;

double AngleDeg(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::acos(std::clamp(a.normalized().dot(b.normalized()), -1.0, 1.0)) / kDeg;
}

Eigen::Vector3d FromAzElDeg(double az_deg, double el_deg) {
  const double az = az_deg * kDeg, el = el_deg * kDeg;
  return {std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), std::sin(el)};
}

// n uniform directions of the upper hemisphere, seeded.
std::vector<Eigen::Vector3d> RandomHemisphere(int n, uint64_t seed) {
  Rng rng(seed);
  std::vector<Eigen::Vector3d> dirs;
  for (int i = 0; i < n; ++i) {
    const double z = rng.Uniform(), phi = 2 * M_PI * rng.Uniform(), r = std::sqrt(1 - z * z);
    dirs.emplace_back(r * std::cos(phi), r * std::sin(phi), z);
  }
  return dirs;
}

// An even set of n hemisphere directions (the coverage's own grid with n points).
std::vector<Eigen::Vector3d> EvenHemisphere(int n) {
  CoverageOptions o;
  o.grid_points = n;
  return HemisphereCoverage(o).grid();
}

TEST(CoverageOptions, CheckNamesTheRule) {
  std::string why;
  CoverageOptions o;
  EXPECT_TRUE(o.Check(&why));
  o.grid_points = 3;
  EXPECT_FALSE(o.Check(&why));
  EXPECT_NE(why.find("grid_points"), std::string::npos);
  EXPECT_THROW(HemisphereCoverage{o}, std::invalid_argument);
  o = CoverageOptions{}, o.covered_within_deg = 0;
  EXPECT_FALSE(o.Check(&why));
  EXPECT_NE(why.find("covered_within_deg"), std::string::npos);
}

TEST(HemisphereCoverage, NoSampleLeavesTheWholeSphere) {
  HemisphereCoverage c;
  EXPECT_EQ(c.max_gap_deg(), 180);
  EXPECT_EQ(BruteForceMaxGapDeg({}, kBruteStepDeg), 180);
  EXPECT_EQ(c.largest_gap_dir(), Eigen::Vector3d::UnitZ());
  EXPECT_EQ(c.covered_sr(), 0);
  ASSERT_EQ(c.Gaps(3, 0).size(), 1u);
  EXPECT_EQ(c.Gaps(3, 0)[0].radius_deg, 180);
  EXPECT_THROW(c.Add(Eigen::Vector3d::Zero()), std::invalid_argument);
}

TEST(HemisphereCoverage, OneSampleAtThePoleLeavesTheHorizon) {
  HemisphereCoverage c;
  c.Add(Eigen::Vector3d::UnitZ());
  EXPECT_NEAR(c.max_gap_deg(), 90, c.grid_spacing_deg());
  EXPECT_NEAR(c.largest_gap_dir().z(), 0, std::sin(c.grid_spacing_deg() * kDeg));
  EXPECT_DOUBLE_EQ(BruteForceMaxGapDeg(c.samples(), kBruteStepDeg), 90);
  // The covered cap's z range is [cos 10°, 1] and the grid's z are uniform: one cell at most off.
  const double cap_sr = 2 * M_PI * (1 - std::cos(10 * kDeg));
  EXPECT_NEAR(c.covered_sr(), cap_sr, 2 * M_PI / c.grid().size());
}

TEST(HemisphereCoverage, MaxGapMatchesBruteForce) {
  for (const auto& samples :
       {EvenHemisphere(150), RandomHemisphere(60, 3), RandomHemisphere(8, 4)}) {
    HemisphereCoverage c;
    for (const Eigen::Vector3d& s : samples) c.Add(s);
    // Both under-estimate the continuous gap: the grid by less than its spacing, the sweep by
    // less than its step.
    const double tol_deg = std::max(c.grid_spacing_deg(), kBruteStepDeg);
    EXPECT_NEAR(c.max_gap_deg(), BruteForceMaxGapDeg(samples, kBruteStepDeg), tol_deg)
        << samples.size() << " samples";
    for (int i : {0, 17, 1234, 3999}) {  // the incremental nearest angle, against all samples
      double nearest_deg = 180;
      for (const Eigen::Vector3d& s : samples)
        nearest_deg = std::min(nearest_deg, AngleDeg(c.grid()[i], s));
      EXPECT_NEAR(c.nearest_deg(i), nearest_deg, 1e-9);
    }
  }
}

TEST(HemisphereCoverage, AddingSamplesNeverIncreasesTheGap) {
  HemisphereCoverage c;
  double gap_deg = c.max_gap_deg(), covered_sr = c.covered_sr();
  for (const Eigen::Vector3d& s : RandomHemisphere(100, 11)) {
    c.Add(s);
    EXPECT_LE(c.max_gap_deg(), gap_deg);
    EXPECT_GE(c.covered_sr(), covered_sr);
    gap_deg = c.max_gap_deg(), covered_sr = c.covered_sr();
  }
}

TEST(HemisphereCoverage, AnEvenSetCoversTheHemisphere) {
  HemisphereCoverage c;
  for (const Eigen::Vector3d& s : EvenHemisphere(2000)) c.Add(s);  // ~3.2 deg apart
  EXPECT_NEAR(c.covered_sr(), 2 * M_PI, 1e-12);
  EXPECT_LT(c.max_gap_deg(), 10);
  EXPECT_TRUE(c.Gaps(5, 10).empty());
}

// An even set with the directions within radius_deg of each centre removed.
std::vector<Eigen::Vector3d> WithHoles(
    const std::vector<std::pair<Eigen::Vector3d, double>>& holes) {
  std::vector<Eigen::Vector3d> out;
  for (const Eigen::Vector3d& s : EvenHemisphere(1000)) {
    bool keep = true;
    for (const auto& [centre, radius_deg] : holes) keep &= AngleDeg(s, centre) > radius_deg;
    if (keep) out.push_back(s);
  }
  return out;
}

TEST(HemisphereCoverage, LargestGapPointsIntoTheEmptyRegion) {
  const Eigen::Vector3d hole = FromAzElDeg(45, 35);
  HemisphereCoverage c;
  for (const Eigen::Vector3d& s : WithHoles({{hole, 30}})) c.Add(s);
  // The hole's rim is ragged by the set's spacing, sqrt(2π / 1000) rad = 4.5 deg.
  const double set_spacing_deg = std::sqrt(2 * M_PI / 1000) / kDeg;
  EXPECT_LT(AngleDeg(c.largest_gap_dir(), hole), set_spacing_deg);
  EXPECT_NEAR(c.max_gap_deg(), 30, set_spacing_deg);
  const std::vector<CoverageGap> gaps = c.Gaps(5, 10);
  ASSERT_EQ(gaps.size(), 1u);
  EXPECT_EQ(gaps[0].dir, c.largest_gap_dir());
  EXPECT_DOUBLE_EQ(gaps[0].radius_deg, c.max_gap_deg());
}

TEST(HemisphereCoverage, GapsAreSeparateAndOrdered) {
  const Eigen::Vector3d big = FromAzElDeg(200, 40), small = FromAzElDeg(20, 50);
  HemisphereCoverage c;
  for (const Eigen::Vector3d& s : WithHoles({{big, 28}, {small, 16}})) c.Add(s);
  const std::vector<CoverageGap> gaps = c.Gaps(5, 10);
  ASSERT_EQ(gaps.size(), 2u);
  const double set_spacing_deg = std::sqrt(2 * M_PI / 1000) / kDeg;
  EXPECT_LT(AngleDeg(gaps[0].dir, big), set_spacing_deg);
  EXPECT_LT(AngleDeg(gaps[1].dir, small), set_spacing_deg);
  EXPECT_GT(gaps[0].radius_deg, gaps[1].radius_deg);
  EXPECT_NEAR(gaps[1].radius_deg, 16, set_spacing_deg);
  EXPECT_EQ(c.Gaps(1, 10).size(), 1u);
}

TEST(EqualAreaProjection, RoundTrips) {
  EXPECT_NEAR(HemisphereToDisk(Eigen::Vector3d::UnitZ()).norm(), 0, kRoundTripTol);
  EXPECT_NEAR(HemisphereToDisk(FromAzElDeg(123, 0)).norm(), 1, kRoundTripTol);
  Rng rng(5);
  for (const Eigen::Vector3d& d : RandomHemisphere(500, 6)) {
    EXPECT_LT((DiskToHemisphere(HemisphereToDisk(d)) - d).norm(), kRoundTripTol);
    const double rho = std::sqrt(rng.Uniform()), phi = 2 * M_PI * rng.Uniform();
    const Eigen::Vector2d p(rho * std::cos(phi), rho * std::sin(phi));
    const Eigen::Vector3d h = DiskToHemisphere(p);
    EXPECT_NEAR(h.norm(), 1, kRoundTripTol);
    EXPECT_GE(h.z(), 0);
    EXPECT_LT((HemisphereToDisk(h) - p).norm(), kRoundTripTol);
  }
}

TEST(EqualAreaProjection, PreservesArea) {
  // A ring between zenith angles a and b: 2π (cos a - cos b) on the sphere, half that on the disk.
  for (const auto& [a_deg, b_deg] : {std::pair{0.0, 30.0}, {30.0, 60.0}, {60.0, 90.0}, {10, 11}}) {
    const double ra = HemisphereToDisk(FromAzElDeg(0, 90 - a_deg)).norm();
    const double rb = HemisphereToDisk(FromAzElDeg(0, 90 - b_deg)).norm();
    const double sphere_sr = 2 * M_PI * (std::cos(a_deg * kDeg) - std::cos(b_deg * kDeg));
    EXPECT_NEAR(M_PI * (rb * rb - ra * ra), sphere_sr / 2, 1e-12);
  }
  // And locally: the inverse's area element is 2 everywhere (central differences, h = 1e-5).
  const double h = 1e-5;
  Rng rng(8);
  for (int i = 0; i < 200; ++i) {
    const Eigen::Vector2d p(rng.Uniform(-0.7, 0.7), rng.Uniform(-0.7, 0.7));
    const Eigen::Vector3d du = (DiskToHemisphere(p + Eigen::Vector2d(h, 0)) -
                                DiskToHemisphere(p - Eigen::Vector2d(h, 0))) /
                               (2 * h);
    const Eigen::Vector3d dv = (DiskToHemisphere(p + Eigen::Vector2d(0, h)) -
                                DiskToHemisphere(p - Eigen::Vector2d(0, h))) /
                               (2 * h);
    EXPECT_NEAR(du.cross(dv).norm(), 2, 1e-6);
  }
}

TEST(RenderCoveragePlot, WritesAReadablePng) {
  const std::string path = std::filesystem::temp_directory_path() /
                           ("pif_coverage_" + std::to_string(getpid()) + ".png");
  HemisphereCoverage c;
  for (const Eigen::Vector3d& s : RandomHemisphere(30, 9)) c.Add(s);
  c.Add(FromAzElDeg(10, -5));  // one below the horizon
  CoveragePlotInput in = PlotInputOf(c, 3);
  in.title = "test", in.frame = "table";
  for (int i = 0; i < 31; ++i) in.dir_std_deg.push_back(i % 4 == 0 ? -1 : 0.1 * i);
  in.rejected = {{"no highlight", 2}, {"saturated", 1}};
  ASSERT_TRUE(RenderCoveragePlot(in, path).ok());
  const cv::Mat img = cv::imread(path);
  ASSERT_FALSE(img.empty());
  EXPECT_EQ(img.cols, 800);
  EXPECT_GT(img.rows, 750);
  std::filesystem::remove(path);
  EXPECT_FALSE(RenderCoveragePlot(in, "/nonexistent_dir/x.png").ok());
}

}  // namespace
}  // namespace pif

namespace pif {
namespace {

// A zone from 10 deg of elevation: no grid point below it, its solid angle, and a pole sample
// leaving the zone's rim 80 deg away.
TEST(HemisphereCoverageZone, StartsAtTheMinimumElevation) {
  CoverageOptions o;
  o.min_elevation_deg = 10;
  HemisphereCoverage c(o);
  const double z_min = std::sin(10 * M_PI / 180);
  for (const Eigen::Vector3d& g : c.grid()) EXPECT_GE(g.z(), z_min - 1e-12);
  EXPECT_NEAR(c.zone_sr(), 2 * M_PI * (1 - z_min), 1e-12);
  c.Add(Eigen::Vector3d::UnitZ());
  EXPECT_NEAR(c.max_gap_deg(), 80, c.grid_spacing_deg());
  o.min_elevation_deg = 60;
  std::string why;
  EXPECT_FALSE(o.Check(&why));
  EXPECT_NE(why.find("min_elevation_deg"), std::string::npos);
}

}  // namespace
}  // namespace pif
