// `pif build --images --lp` and `pif relight` end to end on small generated captures with known
// per-pixel functions, and their bad-input paths.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "apps/command.h"
#include "pif/io/image_file.h"
#include "pif/io/lp_file.h"
#include "pif/srgb.h"
#include "pif/util/random.h"
#include "tests/apps/cli_runner.h"

namespace pif {
namespace {

namespace fs = std::filesystem;

constexpr int kSize = 24;    // px: three whole 8x8 DCT blocks a side
constexpr int kLights = 40;  // hemisphere lights of the generated capture
// Recovery error in code values: 16-bit input rounding, lambda bias and the codec at quality 100.
constexpr double kRecoverTol = 4e-3;
constexpr double kTrainingPsnrDb = 40.0;  // relit at a training light vs its photo (8-bit)

// The known function of pixel (x, y) in sRGB code values: a degree-2 polynomial in the light
// direction (inside the span of SH lmax 2), different per pixel and channel.
double TrueCode(int x, int y, int c, const Eigen::Vector3d& d) {
  const double a = 0.15 + 0.02 * c + 0.004 * x, b = 0.3 + 0.006 * y;
  return a + b * d.z() + 0.1 * d.x() * (x % 3 - 1) + 0.08 * d.y() * d.z() + 0.05 * d.x() * d.x();
}

class RtiCliTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("pif_rti_cli_" + std::to_string(getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_ / "photos");
    Rng rng(7);
    std::vector<LpLight> lights;
    for (int i = 0; i < kLights; ++i) {
      const double z = 0.15 + 0.85 * rng.Uniform(), phi = 2 * M_PI * rng.Uniform();
      const double s = std::sqrt(1 - z * z);
      LpLight l;
      l.dir_lp = Eigen::Vector3d(s * std::cos(phi), s * std::sin(phi), z);
      l.name = "IMG_" + std::to_string(i) + ".png";
      lights.push_back(l);
      dirs_.push_back(l.dir_lp);
      PlanarImage img(kSize, kSize, 3);
      for (int y = 0; y < kSize; ++y)
        for (int x = 0; x < kSize; ++x)
          for (int c = 0; c < 3; ++c) img.at(x, y, c) = TrueCode(x, y, c, LightDirFromLp(l.dir_lp));
      ASSERT_TRUE(WriteImage(Path("photos/" + l.name), img, /*png16=*/true).ok());
    }
    std::ofstream(Path("capture.lp")) << FormatLp(lights);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string Path(const std::string& name) const { return (dir_ / name).string(); }
  Result Build(const std::string& lp, std::vector<std::string> extra = {}) {
    std::vector<std::string> args = {"-q",       "build", "--images",    Path("photos"), "--lp",
                                     lp,         "--out", Path("d.pif"), "--lmax",       "2",
                                     "--lambda", "1e-7",  "--quality",   "100"};
    args.insert(args.end(), extra.begin(), extra.end());
    return RunCli(args);
  }
  // Relit code values (sRGB) at one light, through an EXR (linear) output.
  PlanarImage RelitCodes(const Eigen::Vector3d& d) {
    std::ostringstream spec;
    spec << "dir:" << d.x() << "," << d.y() << "," << d.z();
    const Result r =
        RunCli({"relight", Path("d.pif"), "--light", spec.str(), "--out", Path("r.exr")});
    EXPECT_EQ(r.code, 0) << r.err;
    LoadedImage img;
    EXPECT_TRUE(ReadImage(Path("r.exr"), &img).ok());
    LinearToSrgb(&img.pixels);
    return img.pixels;
  }
  // Largest code-value error of d.pif relit at a light no photo had, against the known functions.
  double NovelLightError() {
    const Eigen::Vector3d novel = Eigen::Vector3d(0.3, -0.2, 0.9).normalized();
    const PlanarImage relit = RelitCodes(novel);
    double worst = 0;
    for (int y = 0; y < kSize; ++y)
      for (int x = 0; x < kSize; ++x)
        for (int c = 0; c < 3; ++c)
          worst = std::max(worst, std::fabs(relit.at(x, y, c) - TrueCode(x, y, c, novel)));
    return worst;
  }
  fs::path dir_;
  std::vector<Eigen::Vector3d> dirs_;
};

TEST_F(RtiCliTest, BuildRecoversKnownPerPixelFunctions) {
  const Result b = Build(Path("capture.lp"));
  ASSERT_EQ(b.code, 0) << b.err;
  EXPECT_LT(NovelLightError(), kRecoverTol);
}

// --order auto: the per-pixel functions are degree-2 polynomials of the light (inside SH lmax 2),
// so cross-validation gives every block order 2 (9 coefficients) though lmax 4 is allowed, and
// the dataset still recovers the functions.
TEST_F(RtiCliTest, AutoOrderFindsTheFunctionsOrderAndRecoversThem) {
  const Result b = RunCli({"build", "--images", Path("photos"), "--lp", Path("capture.lp"), "--out",
                           Path("d.pif"), "--lmax", "4", "--lambda", "1e-7", "--quality", "100",
                           "--order", "auto", "--json"});
  ASSERT_EQ(b.code, 0) << b.err;
  const nlohmann::json j = nlohmann::json::parse(b.out);
  EXPECT_EQ(j["order"], "auto");
  EXPECT_EQ(j["lmax"], 2);
  EXPECT_DOUBLE_EQ(j["mean_coeffs"].get<double>(), 9.0);
  EXPECT_LT(NovelLightError(), kRecoverTol);
  EXPECT_EQ(Build(Path("capture.lp"), {"--order", "sometimes"}).code, 2);
}

TEST_F(RtiCliTest, RelightAtATrainingLightReproducesItsPhoto) {
  ASSERT_EQ(Build(Path("capture.lp")).code, 0);
  std::ostringstream spec;
  spec << "dir:" << dirs_[5].x() << "," << dirs_[5].y() << "," << dirs_[5].z();
  const Result r =
      RunCli({"relight", Path("d.pif"), "--light", spec.str(), "--out", Path("r.png")});
  ASSERT_EQ(r.code, 0) << r.err;
  LoadedImage relit, photo;
  ASSERT_TRUE(ReadImage(Path("r.png"), &relit).ok());
  ASSERT_TRUE(ReadImage(Path("photos/IMG_5.png"), &photo).ok());
  double se = 0;
  for (size_t i = 0; i < relit.pixels.data().size(); ++i) {
    const double d = 255.0 * (relit.pixels.data()[i] - photo.pixels.data()[i]);
    se += d * d;
  }
  const double psnr = 10 * std::log10(255.0 * 255.0 / (se / relit.pixels.data().size() + 1e-12));
  EXPECT_GT(psnr, kTrainingPsnrDb);
}

TEST_F(RtiCliTest, TwoColouredLightsAddInLinearLight) {
  ASSERT_EQ(Build(Path("capture.lp")).code, 0);
  const Result r = RunCli({"relight", Path("d.pif"), "--light", "dir:0,0,1:1,0,0", "--light",
                           "dir:0,0,1:0,1,0", "--exposure", "1", "--out", Path("two.exr")});
  ASSERT_EQ(r.code, 0) << r.err;
  ASSERT_EQ(
      RunCli({"relight", Path("d.pif"), "--light", "dir:0,0,1", "--out", Path("one.exr")}).code, 0);
  LoadedImage two, one;
  ASSERT_TRUE(ReadImage(Path("two.exr"), &two).ok());
  ASSERT_TRUE(ReadImage(Path("one.exr"), &one).ok());
  EXPECT_NEAR(two.pixels.at(3, 4, 0), 2 * one.pixels.at(3, 4, 0), 1e-5);  // +1 EV
  EXPECT_NEAR(two.pixels.at(3, 4, 1), 2 * one.pixels.at(3, 4, 1), 1e-5);
  EXPECT_EQ(two.pixels.at(3, 4, 2), 0.0f);  // no blue light
}

TEST_F(RtiCliTest, MissingImageIsOneLineExit2) {
  fs::remove(Path("photos/IMG_3.png"));
  const Result r = Build(Path("capture.lp"));
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(Lines(r.err), 1) << r.err;
  EXPECT_NE(r.err.find("capture.lp:5:"), std::string::npos) << r.err;  // count line + 4
  EXPECT_FALSE(fs::exists(Path("d.pif")));
}

TEST_F(RtiCliTest, UnreadableImageIsOneLineExit2) {
  std::ofstream(Path("photos/IMG_2.png"), std::ios::trunc) << "garbage";
  const Result r = Build(Path("capture.lp"));
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(Lines(r.err), 1) << r.err;
  EXPECT_NE(r.err.find("IMG_2.png"), std::string::npos) << r.err;
}

TEST_F(RtiCliTest, SizeMismatchIsOneLineExit2) {
  ASSERT_TRUE(WriteImage(Path("photos/IMG_7.png"), PlanarImage(kSize, kSize + 1, 3)).ok());
  const Result r = Build(Path("capture.lp"));
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(Lines(r.err), 1) << r.err;
  EXPECT_NE(r.err.find("all photos must match"), std::string::npos) << r.err;
}

TEST_F(RtiCliTest, LpCountMismatchIsOneLineExit2) {
  std::string text;
  {
    std::ifstream in(Path("capture.lp"));
    std::getline(in, text);  // drop the count line
    std::stringstream rest;
    rest << in.rdbuf();
    text = std::to_string(kLights + 1) + "\n" + rest.str();
  }
  std::ofstream(Path("bad.lp")) << text;
  const Result r = Build(Path("bad.lp"));
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(Lines(r.err), 1) << r.err;
  EXPECT_NE(r.err.find("says 41 lights"), std::string::npos) << r.err;
}

TEST_F(RtiCliTest, MissingLpAndBadLightSpecAreExit2) {
  Result r = Build(Path("nope.lp"));
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(Lines(r.err), 1) << r.err;
  ASSERT_EQ(Build(Path("capture.lp")).code, 0);
  r = RunCli({"relight", Path("d.pif"), "--light", "dir:0,0", "--out", Path("x.png")});
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(Lines(r.err), 1) << r.err;
  r = RunCli({"relight", Path("d.pif"), "--light", "dir:0,0,1", "--out", Path("x.bmp")});
  EXPECT_EQ(r.code, 2);
  EXPECT_FALSE(fs::exists(Path("x.bmp")));
}

TEST(RtiBench, SkipsWithoutData) {
  const Result r = RunCli({"bench", "rti", "--data", "/nonexistent/rti", "--json"});
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("skipped"), std::string::npos) << r.out;
}

// `pif bench rti` binds the build options of `pif build` (AddBuildOptions): every one parses.
TEST(RtiBench, TakesTheBuildOptionsOfPifBuild) {
  std::vector<std::string> args = {"bench", "rti", "--data", "/nonexistent/rti", "--json"};
  for (const char* a : {"--quality=50", "--target-psnr=30", "--mask-black", "--no-mask-black",
                        "--mask-saturated", "--no-mask-saturated", "--threads=1", "--plain-sh",
                        "--order=auto", "--gcv-tolerance=0.1", "--rate-weight=2", "--auto-lambda"})
    args.push_back(a);
  const Result r = RunCli(args);
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("skipped"), std::string::npos) << r.out;
}

TEST_F(RtiCliTest, BadFitSpaceIsOneLineInBothCommands) {
  for (const std::vector<std::string>& args :
       {std::vector<std::string>{"build", "--images", Path("photos"), "--lp", Path("capture.lp"),
                                 "--out", Path("d.pif"), "--fit-space", "rgb"},
        std::vector<std::string>{"bench", "rti", "--data", dir_.string(), "--lp", "capture.lp",
                                 "--fit-space", "srgb,rgb"}}) {
    const Result r = RunCli(args);
    EXPECT_EQ(r.code, 2) << args[0];
    EXPECT_EQ(Lines(r.err), 1) << r.err;
    EXPECT_NE(r.err.find("--fit-space must be srgb or linear, not 'rgb'"), std::string::npos)
        << r.err;
  }
  EXPECT_FALSE(fs::exists(Path("d.pif")));
}

}  // namespace
}  // namespace pif
