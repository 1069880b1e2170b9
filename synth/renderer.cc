#include "synth/renderer.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <stdexcept>

#include "geometry/mirror_sphere.h"

namespace pif {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kOffset = 1e-6;     // metres: shadow/mirror rays start this far off the surface
constexpr double kFarLight = 100.0;  // metres: a directional light is tested as a point this far
constexpr int kHandBit = 63;         // occluder mask bit of the forearm
constexpr double kInvPi = 1.0 / M_PI;

double SmoothStep(double x) {
  x = std::clamp(x, 0.0, 1.0);
  return x * x * (3.0 - 2.0 * x);
}

Eigen::Vector3d Reflect(const Eigen::Vector3d& d, const Eigen::Vector3d& n) {
  return d - 2.0 * d.dot(n) * n;
}

}  // namespace

Renderer::Renderer(const Scene& scene) : scene_(scene) {
  std::string why;
  if (!scene_.Check(&why)) throw std::invalid_argument(why);
  camera_ = scene_.EffectiveCamera();
  table_from_cam_ = scene_.cam_from_table.inverse();
  eye_ = table_from_cam_.translation();
  Material table;
  table.albedo = scene_.table.albedo_a;
  table.specular = scene_.table.specular;
  table.shininess = scene_.table.shininess;
  materials_.push_back(table);
  for (const SphereObject& s : scene_.spheres) {
    materials_.push_back(s.kind == SphereKind::kDiffuse ? s.material : MaterialOfKind(s.kind));
    occluder_bounds_.push_back(BoundOf(s));
  }
  for (const BoxObject& b : scene_.boxes) {
    materials_.push_back(b.material);
    occluder_bounds_.push_back(BoundOf(b));
  }
  for (const ReliefObject& r : scene_.reliefs) {
    materials_.push_back(r.material);
    occluder_bounds_.push_back(BoundOf(r));
  }
  Material skin;
  skin.albedo = {0.55, 0.4, 0.33};
  materials_.push_back(skin);
  cos_inner_ = std::cos(scene_.light.cone_inner_deg * M_PI / 180.0);
  cos_outer_ = std::cos(scene_.light.cone_outer_deg * M_PI / 180.0);
  TraceStaticScene();
}

Ray Renderer::PixelRay(const Eigen::Vector2d& pixel) const {
  return {eye_, table_from_cam_.linear() * PixelToRay(camera_, pixel).dir_in_cam};
}

SurfaceHit Renderer::Intersect(const Ray& ray, double t_min, double t_max,
                               const HandState& hand) const {
  SurfaceHit best;
  double t_best = t_max;
  PrimHit h;
  auto take = [&](int material) {
    t_best = h.t;
    best.valid = true;
    best.t = h.t;
    best.n = h.n;
    best.material = material;
  };
  if (IntersectTable(ray, scene_.table, t_min, t_best, &h)) take(0);
  int m = 1;
  for (const SphereObject& s : scene_.spheres) {
    if (IntersectSphere(ray, s.center_in_table, s.radius, t_min, t_best, &h)) take(m);
    ++m;
  }
  for (const BoxObject& b : scene_.boxes) {
    if (IntersectBox(ray, b, t_min, t_best, &h)) take(m);
    ++m;
  }
  for (const ReliefObject& r : scene_.reliefs) {
    if (IntersectRelief(ray, r, t_min, t_best, &h)) take(m);
    ++m;
  }
  if (hand.active &&
      IntersectCapsule(ray, hand.a_in_table, hand.b_in_table, hand.radius, t_min, t_best, &h)) {
    take(m);
  }
  if (best.valid) {
    best.p = ray.o + best.t * ray.d;
    best.albedo = Albedo(best);
  }
  return best;
}

