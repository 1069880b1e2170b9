#include "eval/calibration_eval.h"

#include <chrono>
#include <cmath>
#include <optional>
#include <sstream>

#include "calibration/image_io.h"
#include "calibration/spheres/sphere_calibration.h"
#include "calibration/spheres/sphere_detect.h"
#include "eval/calibration_boards.h"
#include "eval/calibration_edge_offsets.h"
#include "synth/synthetic_source.h"

namespace pif {
namespace {

// Seconds since t0.
double Seconds(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

// The rendered calibration capture: frames spread over the light path, so shadows and highlights
// move, as gray images with their clipped-channel masks, and the scene's truth.
struct CalibrationFrames {
  std::vector<cv::Mat> gray, clipped;  // CV_32FC1 and CV_8UC1, one per calibration frame
  SceneTruth truth;                    // the static truth (frames empty)
};

// The detected spheres with the guesses handed to the fit and their truth spheres.
struct DetectionResult {
  std::vector<DetectedSphere> found;
  std::vector<SphereGuess> guesses;  // radius given except the matte white sphere's
  std::vector<int> match;            // index into truth.spheres per detected sphere
};

// The sphere calibrations the figures compare (see CalibrationReport).
struct SphereRuns {
  SphereCalibration headline, radii_known, board_plane, board_plane_silhouette_only, mirror_rim,
      board_plane_mirror_rim;
};

// The default scene with its camera `scale` times the resolution (pixel centres kept).
Scene ScaledScene(int scale) {
  Scene scene = DefaultScene();
  Camera& m = scene.camera;
  const int s = scale;
  m.width_px *= s, m.height_px *= s, m.fx_px *= s, m.fy_px *= s;
  m.cx_px = (m.cx_px + 0.5) * s - 0.5, m.cy_px = (m.cy_px + 0.5) * s - 0.5;
  return scene;
}

// Renders the calibration frames; fills the lights and the hand of `report`.
CalibrationFrames RenderCalibrationFrames(const Scene& scene, const CalibrationEvalOptions& o,
                                          CalibrationReport* report) {
  const auto t0 = std::chrono::steady_clock::now();
  const int stride = o.stride;  // frames of the path between calibration frames
  SyntheticCapture capture(scene, o.frames * stride, o.seed);
  CalibrationFrames f;
  f.gray.resize(o.frames), f.clipped.resize(o.frames);
  ParallelFor(o.frames, 0, [&](int i) {
    f.gray[i] = FrameToGray(capture.RenderFrame(i * stride), &f.clipped[i]);
  });
  f.truth = ComputeSceneTruth(capture.renderer());
  report->times.render_s = Seconds(t0);
  for (int i = 0; i < o.frames; ++i) {
    const FrameTruth ft = capture.FrameTruthOf(i * stride);
    report->light_in_table.push_back(ft.light_in_table);
    report->hand_over.push_back(ft.hand_active && ft.hand_sphere >= 0
                                    ? SphereKindName(scene.spheres[ft.hand_sphere].kind)
                                    : "");
  }
  return f;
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

// Detects the spheres as `pif calibrate spheres` with one --radius-mm value per sphere (it knows
// their number) and matches each to its truth sphere; fills the detection figures of `report`.
Status DetectAndMatch(const CalibrationFrames& f, DetectionResult* d, CalibrationReport* report) {
  const auto t0 = std::chrono::steady_clock::now();
  SphereDetectOptions detect;
  detect.max_spheres = static_cast<int>(f.truth.spheres.size());
  int dropped = 0;
  Status st = DetectSpheres(f.gray, cv::Mat(), detect, &d->found, &dropped);
  if (!st.ok()) return Status(st.code(), "bench: detection failed: " + st.message());
  report->detect_candidates_dropped = dropped;
  report->times.detect_s = Seconds(t0);
  report->spheres_true = static_cast<int>(f.truth.spheres.size());
  report->spheres_found = static_cast<int>(d->found.size());
  for (const DetectedSphere& found : d->found) {
    const int i = NearestTruth(f.truth, found.outline_px);
    d->match.push_back(i);
    SphereGuess g;
    g.outline_px = found.outline_px;
    g.kind = found.kind;
    const SphereKind k = f.truth.spheres[i].kind;
    report->kinds_right += RigKindOf(k) == found.kind || (k == SphereKind::kDiffuse);
    if (k != SphereKind::kMatteWhite) g.radius = f.truth.spheres[i].radius;  // matte: solved
    d->guesses.push_back(g);
  }
  return Status::Ok();
}

// CalibrateSpheres with the true camera and the frames' masks (if the options use them), its
// failure prefixed with `what`.
Status Fit(const CalibrationFrames& f, const CalibrationEvalOptions& o,
           const std::vector<SphereGuess>& guesses, const SphereCalibrationOptions& fit,
           const std::optional<Plane>& plane, const char* what, SphereCalibration* out) {
  const Status st = CalibrateSpheres(f.truth.camera, f.gray, guesses, fit, plane, out,
                                     o.channel_clip ? &f.clipped : nullptr);
  return st.ok() ? st : Status(st.code(), std::string("bench: ") + what + st.message());
}

// The headline run (the spheres' own plane; its review PNG and edge offsets if asked) and the
// run with every radius known (the plane from the spheres other than the mirror, the mirror's
// outline erosion solved).
Status FitOwnPlane(const CalibrationFrames& f, const CalibrationEvalOptions& o,
                   const DetectionResult& d, const SphereCalibrationOptions& fit, SphereRuns* runs,
                   CalibrationReport* report) {
  const auto t0 = std::chrono::steady_clock::now();
  if (Status st = Fit(f, o, d.guesses, fit, std::nullopt, "sphere fit failed: ", &runs->headline);
      !st.ok())
    return st;
  report->times.sphere_fit_s = Seconds(t0);
  report->sphere_fit_notes = runs->headline.notes;
  if (!o.review.empty()) {
    const cv::Mat review =
        DrawSphereReview(PixelMedian(f.gray), f.truth.camera, runs->headline.spheres);
    if (Status st = WritePng(o.review, review); !st.ok()) return st;
  }
  if (o.edge_offsets) {
    std::ostringstream out;
    PrintEdgeOffsets(f.truth, f.gray, d.guesses, d.match, o.edge_offsets_rim_reflectance, out);
    report->edge_offsets = out.str();
  }
  std::vector<SphereGuess> all_known = d.guesses;
  for (size_t k = 0; k < all_known.size(); ++k)
    all_known[k].radius = f.truth.spheres[d.match[k]].radius;
  return Fit(f, o, all_known, fit, std::nullopt, "sphere fit (radii known): ", &runs->radii_known);
}

// The user's other way to the table: a chessboard lying on it, its pose by PnP, the plane from
// that pose held fixed while the spheres are fitted; with the mirror's reflection fit and, as the
// same run's baseline, from its silhouette only.
Status FitBoardPlane(const CalibrationFrames& f, const CalibrationEvalOptions& o,
                     const DetectionResult& d, const SphereCalibrationOptions& fit,
                     std::optional<Plane>* board_plane, SphereRuns* runs,
                     CalibrationReport* report) {
  Rng board_rng(o.seed * 104729 + 3);
  *board_plane = PlaneFromBoardOnTable(f.truth.camera, f.truth, o.board_noise, &board_rng);
  if (!*board_plane) return Status::Internal("bench: the board on the table was not found");
  auto t0 = std::chrono::steady_clock::now();
  if (Status st =
          Fit(f, o, d.guesses, fit, *board_plane, "sphere fit (board plane): ", &runs->board_plane);
      !st.ok())
    return st;
  report->times.sphere_fit_s_board_plane = Seconds(t0);
  report->sphere_fit_notes_board_plane = runs->board_plane.notes;
  SphereCalibrationOptions silhouette_only = fit;
  silhouette_only.mirror_reflection = false;
  t0 = std::chrono::steady_clock::now();
  if (Status st = Fit(f, o, d.guesses, silhouette_only, *board_plane,
                      "sphere fit (silhouette only): ", &runs->board_plane_silhouette_only);
      !st.ok())
    return st;
  report->times.sphere_fit_s_board_plane_silhouette_only = Seconds(t0);
  return Status::Ok();
}

// The mirror's rim fitted with its reflection model (FindMirrorRim), its reflectance given (the
// synth material's), with and without the board plane.
Status FitMirrorRim(const CalibrationFrames& f, const CalibrationEvalOptions& o,
                    const DetectionResult& d, const SphereCalibrationOptions& fit,
                    const std::optional<Plane>& board_plane, SphereRuns* runs) {
  SphereCalibrationOptions rim = fit;
  rim.mirror_rim = true;
  rim.mirror_reflection = false;
  rim.rim.reflectance = MaterialOfKind(SphereKind::kMirror).mirror;
  const char* what = "sphere fit (mirror rim): ";
  if (Status st = Fit(f, o, d.guesses, rim, std::nullopt, what, &runs->mirror_rim); !st.ok())
    return st;
  return Fit(f, o, d.guesses, rim, board_plane, what, &runs->board_plane_mirror_rim);
}

// The worst errors of `cal` against the truth.
CalibrationErrors MeasureErrors(const SceneTruth& truth, const std::vector<int>& match,
                                const SphereCalibration& cal) {
  CalibrationErrors e;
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

// The errors of sphere k in one run, by the image and 3-D distance of its centre.
struct CentreErrors {
  const SphereTruth& t;
  size_t k;
  double px(const SphereCalibration& c) const {
    return (c.spheres[k].ellipse.center_px - t.ellipse.center_px).norm();
  }
  double mm(const SphereCalibration& c) const {
    return (c.spheres[k].center_in_cam - t.center_in_cam).norm() * 1e3;
  }
};

// The figures of detected sphere k over every run.
SphereFigures FiguresOfSphere(const SceneTruth& truth, const DetectionResult& d,
                              const SphereRuns& r, size_t k) {
  const SphereTruth& t = truth.spheres[d.match[k]];
  const RigSphere& rs = r.headline.spheres[k];
  const CentreErrors err{t, k};
  const std::optional<MirrorReflectionFit>& board_fit = r.board_plane.reflection[k];
  const std::optional<MirrorReflectionFit>& headline_fit = r.headline.reflection[k];
  const Ellipse truth_outline = *FitEllipseDirect(t.silhouette_px);
  SphereFigures s;
  s.truth = t.name;
  s.kind = SphereKindName(rs.kind);
  s.center_px_err = err.px(r.headline), s.center_mm_err = err.mm(r.headline);
  s.center_depth_mm_signed = (rs.center_in_cam.norm() - t.center_in_cam.norm()) * 1e3;
  s.center_mm_err_radii_known = err.mm(r.radii_known);
  s.center_px_err_board_plane = err.px(r.board_plane);
  s.center_mm_err_board_plane = err.mm(r.board_plane);
  s.center_px_err_board_plane_silhouette_only = err.px(r.board_plane_silhouette_only);
  s.center_mm_err_board_plane_silhouette_only = err.mm(r.board_plane_silhouette_only);
  s.reflection_fit = board_fit.has_value();
  s.reflection_std_px = board_fit ? board_fit->std_px.head<2>().maxCoeff() : 0.0;
  s.reflection_reflectance = board_fit ? board_fit->reflectance : 0.0;
  s.reflection_frames = headline_fit ? headline_fit->frames : 0;
  if (headline_fit) s.reflection_disturbed_frames = headline_fit->disturbed_frames;
  s.center_px_err_mirror_rim = err.px(r.mirror_rim),
  s.center_mm_err_mirror_rim = err.mm(r.mirror_rim);
  s.center_px_err_board_plane_mirror_rim = err.px(r.board_plane_mirror_rim);
  s.center_mm_err_board_plane_mirror_rim = err.mm(r.board_plane_mirror_rim);
  s.radius_mm_board_plane = r.board_plane.spheres[k].radius * 1e3;
  s.radius_mm = rs.radius * 1e3;
  s.true_radius_mm = t.radius * 1e3;
  s.fit_rms_px = rs.fit_rms_px;
  s.edge_fraction = d.found[k].edge_fraction;
  s.detect_vs_truth_outline_px = (d.found[k].outline_px.center_px - truth_outline.center_px).norm();
  s.detect_radius_px = d.found[k].outline_px.semi_major_px;
  s.truth_radius_px = truth_outline.semi_major_px;
  const std::vector<Eigen::Vector2d> fitted =
      SphereSilhouettePoints(truth.camera, rs.center_in_cam, rs.radius, 72);
  s.fit_vs_truth_outline_px =
      (FitEllipseDirect(fitted)->center_px - truth_outline.center_px).norm();
  return s;
}

// The camera from chessboard views, then the spheres again with it (the CLI's fit options).
Status FitCalibratedCamera(const CalibrationFrames& f, const CalibrationEvalOptions& o,
                           const DetectionResult& d, CalibrationReport* report) {
  const auto t0 = std::chrono::steady_clock::now();
  CameraCalibrationResult cam;
  Status st = ChessboardCamera(f.truth, o.views, o.board_noise, o.seed, &cam, report);
  if (!st.ok()) return Status(st.code(), "bench: camera calibration failed: " + st.message());
  report->times.camera_calib_s = Seconds(t0);
  const Camera& true_cam = f.truth.camera;
  report->focal_rel_err = std::max(std::abs(cam.camera.fx_px / true_cam.fx_px - 1),
                                   std::abs(cam.camera.fy_px / true_cam.fy_px - 1));
  report->principal_point_err_px =
      std::hypot(cam.camera.cx_px - true_cam.cx_px, cam.camera.cy_px - true_cam.cy_px);
  report->camera_rms_px = cam.camera.rms_px;
  SphereCalibration cal;
  st = CalibrateSpheres(cam.camera, f.gray, d.guesses, SphereCalibrationOptions(), std::nullopt,
                        &cal, o.channel_clip ? &f.clipped : nullptr);
  if (!st.ok()) return Status(st.code(), "bench: sphere fit (calibrated camera): " + st.message());
  report->calibrated_camera = MeasureErrors(f.truth, d.match, cal);
  return Status::Ok();
}

// The figures of the sphere runs: per sphere and the worst over the spheres.
void ScoreSphereRuns(const SceneTruth& truth, const DetectionResult& d, const SphereRuns& r,
                     CalibrationReport* report) {
  for (size_t k = 0; k < r.headline.spheres.size(); ++k)
    report->spheres.push_back(FiguresOfSphere(truth, d, r, k));
  report->headline = MeasureErrors(truth, d.match, r.headline);
  report->radii_known = MeasureErrors(truth, d.match, r.radii_known);
  report->board_plane = MeasureErrors(truth, d.match, r.board_plane);
  report->plane_normal_std_deg = r.headline.table ? r.headline.table->normal_std_deg : 0.0;
  report->sphere_fit_rms_px = r.headline.summary.rms_px;
  report->sphere_fit_report = r.headline.summary.BriefReport() + "; " + r.headline.summary.message;
  report->sphere_fit_report_radii_known =
      r.radii_known.summary.BriefReport() + "; " + r.radii_known.summary.message;
}

}  // namespace

bool CalibrationEvalOptions::Check(std::string* why) const {
  if (frames < 1 || frames > 200) return *why = "--frames must be in 1..200", false;
  if (views < 4 || views > 100) return *why = "--views must be in 4..100", false;
  if (stride < 1 || stride > 600) return *why = "--stride must be in 1..600", false;
  if (scale < 1 || scale > 4) return *why = "--scale must be in 1..4", false;
  if (!(board_noise >= 0)) return *why = "--board-noise must be >= 0", false;
  if (!(edge_offsets_rim_reflectance >= 0 && edge_offsets_rim_reflectance <= 1))
    return *why = "--edge-offsets-rim must be in 0..1", false;
  return true;
}

Status EvaluateCalibration(const CalibrationEvalOptions& o, CalibrationReport* report) {
  std::string why;
  if (!o.Check(&why)) return Status::InvalidInput(why);
  *report = CalibrationReport();
  const Scene scene = ScaledScene(o.scale);
  report->data = "synth DefaultScene (all nuisances on) at " +
                 std::to_string(scene.camera.width_px) + "x" +
                 std::to_string(scene.camera.height_px) +
                 "; board views: synth RenderBoard (same distorted camera, 4x4 "
                 "supersampled) with 1 % noise, 8-bit";
  const CalibrationFrames f = RenderCalibrationFrames(scene, o, report);
  DetectionResult d;
  if (Status st = DetectAndMatch(f, &d, report); !st.ok()) return st;
  SphereCalibrationOptions fit;  // as the CLI's, unless a flag says otherwise
  fit.reflection.fit_sheen = o.sheen;
  SphereRuns runs;
  std::optional<Plane> board_plane;
  if (Status st = FitOwnPlane(f, o, d, fit, &runs, report); !st.ok()) return st;
  if (Status st = FitBoardPlane(f, o, d, fit, &board_plane, &runs, report); !st.ok()) return st;
  if (Status st = FitMirrorRim(f, o, d, fit, board_plane, &runs); !st.ok()) return st;
  ScoreSphereRuns(f.truth, d, runs, report);
  if (Status st = FitCalibratedCamera(f, o, d, report); !st.ok()) return st;
  const auto t0 = std::chrono::steady_clock::now();
  report->charuco = CharucoCamera(f.truth, o.views, o.board_noise, o.seed);
  report->times.charuco_calib_s = Seconds(t0);
  return Status::Ok();
}

}  // namespace pif
