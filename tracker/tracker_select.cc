// Tracker::Select and its steps: which candidate on each sphere is the light's highlight, the
// light solved from them, and whether the frame is accepted.
#include <algorithm>
#include <cmath>

#include "pif/util/angle.h"
#include "tracker/tracker.h"
#include "tracker/triangulate.h"

namespace pif {
namespace {

constexpr double kDeg = M_PI / 180.0;
constexpr double kGatePx = 4.0;  // a candidate this close to a hypothesis' prediction agrees
constexpr double kStrongFraction = 0.3;  // of a sphere's brightest contrast: a strong candidate
constexpr double kTiePx = 1e-6;          // disagreements closer than this are equal (rounding)

// A hypothesis of the light for selecting candidates.
struct Hypothesis {
  Eigen::Vector3d light = Eigen::Vector3d::Zero();
  bool at_infinity = false;
};

// How well a hypothesis explains the candidates: the spheres whose candidate agrees with its
// predicted highlight, how strong and how near the last frames' prediction they are.
class HypothesisScore {
 public:
  HypothesisScore(const std::vector<HighlightDetection>& det,
                  const std::vector<std::optional<Eigen::Vector2d>>& predicted,
                  const TrackerSetup& setup, const ViewModel& vm, double window_px)
      : det_(det), predicted_(predicted), setup_(setup), vm_(vm), window_px_(window_px) {
    // Static candidates (room reflections) are never strong, and are left out of the brightest.
    brightest_.assign(det.size(), 0);
    for (size_t i = 0; i < det.size(); ++i)
      for (const HighlightCandidate& c : det[i].candidates)
        if (!c.is_static) brightest_[i] = std::max(brightest_[i], c.contrast);
  }

  // The agreeing spheres: per sphere the chosen candidate (-1: none), the summed disagreement in
  // pixels and the summed contrast; returns their count.
  int Agreeing(const Hypothesis& h, std::vector<int>* ch, double* err, double* contrast) const {
    const size_t n = det_.size();
    ch->assign(n, -1);
    int in = 0;
    *err = 0, *contrast = 0;
    for (size_t i = 0; i < n; ++i) {
      if (det_[i].candidates.empty()) continue;
      const std::optional<Eigen::Vector2d> xy =
          PredictHighlight(setup_.spheres[i].sphere, vm_, h.light, h.at_infinity);
      if (!xy) continue;
      const Eigen::Vector3d p = vm_.orthographic ? Eigen::Vector3d(xy->x(), xy->y(), 0)
                                                 : Eigen::Vector3d(xy->x(), xy->y(), 1);
      const Eigen::Vector2d pred = ProjectToPixel(setup_.camera, p);
      double best = h.at_infinity ? 4 * kGatePx : kGatePx;
      for (size_t k = 0; k < det_[i].candidates.size(); ++k) {
        const double e = (det_[i].candidates[k].center_px - pred).norm();
        if (e < best) best = e, (*ch)[i] = static_cast<int>(k);
      }
      if ((*ch)[i] >= 0) ++in, *err += best, *contrast += det_[i].candidates[(*ch)[i]].contrast;
    }
    return in;
  }
  // Agreeing spheres whose chosen candidate is not much dimmer than that sphere's brightest (a
  // lamp's reflection, seen consistently on every sphere, is a tenth of the highlight).
  int Strong(const std::vector<int>& ch) const {
    int k = 0;
    for (size_t i = 0; i < det_.size(); ++i)
      k += ch[i] >= 0 && !det_[i].candidates[ch[i]].is_static &&
           det_[i].candidates[ch[i]].contrast >= kStrongFraction * brightest_[i];
    return k;
  }
  // Chosen candidates within the search window of their predicted highlight (temporal support).
  int NearPrediction(const std::vector<int>& ch) const {
    int near = 0;
    for (size_t i = 0; i < det_.size(); ++i)
      near += ch[i] >= 0 && predicted_[i] &&
              (det_[i].candidates[ch[i]].center_px - *predicted_[i]).norm() <= window_px_;
    return near;
  }