bool Renderer::Occluded(const Eigen::Vector3d& p, const Eigen::Vector3d& q, const HandState& hand,
                        uint64_t mask) const {
  if (q.z() < 0.0 && p.z() >= 0.0) return true;  // the light is under the table
  const Eigen::Vector3d d = q - p;
  const double dist = d.norm();
  const Ray ray{p, d / dist};
  PrimHit h;
  const int ns = static_cast<int>(scene_.spheres.size());
  const int nb = static_cast<int>(scene_.boxes.size());
  for (uint64_t bits = mask & ~(1ull << kHandBit); bits != 0; bits &= bits - 1) {
    const int k = __builtin_ctzll(bits);
    if (k >= static_cast<int>(occluder_bounds_.size())) break;
    if (k < ns) {
      const SphereObject& s = scene_.spheres[k];
      if (IntersectSphere(ray, s.center_in_table, s.radius, 0.0, dist, &h)) return true;
    } else if (k < ns + nb) {
      if (IntersectBox(ray, scene_.boxes[k - ns], 0.0, dist, &h)) return true;
    } else if (IntersectRelief(ray, scene_.reliefs[k - ns - nb], 0.0, dist, &h)) {
      return true;
    }
  }
  return hand.active && (mask >> kHandBit & 1) &&
         IntersectCapsule(ray, hand.a_in_table, hand.b_in_table, hand.radius, 0.0, dist, &h);
}

bool Renderer::Blocked(const Eigen::Vector3d& p, const Eigen::Vector3d& q,
                       const HandState& hand) const {
  return Occluded(p, q, hand, ~0ull);
}

Eigen::Vector3d Renderer::Albedo(const SurfaceHit& hit) const {
  if (hit.material != 0) return materials_[hit.material].albedo;
  const Table& t = scene_.table;
  if (!scene_.nuisances.texture) return t.albedo_a;
  const long ix = static_cast<long>(std::floor(hit.p.x() / t.checker_m));
  const long iy = static_cast<long>(std::floor(hit.p.y() / t.checker_m));
  const Eigen::Vector3d base = ((ix + iy) & 1) ? t.albedo_b : t.albedo_a;
  const double grain = 1.0 + 0.06 * std::sin(90.0 * hit.p.x() + 4.0 * std::sin(23.0 * hit.p.y()));
  return (base * grain).cwiseMin(1.0);
}

Eigen::Vector3d Renderer::EnvironmentRadiance(const Eigen::Vector3d& dir) const {
  const Environment& e = scene_.environment;
  if (!scene_.nuisances.environment) return Eigen::Vector3d::Zero();
  const Eigen::Vector3d lamp = e.lamp_dir_in_table.normalized();
  if (dir.dot(lamp) > std::cos(e.lamp_radius_deg * M_PI / 180.0)) return e.lamp_radiance;
  const Eigen::Vector3d c = e.window_dir_in_table.normalized();
  const double front = dir.dot(c);
  if (front > 0.0) {
    const Eigen::Vector3d h = Eigen::Vector3d::UnitZ().cross(c).normalized();
    const Eigen::Vector3d v = c.cross(h);
    if (std::abs(std::atan2(dir.dot(h), front)) < e.window_half_width_deg * M_PI / 180.0 &&
        std::abs(std::atan2(dir.dot(v), front)) < e.window_half_height_deg * M_PI / 180.0) {
      return e.window_radiance;
    }
  }
  return e.background;
}

