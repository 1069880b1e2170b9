#include "capture/spot_aim.h"

#include <ceres/ceres.h>
#include <stdexcept>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>

#include "geometry/camera.h"
#include "pif/util/parallel_for.h"

namespace pif {
namespace {

constexpr double kDeg = M_PI / 180;
constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();
// Blocks within this angle of the cone's edge (either side) all take part in a frame's aim.
constexpr double kEdgeBandDeg = 10;

// The cone's smoothstep between the cosines of its outer and inner angle (as the build's Cone).
template <typename T, typename C>
T ConeOf(const T& cos_axis, const C& cos_inner, const C& cos_outer) {
  const T x = (cos_axis - cos_outer) / (cos_inner - cos_outer);
  if (x <= T(0)) return T(0);
  if (x >= T(1)) return T(1);
  return x * x * (T(3) - T(2) * x);
}

// One block's sample in one frame, with what the model needs of its geometry.
struct Sample {
  Eigen::Vector3d from_light;  // unit, from the light to the block's point
  double shading;              // max(0, n.u) / r^2, relative to the image centre's
  double value;                // Y_fb
};

// Y_fb = exp(log_power) rho g cone(aim . from_light) for a frame's aim and power (rho fixed).
struct AimResidual {
  AimResidual(const Sample& s, double albedo, double cos_inner, double cos_outer)
      : s_(s), gain_(albedo * s.shading), cos_inner_(cos_inner), cos_outer_(cos_outer) {}
  template <typename T>
  bool operator()(const T* aim, const T* log_power, T* residual) const {
    const T c =
        aim[0] * s_.from_light.x() + aim[1] * s_.from_light.y() + aim[2] * s_.from_light.z();
    residual[0] = exp(log_power[0]) * gain_ * ConeOf(c, cos_inner_, cos_outer_) - s_.value;
    return true;
  }
  Sample s_;
  double gain_, cos_inner_, cos_outer_;
};

// The same with the cone's two angles (degrees) free and the aim and power fixed.
struct ConeResidual {
  ConeResidual(const Sample& s, double albedo, const Eigen::Vector3d& aim, double power)
      : cos_axis_(aim.dot(s.from_light)), gain_(power * albedo * s.shading), value_(s.value) {}
  template <typename T>
  bool operator()(const T* cone_deg, T* residual) const {
    const T cos_inner = cos(cone_deg[0] * kDeg), cos_outer = cos(cone_deg[1] * kDeg);
    residual[0] = gain_ * ConeOf(T(cos_axis_), cos_inner, cos_outer) - value_;
    return true;
  }
  double cos_axis_, gain_, value_;
};

// A weak prior holding an aim near its start (unobservable where the cone covers the table).
struct AimPrior {
  AimPrior(const Eigen::Vector3d& start, double sigma) : start_(start), inv_sigma_(1 / sigma) {}
  template <typename T>
  bool operator()(const T* aim, T* residual) const {
    for (int k = 0; k < 3; ++k) residual[k] = (aim[k] - start_[k]) * inv_sigma_;
    return true;
  }
  Eigen::Vector3d start_;
  double inv_sigma_;
};

double Median(std::vector<double> v) {
  if (v.empty()) return 0;
  std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
  return v[v.size() / 2];
}

}  // namespace

bool SpotAimOptions::Check(std::string* why) const {
  if (thumb_max_px < 8) return *why = "the aim's thumbnail must be 8 px or more", false;
  if (!(cone_inner_deg >= 0 && cone_inner_deg < cone_outer_deg && cone_outer_deg < 90))
    return *why = "cone angles must satisfy 0 <= inner < outer < 90 degrees", false;
  if (rounds < 1) return *why = "the aim estimate needs 1 round or more", false;
  if (!(prior_deg > 0 && loss_scale > 0)) return *why = "prior_deg, loss_scale must be > 0", false;
  return true;
}

SpotAimEstimator::SpotAimEstimator(const Rig& rig, const SpotAimOptions& o) : options_(o) {
  std::string why;
  if (!o.Check(&why)) throw std::invalid_argument(why);
  if (!rig.table) throw std::invalid_argument("the spot's aim needs the rig's table plane");
  const Camera& cam = rig.camera;
  const Plane& table = rig.table->plane;
  block_px_ = (std::max(cam.width_px, cam.height_px) + o.thumb_max_px - 1) / o.thumb_max_px;
  // The table's point of a pixel's ray (none behind the camera or on a sphere).
  auto table_point = [&](double x, double y, double margin_px, Eigen::Vector3d* p) {
    const ViewRay r = PixelToRay(cam, {x, y});
    const double nd = table.normal_in_cam.dot(r.dir_in_cam);
    if (std::abs(nd) < 1e-9) return false;
    const double t = (-table.distance - table.normal_in_cam.dot(r.origin_in_cam)) / nd;
    if (!(t > 0)) return false;
    for (const RigSphere& s : rig.spheres) {
      const Eigen::Vector3d oc = r.origin_in_cam - s.center_in_cam;
      const double along = -oc.dot(r.dir_in_cam);
      const double miss = (oc + along * r.dir_in_cam).norm();
      const double margin = cam.projection == Projection::kOrthographic
                                ? margin_px / cam.fx_px
                                : margin_px * s.center_in_cam.z() / cam.fx_px;
      if (miss < s.radius + margin) return false;  // on the sphere or its shadowed foot
    }
    *p = r.origin_in_cam + t * r.dir_in_cam;
    return true;
  };
  normal_ = table.normal_in_cam.normalized();
  Eigen::Vector3d centre;
  if (!table_point(0.5 * (cam.width_px - 1), 0.5 * (cam.height_px - 1), 0, &centre)) {
    unusable_ = "the image centre does not see the table (no start for the aims)";
    return;
  }
  centre_ = centre;
  const ViewRay centre_ray = PixelToRay(cam, {0.5 * (cam.width_px - 1), 0.5 * (cam.height_px - 1)});
  if (normal_.dot(centre_ray.dir_in_cam) > 0) normal_ = -normal_;  // towards the camera
  const int bx = cam.width_px / block_px_, by = cam.height_px / block_px_;
  for (int y = 0; y < by; ++y)
    for (int x = 0; x < bx; ++x) {
      Block b{x * block_px_, y * block_px_, {}};
      const double cx = b.x0 + 0.5 * (block_px_ - 1), cy = b.y0 + 0.5 * (block_px_ - 1);
      if (table_point(cx, cy, 1.5 * block_px_, &b.point)) blocks_.push_back(b);
    }
}

void SpotAimEstimator::Add(int log_index, const Eigen::Vector3d& light_in_cam,
                           const LinearFrame& frame, const PlanarImage* ambient) {
  if (!unusable_.empty()) return;
  const PlanarImage& p = frame.radiance;
  const bool sub = ambient && ambient->width() == p.width() && ambient->height() == p.height();
  log_index_.push_back(log_index);
  lights_.push_back(light_in_cam);
  const int channels = p.planes(), n = block_px_;
  for (const Block& b : blocks_) {
    double sum = 0;
    bool clipped = false;
    for (int y = b.y0; y < b.y0 + n && !clipped; ++y)
      for (int x = b.x0; x < b.x0 + n; ++x) {
        const size_t at = static_cast<size_t>(y) * p.width() + x;
        if (!frame.clipped.empty() && frame.clipped[at]) clipped = true;
        for (int c = 0; c < channels; ++c)
          sum += p.plane(c)[at] - (sub ? ambient->plane(c)[at] : 0.0f);
      }
    values_.push_back(clipped ? kNaN : static_cast<float>(sum / (n * n * channels)));
  }
}

Status SpotAimEstimator::Estimate(LightLog* log, SpotAimReport* rep) {
  const auto t0 = std::chrono::steady_clock::now();
  *rep = SpotAimReport{};
  if (!unusable_.empty()) return Status::InvalidInput(unusable_);
  const int F = frames(), N = static_cast<int>(blocks_.size());
  if (F == 0 || N == 0) return Status::InvalidInput("no frame or no table block for the aim");
  std::vector<double> lit;
  for (float v : values_)
    if (v > 0) lit.push_back(v);
  const double unit = Median(lit);
  if (!(unit > 0)) return Status::InvalidInput("no table block is lit in any frame");
  // Geometry of every sample; the shading relative to the image centre's from the first light.
  const double ref_d2 = (lights_[0] - centre_).squaredNorm();
  std::vector<Sample> s(static_cast<size_t>(F) * N);
  for (int f = 0; f < F; ++f)
    for (int b = 0; b < N; ++b) {
      Sample& x = s[static_cast<size_t>(f) * N + b];
      const Eigen::Vector3d to_light = lights_[f] - blocks_[b].point;
      const double d2 = to_light.squaredNorm();
      x.from_light = -to_light / std::sqrt(d2);
      x.shading = std::max(0.0, -normal_.dot(x.from_light)) * ref_d2 / d2;
      x.value = values_[static_cast<size_t>(f) * N + b] / unit;
    }
  std::vector<Eigen::Vector3d> aim(F), start(F);
  std::vector<double> log_power(F, 0.0);
  for (int f = 0; f < F; ++f) {
    const LightLogEntry& e = log->frames.at(log_index_[f]);
    start[f] = e.aim_in_cam ? e.aim_in_cam->normalized()
                            : Eigen::Vector3d((centre_ - lights_[f]).normalized());
    aim[f] = start[f];
  }
  double inner = options_.cone_inner_deg, outer = options_.cone_outer_deg;
  std::vector<double> albedo(N, 0.0);
  auto model = [&](int f, int b) {
    const Sample& x = s[static_cast<size_t>(f) * N + b];
    return std::exp(log_power[f]) * x.shading *
           ConeOf(aim[f].dot(x.from_light), std::cos(inner * kDeg), std::cos(outer * kDeg));
  };
  for (int round = 0; round < options_.rounds; ++round) {
    // Albedo: least squares over the frames, given aims and powers; from the samples well inside
    // the cone (where an aim error changes nothing) when the block has them.
    const double cos_core = std::cos(std::max(0.0, inner - kEdgeBandDeg) * kDeg);
    for (int b = 0; b < N; ++b) {
      double num = 0, den = 0, core_num = 0, core_den = 0;
      for (int f = 0; f < F; ++f) {
        const Sample& x = s[static_cast<size_t>(f) * N + b];
        if (!std::isfinite(x.value)) continue;
        const double m = model(f, b);
        num += m * x.value, den += m * m;
        if (aim[f].dot(x.from_light) > cos_core) core_num += m * x.value, core_den += m * m;
      }
      albedo[b] = core_den > 0 ? core_num / core_den : den > 0 ? num / den : 0;
    }
    // Each frame's aim and power, given the albedo.
    ParallelFor(F, options_.threads, [&](int f) {
      ceres::Problem::Options po;
      po.loss_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
      ceres::CauchyLoss loss(options_.loss_scale);
      ceres::Problem problem(po);
      double a[3] = {aim[f].x(), aim[f].y(), aim[f].z()};
      // The aim is seen only near the cone's edge; elsewhere every 4th block keeps the power.
      const double cos_near = std::cos(std::max(0.0, inner - kEdgeBandDeg) * kDeg);
      const double cos_far = std::cos(std::min(89.0, outer + kEdgeBandDeg) * kDeg);
      for (int b = 0; b < N; ++b) {
        const Sample& x = s[static_cast<size_t>(f) * N + b];
        if (!std::isfinite(x.value) || !(albedo[b] > 0) || x.shading <= 0) continue;
        const double c = aim[f].dot(x.from_light);
        if ((c > cos_near || c < cos_far) && b % 4 != 0) continue;
        problem.AddResidualBlock(
            new ceres::AutoDiffCostFunction<AimResidual, 1, 3, 1>(
                new AimResidual(x, albedo[b], std::cos(inner * kDeg), std::cos(outer * kDeg))),
            &loss, a, &log_power[f]);
      }
      if (problem.NumResidualBlocks() == 0) return;
      problem.AddResidualBlock(new ceres::AutoDiffCostFunction<AimPrior, 3, 3>(
                                   new AimPrior(start[f], std::sin(options_.prior_deg * kDeg))),
                               nullptr, a);
      problem.SetManifold(a, new ceres::SphereManifold<3>());
      ceres::Solver::Options so;
      so.linear_solver_type = ceres::DENSE_QR;
      so.max_num_iterations = 15;
      so.num_threads = 1;
      ceres::Solver::Summary summary;
      ceres::Solve(so, &problem, &summary);
      aim[f] = Eigen::Vector3d(a[0], a[1], a[2]).normalized();
    });
    // The powers' common scale belongs to the albedo: keep their median at 1.
    std::vector<double> lp(log_power);
    const double m = Median(lp);
    for (double& p : log_power) p -= m;
    if (options_.fit_cone) {
      // The two angles over (at most 40 evenly spaced) frames, aims and powers fixed; the next
      // round's albedo and aims take them up.
      double cone[2] = {inner, outer};
      ceres::Problem::Options po;
      po.loss_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
      ceres::CauchyLoss loss(options_.loss_scale);
      ceres::Problem problem(po);
      const int step = std::max(1, F / 40);
      for (int f = 0; f < F; f += step)
        for (int b = 0; b < N; ++b) {
          const Sample& x = s[static_cast<size_t>(f) * N + b];
          if (!std::isfinite(x.value) || !(albedo[b] > 0) || x.shading <= 0) continue;
          problem.AddResidualBlock(
              new ceres::AutoDiffCostFunction<ConeResidual, 1, 2>(
                  new ConeResidual(x, albedo[b], aim[f], std::exp(log_power[f]))),
              &loss, cone);
        }
      problem.SetParameterLowerBound(cone, 0, 1.0);
      problem.SetParameterUpperBound(cone, 1, 89.0);
      ceres::Solver::Options so;
      so.linear_solver_type = ceres::DENSE_QR;
      so.max_num_iterations = 30;
      so.num_threads = options_.threads;
      ceres::Solver::Summary summary;
      ceres::Solve(so, &problem, &summary);
      if (cone[0] > 0 && cone[0] + 1 < cone[1]) inner = cone[0], outer = cone[1];
    }
  }
  std::vector<double> change, resid;
  for (int f = 0; f < F; ++f) {
    log->frames.at(log_index_[f]).aim_in_cam = aim[f];
    change.push_back(std::acos(std::clamp(aim[f].dot(start[f]), -1.0, 1.0)) / kDeg);
    for (int b = 0; b < N; ++b) {
      const Sample& x = s[static_cast<size_t>(f) * N + b];
      if (std::isfinite(x.value) && albedo[b] > 0)
        resid.push_back(std::abs(model(f, b) * albedo[b] - x.value));
    }
  }
  log->spot_cone_deg = Eigen::Vector2d(inner, outer);
  rep->frames = F;
  rep->blocks = N;
  rep->cone_inner_deg = inner, rep->cone_outer_deg = outer;
  rep->aim_change_median_deg = Median(change);
  rep->residual_rel_median = Median(resid);
  rep->seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return Status::Ok();
}

}  // namespace pif
