#include "tracker/tracker.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "pif/util/angle.h"
#include "tracker/highlight_cap.h"
#include "tracker/room_mask.h"
#include "tracker/triangulate.h"

namespace pif {
namespace {

// A disc's detection as the sphere's status before selection: a found highlight stays
// kNoHighlight until Select uses it (kOk) or refutes it (kSpurious).
SphereStatus SphereStatusOf(HighlightStatus h) {
  switch (h) {
    case HighlightStatus::kFound:
    case HighlightStatus::kNoHighlight:
      return SphereStatus::kNoHighlight;
    case HighlightStatus::kBlobTooLarge:
      return SphereStatus::kBlobTooLarge;
    case HighlightStatus::kOutOfImage:
      return SphereStatus::kOutOfImage;
    case HighlightStatus::kSaturated:
      return SphereStatus::kSaturated;
  }
  return SphereStatus::kNoHighlight;
}

constexpr double kDeg = M_PI / 180.0;
constexpr double kGatePx = 4.0;  // a candidate this close to a hypothesis' prediction agrees
constexpr float kReferenceStep = 0.01f;  // running-median step of the occlusion reference
constexpr double kBrighterFactor = 1.1;  // a pixel this much above the window's peak: search all
constexpr double kStrongFraction = 0.3;  // of a sphere's brightest contrast: a strong candidate
constexpr double kStaticPx = 0.75;       // a blob this close to an earlier one is at its spot
constexpr int kStaticHits = 6;           // seen at one spot in this many searches: static
constexpr int64_t kStaticForget = 90;    // frames after which an unseen spot is forgotten
constexpr double kTiePx = 1e-6;          // disagreements closer than this are equal (rounding)
constexpr double kDarkFraction = 0.25;   // a disc whose brightest pixel stays below this fraction
                                         // of the needed contrast is dark (not merely unlit)

// A hypothesis of the light for selecting candidates.
struct Hypothesis {
  Eigen::Vector3d light = Eigen::Vector3d::Zero();
  bool at_infinity = false;
};

}  // namespace

const char* SphereStatusName(SphereStatus s) {
  switch (s) {
    case SphereStatus::kOk:
      return "ok";
    case SphereStatus::kNoHighlight:
      return "no_highlight";
    case SphereStatus::kOccluded:
      return "occluded";
    case SphereStatus::kSpurious:
      return "spurious";
    case SphereStatus::kNearLimb:
      return "near_limb";
    case SphereStatus::kBlobTooLarge:
      return "blob_too_large";
    case SphereStatus::kOutOfImage:
      return "out_of_image";
    case SphereStatus::kSaturated:
      return "saturated";
    case SphereStatus::kDark:
      return "dark";
  }
  return "?";
}

const char* TrackModeName(TrackMode m) { return m == TrackMode::kStills ? "stills" : "sequence"; }

bool TrackerOptions::Check(std::string* why) const {
  if (!highlight.Check(why) || !solve.Check(why)) return false;
  if (!(black_level >= 0 && black_level < 1)) return *why = "black_level must be in [0, 1)", false;
  if (!(highlight_sigma_px > 0)) return *why = "highlight_sigma_px must be > 0", false;
  if (!(max_residual_px > 0)) return *why = "max_residual_px must be > 0", false;
  if (!(max_normal_deg > 0 && max_normal_deg <= 90))
    return *why = "max_normal_deg must be in (0, 90]", false;
  if (!(window_px >= 3)) return *why = "window_px must be >= 3", false;
  if (!(max_jump_deg > 0)) return *why = "max_jump_deg must be > 0", false;
  if (!(occlusion_fraction > 0 && occlusion_fraction <= 1))
    return *why = "occlusion_fraction must be in (0, 1]", false;
  if (!(occlusion_delta > 0)) return *why = "occlusion_delta must be > 0", false;
  if (!(blur_elongation >= 1)) return *why = "blur_elongation must be >= 1", false;
  if (!(max_dir_std_deg > 0)) return *why = "max_dir_std_deg must be > 0", false;
  if (!(max_rival_flux_ratio > 0)) return *why = "max_rival_flux_ratio must be > 0", false;
  if (!(room_level > 0)) return *why = "room_level must be > 0", false;
  if (room_grow_px < 0) return *why = "room_grow_px must be >= 0", false;
  return true;
}

Tracker::Tracker(TrackerSetup setup, TrackerOptions options)
    : setup_(std::move(setup)), options_(std::move(options)) {
  std::string why;
  if (!options_.Check(&why)) throw std::invalid_argument("TrackerOptions: " + why);
  const Camera& cam = setup_.camera;
  for (const TrackerSphere& ts : setup_.spheres) {
    const MirrorSphere& s = ts.sphere;
    std::vector<Eigen::Vector2d> rim;
    if (cam.projection == Projection::kOrthographic) {
      for (int k = 0; k < 72; ++k) {
        const double phi = 2 * M_PI * k / 72;
        rim.push_back(ProjectToPixel(
            cam, s.center_in_cam + s.radius * Eigen::Vector3d(std::cos(phi), std::sin(phi), 0)));
      }
    } else {
      const double dist = s.center_in_cam.norm();
      if (!(s.center_in_cam.z() > 0) || !(dist > s.radius))
        throw std::invalid_argument("Tracker: sphere " + ts.name +
                                    " is not in front of the camera");
      const Eigen::Vector3d c = s.center_in_cam / dist;
      const Eigen::Vector3d e1 = c.unitOrthogonal(), e2 = c.cross(e1);
      const double a = std::asin(s.radius / dist);
      for (int k = 0; k < 72; ++k) {
        const double phi = 2 * M_PI * k / 72;
        const Eigen::Vector3d u =
            std::cos(a) * c + std::sin(a) * (std::cos(phi) * e1 + std::sin(phi) * e2);
        if (u.z() <= 1e-6) throw std::invalid_argument("Tracker: sphere reaches behind the camera");
        rim.push_back(ProjectToPixel(cam, u));
      }
    }
    Disc d;
    for (const Eigen::Vector2d& p : rim) d.center += p;
    d.center /= static_cast<double>(rim.size());
    d.radius = 1e30;
    Eigen::Vector2d lo = rim[0], hi = rim[0];
    for (const Eigen::Vector2d& p : rim) {
      d.radius = std::min(d.radius, (p - d.center).norm());
      lo = lo.cwiseMin(p), hi = hi.cwiseMax(p);
    }
    d.x0 = std::max(0, static_cast<int>(std::floor(lo.x())) - 1);
    d.y0 = std::max(0, static_cast<int>(std::floor(lo.y())) - 1);
    d.x1 = std::min(cam.width_px - 1, static_cast<int>(std::ceil(hi.x())) + 1);
    d.y1 = std::min(cam.height_px - 1, static_cast<int>(std::ceil(hi.y())) + 1);
    discs_.push_back(d);
  }
}

void Tracker::MarkStatic(size_t i, bool whole_disc, int64_t index, HighlightDetection* det) {
  std::vector<Disc::Spot>& spots = discs_[i].spots;
  for (HighlightCandidate& c : det->candidates) {
    Disc::Spot* match = nullptr;
    for (Disc::Spot& sp : spots)
      if ((sp.px - c.center_px).norm() <= kStaticPx) match = &sp;
    if (whole_disc) {
      if (match && match->last != index) {
        match->px += (c.center_px - match->px) / (match->hits + 1.0);
        ++match->hits, match->last = index;
      } else if (!match) {
        spots.push_back({c.center_px, 1, index});
        match = &spots.back();
      }
    }
    c.is_static = match && match->hits >= kStaticHits;
  }
  if (whole_disc) {
    std::erase_if(spots, [&](const Disc::Spot& sp) { return index - sp.last > kStaticForget; });
  }
}

void Tracker::Reset() {
  history_.clear();
  last_index_ = -1;
  for (Disc& d : discs_) d.reference.clear(), d.spots.clear();
}

void Tracker::SetRoomImage(const float* grey, int width, int height) {
  if (width != setup_.camera.width_px || height != setup_.camera.height_px)
    throw std::invalid_argument("Tracker: the room image's size differs from the camera's");
  room_ = RoomReflectionMask(grey, width, height, options_.room_level, options_.room_grow_px);
  room_grey_.assign(grey, grey + static_cast<size_t>(width) * height);
}

ViewModel Tracker::view() const {
  const Camera& c = setup_.camera;
  return {c.projection == Projection::kOrthographic, c.fx_px, c.fy_px};
}

HighlightObservation Tracker::ObservationOf(int i, const Eigen::Vector2d& px,
                                            double room_edge_fraction) const {
  HighlightObservation o;
  o.sphere = setup_.spheres[i].sphere;
  o.image_xy = PixelToNormalized(setup_.camera, px);
  o.sigma_px = options_.highlight_sigma_px / std::max(0.1, 1.0 - room_edge_fraction);
  return o;
}

void Tracker::Predict(std::vector<std::optional<Eigen::Vector2d>>* predicted) const {
  predicted->assign(setup_.spheres.size(), std::nullopt);
  if (history_.empty()) return;
  // Constant velocity from the last two accepted estimates of the same model.
  const LightEstimate& a = history_.back();
  Eigen::Vector3d light = a.model == LightModel::kPoint ? a.position_in_cam : a.dir_in_cam;
  if (history_.size() == 2 && history_[0].model == a.model) {
    const Eigen::Vector3d prev =
        a.model == LightModel::kPoint ? history_[0].position_in_cam : history_[0].dir_in_cam;
    light = 2 * light - prev;
    if (a.model == LightModel::kDirectional) light.normalize();
  }
  for (size_t i = 0; i < setup_.spheres.size(); ++i) {
    const std::optional<Eigen::Vector2d> xy = PredictHighlight(
        setup_.spheres[i].sphere, view(), light, a.model == LightModel::kDirectional);
    if (!xy) continue;
    const Eigen::Vector3d p = view().orthographic ? Eigen::Vector3d(xy->x(), xy->y(), 0)
                                                  : Eigen::Vector3d(xy->x(), xy->y(), 1);
    (*predicted)[i] = ProjectToPixel(setup_.camera, p);
  }
}

FrameTrack Tracker::Track(const Frame& frame) {
  if (frame.width != setup_.camera.width_px || frame.height != setup_.camera.height_px) {
    throw std::invalid_argument("Tracker: the frame size differs from the calibrated camera's");
  }
  const float scale = 1.0f / static_cast<float>(frame.max_value());
  const float black = static_cast<float>(options_.black_level);
  const float gain = 1.0f / (1.0f - black);
  const size_t plane = frame.plane_size();
  const uint16_t* px = frame.pixels.data();
  const int channels = frame.channels;
  const int w = frame.width;
  auto get = [=](int x, int y) {
    const size_t i = static_cast<size_t>(y) * w + x;
    uint16_t m = px[i];
    for (int c = 1; c < channels; ++c) m = std::max(m, px[c * plane + i]);
    return (m * scale - black) * gain;
  };
  return TrackImpl(get, frame.width, frame.height, frame.index);
}

FrameTrack Tracker::Track(const float* grey, int width, int height, int64_t index) {
  if (width != setup_.camera.width_px || height != setup_.camera.height_px) {
    throw std::invalid_argument("Tracker: the image size differs from the calibrated camera's");
  }
  auto get = [=](int x, int y) { return grey[static_cast<size_t>(y) * width + x]; };
  return TrackImpl(get, width, height, index);
}

template <typename Getter>
bool Tracker::Occluded(const Getter& get, Disc* d) const {
  // Every second pixel of the inner disc against the running-median reference.
  const int step = 2;
  const double r2 = d->radius * d->radius * 0.9;
  const bool first = d->reference.empty();
  size_t k = 0;
  int changed = 0;
  for (int y = d->y0; y <= d->y1; y += step) {
    const double dy = y - d->center.y();
    for (int x = d->x0; x <= d->x1; x += step) {
      const double dx = x - d->center.x();
      if (dx * dx + dy * dy > r2) continue;
      const float v = get(x, y);
      if (first) {
        d->reference.push_back(v);
      } else {
        changed += std::abs(v - d->reference[k]) > options_.occlusion_delta;
        d->scratch[k] = v;
      }
      ++k;
    }
  }
  if (first) {
    d->scratch.resize(d->reference.size());
    return false;
  }
  if (changed > options_.occlusion_fraction * static_cast<double>(k)) return true;
  for (size_t i = 0; i < k; ++i)
    d->reference[i] += d->scratch[i] > d->reference[i] ? kReferenceStep : -kReferenceStep;
  return false;
}

template <typename Getter>
bool Tracker::BrighterOutside(const Getter& get, const Disc& d, int wx0, int wy0, int wx1, int wy1,
                              double peak) const {
  // Every second pixel of the inner disc outside the window (a highlight is wider than 2 px).
  const double r2 =
      d.radius * d.radius * options_.highlight.disc_margin * options_.highlight.disc_margin;
  const float above = static_cast<float>(std::min(peak * kBrighterFactor, 1.0 - 1e-6));
  for (int y = d.y0; y <= d.y1; y += 2) {
    const double dy = y - d.center.y();
    for (int x = d.x0; x <= d.x1; x += 2) {
      if (x >= wx0 && x <= wx1 && y >= wy0 && y <= wy1) continue;
      const double dx = x - d.center.x();
      if (!room_.empty() && room_[static_cast<size_t>(y) * setup_.camera.width_px + x]) continue;
      if (dx * dx + dy * dy <= r2 && get(x, y) > above) return true;
    }
  }
  return false;
}

template <typename Getter>
FrameTrack Tracker::TrackImpl(const Getter& get, int width, int height, int64_t index) {
  FrameTrack out;
  out.index = index;
  const size_t n = setup_.spheres.size();
  out.spheres.resize(n);
  const bool sequence = options_.mode == TrackMode::kSequence;
  std::vector<std::optional<Eigen::Vector2d>> predicted(n);
  if (sequence && options_.temporal && index == last_index_ + 1) Predict(&predicted);
  auto extract = [&](int x0, int y0, int x1, int y1) {
    GreyRoi roi;
    roi.x0 = x0, roi.y0 = y0, roi.width = x1 - x0 + 1, roi.height = y1 - y0 + 1;
    roi.v.resize(static_cast<size_t>(roi.width) * roi.height);
    for (int y = 0; y < roi.height; ++y)
      for (int x = 0; x < roi.width; ++x) roi.v[y * roi.width + x] = get(x0 + x, y0 + y);
    if (!room_.empty()) {
      // The room's own light comes off every pixel that did not clip (a clipped one's excess is
      // unknown); where the room itself clips, the mask.
      const float clip = static_cast<float>(options_.highlight.clip_level);
      roi.room.resize(roi.v.size());
      for (int y = 0; y < roi.height; ++y)
        for (int x = 0; x < roi.width; ++x) {
          const size_t i = static_cast<size_t>(y0 + y) * width + x0 + x;
          float& v = roi.v[y * roi.width + x];
          if (v < clip) v = std::max(0.0f, v - room_grey_[i]);
          roi.room[y * roi.width + x] = room_[i];
        }
    }
    return roi;
  };
  // Detects in `roi` of disc i; with the fit method, centres move to the cap fitted on the sphere.
  auto detect = [&](size_t i, const GreyRoi& roi) {
    HighlightDetection hd =
        DetectHighlight(roi, discs_[i].center, discs_[i].radius, options_.highlight);
    if (options_.fit_on_sphere && options_.highlight.method == HighlightMethod::kFit) {
      for (HighlightCandidate& c : hd.candidates) {
        if (c.contour_px.empty()) continue;
        const std::optional<HighlightCap> cap =
            FitHighlightCap(setup_.camera, setup_.spheres[i].sphere, c.contour_px);
        if (cap) c.center_px = cap->center_px, c.fitted = true;
      }
    }
    return hd;
  };
  std::vector<HighlightDetection> det(n);
  for (size_t i = 0; i < n; ++i) {
    Disc& d = discs_[i];
    SphereTrack& st = out.spheres[i];
    if (d.x1 - d.x0 < 2 || d.y1 - d.y0 < 2) {
      st.status = SphereStatus::kOutOfImage;
      continue;
    }
    if (sequence && Occluded(get, &d)) {
      st.status = SphereStatus::kOccluded;
      continue;
    }
    if (predicted[i]) {
      // Search the predicted window first.
      const Eigen::Vector2d& p = *predicted[i];
      const int wx0 = std::max(d.x0, static_cast<int>(p.x() - options_.window_px));
      const int wy0 = std::max(d.y0, static_cast<int>(p.y() - options_.window_px));
      const int wx1 = std::min(d.x1, static_cast<int>(p.x() + options_.window_px));
      const int wy1 = std::min(d.y1, static_cast<int>(p.y() + options_.window_px));
      if (wx1 - wx0 >= 4 && wy1 - wy0 >= 4) {
        det[i] = detect(i, extract(wx0, wy0, wx1, wy1));
        // A static reflection (a ceiling lamp) can sit in the window when the light moved fast:
        // the window's blob must be about as strong as the sphere's last accepted highlight.
        // A blob cut by the window's edge may be the rim of a highlight outside it.
        bool cut = false;
        for (const HighlightCandidate& c : det[i].candidates) cut |= c.touches_border;
        if (det[i].status == HighlightStatus::kFound && !cut &&
            det[i].candidates[0].contrast >= 0.5 * d.last_contrast &&
            !BrighterOutside(get, d, wx0, wy0, wx1, wy1, det[i].candidates[0].peak)) {
          st.windowed = true;
          MarkStatic(i, false, index, &det[i]);
          continue;
        }
      }
    }
    det[i] = detect(i, extract(d.x0, d.y0, d.x1, d.y1));
    if (sequence) MarkStatic(i, true, index, &det[i]);
    if (det[i].status != HighlightStatus::kFound) st.status = SphereStatusOf(det[i].status);
    if (det[i].status == HighlightStatus::kNoHighlight &&
        det[i].peak < kDarkFraction * options_.highlight.min_contrast)
      st.status = SphereStatus::kDark;
  }
  const FrameTrack before_select = out;
  const std::vector<HighlightDetection> det_before = det;
  Select(det, predicted, &out);
  // A windowed detection the solution did not use may be a weaker blob that sat in a wrong window
  // (the light moved faster than predicted): search those discs whole and select again.
  bool again = false;
  for (size_t i = 0; i < n; ++i) again |= out.spheres[i].windowed && !out.spheres[i].used;
  if (again) {
    FrameTrack retry = before_select;
    det = det_before;
    for (size_t i = 0; i < n; ++i) {
      if (!out.spheres[i].windowed || out.spheres[i].used) continue;
      const Disc& d = discs_[i];
      det[i] = detect(i, extract(d.x0, d.y0, d.x1, d.y1));
      MarkStatic(i, true, index, &det[i]);
      retry.spheres[i].windowed = false;
      retry.spheres[i].status = SphereStatusOf(det[i].status);
    }
    Select(det, predicted, &retry);
    out = std::move(retry);
  }
  if (!sequence) return out;  // stills carry nothing to the next image
  last_index_ = index;
  if (out.accepted) {
    for (size_t i = 0; i < n; ++i)
      if (out.spheres[i].used) discs_[i].last_contrast = out.spheres[i].contrast;
    history_.push_back(out.light);
    if (history_.size() > 2) history_.erase(history_.begin());
  }
  return out;
}

void Tracker::Select(std::vector<HighlightDetection>& det,
                     const std::vector<std::optional<Eigen::Vector2d>>& predicted,
                     FrameTrack* out) {
  const size_t n = det.size();
  const ViewModel vm = view();
  // Drop candidates whose normal is too close to the limb.
  for (size_t i = 0; i < n; ++i) {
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
  // Hypotheses: the prediction, then every pair of candidates on two spheres (point model), then
  // every single candidate (directional).
  std::vector<Hypothesis> hyps;
  if (!history_.empty()) {
    const LightEstimate& a = history_.back();
    hyps.push_back({a.model == LightModel::kPoint ? a.position_in_cam : a.dir_in_cam,
                    a.model == LightModel::kDirectional});
  }
  std::vector<std::vector<Ray3>> rays(n);
  for (size_t i = 0; i < n; ++i) {
    for (const HighlightCandidate& c : det[i].candidates) {
      const std::optional<MirrorReflection> r =
          ReflectObservation(ObservationOf(i, c.center_px), vm);
      rays[i].push_back({r->point_in_cam, r->light_dir_in_cam});
    }
  }
  // Score: spheres whose candidate agrees with the hypothesis' predicted highlight.
  auto score = [&](const Hypothesis& h, std::vector<int>* ch, double* err, double* contrast) {
    ch->assign(n, -1);
    int in = 0;
    *err = 0, *contrast = 0;
    for (size_t i = 0; i < n; ++i) {
      if (det[i].candidates.empty()) continue;
      const std::optional<Eigen::Vector2d> xy =
          PredictHighlight(setup_.spheres[i].sphere, vm, h.light, h.at_infinity);
      if (!xy) continue;
      const Eigen::Vector3d p = vm.orthographic ? Eigen::Vector3d(xy->x(), xy->y(), 0)
                                                : Eigen::Vector3d(xy->x(), xy->y(), 1);
      const Eigen::Vector2d pred = ProjectToPixel(setup_.camera, p);
      double best = h.at_infinity ? 4 * kGatePx : kGatePx;
      for (size_t k = 0; k < det[i].candidates.size(); ++k) {
        const double e = (det[i].candidates[k].center_px - pred).norm();
        if (e < best) best = e, (*ch)[i] = static_cast<int>(k);
      }
      if ((*ch)[i] >= 0) ++in, *err += best, *contrast += det[i].candidates[(*ch)[i]].contrast;
    }
    return in;
  };
  // Agreeing spheres whose chosen candidate is not much dimmer than that sphere's brightest (a
  // lamp's reflection, seen consistently on every sphere, is a tenth of the highlight).
  // Static candidates (room reflections) are never strong, and are left out of the comparison.
  std::vector<double> brightest(n, 0);
  for (size_t i = 0; i < n; ++i)
    for (const HighlightCandidate& c : det[i].candidates)
      if (!c.is_static) brightest[i] = std::max(brightest[i], c.contrast);
  auto strong = [&](const std::vector<int>& ch) {
    int k = 0;
    for (size_t i = 0; i < n; ++i)
      k += ch[i] >= 0 && !det[i].candidates[ch[i]].is_static &&
           det[i].candidates[ch[i]].contrast >= kStrongFraction * brightest[i];
    return k;
  };
  // The prediction alone when it explains every sphere that has a candidate ...; otherwise every
  // hypothesis competes (a wrong prediction must not lock the tracker onto reflections).
  int with_candidates = 0;
  for (size_t i = 0; i < n; ++i) with_candidates += !det[i].candidates.empty();
  bool search = hyps.empty();
  if (!search) {
    std::vector<int> ch;
    double err = 0, contrast = 0;
    // ... and is a point light (a directional prediction, from frames with one sphere, has a loose
    // gate and the parallax of the other spheres: a reflection near it could stand in).
    search = hyps[0].at_infinity || score(hyps[0], &ch, &err, &contrast) < with_candidates;
  }
  if (search) {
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
  // Chosen candidates within the search window of their predicted highlight (temporal support).
  auto near_prediction = [&](const std::vector<int>& ch) {
    int near = 0;
    for (size_t i = 0; i < n; ++i)
      near += ch[i] >= 0 && predicted[i] &&
              (det[i].candidates[ch[i]].center_px - *predicted[i]).norm() <= options_.window_px;
    return near;
  };
  int best_in = -1, best_near = -1, best_strong = -1;
  double best_err = 1e30, best_contrast = 0;
  for (const Hypothesis& h : hyps) {
    std::vector<int> ch;
    double err = 0, contrast = 0;
    const int in = score(h, &ch, &err, &contrast);
    // More strong agreeing spheres; then more agreeing spheres; then more of them where the last
    // frames predict; then the brighter set (a real highlight outshines reflections of the room);
    // then the smaller disagreement.
    const int near = near_prediction(ch), str = strong(ch);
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
  for (size_t i = 0; i < n; ++i) {
    if (!det[i].candidates.empty() && choice[i] < 0)
      out->spheres[i].status = SphereStatus::kSpurious;
  }
  // Solve, dropping the worst sphere while its residual says it disagrees.
  std::vector<int> used;
  for (size_t i = 0; i < n; ++i)
    if (choice[i] >= 0) used.push_back(static_cast<int>(i));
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
  for (size_t i = 0; i < n; ++i)
    out->spheres[i].candidates = static_cast<int>(det[i].candidates.size());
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
  // Accept or reject the frame.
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

}  // namespace pif
