#include "synth/light_path.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

#include "pif/util/random.h"

namespace pif {
namespace {

constexpr double kDeg = M_PI / 180.0;

// Reflects x into [lo, hi].
double Reflect(double x, double lo, double hi) {
  if (hi <= lo) return lo;
  for (int i = 0; i < 4 && (x < lo || x > hi); ++i) x = x < lo ? 2 * lo - x : 2 * hi - x;
  return std::clamp(x, lo, hi);
}

// Any unit vector perpendicular to v.
Eigen::Vector3d Perpendicular(const Eigen::Vector3d& v) {
  const Eigen::Vector3d t =
      std::abs(v.z()) < 0.9 ? Eigen::Vector3d(0, 0, 1) : Eigen::Vector3d(1, 0, 0);
  return v.cross(t).normalized();
}

std::vector<HandState> MakeHands(const Scene& scene, int frames, Rng& rng) {
  std::vector<HandState> hands(frames + 1);
  std::vector<int> calibration;
  for (size_t i = 0; i < scene.spheres.size(); ++i) {
    if (scene.spheres[i].kind != SphereKind::kDiffuse) calibration.push_back(static_cast<int>(i));
  }
  if (!scene.nuisances.hand || calibration.empty()) return hands;
  const Eigen::Vector3d eye = scene.cam_from_table.inverse().translation();
  for (int f = 0; f < frames;) {
    if (rng.Uniform() >= scene.nuisances.hand_probability) {
      ++f;
      continue;
    }
    const int length = 5 + static_cast<int>(rng.Uniform() * 11);
    const int sphere = calibration[static_cast<size_t>(rng.Uniform() * calibration.size())];
    const Eigen::Vector3d c = scene.spheres[sphere].center_in_table;
    const Eigen::Vector3d p = eye + rng.Uniform(0.45, 0.7) * (c - eye);  // over the sphere
    const Eigen::Vector3d sight = (c - eye).normalized();
    const double az = rng.Uniform(0.0, 2 * M_PI);
    Eigen::Vector3d axis(std::cos(az), std::sin(az), 0.0);
    axis = (axis - axis.dot(sight) * sight).normalized();
    const Eigen::Vector3d across = sight.cross(axis).normalized();
    for (int k = 0; k < length && f < frames; ++k, ++f) {
      const double s = length > 1 ? static_cast<double>(k) / (length - 1) : 0.5;
      HandState& h = hands[f];
      h.active = true;
      h.sphere = sphere;
      h.a_in_table = p + (-0.06 + 0.12 * s) * across - 0.05 * axis;
      h.b_in_table = h.a_in_table + 0.3 * axis;
    }
  }
  return hands;
}

}  // namespace

LightPath::LightPath(const Scene& scene, int frames, uint64_t seed) : fps_(scene.light.fps) {
  const HandheldLight& l = scene.light;
  Rng rng(seed * 0x9E3779B97F4A7C15ull + 0x5EED);
  double azimuth = rng.Uniform(0.0, 2 * M_PI);
  double elevation = rng.Uniform(l.elevation_min_deg, l.elevation_max_deg) * kDeg;
  double distance = rng.Uniform(l.distance_min_m, l.distance_max_m);
  double direction = rng.Uniform() < 0.5 ? -1.0 : 1.0;
  double speed_factor = 1.0;
  int mode = 0, mode_left = 0;  // 0 walk, 1 pause, 2 sweep
  Eigen::Vector2d aim_error(0.0, 0.0);
  const double dt = 1.0 / l.fps;
  knots_.resize(frames + 1);
  for (int f = 0; f <= frames; ++f) {
    if (mode_left == 0) {
      mode = 0;
      const double u = rng.Uniform();
      if (u < l.pause_probability)
        mode = 1, mode_left = 10 + static_cast<int>(rng.Uniform() * 20);
      else if (u < l.pause_probability + l.sweep_probability)
        mode = 2, mode_left = 8 + static_cast<int>(rng.Uniform() * 12);
      if (rng.Uniform() < 0.01) direction = -direction;
    } else {
      --mode_left;
    }
    speed_factor = std::clamp(speed_factor + rng.Normal(0.0, 0.1), 0.3, 1.7);
    const double speed = mode == 1 ? 0.0 : (mode == 2 ? 4.0 : speed_factor);
    azimuth += direction * speed * l.sweep_deg_per_s * kDeg * dt;
    const double still = mode == 1 ? 0.1 : 1.0;
    elevation = Reflect(elevation + still * rng.Normal(0.0, (mode == 2 ? 3.0 : 1.2) * kDeg),
                        l.elevation_min_deg * kDeg, l.elevation_max_deg * kDeg);
    distance =
        Reflect(distance + still * rng.Normal(0.0, 0.012), l.distance_min_m, l.distance_max_m);
    aim_error = 0.9 * aim_error +
                0.3 * l.aim_jitter_deg * kDeg * Eigen::Vector2d(rng.Normal(), rng.Normal());
    const Eigen::Vector3d dir(std::cos(elevation) * std::cos(azimuth),
                              std::cos(elevation) * std::sin(azimuth), std::sin(elevation));
    LightState& s = knots_[f];
    s.position_in_table = l.target_in_table + distance * dir +
                          l.jitter_m * Eigen::Vector3d(rng.Normal(), rng.Normal(), rng.Normal());
    const Eigen::Vector3d aim = (l.target_in_table - s.position_in_table).normalized();
    const Eigen::Vector3d u = Perpendicular(aim), v = aim.cross(u);
    s.aim_in_table = (aim + aim_error.x() * u + aim_error.y() * v).normalized();
  }
  hands_ = MakeHands(scene, frames, rng);
}

LightState LightPath::At(double t_s) const {
  const double k = std::clamp(t_s * fps_, 0.0, static_cast<double>(knots_.size() - 1));
  const size_t i = std::min(static_cast<size_t>(k), knots_.size() - 2);
  const double w = k - static_cast<double>(i);
  LightState s;
  s.position_in_table = (1 - w) * knots_[i].position_in_table + w * knots_[i + 1].position_in_table;
  s.aim_in_table = ((1 - w) * knots_[i].aim_in_table + w * knots_[i + 1].aim_in_table).normalized();
  return s;
}

}  // namespace pif
