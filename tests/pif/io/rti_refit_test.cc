#include "pif/io/rti_refit.h"

#include <gtest/gtest.h>

#include <cmath>
#include <iostream>

#include "pif/io/rti_import.h"
#include "pif/sh.h"
#include "pif/sh_fit.h"
#include "pif/util/random.h"

namespace pif {
namespace {

// Measured on the scene below (24 x 16 px, seed 2024): HSH 9 36.8 dB, HSH 16 39.4 dB, PTM 29.3 dB,
// imports 55.3 and 157 dB; each floor sits 2-5 dB under, so a regression of the fit, the
// quantisation or the basis shows.
constexpr double kHsh9MinPsnrDb = 34.0;        // HSH order 3 of a lmax-4 Lambertian model
constexpr double kHsh16MinPsnrDb = 37.0;       // HSH order 4: more terms, closer fit
constexpr double kPtmMinPsnrDb = 27.0;         // LRGB: chroma x quadratic luminance
constexpr double kImportHshMinPsnrDb = 50.0;   // SH lmax 4 back from the 9-term file
constexpr double kImportPtmMinPsnrDb = 100.0;  // a quadratic is in the span of lmax 2 (clamp aside)
constexpr double kSameSceneMinPsnrDb = 60.0;   // one scene fitted in two light frames agrees
constexpr double kFrameQualityTolDb = 0.5;     // and exports to files of the same quality

// A table-top scene in the RTI frame: per pixel a random normal within 40 deg of +z and albedo,
// radiance albedo * (0.1 + 0.8 max(0, n.l)) (linear, 1 = white), fitted to SH lmax 4 in the
// hemisphere basis from 400 directions. The fitted maps are the source model.
ShMaps SyntheticMaps(int w, int h, uint64_t seed, const Eigen::Matrix3d& frame_from_rti) {
  Rng rng(seed);
  const std::vector<Eigen::Vector3d> dirs = RtiCapDirections(400, M_PI / 2, 0.3);
  std::vector<Eigen::Vector3d> dirs_frame;
  for (const Eigen::Vector3d& d : dirs) dirs_frame.push_back(frame_from_rti * d);
  std::vector<PlanarImage> photos(dirs.size(), PlanarImage(w, h, 3));
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      const double tilt = rng.Uniform(0, 40 * M_PI / 180), az = rng.Uniform(0, 2 * M_PI);
      const Eigen::Vector3d n(std::sin(tilt) * std::cos(az), std::sin(tilt) * std::sin(az),
                              std::cos(tilt));
      const Eigen::Vector3d albedo(rng.Uniform(0.2, 0.9), rng.Uniform(0.2, 0.9),
                                   rng.Uniform(0.2, 0.9));
      for (size_t i = 0; i < dirs.size(); ++i) {
        const double shade = 0.1 + 0.8 * std::max(0.0, n.dot(dirs[i]));
        for (int c = 0; c < 3; ++c) photos[i].at(x, y, c) = static_cast<float>(albedo[c] * shade);
      }
    }
  }
  std::vector<const PlanarImage*> ptrs;
  for (const PlanarImage& p : photos) ptrs.push_back(&p);
  ShFitOptions fit;
  fit.lmax = 4;
  fit.basis = ShFitBasis::kHemisphereSh;
  fit.max_condition = 0;
  if (frame_from_rti(2, 2) < 0) fit.basis = ShFitBasis::kSh;  // camera frame: lights at z < 0
  ShFitSummary summary;
  ShMaps maps;
  EXPECT_TRUE(FitShMaps(dirs_frame, ptrs, fit, &maps, &summary).ok());
  return maps;
}

class RtiRefit : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    maps_ = new ShMaps(SyntheticMaps(24, 16, 2024, Eigen::Matrix3d::Identity()));
  }
  static void TearDownTestSuite() { delete maps_; }
  static ShMaps* maps_;
  RtiRefitOptions options_;
};
ShMaps* RtiRefit::maps_ = nullptr;

TEST_F(RtiRefit, HshPsnrAboveFloors) {
  for (int terms : {9, 16}) {
    RtiHshImage im;
    ASSERT_TRUE(RefitHsh(*maps_, PifColourSpace::kLinearRec709, terms, options_, &im).ok());
    const double psnr = HshRefitPsnrDb(*maps_, PifColourSpace::kLinearRec709, im, options_);
    std::cout << "refit HSH " << terms << " terms: " << psnr << " dB\n";
    EXPECT_GT(psnr, terms == 9 ? kHsh9MinPsnrDb : kHsh16MinPsnrDb);
    ASSERT_EQ(im.comments.size(), 1u);
    EXPECT_NE(im.comments[0].find("values=srgb_code"), std::string::npos);
  }
}

