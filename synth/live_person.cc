#include "synth/live_person.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "synth/sensor.h"

namespace pif {
namespace {

constexpr double kDeg = M_PI / 180;

// `dir` with its elevation over the table clamped to [lo, hi] degrees.
Eigen::Vector3d ClampElevation(const Eigen::Vector3d& dir, double lo_deg, double hi_deg) {
  const double el = std::asin(std::clamp(dir.z(), -1.0, 1.0));
  const double clamped = std::clamp(el, lo_deg * kDeg, hi_deg * kDeg);
  Eigen::Vector2d xy(dir.x(), dir.y());
  if (xy.norm() < 1e-9) xy = Eigen::Vector2d(1, 0);
  xy = xy.normalized() * std::cos(clamped);
  return Eigen::Vector3d(xy.x(), xy.y(), std::sin(clamped));
}

// `from` turned towards `to` by at most `step` radians along the great circle.
Eigen::Vector3d TurnTowards(const Eigen::Vector3d& from, const Eigen::Vector3d& to, double step) {
  const Eigen::Vector3d axis = from.cross(to);
  const double angle = std::atan2(axis.norm(), from.dot(to));
  if (angle <= step || axis.norm() < 1e-12) return to;
  return Eigen::AngleAxisd(step, axis.normalized()) * from;
}

}  // namespace

bool LivePersonOptions::Check(std::string* why) const {
  if (!(speed_deg_per_s >= 0)) return *why = "speed must be >= 0 deg/s", false;
  if (!(tremor_deg >= 0)) return *why = "tremor must be >= 0 deg", false;
  return true;
}

SyntheticLiveSource::SyntheticLiveSource(std::shared_ptr<const SyntheticCapture> capture,
                                         const LivePersonOptions& options, LightHint hint)
    : capture_(std::move(capture)),
      options_(options),
      hint_(std::move(hint)),
      rng_(MixSeed(capture_->seed(), 0x11E, 0x9E75)) {
  std::string why;
  if (!options.Check(&why)) throw std::invalid_argument(why);
  const HandheldLight& l = capture_->scene().light;
  const Eigen::Vector3d start = capture_->path().At(0).position_in_table - l.target_in_table;
  distance_m_ = start.norm();
  dir_ = start.normalized();
}

LightState SyntheticLiveSource::Step() {
  const int i = static_cast<int>(lights_.size());
  if (!options_.follow_hints) return capture_->path().At(capture_->path().FrameTime(i));
  const HandheldLight& l = capture_->scene().light;
  const double speed = options_.speed_deg_per_s > 0 ? options_.speed_deg_per_s : l.sweep_deg_per_s;
  const std::optional<Eigen::Vector3d> hint = hint_ ? hint_() : std::nullopt;
  if (hint && hint->norm() > 0) {
    const Eigen::Vector3d goal =
        ClampElevation(hint->normalized(), l.elevation_min_deg, l.elevation_max_deg);
    dir_ = TurnTowards(dir_, goal, speed * kDeg / l.fps);
  }
  // A hand trembles: a small random turn every frame.
  const Eigen::Vector3d wobble(rng_.Normal(), rng_.Normal(), rng_.Normal());
  dir_ = (dir_ + options_.tremor_deg * kDeg * (wobble - wobble.dot(dir_) * dir_)).normalized();
  dir_ = ClampElevation(dir_, l.elevation_min_deg, l.elevation_max_deg);
  distance_m_ =
      std::clamp(distance_m_ + rng_.Normal(0.0, 0.01), l.distance_min_m, l.distance_max_m);
  LightState s;
  s.position_in_table = l.target_in_table + distance_m_ * dir_;
  const Eigen::Vector3d aim = (l.target_in_table - s.position_in_table).normalized();
  const Eigen::Vector3d jitter(rng_.Normal(), rng_.Normal(), rng_.Normal());
  s.aim_in_table =
      (aim + 0.5 * l.aim_jitter_deg * kDeg * (jitter - jitter.dot(aim) * aim)).normalized();
  return s;
}

Status SyntheticLiveSource::Next(Frame* frame, bool* end_of_stream) {
  const int i = static_cast<int>(lights_.size());
  if (i >= capture_->frames()) return *end_of_stream = true, Status::Ok();
  lights_.push_back(Step());
  const Scene& scene = capture_->scene();
  if (!options_.render) {
    *frame = Frame{};
    frame->width = frame->height = frame->channels = 1;
    frame->bit_depth = scene.sensor.bit_depth;
    frame->pixels.assign(1, 0);
    const Eigen::Vector3d& p = lights_.back().position_in_table;
    frame->metadata["light_in_table"] =
        std::to_string(p.x()) + " " + std::to_string(p.y()) + " " + std::to_string(p.z());
  } else {
    Lighting lighting;
    lighting.samples.push_back(lights_.back());
    ApplySensor(capture_->renderer().Render(lighting), scene.sensor, scene.nuisances,
                MixSeed(capture_->seed(), static_cast<uint64_t>(i), 0xF4A3u), frame);
  }
  frame->index = i;
  frame->timestamp_s = i / scene.light.fps;
  frame->exposure_s = scene.sensor.exposure_s;
  frame->metadata["source"] = "synthetic live";
  return Status::Ok();
}

std::string SyntheticLiveSource::Describe() const {
  const Camera& c = capture_->renderer().camera();
  return "synthetic: " + capture_->scene().name + ", " + std::to_string(c.width_px) + "x" +
         std::to_string(c.height_px) + ", a person who " +
         (options_.follow_hints ? "follows the coverage hints" : "ignores the hints") + ", up to " +
         std::to_string(capture_->frames()) + " frames";
}

}  // namespace pif
