#include "calibration/spheres/sphere_fit.h"

#include <ceres/ceres.h>
#include <ceres/covariance.h>
#include <ceres/manifold.h>

#include <Eigen/Dense>
#include <cmath>
#include <numbers>
#include <opencv2/core.hpp>
#include <sstream>
#include <stdexcept>

#include "calibration/internal/sphere_residuals.h"

namespace pif {

bool EdgeOptions::Check(std::string* why) const {
  if (rays < 8) return *why = "edge.rays must be >= 8", false;
  if (!(search_px > 0)) return *why = "edge.search_px must be > 0", false;
  if (!(step_px > 0) || step_px > search_px)
    return *why = "edge.step_px must be in (0, search_px]", false;
  if (!(smooth_px >= 0)) return *why = "edge.smooth_px must be >= 0", false;
  if (!(min_contrast >= 0)) return *why = "edge.min_contrast must be >= 0", false;
  return true;
}

bool SphereRefineOptions::Check(std::string* why) const {
  if (!(huber_px > 0)) return *why = "sphere.huber_px must be > 0", false;
  if (!(contact_sigma_m > 0)) return *why = "sphere.contact_sigma_m must be > 0", false;
  if (max_iterations < 1) return *why = "sphere.max_iterations must be >= 1", false;
  if (!(outline_bias_px >= 0)) return *why = "sphere.outline_bias_px must be >= 0", false;
  return true;
}

std::string SphereRefineSummary::BriefReport() const {
  std::ostringstream s;
  s << (converged ? "converged" : "NOT converged") << ", " << edge_points << " edge points, rms "
    << rms_px << " px, " << outliers << " outliers";
  return s.str();
}

bool SampleBilinear(const cv::Mat& img, double x, double y, double* v) {
  if (!(x >= 0 && y >= 0 && x <= img.cols - 1 && y <= img.rows - 1)) return false;
  const int x0 = std::min(static_cast<int>(x), img.cols - 2);
  const int y0 = std::min(static_cast<int>(y), img.rows - 2);
  const double fx = x - x0, fy = y - y0;
  const float* r0 = img.ptr<float>(y0);
  const float* r1 = img.ptr<float>(y0 + 1);
  *v =
      (1 - fy) * ((1 - fx) * r0[x0] + fx * r0[x0 + 1]) + fy * ((1 - fx) * r1[x0] + fx * r1[x0 + 1]);
  return true;
}

namespace {

// The derivative-of-Gaussian kernel with sigma in samples (a central difference when sigma = 0).
std::vector<double> DerivativeKernel(double sigma) {
  if (sigma < 0.5) return {0.5, 0.0, -0.5};
  const int half = static_cast<int>(std::ceil(3 * sigma));
  std::vector<double> k(2 * half + 1);
  double norm = 0;
  for (int i = -half; i <= half; ++i) {
    k[i + half] = -i * std::exp(-0.5 * i * i / (sigma * sigma));
    norm += -i * k[i + half];
  }
  for (double& v : k) v /= -norm;  // correlating with k gives +1 for a unit ramp
  return k;
}

// Adds |profile (*) kernel| to `acc` over samples [first, last] (the kernel must fit).
void AccumulateDerivative(const std::vector<double>& profile, const std::vector<double>& kernel,
                          int first, int last, double weight, std::vector<double>* acc) {
  const int half = static_cast<int>(kernel.size()) / 2;
  for (int i = first; i <= last; ++i) {
    double s = 0;
    for (int j = -half; j <= half; ++j) s += kernel[j + half] * profile[i - j];
    (*acc)[i] += weight * std::abs(s);
  }
}

// The sub-pixel position (in samples) of the peak of `d` in [first, last] (a parabola through
// the three samples around the largest one).
double PeakOf(const std::vector<double>& d, int first, int last) {
  int best = first;
  for (int i = first; i <= last; ++i) {
    if (d[i] > d[best]) best = i;
  }
  const double denom = d[best - 1] - 2 * d[best] + d[best + 1];
  const double delta = denom < 0 ? 0.5 * (d[best - 1] - d[best + 1]) / denom : 0.0;
  return best + std::clamp(delta, -0.5, 0.5);
}

}  // namespace

namespace {

// The summed derivative profiles of FindSilhouetteEdges, one search line at a time.
class EdgeProfiles {
 public:
  EdgeProfiles(const std::vector<cv::Mat>& frames, const Ellipse& guess, const EdgeOptions& options)
      : frames_(frames), guess_(guess), options_(options), conic_(guess.Conic()) {
    for (const cv::Mat& f : frames) {
      if (f.type() != CV_32FC1) throw std::invalid_argument("FindSilhouetteEdges: need CV_32FC1");
      double lo, hi;
      cv::minMaxLoc(f, &lo, &hi);
      min_step_.push_back(options.min_contrast * (hi - lo));
    }
    kernel_ = DerivativeKernel(options.smooth_px / options.step_px);
    const int half_kernel = static_cast<int>(kernel_.size()) / 2;
    const int search = static_cast<int>(std::round(options.search_px / options.step_px));
    const int margin = half_kernel + 2;  // samples beyond the search range the kernel needs
    samples_ = 2 * (search + margin) + 1;
    start_px_ = -(search + margin) * options.step_px;
    tail_ = margin;  // samples averaged at each end for the contrast
    first_ = margin - 1, last_ = margin + 2 * search + 1;  // peak range plus one each side
    profile_.resize(samples_);
    acc_.resize(samples_);
  }