Eigen::Vector3d Renderer::ShadeSurface(const SurfaceHit& hit, const Eigen::Vector3d& to_eye,
                                       const Lighting& lighting, const uint64_t* masks) const {
  const Material& m = materials_[hit.material];
  const Eigen::Vector3d& albedo = hit.albedo;
  const double spec_norm = m.specular * (m.shininess + 8.0) / (8.0 * M_PI);
  const Eigen::Vector3d origin = hit.p + kOffset * hit.n;
  const bool shadows = scene_.nuisances.shadows;
  auto brdf_cos = [&](const Eigen::Vector3d& l, double cos_n) -> Eigen::Vector3d {
    Eigen::Vector3d f = albedo * kInvPi;
    if (spec_norm > 0.0) {
      const double nh = hit.n.dot((l + to_eye).normalized());
      // Single precision: the lobe is a smooth model term, and powf is twice as fast.
      if (nh > 0.0)
        f.array() += spec_norm * std::pow(static_cast<float>(nh), static_cast<float>(m.shininess));
    }
    return f * cos_n;
  };
  Eigen::Vector3d out = Eigen::Vector3d::Zero();
  if (lighting.directional) {
    const Eigen::Vector3d& l = lighting.direction_in_table;
    const double cos_n = hit.n.dot(l);
    if (cos_n > 0.0 && !(shadows && Occluded(origin, origin + kFarLight * l, HandState(),
                                             masks ? masks[0] : ~0ull)))
      out = brdf_cos(l, cos_n);
    return out;
  }
  const double weight = 1.0 / static_cast<double>(lighting.samples.size());
  for (size_t s = 0; s < lighting.samples.size(); ++s) {
    const LightState& light = lighting.samples[s];
    Eigen::Vector3d l = light.position_in_table - hit.p;
    const double d2 = l.squaredNorm();
    l /= std::sqrt(d2);
    const double cos_n = hit.n.dot(l);
    if (cos_n <= 0.0) continue;
    double spot = 1.0;
    if (scene_.nuisances.spot_cone) {
      spot = SmoothStep((-l.dot(light.aim_in_table) - cos_outer_) / (cos_inner_ - cos_outer_));
      if (spot <= 0.0) continue;
    }
    if (shadows &&
        Occluded(origin, light.position_in_table, lighting.hand, masks ? masks[s] : ~0ull))
      continue;
    out += (brdf_cos(l, cos_n) * (spot * weight / d2)).cwiseProduct(scene_.light.intensity_w_sr);
  }
  if (scene_.nuisances.ambient) out += albedo.cwiseProduct(scene_.environment.ambient);
  return out;
}

Eigen::Vector3d Renderer::EmitterOver(const Ray& ray, double t_surface, const Lighting& lighting,
                                      double* coverage) const {
  *coverage = 0.0;
  Eigen::Vector3d out = Eigen::Vector3d::Zero();
  if (lighting.directional || !scene_.nuisances.emitter_visible) return out;
  const HandheldLight& l = scene_.light;
  const double r2 = l.emitter_radius_m * l.emitter_radius_m;
  const double weight = 1.0 / static_cast<double>(lighting.samples.size());
  double profile_sum = 0.0;
  for (const LightState& s : lighting.samples) {
    const Eigen::Vector3d oc = s.position_in_table - ray.o;
    const double tc = oc.dot(ray.d);
    if (tc <= 0.0 || tc >= t_surface) continue;
    const double b2 = oc.squaredNorm() - tc * tc;
    if (b2 >= r2) continue;
    profile_sum += 1.0 - b2 / r2;  // limb-darkened: brightest where the ray meets the centre
    *coverage += weight;
  }
  if (profile_sum > 0.0) {
    out = (l.emitter_radiance * weight * profile_sum / l.intensity_w_sr.maxCoeff()) *
          l.intensity_w_sr;
  }
  return out;
}

Eigen::Vector3d Renderer::Compose(const Ray& ray, const SurfaceHit& hit, const Lighting& lighting,
                                  int depth, const uint64_t* masks, const Secondary* cached) const {
  double coverage = 0.0;
  Eigen::Vector3d emit = Eigen::Vector3d::Zero();
  if (depth == 0) emit = EmitterOver(ray, hit.valid ? hit.t : kInf, lighting, &coverage);
  Eigen::Vector3d base;
  if (!hit.valid) {
    base = lighting.directional ? Eigen::Vector3d::Zero() : EnvironmentRadiance(ray.d);
  } else {
    base =
        ShadeSurface(hit, -ray.d, lighting, masks) + ShadeMirror(hit, ray, lighting, depth, cached);
  }
  return emit + (1.0 - coverage) * base;
}

