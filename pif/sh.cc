#include "pif/sh.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <stdexcept>
#include <string>

#include <Eigen/QR>

#include "pif/sph_grid.h"

namespace pif {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kSqrt2 = 1.41421356237309504880;

// sqrt usable in constant expressions: Newton from above, monotone, stops at the fixed point.
constexpr double ConstexprSqrt(double v) {
  if (v <= 0.0) return 0.0;
  double x = v > 1.0 ? v : 1.0;
  for (int i = 0; i < 2000; ++i) {
    const double next = 0.5 * (x + v / x);
    if (!(next < x)) break;
    x = next;
  }
  return x;
}

// Recurrence factors of the 4π-normalized associated Legendre functions p_lm:
// p_lm = a_lm z p_{l-1,m} - b_lm p_{l-2,m}.
constexpr double RecA(int l, int m) {
  return ConstexprSqrt((4.0 * l * l - 1.0) /
                       (static_cast<double>(l) * l - static_cast<double>(m) * m));
}
constexpr double RecB(int l, int m) {
  const double lm1 = l - 1.0;
  return ConstexprSqrt(
      (lm1 * lm1 - static_cast<double>(m) * m) * (2.0 * l + 1.0) /
      ((2.0 * l - 3.0) * (static_cast<double>(l) * l - static_cast<double>(m) * m)));
}

// The same factors at run time (std::sqrt); b is 0 for l = m + 1.
double RunA(int l, int m) {
  return std::sqrt((4.0 * l * l - 1.0) / (double(l) * l - double(m) * m));
}
double RunB(int l, int m) {
  if (l < m + 2) return 0.0;
  return std::sqrt(((l - 1.0) * (l - 1.0) - double(m) * m) * (2.0 * l + 1.0) /
                   ((2.0 * l - 3.0) * (double(l) * l - double(m) * m)));
}

// Compile-time tables for bands 0..kShFastLmax. qmm[m] = p_mm / sin^m θ, with the CS sign and the
// sqrt(2) of the real m != 0 functions folded in; a[l][m], b[l][m] as above (zero where unused).
struct FixedTables {
  double qmm[kShFastLmax + 1] = {};
  double a[kShFastLmax + 1][kShFastLmax + 1] = {};
  double b[kShFastLmax + 1][kShFastLmax + 1] = {};
  constexpr FixedTables() {
    double q = 1.0 / ConstexprSqrt(4.0 * kPi);
    for (int m = 0; m <= kShFastLmax; ++m) {
      if (m > 0) q *= -ConstexprSqrt((2.0 * m + 1.0) / (2.0 * m));
      qmm[m] = m == 0 ? q : kSqrt2 * q;
      for (int l = m + 1; l <= kShFastLmax; ++l) {
        a[l][m] = RecA(l, m);
        b[l][m] = l >= m + 2 ? RecB(l, m) : 0.0;
      }
    }
  }
};
constexpr FixedTables kTables;

// Stores the (l, ±m) pair from the column value q = Y-scaled p_lm / sin^m θ and (C_m, S_m) =
// (Re, Im)(x + iy)^m.
template <typename T>
inline void StorePair(int l, int m, T q, T c, T s, T* out) {
  if (m == 0) {
    out[l * l + l] = q;
  } else {
    out[l * l + l + m] = q * c;
    out[l * l + l - m] = q * s;
  }
}

// Fixed-order Cartesian evaluation (Sloan's form): no trig, no sqrt, unrolled by the compiler.
template <int L, typename T>
inline void EvalShFixed(T x, T y, T z, T* out) {
  T c = T(1), s = T(0);
#pragma GCC unroll 9
  for (int m = 0; m <= L; ++m) {
    T q2 = T(0);
    T q1 = T(kTables.qmm[m]);
    StorePair(m, m, q1, c, s, out);
#pragma GCC unroll 9
    for (int l = m + 1; l <= L; ++l) {
      const T q = T(kTables.a[l][m]) * z * q1 - T(kTables.b[l][m]) * q2;
      StorePair(l, m, q, c, s, out);
      q2 = q1;
      q1 = q;
    }
    const T c_next = x * c - y * s;
    s = x * s + y * c;
    c = c_next;
  }
}

// Run-time Cartesian evaluation for any lmax (factors computed on the fly, in double).
void EvalShGeneral(int lmax, double x, double y, double z, double* out) {
  double c = 1.0, s = 0.0;
  double qmm = 1.0 / std::sqrt(4.0 * kPi);
  for (int m = 0; m <= lmax; ++m) {
    if (m > 0) qmm *= -std::sqrt((2.0 * m + 1.0) / (2.0 * m));
    double q2 = 0.0;
    double q1 = m == 0 ? qmm : kSqrt2 * qmm;
    StorePair(m, m, q1, c, s, out);
    for (int l = m + 1; l <= lmax; ++l) {
      const double q = RunA(l, m) * z * q1 - RunB(l, m) * q2;
      StorePair(l, m, q, c, s, out);
      q2 = q1;
      q1 = q;
    }
    const double c_next = x * c - y * s;
    s = x * s + y * c;
    c = c_next;
  }
}

void CheckLmax(int lmax) {
  if (lmax < 0) throw std::invalid_argument("SH: lmax must be >= 0, got " + std::to_string(lmax));
}

template <typename T>
bool EvalFixedDispatch(int lmax, T x, T y, T z, T* out) {
  switch (lmax) {
    case 0:
      EvalShFixed<0>(x, y, z, out);
      return true;
    case 1:
      EvalShFixed<1>(x, y, z, out);
      return true;
    case 2:
      EvalShFixed<2>(x, y, z, out);
      return true;
    case 3:
      EvalShFixed<3>(x, y, z, out);
      return true;
    case 4:
      EvalShFixed<4>(x, y, z, out);
      return true;
    case 5:
      EvalShFixed<5>(x, y, z, out);
      return true;
    case 6:
      EvalShFixed<6>(x, y, z, out);
      return true;
    case 7:
      EvalShFixed<7>(x, y, z, out);
      return true;
    case 8:
      EvalShFixed<8>(x, y, z, out);
      return true;
    default:
      return false;
  }
}

}  // namespace