TEST_F(RtiRefit, PtmPsnrAboveFloor) {
  PtmLrgbImage im;
  ASSERT_TRUE(RefitPtm(*maps_, PifColourSpace::kLinearRec709, options_, &im).ok());
  const double psnr = PtmRefitPsnrDb(*maps_, PifColourSpace::kLinearRec709, im, options_);
  std::cout << "refit PTM LRGB: " << psnr << " dB\n";
  EXPECT_GT(psnr, kPtmMinPsnrDb);
  for (float v : im.rgb.data()) EXPECT_TRUE(v >= 0 && v <= 1);
}

TEST_F(RtiRefit, CameraFrameDatasetGivesTheSameFile) {
  const Eigen::Matrix3d rti_from_cam = RtiFromLightFrame(PifLightFrame::kCamera);
  const ShMaps cam = SyntheticMaps(24, 16, 2024, rti_from_cam.transpose());
  RtiRefitOptions o = options_;
  o.rti_from_light = rti_from_cam;
  const std::vector<Eigen::Vector3d> test = RtiTestDirections(o);
  const double psnr = CodePsnrDb(
      ShCodeSampler(*maps_, PifColourSpace::kLinearRec709, test, Eigen::Matrix3d::Identity(), 0),
      ShCodeSampler(cam, PifColourSpace::kLinearRec709, test, rti_from_cam, 0), 24 * 16, 2);
  EXPECT_GT(psnr, kSameSceneMinPsnrDb) << "both datasets describe one scene";
  RtiHshImage a, b;
  ASSERT_TRUE(RefitHsh(*maps_, PifColourSpace::kLinearRec709, 9, options_, &a).ok());
  ASSERT_TRUE(RefitHsh(cam, PifColourSpace::kLinearRec709, 9, o, &b).ok());
  EXPECT_NEAR(HshRefitPsnrDb(*maps_, PifColourSpace::kLinearRec709, a, options_),
              HshRefitPsnrDb(cam, PifColourSpace::kLinearRec709, b, o), kFrameQualityTolDb)
      << "same quality through the rotation";
}

TEST_F(RtiRefit, ExposureBrightensTheExport) {
  RtiRefitOptions bright = options_;
  bright.exposure_ev = 1.0;
  const std::vector<Eigen::Vector3d> up = {Eigen::Vector3d::UnitZ()};
  Eigen::MatrixXd v0, v1;
  ShCodeSampler(*maps_, PifColourSpace::kLinearRec709, up, Eigen::Matrix3d::Identity(), 0)(5, &v0);
  ShCodeSampler(*maps_, PifColourSpace::kLinearRec709, up, Eigen::Matrix3d::Identity(), 1)(5, &v1);
  for (int c = 0; c < 3; ++c) EXPECT_GT(v1(0, c), v0(0, c));
}

TEST_F(RtiRefit, ImportBackToShMaps) {
  RtiHshImage hsh;
  ASSERT_TRUE(RefitHsh(*maps_, PifColourSpace::kLinearRec709, 9, options_, &hsh).ok());
  RtiImportResult r;
  ASSERT_TRUE(ImportHsh(hsh, {}, &r).ok());
  std::cout << "import HSH 9 -> SH lmax 4: " << r.psnr_db << " dB\n";
  EXPECT_GT(r.psnr_db, kImportHshMinPsnrDb);
  EXPECT_EQ(r.maps.basis, ShBasisKind::kHemisphereSh);
  EXPECT_EQ(ImportedPifHeader(r.maps).light_frame, PifLightFrame::kRtiImage);
  PtmLrgbImage ptm;
  ASSERT_TRUE(RefitPtm(*maps_, PifColourSpace::kLinearRec709, options_, &ptm).ok());
  ASSERT_TRUE(ImportPtm(ptm, {}, &r).ok());
  std::cout << "import PTM -> SH lmax 4: " << r.psnr_db << " dB\n";
  EXPECT_GT(r.psnr_db, kImportPtmMinPsnrDb);
}

TEST_F(RtiRefit, BadInputsAreRejected) {
  RtiHshImage im;
  RtiRefitOptions bad = options_;
  bad.rti_from_light(0, 0) = 2;
  EXPECT_EQ(RefitHsh(*maps_, PifColourSpace::kLinearRec709, 9, bad, &im).code(),
            StatusCode::kInvalidInput);
  EXPECT_EQ(RefitHsh(*maps_, PifColourSpace::kLinearRec709, 7, options_, &im).code(),
            StatusCode::kInvalidInput);
  EXPECT_EQ(RefitHsh(ShMaps(2, 2, 2, 1), PifColourSpace::kLinearRec709, 9, options_, &im).code(),
            StatusCode::kInvalidInput);
  RtiImportOptions io;
  io.lmax = 9;
  RtiImportResult r;
  EXPECT_EQ(ImportHsh(im, io, &r).code(), StatusCode::kInvalidInput);
}

}  // namespace
}  // namespace pif
