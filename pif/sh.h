#pragma once
// The real spherical-harmonic basis of the paper's appendix (Wong et al., "Image-based relighting
// as the sampling and reconstruction of the plenoptic illumination function"):
//   Y_lm = N_lm P_l^|m|(cos θ) cos(mφ)  (m > 0),  N_l0 P_l0(cos θ) / sqrt(2)  (m = 0),
//   Y_lm = N_lm P_l^|m|(cos θ) sin(|m|φ) (m < 0),  N_lm = sqrt((2l+1)/(2π) (l-|m|)!/(l+|m|)!),
// orthonormal on the sphere, with the Condon–Shortley phase (-1)^m inside P_l^m, so
// Y_1,1(+x) = -0.4886025119029199. θ is measured from +z, φ from +x (the light frame).
// Values are stored in ShIndex(l, m) = l^2 + l + m order (pif/image.h). No factorials anywhere:
// both evaluators use normalized recurrences, stable in double to well beyond l = 100.

#include <vector>

#include <Eigen/Core>

#include "pif/image.h"

namespace pif {

// Highest band served by the unrolled fixed-order path of EvalSh (larger lmax uses a run-time
// recurrence of the same Cartesian form).
constexpr int kShFastLmax = 8;

// Evaluates Y_lm(dir) for l = 0..lmax into out[0 .. ShCount(lmax)). `dir` is a unit vector in the
// light frame (z clamped to [-1, 1]); no trigonometry and no division, so poles are exact. Uses
// polynomials in (x, y, z) unrolled at compile time for lmax <= kShFastLmax. Throws
// std::invalid_argument for lmax < 0.
void EvalSh(int lmax, const Eigen::Vector3d& dir, double* out);

// Single-precision variant of EvalSh (same conventions; relative error about 1e-6 at lmax = 8).
void EvalSh(int lmax, const Eigen::Vector3f& dir, float* out);

// Slow, obviously correct reference: θ = acos(clamp(z)), sin θ = hypot(x, y), φ = atan2(y, x),
// the normalized associated-Legendre recurrence in θ and std::cos/sin(mφ). Same output as EvalSh.
void EvalShReference(int lmax, const Eigen::Vector3d& dir, double* out);

// Basis matrix A with A(i, k) = Y_k(dirs[i]): one row per direction, ShCount(lmax) columns.
Eigen::MatrixXd ShBasisMatrix(int lmax, const std::vector<Eigen::Vector3d>& dirs);

// Batch evaluation into a caller-owned row-major buffer: out[i * ShCount(lmax) + k] = Y_k(dirs[i]).
void EvalShBatch(int lmax, const Eigen::Vector3d* dirs, int count, double* out);

// Band l of coefficient index k (inverse of ShIndex): l = floor(sqrt(k)).
int ShBand(int k);

// Unit direction of spherical angles (θ from +z, φ from +x) in the light frame.
Eigen::Vector3d ShDirection(double theta, double phi);

// Matrix T (ShCount(lmax) square, upper triangular) with c_sh = T u for coefficients u in `basis`
// (identity for kSh). For kHemisphereSh, B = Y T is orthonormal on the upper hemisphere: T = R^-1
// from the QR factor R (positive diagonal) of the SH basis under exact hemisphere quadrature.
Eigen::MatrixXd ShFromBasis(ShBasisKind basis, int lmax);

// Light vector in `basis`: y_u = T^T y_sh, so that Σ u_k y_u,k = Σ c_k y_sh,k.
Eigen::VectorXd LightVectorInBasis(ShBasisKind basis, int lmax, const Eigen::VectorXd& y_sh);

}  // namespace pif
