#include "calibration/mirror/mirror_reflection.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "calibration/board/table_plane.h"
#include "calibration/image_io.h"
#include "calibration/internal/mirror_prediction.h"
#include "calibration/spheres/sphere_fit.h"
#include "synth/synthetic_source.h"
#include "synth/truth.h"

namespace pif {
namespace {

// The target for a sphere's image centre. The bench measures 0.03-0.09 px on the full
// default scene (seeds 1-3, board plane); this scene has the mirror alone on the table.
constexpr double kCentreTolPx = 0.1;
// How far the fit may leave the true apparent radius: 0.1 px is ~2 mm of depth at 0.6 m, which
// the table plane then fixes in CalibrateSpheres.
constexpr double kRadiusTolPx = 0.1;
constexpr int kFrames = 8;   // calibration frames, the light moving between them
constexpr int kStride = 60;  // light path frames between two of them (2 s at 30 fps)

// The default tabletop with its mirror sphere alone: frames, truth, the table plane in camera
// coordinates.
struct MirrorCapture {
  std::vector<cv::Mat> frames;
  SceneTruth truth;
  Camera camera;
  Plane plane;
  SphereTruth mirror;
};

// The capture with the table's varnish of weight `table_specular` (its glossy lobe).
MirrorCapture RenderMirrorCapture(double table_specular) {
  Scene scene = DefaultScene();
  scene.table.specular = table_specular;
  std::vector<SphereObject> mirrors;
  for (const SphereObject& s : scene.spheres)
    if (s.kind == SphereKind::kMirror) mirrors.push_back(s);
  scene.spheres = mirrors;
  scene.boxes.clear();
  scene.reliefs.clear();
  SyntheticCapture capture(scene, kFrames * kStride, 11);
  MirrorCapture out;
  for (int i = 0; i < kFrames; ++i)
    out.frames.push_back(FrameToGray(capture.RenderFrame(i * kStride)));
  out.truth = ComputeSceneTruth(capture.renderer());
  out.camera = out.truth.camera;
  out.plane = PlaneFromBoardPose(scene.cam_from_table, 0);  // the table frame's z = 0
  out.mirror = out.truth.spheres.at(0);
  return out;
}

// The default capture (the default varnish), rendered once.
const MirrorCapture& Capture() {
  static const MirrorCapture c = RenderMirrorCapture(Table().specular);
  return c;
}

// The image centre of a sphere's silhouette (an ellipse fitted to it).
Eigen::Vector2d OutlineCentre(const Camera& camera, const Eigen::Vector3d& c, double r) {
  return FitEllipseDirect(SphereSilhouettePoints(camera, c, r, 72))->center_px;
}

// How far a fitted centre's apparent radius is from the true one, pixels (rho ~ f r / d).
double RadiusErrPx(const Camera& camera, const SphereTruth& s, const Eigen::Vector3d& fitted) {
  return camera.fx_px * s.radius * std::abs(1 / fitted.norm() - 1 / s.center_in_cam.norm());
}

// A centre moved by (dx, dy) pixels across the view and by dr pixels of apparent radius.
Eigen::Vector3d Perturbed(const Camera& camera, const SphereTruth& s, double dx, double dy,
                          double dr) {
  const double d = s.center_in_cam.norm();
  const Eigen::Vector3d u = s.center_in_cam / d;
  const Eigen::Vector3d e1 = (Eigen::Vector3d::UnitX() - u.x() * u).normalized();
  const Eigen::Vector3d e2 = u.cross(e1);
  return s.center_in_cam + d / camera.fx_px * (dx * e1 + dy * e2) -
         d * d / (camera.fx_px * s.radius) * dr * u;
}

TEST(MirrorReflection, FindsTheMirrorFromAGuessAPixelOff) {
  const MirrorCapture& c = Capture();
  const Eigen::Vector3d guess = Perturbed(c.camera, c.mirror, 0.7, -0.6, -0.5);
  std::string why;
  const auto fit = FitMirrorByReflection(c.camera, c.frames, guess, c.mirror.radius, c.plane, {},
                                         MirrorReflectionOptions(), &why);
  ASSERT_TRUE(fit) << why;
  const Eigen::Vector2d truth = OutlineCentre(c.camera, c.mirror.center_in_cam, c.mirror.radius);
  const double err = (OutlineCentre(c.camera, fit->center_in_cam, c.mirror.radius) - truth).norm();
  EXPECT_LT(err, kCentreTolPx);
  const double guess_err = (OutlineCentre(c.camera, guess, c.mirror.radius) - truth).norm();
  EXPECT_GT(guess_err, 0.8);  // the guess really was off
  // The apparent radius, through the distance: rho ~ f r / d.
  const double rho_err =
      c.camera.fx_px * c.mirror.radius *
      std::abs(1 / fit->center_in_cam.norm() - 1 / c.mirror.center_in_cam.norm());
  EXPECT_LT(rho_err, kRadiusTolPx);
  EXPECT_NEAR(fit->reflectance, 0.9, 0.1);  // the synth chrome (measured 0.85)
  EXPECT_GT(fit->std_px.head<2>().minCoeff(), 0);
  EXPECT_GT(fit->pixels, 300);
  EXPECT_TRUE(fit->disturbed_frames.empty());  // no frame stands out in a clean capture
  RecordProperty("centre_err_px", std::to_string(err));
}

// With the table known (a board) the mirror rests on it: only its image centre is searched and its
// depth follows from the plane (bench board route: seed 9's mirror 0.324 -> 0.051 px, seed 13's
// 0.148 -> 0.055 px against the 3-parameter search).
TEST(MirrorReflection, RestsOnAKnownTable) {
  constexpr double kOnPlaneTolM = 1e-9;  // posed on the plane in closed form: only rounding
  const MirrorCapture& c = Capture();
  const Eigen::Vector3d guess = Perturbed(c.camera, c.mirror, 0.7, -0.6, -0.5);
  MirrorReflectionOptions options;
  options.rest_on_table = true;
  std::string why;
  const auto fit =
      FitMirrorByReflection(c.camera, c.frames, guess, c.mirror.radius, c.plane, {}, options, &why);
  ASSERT_TRUE(fit) << why;
  const Eigen::Vector2d truth = OutlineCentre(c.camera, c.mirror.center_in_cam, c.mirror.radius);
  EXPECT_LT((OutlineCentre(c.camera, fit->center_in_cam, c.mirror.radius) - truth).norm(),
            kCentreTolPx);
  const double height = c.plane.normal_in_cam.dot(fit->center_in_cam) + c.plane.distance;
  EXPECT_NEAR(height, c.mirror.radius, kOnPlaneTolM);
  EXPECT_NEAR(fit->table.normal_in_cam.dot(c.plane.normal_in_cam), 1.0, 1e-12);  // not turned
  EXPECT_EQ(fit->std_px.z(), 0);  // the third parameter is not searched
}

// Where the plane is known only from the spheres, the fit may turn it about a hinge (two other
// spheres' contacts): from a table 1.5 degrees off it finds the mirror and most of the turn.
TEST(MirrorReflection, TurnsTheTableAboutAHinge) {
  // Measured 0.22 deg from 1.5 deg off, the mirror alone (the bench, where CalibrateSpheres then
  // refines all spheres, gives 0.01-0.09 deg); the issue asks 0.1 of the whole calibration.
  constexpr double kPlaneTolDeg = 0.3;
  const MirrorCapture& c = Capture();
  const Eigen::Vector3d n = c.plane.normal_in_cam;
  const Eigen::Vector3d foot = c.mirror.center_in_cam - c.mirror.radius * n;
  const Eigen::Vector3d along = n.cross(Eigen::Vector3d::UnitZ()).normalized();
  TableHinge hinge;  // a line on the table 0.15 m from the mirror's foot
  hinge.a_in_cam = foot + 0.15 * n.cross(along) - 0.1 * along;
  hinge.b_in_cam = hinge.a_in_cam + 0.2 * along;
  Plane tilted;
  tilted.normal_in_cam = Eigen::AngleAxisd(1.5 * M_PI / 180, along) * n;
  tilted.distance = -tilted.normal_in_cam.dot(hinge.a_in_cam);
  const Eigen::Vector3d guess = Perturbed(c.camera, c.mirror, 0.4, 0.3, 0);
  std::string why;
  const auto fit = FitMirrorByReflection(c.camera, c.frames, guess, c.mirror.radius, tilted, {},
                                         MirrorReflectionOptions(), &why, hinge);
  ASSERT_TRUE(fit) << why;
  const double plane_err_deg =
      std::acos(std::clamp(fit->table.normal_in_cam.dot(n), -1.0, 1.0)) * 180 / M_PI;
  EXPECT_LT(plane_err_deg, kPlaneTolDeg);
  const Eigen::Vector2d truth = OutlineCentre(c.camera, c.mirror.center_in_cam, c.mirror.radius);
  EXPECT_LT((OutlineCentre(c.camera, fit->center_in_cam, c.mirror.radius) - truth).norm(),
            kCentreTolPx);
  RecordProperty("hinge_plane_err_deg", std::to_string(plane_err_deg));
}

// The multi-start candidates are compared in one frame of parameters: ParamsOf inverts Pose,
// with a hinge (image shift and turn) and without (image shift and apparent radius).
TEST(MirrorReflection, ParamsOfInvertsPose) {
  constexpr double kTol = 1e-9;  // closed-form inverse: only rounding
  const Eigen::Vector3d guess(-0.12, -0.05, 0.62);
  const double radius = 0.03, focal_px = 1400;
  Plane table;
  table.normal_in_cam = Eigen::Vector3d(0, -0.6, -0.8);
  table.distance = -table.normal_in_cam.dot(guess - radius * table.normal_in_cam);
  TableHinge hinge;  // a line on the table beside the sphere
  hinge.a_in_cam = guess - radius * table.normal_in_cam + Eigen::Vector3d(0.1, 0.04, -0.03);
  const Eigen::Vector3d along = table.normal_in_cam.cross(Eigen::Vector3d::UnitZ()).normalized();
  hinge.b_in_cam = hinge.a_in_cam + 0.2 * along;
  for (const auto& h : {std::optional<TableHinge>(), std::optional<TableHinge>(hinge)}) {
    const mirror_detail::SphereFrame frame(guess, radius, focal_px, table, h);
    for (const Eigen::Vector3d& p : {Eigen::Vector3d(0.7, -0.4, 1.2), Eigen::Vector3d(-1.5, 2, -3),
                                     Eigen::Vector3d(0, 0, 0)}) {
      Eigen::Vector3d c;
      Plane turned;
      frame.Pose(p, &c, &turned);
      EXPECT_LT((frame.ParamsOf(c, turned) - p).norm(), kTol) << p.transpose();
    }
  }
}

// A varnished table looks brighter or darker from the mirror than from the camera, the more so
// the deeper inside the rim (the further the mirror turns the view): uncorrected, that reads as a
// wrong apparent radius, i.e. depth (bench seed 13: the mirror 0.75 mm deep; 0.42 with the sheen
// fitted). Measured over the table's varnish weight (the bench's 0.05), the apparent-radius error
// with the sheen / without, px: 0.006/0.018 (0.05), 0.007/0.021 (0.1), 0.037/0.037 (0.15),
// 0.027/0.092 (0.2), 0.012/0.117 (0.3); the centre's, px: 0.028/0.026, 0.044/0.029,
// 0.111/0.069, 0.102/0.174, 0.077/0.289 (the sheen's part that varies around the rim is not
// fitted).
TEST(MirrorReflection, TheTablesSheenSeenFromTheMirrorIsFitted) {
  constexpr double kGlossyVarnish = 0.3;      // six times the bench table's lobe weight
  constexpr double kSheenRadiusTolPx = 0.03;  // measured 0.012 (without the sheen term 0.117)
  const MirrorCapture c = RenderMirrorCapture(kGlossyVarnish);
  const Eigen::Vector3d guess = Perturbed(c.camera, c.mirror, 0.4, -0.3, 0.3);
  const Eigen::Vector2d truth = OutlineCentre(c.camera, c.mirror.center_in_cam, c.mirror.radius);
  double radius_err_px[2] = {0, 0};  // without, with the sheen
  for (bool sheen : {false, true}) {
    MirrorReflectionOptions o;
    o.fit_sheen = sheen;
    std::string why;
    const auto fit =
        FitMirrorByReflection(c.camera, c.frames, guess, c.mirror.radius, c.plane, {}, o, &why);
    ASSERT_TRUE(fit) << why;
    radius_err_px[sheen] = RadiusErrPx(c.camera, c.mirror, fit->center_in_cam);
    if (sheen) {
      EXPECT_LT((OutlineCentre(c.camera, fit->center_in_cam, c.mirror.radius) - truth).norm(),
                kCentreTolPx);
    }
  }
  EXPECT_LT(radius_err_px[1], kSheenRadiusTolPx);
  EXPECT_LT(radius_err_px[1], radius_err_px[0]);
  RecordProperty("radius_err_px_with_sheen", std::to_string(radius_err_px[1]));
  RecordProperty("radius_err_px_without", std::to_string(radius_err_px[0]));
}

TEST(MirrorReflection, GammaFramesAreLinearisedFirst) {
  const MirrorCapture& c = Capture();
  constexpr double kGamma = 2.2;
  std::vector<cv::Mat> encoded;
  for (const cv::Mat& f : c.frames) {
    cv::Mat e;
    cv::pow(f, 1 / kGamma, e);
    encoded.push_back(e);
  }
  MirrorReflectionOptions o;
  o.to_linear = [](double code) { return std::pow(code, kGamma); };
  const Eigen::Vector3d guess = Perturbed(c.camera, c.mirror, -0.5, 0.4, 0.3);
  std::string why;
  const auto fit =
      FitMirrorByReflection(c.camera, encoded, guess, c.mirror.radius, c.plane, {}, o, &why);
  ASSERT_TRUE(fit) << why;
  const Eigen::Vector2d truth = OutlineCentre(c.camera, c.mirror.center_in_cam, c.mirror.radius);
  EXPECT_LT((OutlineCentre(c.camera, fit->center_in_cam, c.mirror.radius) - truth).norm(),
            kCentreTolPx);
  EXPECT_NEAR(fit->reflectance, 0.9, 0.1);
}

TEST(MirrorReflection, TooFewFramesOrNoChangeSayWhy) {
  const MirrorCapture& c = Capture();
  std::string why;
  const std::vector<cv::Mat> two(c.frames.begin(), c.frames.begin() + 2);
  EXPECT_FALSE(FitMirrorByReflection(c.camera, two, c.mirror.center_in_cam, c.mirror.radius,
                                     c.plane, {}, MirrorReflectionOptions(), &why));
  EXPECT_NE(why.find("too few frames"), std::string::npos) << why;
  const std::vector<cv::Mat> still(4, c.frames[0]);
  EXPECT_FALSE(FitMirrorByReflection(c.camera, still, c.mirror.center_in_cam, c.mirror.radius,
                                     c.plane, {}, MirrorReflectionOptions(), &why));
  EXPECT_NE(why.find("does not change"), std::string::npos) << why;
}

// A frame in which the light, close by, saturates the table around the mirror is left out (bench
// seed 4 at 24 frames). Kept (max_clipped_fraction 1), its clipped pixels are not used in it
// (before the per-frame masks, a pixel clipped in any frame was dropped: "only 0 usable pixels").
TEST(MirrorReflection, FramesSaturatedAroundTheMirrorAreLeftOut) {
  const MirrorCapture& c = Capture();
  std::vector<cv::Mat> frames = c.frames;
  for (int k = 0; k < 2; ++k)
    frames.push_back(cv::Mat(c.frames[0].size(), CV_32FC1, cv::Scalar(1)));
  const Eigen::Vector2d truth = OutlineCentre(c.camera, c.mirror.center_in_cam, c.mirror.radius);
  std::string why;
  MirrorReflectionOptions keep_all;
  keep_all.max_clipped_fraction = 1;
  for (const MirrorReflectionOptions& o : {keep_all, MirrorReflectionOptions()}) {
    const auto fit = FitMirrorByReflection(c.camera, frames, c.mirror.center_in_cam,
                                           c.mirror.radius, c.plane, {}, o, &why);
    ASSERT_TRUE(fit) << why;
    EXPECT_LT((OutlineCentre(c.camera, fit->center_in_cam, c.mirror.radius) - truth).norm(),
              kCentreTolPx);
    EXPECT_EQ(fit->frames, o.max_clipped_fraction == 1 ? kFrames + 2 : kFrames);
  }
  // Too few frames left: the reason names the saturated ones.
  const std::vector<cv::Mat> mostly_bright = {c.frames[0], c.frames[1], frames.back(),
                                              frames.back()};
  EXPECT_FALSE(FitMirrorByReflection(c.camera, mostly_bright, c.mirror.center_in_cam,
                                     c.mirror.radius, c.plane, {}, MirrorReflectionOptions(),
                                     &why));
  EXPECT_NE(why.find("2 saturated around the mirror"), std::string::npos) << why;
}

// The frames as if the table around the mirror clipped in one colour channel: above `level` the
// grey mean rises at two thirds of its slope (red clipped, green and blue not), and the mask
// marks those pixels, as FrameToGray does.
std::vector<cv::Mat> ChannelClipped(const std::vector<cv::Mat>& frames, double level,
                                    std::vector<cv::Mat>* masks) {
  std::vector<cv::Mat> out;
  masks->clear();
  for (const cv::Mat& f : frames) {
    cv::Mat g = f.clone(), over = f > level;
    g.forEach<float>([&](float& v, const int*) {
      if (v > level) v = static_cast<float>(level + (v - level) * 2 / 3);
    });
    out.push_back(g);
    masks->push_back(over);
  }
  return out;
}

// As if the light of each frame were near enough that the table about the mirror clips in one
// channel: where the grey is not linear the fit does not look (the pixel, or the table it is
// predicted from, marked), and the mirror is found as in the unclipped frames.
TEST(MirrorReflection, TableClippingInAChannelIsNotUsed) {
  // The apparent radius sets the depth (0.01 px ~ 0.23 mm here): measured 0.0001 px with the
  // masks, 0.0128 px without them.
  constexpr double kClippedRadiusTolPx = 0.005;
  const MirrorCapture& c = Capture();
  const Eigen::Vector2d truth = OutlineCentre(c.camera, c.mirror.center_in_cam, c.mirror.radius);
  const Eigen::Vector2d guess_px = ProjectToPixel(c.camera, c.mirror.center_in_cam);
  std::vector<double> around;  // the table about the mirror, over the frames
  for (const cv::Mat& f : c.frames) {
    for (int dy = -40; dy <= 40; dy += 4)
      around.push_back(
          f.at<float>(static_cast<int>(guess_px.y()) + dy, static_cast<int>(guess_px.x()) + 40));
  }
  std::nth_element(around.begin(), around.begin() + around.size() / 4, around.end());
  const double level = around[around.size() / 4];  // 3 in 4 of the table clip in a channel
  std::vector<cv::Mat> masks;
  const std::vector<cv::Mat> frames = ChannelClipped(c.frames, level, &masks);
  const Eigen::Vector3d guess = Perturbed(c.camera, c.mirror, 0.7, -0.6, -0.5);
  std::string why;
  const auto fit = FitMirrorByReflection(c.camera, frames, guess, c.mirror.radius, c.plane, {},
                                         MirrorReflectionOptions(), &why, std::nullopt, &masks);
  ASSERT_TRUE(fit) << why;
  const double err = (OutlineCentre(c.camera, fit->center_in_cam, c.mirror.radius) - truth).norm();
  EXPECT_LT(err, kCentreTolPx);
  EXPECT_NEAR(fit->reflectance, 0.9, 0.1);
  const auto unmasked = FitMirrorByReflection(c.camera, frames, guess, c.mirror.radius, c.plane, {},
                                              MirrorReflectionOptions(), &why);
  const double unmasked_err =
      unmasked ? (OutlineCentre(c.camera, unmasked->center_in_cam, c.mirror.radius) - truth).norm()
               : -1;
  RecordProperty("centre_err_px", std::to_string(err));
  RecordProperty("centre_err_px_without_masks", std::to_string(unmasked_err));
  const double radius_err = RadiusErrPx(c.camera, c.mirror, fit->center_in_cam);
  EXPECT_LT(radius_err, kClippedRadiusTolPx);
  RecordProperty("radius_err_px", std::to_string(radius_err));
  RecordProperty(
      "radius_err_px_without_masks",
      std::to_string(unmasked ? RadiusErrPx(c.camera, c.mirror, unmasked->center_in_cam) : -1));
  // Masks of the wrong count are refused.
  masks.pop_back();
  EXPECT_THROW(FitMirrorByReflection(c.camera, frames, guess, c.mirror.radius, c.plane, {},
                                     MirrorReflectionOptions(), &why, std::nullopt, &masks),
               std::invalid_argument);
}

// A forearm across the mirror in one frame: every pixel's mean over the frames would carry it, so
// the frame, its median residual many times the others', is left out.
TEST(MirrorReflection, AFrameWithAHandOverTheMirrorIsLeftOut) {
  const MirrorCapture& c = Capture();
  const Eigen::Vector2d truth = OutlineCentre(c.camera, c.mirror.center_in_cam, c.mirror.radius);
  const Eigen::Vector2d centre_px = ProjectToPixel(c.camera, c.mirror.center_in_cam);
  std::vector<cv::Mat> frames = c.frames;
  cv::Mat& hand = frames[3];
  hand = hand.clone();
  constexpr double kSkin = 0.8;  // a lit forearm, in the frames' units (full scale 1)
  const cv::Point2f a(static_cast<float>(centre_px.x() - 60),
                      static_cast<float>(centre_px.y() + 5));
  const cv::Point2f b(static_cast<float>(centre_px.x() + 60),
                      static_cast<float>(centre_px.y() - 25));
  cv::line(hand, a, b, cv::Scalar(kSkin), 22);
  const Eigen::Vector3d guess = Perturbed(c.camera, c.mirror, 0.3, -0.2, 0.0);
  std::string why;
  const auto fit = FitMirrorByReflection(c.camera, frames, guess, c.mirror.radius, c.plane, {},
                                         MirrorReflectionOptions(), &why);
  ASSERT_TRUE(fit) << why;
  EXPECT_EQ(fit->disturbed_frames, std::vector<int>{3});  // the hand's frame
  const double err = (OutlineCentre(c.camera, fit->center_in_cam, c.mirror.radius) - truth).norm();
  EXPECT_LT(err, kCentreTolPx);
  MirrorReflectionOptions keep;
  keep.disturbed_frame_ratio = 0;
  const auto kept =
      FitMirrorByReflection(c.camera, frames, guess, c.mirror.radius, c.plane, {}, keep, &why);
  const double kept_err =
      kept ? (OutlineCentre(c.camera, kept->center_in_cam, c.mirror.radius) - truth).norm() : -1;
  if (kept) {
    EXPECT_TRUE(kept->disturbed_frames.empty());
  }
  RecordProperty("radius_err_px",
                 std::to_string(RadiusErrPx(c.camera, c.mirror, fit->center_in_cam)));
  RecordProperty("centre_err_px", std::to_string(err));
  RecordProperty("centre_err_px_hand_kept", std::to_string(kept_err));
}

// A best match reflecting less than min_reflectance of the table is a false minimum (bench seed 24
// at 24 frames: 2 %), not a mirror: refused with the reason. Here the bar is set above the synth
// chrome's 0.9 so the true fit falls under it.
TEST(MirrorReflection, AMatchReflectingTooLittleIsRefused) {
  const MirrorCapture& c = Capture();
  MirrorReflectionOptions options;
  options.min_reflectance = 0.99;
  std::string why;
  EXPECT_FALSE(FitMirrorByReflection(c.camera, c.frames, c.mirror.center_in_cam, c.mirror.radius,
                                     c.plane, {}, options, &why));
  EXPECT_NE(why.find("reflects only"), std::string::npos) << why;
  options.min_reflectance = 1;
  EXPECT_FALSE(options.Check(&why));
}

TEST(MirrorReflection, BadOptionsAndFramesThrow) {
  const MirrorCapture& c = Capture();
  MirrorReflectionOptions o;
  o.disturbed_frame_ratio = 0.5;  // would leave out half the frames
  std::string why;
  EXPECT_FALSE(o.Check(&why));
  o.disturbed_frame_ratio = 4;
  o.subsamples = 0;
  EXPECT_FALSE(o.Check(&why));
  EXPECT_THROW(FitMirrorByReflection(c.camera, c.frames, c.mirror.center_in_cam, c.mirror.radius,
                                     c.plane, {}, o, &why),
               std::invalid_argument);
  std::vector<cv::Mat> mixed = c.frames;
  mixed[1] = cv::Mat(10, 10, CV_32FC1, cv::Scalar(0));
  EXPECT_THROW(FitMirrorByReflection(c.camera, mixed, c.mirror.center_in_cam, c.mirror.radius,
                                     c.plane, {}, MirrorReflectionOptions(), &why),
               std::invalid_argument);
}

}  // namespace
}  // namespace pif
