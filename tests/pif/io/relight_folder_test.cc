#include "pif/io/relight_folder.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include "pif/io/atomic_file.h"

namespace pif {
namespace {

namespace fs = std::filesystem;

// JPEG at quality 100 on smooth planes of a coloured surface: a few code values of error, most of
// it from the 4:2:0 chroma subsampling OpenCV 4.6 imposes (it has no 4:4:4 option).
constexpr double kJpegBytes = 4.0;

fs::path TempDir(const std::string& tag) {
  const fs::path d = fs::temp_directory_path() / ("pif_relight_" + tag + std::to_string(getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

// Smooth coefficient planes (what a fitted object gives), distinct per term.
RtiHshImage SmoothImage(int w, int h) {
  RtiHshImage im;
  im.terms = 9;
  im.coeffs = PlanarImage(w, h, 27);
  for (int p = 0; p < 27; ++p) {
    for (int y = 0; y < h; ++y) {
      for (int x = 0; x < w; ++x) {
        const int j = p % 9, c = p / 9;  // a coloured surface: channels scale one shape
        im.coeffs.at(x, y, p) = static_cast<float>(
            (0.6 + 0.2 * c) * (0.3 * std::sin(0.2 * x + 0.3 * j) * std::cos(0.15 * y) + 0.05 * j));
      }
    }
  }
  return im;
}

TEST(RelightFolder, RoundTripWithinJpegError) {
  const fs::path root = TempDir("rt");
  const RtiHshImage im = SmoothImage(32, 24);
  RelightFolderOptions o;
  o.jpeg_quality = 100;
  ASSERT_TRUE(WriteRelightFolder((root / "web").string(), im, o).ok());
  RtiHshImage back;
  ASSERT_TRUE(ReadRelightFolder((root / "web").string(), &back).ok());
  const std::vector<RelightPlaneQuant> q = RelightQuantisation(im);
  for (int j = 0; j < 9; ++j) {
    for (int c = 0; c < 3; ++c) {
      const int plane = c * 9 + j;
      for (size_t i = 0; i < im.coeffs.plane_size(); ++i) {
        EXPECT_NEAR(back.coeffs.plane(plane)[i], im.coeffs.plane(plane)[i],
                    kJpegBytes / 255 * q[3 * j + c].scale);
      }
    }
  }
  fs::remove_all(root);
}

// Reference viewer written from OpenLIME ShaderRTI.js ("hsh", "rgb"): info.json's materials give
// scale/bias per plane; plane_j.jpg holds coefficient j of R, G, B; the colour is
// Σ_j base_j (texel - bias) * scale with texel in [0, 1].
TEST(RelightFolder, ReferenceViewerShowsTheModel) {
  const fs::path root = TempDir("ref");
  const RtiHshImage im = SmoothImage(20, 10);
  RelightFolderOptions o;
  o.jpeg_quality = 100;
  ASSERT_TRUE(WriteRelightFolder((root / "web").string(), im, o).ok());
  std::ifstream info(root / "web" / "info.json");
  const nlohmann::json j = nlohmann::json::parse(info);
  EXPECT_EQ(j["type"], "hsh");
  EXPECT_EQ(j["colorspace"], "rgb");
  EXPECT_EQ(j["format"], "jpg");
  EXPECT_EQ(j["nplanes"], 27);
  EXPECT_EQ(j["width"], 20);
  EXPECT_EQ(j["height"], 10);
  const auto scale = j["materials"][0]["scale"].get<std::vector<double>>();
  const auto bias = j["materials"][0]["bias"].get<std::vector<double>>();
  const Eigen::Vector3d light = Eigen::Vector3d(0.3, -0.4, 0.8).normalized();
  double base[9];
  EvalHsh(9, light, base);
  double max_err = 0, max_scale = 0;
  for (double s : scale) max_scale = std::max(max_scale, s);
  std::vector<cv::Mat> planes;
  for (int p = 0; p < 9; ++p)
    planes.push_back(cv::imread((root / "web" / ("plane_" + std::to_string(p) + ".jpg")).string()));
  for (int y = 0; y < 10; ++y) {
    for (int x = 0; x < 20; ++x) {
      for (int c = 0; c < 3; ++c) {
        double v = 0;
        for (int p = 0; p < 9; ++p) {
          const double tex = planes[p].at<cv::Vec3b>(y, x)[2 - c] / 255.0;
          v += base[p] * (tex - bias[3 * p + c]) * scale[3 * p + c];
        }
        max_err = std::max(max_err, std::fabs(v - EvalRtiPixel(im, x, y, c, light)));
      }
    }
  }
  EXPECT_LT(max_err, 9 * 0.5 * kJpegBytes / 255 * max_scale);
  fs::remove_all(root);
}

TEST(RelightFolder, RefusesNonEmptyFolderAndLeavesNothing) {
  const fs::path root = TempDir("busy");
  fs::create_directories(root / "web");
  std::ofstream(root / "web" / "keep.txt") << "mine";
  const Status s = WriteRelightFolder((root / "web").string(), SmoothImage(8, 8));
  EXPECT_EQ(s.code(), StatusCode::kInvalidInput);
  EXPECT_EQ(s.message().find('\n'), std::string::npos);
  EXPECT_TRUE(fs::exists(root / "web" / "keep.txt"));
  EXPECT_EQ(std::distance(fs::directory_iterator(root), fs::directory_iterator()), 1);
  RtiHshImage sixteen;
  sixteen.terms = 16;
  sixteen.coeffs = PlanarImage(2, 2, 48);
  EXPECT_EQ(WriteRelightFolder((root / "new").string(), sixteen).code(), StatusCode::kInvalidInput);
  EXPECT_FALSE(fs::exists(root / "new"));
  fs::remove_all(root);
}

TEST(RelightFolder, ReaderRejectsBadInfo) {
  const fs::path root = TempDir("bad");
  ASSERT_TRUE(WriteFileAtomically((root / "info.json").string(), "{\"type\":\"ptm\"}").ok());
  RtiHshImage im;
  const Status s = ReadRelightFolder(root.string(), &im);
  EXPECT_EQ(s.code(), StatusCode::kInvalidInput);
  EXPECT_NE(s.message().find("hsh"), std::string::npos);
  // A key of another type is one line, not nlohmann's type_error.
  ASSERT_TRUE(WriteFileAtomically((root / "info.json").string(),
                                  "{\"type\":\"hsh\",\"colorspace\":\"rgb\",\"nplanes\":\"27\"}")
                  .ok());
  const Status t = ReadRelightFolder(root.string(), &im);
  EXPECT_EQ(t.code(), StatusCode::kInvalidInput);
  EXPECT_NE(t.message().find("wrong type"), std::string::npos) << t.message();
  fs::remove_all(root);
}

}  // namespace
}  // namespace pif
