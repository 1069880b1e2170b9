#include "pif/io/rti_import.h"

#include <cmath>

#include "pif/util/parallel_for.h"

namespace pif {
namespace {

// The refit options that carry the import's directions (for RtiFit/TestDirections).
RtiRefitOptions DirectionOptions(const RtiImportOptions& options) {
  RtiRefitOptions r;
  r.fit_dirs = options.fit_dirs, r.test_dirs = options.test_dirs;
  r.max_zenith_rad = options.max_zenith_rad;
  r.threads = options.threads;
  return r;
}

// Fits SH maps of width x height to a file model sampled at the fit directions.
Status FitSamples(int width, int height, const RtiImportOptions& options,
                  const std::function<PixelCodeSampler(const std::vector<Eigen::Vector3d>&)>& model,
                  RtiImportResult* result) {
  std::string why;
  if (!options.Check(&why)) return Status::InvalidInput("import: " + why);
  if (width <= 0 || height <= 0) return Status::InvalidInput("import: the file holds no pixels");
  const RtiRefitOptions dir_options = DirectionOptions(options);
  const std::vector<Eigen::Vector3d> dirs = RtiFitDirections(dir_options);
  ShFitOptions fit;
  fit.lmax = options.lmax;
  fit.basis = ShFitBasis::kHemisphereSh;
  fit.density_weights = false;  // the Fibonacci spiral is already equal-area
  const ShFitter fitter(dirs, fit);
  result->fit = fitter.summary();
  if (!fitter.usable()) return Status::InvalidInput("import: " + fitter.summary().message);
  result->maps = ShMaps(width, height, 3, options.lmax);
  result->maps.basis = fitter.summary().basis;
  const PixelCodeSampler sample = model(dirs);
  const Eigen::MatrixXd& solve = fitter.solve_matrix();
  ShMaps& maps = result->maps;
  ParallelFor(height, options.threads, [&](int y) {
    Eigen::MatrixXd v, u;
    for (int x = 0; x < width; ++x) {
      const int64_t p = static_cast<int64_t>(y) * width + x;
      sample(p, &v);
      u = solve * v;
      for (int c = 0; c < 3; ++c) {
        for (int k = 0; k < maps.coeff_count(); ++k)
          maps.map(c, k)[p] = static_cast<float>(u(k, c));
      }
    }
  });
  const std::vector<Eigen::Vector3d> test = RtiTestDirections(dir_options);
  result->psnr_db = CodePsnrDb(
      model(test),
      ShCodeSampler(maps, PifColourSpace::kSrgbRec709, test, Eigen::Matrix3d::Identity(), 0.0),
      static_cast<int64_t>(width) * height, options.threads);
  return Status::Ok();
}

}  // namespace

bool RtiImportOptions::Check(std::string* why) const {
  if (lmax < 0 || lmax > 8) return *why = "lmax must be in [0, 8]", false;
  RtiRefitOptions r = DirectionOptions(*this);
  return r.Check(why);
}

Status ImportHsh(const RtiHshImage& image, const RtiImportOptions& options,
                 RtiImportResult* result) {
  if (!IsHshTermCount(image.terms) || image.coeffs.planes() != 3 * image.terms) {
    return Status::InvalidInput("import: the HSH image must hold 3 x (4, 9 or 16) planes");
  }
  return FitSamples(
      image.width(), image.height(), options,
      [&](const std::vector<Eigen::Vector3d>& d) { return HshCodeSampler(image, d); }, result);
}

Status ImportPtm(const PtmLrgbImage& image, const RtiImportOptions& options,
                 RtiImportResult* result) {
  if (image.coeffs.planes() != kPtmTerms || image.rgb.planes() != 3) {
    return Status::InvalidInput("import: the PTM image must hold 6 coefficient and 3 RGB planes");
  }
  return FitSamples(
      image.width(), image.height(), options,
      [&](const std::vector<Eigen::Vector3d>& d) { return PtmCodeSampler(image, d); }, result);
}

PifHeader ImportedPifHeader(const ShMaps& maps) {
  PifHeader h;
  h.width = maps.width(), h.height = maps.height();
  h.channels = maps.channels, h.lmax = maps.lmax;
  h.basis = maps.basis == ShBasisKind::kHemisphereSh ? PifBasis::kHemisphereSh
                                                     : PifBasis::kShRealOrthonormal;
  h.light_frame = PifLightFrame::kRtiImage;
  h.colour_space = PifColourSpace::kSrgbRec709;
  h.units = PifUnits::kRelative;
  return h;
}

}  // namespace pif