void EvalSh(int lmax, const Eigen::Vector3d& dir, double* out) {
  CheckLmax(lmax);
  const double z = std::clamp(dir.z(), -1.0, 1.0);
  if (!EvalFixedDispatch(lmax, dir.x(), dir.y(), z, out))
    EvalShGeneral(lmax, dir.x(), dir.y(), z, out);
}

void EvalSh(int lmax, const Eigen::Vector3f& dir, float* out) {
  CheckLmax(lmax);
  const float z = std::clamp(dir.z(), -1.0f, 1.0f);
  if (EvalFixedDispatch(lmax, dir.x(), dir.y(), z, out)) return;
  std::vector<double> tmp(ShCount(lmax));
  EvalShGeneral(lmax, dir.x(), dir.y(), z, tmp.data());
  for (size_t k = 0; k < tmp.size(); ++k) out[k] = static_cast<float>(tmp[k]);
}

void EvalShReference(int lmax, const Eigen::Vector3d& dir, double* out) {
  CheckLmax(lmax);
  const double cos_theta = std::clamp(dir.z(), -1.0, 1.0);
  const double sin_theta = std::hypot(dir.x(), dir.y());
  const double phi = std::atan2(dir.y(), dir.x());
  double p_mm = 1.0 / std::sqrt(4.0 * kPi);
  for (int m = 0; m <= lmax; ++m) {
    if (m > 0) p_mm *= -std::sqrt((2.0 * m + 1.0) / (2.0 * m)) * sin_theta;
    const double cm = m == 0 ? 1.0 : kSqrt2 * std::cos(m * phi);
    const double sm = m == 0 ? 0.0 : kSqrt2 * std::sin(m * phi);
    double p2 = 0.0, p1 = p_mm;
    StorePair(m, m, p1, cm, sm, out);
    for (int l = m + 1; l <= lmax; ++l) {
      const double p = RunA(l, m) * cos_theta * p1 - RunB(l, m) * p2;
      StorePair(l, m, p, cm, sm, out);
      p2 = p1;
      p1 = p;
    }
  }
}