 private:
  const std::vector<HighlightDetection>& det_;
  const std::vector<std::optional<Eigen::Vector2d>>& predicted_;
  const TrackerSetup& setup_;
  const ViewModel& vm_;
  double window_px_;
  std::vector<double> brightest_;  // per sphere, of the non-static candidates
};

}  // namespace

void Tracker::DropNearLimb(std::vector<HighlightDetection>& det, const ViewModel& vm,
                           FrameTrack* out) const {
  for (size_t i = 0; i < det.size(); ++i) {
    if (det[i].status != HighlightStatus::kFound) continue;
    std::vector<HighlightCandidate> keep;
    for (const HighlightCandidate& c : det[i].candidates) {
      const std::optional<MirrorReflection> r =
          ReflectObservation(ObservationOf(i, c.center_px), vm);
      if (r && r->cos_incidence > std::cos(options_.max_normal_deg * kDeg)) keep.push_back(c);
    }
    det[i].candidates = keep;
    if (keep.empty()) out->spheres[i].status = SphereStatus::kNearLimb;
  }
}

std::vector<int> Tracker::ChooseCandidates(
    const std::vector<HighlightDetection>& det,
    const std::vector<std::optional<Eigen::Vector2d>>& predicted, const ViewModel& vm) const {
  const size_t n = det.size();
  const HypothesisScore score(det, predicted, setup_, vm, options_.window_px);
  // Hypotheses: the prediction, then every pair of candidates on two spheres (point model), then
  // every single candidate (directional).
  std::vector<Hypothesis> hyps;
  if (!history_.empty()) {
    const LightEstimate& a = history_.back();
    hyps.push_back({a.model == LightModel::kPoint ? a.position_in_cam : a.dir_in_cam,
                    a.model == LightModel::kDirectional});
  }
  // The prediction alone when it explains every sphere that has a candidate and is a point light
  // (a directional prediction, from frames with one sphere, has a loose gate and the parallax of
  // the other spheres: a reflection near it could stand in); otherwise every hypothesis competes
  // (a wrong prediction must not lock the tracker onto reflections).
  int with_candidates = 0;
  for (size_t i = 0; i < n; ++i) with_candidates += !det[i].candidates.empty();
  bool search = hyps.empty();
  if (!search) {
    std::vector<int> ch;
    double err = 0, contrast = 0;
    search = hyps[0].at_infinity || score.Agreeing(hyps[0], &ch, &err, &contrast) < with_candidates;
  }
  if (search) {
    std::vector<std::vector<Ray3>> rays(n);
    for (size_t i = 0; i < n; ++i) {
      for (const HighlightCandidate& c : det[i].candidates) {
        const std::optional<MirrorReflection> r =
            ReflectObservation(ObservationOf(i, c.center_px), vm);
        rays[i].push_back({r->point_in_cam, r->light_dir_in_cam});
      }
    }
    for (size_t i = 0; i < n; ++i)
      for (size_t j = i + 1; j < n; ++j)
        for (const Ray3& a : rays[i])
          for (const Ray3& b : rays[j]) {
            const RayIntersection x = IntersectRays({a, b}, {}, options_.solve.min_ray_eigen);
            if (x.ok && x.min_ray_t > 0 && x.rms_distance < 0.05 * x.min_ray_t)
              hyps.push_back({x.point, false});
          }
    for (size_t i = 0; i < n; ++i)
      for (const Ray3& a : rays[i]) hyps.push_back({a.dir, true});
  }
  std::vector<int> choice(n, -1);
  int best_in = -1, best_near = -1, best_strong = -1;
  double best_err = 1e30, best_contrast = 0;
  for (const Hypothesis& h : hyps) {
    std::vector<int> ch;
    double err = 0, contrast = 0;
    const int in = score.Agreeing(h, &ch, &err, &contrast);
    // More strong agreeing spheres; then more agreeing spheres; then more of them where the last
    // frames predict; then the brighter set (a real highlight outshines reflections of the room);
    // then the smaller disagreement.
    const int near = score.NearPrediction(ch), str = score.Strong(ch);
    const bool tie_in = str == best_strong && in == best_in;
    const bool better =
        str > best_strong || (str == best_strong && in > best_in) ||
        (tie_in &&
         (near > best_near ||
          (near == best_near && (contrast > 1.5 * best_contrast ||
                                 (contrast >= best_contrast / 1.5 && err < best_err - kTiePx)))));
    if (better)
      best_in = in, best_strong = str, best_near = near, best_err = err, best_contrast = contrast,
      choice = ch;
  }
  // Without any agreeing hypothesis (one sphere, first frame), take the brightest candidates.
  if (best_in <= 0) {
    for (size_t i = 0; i < n; ++i) choice[i] = det[i].candidates.empty() ? -1 : 0;
  }
  return choice;
}

std::vector<int> Tracker::RecordChoice(const std::vector<HighlightDetection>& det,
                                       const std::vector<int>& choice, const ViewModel& vm,
                                       FrameTrack* out) const {
  const size_t n = det.size();
  std::vector<int> used;
  for (size_t i = 0; i < n; ++i) {
    out->spheres[i].candidates = static_cast<int>(det[i].candidates.size());
    if (choice[i] >= 0) {
      used.push_back(static_cast<int>(i));
    } else if (!det[i].candidates.empty()) {
      out->spheres[i].status = SphereStatus::kSpurious;
    }
  }
  for (int i : used) {
    const HighlightCandidate& c = det[i].candidates[choice[i]];
    SphereTrack& st = out->spheres[i];
    st.highlight_px = c.center_px;
    st.snr = c.snr;
    st.elongation = c.elongation;
    st.contrast = c.contrast;
    st.blob_px = c.blob_px;
    st.clipped_px = c.clipped_px;
    st.from_core = c.from_core;
    st.room_edge_fraction = c.room_edge_fraction;
    st.rival_flux_ratio = 0;
    for (const HighlightCandidate& o : det[i].candidates)
      if (&o != &c && c.flux > 0)
        st.rival_flux_ratio = std::max(st.rival_flux_ratio, o.flux / c.flux);
    const std::optional<MirrorReflection> r = ReflectObservation(ObservationOf(i, c.center_px), vm);
    if (r) st.dir_in_cam = r->light_dir_in_cam;
  }
  return used;
}

std::vector<int> Tracker::SolveDroppingWorst(std::vector<int> used, const ViewModel& vm,
                                             FrameTrack* out) const {
  while (!used.empty()) {
    std::vector<HighlightObservation> obs;
    for (int i : used)
      obs.push_back(
          ObservationOf(i, out->spheres[i].highlight_px, out->spheres[i].room_edge_fraction));
    out->light = SolveLight(obs, vm, options_.solve);
    if (!out->light.ok) break;
    size_t worst = 0;
    for (size_t k = 0; k < used.size(); ++k)
      if (out->light.residual_px[k] > out->light.residual_px[worst]) worst = k;
    if (out->light.residual_px[worst] <= options_.max_residual_px || used.size() == 1) break;
    out->spheres[used[worst]].status = SphereStatus::kSpurious;
    used.erase(used.begin() + worst);
  }
  for (size_t k = 0; k < used.size() && out->light.ok; ++k) {
    SphereTrack& st = out->spheres[used[k]];
    st.status = SphereStatus::kOk;
    st.used = true;
    st.residual_px = out->light.residual_px[k];
    out->motion_blur |= st.elongation > options_.blur_elongation;
  }
  return used;
}

void Tracker::Judge(const std::vector<int>& used, FrameTrack* out) const {
  const size_t n = out->spheres.size();
  if (used.empty() || !out->light.ok) {
    bool all_occluded = n > 0;
    for (const SphereTrack& st : out->spheres) all_occluded &= st.status == SphereStatus::kOccluded;
    bool all_saturated = n > 0, all_dark = n > 0;
    for (const SphereTrack& st : out->spheres) {
      all_saturated &= st.status == SphereStatus::kSaturated;
      all_dark &= st.status == SphereStatus::kDark;
    }
    out->reason = all_occluded    ? "all spheres occluded"
                  : all_saturated ? "saturated on every sphere (shorten the exposure)"
                  : all_dark     ? "too dark: nothing above black on any sphere (open the exposure)"
                  : used.empty() ? "no highlight on any sphere"
                                 : out->light.note;
    return;
  }
  if (out->light.dir_std_deg > options_.max_dir_std_deg) {
    out->reason = "direction too uncertain";
    return;
  }
  if (used.size() == 1 && !history_.empty() &&
      AngleDeg(out->light.dir_in_cam, history_.back().dir_in_cam) > options_.max_jump_deg) {
    out->reason = "one sphere and a jump from the previous frames";
    return;
  }
  // A still seen by one sphere, with a second highlight about as strong as the chosen one: no
  // other sphere and no previous frame can tell which is the light (room lights on?).
  if (used.size() == 1 && options_.mode == TrackMode::kStills &&
      out->spheres[used[0]].rival_flux_ratio >= options_.max_rival_flux_ratio) {
    out->reason = "two highlights of similar strength on the only sphere (more than one light?)";
    return;
  }
  out->accepted = true;
}

void Tracker::Select(std::vector<HighlightDetection>& det,
                     const std::vector<std::optional<Eigen::Vector2d>>& predicted,
                     FrameTrack* out) {
  const ViewModel vm = view();
  DropNearLimb(det, vm, out);
  const std::vector<int> choice = ChooseCandidates(det, predicted, vm);
  const std::vector<int> used = SolveDroppingWorst(RecordChoice(det, choice, vm, out), vm, out);
  Judge(used, out);
}

}  // namespace pif