Eigen::Vector3d Renderer::Radiance(const Ray& ray, const Lighting& lighting, int depth) const {
  const HandState none;
  const SurfaceHit hit = Intersect(ray, 0.0, kInf, lighting.directional ? none : lighting.hand);
  return Compose(ray, hit, lighting, depth, nullptr, nullptr);
}

Eigen::Vector3d Renderer::ShadeMirror(const SurfaceHit& hit, const Ray& ray,
                                      const Lighting& lighting, int depth,
                                      const Secondary* cached) const {
  const double mirror = materials_[hit.material].mirror;
  if (mirror <= 0.0) return Eigen::Vector3d::Zero();
  const Ray bounce = cached ? cached->ray : Ray{hit.p + kOffset * hit.n, Reflect(ray.d, hit.n)};
  if (depth >= 1) {
    return lighting.directional ? Eigen::Vector3d::Zero()
                                : Eigen::Vector3d(mirror * EnvironmentRadiance(bounce.d));
  }
  if (cached) {
    const HandState& hand = lighting.hand;
    PrimHit h;
    const bool hand_first = !lighting.directional && hand.active &&
                            IntersectCapsule(bounce, hand.a_in_table, hand.b_in_table, hand.radius,
                                             0.0, cached->hit.valid ? cached->hit.t : kInf, &h);
    if (!hand_first) return mirror * Compose(bounce, cached->hit, lighting, 1, nullptr, nullptr);
  }
  return mirror * Radiance(bounce, lighting, 1);
}

void Renderer::TraceStaticScene() {
  const int w = camera_.width_px, h = camera_.height_px;
  const size_t n = static_cast<size_t>(w) * h;
  ray_dirs_.resize(n);
  primary_.resize(n);
  secondary_of_pixel_.assign(n, -1);
  depth_ = PlanarImage(w, h, 1);
  normals_ = PlanarImage(w, h, 3);
  const HandState none;
  const Eigen::Matrix3d cam_from_table_r = scene_.cam_from_table.linear();
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      const size_t i = static_cast<size_t>(y) * w + x;
      const Ray ray = PixelRay(Eigen::Vector2d(x, y));
      ray_dirs_[i] = ray.d;
      const SurfaceHit hit = Intersect(ray, 0.0, kInf, none);
      primary_[i] = hit;
      if (!hit.valid) continue;
      depth_.at(x, y, 0) = static_cast<float>((scene_.cam_from_table * hit.p).z());
      const Eigen::Vector3d n_cam = cam_from_table_r * hit.n;
      for (int c = 0; c < 3; ++c) normals_.at(x, y, c) = static_cast<float>(n_cam[c]);
      if (materials_[hit.material].mirror > 0.0) {
        Secondary s;
        s.ray = Ray{hit.p + kOffset * hit.n, Reflect(ray.d, hit.n)};
        s.hit = Intersect(s.ray, 0.0, kInf, none);
        secondary_of_pixel_[i] = static_cast<int32_t>(secondary_.size());
        secondary_.push_back(s);
      }
    }
  }
  TraceEdgePixels();
  tiles_x_ = (w + kTile - 1) / kTile;
  tiles_y_ = (h + kTile - 1) / kTile;
  tile_bounds_.assign(static_cast<size_t>(tiles_x_) * tiles_y_,
                      Bound{Eigen::Vector3d::Zero(), -1.0});
  for (int ty = 0; ty < tiles_y_; ++ty) {
    for (int tx = 0; tx < tiles_x_; ++tx) {
      Eigen::Vector3d lo = Eigen::Vector3d::Constant(kInf), hi = -lo;
      for (int y = ty * kTile; y < std::min(h, (ty + 1) * kTile); ++y) {
        for (int x = tx * kTile; x < std::min(w, (tx + 1) * kTile); ++x) {
          const size_t i = static_cast<size_t>(y) * w + x;
          const SurfaceHit& hit = primary_[i];
          if (hit.valid) lo = lo.cwiseMin(hit.p), hi = hi.cwiseMax(hit.p);
          for (int k = 0; edge_of_pixel_[i] >= 0 && k < kEdgeSamples; ++k) {
            const SurfaceHit& sub = edge_hits_[edge_of_pixel_[i] + k];
            if (sub.valid) lo = lo.cwiseMin(sub.p), hi = hi.cwiseMax(sub.p);
          }
        }
      }
      if (lo.x() > hi.x()) continue;
      tile_bounds_[ty * tiles_x_ + tx] = {0.5 * (lo + hi), 0.5 * (hi - lo).norm() + 2 * kOffset};
    }
  }
}

