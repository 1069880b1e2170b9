#include "eval/rti_baselines.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <functional>
#include <stdexcept>
#include <string>

#include "pif/io/ptm_file.h"
#include "pif/io/rti_file.h"
#include "pif/util/parallel_for.h"
#include "pif/util/progress.h"

namespace pif {
namespace {

// A fixed basis of the RTI tools: its name, size and value at a direction (RTI frame).
struct FixedBasis {
  std::string name;                                           // "ptm_6", "hsh_9", "hsh_16"
  int terms = 0;                                              // coefficients per channel
  std::function<void(const Eigen::Vector3d&, double*)> eval;  // basis at a direction
};

// The weights w with prediction(light i) = sum_j w_j sample_j over the other lights j: the basis
// at light i through the pseudo-inverse of the other lights' basis matrix.
Eigen::VectorXd LeaveOneOutWeights(const Eigen::MatrixXd& a, int i) {
  Eigen::MatrixXd rest(a.rows() - 1, a.cols());
  for (int r = 0, k = 0; r < a.rows(); ++r)
    if (r != i) rest.row(k++) = a.row(r);
  // pinv(rest)^T b: the minimum-norm solution of rest^T x = b (complete orthogonal decomposition).
  return rest.transpose().completeOrthogonalDecomposition().solve(a.row(i).transpose().eval());
}

// PSNR (dB, peak 255) of the prediction at light i against its photograph, on 8-bit codes.
double PredictedPsnr(const RtiCapture& c, int i, const Eigen::VectorXd& w, int threads) {
  const PlanarImage& photo = c.images[i];
  const size_t size = photo.data().size();
  constexpr size_t kChunk = 1 << 16;
  const int chunks = static_cast<int>((size + kChunk - 1) / kChunk);
  std::vector<double> se(chunks, 0.0);
  ParallelFor(chunks, threads, [&](int k) {
    const size_t lo = k * kChunk, hi = std::min(size, lo + kChunk);
    for (size_t p = lo; p < hi; ++p) {
      double v = 0;
      for (int j = 0, m = 0; j < static_cast<int>(c.images.size()); ++j)
        if (j != i) v += w[m++] * c.images[j].data()[p];
      const double d = std::round(std::clamp(v, 0.0, 1.0) * 255) -
                       std::round(std::clamp(photo.data()[p], 0.0f, 1.0f) * 255);
      se[k] += d * d;
    }
  });
  double sum = 0;
  for (double s : se) sum += s;
  const double mse = sum / static_cast<double>(size);
  return mse > 0 ? 10.0 * std::log10(255.0 * 255.0 / mse) : 99.0;
}

}  // namespace

nlohmann::ordered_json MeasureRtiBaselines(const RtiCapture& capture, int threads, bool quiet) {
  if (capture.fit_space != ColorEncoding::kSrgb)
    throw std::invalid_argument("MeasureRtiBaselines: the capture must be in sRGB fit space");
  std::vector<FixedBasis> bases;
  bases.push_back({"ptm_6", 6, [](const Eigen::Vector3d& d, double* o) { EvalPtmBasis(d, o); }});
  for (int terms : {9, 16})
    bases.push_back({"hsh_" + std::to_string(terms), terms,
                     [terms](const Eigen::Vector3d& d, double* o) { EvalHsh(terms, d, o); }});
  const int n = static_cast<int>(capture.light_dirs.size());
  const PlanarImage& first = capture.images.front();
  nlohmann::ordered_json out;
  for (const FixedBasis& b : bases) {
    Eigen::MatrixXd a(n, b.terms);
    std::vector<double> row(b.terms);
    for (int i = 0; i < n; ++i) {
      b.eval(capture.light_dirs[i], row.data());  // the capture's light frame is the RTI frame
      for (int k = 0; k < b.terms; ++k) a(i, k) = row[k];
    }
    ProgressReporter progress("loo " + b.name, n, quiet);
    double sum = 0, worst = 1e9;
    std::vector<double> per_light;
    for (int i = 0; i < n; ++i) {
      const double psnr = PredictedPsnr(capture, i, LeaveOneOutWeights(a, i), threads);
      per_light.push_back(psnr);
      sum += psnr, worst = std::min(worst, psnr);
      progress.Update();
    }
    progress.Done();
    out[b.name] = {{"loo_psnr_db", sum / n},
                   {"loo_min_db", worst},
                   {"bytes", static_cast<size_t>(b.terms) * first.planes() * first.plane_size()},
                   {"fit", "unweighted least squares on the 8-bit sRGB photographs"},
                   {"per_light_db", per_light}};
  }
  return out;
}

}  // namespace pif
