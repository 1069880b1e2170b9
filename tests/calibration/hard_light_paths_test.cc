// The default tabletop under light paths of `pif bench calibration` that once broke the sphere
// calibration, run through detection and CalibrateSpheres as the bench does, each with the part
// that fixed it switched off and on (so the test shows that part is needed).

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "calibration/board/table_plane.h"
#include "calibration/image_io.h"
#include "calibration/spheres/sphere_calibration.h"
#include "calibration/spheres/sphere_detect.h"
#include "synth/synthetic_source.h"
#include "synth/truth.h"

namespace pif {
namespace {

constexpr double kCentreTolPx = 0.1;   // the targets: a sphere's image centre...
constexpr double kNormalTolDeg = 0.1;  // ...and the table's normal
constexpr int kFrames = 9;             // as `pif bench calibration`
constexpr double kWrongDeg = 10;       // a table this far off is plainly wrong, degrees
constexpr int kStride = 60;            // light path frames between two of them (2 s at 30 fps)

// A bench capture: the frames, the truth, and the detected spheres as guesses (radii known
// except the matte sphere's, solved from the table), each with its truth.
struct HardCapture {
  std::vector<cv::Mat> frames;
  SceneTruth truth;
  Camera camera;
  std::vector<SphereGuess> guesses;
  std::vector<size_t> truth_of;  // per guess, its sphere in truth.spheres
  Plane table;