Eigen::Vector2d Renderer::EdgeSampleOffset(int k) {
  // Hammersley: x stratified in k, y the bit reversal of k, so every edge direction sees
  // kEdgeSamples distinct coverage levels.
  static_assert((kEdgeSamples & (kEdgeSamples - 1)) == 0, "kEdgeSamples must be a power of 2");
  int reversed = 0;
  for (int bit = 1, r = kEdgeSamples >> 1; bit < kEdgeSamples; bit <<= 1, r >>= 1) {
    if (k & bit) reversed |= r;
  }
  return {(k + 0.5) / kEdgeSamples - 0.5, (reversed + 0.5) / kEdgeSamples - 0.5};
}

bool Renderer::IsEdgePixel(int x, int y) const {
  return edge_of_pixel_[static_cast<size_t>(y) * camera_.width_px + x] >= 0;
}

void Renderer::TraceEdgePixels() {
  const int w = camera_.width_px, h = camera_.height_px;
  const HandState none;
  auto object = [&](int x, int y) {
    const SurfaceHit& hit = primary_[static_cast<size_t>(y) * w + x];
    return hit.valid ? hit.material : -1;
  };
  edge_of_pixel_.assign(static_cast<size_t>(w) * h, -1);
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      const int id = object(x, y);
      // A mirror's compressed reflection near its rim would alias at one ray per pixel.
      const int reach = id >= 0 && materials_[id].mirror >= kStrongMirror ? kMirrorRimPx : 1;
      bool edge = false;
      for (int dy = -reach; dy <= reach && !edge; ++dy) {
        for (int dx = -reach; dx <= reach && !edge; ++dx) {
          const int nx = x + dx, ny = y + dy;
          edge = nx >= 0 && ny >= 0 && nx < w && ny < h && object(nx, ny) != id;
        }
      }
      if (!edge) continue;
      edge_of_pixel_[static_cast<size_t>(y) * w + x] = static_cast<int32_t>(edge_hits_.size());
      for (int k = 0; k < kEdgeSamples; ++k) {
        const Ray ray = PixelRay(Eigen::Vector2d(x, y) + EdgeSampleOffset(k));
        const SurfaceHit hit = Intersect(ray, 0.0, kInf, none);
        edge_dirs_.push_back(ray.d);
        edge_hits_.push_back(hit);
        edge_secondary_.push_back(-1);
        if (hit.valid && materials_[hit.material].mirror > 0.0) {
          Secondary s;
          s.ray = Ray{hit.p + kOffset * hit.n, Reflect(ray.d, hit.n)};
          s.hit = Intersect(s.ray, 0.0, kInf, none);
          edge_secondary_.back() = static_cast<int32_t>(secondary_.size());
          secondary_.push_back(s);
        }
      }
    }
  }
}

