// DemosaicFrame: each sensor pattern's colours land in the right planes (OpenCV names patterns
// by the block at (1, 1), which is easy to get wrong), and bad input is refused. The live
// session's fast kernels (ChannelMax, ApplyBox) against Apply, their slow reference.
#include <gtest/gtest.h>

#include <random>

#include "capture/frame_radiometry.h"

namespace pif {
namespace {

// A mosaic of one flat colour under `pattern` (12-bit values).
Frame FlatMosaic(const std::string& pattern, const uint16_t rgb[3]) {
  Frame f;
  f.width = 16, f.height = 12, f.channels = 1, f.bit_depth = 12, f.bayer = pattern;
  f.pixels.resize(f.plane_size());
  for (int y = 0; y < f.height; ++y)
    for (int x = 0; x < f.width; ++x) {
      const char c = pattern[(y % 2) * 2 + (x % 2)];
      f.pixels[y * f.width + x] = rgb[c == 'R' ? 0 : c == 'G' ? 1 : 2];
    }
  return f;
}

TEST(Demosaic, EveryPatternPutsItsColoursInTheirPlanes) {
  const uint16_t rgb[3] = {1000, 2000, 3000};
  for (const std::string pattern : {"RGGB", "BGGR", "GRBG", "GBRG"}) {
    Frame out;
    ASSERT_TRUE(DemosaicFrame(FlatMosaic(pattern, rgb), &out).ok()) << pattern;
    EXPECT_EQ(out.channels, 3);
    EXPECT_TRUE(out.bayer.empty());
    EXPECT_EQ(out.bit_depth, 12);
    for (int c = 0; c < 3; ++c)  // a flat colour demosaics to itself away from the border
      EXPECT_EQ(out.at(7, 5, c), rgb[c]) << pattern << " plane " << c;
  }
}

TEST(Demosaic, RefusesWhatIsNoMosaic) {
  const uint16_t rgb[3] = {1, 2, 3};
  Frame out;
  EXPECT_EQ(DemosaicFrame(FlatMosaic("RGBG", rgb), &out).code(), StatusCode::kInvalidInput);
  Frame colour = FlatMosaic("RGGB", rgb);
  colour.channels = 3;
  EXPECT_FALSE(DemosaicFrame(colour, &out).ok());
}

// A 12-bit RGB frame of random codes, some clipped.
Frame RandomFrame(int w, int h, uint32_t seed) {
  Frame f;
  f.width = w, f.height = h, f.channels = 3, f.bit_depth = 12;
  std::mt19937 rng(seed);
  f.pixels.resize(f.plane_size() * 3);
  for (uint16_t& v : f.pixels) v = static_cast<uint16_t>(rng() % 4096);
  return f;
}

TEST(FastLinearisation, ChannelMaxAndApplyBoxMatchApply) {
  Response response;  // linear, with a black level: a LUT that is not the identity
  response.black_level = {0.02, 0.03, 0.01};
  FrameLinearizer lin;
  ASSERT_TRUE(FrameLinearizer::Make(response, 12, 3, &lin).ok());
  const Frame f = RandomFrame(37, 23, 5);
  LinearFrame full;
  std::vector<float> max_ref;
  ASSERT_TRUE(lin.Apply(f, 0, &full, &max_ref).ok());
  std::vector<float> max_fast;
  ASSERT_TRUE(lin.ChannelMax(f, &max_fast).ok());
  ASSERT_EQ(max_fast.size(), max_ref.size());
  for (size_t i = 0; i < max_ref.size(); ++i) {
    const float m =
        std::max({full.radiance.plane(0)[i], full.radiance.plane(1)[i], full.radiance.plane(2)[i]});
    ASSERT_EQ(max_ref[i], m) << i;
    ASSERT_EQ(max_fast[i], m) << i;
  }
  const Eigen::AlignedBox2i box(Eigen::Vector2i(5, 3), Eigen::Vector2i(20, 17));
  LinearFrame part;
  ASSERT_TRUE(lin.ApplyBox(f, box, &part).ok());
  for (int y = 3; y <= 17; ++y)
    for (int x = 5; x <= 20; ++x) {
      const size_t i = static_cast<size_t>(y) * f.width + x;
      for (int c = 0; c < 3; ++c) ASSERT_EQ(part.radiance.plane(c)[i], full.radiance.plane(c)[i]);
      ASSERT_EQ(part.clipped[i], full.clipped[i]) << x << "," << y;
    }
  Frame grey = f;
  grey.channels = 1;
  EXPECT_FALSE(lin.ChannelMax(grey, &max_fast).ok()) << "another format than the linearizer's";
}

}  // namespace
}  // namespace pif
