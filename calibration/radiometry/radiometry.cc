#include "calibration/radiometry/radiometry.h"

#include <ceres/ceres.h>
#include <ceres/dynamic_autodiff_cost_function.h>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <opencv2/core.hpp>
#include <opencv2/photo.hpp>

#include "pif/srgb.h"
#include "pif/util/format.h"
#include "pif/util/random.h"

namespace pif {

const char* ResponseKindName(ResponseKind k) {
  switch (k) {
    case ResponseKind::kLinear:
      return "linear";
    case ResponseKind::kSrgb:
      return "srgb";
    case ResponseKind::kGamma:
      return "gamma";
    case ResponseKind::kTable:
      return "table";
    case ResponseKind::kPolynomial:
      return "polynomial";
  }
  return "linear";
}

bool ParseResponseKind(const std::string& name, ResponseKind* k) {
  for (ResponseKind c : {ResponseKind::kLinear, ResponseKind::kSrgb, ResponseKind::kGamma,
                         ResponseKind::kTable, ResponseKind::kPolynomial}) {
    if (name == ResponseKindName(c)) return *k = c, true;
  }
  return false;
}

namespace {

// sum_k a_k x^k, k = 1..n.
template <typename T>
T EvalPoly(const T* a, int n, const T& x) {
  T v(0);
  for (int k = n; k >= 1; --k) v = (v + a[k - 1]) * x;
  return v;
}

}  // namespace

double Response::ToLinear(double code, int channel) const {
  const double b = channel < static_cast<int>(black_level.size()) ? black_level[channel] : 0.0;
  const double x = std::clamp((code - b) / (1 - b), 0.0, 1.0);
  switch (kind) {
    case ResponseKind::kLinear:
      return x;
    case ResponseKind::kSrgb:
      return SrgbToLinear(x);
    case ResponseKind::kGamma:
      return std::pow(x, gamma);
    case ResponseKind::kTable: {
      const std::vector<double>& t = table.at(std::min<size_t>(channel, table.size() - 1));
      const double f = x * (t.size() - 1);
      const size_t i = std::min(static_cast<size_t>(f), t.size() - 2);
      return t[i] + (f - i) * (t[i + 1] - t[i]);
    }
    case ResponseKind::kPolynomial: {
      const std::vector<double>& a = poly.at(std::min<size_t>(channel, poly.size() - 1));
      return EvalPoly(a.data(), static_cast<int>(a.size()), x);
    }
  }
  return x;
}

bool ResponseFitOptions::Check(std::string* why) const {
  if (degree < 1 || degree > 10) return *why = "response.degree must be in [1, 10]", false;
  if (samples < 10) return *why = "response.samples must be >= 10", false;
  if (!(min_code >= 0 && min_code < max_code && max_code <= 1)) {
    return *why = "response codes need 0 <= min_code < max_code <= 1", false;
  }
  return true;
}

namespace {

// f(x_short) - ratio * f(x_long) = 0 for one pixel seen at two exposures, ratio = t_short/t_long;
// f(x) = sum_{k<n} a_k x^k + (1 - sum_{k<n} a_k) x^n so that f(1) = 1.
struct RatioResidual {
  RatioResidual(double x_short, double x_long, double ratio, int degree)
      : xs_(x_short), xl_(x_long), ratio_(ratio), degree_(degree) {}

  template <typename T>
  bool operator()(T const* const* params, T* residual) const {
    std::vector<T> a(degree_);
    T rest(1);
    for (int k = 0; k + 1 < degree_; ++k) {
      a[k] = params[0][k];
      rest -= a[k];
    }
    a[degree_ - 1] = rest;
    residual[0] =
        EvalPoly(a.data(), degree_, T(xs_)) - T(ratio_) * EvalPoly(a.data(), degree_, T(xl_));
    return true;
  }

  static ceres::CostFunction* Create(double xs, double xl, double ratio, int degree) {
    auto* f = new ceres::DynamicAutoDiffCostFunction<RatioResidual>(
        new RatioResidual(xs, xl, ratio, degree));
    f->AddParameterBlock(degree - 1);
    f->SetNumResiduals(1);
    return f;
  }