Eigen::MatrixXd ShBasisMatrix(int lmax, const std::vector<Eigen::Vector3d>& dirs) {
  CheckLmax(lmax);
  const int k = ShCount(lmax);
  Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> a(dirs.size(), k);
  EvalShBatch(lmax, dirs.data(), static_cast<int>(dirs.size()), a.data());
  return a;
}

void EvalShBatch(int lmax, const Eigen::Vector3d* dirs, int count, double* out) {
  CheckLmax(lmax);
  const int k = ShCount(lmax);
  for (int i = 0; i < count; ++i) EvalSh(lmax, dirs[i], out + static_cast<size_t>(i) * k);
}

int ShBand(int k) {
  int l = static_cast<int>(std::sqrt(static_cast<double>(k)));
  while (l * l > k) --l;
  while ((l + 1) * (l + 1) <= k) ++l;
  return l;
}

Eigen::MatrixXd ShFromBasis(ShBasisKind basis, int lmax) {
  CheckLmax(lmax);
  const int k = ShCount(lmax);
  if (basis == ShBasisKind::kSh) return Eigen::MatrixXd::Identity(k, k);
  // Exact hemisphere quadrature: products of bands <= lmax are polynomials of degree <= 2 lmax in
  // z (Gauss–Legendre on [0, 1], lmax + 1 nodes) and trigonometric of degree <= 2 lmax in φ.
  std::vector<double> z, wz;
  GaussLegendreNodes(lmax + 1, 0.0, 1.0, &z, &wz);
  const int n_phi = 2 * lmax + 2;
  std::vector<Eigen::Vector3d> dirs;
  std::vector<double> sqrt_w;
  for (size_t i = 0; i < z.size(); ++i) {
    const double s = std::sqrt(std::max(0.0, 1.0 - z[i] * z[i]));
    for (int j = 0; j < n_phi; ++j) {
      const double phi = 2.0 * kPi * j / n_phi;
      dirs.emplace_back(s * std::cos(phi), s * std::sin(phi), z[i]);
      sqrt_w.push_back(std::sqrt(wz[i] * 2.0 * kPi / n_phi));
    }
  }
  const Eigen::Map<const Eigen::VectorXd> sw(sqrt_w.data(), sqrt_w.size());
  const Eigen::MatrixXd a = sw.asDiagonal() * ShBasisMatrix(lmax, dirs);
  Eigen::MatrixXd r = Eigen::HouseholderQR<Eigen::MatrixXd>(a).matrixQR().topRows(k);
  r = r.triangularView<Eigen::Upper>();
  for (int i = 0; i < k; ++i) {
    if (r(i, i) < 0.0) r.row(i) *= -1.0;
  }
  return r.triangularView<Eigen::Upper>().solve(Eigen::MatrixXd::Identity(k, k));
}

Eigen::VectorXd LightVectorInBasis(ShBasisKind basis, int lmax, const Eigen::VectorXd& y_sh) {
  if (y_sh.size() != ShCount(lmax))
    throw std::invalid_argument("LightVectorInBasis: vector size does not match lmax");
  if (basis == ShBasisKind::kSh) return y_sh;
  return ShFromBasis(basis, lmax).transpose() * y_sh;
}

Eigen::Vector3d ShDirection(double theta, double phi) {
  const double s = std::sin(theta);
  return {s * std::cos(phi), s * std::sin(phi), std::cos(theta)};
}

}  // namespace pif
