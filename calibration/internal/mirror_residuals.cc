#include "calibration/internal/mirror_residuals.h"

#include <Eigen/Cholesky>

namespace pif::mirror_detail {

// Subtracts from each row its mean weighted by `w`.
void CentreRows(const Eigen::MatrixXd& w, Eigen::MatrixXd* x) {
  const Eigen::VectorXd sum_w = w.rowwise().sum().cwiseMax(1e-12);
  const Eigen::VectorXd mean =
      (w.array() * x->array()).rowwise().sum().matrix().cwiseQuotient(sum_w);
  x->colwise() -= mean;
}

// The residuals of a = R m + c + s g weighted by `w`, by least squares: R one number, c one per
// pixel (what does not change with the light) and, when `g` (one per pixel, Predictor::Predict's
// sheen) is not empty, s one per frame (the table's sheen seen from the mirror less that seen by
// the camera); R returned in `reflectance`. c is eliminated by centring each pixel's row, which
// leaves normal equations in R and the s (their common offset, which c takes, held by a ridge).
Eigen::MatrixXd Residuals(const Eigen::MatrixXd& a, const Eigen::MatrixXd& m,
                          const Eigen::VectorXd& g, const Eigen::MatrixXd& w, double* reflectance) {
  Eigen::MatrixXd ac = a, mc = m;
  CentreRows(w, &ac);
  CentreRows(w, &mc);
  const double am = (w.array() * ac.array() * mc.array()).sum();
  const double mm = (w.array() * mc.array().square()).sum();
  if (g.size() == 0 || !(mm > 0)) {
    *reflectance = mm > 0 ? am / mm : 0;
    return ac - *reflectance * mc;
  }
  const Eigen::Index nf = a.cols();
  const Eigen::MatrixXd wg = w.array().colwise() * g.array();
  const Eigen::VectorXd inv_w = w.rowwise().sum().cwiseMax(1e-12).cwiseInverse();
  Eigen::MatrixXd normal(nf + 1, nf + 1);  // unknowns: R, then s per frame
  Eigen::VectorXd rhs(nf + 1);
  normal(0, 0) = mm;
  rhs(0) = am;
  normal.block(0, 1, 1, nf) = (wg.array() * mc.array()).colwise().sum();
  normal.block(1, 0, nf, 1) = normal.block(0, 1, 1, nf).transpose();
  rhs.tail(nf) = (wg.array() * ac.array()).colwise().sum().transpose();
  Eigen::MatrixXd ss = -wg.transpose() * inv_w.asDiagonal() * wg;
  ss.diagonal() += (wg.array().colwise() * g.array()).colwise().sum().matrix().transpose();
  ss.diagonal().array() += 1e-12 * ss.trace() + 1e-300;
  normal.block(1, 1, nf, nf) = ss;
  const Eigen::VectorXd x = normal.ldlt().solve(rhs);
  *reflectance = x(0);
  const Eigen::RowVectorXd s = x.tail(nf).transpose();
  const Eigen::VectorXd mean_s = (w * s.transpose()).cwiseProduct(inv_w);  // per pixel
  return ac - *reflectance * mc -
         g.asDiagonal() *
             (Eigen::MatrixXd::Ones(a.rows(), 1) * s - mean_s * Eigen::RowVectorXd::Ones(nf));
}

}  // namespace pif::mirror_detail
