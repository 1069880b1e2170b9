#include "calibration/spheres/sphere_calibration.h"

#include <algorithm>
#include <cmath>

#include "calibration/board/table_plane.h"
#include "calibration/internal/silhouette_arcs.h"
#include "pif/util/format.h"

namespace pif {

bool SphereCalibrationOptions::Check(std::string* why) const {
  if (!edge.Check(why) || !refine.Check(why) || !limb.Check(why) || !rim.Check(why) ||
      !reflection.Check(why) || !arc_trim.Check(why)) {
    return false;
  }
  if (outline_iterations < 1) return *why = "sphere.outline_iterations must be >= 1", false;
  if (!(final_search_px > 0)) return *why = "sphere.final_search_px must be > 0", false;
  if (!(outlier_sampson_px > 0)) return *why = "sphere.outlier_sampson_px must be > 0", false;
  if (!(poor_fit_rms_px > 0)) return *why = "sphere.poor_fit_rms_px must be > 0", false;
  if (!(unsure_plane_deg > 0)) return *why = "sphere.unsure_plane_deg must be > 0", false;
  if (!(clipped_note_fraction >= 0 && clipped_note_fraction <= 1)) {
    return *why = "sphere.clipped_note_fraction must be in [0, 1]", false;
  }
  if (!(min_edge_fraction > 0 && min_edge_fraction <= 1)) {
    return *why = "sphere.min_edge_fraction must be in (0, 1]", false;
  }
  return true;
}

namespace {

// The outline through `points` (distorted pixels): with a perspective `camera`, the silhouette of
// a sphere (its cone: 3 parameters) refined alone on them, as the ellipse through it; without one,
// the ellipse (5 parameters). `residual_px` receives each point's distance from it, pixels. False
// when no outline fits. The cone cannot bend to absorb an arc of edges off the rim (a shadow's
// border): an ellipse stretches towards it (bench seed 14: 23.1 x 20.7 px for a 21.0 x 20.8 rim).
bool FitOutline(const std::vector<Eigen::Vector2d>& points, const Camera* camera,
                const SphereRefineOptions& refine, Ellipse* outline,
                std::vector<double>* residual_px) {
  residual_px->clear();
  if (!camera || camera->projection != Projection::kPerspective) {
    const std::optional<Ellipse> fit = FitEllipseDirect(points);
    if (!fit) return false;
    *outline = *fit;
    for (const auto& p : points) residual_px->push_back(EllipseSampsonDistance(*fit, p));
    return true;
  }
  constexpr double kNominalRadiusM = 0.025;  // the cone is the same for any radius
  const std::optional<SphereState> start = InitialSphere(*camera, points, kNominalRadiusM, nullptr);
  if (!start) return false;
  SphereRefineOptions alone = refine;
  alone.plane_mode = PlaneMode::kNone;
  alone.compute_covariance = false;
  std::vector<SphereState> sphere = {*start};
  Plane unused;
  if (!RefineSpheres(*camera, {points}, alone, &sphere, &unused).usable()) return false;
  constexpr int kOutlinePoints = 90;
  const std::optional<Ellipse> fit = FitEllipseDirect(
      SphereSilhouettePoints(*camera, sphere[0].center_in_cam, sphere[0].radius, kOutlinePoints));
  if (!fit) return false;
  *outline = *fit;
  for (double r : SilhouetteResiduals(*camera, sphere[0], points)) {
    residual_px->push_back(std::abs(r));
  }
  return true;
}

// The points within `cut_px` of their outline (FitOutline), the outline re-fitted to them; empty
// when a fit fails. `outline` becomes the last fit.
std::vector<Eigen::Vector2d> CutAndRefit(std::vector<Eigen::Vector2d> points, double cut_px,
                                         const Camera* camera, const SphereRefineOptions& refine,
                                         Ellipse* outline) {
  std::vector<double> residual;
  if (!FitOutline(points, camera, refine, outline, &residual)) return {};
  std::vector<Eigen::Vector2d> kept;
  for (size_t i = 0; i < points.size(); ++i) {
    if (residual[i] <= cut_px) kept.push_back(points[i]);
  }
  if (!FitOutline(kept, camera, refine, outline, &residual)) return {};
  return kept;
}

// The points of an outline fit with outliers cut twice: at options.outlier_sampson_px, then at
// limb_outlier_sigmas robust standard deviations (MAD) of the residuals, never below
// limb_outlier_min_px; `outline` becomes the final fit (unchanged when a fit fails).
std::vector<Eigen::Vector2d> RobustOutlinePoints(std::vector<Eigen::Vector2d> points,
                                                 const SphereCalibrationOptions& options,
                                                 const Camera* camera, Ellipse* outline) {
  double cut = options.outlier_sampson_px;
  for (int round = 0; round < 3; ++round) {
    std::vector<double> residual;
    if (!FitOutline(points, camera, options.refine, outline, &residual)) return {};
    if (round > 0) {
      std::vector<double> sorted = residual;
      std::nth_element(sorted.begin(), sorted.begin() + sorted.size() / 2, sorted.end());
      cut = std::max(options.limb_outlier_min_px,
                     options.limb_outlier_sigmas * 1.4826 * sorted[sorted.size() / 2]);
    }
    std::vector<Eigen::Vector2d> kept;
    for (size_t i = 0; i < points.size(); ++i) {
      if (residual[i] <= cut) kept.push_back(points[i]);
    }
    if (kept.size() == points.size() && round > 0) break;
    points = std::move(kept);
  }
  std::vector<double> residual;
  FitOutline(points, camera, options.refine, outline, &residual);
  return points;
}

// A mirror's rim points around its visible outline `guess` (FindMirrorRim), the outliers of the
// ellipse through them dropped; updates `guess` to the ellipse of the rim.
std::vector<Eigen::Vector2d> MirrorRimEdges(const std::vector<cv::Mat>& frames,
                                            const SphereCalibrationOptions& options,
                                            Ellipse* guess) {
  MirrorRimOptions rim = options.rim;
  rim.rays = options.edge.rays;
  std::vector<Eigen::Vector2d> points;
  for (const MirrorRimPoint& p : FindMirrorRim(frames, *guess, rim).points) {
    points.push_back(p.point_px);
  }
  const std::optional<Ellipse> fit = FitEllipseDirect(points);
  if (!fit) return {};
  std::vector<Eigen::Vector2d> kept;
  for (const auto& p : points) {
    if (EllipseSampsonDistance(*fit, p) <= options.outlier_sampson_px) kept.push_back(p);
  }
  const std::optional<Ellipse> refit = FitEllipseDirect(kept);
  if (!refit) return {};
  *guess = *refit;
  return kept;
}

}  // namespace

std::vector<Eigen::Vector2d> CollectSphereEdges(const std::vector<cv::Mat>& frames,
                                                const SphereCalibrationOptions& options,
                                                Ellipse* guess, SphereKind kind,
                                                const Camera* camera,
                                                const std::vector<cv::Mat>* clipped,
                                                int* clipped_beyond_points) {
  EdgeOptions edge = options.edge;
  if (kind == SphereKind::kMirror) {
    edge.search_px = std::max(edge.search_px, options.mirror_search_rel * guess->semi_major_px);
  }
  std::vector<Eigen::Vector2d> points;
  for (int round = 0; round < options.outline_iterations; ++round) {
    const std::vector<EdgeCandidate> candidates =
        FindEdgeCandidates(frames, *guess, edge, options.candidate_relative_peak,
                           kind == SphereKind::kMirror ? 1e9 : options.candidate_max_width_px);
    if (round == 0) {
      RobustOutlineOptions robust = options.robust;
      if (kind == SphereKind::kMirror) robust.prefer_outer_support = options.mirror_outer_support;
      const std::optional<RobustOutlineResult> r = RobustOutline(candidates, *guess, robust);
      if (!r) return {};
      points = r->points_px;
    } else {
      // On each line the candidate nearest to the current outline.
      points.clear();
      for (size_t i = 0; i < candidates.size();) {
        size_t best = i, j = i;
        for (; j < candidates.size() && candidates[j].line == candidates[i].line; ++j) {
          if (std::abs(candidates[j].offset_px) < std::abs(candidates[best].offset_px)) best = j;
        }
        if (std::abs(candidates[best].offset_px) <= options.outlier_sampson_px) {
          points.push_back(candidates[best].point_px);
        }
        i = j;
      }
    }
    points =
        CutAndRefit(std::move(points), options.outlier_sampson_px, camera, options.refine, guess);
    if (points.empty()) return {};
    edge.search_px = std::min(edge.search_px, options.final_search_px);
    edge.step_px = std::min(edge.step_px, edge.search_px);
  }
  if (kind == SphereKind::kMirror && options.mirror_rim)
    return MirrorRimEdges(frames, options, guess);
  if (options.limb_model && kind != SphereKind::kMirror) {
    points.clear();
    for (const LimbEdgePoint& p : FindLimbEdges(frames, *guess, options.limb, clipped)) {
      points.push_back(p.point_px);
      if (clipped_beyond_points) *clipped_beyond_points += p.clipped_beyond;
    }
    points = RobustOutlinePoints(std::move(points), options, camera, guess);
  }
  return points;
}

namespace {

std::string Name(size_t i) { return "sphere " + std::to_string(i + 1); }

// The axis-aligned half-extent of an ellipse.
Eigen::Vector2d HalfExtent(const Ellipse& e) {
  const double c = std::cos(e.angle_rad), s = std::sin(e.angle_rad);
  const double a = e.semi_major_px, b = e.semi_minor_px;
  return {std::hypot(a * c, b * s), std::hypot(a * s, b * c)};
}

Status CheckLayout(const Camera& camera, const std::vector<SphereGuess>& guesses,
                   const SphereCalibrationOptions& options) {
  const double margin = options.edge.search_px + 1;
  for (size_t i = 0; i < guesses.size(); ++i) {
    const Ellipse& e = guesses[i].outline_px;
    const Eigen::Vector2d h = HalfExtent(e);
    if (e.center_px.x() - h.x() < margin || e.center_px.y() - h.y() < margin ||
        e.center_px.x() + h.x() > camera.width_px - 1 - margin ||
        e.center_px.y() + h.y() > camera.height_px - 1 - margin) {
      return Status::InvalidInput(Name(i) +
                                  " is cut by the image border; move it fully into the frame");
    }
    for (size_t j = 0; j < i; ++j) {
      const Ellipse& f = guesses[j].outline_px;
      // Conservative: the gap between the bounding circles of the two outlines.
      const double gap = (e.center_px - f.center_px).norm() - e.semi_major_px - f.semi_major_px;
      if (gap < options.min_gap_px) {
        return Status::InvalidInput(Name(j) + " and " + Name(i) +
                                    " touch or overlap in the image; move them apart");
      }
    }
  }
  return Status::Ok();
}

// Orthographic cameras see circles: centre (x, y) in metres (or pixel units), z = 0.
RigSphere OrthographicSphere(const Camera& camera, const Ellipse& e, const SphereGuess& g) {
  RigSphere s;
  s.kind = g.kind;
  s.ellipse = e;
  s.center_in_cam = Eigen::Vector3d((e.center_px.x() - camera.cx_px) / camera.fx_px,
                                    (e.center_px.y() - camera.cy_px) / camera.fy_px, 0);
  s.radius = g.radius.value_or(0.5 * (e.semi_major_px + e.semi_minor_px) / camera.fx_px);
  s.radius_known = g.radius.has_value();
  return s;
}

// The mirrors' outlines from their reflection of the table on `plane`: for each mirror that
// fits, its edge points become its fitted silhouette (as many points as it had). Returns true if
// any mirror changed; a mirror that cannot be fitted keeps its edges, with a note saying why.
bool OutlineMirrorsByReflection(
    const Camera& camera, const std::vector<cv::Mat>& frames, const std::vector<cv::Mat>* clipped,
    const std::vector<SphereGuess>& guesses, const SphereCalibrationOptions& options,
    const std::optional<TableHinge>& hinge, Plane* plane, const std::vector<SphereState>& states,
    std::vector<std::vector<Eigen::Vector2d>>* edges, SphereCalibration* out) {
  bool changed = false;
  for (size_t i = 0; i < guesses.size(); ++i) {
    if (guesses[i].kind != SphereKind::kMirror) continue;
    std::vector<OccludingSphere> others;
    for (size_t j = 0; j < states.size(); ++j) {
      if (j != i) others.push_back({states[j].center_in_cam, states[j].radius});
    }
    MirrorReflectionOptions reflection = options.reflection;
    reflection.rest_on_table = options.mirror_rests_on_known_table && !hinge &&
                               states[i].on_plane && states[i].radius_known;
    std::string why;
    const auto fit =
        FitMirrorByReflection(camera, frames, states[i].center_in_cam, states[i].radius, *plane,
                              others, reflection, &why, hinge, clipped);
    if (!fit) {
      out->notes.push_back(Name(i) + " (mirror): outline from its silhouette only; the " +
                           "reflection fit did not apply: " + why);
      if (hinge) {  // the plane leans on the faint silhouette
        out->notes.push_back("the table plane leans on " + Name(i) +
                             "'s faint silhouette and may be degrees off: put a board on the "
                             "table (--keep-table), or give the mirror's outline");
      }
      continue;
    }
    if (!fit->disturbed_frames.empty()) {
      std::string list;
      for (int f : fit->disturbed_frames)
        list += (list.empty() ? "" : ", ") + std::to_string(f + 1);
      out->notes.push_back(Name(i) + " (mirror): image" +
                           (fit->disturbed_frames.size() > 1 ? "s " : " ") + list + " of " +
                           std::to_string(frames.size()) +
                           " left out of its reflection fit: something in front of it or of the "
                           "table it reflects (a hand?)");
    }
    (*edges)[i] = SphereSilhouettePoints(camera, fit->center_in_cam, states[i].radius,
                                         static_cast<int>((*edges)[i].size()));
    out->reflection[i] = fit;
    if (hinge) *plane = fit->table;  // the table turned with the mirror resting on it
    changed = true;
  }
  return changed;
}

// When the plane leans on a mirror (two other spheres of known radius rest on it), the line
// through where they touch it: the mirror's reflection fit may turn the table about it.
std::optional<TableHinge> Hinge(const std::vector<SphereGuess>& guesses,
                                const std::vector<SphereState>& states, const Plane& plane) {
  std::vector<Eigen::Vector3d> feet;
  for (size_t i = 0; i < guesses.size(); ++i) {
    if (!guesses[i].radius || !guesses[i].on_plane || guesses[i].kind == SphereKind::kMirror)
      continue;
    const Eigen::Vector3d& c = states[i].center_in_cam;
    feet.push_back(c - (plane.normal_in_cam.dot(c) + plane.distance) * plane.normal_in_cam);
  }
  if (feet.size() != 2) return std::nullopt;
  TableHinge h;
  h.a_in_cam = feet[0];
  h.b_in_cam = feet[1];
  return h;
}

// Adds to a sphere's centre covariance the reflection fit's lateral deviation (and, when the
// plane does not fix its depth, the depth deviation).
void AddReflectionCovariance(const Camera& camera, const MirrorReflectionFit& fit, double radius,
                             bool depth_free, Eigen::Matrix3d* cov) {
  const Eigen::Vector3d c = fit.center_in_cam;
  const double d = c.norm();
  const Eigen::Vector3d u = c / d;
  const Eigen::Vector3d e1 = (Eigen::Vector3d::UnitX() - u.x() * u).normalized();
  const Eigen::Vector3d e2 = u.cross(e1);
  const double lateral_m_per_px = d / camera.fx_px;
  *cov += std::pow(fit.std_px.x() * lateral_m_per_px, 2) * e1 * e1.transpose() +
          std::pow(fit.std_px.y() * lateral_m_per_px, 2) * e2 * e2.transpose();
  if (depth_free) {
    *cov += std::pow(fit.std_px.z() * d * d / (camera.fx_px * radius), 2) * u * u.transpose();
  }
}

}  // namespace

namespace {

// The inputs' rules: options, at least one guess and frame, clip masks of the frames' size, frames
// of the camera's size, guesses laid out inside the image.
Status CheckSphereInputs(const Camera& camera, const std::vector<cv::Mat>& frames,
                         const std::vector<SphereGuess>& guesses,
                         const SphereCalibrationOptions& options,
                         const std::vector<cv::Mat>* clipped) {
  std::string why;
  if (!options.Check(&why)) return Status::InvalidInput(why);
  if (guesses.empty())
    return Status::InvalidInput("no sphere to calibrate; give a mask or positions");
  if (frames.empty()) return Status::InvalidInput("no frames given for the sphere calibration");
  if (clipped) {
    bool fits = clipped->size() == frames.size();
    for (size_t i = 0; fits && i < frames.size(); ++i) {
      fits = (*clipped)[i].type() == CV_8UC1 && (*clipped)[i].size() == frames[i].size();
    }
    if (!fits) {
      return Status::InvalidInput(
          "the sphere calibration needs one 8-bit clip mask of each frame's size per frame");
    }
  }
  for (const cv::Mat& f : frames) {
    if (f.cols != camera.width_px || f.rows != camera.height_px) {
      return Status::InvalidInput("frame is " + std::to_string(f.cols) + "x" +
                                  std::to_string(f.rows) + " but the camera is " +
                                  std::to_string(camera.width_px) + "x" +
                                  std::to_string(camera.height_px) +
                                  "; use frames of the calibrated camera or recalibrate it");
    }
  }
  return CheckLayout(camera, guesses, options);
}

// The edge points and outline of every sphere, with a note where many rim points are seen only in
// frames that clip just beyond the rim.
struct SphereOutlines {
  std::vector<std::vector<Eigen::Vector2d>> edges;  // per sphere, pixels
  std::vector<Ellipse> outlines;                    // per sphere, pixels
  int min_edge_points = 0;                          // fewer: the sphere is refused
};
Status CollectOutlines(const Camera& camera, const std::vector<cv::Mat>& frames,
                       const std::vector<SphereGuess>& guesses,
                       const SphereCalibrationOptions& options, const std::vector<cv::Mat>* clipped,
                       SphereOutlines* o, std::vector<std::string>* notes) {
  o->min_edge_points = static_cast<int>(std::ceil(options.min_edge_fraction * options.edge.rays));
  for (size_t i = 0; i < guesses.size(); ++i) {
    Ellipse e = guesses[i].outline_px;
    int clipped_beyond = 0;  // limb points seen only in frames that clip beyond the rim
    o->edges.push_back(CollectSphereEdges(frames, options, &e, guesses[i].kind,
                                          options.cone_outline ? &camera : nullptr, clipped,
                                          &clipped_beyond));
    const std::vector<Eigen::Vector2d>& edges = o->edges.back();
    if (static_cast<int>(edges.size()) < o->min_edge_points) {
      const Ellipse& g = guesses[i].outline_px;
      return Status::InvalidInput(
          Name(i) + " (at pixel " + std::to_string(int(std::lround(g.center_px.x()))) + ", " +
          std::to_string(int(std::lround(g.center_px.y()))) + ", radius " +
          std::to_string(int(std::lround(g.semi_major_px))) +
          " px): silhouette edge found on only " + std::to_string(edges.size()) + " of " +
          std::to_string(options.edge.rays) +
          " search lines; if it is no sphere, give a mask or --guess without it, else improve its "
          "contrast against the table");
    }
    o->outlines.push_back(e);
    const int seen_clipped = std::min<int>(clipped_beyond, edges.size());
    if (seen_clipped > options.clipped_note_fraction * edges.size()) {
      notes->push_back(Name(i) + ": " + std::to_string(seen_clipped) + " of " +
                       std::to_string(edges.size()) +
                       " rim points are seen only in frames whose table clips in a colour "
                       "channel just beyond the rim (such points read slightly inside it); "
                       "shorten the exposure, or add frames with the light farther away");
    }
  }
  return Status::Ok();
}

// The spheres and the plane before refinement: each sphere from its outline (of known radius, or
// resting on the plane), the plane given or fitted to >= 3 resting spheres of known radius.
struct InitialRig {
  std::vector<SphereState> states;     // per sphere
  std::optional<Plane> plane;          // the table, when known or fitted
  SphereRefineOptions refine;          // with the plane mode these allow
  bool plane_without_mirrors = false;  // the plane does not lean on a mirror's eroded outline
};
Status InitialSpheres(const Camera& camera, const std::vector<SphereGuess>& guesses,
                      const SphereCalibrationOptions& options,
                      const std::optional<Plane>& known_plane, const SphereOutlines& o,
                      InitialRig* rig) {
  rig->states.assign(guesses.size(), SphereState());
  std::vector<Eigen::Vector3d> known_centres;
  std::vector<double> known_radii;
  for (size_t i = 0; i < guesses.size(); ++i) {
    if (!guesses[i].radius) continue;
    const auto s = InitialSphere(camera, o.edges[i], guesses[i].radius, nullptr);
    if (!s) return Status::InvalidInput(Name(i) + ": the outline is not the image of a sphere");
    rig->states[i] = *s;
    rig->states[i].on_plane = guesses[i].on_plane;
    if (guesses[i].on_plane && guesses[i].kind != SphereKind::kMirror) {
      known_centres.push_back(s->center_in_cam);
      known_radii.push_back(s->radius);
    }
  }
  // A mirror's outline is eroded (see ErodedSilhouetteResidual): with the plane known, or fixed
  // by >= 3 other resting spheres of known radius, its depth comes from the plane instead.
  rig->plane_without_mirrors = known_plane || known_centres.size() >= 3;
  for (size_t i = 0; i < guesses.size(); ++i) {
    if (!guesses[i].radius || !guesses[i].on_plane) continue;
    if (guesses[i].kind != SphereKind::kMirror) continue;
    rig->states[i].erosion_free = rig->plane_without_mirrors && options.solve_mirror_erosion;
    if (!rig->plane_without_mirrors) {  // the plane needs the mirror too
      known_centres.push_back(rig->states[i].center_in_cam);
      known_radii.push_back(rig->states[i].radius);
    }
  }
  rig->plane = known_plane;
  rig->refine = options.refine;
  rig->refine.plane_mode = known_plane ? PlaneMode::kFixed : PlaneMode::kNone;
  if (!known_plane && known_centres.size() >= 3) {
    rig->plane = FitPlaneToSpheres(known_centres, known_radii);
    if (rig->plane) rig->refine.plane_mode = PlaneMode::kEstimate;
  }
  for (size_t i = 0; i < guesses.size(); ++i) {
    if (guesses[i].radius) continue;
    if (!rig->plane || !guesses[i].on_plane) {
      return Status::InvalidInput(Name(i) +
                                  " has no radius and no table plane to infer it from; give its "
                                  "radius, 3 spheres of known radius, or a board on the table");
    }
    const auto s = InitialSphere(camera, o.edges[i], std::nullopt, &*rig->plane);
    if (!s) return Status::InvalidInput(Name(i) + ": the outline does not meet the table plane");
    rig->states[i] = *s;
  }
  return Status::Ok();
}

// Refines spheres and plane, leaving out arcs that disagree with the rest of their outline; then,
// with the plane, a mirror's outline from its reflection of the table and all again. Once: where
// the plane leans on the mirror a second round gave worse planes on the bench (seeds 1-7:
// 0.011-0.107 deg, one round 0.011-0.092).
Status RefineRig(const Camera& camera, const std::vector<cv::Mat>& frames,
                 const std::vector<SphereGuess>& guesses, const SphereCalibrationOptions& options,
                 const std::vector<cv::Mat>* clipped, SphereOutlines* o, InitialRig* rig,
                 Plane* plane_state, SphereCalibration* out) {
  std::vector<Eigen::Vector2d> centers_px;
  std::vector<bool> trim;
  for (size_t i = 0; i < guesses.size(); ++i) {
    centers_px.push_back(o->outlines[i].center_px);
    trim.push_back(guesses[i].kind != SphereKind::kMirror);  // a mirror's edges are replaced
  }
  const std::vector<int> min_points(guesses.size(), o->min_edge_points);
  std::vector<int> dropped;
  out->summary = RefineWithoutDisagreeingArcs(camera, centers_px, trim, min_points, rig->refine,
                                              options.arc_trim, &o->edges, &rig->states,
                                              plane_state, &dropped);
  if (!out->summary.usable()) {
    return Status::Internal("sphere refinement did not converge: " + out->summary.message);
  }
  for (size_t i = 0; i < guesses.size(); ++i) {
    if (dropped[i] == 0) continue;
    out->notes.push_back(Name(i) + ": " + std::to_string(dropped[i]) + " of " +
                         std::to_string(dropped[i] + o->edges[i].size()) +
                         " edge points left out, an arc that disagreed with the rest of its "
                         "outline (a shadow or reflection as dark as its rim)");
  }
  if (!options.mirror_reflection || rig->refine.plane_mode == PlaneMode::kNone) return Status::Ok();
  const std::optional<TableHinge> hinge = rig->plane_without_mirrors || !options.mirror_hinge
                                              ? std::nullopt
                                              : Hinge(guesses, rig->states, *plane_state);
  if (!OutlineMirrorsByReflection(camera, frames, clipped, guesses, options, hinge, plane_state,
                                  rig->states, &o->edges, out))
    return Status::Ok();
  out->summary = RefineSpheres(camera, o->edges, rig->refine, &rig->states, plane_state);
  if (!out->summary.usable()) {
    return Status::Internal("sphere refinement did not converge: " + out->summary.message);
  }
  return Status::Ok();
}

// The rig's record of sphere i: its state, covariance (with the reflection's), exact image ellipse
// and outline fit, with a note when that fit is poor.
RigSphere RigSphereOf(const Camera& camera, size_t i, const SphereGuess& guess,
                      const SphereState& state, const std::vector<Eigen::Vector2d>& edges,
                      const Ellipse& outline, bool depth_fixed,
                      const SphereCalibrationOptions& options, SphereCalibration* out) {
  RigSphere s;
  s.kind = guess.kind;
  s.center_in_cam = state.center_in_cam;
  s.radius = state.radius;
  s.radius_known = state.radius_known;
  s.center_cov = state.center_cov;
  if (out->reflection[i])
    AddReflectionCovariance(camera, *out->reflection[i], s.radius, !depth_fixed, &s.center_cov);
  s.radius_std = state.radius_std;
  s.ellipse = SphereImageEllipse(camera.K(), s.center_in_cam, s.radius).value_or(outline);
  double sum2 = 0;
  for (double r : SilhouetteResiduals(camera, state, edges)) sum2 += r * r;
  s.fit_rms_px = std::sqrt(sum2 / edges.size());
  if (s.fit_rms_px > options.poor_fit_rms_px) {
    const bool mirror = s.kind == SphereKind::kMirror;
    out->notes.push_back(
        Name(i) + ": its outline fits poorly (rms " + FormatFixed(s.fit_rms_px, 2) +
        " px), so its position is unsure: " +
        (mirror ? "a mirror's silhouette is faint; put a board on the table (--keep-table) so "
                  "its outline comes from its reflection of the table, or give a mask"
                : "the light never showed its rim against the table all around; add frames "
                  "lit from the front and the sides, or give a mask"));
  }
  return s;
}

// The table of the refined plane, with a note when the spheres alone leave it unsure.
RigTable TableOf(const Plane& plane, const std::vector<SphereState>& states, bool from_board,
                 const SphereCalibrationOptions& options, SphereCalibration* out) {
  RigTable t;
  t.plane = plane;
  Eigen::Vector3d hint = Eigen::Vector3d::Zero();
  for (const SphereState& s : states) hint += s.center_in_cam;
  t.cam_from_table = CamFromTable(plane, hint / states.size());
  t.normal_std_deg = out->summary.plane_normal_std_rad * 180 / M_PI;
  t.distance_std = out->summary.plane_distance_std;
  t.source = from_board ? "board" : "spheres";
  if (!from_board && t.normal_std_deg > options.unsure_plane_deg) {
    out->notes.push_back(
        "the table plane from the spheres is known to +-" + FormatFixed(t.normal_std_deg, 2) +
        " deg (it rests on the spheres' depths from their outlines, each good to a fraction of a "
        "millimetre); for " +
        FormatFixed(options.unsure_plane_deg, 2) +
        " deg or better, lay a board on the table (pif calibrate camera --table-board, then "
        "--keep-table)");
  }
  return t;
}

}  // namespace

Status CalibrateSpheres(const Camera& camera, const std::vector<cv::Mat>& frames,
                        const std::vector<SphereGuess>& guesses,
                        const SphereCalibrationOptions& options,
                        const std::optional<Plane>& known_plane, SphereCalibration* out,
                        const std::vector<cv::Mat>* clipped) {
  if (Status st = CheckSphereInputs(camera, frames, guesses, options, clipped); !st.ok()) return st;
  *out = SphereCalibration();
  out->reflection.assign(guesses.size(), std::nullopt);
  SphereOutlines o;
  if (Status st = CollectOutlines(camera, frames, guesses, options, clipped, &o, &out->notes);
      !st.ok())
    return st;
  if (camera.projection == Projection::kOrthographic) {
    for (size_t i = 0; i < guesses.size(); ++i)
      out->spheres.push_back(OrthographicSphere(camera, o.outlines[i], guesses[i]));
    out->summary.converged = true;
    return Status::Ok();
  }
  InitialRig rig;
  if (Status st = InitialSpheres(camera, guesses, options, known_plane, o, &rig); !st.ok())
    return st;
  Plane plane_state = rig.plane.value_or(Plane());
  if (Status st = RefineRig(camera, frames, guesses, options, clipped, &o, &rig, &plane_state, out);
      !st.ok())
    return st;
  const bool with_plane = rig.refine.plane_mode != PlaneMode::kNone;
  for (size_t i = 0; i < rig.states.size(); ++i) {
    out->spheres.push_back(RigSphereOf(camera, i, guesses[i], rig.states[i], o.edges[i],
                                       o.outlines[i], with_plane && rig.states[i].on_plane, options,
                                       out));
  }
  if (with_plane)
    out->table = TableOf(plane_state, rig.states, known_plane.has_value(), options, out);
  return Status::Ok();
}

}  // namespace pif
