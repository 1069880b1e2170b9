// DemosaicFrame: each sensor pattern's colours land in the right planes (OpenCV names patterns
// by the block at (1, 1), which is easy to get wrong), and bad input is refused.
#include <gtest/gtest.h>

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

}  // namespace
}  // namespace pif
