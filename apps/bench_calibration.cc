// `pif bench calibration`: accuracy of the rig calibration on the synthetic tabletop (synth/): the
// spheres detected automatically in rendered frames (all nuisances on), fitted with the true camera
// and with the board-calibrated one; the camera calibrated from chessboard views rendered by an
// exact ray-plane texture lookup through the same distorted camera (synth/ has no board yet).
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <nlohmann/json.hpp>
#include <opencv2/imgproc.hpp>
#include <ostream>

#include "apps/command.h"
#include "calibration/board/board.h"
#include "calibration/board/table_plane.h"
#include "calibration/image_io.h"
#include "calibration/mirror/mirror_reflection.h"
#include "calibration/spheres/sphere_calibration.h"
#include "calibration/spheres/sphere_detect.h"
#include "pif/util/random.h"
#include "synth/board.h"
#include "synth/synthetic_source.h"
#include "synth/truth.h"

namespace pif {
namespace {

using Json = nlohmann::ordered_json;

// Options of the calibration benchmark.
struct BenchCalibrationOptions {
  int frames = 9;             // rendered frames of the static scene (median/max for detection)
  int stride = 60;            // path frames between two calibration frames (60: 2 s at 30 fps)
  int views = 15;             // chessboard views for the camera calibration
  int scale = 1;              // camera resolution multiplier over the default 640x480 scene
  uint64_t seed = 1;          // light path, sensor noise and board poses
  double board_noise = 0.01;  // board images: Gaussian noise sigma, fraction of full scale
  bool json = false;          // print JSON
  bool channel_clip = true;   // clipped-channel masks for the limb and reflection fits (as the CLI)
  bool sheen = true;          // the mirror's reflection fit takes up the table's sheen (as the CLI)
  std::string review;         // optional review PNG of the sphere fit (true camera)

