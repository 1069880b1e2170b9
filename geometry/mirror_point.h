#pragma once
// The forward mirror model written once for doubles and ceres::Jet: the reflection-law condition
// in the plane of eye E, sphere centre C and light L. With a = unit(E - C), b the unit part of
// (L - C) orthogonal to a, and the normal n(t) = cos t a + sin t b, the point C + r n(t) reflects
// E to L when n bisects the unit vectors to E and to L:
//   f(t) = cross(n, unit(E - C - r n)) + cross(n, unit(L - C - r n)) = 0,   0 <= t <= angle(a, L-C)
// (an end at infinity uses its fixed direction instead). f(0) >= 0 >= f(angle), so bisection
// brackets the root. Jets get the exact first derivative from the implicit function theorem: one
// Newton step t = t0 - f(t0, theta) / f'(t0) from the converged double root t0.

#include <Eigen/Core>
#include <cmath>

namespace pif::internal {

// The 2-D coordinates of the plane and the reflection condition at angle t.
template <typename T>
struct MirrorPlane {
  Eigen::Matrix<T, 3, 1> a, b;  // orthonormal basis of the plane, a towards the eye
  T ex, lx, ly;                 // eye (ex, 0) and light (lx, ly) in that basis (or directions)
  bool eye_inf = false, light_inf = false;
  T r;

  // f(t) of the header comment.
  template <typename S>
  S F(const S& t) const {
    using std::cos;
    using std::sin;
    using std::sqrt;
    const S c = cos(t), s = sin(t);
    S ux = eye_inf ? S(ex) : S(ex) - S(r) * c;
    S uy = eye_inf ? S(T(0)) : -S(r) * s;
    S vx = light_inf ? S(lx) : S(lx) - S(r) * c;
    S vy = light_inf ? S(ly) : S(ly) - S(r) * s;
    const S nu = sqrt(ux * ux + uy * uy), nv = sqrt(vx * vx + vy * vy);
    return (c * uy - s * ux) / nu + (c * vy - s * vx) / nv;
  }
};

// Builds the plane from the centre, radius, eye and light (each a point, or a unit direction when
// its flag is set). Returns false when the light is on the eye's axis through the centre (b is
// undefined) or inside the sphere.
template <typename T>
bool MakeMirrorPlane(const Eigen::Matrix<T, 3, 1>& center, const T& radius,
                     const Eigen::Matrix<T, 3, 1>& eye, bool eye_inf,
                     const Eigen::Matrix<T, 3, 1>& light, bool light_inf, MirrorPlane<T>* p) {
  using std::sqrt;
  const Eigen::Matrix<T, 3, 1> e = eye_inf ? eye : Eigen::Matrix<T, 3, 1>(eye - center);
  const Eigen::Matrix<T, 3, 1> l = light_inf ? light : Eigen::Matrix<T, 3, 1>(light - center);
  const T e_norm = sqrt(e.squaredNorm());
  if (!(e_norm > T(0))) return false;
  p->a = e / e_norm;
  p->lx = l.dot(p->a);
  const Eigen::Matrix<T, 3, 1> perp = l - p->lx * p->a;
  p->ly = sqrt(perp.squaredNorm());
  const T l_norm = sqrt(l.squaredNorm());
  if (!(p->ly > T(1e-12) * l_norm)) return false;
  if (!light_inf && !(l_norm > radius)) return false;
  if (!eye_inf && !(e_norm > radius)) return false;
  p->b = perp / p->ly;
  p->ex = eye_inf ? T(1) : e_norm;
  p->eye_inf = eye_inf;
  p->light_inf = light_inf;
  p->r = radius;
  return true;
}

// The double root of f on [0, angle(a, L - C)] by bisection, and f' there by central difference.
inline void SolveMirrorAngle(const MirrorPlane<double>& p, double* t0, double* fprime) {
  double lo = 0, hi = std::atan2(p.ly, p.lx);
  for (int i = 0; i < 60 && hi - lo > 1e-15; ++i) {
    const double mid = 0.5 * (lo + hi);
    (p.F(mid) > 0 ? lo : hi) = mid;
  }
  *t0 = 0.5 * (lo + hi);
  constexpr double kStep = 1e-6;  // rad: f is smooth on this scale, error ~1e-12 relative
  *fprime = (p.F(*t0 + kStep) - p.F(*t0 - kStep)) / (2 * kStep);
}

// The plane of doubles with the same values as a plane of Jets (for the root search).
inline MirrorPlane<double> ToDoublePlane(const MirrorPlane<double>& p) { return p; }

template <typename T>
MirrorPlane<double> ToDoublePlane(const MirrorPlane<T>& p) {
  MirrorPlane<double> d;
  for (int i = 0; i < 3; ++i) {
    d.a[i] = p.a[i].a;
    d.b[i] = p.b[i].a;
  }
  d.ex = p.ex.a;
  d.lx = p.lx.a;
  d.ly = p.ly.a;
  d.r = p.r.a;
  d.eye_inf = p.eye_inf;
  d.light_inf = p.light_inf;
  return d;
}

// The reflection-law point (camera frame) for T = double or a Jet; false if the plane is
// degenerate. `t_out` receives the normal's angle from the eye direction.
template <typename T>
bool MirrorPointT(const Eigen::Matrix<T, 3, 1>& center, const T& radius,
                  const Eigen::Matrix<T, 3, 1>& eye, bool eye_inf,
                  const Eigen::Matrix<T, 3, 1>& light, bool light_inf,
                  Eigen::Matrix<T, 3, 1>* point, T* t_out) {
  using std::cos;
  using std::sin;
  MirrorPlane<T> p;
  if (!MakeMirrorPlane(center, radius, eye, eye_inf, light, light_inf, &p)) return false;
  double t0 = 0, fprime = 0;
  SolveMirrorAngle(ToDoublePlane(p), &t0, &fprime);
  if (fprime == 0) return false;
  const T t = T(t0) - p.F(T(t0)) / T(fprime);
  *point = center + radius * (cos(t) * p.a + sin(t) * p.b);
  *t_out = t;
  return true;
}

}  // namespace pif::internal
