#include "apps/stability_cases.h"

#include <Eigen/Dense>
#include <cmath>
#include <functional>
#include <string>
#include <vector>

#include "pif/sh.h"
#include "pif/sh_fit.h"
#include "pif/util/random.h"

namespace pif {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr int kLmax = 4;
constexpr double kSaturation = 0.8;  // radiance at which the saturated case clips

Eigen::Vector3d Polar(double theta, double phi) {
  return {std::sin(theta) * std::cos(phi), std::sin(theta) * std::sin(phi), std::cos(theta)};
}

// A glossy surface's radiance: Lambert plus a Blinn-Phong lobe (viewer at +z, normal tilted).
double Glossy(const Eigen::Vector3d& l) {
  const Eigen::Vector3d n = Eigen::Vector3d(0.2, 0.1, 1.0).normalized();
  const double ndl = std::max(0.0, n.dot(l));
  const double ndh = std::max(0.0, n.dot((l + Eigen::Vector3d::UnitZ()).normalized()));
  return 0.6 * ndl + 0.5 * std::pow(ndh, 16.0) * (ndl > 0);
}

// The same surface in the shadow of a wall at x < 0 (lights from -x are blocked).
double Shadowed(const Eigen::Vector3d& l) { return l.x() < -0.2 ? 0.0 : Glossy(l); }

struct Case {
  std::string name;
  std::vector<Eigen::Vector3d> lights;
  std::function<double(const Eigen::Vector3d&)> f;
  double saturation = std::numeric_limits<double>::infinity();
};

std::vector<Case> Cases(uint64_t seed) {
  Rng rng(seed);
  std::vector<Case> cases;
  auto uniform_cap = [&](int n, double max_theta) {
    std::vector<Eigen::Vector3d> d;
    for (int i = 0; i < n; ++i)
      d.push_back(
          Polar(std::acos(1 - (1 - std::cos(max_theta)) * rng.Uniform()), 2 * kPi * rng.Uniform()));
    return d;
  };
  cases.push_back({"hemisphere_only", uniform_cap(60, kPi / 2), Glossy});
  std::vector<Eigen::Vector3d> cluster;  // a handheld sweep: 30 degrees wide, off-axis
  for (int i = 0; i < 80; ++i)
    cluster.push_back(Polar(0.9 + 0.25 * rng.Uniform(-1, 1), 0.6 + 0.25 * rng.Uniform(-1, 1)));
  cases.push_back({"clustered_handheld", cluster, Glossy});
  cases.push_back({"saturated_samples", uniform_cap(60, 1.4), Glossy, kSaturation});
  cases.push_back({"shadow_edge", uniform_cap(60, 1.4), Shadowed});
  std::vector<Eigen::Vector3d> arc;  // near-degenerate: one great-circle band of +-3 degrees
  for (int i = 0; i < 40; ++i)
    arc.push_back(Polar(rng.Uniform(-1.3, 1.3), 0.05 * rng.Uniform(-1, 1)).normalized());
  for (Eigen::Vector3d& d : arc)
    if (d.z() < 0) d = -d;
  cases.push_back({"near_degenerate_arc", arc, Glossy});
  return cases;
}

// RMS of fitted minus true over directions.
double RmsError(const Eigen::VectorXd& c_sh, const std::vector<Eigen::Vector3d>& dirs,
                const std::function<double(const Eigen::Vector3d&)>& f) {
  const Eigen::VectorXd fit = ShBasisMatrix(kLmax, dirs) * c_sh;
  double se = 0;
  for (size_t i = 0; i < dirs.size(); ++i) se += std::pow(fit[i] - f(dirs[i]), 2);
  return std::sqrt(se / dirs.size());
}

}  // namespace

nlohmann::ordered_json MeasureFitStability(uint64_t seed) {
  nlohmann::ordered_json rows = nlohmann::ordered_json::array();
  Rng rng(seed + 1);
  std::vector<Eigen::Vector3d> hemisphere;  // evaluation directions over the upper hemisphere
  for (int i = 0; i < 2000; ++i)
    hemisphere.push_back(Polar(std::acos(rng.Uniform()), 2 * kPi * rng.Uniform()));
  for (const Case& c : Cases(seed)) {
    ShFitOptions o;
    o.lmax = kLmax;
    o.allow_rank_deficient = true;
    o.saturation_level = c.saturation;
    const ShFitter fitter(c.lights, o);
    Eigen::MatrixXd samples(c.lights.size(), 1);
    for (size_t i = 0; i < c.lights.size(); ++i)
      samples(i, 0) = std::min(c.f(c.lights[i]), c.saturation);
    Eigen::MatrixXd u;
    const PixelFitInfo info = fitter.FitPixel(samples, &u);
    const Eigen::VectorXd c_sh = ShFromBasis(fitter.summary().basis, kLmax) * u.col(0);
    // The sampled region: directions within the lights' spread (nearest light within 15 deg).
    std::vector<Eigen::Vector3d> sampled;
    for (const Eigen::Vector3d& d : hemisphere) {
      double best = -1;
      for (const Eigen::Vector3d& l : c.lights) best = std::max(best, d.dot(l.normalized()));
      if (best > std::cos(15 * kPi / 180)) sampled.push_back(d);
    }
    const ShFitSummary& s = fitter.summary();
    nlohmann::ordered_json row;
    row["case"] = c.name;
    row["lights"] = c.lights.size();
    row["condition"] = std::isfinite(s.condition) ? nlohmann::ordered_json(s.condition) : nullptr;
    row["condition_regularized"] = s.condition_regularized;
    row["lambda"] = s.lambda;
    row["lambda_raised"] = s.lambda_raised;
    row["max_abs_coeff"] = c_sh.cwiseAbs().maxCoeff();
    row["rms_err_sampled"] = RmsError(c_sh, sampled, c.f);
    row["rms_err_hemisphere"] = RmsError(c_sh, hemisphere, c.f);
    row["kept_samples"] = info.kept;
    rows.push_back(row);
  }
  return rows;
}

}  // namespace pif