  bool Check(std::string* why) const {
    if (frames < 1 || frames > 200) return *why = "--frames must be in 1..200", false;
    if (views < 4 || views > 100) return *why = "--views must be in 4..100", false;
    if (stride < 1 || stride > 600) return *why = "--stride must be in 1..600", false;
    if (scale < 1 || scale > 4) return *why = "--scale must be in 1..4", false;
    if (!(board_noise >= 0)) return *why = "--board-noise must be >= 0", false;
    return true;
  }
};

double Seconds(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

// A synth board view as an 8-bit camera image: radiance scaled so white is 85 % of full scale,
// Gaussian noise of `noise` (fraction of full scale), quantised.
cv::Mat BoardImage(const PlanarImage& radiance, double white, double noise, Rng* rng) {
  cv::Mat out(radiance.height(), radiance.width(), CV_8UC1);
  for (int y = 0; y < radiance.height(); ++y) {
    for (int x = 0; x < radiance.width(); ++x) {
      const double v = 0.85 * radiance.at(x, y, 0) / white + rng->Normal(0, noise);
      out.at<uint8_t>(y, x) = static_cast<uint8_t>(std::clamp(std::lround(v * 255), 0L, 255L));
    }
  }
  return out;
}

// The table plane from one view of the synth chessboard lying face up on the table (its inner
// corners centred on the table's origin), detected in an 8-bit noisy image, posed by PnP.
std::optional<Plane> PlaneFromBoardOnTable(const Camera& cam, const SceneTruth& truth, double noise,
                                           Rng* rng) {
  const Chessboard chess;
  const BoardSpec spec = BoardSpec(chess.grid);
  // Board frame: x along the table's x, z into the board (down into the table).
  Eigen::Isometry3d table_from_board = Eigen::Isometry3d::Identity();
  table_from_board.linear() = Eigen::Vector3d(1, -1, -1).asDiagonal();
  table_from_board.translation() = Eigen::Vector3d(-0.5 * (spec.cols - 1) * spec.square_m,
                                                   0.5 * (spec.rows - 1) * spec.square_m, 0);
  const RenderedBoard bv =
      RenderBoard(truth.camera, chess, truth.cam_from_table * table_from_board);
  const cv::Mat img = BoardImage(bv.radiance, chess.white, noise, rng);
  const std::optional<std::vector<Eigen::Vector2d>> corners = DetectChessboard(img, spec);
  if (!corners) return std::nullopt;
  return PlaneFromBoardPose(EstimateBoardPose(cam, spec, *corners), 0.0);
}

// A random board pose 0.4-0.7 m in front of the camera, tilted up to ~40 degrees, fully in view.
Eigen::Isometry3d BoardPoseInView(const Camera& cam, const BoardSpec& b, Rng* rng) {
  for (;;) {
    const Eigen::Vector3d axis(rng->Uniform(-1, 1), rng->Uniform(-1, 1), rng->Uniform(-0.3, 0.3));
    Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
    pose.linear() =
        Eigen::AngleAxisd(rng->Uniform(0.15, 0.7), axis.normalized()).toRotationMatrix();
    const double z = rng->Uniform(0.4, 0.7);
    const Eigen::Vector3d centre(rng->Uniform(-0.25, 0.25) * z, rng->Uniform(-0.18, 0.18) * z, z);
    const Eigen::Vector3d mid((b.cols - 1) * b.square_m / 2, (b.rows - 1) * b.square_m / 2, 0);
    pose.translation() = centre - pose.linear() * mid;
    bool inside = true;
    for (double u : {-2.0, b.cols + 1.0}) {
      for (double v : {-2.0, b.rows + 1.0}) {
        const Eigen::Vector3d p = pose * Eigen::Vector3d(u * b.square_m, v * b.square_m, 0);
        if (p.z() <= 0.1) {
          inside = false;
          continue;
        }
        const Eigen::Vector2d px = ProjectToPixel(cam, p);
        inside &=
            px.x() > 5 && px.y() > 5 && px.x() < cam.width_px - 6 && px.y() < cam.height_px - 6;
      }
    }
    if (inside) return pose;
  }
}

// Debug (PIF_CAL_BENCH_DEBUG): per 15-degree sector of each sphere, the mean signed offset of the
// collected edge points from the true distorted silhouette (outward positive) and their count.
void PrintEdgeOffsets(const SceneTruth& truth, const Camera& camera, const std::vector<int>& match,
                      const std::vector<cv::Mat>& frames, const std::vector<SphereGuess>& guesses,
                      std::ostream& out) {
  for (size_t k = 0; k < guesses.size(); ++k) {
    const SphereTruth& t = truth.spheres[match[k]];
    const Ellipse te = *FitEllipseDirect(t.silhouette_px);
    Ellipse e = guesses[k].outline_px;
    SphereCalibrationOptions debug_options;
    if (std::getenv("PIF_CAL_BENCH_RIM")) {
      debug_options.mirror_rim = true;
      debug_options.rim.reflectance = std::atof(std::getenv("PIF_CAL_BENCH_RIM"));
    }
    const std::vector<Eigen::Vector2d> pts =
        CollectSphereEdges(frames, debug_options, &e, guesses[k].kind, &camera);
    std::vector<double> sum(24, 0);
    std::vector<int> n(24, 0);
    for (const Eigen::Vector2d& p : pts) {
      const Eigen::Vector2d d = p - te.center_px;
      const double th = std::atan2(d.y(), d.x());
      const double a = th - te.angle_rad;
      const double r = 1 / std::sqrt(std::pow(std::cos(a) / te.semi_major_px, 2) +
                                     std::pow(std::sin(a) / te.semi_minor_px, 2));
      const int bin = static_cast<int>(std::floor((th + M_PI) / (2 * M_PI) * 24)) % 24;
      sum[bin] += d.norm() - r, ++n[bin];
    }
    out << t.name << " (sector from -180 deg, image y down):";
    for (int b = 0; b < 24; ++b) {
      char buf[32];
      std::snprintf(buf, sizeof buf, " %+.2f/%d", n[b] ? sum[b] / n[b] : 0.0, n[b]);
      out << buf;
    }
    out << "\n";
    if (!std::getenv("PIF_CAL_BENCH_PROFILES")) continue;
    for (size_t q = 0; q < t.silhouette_px.size(); q += 6) {
      const Eigen::Vector2d p = t.silhouette_px[q];
      const Eigen::Vector2d u = (p - te.center_px).normalized();
      out << "  pt " << q << " (" << p.x() << "," << p.y() << ")\n";
      for (const cv::Mat& f : frames) {
        out << "   ";
        for (double o = -3; o <= 3.01; o += 0.5) {
          const Eigen::Vector2d s = p + o * u;
          cv::Mat patch;
          cv::getRectSubPix(f, cv::Size(1, 1), cv::Point2f(s.x(), s.y()), patch);
          char buf[16];
          std::snprintf(buf, sizeof buf, " %.3f", patch.at<float>(0, 0));
          out << buf;
        }
        out << "\n";
      }
    }
  }
}

// The camera from ChArUco views (OpenCV's board drawn at 8 texels/mm, rendered by synth
// RenderTexturedBoard through the true camera at poses that leave up to half the board outside
// the image, 8-bit with `noise`): the JSON keys *_charuco.
Json CharucoCalibration(const SceneTruth& truth, const Camera& true_cam, int views, double noise,
                        uint64_t seed) {
  BoardSpec spec;
  spec.type = BoardType::kCharuco;
  spec.cols = 9, spec.rows = 6, spec.square_m = 0.025, spec.marker_m = 0.018;
  constexpr double kTexelsPerM = 8000;
  const cv::Mat drawn = DrawCharuco(spec, kTexelsPerM);
  const TexturedBoard printed = TexturedBoardFromPrint(drawn, kTexelsPerM);
  const std::vector<Eigen::Vector3d> object = spec.ObjectPoints();
  Rng rng(seed * 6007 + 5);
  std::vector<BoardObservation> seen;
  double sum = 0, worst = 0;
  int corners = 0, partial = 0;
  for (int v = 0; v < views; ++v) {
    const Eigen::Vector3d axis(rng.Uniform(-1, 1), rng.Uniform(-1, 1), rng.Uniform(-0.2, 0.2));
    Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
    pose.linear() = Eigen::AngleAxisd(rng.Uniform(0.15, 0.6), axis.normalized()).toRotationMatrix();
    const double z = rng.Uniform(0.35, 0.65);
    const Eigen::Vector3d centre(rng.Uniform(-0.3, 0.3) * z, rng.Uniform(-0.25, 0.25) * z, z);
    const Eigen::Vector3d mid((spec.cols + 1) * spec.square_m / 2,
                              (spec.rows + 1) * spec.square_m / 2, 0);
    pose.translation() = centre - pose.linear() * mid;
    const PlanarImage radiance = RenderTexturedBoard(truth.camera, printed, pose);
    const cv::Mat img = BoardImage(radiance, 1.0, noise, &rng);
    std::optional<BoardObservation> view = DetectCharuco(img, spec);
    if (!view) continue;
    for (size_t i = 0; i < view->ids.size(); ++i) {
      const double e =
          (view->corners_px[i] - ProjectToPixel(truth.camera, pose * object[view->ids[i]])).norm();
      sum += e, worst = std::max(worst, e), ++corners;
    }
    partial += view->ids.size() < object.size();
    view->frame = v;
    seen.push_back(std::move(*view));
  }
  Json j;
  j["charuco_views_found"] = seen.size();
  j["charuco_views_partial"] = partial;
  j["charuco_corner_mean_err_px"] = corners ? sum / corners : 0.0;
  j["charuco_corner_max_err_px"] = worst;
  CameraCalibrationResult cal;
  const Status st =
      CalibrateCameraFromBoard(seen, spec, true_cam.width_px, true_cam.height_px, {}, &cal);
  if (!st.ok()) {
    j["charuco_error"] = st.message();
    return j;
  }
  j["focal_rel_err_charuco"] = std::max(std::abs(cal.camera.fx_px / true_cam.fx_px - 1),
                                        std::abs(cal.camera.fy_px / true_cam.fy_px - 1));
  j["principal_point_err_px_charuco"] =
      std::hypot(cal.camera.cx_px - true_cam.cx_px, cal.camera.cy_px - true_cam.cy_px);
  j["camera_rms_px_charuco"] = cal.camera.rms_px;
  return j;
}

// The truth sphere nearest to an outline (by the distorted projection of its centre).
int NearestTruth(const SceneTruth& truth, const Ellipse& outline) {
  int best = -1;
  double best_d = 1e300;
  for (size_t i = 0; i < truth.spheres.size(); ++i) {
    const double d = (truth.spheres[i].center_px - outline.center_px).norm();
    if (d < best_d) best_d = d, best = static_cast<int>(i);
  }
  return best;
}

class BenchCalibrationCommand : public Command {
 public:
  void AddOptions(OptionSet* app) override {
    BenchCalibrationOptions& o = options_;
    app->add_option("--frames", o.frames, "rendered frames of the scene")->capture_default_str();
    app->add_option("--views", o.views, "chessboard views")->capture_default_str();
    app->add_option("--stride", o.stride, "light path frames between calibration frames")
        ->capture_default_str();
    app->add_option("--scale", o.scale, "camera resolution multiplier")->capture_default_str();
    app->add_option("--seed", o.seed, "seed")->capture_default_str();
    app->add_option("--board-noise", o.board_noise, "board image noise, fraction of full scale")
        ->capture_default_str();
    app->add_option("--review", o.review, "write a review PNG of the sphere fit");
    app->add_flag("--json", o.json, "print JSON");
    app->add_option("--channel-clip", o.channel_clip,
                    "the limb and mirror reflection fits use the masks of pixels clipping in a "
                    "colour channel (1), or only saturated grey (0)")
        ->capture_default_str();
    app->add_option("--sheen", o.sheen,
                    "the mirror reflection fit takes up the varnished table's sheen, which the "
                    "mirror sees from another angle than the camera (1), or not (0)")
        ->capture_default_str();
  }

  Status Run(CommandContext& ctx) override {
    std::string why;
    if (!options_.Check(&why)) return Status::InvalidInput(why);
    Scene scene = DefaultScene();
    Camera& m = scene.camera;
    const int s = options_.scale;
    m.width_px *= s, m.height_px *= s, m.fx_px *= s, m.fy_px *= s;
    m.cx_px = (m.cx_px + 0.5) * s - 0.5, m.cy_px = (m.cy_px + 0.5) * s - 0.5;
    Json j;
    j["data"] = "synth DefaultScene (all nuisances on) at " + std::to_string(m.width_px) + "x" +
                std::to_string(m.height_px) +
                "; board views: synth RenderBoard (same distorted camera, 4x4 "
                "supersampled) with 1 % noise, 8-bit";
    auto t0 = std::chrono::steady_clock::now();
    // A calibration capture: frames spread over the light path, so shadows and highlights move.
    const int stride = options_.stride;  // frames of the path between calibration frames
    SyntheticCapture capture(scene, options_.frames * stride, options_.seed);
    std::vector<cv::Mat> frames(options_.frames), clipped(options_.frames);
    ParallelFor(options_.frames, 0, [&](int i) {
      frames[i] = FrameToGray(capture.RenderFrame(i * stride), &clipped[i]);
    });
    const std::vector<cv::Mat>* clip_masks = options_.channel_clip ? &clipped : nullptr;
    const SceneTruth truth = ComputeSceneTruth(capture.renderer());
    j["render_s"] = Seconds(t0);
    j["light_in_table"] = Json::array();
    j["hand_over"] = Json::array();  // per frame: the kind of sphere the hand is over, or ""
    for (int i = 0; i < options_.frames; ++i) {
      const FrameTruth ft = capture.FrameTruthOf(i * stride);
      const Eigen::Vector3d l = ft.light_in_table;
      j["light_in_table"].push_back({l.x(), l.y(), l.z()});
      j["hand_over"].push_back(ft.hand_active && ft.hand_sphere >= 0
                                   ? SphereKindName(scene.spheres[ft.hand_sphere].kind)
                                   : "");
    }
    const Camera true_cam = truth.camera;

    // Detection and sphere calibration with the true camera.
    t0 = std::chrono::steady_clock::now();
    std::vector<DetectedSphere> found;
    // As `pif calibrate spheres` with one --radius-mm value per sphere: it knows their number.
    SphereDetectOptions detect;
    detect.max_spheres = static_cast<int>(truth.spheres.size());
    int dropped = 0;
    Status st = DetectSpheres(frames, cv::Mat(), detect, &found, &dropped);
    if (!st.ok()) return Status(st.code(), "bench: detection failed: " + st.message());
    j["detect_candidates_dropped"] = dropped;
    j["detect_s"] = Seconds(t0);
    j["spheres_true"] = truth.spheres.size();
    j["spheres_found"] = found.size();
    int kinds_right = 0;
    std::vector<SphereGuess> guesses;
    std::vector<int> match;
    for (const DetectedSphere& d : found) {
      const int i = NearestTruth(truth, d.outline_px);
      match.push_back(i);
      SphereGuess g;
      g.outline_px = d.outline_px;
      g.kind = d.kind;
      const SphereKind k = truth.spheres[i].kind;
      kinds_right += RigKindOf(k) == d.kind || (k == SphereKind::kDiffuse);
      if (k != SphereKind::kMatteWhite) g.radius = truth.spheres[i].radius;  // matte: solved
      guesses.push_back(g);
    }
    j["kinds_right"] = kinds_right;
    t0 = std::chrono::steady_clock::now();
    SphereCalibrationOptions fit_options;  // as the CLI's, unless a flag says otherwise
    fit_options.reflection.fit_sheen = options_.sheen;
    SphereCalibration cal;
    st = CalibrateSpheres(true_cam, frames, guesses, fit_options, std::nullopt, &cal, clip_masks);
    if (!st.ok()) return Status(st.code(), "bench: sphere fit failed: " + st.message());
    j["sphere_fit_s"] = Seconds(t0);
    j["sphere_fit_notes"] = cal.notes;
    if (!options_.review.empty()) {
      st = WritePng(options_.review, DrawSphereReview(PixelMedian(frames), true_cam, cal.spheres));
      if (!st.ok()) return st;
    }
    Errors e = Measure(truth, match, cal);
    if (std::getenv("PIF_CAL_BENCH_DEBUG"))
      PrintEdgeOffsets(truth, true_cam, match, frames, guesses, ctx.out);
    // The same with every radius known: the plane then comes from the spheres other than the
    // mirror, and the mirror's outline erosion is solved for.
    std::vector<SphereGuess> all_known = guesses;
    for (size_t k = 0; k < all_known.size(); ++k)
      all_known[k].radius = truth.spheres[match[k]].radius;
    SphereCalibration cal_known;
    st = CalibrateSpheres(true_cam, frames, all_known, fit_options, std::nullopt, &cal_known,
                          clip_masks);
    if (!st.ok()) return Status(st.code(), "bench: sphere fit (radii known): " + st.message());
    const Errors e_known = Measure(truth, match, cal_known);
    // The user's other way to the table: a chessboard lying on it, its pose by PnP, the plane
    // from that pose held fixed while the spheres are fitted.
    SphereCalibration cal_board;
    Rng board_rng(options_.seed * 104729 + 3);
    const std::optional<Plane> board_plane =
        PlaneFromBoardOnTable(true_cam, truth, options_.board_noise, &board_rng);
    if (!board_plane) return Status::Internal("bench: the board on the table was not found");
    t0 = std::chrono::steady_clock::now();
    st = CalibrateSpheres(true_cam, frames, guesses, fit_options, board_plane, &cal_board,
                          clip_masks);
    if (!st.ok()) return Status(st.code(), "bench: sphere fit (board plane): " + st.message());
    j["sphere_fit_s_board_plane"] = Seconds(t0);
    j["sphere_fit_notes_board_plane"] = cal_board.notes;
    const Errors e_board = Measure(truth, match, cal_board);
    // The baseline of the same run: the mirror from its silhouette only (no reflection fit).
    SphereCalibrationOptions silhouette_only = fit_options;
    silhouette_only.mirror_reflection = false;
    SphereCalibration cal_board_silhouette;
    t0 = std::chrono::steady_clock::now();
    st = CalibrateSpheres(true_cam, frames, guesses, silhouette_only, board_plane,
                          &cal_board_silhouette, clip_masks);
    if (!st.ok()) return Status(st.code(), "bench: sphere fit (silhouette only): " + st.message());
    j["sphere_fit_s_board_plane_silhouette_only"] = Seconds(t0);
    // The mirror's rim fitted with its reflection model (FindMirrorRim), its reflectance given
    // (the synth material's), with and without the board plane.
    SphereCalibrationOptions rim_options = fit_options;
    rim_options.mirror_rim = true;
    rim_options.mirror_reflection = false;
    rim_options.rim.reflectance = MaterialOfKind(SphereKind::kMirror).mirror;
    SphereCalibration cal_rim, cal_rim_board;
    st = CalibrateSpheres(true_cam, frames, guesses, rim_options, std::nullopt, &cal_rim,
                          clip_masks);
    if (st.ok())
      st = CalibrateSpheres(true_cam, frames, guesses, rim_options, board_plane, &cal_rim_board,
                            clip_masks);
    if (!st.ok()) return Status(st.code(), "bench: sphere fit (mirror rim): " + st.message());
    j["spheres"] = Json::array();
    for (size_t k = 0; k < cal.spheres.size(); ++k) {
      const SphereTruth& t = truth.spheres[match[k]];
      const RigSphere& rs = cal.spheres[k];
      // The centre's image and 3-D errors of sphere k in one calibration.
      const auto px_err = [&](const SphereCalibration& c) {
        return (c.spheres[k].ellipse.center_px - t.ellipse.center_px).norm();
      };
      const auto mm_err = [&](const SphereCalibration& c) {
        return (c.spheres[k].center_in_cam - t.center_in_cam).norm() * 1e3;
      };
      j["spheres"].push_back(
          {{"truth", t.name},
           {"kind", SphereKindName(rs.kind)},
           {"center_px_err", px_err(cal)},
           {"center_mm_err", mm_err(cal)},
           {"center_depth_mm_signed",  // distance from the camera, fitted - true (+: too far)
            (cal.spheres[k].center_in_cam.norm() - t.center_in_cam.norm()) * 1e3},
           {"center_mm_err_radii_known", mm_err(cal_known)},
           {"center_px_err_board_plane", px_err(cal_board)},
           {"center_mm_err_board_plane", mm_err(cal_board)},
           {"center_px_err_board_plane_silhouette_only", px_err(cal_board_silhouette)},
           {"center_mm_err_board_plane_silhouette_only", mm_err(cal_board_silhouette)},
           {"reflection_fit", cal_board.reflection[k].has_value()},
           {"reflection_std_px",
            cal_board.reflection[k] ? cal_board.reflection[k]->std_px.head<2>().maxCoeff() : 0.0},
           {"reflection_reflectance",
            cal_board.reflection[k] ? cal_board.reflection[k]->reflectance : 0.0},
           {"reflection_frames",  // the headline run's reflection fit: frames used...
            cal.reflection[k] ? cal.reflection[k]->frames : 0},
           {"reflection_disturbed_frames",  // ...and those left out as disturbed (a hand)
            cal.reflection[k] ? cal.reflection[k]->disturbed_frames : std::vector<int>()},
           {"center_px_err_mirror_rim", px_err(cal_rim)},
           {"center_mm_err_mirror_rim", mm_err(cal_rim)},
           {"center_px_err_board_plane_mirror_rim", px_err(cal_rim_board)},
           {"center_mm_err_board_plane_mirror_rim", mm_err(cal_rim_board)},
           {"radius_mm_board_plane", cal_board.spheres[k].radius * 1e3},
           {"radius_mm", rs.radius * 1e3},
           {"true_radius_mm", t.radius * 1e3},
           {"fit_rms_px", rs.fit_rms_px},
           {"edge_fraction", found[k].edge_fraction},
           {"detect_vs_truth_outline_px",
            (found[k].outline_px.center_px - FitEllipseDirect(t.silhouette_px)->center_px).norm()},
           {"detect_radius_px", found[k].outline_px.semi_major_px},
           {"truth_radius_px", FitEllipseDirect(t.silhouette_px)->semi_major_px},
           {"fit_vs_truth_outline_px",
            (FitEllipseDirect(SphereSilhouettePoints(true_cam, rs.center_in_cam, rs.radius, 72))
                 ->center_px -
             FitEllipseDirect(t.silhouette_px)->center_px)
                .norm()}});
    }

    // Camera from board views, then the spheres again with the calibrated camera.
    t0 = std::chrono::steady_clock::now();
    Chessboard chess;  // synth's board: 9 x 7 squares of 25 mm
    const BoardSpec board = BoardSpec(chess.grid);
    Rng rng(options_.seed * 7919 + 1);
    std::vector<BoardObservation> views;
    double corner_err = 0;
    for (int v = 0; v < options_.views; ++v) {
      const RenderedBoard bv =
          RenderBoard(truth.camera, chess, BoardPoseInView(true_cam, board, &rng));
      const cv::Mat img = BoardImage(bv.radiance, chess.white, options_.board_noise, &rng);
      if (const auto c = DetectChessboard(img, board)) {
        views.push_back({v, *c, {}});
        for (size_t k = 0; k < c->size(); ++k) {
          corner_err = std::max(corner_err, ((*c)[k] - bv.corners_px[k]).norm());
        }
      }
    }
    j["board_corner_max_err_px"] = corner_err;
    j["board_views_found"] = views.size();
    CameraCalibrationResult cam_cal;
    st =
        CalibrateCameraFromBoard(views, board, true_cam.width_px, true_cam.height_px, {}, &cam_cal);
    if (!st.ok()) return Status(st.code(), "bench: camera calibration failed: " + st.message());
    j["camera_calib_s"] = Seconds(t0);
    const double focal_err = std::max(std::abs(cam_cal.camera.fx_px / true_cam.fx_px - 1),
                                      std::abs(cam_cal.camera.fy_px / true_cam.fy_px - 1));
    SphereCalibration cal2;
    st = CalibrateSpheres(cam_cal.camera, frames, guesses, SphereCalibrationOptions(), std::nullopt,
                          &cal2, clip_masks);
    if (!st.ok())
      return Status(st.code(), "bench: sphere fit (calibrated camera): " + st.message());
    const Errors e2 = Measure(truth, match, cal2);

    j["sphere_center_px_err"] = e.center_px;
    j["sphere_center_mm_err"] = e.center_mm;
    j["radius_rel_err"] = e.radius_rel;
    j["focal_rel_err"] = focal_err;
    j["principal_point_err_px"] =
        std::hypot(cam_cal.camera.cx_px - true_cam.cx_px, cam_cal.camera.cy_px - true_cam.cy_px);
    t0 = std::chrono::steady_clock::now();
    j.update(
        CharucoCalibration(truth, true_cam, options_.views, options_.board_noise, options_.seed));
    j["charuco_calib_s"] = Seconds(t0);
    j["plane_normal_deg_err"] = e.normal_deg;
    j["plane_normal_std_deg"] = cal.table ? cal.table->normal_std_deg : 0.0;  // as reported
    j["camera_rms_px"] = cam_cal.camera.rms_px;
    j["sphere_center_mm_err_calibrated_camera"] = e2.center_mm;
    j["radius_rel_err_calibrated_camera"] = e2.radius_rel;
    j["plane_normal_deg_err_calibrated_camera"] = e2.normal_deg;
    j["sphere_center_px_err_radii_known"] = e_known.center_px;
    j["sphere_center_mm_err_radii_known"] = e_known.center_mm;
    j["plane_normal_deg_err_radii_known"] = e_known.normal_deg;
    j["sphere_center_px_err_board_plane"] = e_board.center_px;
    j["sphere_center_mm_err_board_plane"] = e_board.center_mm;
    j["radius_rel_err_board_plane"] = e_board.radius_rel;
    j["plane_normal_deg_err_board_plane"] = e_board.normal_deg;
    j["sphere_fit_rms_px"] = cal.summary.rms_px;
    j["sphere_fit_report"] = cal.summary.BriefReport() + "; " + cal.summary.message;
    j["sphere_fit_report_radii_known"] =
        cal_known.summary.BriefReport() + "; " + cal_known.summary.message;
    j["sphere_center_std_mm"] = e.center_std_mm;
    j["note"] =
        "errors are the worst over the spheres; detection keeps as many spheres as the scene "
        "holds (as `pif calibrate spheres` with one --radius-mm value per sphere; "
        "detect_candidates_dropped counts the rest); the matte_white radius is solved from the "
        "table plane of the others; *_calibrated_camera use the board calibration; "
        "*_board_plane: the plane from a chessboard lying on the table (PnP, true camera), held "
        "fixed; *_radii_known: every radius given (the plane from the non-mirror spheres, the "
        "mirror's outline erosion solved); wherever a plane is known the mirror's outline comes "
        "from its reflection of the table (calibration/mirror_reflection); spheres[]."
        "*_silhouette_only: the same run's baseline without it; spheres[].*_mirror_rim: the "
        "mirror's rim from calibration/mirror_rim with its reflectance given (off by default, no "
        "reflection fit); spheres[].reflection_std_px and reflection_reflectance are the board "
        "run's, reflection_frames and reflection_disturbed_frames (frame indices) the headline "
        "run's; hand_over: per frame, the sphere the synthetic hand is over; "
        "*_charuco: the "
        "camera from ChArUco views (some partly out of view); PIF_CAL_BENCH_DEBUG=1 prints "
        "each sphere's edge offsets from the true silhouette per 15-degree sector";
    if (options_.json) {
      ctx.out << j.dump(2) << "\n";
    } else {
      for (const auto& [k, v] : j.items()) ctx.out << k << ": " << v.dump() << "\n";
    }
    return Status::Ok();
  }

 private:
  struct Errors {
    double center_px = 0, center_mm = 0, radius_rel = 0, normal_deg = 0, center_std_mm = 0;
  };

  static Errors Measure(const SceneTruth& truth, const std::vector<int>& match,
                        const SphereCalibration& cal) {
    Errors e;
    for (size_t k = 0; k < cal.spheres.size(); ++k) {
      const SphereTruth& t = truth.spheres[match[k]];
      const RigSphere& s = cal.spheres[k];
      e.center_px = std::max(e.center_px, (s.ellipse.center_px - t.ellipse.center_px).norm());
      e.center_mm = std::max(e.center_mm, (s.center_in_cam - t.center_in_cam).norm() * 1e3);
      e.center_std_mm = std::max(e.center_std_mm, std::sqrt(s.center_cov.trace()) * 1e3);
      if (!s.radius_known) e.radius_rel = std::max(e.radius_rel, std::abs(s.radius / t.radius - 1));
    }
    if (cal.table) {
      Plane p;
      p.normal_in_cam = truth.table_normal_in_cam;
      const double a = PlaneNormalAngleDeg(cal.table->plane, p);
      e.normal_deg = std::min(a, 180 - a);
    }
    return e;
  }

  BenchCalibrationOptions options_;
};

}  // namespace

std::unique_ptr<Command> MakeBenchCalibrationCommand() {
  return std::make_unique<BenchCalibrationCommand>();
}

}  // namespace pif