 private:
  double xs_, xl_, ratio_;
  int degree_;
};

// Normalised code of channel c at pixel index i.
double Code(const cv::Mat& img, size_t i, int c) {
  const int ch = img.channels();
  switch (img.depth()) {
    case CV_8U:
      return img.ptr<uint8_t>()[i * ch + c] / 255.0;
    case CV_16U:
      return img.ptr<uint16_t>()[i * ch + c] / 65535.0;
    default:
      return img.ptr<float>()[i * ch + c];
  }
}

Status FitPolynomial(const std::vector<cv::Mat>& images, const std::vector<double>& exposure_s,
                     const ResponseFitOptions& options, Response* response) {
  std::vector<int> order(images.size());
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(),
            [&](int a, int b) { return exposure_s[a] < exposure_s[b]; });
  const size_t pixels = images[0].total();
  response->kind = ResponseKind::kPolynomial;
  response->poly.clear();
  double sum2 = 0;
  int residuals = 0;
  for (int c = 0; c < images[0].channels(); ++c) {
    Rng rng(options.seed + c);
    std::vector<double> a(std::max(1, options.degree - 1), 0.0);
    if (options.degree > 1) a[0] = 1.0;  // start from the linear response
    ceres::Problem problem;
    int pairs = 0;
    for (int s = 0; s < options.samples; ++s) {
      const size_t i = static_cast<size_t>(rng.Uniform() * pixels);
      for (size_t k = 0; k + 1 < order.size(); ++k) {
        const double xs = Code(images[order[k]], i, c), xl = Code(images[order[k + 1]], i, c);
        if (xs < options.min_code || xl > options.max_code) continue;
        problem.AddResidualBlock(
            RatioResidual::Create(xs, xl, exposure_s[order[k]] / exposure_s[order[k + 1]],
                                  options.degree),
            new ceres::CauchyLoss(0.01), a.data());
        ++pairs;
      }
    }
    if (pairs < 10 * options.degree) {
      return Status::InvalidInput("response: too few well-exposed pixels in the bracket (" +
                                  std::to_string(pairs) +
                                  "); widen the bracket or light the scene");
    }
    std::vector<double> coeffs(options.degree);
    if (options.degree > 1) {
      ceres::Solver::Options solver;
      solver.linear_solver_type = ceres::DENSE_QR;
      solver.max_num_iterations = 100;
      ceres::Solver::Summary summary;
      ceres::Solve(solver, &problem, &summary);
      double rest = 1;
      for (int k = 0; k + 1 < options.degree; ++k) rest -= (coeffs[k] = a[k]);
      coeffs.back() = rest;
      double cost = 0;
      problem.Evaluate(ceres::Problem::EvaluateOptions(), &cost, nullptr, nullptr, nullptr);
      sum2 += 2 * cost;
    } else {
      coeffs[0] = 1;
    }
    residuals += pairs;
    response->poly.push_back(coeffs);
  }
  response->fit_rms = std::sqrt(sum2 / std::max(1, residuals));
  return Status::Ok();
}

Status FitDebevec(const std::vector<cv::Mat>& images, const std::vector<double>& exposure_s,
                  Response* response) {
  std::vector<cv::Mat> bgr;
  for (const cv::Mat& m : images) {
    cv::Mat three;
    if (m.channels() == 1) {
      cv::merge(std::vector<cv::Mat>{m, m, m}, three);
    } else {
      three = m;
    }
    bgr.push_back(three);
  }
  std::vector<float> times(exposure_s.begin(), exposure_s.end());
  cv::Mat curve;
  cv::createCalibrateDebevec()->process(bgr, curve, times);
  response->kind = ResponseKind::kTable;
  response->table.assign(images[0].channels(), std::vector<double>(256));
  // Debevec's curve is pinned only up to scale and is unreliable near clipping: normalise it so
  // that the power law fitted to codes 128..230 (log-log least squares) reaches 1 at code 255.
  for (int c = 0; c < images[0].channels(); ++c) {
    double sx = 0, sy = 0, sxx = 0, sxy = 0;
    int n = 0;
    for (int v = 128; v <= 230; ++v, ++n) {
      const double x = std::log(v / 255.0), y = std::log(curve.at<cv::Vec3f>(v)[c]);
      sx += x;
      sy += y;
      sxx += x * x;
      sxy += x * y;
    }
    const double slope = (n * sxy - sx * sy) / (n * sxx - sx * sx);
    const double top = std::exp((sy - slope * sx) / n);
    for (int v = 0; v < 256; ++v) response->table[c][v] = curve.at<cv::Vec3f>(v)[c] / top;
  }
  return Status::Ok();
}

}  // namespace