  // The guess of the sphere of `kind`; -1 if none was detected.
  int Find(SphereKind kind) const {
    for (size_t i = 0; i < guesses.size(); ++i) {
      if (truth.spheres[truth_of[i]].kind == kind) return static_cast<int>(i);
    }
    return -1;
  }
};

HardCapture Capture(uint64_t path_seed, int frames = kFrames) {
  const Scene scene = DefaultScene();
  SyntheticCapture capture(scene, frames * kStride, path_seed);
  HardCapture c;
  for (int i = 0; i < frames; ++i)
    c.frames.push_back(FrameToGray(capture.RenderFrame(i * kStride)));
  c.truth = ComputeSceneTruth(capture.renderer());
  c.camera = c.truth.camera;
  c.table = PlaneFromBoardPose(scene.cam_from_table, 0);  // the table frame's z = 0
  SphereDetectOptions detect;
  detect.max_spheres = static_cast<int>(c.truth.spheres.size());
  std::vector<DetectedSphere> found;
  const Status st = DetectSpheres(c.frames, cv::Mat(), detect, &found);
  EXPECT_TRUE(st.ok()) << st.message();
  for (const DetectedSphere& d : found) {
    size_t nearest = 0;
    for (size_t i = 0; i < c.truth.spheres.size(); ++i) {
      if ((c.truth.spheres[i].center_px - d.outline_px.center_px).norm() <
          (c.truth.spheres[nearest].center_px - d.outline_px.center_px).norm()) {
        nearest = i;
      }
    }
    SphereGuess g;
    g.outline_px = d.outline_px;
    g.kind = d.kind;
    if (c.truth.spheres[nearest].kind != SphereKind::kMatteWhite) {
      g.radius = c.truth.spheres[nearest].radius;
    }
    c.guesses.push_back(g);
    c.truth_of.push_back(nearest);
  }
  return c;
}

// The capture's spheres calibrated with `options` (the table from the spheres); a failure is a
// test failure, and the table must be there.
SphereCalibration Calibrated(const HardCapture& c, const SphereCalibrationOptions& options) {
  SphereCalibration cal;
  const Status st = CalibrateSpheres(c.camera, c.frames, c.guesses, options, std::nullopt, &cal);
  EXPECT_TRUE(st.ok()) << st.message();
  EXPECT_TRUE(cal.table);
  return cal;
}

// How far a fitted sphere's outline centre lies from the truth's, pixels.
double CentreErrorPx(const HardCapture& c, const SphereCalibration& cal, int k) {
  const SphereTruth& t = c.truth.spheres[c.truth_of[k]];
  const Ellipse fitted = *FitEllipseDirect(
      SphereSilhouettePoints(c.camera, cal.spheres[k].center_in_cam, cal.spheres[k].radius, 72));
  return (fitted.center_px - FitEllipseDirect(t.silhouette_px)->center_px).norm();
}

// Seed 14: the light stays 0.4-0.75 m above the table, never low. The matte sphere's underside is
// as dark as its own shadow, whose border replaces its rim along an arc, and the detector's
// outline is 3.45 px off. A free ellipse stretches towards that arc (bench: 2.9 px); the
// outline as a sphere's cone under the camera (cone_outline) does not.
TEST(HardLightPaths, OverheadLightDoesNotStretchTheMatteOutline) {
  const HardCapture c = Capture(14);
  const int matte = c.Find(SphereKind::kMatteWhite);
  ASSERT_GE(matte, 0);
  double error_px[2] = {0, 0};
  for (bool cone : {false, true}) {
    SphereCalibrationOptions options;
    options.cone_outline = cone;
    const SphereCalibration cal = Calibrated(c, options);
    ASSERT_EQ(cal.spheres.size(), c.guesses.size());
    error_px[cone] = CentreErrorPx(c, cal, matte);
    std::printf("cone_outline %d: the matte sphere's centre %.3f px off\n", cone, error_px[cone]);
  }
  EXPECT_LT(error_px[true], kCentreTolPx);
  EXPECT_GT(error_px[false], 3 * kCentreTolPx);
}

// Seed 19: the mirror's silhouette locks onto a reflection 5 px inside its rim, so the first table
// (which leans on the mirror: only two other spheres have known radii) is 14 degrees off. The
// reflection fit's search from there found no minimum; scanning the table's turn about the hinge
// first (scan_turn_deg) finds the mirror and the table.
TEST(HardLightPaths, AMirrorFarOffIsFoundByScanningTheTurn) {
  const HardCapture c = Capture(19);
  const int mirror = c.Find(SphereKind::kMirror);
  ASSERT_GE(mirror, 0);
  double plane_deg[2] = {0, 0}, mirror_px[2] = {0, 0};
  for (bool scan : {false, true}) {
    SphereCalibrationOptions options;
    if (!scan) options.reflection.scan_turn_deg = 0;
    const SphereCalibration cal = Calibrated(c, options);
    ASSERT_TRUE(cal.table);
    plane_deg[scan] = PlaneNormalAngleDeg(cal.table->plane, c.table);
    mirror_px[scan] = CentreErrorPx(c, cal, mirror);
    std::printf("scan %d: table %.3f deg off, mirror %.3f px off\n", scan, plane_deg[scan],
                mirror_px[scan]);
  }
  EXPECT_LT(plane_deg[true], kNormalTolDeg);
  EXPECT_LT(mirror_px[true], kCentreTolPx);
  EXPECT_GT(plane_deg[false], 10 * kNormalTolDeg);
}

// Whether one of `notes` contains `text`.
bool Says(const std::vector<std::string>& notes, const std::string& text) {
  for (const std::string& n : notes) {
    if (n.find(text) != std::string::npos) return true;
  }
  return false;
}

// Seed 24 with 24 frames (at 9 it meets every target): the mirror's outline locks onto a
// reflection 5 px inside its rim, farther than the turn scan and the 2.5 px search reach. The
// reflection fit then settled in a false minimum that reflects 2 % of the table, and the table
// came out 22 degrees off without a word. A fit reflecting less than min_reflectance is refused,
// and the notes say the mirror and the table are unsure.
TEST(HardLightPaths, AFalseMirrorMatchIsRefusedWithANote) {
  const HardCapture c = Capture(24, 24);
  for (bool guard : {false, true}) {
    SphereCalibrationOptions options;
    if (!guard) options.reflection.min_reflectance = 0;
    const SphereCalibration cal = Calibrated(c, options);
    ASSERT_TRUE(cal.table);
    const double plane_deg = PlaneNormalAngleDeg(cal.table->plane, c.table);
    std::printf("min_reflectance %s: table %.3f deg off, %zu notes\n", guard ? "0.2" : "0",
                plane_deg, cal.notes.size());
    EXPECT_GT(plane_deg, kWrongDeg);  // both: the faint silhouette cannot place the table
    EXPECT_EQ(Says(cal.notes, "reflects only"), guard);
    EXPECT_EQ(Says(cal.notes, "the table plane leans on"), guard);
  }
}

}  // namespace
}  // namespace pif
