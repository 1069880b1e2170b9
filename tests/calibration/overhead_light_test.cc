// The default tabletop lit from nearly overhead (bench seed 14's light path: the light 0.4-0.75 m
// above the table, never low): the matte sphere's underside is as dark as its own shadow, whose
// border replaces its rim along an arc. The sphere's outline must still be found.

#include <gtest/gtest.h>

#include <cstdio>
#include <opencv2/core.hpp>

#include "calibration/image_io.h"
#include "calibration/sphere_calibration.h"
#include "calibration/sphere_detect.h"
#include "synth/synthetic_source.h"
#include "synth/truth.h"
#include "synth_camera.h"

namespace pif {
namespace {

// The target for a sphere's image centre; the bench measures 0.015 px on this seed.
constexpr double kCentreTolPx = 0.1;
constexpr int kFrames = 9;          // as `pif bench calibration`
constexpr int kStride = 60;         // light path frames between two of them (2 s at 30 fps)
constexpr uint64_t kPathSeed = 14;  // a light path that stays near overhead
TEST(OverheadLight, TheMatteSpheresOutlineIsNotStretchedByItsShadow) {
  SyntheticCapture capture(DefaultScene(), kFrames * kStride, kPathSeed);
  std::vector<cv::Mat> frames;
  for (int i = 0; i < kFrames; ++i) frames.push_back(FrameToGray(capture.RenderFrame(i * kStride)));
  const SceneTruth truth = ComputeSceneTruth(capture.renderer());
  const Camera camera = CameraFromSynth(truth.camera);
  // The guesses as the detector gives them (its matte outline is 3.45 px off the truth here, the
  // shadow's dark arc pulling its circle).
  std::vector<DetectedSphere> found;
  const Status detected = DetectSpheres(frames, cv::Mat(), SphereDetectOptions(), &found);
  ASSERT_TRUE(detected.ok()) << detected.message();
  std::vector<SphereGuess> guesses;
  int matte = -1;
  size_t matte_truth = 0;
  for (const DetectedSphere& d : found) {
    size_t nearest = 0;
    for (size_t i = 0; i < truth.spheres.size(); ++i) {
      if ((truth.spheres[i].center_px - d.outline_px.center_px).norm() <
          (truth.spheres[nearest].center_px - d.outline_px.center_px).norm()) {
        nearest = i;
      }
    }
    const SphereTruth& t = truth.spheres[nearest];
    SphereGuess g;
    g.outline_px = d.outline_px;
    g.kind = d.kind;
    if (t.kind == SphereKind::kMatteWhite) {
      matte = static_cast<int>(guesses.size());  // its radius solved from the plane
      matte_truth = nearest;
    } else {
      g.radius = t.radius;
    }
    guesses.push_back(g);
  }
  ASSERT_GE(matte, 0);
  const Eigen::Vector2d true_centre =
      FitEllipseDirect(truth.spheres[matte_truth].silhouette_px)->center_px;
  double error_px[2] = {0, 0};
  for (bool cone : {false, true}) {
    SphereCalibrationOptions options;
    options.cone_outline = cone;
    SphereCalibration cal;
    const Status st = CalibrateSpheres(camera, frames, guesses, options, std::nullopt, &cal);
    ASSERT_TRUE(st.ok()) << st.message();
    const SphereCalibration& c = cal;
    const Ellipse fitted = *FitEllipseDirect(SphereSilhouettePoints(
        camera, c.spheres[matte].center_in_cam, c.spheres[matte].radius, 72));
    error_px[cone] = (fitted.center_px - true_centre).norm();
    std::printf("cone_outline %d: the matte sphere's centre %.3f px off, radius %.2f %% off\n",
                cone, error_px[cone],
                100 * std::abs(c.spheres[matte].radius / truth.spheres[matte_truth].radius - 1));
  }
  EXPECT_LT(error_px[true], kCentreTolPx);
  // The free ellipse is what fails here (bench: 2.9 px), so the test shows the cone is needed.
  EXPECT_GT(error_px[false], 3 * kCentreTolPx);
}

}  // namespace
}  // namespace pif