  // Sums line k's derivative magnitudes over the frames; false if no frame has enough contrast
  // (or the line leaves the image).
  bool Line(int k) {
    p0_ = guess_.PointAt(2 * std::numbers::pi * k / options_.rays);
    normal_ = (conic_ * Eigen::Vector3d(p0_.x(), p0_.y(), 1)).head<2>().normalized();
    std::fill(acc_.begin(), acc_.end(), 0.0);
    int used = 0;
    for (size_t f = 0; f < frames_.size(); ++f) {
      bool inside = true;
      for (int j = 0; j < samples_ && inside; ++j) {
        const Eigen::Vector2d q = p0_ + normal_ * (start_px_ + j * options_.step_px);
        inside = SampleBilinear(frames_[f], q.x(), q.y(), &profile_[j]);
      }
      if (!inside) return false;
      double in = 0, out = 0;
      for (int j = 0; j < tail_; ++j) {
        in += profile_[j];
        out += profile_[samples_ - 1 - j];
      }
      const double step = std::abs(out - in) / tail_;
      if (step <= min_step_[f]) continue;
      // Frames where the silhouette is a clear step weigh more than those where a shadow or a
      // shading terminator meets it.
      AccumulateDerivative(profile_, kernel_, first_, last_, step, &acc_);
      ++used;
    }
    return used > 0;
  }

  // The strongest peak of the current line (offset from the outline along the normal, pixels).
  double Peak() const { return Offset(PeakOf(acc_, first_ + 1, last_ - 1)); }

  // All local maxima of the current line reaching `relative` of its strongest.
  void Candidates(int k, double relative, double max_width_px,
                  std::vector<EdgeCandidate>* out) const {
    const int lo = first_ + 1, hi = last_ - 1;
    const double top = *std::max_element(acc_.begin() + lo, acc_.begin() + hi + 1);
    for (int i = lo; i <= hi; ++i) {
      if (!(acc_[i] >= acc_[i - 1] && acc_[i] > acc_[i + 1] && acc_[i] >= relative * top)) continue;
      const double denom = acc_[i - 1] - 2 * acc_[i] + acc_[i + 1];
      const double delta = denom < 0 ? 0.5 * (acc_[i - 1] - acc_[i + 1]) / denom : 0.0;
      int left = i, right = i;
      while (left > 0 && acc_[left] > 0.5 * acc_[i]) --left;
      while (right < samples_ - 1 && acc_[right] > 0.5 * acc_[i]) ++right;
      EdgeCandidate c;
      c.width_px = (right - left) * options_.step_px;
      if (c.width_px > max_width_px) continue;
      c.offset_px = Offset(i + std::clamp(delta, -0.5, 0.5));
      c.point_px = Point(c.offset_px);
      c.strength = acc_[i];
      c.line = k;
      out->push_back(c);
    }
  }