Eigen::Vector3d Renderer::ShadePrimary(const Ray& ray, const SurfaceHit& hit, int32_t secondary,
                                       const Lighting& lighting, const uint64_t* masks) const {
  const HandState& hand = lighting.hand;
  PrimHit ph;
  if (!lighting.directional && hand.active &&
      IntersectCapsule(ray, hand.a_in_table, hand.b_in_table, hand.radius, 0.0,
                       hit.valid ? hit.t : kInf, &ph)) {
    return Radiance(ray, lighting, 0);
  }
  return Compose(ray, hit, lighting, 0, hit.valid ? masks : nullptr,
                 secondary >= 0 ? &secondary_[secondary] : nullptr);
}

void Renderer::TileMasks(const Lighting& lighting, int tile, std::vector<uint64_t>* masks) const {
  const Bound& tb = tile_bounds_[tile];
  const size_t count = lighting.directional ? 1 : lighting.samples.size();
  masks->assign(count, 0);
  for (size_t s = 0; s < count; ++s) {
    const Eigen::Vector3d light =
        lighting.directional ? Eigen::Vector3d(tb.center + kFarLight * lighting.direction_in_table)
                             : lighting.samples[s].position_in_table;
    uint64_t mask = lighting.hand.active ? (1ull << kHandBit) : 0;
    for (size_t k = 0; k < occluder_bounds_.size(); ++k) {
      const Bound& b = occluder_bounds_[k];
      if (DistanceToSegment(b.center, tb.center, light) <= b.radius + tb.radius) mask |= 1ull << k;
    }
    (*masks)[s] = mask;
  }
}

PlanarImage Renderer::Render(const Lighting& lighting) const {
  const int w = camera_.width_px, h = camera_.height_px;
  PlanarImage image(w, h, 3);
  std::vector<uint64_t> masks;
  for (int ty = 0; ty < tiles_y_; ++ty) {
    for (int tx = 0; tx < tiles_x_; ++tx) {
      const int tile = ty * tiles_x_ + tx;
      if (tile_bounds_[tile].radius >= 0) TileMasks(lighting, tile, &masks);
      for (int y = ty * kTile; y < std::min(h, (ty + 1) * kTile); ++y) {
        for (int x = tx * kTile; x < std::min(w, (tx + 1) * kTile); ++x) {
          const size_t i = static_cast<size_t>(y) * w + x;
          Eigen::Vector3d value = Eigen::Vector3d::Zero();
          if (const int32_t e = edge_of_pixel_[i]; e >= 0) {
            for (int k = e; k < e + kEdgeSamples; ++k) {
              value += ShadePrimary(Ray{eye_, edge_dirs_[k]}, edge_hits_[k], edge_secondary_[k],
                                    lighting, masks.data());
            }
            value /= kEdgeSamples;
          } else {
            value = ShadePrimary(Ray{eye_, ray_dirs_[i]}, primary_[i], secondary_of_pixel_[i],
                                 lighting, masks.data());
          }
          for (int c = 0; c < 3; ++c) image.at(x, y, c) = static_cast<float>(value[c]);
        }
      }
    }
  }
  AddEmitterReflections(lighting, &image);
  return image;
}

