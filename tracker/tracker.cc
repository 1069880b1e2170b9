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

constexpr float kReferenceStep = 0.01f;  // running-median step of the occlusion reference
constexpr double kBrighterFactor = 1.1;  // a pixel this much above the window's peak: search all
constexpr double kStaticPx = 0.75;       // a blob this close to an earlier one is at its spot
constexpr int kStaticHits = 6;           // seen at one spot in this many searches: static
constexpr int64_t kStaticForget = 90;    // frames after which an unseen spot is forgotten
constexpr double kDarkFraction = 0.25;   // a disc whose brightest pixel stays below this fraction
                                         // of the needed contrast is dark (not merely unlit)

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

}  // namespace pif