  Eigen::Vector2d Point(double offset_px) const { return p0_ + normal_ * offset_px; }

 private:
  double Offset(double at) const { return start_px_ + at * options_.step_px; }

  const std::vector<cv::Mat>& frames_;
  const Ellipse& guess_;
  const EdgeOptions& options_;
  Eigen::Matrix3d conic_;
  std::vector<double> min_step_, kernel_, profile_, acc_;
  int samples_ = 0, tail_ = 0, first_ = 0, last_ = 0;
  double start_px_ = 0;
  Eigen::Vector2d p0_, normal_;
};

}  // namespace

std::vector<Eigen::Vector2d> FindSilhouetteEdges(const std::vector<cv::Mat>& frames,
                                                 const Ellipse& guess, const EdgeOptions& options,
                                                 std::vector<int>* lines) {
  EdgeProfiles profiles(frames, guess, options);
  std::vector<Eigen::Vector2d> points;
  for (int k = 0; k < options.rays; ++k) {
    if (!profiles.Line(k)) continue;
    points.push_back(profiles.Point(profiles.Peak()));
    if (lines) lines->push_back(k);
  }
  return points;
}

std::vector<EdgeCandidate> FindEdgeCandidates(const std::vector<cv::Mat>& frames,
                                              const Ellipse& guess, const EdgeOptions& options,
                                              double min_relative_peak, double max_width_px) {
  EdgeProfiles profiles(frames, guess, options);
  std::vector<EdgeCandidate> out;
  for (int k = 0; k < options.rays; ++k) {
    if (profiles.Line(k)) profiles.Candidates(k, min_relative_peak, max_width_px, &out);
  }
  return out;
}

std::vector<Eigen::Vector2d> FindSilhouetteEdges(const cv::Mat& gray, const Ellipse& guess,
                                                 const EdgeOptions& options,
                                                 std::vector<int>* lines) {
  return FindSilhouetteEdges(std::vector<cv::Mat>{gray}, guess, options, lines);
}

std::vector<Eigen::Vector2d> SphereSilhouettePoints(const Camera& camera,
                                                    const Eigen::Vector3d& center_in_cam,
                                                    double radius, int n) {
  const Eigen::Vector3d axis = center_in_cam.normalized();
  const Eigen::Vector3d u = axis.unitOrthogonal(), v = axis.cross(u);
  const double a = std::asin(radius / center_in_cam.norm());
  std::vector<Eigen::Vector2d> pts;
  for (int i = 0; i < n; ++i) {
    const double t = 2 * std::numbers::pi * i / n;
    const Eigen::Vector3d d =
        std::cos(a) * axis + std::sin(a) * (std::cos(t) * u + std::sin(t) * v);
    pts.push_back(ProjectToPixel(camera, d));
  }
  return pts;
}

std::optional<SphereState> InitialSphere(const Camera& camera,
                                         const std::vector<Eigen::Vector2d>& edges_px,
                                         std::optional<double> radius, const Plane* plane) {
  std::vector<Eigen::Vector2d> undistorted;
  undistorted.reserve(edges_px.size());
  for (const auto& p : edges_px) undistorted.push_back(UndistortPixel(camera, p));
  const std::optional<Ellipse> e = FitEllipseDirect(undistorted);
  if (!e) return std::nullopt;
  const std::optional<SphereCone> cone = SphereConeFromConic(camera.K(), e->Conic());
  if (!cone) return std::nullopt;
  SphereState s;
  if (radius) {
    s.radius = *radius;
  } else {
    if (!plane) return std::nullopt;
    const std::optional<double> r = SphereRadiusOnPlane(*cone, *plane);
    if (!r) return std::nullopt;
    s.radius = *r;
    s.radius_known = false;
  }
  s.center_in_cam = SphereCenterFromCone(*cone, s.radius);
  return s;
}

SphereRefineSummary RefineSpheres(const Camera& camera,
                                  const std::vector<std::vector<Eigen::Vector2d>>& edges_px,
                                  const SphereRefineOptions& options,
                                  std::vector<SphereState>* spheres, Plane* plane) {
  if (camera.projection != Projection::kPerspective) {
    throw std::invalid_argument("RefineSpheres: needs a perspective camera");
  }
  if (edges_px.size() != spheres->size()) {
    throw std::invalid_argument("RefineSpheres: one edge list per sphere");
  }
  int resting = 0;
  for (const SphereState& s : *spheres) resting += s.on_plane;
  for (const SphereState& s : *spheres) {
    if (!s.radius_known && (options.plane_mode == PlaneMode::kNone || !s.on_plane)) {
      throw std::invalid_argument(
          "RefineSpheres: a sphere of unknown radius must rest on a known or estimated plane");
    }
  }
  if (options.plane_mode == PlaneMode::kEstimate && resting < 3) {
    throw std::invalid_argument("RefineSpheres: estimating the plane needs >= 3 resting spheres");
  }
  ceres::Problem problem;
  const bool use_plane = options.plane_mode != PlaneMode::kNone && resting > 0;
  std::vector<std::vector<Eigen::Vector3d>> rays(spheres->size());
  SphereRefineSummary summary;
  // Per sphere whose erosion is not solved, a shared bias of its edge points: 0 and held in the
  // solve, integrated out in the covariance (options.outline_bias_px).
  std::vector<double> bias(spheres->size(), 0.0);
  std::vector<char> eroding(spheres->size(), 0);
  for (size_t i = 0; i < spheres->size(); ++i) {
    SphereState& s = (*spheres)[i];
    eroding[i] = s.erosion_free && use_plane && s.on_plane && s.radius_known;
    double* shift = eroding[i] ? &s.erosion_px : &bias[i];
    for (const auto& p : edges_px[i]) {
      rays[i].push_back(PixelToRay(camera, p).dir_in_cam);
      problem.AddResidualBlock(ErodedSilhouetteResidual::Create(rays[i].back(), camera.fx_px),
                               new ceres::HuberLoss(options.huber_px), s.center_in_cam.data(),
                               &s.radius, shift);
    }
    if (!eroding[i] && problem.HasParameterBlock(shift)) problem.SetParameterBlockConstant(shift);
    summary.edge_points += static_cast<int>(edges_px[i].size());
    if (!problem.HasParameterBlock(&s.radius)) {
      throw std::invalid_argument("RefineSpheres: a sphere has no edge points");
    }
    if (s.radius_known) problem.SetParameterBlockConstant(&s.radius);
    if (use_plane && s.on_plane) {
      problem.AddResidualBlock(ContactResidual::Create(options.contact_sigma_m), nullptr,
                               plane->normal_in_cam.data(), &plane->distance,
                               s.center_in_cam.data(), &s.radius);
    }
  }
  if (use_plane) {
    plane->normal_in_cam.normalize();
    problem.SetManifold(plane->normal_in_cam.data(), new ceres::SphereManifold<3>());
    if (options.plane_mode == PlaneMode::kFixed) {
      problem.SetParameterBlockConstant(plane->normal_in_cam.data());
      problem.SetParameterBlockConstant(&plane->distance);
    }
  }
  ceres::Solver::Options solver;
  solver.linear_solver_type = ceres::DENSE_QR;
  solver.max_num_iterations = options.max_iterations;
  solver.function_tolerance = 1e-12;
  solver.parameter_tolerance = 1e-12;
  ceres::Solver::Summary ceres_summary;
  ceres::Solve(solver, &problem, &ceres_summary);
  summary.converged = ceres_summary.termination_type == ceres::CONVERGENCE;
  summary.message = ceres_summary.BriefReport();

  // Inlier RMS and the noise level that scales the covariances.
  double sum2 = 0;
  int inliers = 0;
  for (size_t i = 0; i < spheres->size(); ++i) {
    const SphereState& s = (*spheres)[i];
    for (const auto& ray : rays[i]) {
      double r;
      SilhouetteResidual(ray, camera.fx_px)(s.center_in_cam.data(), &s.radius, &r);
      if (eroding[i]) r += s.erosion_px;
      if (std::abs(r) > 3 * options.huber_px) {
        ++summary.outliers;
      } else {
        sum2 += r * r;
        ++inliers;
      }
    }
  }
  summary.rms_px = inliers > 0 ? std::sqrt(sum2 / inliers) : 0;
  const int params = ceres_summary.num_effective_parameters;
  summary.noise_sigma_px = inliers > params ? std::sqrt(sum2 / (inliers - params)) : 0;
  if (!options.compute_covariance || !summary.converged) return summary;

  // The outlines' shared biases: free with their prior (whitened as the residuals are, by the
  // noise level that scales the covariance), so the covariance integrates them out.
  if (options.outline_bias_px > 0 && summary.noise_sigma_px > 0) {
    for (size_t i = 0; i < spheres->size(); ++i) {
      if (eroding[i] || !problem.HasParameterBlock(&bias[i])) continue;
      problem.SetParameterBlockVariable(&bias[i]);
      problem.AddResidualBlock(
          GaussianPrior::Create(options.outline_bias_px / summary.noise_sigma_px), nullptr,
          &bias[i]);
    }
  }
  ceres::Covariance::Options cov_options;
  cov_options.algorithm_type = ceres::DENSE_SVD;
  cov_options.null_space_rank = -1;
  ceres::Covariance covariance(cov_options);
  std::vector<std::pair<const double*, const double*>> blocks;
  for (const SphereState& s : *spheres) {
    blocks.emplace_back(s.center_in_cam.data(), s.center_in_cam.data());
    if (!s.radius_known) blocks.emplace_back(&s.radius, &s.radius);
  }
  const bool plane_free = use_plane && options.plane_mode == PlaneMode::kEstimate;
  if (plane_free) {
    blocks.emplace_back(plane->normal_in_cam.data(), plane->normal_in_cam.data());
    blocks.emplace_back(&plane->distance, &plane->distance);
  }
  if (!covariance.Compute(blocks, &problem)) return summary;
  const double var = summary.noise_sigma_px * summary.noise_sigma_px;
  for (SphereState& s : *spheres) {
    covariance.GetCovarianceBlock(s.center_in_cam.data(), s.center_in_cam.data(),
                                  s.center_cov.data());
    s.center_cov *= var;
    if (!s.radius_known) {
      double v;
      covariance.GetCovarianceBlock(&s.radius, &s.radius, &v);
      s.radius_std = std::sqrt(std::max(0.0, v * var));
    }
  }
  if (plane_free) {
    Eigen::Matrix3d cn;
    covariance.GetCovarianceBlock(plane->normal_in_cam.data(), plane->normal_in_cam.data(),
                                  cn.data());
    double v;
    covariance.GetCovarianceBlock(&plane->distance, &plane->distance, &v);
    summary.plane_normal_std_rad = std::sqrt(std::max(0.0, cn.trace() * var));
    summary.plane_distance_std = std::sqrt(std::max(0.0, v * var));
  }
  return summary;
}

}  // namespace pif
