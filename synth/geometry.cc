#include "synth/geometry.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>

#include "geometry/mirror_sphere.h"

namespace pif {
namespace {
// Bumps end at 5 sigma (exp(-12.5) = 4e-6 of their height): saves most exp() calls.
constexpr double kBumpCutoff = 12.5;
}  // namespace

bool IntersectSphere(const Ray& ray, const Eigen::Vector3d& c, double r, double t_min, double t_max,
                     PrimHit* hit) {
  const std::optional<double> t = RaySphereDistance(ray.o, ray.d, c, r, t_min, t_max);
  if (!t) return false;
  hit->t = *t;
  hit->n = (ray.o - c + *t * ray.d) / r;
  return true;
}

namespace {

// Slab test of an axis-aligned box [lo, hi] in the ray's own frame; returns entry/exit and the
// entry axis (sign in *sign).
bool Slabs(const Eigen::Vector3d& o, const Eigen::Vector3d& d, const Eigen::Vector3d& lo,
           const Eigen::Vector3d& hi, double* t0, double* t1, int* axis0, int* axis1) {
  double near = -std::numeric_limits<double>::infinity();
  double far = std::numeric_limits<double>::infinity();
  for (int k = 0; k < 3; ++k) {
    if (d[k] == 0.0) {
      if (o[k] < lo[k] || o[k] > hi[k]) return false;
      continue;
    }
    double a = (lo[k] - o[k]) / d[k], b = (hi[k] - o[k]) / d[k];
    if (a > b) std::swap(a, b);
    if (a > near) near = a, *axis0 = k;
    if (b < far) far = b, *axis1 = k;
  }
  *t0 = near;
  *t1 = far;
  return near <= far;
}

}  // namespace

bool IntersectBox(const Ray& ray, const BoxObject& box, double t_min, double t_max, PrimHit* hit) {
  const double c = std::cos(box.yaw_rad), s = std::sin(box.yaw_rad);
  const Eigen::Vector3d p = ray.o - box.center_in_table;
  const Eigen::Vector3d o(c * p.x() + s * p.y(), -s * p.x() + c * p.y(), p.z());
  const Eigen::Vector3d d(c * ray.d.x() + s * ray.d.y(), -s * ray.d.x() + c * ray.d.y(), ray.d.z());
  double t0, t1;
  int a0 = 0, a1 = 0;
  if (!Slabs(o, d, -box.half_size, box.half_size, &t0, &t1, &a0, &a1)) return false;
  double t = t0;
  int axis = a0;
  double sign = d[a0] > 0 ? -1.0 : 1.0;
  if (t <= t_min) t = t1, axis = a1, sign = d[a1] > 0 ? 1.0 : -1.0;
  if (t <= t_min || t >= t_max) return false;
  Eigen::Vector3d n_local = Eigen::Vector3d::Zero();
  n_local[axis] = sign;
  hit->t = t;
  hit->n = Eigen::Vector3d(c * n_local.x() - s * n_local.y(), s * n_local.x() + c * n_local.y(),
                           n_local.z());
  return true;
}

double ReliefHeight(const ReliefObject& r, const Eigen::Vector2d& xy) {
  const Eigen::Vector2d q = xy - r.center_in_table;
  if (std::abs(q.x()) > r.half_size.x() || std::abs(q.y()) > r.half_size.y()) return 0.0;
  double h = r.base_height;
  for (const ReliefBump& b : r.bumps) {
    const double u = (q - b.center).squaredNorm() / (2 * b.sigma * b.sigma);
    if (u < kBumpCutoff) h += b.height * std::exp(-u);
  }
  return std::max(h, 0.0);
}

double ReliefTop(const ReliefObject& r) {
  double top = r.base_height;
  for (const ReliefBump& b : r.bumps) top += std::max(b.height, 0.0);
  return top;
}

namespace {

// Height and unit normal of the relief surface at xy (inside the rectangle).
Eigen::Vector3d ReliefNormal(const ReliefObject& r, const Eigen::Vector2d& xy) {
  const Eigen::Vector2d q = xy - r.center_in_table;
  Eigen::Vector2d grad(0.0, 0.0);
  for (const ReliefBump& b : r.bumps) {
    const Eigen::Vector2d e = q - b.center;
    const double u = e.squaredNorm() / (2 * b.sigma * b.sigma);
    if (u >= kBumpCutoff) continue;
    const double g = b.height * std::exp(-u);
    grad += -g / (b.sigma * b.sigma) * e;
  }
  return Eigen::Vector3d(-grad.x(), -grad.y(), 1.0).normalized();
}

}  // namespace

bool IntersectRelief(const Ray& ray, const ReliefObject& r, double t_min, double t_max,
                     PrimHit* hit) {
  const Eigen::Vector3d lo(r.center_in_table.x() - r.half_size.x(),
                           r.center_in_table.y() - r.half_size.y(), 0.0);
  const Eigen::Vector3d hi(r.center_in_table.x() + r.half_size.x(),
                           r.center_in_table.y() + r.half_size.y(), ReliefTop(r));
  double t0, t1;
  int a0 = 0, a1 = 0;
  if (!Slabs(ray.o, ray.d, lo, hi, &t0, &t1, &a0, &a1)) return false;
  t0 = std::max(t0, t_min);
  t1 = std::min(t1, t_max);
  if (t0 >= t1) return false;
  auto f = [&](double t) {
    const Eigen::Vector3d p = ray.o + t * ray.d;
    return p.z() - ReliefHeight(r, p.head<2>());
  };
  double fa = f(t0);
  if (fa <= 0.0) {
    // Entering below the surface through a side wall of the box.
    if (t0 <= t_min || a0 == 2) return false;
    hit->t = t0;
    hit->n = Eigen::Vector3d::Zero();
    hit->n[a0] = ray.d[a0] > 0 ? -1.0 : 1.0;
    return true;
  }
  // Sphere tracing: |grad h| <= K, so f(t) / (|d_z| + K |d_xy|) never steps through the surface.
  double slope = 0.0;
  for (const ReliefBump& b : r.bumps) slope += std::abs(b.height) / b.sigma * std::exp(-0.5);
  const double rate = std::abs(ray.d.z()) + slope * ray.d.head<2>().norm();
  constexpr double kHitTol = 1e-7;  // metres: a hit is this close above the surface
  double t = t0;
  for (int i = 0; i < 256; ++i) {
    const double ft = i == 0 ? fa : f(t);
    if (ft <= kHitTol) {
      hit->t = t;
      hit->n = ReliefNormal(r, (ray.o + t * ray.d).head<2>());
      return true;
    }
    t += ft / rate;
    if (t >= t1) return false;
  }
  return false;
}

bool IntersectCapsule(const Ray& ray, const Eigen::Vector3d& pa, const Eigen::Vector3d& pb,
                      double r, double t_min, double t_max, PrimHit* hit) {
  // Inigo Quilez's capsule intersection, nearest root in (t_min, t_max).
  const Eigen::Vector3d ba = pb - pa, oa = ray.o - pa;
  const double baba = ba.dot(ba), bard = ba.dot(ray.d), baoa = ba.dot(oa);
  const double rdoa = ray.d.dot(oa), oaoa = oa.dot(oa);
  const double a = baba - bard * bard;
  const double b = baba * rdoa - baoa * bard;
  const double c = baba * oaoa - baoa * baoa - r * r * baba;
  const double h = b * b - a * c;
  bool found = false;
  double best = t_max;
  if (h >= 0.0 && a > 1e-300) {
    const double t = (-b - std::sqrt(h)) / a;
    const double y = baoa + t * bard;
    if (y > 0.0 && y < baba && t > t_min && t < best) best = t, found = true;
  }
  PrimHit cap;
  for (const Eigen::Vector3d* end : {&pa, &pb}) {
    if (IntersectSphere(ray, *end, r, t_min, best, &cap)) best = cap.t, found = true;
  }
  if (!found) return false;
  const Eigen::Vector3d p = ray.o + best * ray.d;
  const double s = std::clamp((p - pa).dot(ba) / baba, 0.0, 1.0);
  hit->t = best;
  hit->n = (p - (pa + s * ba)).normalized();
  return true;
}

bool IntersectTable(const Ray& ray, const Table& table, double t_min, double t_max, PrimHit* hit) {
  if (ray.d.z() == 0.0) return false;
  const double t = -ray.o.z() / ray.d.z();
  if (t <= t_min || t >= t_max) return false;
  const Eigen::Vector3d p = ray.o + t * ray.d;
  if (std::abs(p.x()) > table.half_size.x() || std::abs(p.y()) > table.half_size.y()) return false;
  hit->t = t;
  hit->n = Eigen::Vector3d(0.0, 0.0, ray.o.z() > 0 ? 1.0 : -1.0);
  return true;
}

Bound BoundOf(const SphereObject& s) { return {s.center_in_table, s.radius}; }
Bound BoundOf(const BoxObject& b) { return {b.center_in_table, b.half_size.norm()}; }
Bound BoundOf(const ReliefObject& r) {
  const double top = ReliefTop(r);
  return {Eigen::Vector3d(r.center_in_table.x(), r.center_in_table.y(), 0.5 * top),
          Eigen::Vector3d(r.half_size.x(), r.half_size.y(), 0.5 * top).norm()};
}

double DistanceToSegment(const Eigen::Vector3d& p, const Eigen::Vector3d& a,
                         const Eigen::Vector3d& b) {
  const Eigen::Vector3d ab = b - a;
  const double len2 = ab.squaredNorm();
  const double s = len2 > 0 ? std::clamp((p - a).dot(ab) / len2, 0.0, 1.0) : 0.0;
  return (p - (a + s * ab)).norm();
}

}  // namespace pif