void Renderer::AddEmitterReflections(const Lighting& lighting, PlanarImage* image) const {
  if (lighting.directional || !scene_.nuisances.emitter_visible) return;
  const HandheldLight& l = scene_.light;
  const double weight = 1.0 / static_cast<double>(lighting.samples.size());
  const Eigen::Vector3d colour = l.intensity_w_sr / l.intensity_w_sr.maxCoeff();
  const double mean_radiance = 0.5 * l.emitter_radiance;  // mean of the limb-darkened disc
  const int reach = static_cast<int>(std::ceil(5.0 * kPsfSigmaPx));
  for (const LightState& s : lighting.samples) {
    const Eigen::Vector3d& light = s.position_in_table;
    for (size_t i = 0; i < scene_.spheres.size(); ++i) {
      const double mirror = materials_[i + 1].mirror;
      if (mirror <= 0.0) continue;
      const Eigen::Vector3d c = scene_.spheres[i].center_in_table;
      const double r = scene_.spheres[i].radius;
      const std::optional<Eigen::Vector3d> mirror_point = MirrorPoint(c, r, eye_, light);
      if (!mirror_point) continue;
      const Eigen::Vector3d p = *mirror_point;
      const Eigen::Vector3d n = (p - c) / r;
      if (n.dot(eye_ - p) <= 0.0 || n.dot(light - p) <= 0.0) continue;
      const Eigen::Vector3d origin = p + kOffset * n;
      if (Blocked(origin, eye_, lighting.hand)) continue;
      if (scene_.nuisances.shadows && Blocked(origin, light, lighting.hand)) continue;
      auto pixel_of = [&](const Eigen::Vector3d& q) {
        return ProjectToPixel(camera_,
                              scene_.cam_from_table * MirrorPoint(c, r, eye_, q).value_or(p));
      };
      const Eigen::Vector3d axis = (light - p).normalized();
      const Eigen::Vector3d u = axis.unitOrthogonal(), v = axis.cross(u);
      const double delta = 1e-4;  // metres: finite-difference step of the light position
      Eigen::Matrix2d jac;
      jac.col(0) = (pixel_of(light + delta * u) - pixel_of(light - delta * u)) / (2 * delta);
      jac.col(1) = (pixel_of(light + delta * v) - pixel_of(light - delta * v)) / (2 * delta);
      const double area_px =
          std::abs(jac.determinant()) * M_PI * l.emitter_radius_m * l.emitter_radius_m;
      const Eigen::Vector3d energy = (mirror * mean_radiance * area_px * weight) * colour;
      const Eigen::Vector2d h = ProjectToPixel(camera_, scene_.cam_from_table * p);
      const double norm = 1.0 / (2 * M_PI * kPsfSigmaPx * kPsfSigmaPx);
      const int hx = static_cast<int>(std::round(h.x())), hy = static_cast<int>(std::round(h.y()));
      for (int y = std::max(0, hy - reach); y <= std::min(camera_.height_px - 1, hy + reach); ++y) {
        for (int x = std::max(0, hx - reach); x <= std::min(camera_.width_px - 1, hx + reach);
             ++x) {
          const double d2 = (Eigen::Vector2d(x, y) - h).squaredNorm();
          const double g = norm * std::exp(-d2 / (2 * kPsfSigmaPx * kPsfSigmaPx));
          for (int ch = 0; ch < 3; ++ch) image->at(x, y, ch) += static_cast<float>(energy[ch] * g);
        }
      }
    }
  }
}

PlanarImage Renderer::RenderDirectional(const Eigen::Vector3d& dir_in_table) const {
  Lighting lighting;
  lighting.directional = true;
  lighting.direction_in_table = dir_in_table.normalized();
  return Render(lighting);
}

Eigen::Vector3d Renderer::TraceSample(const Eigen::Vector2d& pixel,
                                      const Lighting& lighting) const {
  return Radiance(PixelRay(pixel), lighting, 0);
}

Eigen::Vector3d Renderer::TracePixel(int x, int y, const Lighting& lighting) const {
  const Eigen::Vector2d centre(x, y);
  if (!IsEdgePixel(x, y)) return TraceSample(centre, lighting);
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  for (int k = 0; k < kEdgeSamples; ++k) sum += TraceSample(centre + EdgeSampleOffset(k), lighting);
  return sum / kEdgeSamples;
}

Lighting Renderer::FrameLighting(const LightPath& path, int frame) const {
  Lighting lighting;
  const double t0 = path.FrameTime(frame);
  const double exposure = scene_.sensor.exposure_s;
  const int count = scene_.nuisances.motion_blur ? scene_.nuisances.blur_samples : 1;
  for (int k = 0; k < count; ++k)
    lighting.samples.push_back(path.At(t0 + exposure * (k + 0.5) / count));
  if (scene_.nuisances.hand) lighting.hand = path.Hand(frame);
  return lighting;
}

}  // namespace pif
