#pragma once
// The linear part of the mirror's reflection fit (see mirror_reflection.h): given a hypothesis's
// prediction, the reflectance and the per-pixel and per-frame terms by weighted least squares.
// Internal to calibration/mirror/mirror_reflection.cc.

#include <Eigen/Core>

namespace pif::mirror_detail {

// Subtracts from each row its mean weighted by `w`.
void CentreRows(const Eigen::MatrixXd& w, Eigen::MatrixXd* x);

// The residuals of a = R m + c + s g weighted by `w`, by least squares: R one number, c one per
// pixel (what does not change with the light) and, when `g` (one per pixel, Predictor::Predict's
// sheen) is not empty, s one per frame (the table's sheen seen from the mirror less that seen by
// the camera); R returned in `reflectance`. c is eliminated by centring each pixel's row, which
// leaves normal equations in R and the s (their common offset, which c takes, held by a ridge).
Eigen::MatrixXd Residuals(const Eigen::MatrixXd& a, const Eigen::MatrixXd& m,
                          const Eigen::VectorXd& g, const Eigen::MatrixXd& w, double* reflectance);

}  // namespace pif::mirror_detail
