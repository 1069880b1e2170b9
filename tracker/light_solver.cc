#include "tracker/light_solver.h"

#include <ceres/loss_function.h>
#include <ceres/problem.h>
#include <ceres/solver.h>
#include <ceres/sphere_manifold.h>

#include <Eigen/Cholesky>
#include <cmath>

#include "tracker/triangulate.h"

namespace pif {
namespace {

constexpr double kRadToDeg = 180.0 / M_PI;

// The closed-form start: per-sphere reflected rays, then their intersection or mean direction.
struct ClosedForm {
  std::vector<Ray3> rays;
  Eigen::Vector3d mean_dir = Eigen::Vector3d::Zero();
  Eigen::Vector3d reference = Eigen::Vector3d::Zero();
};

bool MakeClosedForm(const std::vector<HighlightObservation>& obs, const ViewModel& view,
                    ClosedForm* cf, std::string* why) {
  for (const HighlightObservation& o : obs) {
    const std::optional<MirrorReflection> r = ReflectObservation(o, view);
    if (!r) {
      *why = "a highlight lies outside its sphere's image";
      return false;
    }
    cf->rays.push_back({r->point_in_cam, r->light_dir_in_cam});
    cf->mean_dir += r->light_dir_in_cam;
    cf->reference += o.sphere.center_in_cam;
  }
  cf->mean_dir.normalize();
  cf->reference /= static_cast<double>(obs.size());
  return true;
}

// Solves the problem with the light block `x` (3 values) and fills the residuals and covariance.
void SolveAndMeasure(const std::vector<HighlightObservation>& obs, const ViewModel& view,
                     bool light_inf, const LightSolveOptions& options, double* x,
                     LightEstimate* est) {
  ceres::Problem::Options po;
  po.cost_function_ownership = ceres::TAKE_OWNERSHIP;
  po.loss_function_ownership = ceres::TAKE_OWNERSHIP;
  po.manifold_ownership = ceres::TAKE_OWNERSHIP;
  ceres::Problem problem(po);
  for (const HighlightObservation& o : obs) {
    problem.AddResidualBlock(HighlightResidual::Create(o, view, light_inf),
                             new ceres::HuberLoss(options.huber_scale), x);
  }
  if (light_inf) problem.SetManifold(x, new ceres::SphereManifold<3>());
  if (options.refine) {
    ceres::Solver::Options so;
    so.linear_solver_type = ceres::DENSE_QR;
    so.max_num_iterations = options.max_iterations;
    so.num_threads = 1;
    so.logging_type = ceres::SILENT;
    so.minimizer_progress_to_stdout = false;
    ceres::Solver::Summary summary;
    ceres::Solve(so, &problem, &summary);
  }
  ceres::Problem::EvaluateOptions eo;
  eo.apply_loss_function = false;
  double cost = 0;
  std::vector<double> res;
  ceres::CRSMatrix jac;
  if (!problem.Evaluate(eo, &cost, &res, nullptr, options.covariance ? &jac : nullptr)) {
    est->ok = false;
    est->note = "the refined light has no visible highlight on some sphere";
    return;
  }
  est->residual_px.clear();
  double sq = 0;
  for (size_t i = 0; i < obs.size(); ++i) {
    const double r = std::hypot(res[2 * i], res[2 * i + 1]) * obs[i].sigma_px;
    est->residual_px.push_back(r);
    sq += r * r;
  }
  est->rms_px = std::sqrt(sq / obs.size());
  if (!options.covariance) return;
  Eigen::MatrixXd j = Eigen::MatrixXd::Zero(jac.num_rows, jac.num_cols);
  for (int r = 0; r < jac.num_rows; ++r) {
    for (int k = jac.rows[r]; k < jac.rows[r + 1]; ++k) j(r, jac.cols[k]) = jac.values[k];
  }
  const Eigen::MatrixXd info = j.transpose() * j;
  const Eigen::LDLT<Eigen::MatrixXd> ldlt(info);
  if (ldlt.info() != Eigen::Success || !(ldlt.vectorD().minCoeff() > 0)) return;
  // Residuals are in units of the prior sigma; an excess scatter inflates the covariance.
  const int dof = static_cast<int>(res.size()) - jac.num_cols;
  const double scale = dof > 0 ? std::max(1.0, 2 * cost / dof) : 1.0;
  const Eigen::MatrixXd cov =
      scale * ldlt.solve(Eigen::MatrixXd::Identity(jac.num_cols, jac.num_cols));
  if (light_inf) {
    est->dir_std_deg = std::sqrt(cov.trace()) * kRadToDeg;  // tangent basis is orthonormal
  } else {
    est->position_cov = cov;
    est->position_std_mm = std::sqrt(cov.trace()) * 1e3;
  }
}

void FillPoint(const std::vector<HighlightObservation>& obs, LightEstimate* est) {
  const Eigen::Vector3d d = est->position_in_cam - est->reference_in_cam;
  est->dir_in_cam = d.normalized();
  if (est->position_std_mm >= 0) {
    const Eigen::Matrix3d jd =
        (Eigen::Matrix3d::Identity() - est->dir_in_cam * est->dir_in_cam.transpose()) / d.norm();
    est->dir_std_deg = std::sqrt((jd * est->position_cov * jd.transpose()).trace()) * kRadToDeg;
  }
  est->sphere_dirs_in_cam.clear();
  for (const HighlightObservation& o : obs) {
    est->sphere_dirs_in_cam.push_back((est->position_in_cam - o.sphere.center_in_cam).normalized());
  }
}

}  // namespace

bool LightSolveOptions::Check(std::string* why) const {
  if (!(huber_scale > 0)) return *why = "huber_scale must be > 0", false;
  if (max_iterations < 1) return *why = "max_iterations must be >= 1", false;
  if (!(max_point_distance > 0)) return *why = "max_point_distance must be > 0", false;
  if (!(min_ray_eigen >= 0)) return *why = "min_ray_eigen must be >= 0", false;
  return true;
}

const char* LightModelName(LightModel m) {
  return m == LightModel::kPoint ? "point" : "directional";
}

std::optional<MirrorReflection> ReflectObservation(const HighlightObservation& obs,
                                                   const ViewModel& view) {
  if (view.orthographic) {
    const Eigen::Vector3d origin(obs.image_xy.x(), obs.image_xy.y(),
                                 obs.sphere.center_in_cam.z() - 10 * obs.sphere.radius);
    return ReflectViewRay(origin, Eigen::Vector3d::UnitZ(), obs.sphere);
  }
  const Eigen::Vector3d dir(obs.image_xy.x(), obs.image_xy.y(), 1.0);
  return ReflectViewRay(Eigen::Vector3d::Zero(), dir, obs.sphere);
}

std::optional<Eigen::Vector2d> PredictHighlight(const MirrorSphere& sphere, const ViewModel& view,
                                                const Eigen::Vector3d& light,
                                                bool light_at_infinity) {
  const RayEnd eye = view.orthographic ? RayEnd::Direction(-Eigen::Vector3d::UnitZ())
                                       : RayEnd::Point(Eigen::Vector3d::Zero());
  const RayEnd l = light_at_infinity ? RayEnd::Direction(light) : RayEnd::Point(light);
  const MirrorPointSolution s = SolveMirrorPoint(sphere, eye, l);
  if (s.status != MirrorPointStatus::kOk) return std::nullopt;
  return ViewProject<double>(view, s.point_in_cam);
}

LightEstimate SolveLight(const std::vector<HighlightObservation>& obs, const ViewModel& view,
                         const LightSolveOptions& options,
                         const std::optional<Eigen::Vector3d>& initial) {
  LightEstimate est;
  if (obs.empty()) {
    est.note = "no highlight";
    return est;
  }
  ClosedForm cf;
  if (!MakeClosedForm(obs, view, &cf, &est.note)) return est;
  est.reference_in_cam = cf.reference;
  // The point model needs 2+ rays that meet in front of the spheres, not too far.
  bool point_ok = false;
  Eigen::Vector3d start = Eigen::Vector3d::Zero();
  if (options.allow_point && obs.size() >= 2) {
    const RayIntersection x = IntersectRays(cf.rays, {}, options.min_ray_eigen);
    if (!x.ok) {
      est.note = "rays nearly parallel";
    } else if (x.min_ray_t <= 0) {
      est.note = "rays meet behind a sphere";
    } else if ((x.point - cf.reference).norm() > options.max_point_distance) {
      est.note = "light farther than max_point_distance";
    } else {
      point_ok = true;
      start = initial.value_or(x.point);
    }
  } else {
    est.note = obs.size() < 2 ? "one sphere" : "point model disabled";
  }
  if (point_ok) {
    double x[3] = {start.x(), start.y(), start.z()};
    est.model = LightModel::kPoint;
    est.ok = true;
    SolveAndMeasure(obs, view, false, options, x, &est);
    est.position_in_cam = Eigen::Vector3d(x[0], x[1], x[2]);
    if (est.ok) {
      FillPoint(obs, &est);
      return est;
    }
  }
  // Directional model on the unit sphere. Its reference is the mean highlight point, where the
  // reflected rays start: for a near light seen on one sphere the direction is exact there, while
  // from the sphere's centre it is off by up to radius / distance.
  double d[3] = {cf.mean_dir.x(), cf.mean_dir.y(), cf.mean_dir.z()};
  est.reference_in_cam.setZero();
  for (const Ray3& r : cf.rays) est.reference_in_cam += r.origin;
  est.reference_in_cam /= static_cast<double>(cf.rays.size());
  est.model = LightModel::kDirectional;
  est.ok = true;
  SolveAndMeasure(obs, view, true, options, d, &est);
  est.dir_in_cam = Eigen::Vector3d(d[0], d[1], d[2]).normalized();
  est.sphere_dirs_in_cam.assign(obs.size(), est.dir_in_cam);
  return est;
}

}  // namespace pif