Status CalibrateResponse(const std::vector<cv::Mat>& images, const std::vector<double>& exposure_s,
                         const ResponseFitOptions& options, Response* response) {
  std::string why;
  if (!options.Check(&why)) return Status::InvalidInput(why);
  if (images.size() < 2 || images.size() != exposure_s.size()) {
    return Status::InvalidInput("response: need >= 2 bracket images, each with its exposure time");
  }
  for (const cv::Mat& m : images) {
    if (m.size() != images[0].size() || m.type() != images[0].type()) {
      return Status::InvalidInput(
          "response: bracket images differ in size or type; use one camera setting");
    }
  }
  for (size_t i = 0; i < exposure_s.size(); ++i) {
    if (!(exposure_s[i] > 0)) return Status::InvalidInput("response: exposure times must be > 0");
    for (size_t j = 0; j < i; ++j) {
      if (exposure_s[i] == exposure_s[j]) {
        return Status::InvalidInput("response: two bracket images have the same exposure time");
      }
    }
  }
  if (images[0].depth() == CV_8U) return FitDebevec(images, exposure_s, response);
  if (images[0].depth() != CV_16U && images[0].depth() != CV_32F) {
    return Status::InvalidInput("response: bracket images must be 8-bit, 16-bit or float");
  }
  return FitPolynomial(images, exposure_s, options, response);
}

Status BlackLevelFromDarkFrames(const std::vector<cv::Mat>& frames, Response* response) {
  constexpr double kMaxDark = 0.25;  // a lens-capped frame is far below a quarter of full scale
  if (frames.empty()) return Status::InvalidInput("black level: no dark frames given");
  const int ch = frames[0].channels();
  std::vector<double> sum(ch, 0), sum2(ch, 0);
  double n = 0;
  for (const cv::Mat& f : frames) {
    if (f.size() != frames[0].size() || f.type() != frames[0].type()) {
      return Status::InvalidInput("black level: dark frames differ in size or type");
    }
    for (size_t i = 0; i < f.total(); ++i) {
      for (int c = 0; c < ch; ++c) {
        const double v = Code(f, i, c);
        sum[c] += v;
        sum2[c] += v * v;
      }
    }
    n += static_cast<double>(f.total());
  }
  response->black_level.assign(ch, 0);
  response->black_level_std.assign(ch, 0);
  for (int c = 0; c < ch; ++c) {
    const double mean = sum[c] / n;
    if (mean > kMaxDark) {
      return Status::InvalidInput("black level: the dark frames are not dark (mean " +
                                  FormatFixed(mean, 3) + " of full scale); cap the lens");
    }
    response->black_level[c] = mean;
    response->black_level_std[c] = std::sqrt(std::max(0.0, sum2[c] / n - mean * mean));
  }
  return Status::Ok();
}

double MatteLightIntensity(const cv::Mat& linear, const Camera& camera,
                           const Eigen::Vector3d& center_in_cam, double radius,
                           const Eigen::Vector3d& light_pos_in_cam) {
  constexpr double kMinCos = 0.2;   // grazing incidence amplifies noise
  constexpr double kMinView = 0.2;  // keeps pixels away from the silhouette edge
  constexpr size_t kMinPixels = 20;
  const Eigen::Vector2d c_px = ProjectToPixel(camera, center_in_cam);
  const double r_px = 1.2 * camera.fx_px * radius / center_in_cam.z() + 2;
  const int x0 = std::max(0, static_cast<int>(c_px.x() - r_px));
  const int x1 = std::min(linear.cols - 1, static_cast<int>(c_px.x() + r_px));
  const int y0 = std::max(0, static_cast<int>(c_px.y() - r_px));
  const int y1 = std::min(linear.rows - 1, static_cast<int>(c_px.y() + r_px));
  std::vector<double> values;
  for (int y = y0; y <= y1; ++y) {
    for (int x = x0; x <= x1; ++x) {
      const Eigen::Vector3d d = PixelToRay(camera, Eigen::Vector2d(x, y)).dir_in_cam;
      const double b = d.dot(center_in_cam);
      const double disc = b * b - center_in_cam.squaredNorm() + radius * radius;
      if (disc <= 0) continue;
      const Eigen::Vector3d p = (b - std::sqrt(disc)) * d;
      const Eigen::Vector3d n = (p - center_in_cam) / radius;
      if (-n.dot(d) < kMinView) continue;
      const Eigen::Vector3d l = light_pos_in_cam - p;
      const double dist = l.norm();
      const double cos_in = n.dot(l) / dist;
      if (cos_in < kMinCos) continue;
      const float v = linear.at<float>(y, x);
      if (!std::isfinite(v)) continue;  // a pixel the caller marked unusable (clipped)
      values.push_back(v * dist * dist / cos_in);
    }
  }
  if (values.size() < kMinPixels) return 0;
  std::nth_element(values.begin(), values.begin() + values.size() / 2, values.end());
  return values[values.size() / 2];
}

}  // namespace pif
