#include "pif/io/exr_maps.h"

#include <gtest/gtest.h>

#include <cstring>
#include <filesystem>

#include "pif/io/atomic_file.h"
#include "pif/util/random.h"

namespace pif {
namespace {

std::string TempPath(const std::string& name) {
  return (std::filesystem::temp_directory_path() / name).string();
}

ShMaps RandomMaps(int w, int h, int channels, int lmax, uint64_t seed) {
  Rng rng(seed);
  ShMaps maps(w, h, channels, lmax);
  for (float& v : maps.coeffs.data()) v = static_cast<float>(rng.Normal(0, 3));
  maps.coeffs.data()[0] = -0.0f;   // signed zero survives
  maps.coeffs.data()[1] = 1e-40f;  // a denormal survives
  return maps;
}

TEST(ExrMaps, ChannelNames) {
  EXPECT_EQ(ExrChannelName(0, 0, 1), "l0m0.Y");
  EXPECT_EQ(ExrChannelName(5, 1, 3), "l2m-1.G");
  EXPECT_EQ(ExrChannelName(24, 3, 4), "l4m4.A");
  EXPECT_EQ(ExrChannelName(3, 1, 2), "l1m1.c1");
}

TEST(ExrMaps, FloatRoundTripIsBitExact) {
  for (ExrCompression comp : {ExrCompression::kZip, ExrCompression::kPiz}) {
    const std::string path = TempPath("exr_maps_test_float.exr");
    const ShMaps maps = RandomMaps(37, 13, 3, 2, 41);
    const std::map<std::string, std::string> attrs = {{"capture.frames", "300"},
                                                      {"light_frame", "camera"}};
    ExrMapsOptions opt;
    opt.compression = comp;
    ASSERT_TRUE(WriteShMapsExr(path, maps, attrs, opt).ok());
    ShMaps back;
    std::map<std::string, std::string> attrs_back;
    const Status s = ReadShMapsExr(path, &back, &attrs_back);
    ASSERT_TRUE(s.ok()) << s.message();
    EXPECT_EQ(back.width(), 37);
    EXPECT_EQ(back.height(), 13);
    EXPECT_EQ(back.channels, 3);
    EXPECT_EQ(back.lmax, 2);
    ASSERT_EQ(back.coeffs.data().size(), maps.coeffs.data().size());
    EXPECT_EQ(std::memcmp(back.coeffs.data().data(), maps.coeffs.data().data(),
                          maps.coeffs.data().size() * sizeof(float)),
              0);
    EXPECT_EQ(attrs_back, attrs);
    std::filesystem::remove(path);
  }
}

TEST(ExrMaps, HalfRoundTripWithinHalfPrecision) {
  constexpr double kHalfRelTol = 1.0 / 2048;  // 10-bit mantissa, round to nearest
  const std::string path = TempPath("exr_maps_test_half.exr");
  const ShMaps maps = RandomMaps(16, 9, 1, 3, 42);
  ExrMapsOptions opt;
  opt.half = true;
  ASSERT_TRUE(WriteShMapsExr(path, maps, {}, opt).ok());
  ShMaps back;
  ASSERT_TRUE(ReadShMapsExr(path, &back).ok());
  for (size_t i = 2; i < maps.coeffs.data().size(); ++i) {
    const float a = maps.coeffs.data()[i], b = back.coeffs.data()[i];
    if (std::abs(a) > 1e-4f) {
      EXPECT_NEAR(b, a, kHalfRelTol * std::abs(a)) << i;
    }
  }
  std::filesystem::remove(path);
}

TEST(ExrMaps, BadFilesGiveOneClearError) {
  const std::string path = TempPath("exr_maps_test_bad.exr");
  ASSERT_TRUE(WriteFileAtomically(path, "not an exr file at all").ok());
  ShMaps back;
  Status s = ReadShMapsExr(path, &back);
  EXPECT_EQ(s.code(), StatusCode::kInvalidInput);
  EXPECT_NE(s.message().find(path), std::string::npos) << s.message();
  // A truncated real file.
  ASSERT_TRUE(WriteShMapsExr(path, RandomMaps(20, 20, 1, 1, 43)).ok());
  std::string bytes;
  ASSERT_TRUE(ReadFile(path, &bytes).ok());
  ASSERT_TRUE(WriteFileAtomically(path, bytes.substr(0, bytes.size() / 2)).ok());
  s = ReadShMapsExr(path, &back);
  EXPECT_FALSE(s.ok());
  EXPECT_EQ(std::count(s.message().begin(), s.message().end(), '\n'), 0);
  EXPECT_FALSE(WriteShMapsExr(path, RandomMaps(4, 4, 1, 0, 1), {{"bad key!", "x"}}).ok());
  std::filesystem::remove(path);
}

}  // namespace
}  // namespace pif
