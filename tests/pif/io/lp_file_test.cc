#include "pif/io/lp_file.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>

namespace pif {
namespace {

namespace fs = std::filesystem;

constexpr double kDirTol = 1e-12;  // normalisation in double

std::vector<LpLight> ParseOk(const std::string& text) {
  std::vector<LpLight> lights;
  const Status s = ParseLp(text, "t.lp", &lights);
  EXPECT_TRUE(s.ok()) << s.message();
  return lights;
}

// The message of a rejected file; fails the test if it was accepted.
std::string ParseError(const std::string& text) {
  std::vector<LpLight> lights;
  const Status s = ParseLp(text, "t.lp", &lights);
  EXPECT_FALSE(s.ok());
  EXPECT_EQ(s.code(), StatusCode::kInvalidInput);
  EXPECT_EQ(s.message().find('\n'), std::string::npos) << "one line";
  return s.message();
}

TEST(LpFile, PlainFileNormalises) {
  const auto lights = ParseOk("2\na.jpg 0 0 2\nb.jpg 3 0 4\n");
  ASSERT_EQ(lights.size(), 2u);
  EXPECT_EQ(lights[0].name, "a.jpg");
  EXPECT_NEAR((lights[0].dir_lp - Eigen::Vector3d(0, 0, 1)).norm(), 0, kDirTol);
  EXPECT_NEAR((lights[1].dir_lp - Eigen::Vector3d(0.6, 0, 0.8)).norm(), 0, kDirTol);
  EXPECT_EQ(lights[1].line, 3);
}

TEST(LpFile, ExtraTokensAfterCount) { EXPECT_EQ(ParseOk("1 0\na.png 0 0 1\n").size(), 1u); }

TEST(LpFile, FilenameWithSpaces) {
  const auto lights = ParseOk("1\nmy  photo 01.jpg 0.1 0.2 0.9\n");
  ASSERT_EQ(lights.size(), 1u);
  EXPECT_EQ(lights[0].name, "my  photo 01.jpg");
}

TEST(LpFile, WindowsPathBecomesSlashes) {
  EXPECT_EQ(ParseOk("1\njpeg-exports\\000.jpg 0 0 1\n")[0].name, "jpeg-exports/000.jpg");
}

TEST(LpFile, BareIndexCrlfAndTrailingBlankLine) {
  const auto lights = ParseOk(
      "\xEF\xBB\xBF"
      "2\r\n00000001 0 0 1\r\n00000002\t1 0 1\r\n\r\n\n");
  ASSERT_EQ(lights.size(), 2u);
  EXPECT_EQ(lights[0].name, "00000001");
  EXPECT_NEAR(lights[1].dir_lp.x(), std::sqrt(0.5), kDirTol);
}

TEST(LpFile, CommentsAndNoFinalNewline) {
  EXPECT_EQ(ParseOk("# made by hand\n1\na 0 0 1").size(), 1u);
}

TEST(LpFile, ZeroLengthVectorRejectedWithLine) {
  const std::string m = ParseError("2\na.jpg 0 0 1\nb.jpg 0 0 0\n");
  EXPECT_NE(m.find("t.lp:3:"), std::string::npos) << m;
  EXPECT_NE(m.find("zero-length"), std::string::npos) << m;
}

TEST(LpFile, TooFewLinesRejected) {
  const std::string m = ParseError("3\na 0 0 1\nb 0 0 1\n");
  EXPECT_NE(m.find("says 3 lights"), std::string::npos) << m;
}

TEST(LpFile, TooManyLinesRejectedAtTheExtraLine) {
  const std::string m = ParseError("1\na 0 0 1\nb 0 0 1\n");
  EXPECT_NE(m.find("t.lp:3:"), std::string::npos) << m;
}

TEST(LpFile, BadCountRejected) {
  EXPECT_NE(ParseError("x\na 0 0 1\n").find("t.lp:1:"), std::string::npos);
  EXPECT_NE(ParseError("0\n").find("out of range"), std::string::npos);
  EXPECT_NE(ParseError("-3\n").find("out of range"), std::string::npos);
  EXPECT_NE(ParseError("").find("empty"), std::string::npos);
}

TEST(LpFile, NonNumericAndShortLinesRejected) {
  EXPECT_NE(ParseError("1\na 0,5 0 1\n").find("decimal separator"), std::string::npos);
  EXPECT_NE(ParseError("1\na 0 nan 1\n").find("t.lp:2:"), std::string::npos);
  EXPECT_NE(ParseError("1\n0 0 1\n").find("filename x y z"), std::string::npos);
}

TEST(LpFile, FormatRoundTrips) {
  const auto lights = ParseOk("2\na b.jpg 0.1 0.2 0.9\nc.jpg -1 0 0.1\n");
  const auto again = ParseOk(FormatLp(lights));
  ASSERT_EQ(again.size(), 2u);
  EXPECT_EQ(again[0].name, "a b.jpg");
  EXPECT_NEAR((again[1].dir_lp - lights[1].dir_lp).norm(), 0, 1e-6);  // 6 printed decimals
}

TEST(LpFile, LightFrameIsTheLpFrameNormalised) {
  const Eigen::Vector3d d = LightDirFromLp(Eigen::Vector3d(0, 3, 4));
  EXPECT_NEAR((d - Eigen::Vector3d(0, 0.6, 0.8)).norm(), 0, kDirTol);  // y up stays y up
  EXPECT_NEAR((LpFromLightDir(d) - d).norm(), 0, kDirTol);
  EXPECT_THROW(LightDirFromLp(Eigen::Vector3d::Zero()), std::invalid_argument);
}

class LpResolveTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("pif_lp_" + std::to_string(getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_ / "jpeg-exports");
    for (const char* f : {"jpeg-exports/000.JPG", "00000007.png", "shot 1.tif", "img05.png"}) {
      std::ofstream(dir_ / f) << "x";
    }
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string Resolve(const std::string& name, int line = 2) {
    LpLight l;
    l.name = name;
    l.line = line;
    std::string path;
    const Status s = ResolveLpImage(dir_.string(), l, "t.lp", &path);
    return s.ok() ? fs::path(path).filename().string() : "ERR " + s.message();
  }
  fs::path dir_;
};

TEST_F(LpResolveTest, FindsEveryVariant) {
  EXPECT_EQ(Resolve("jpeg-exports/000.JPG"), "000.JPG");
  EXPECT_EQ(Resolve("JPEG-EXPORTS/000.jpg"), "000.JPG");
  EXPECT_EQ(Resolve("other/000.jpg"),
            "ERR t.lp:2: image 'other/000.jpg' not found in '" + dir_.string() + "'");
  EXPECT_EQ(Resolve("shot 1.TIF"), "shot 1.tif");
  EXPECT_EQ(Resolve("7"), "00000007.png");
  EXPECT_EQ(Resolve("00000005"), "img05.png");
}

TEST_F(LpResolveTest, MissingImageNamesTheLine) {
  const std::string m = Resolve("nope.jpg", 9);
  EXPECT_NE(m.find("t.lp:9:"), std::string::npos) << m;
  EXPECT_NE(m.find("nope.jpg"), std::string::npos) << m;
}

TEST(LpFile, AcceptsTheSharedDomeFile) {
  const char* env = std::getenv("PIF_SHARED_DIR");  // overrides the build's ../shared
  const std::string path =
      std::string(env ? env : PIF_SHARED_DIR) + "/data/rti-dome-synthetic/dirs.lp";
  if (!fs::exists(path)) GTEST_SKIP() << "shared data absent: " << path;
  std::vector<LpLight> lights;
  const Status s = ReadLp(path, &lights);
  ASSERT_TRUE(s.ok()) << s.message();
  EXPECT_EQ(lights.size(), 49u);
  for (const LpLight& l : lights) EXPECT_GT(l.dir_lp.z(), 0.17);  // all above the table
}

}  // namespace
}  // namespace pif
