#include "pif/io/rti_refit.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <vector>

#include <Eigen/Dense>

#include "pif/io/image_file.h"
#include "pif/sh.h"
#include "pif/srgb.h"
#include "pif/util/parallel_for.h"

namespace pif {
namespace {

constexpr double kGoldenAngle = 2.399963229728653;  // π (3 - √5): Fibonacci spiral step (rad)
constexpr double kTestPhaseRad = 1.0;               // held-out spiral turned off the fit spiral
constexpr double kRotationTol = 1e-6;               // |R^T R - I| and |det R - 1| of a rotation
constexpr int64_t kPsnrChunk = 1024;                // pixels per PSNR work item
constexpr double kMinMse = 1e-20;                   // PSNR cap (200 dB) for identical models

using MatrixPtr = std::shared_ptr<const Eigen::MatrixXd>;

// LinearToSrgb on [0, 1] by linear interpolation in a table of kSrgbTable + 1 values: within
// 2e-5 of the curve (0.005 of an 8-bit step), and no pow() per sample of a refit.
constexpr int kSrgbTable = 4096;
double LinearToSrgbTable(double lin) {
  static const std::vector<float> table = [] {
    std::vector<float> t(kSrgbTable + 1);
    for (int i = 0; i <= kSrgbTable; ++i) t[i] = LinearToSrgb(static_cast<float>(i) / kSrgbTable);
    return t;
  }();
  const double x = std::clamp(lin, 0.0, 1.0) * kSrgbTable;
  const int i = std::min(static_cast<int>(x), kSrgbTable - 1);
  return table[i] + (x - i) * (table[i + 1] - table[i]);
}

// A dataset value in the file's code-value space (see rti_refit.h).
double ToCode(double v, bool srgb_source, double gain) {
  if (srgb_source && gain == 1.0) return std::clamp(v, 0.0, 1.0);
  const double lin = srgb_source ? SrgbToLinear(static_cast<float>(std::clamp(v, 0.0, 1.0))) : v;
  return LinearToSrgbTable(gain * lin);
}

// Rows: basis values of `terms` HSH terms at each direction.
Eigen::MatrixXd HshMatrix(int terms, const std::vector<Eigen::Vector3d>& dirs) {
  Eigen::MatrixXd b(dirs.size(), terms);
  std::vector<double> row(terms);
  for (size_t i = 0; i < dirs.size(); ++i) {
    EvalHsh(terms, dirs[i], row.data());
    for (int k = 0; k < terms; ++k) b(i, k) = row[k];
  }
  return b;
}

Eigen::MatrixXd PtmMatrix(const std::vector<Eigen::Vector3d>& dirs) {
  Eigen::MatrixXd b(dirs.size(), kPtmTerms);
  double row[kPtmTerms];
  for (size_t i = 0; i < dirs.size(); ++i) {
    EvalPtmBasis(dirs[i], row);
    for (int k = 0; k < kPtmTerms; ++k) b(i, k) = row[k];
  }
  return b;
}

Status CheckInputs(const ShMaps& maps, const RtiRefitOptions& options) {
  std::string why;
  if (!options.Check(&why)) return Status::InvalidInput("refit: " + why);
  if (maps.coeffs.empty()) return Status::InvalidInput("refit: the dataset has no maps");
  if (maps.channels == 2) {
    return Status::InvalidInput("refit: 2-channel maps cannot be exported (1 or 3+ channels)");
  }
  return Status::Ok();
}

// Least-squares chroma (bytes / 255, largest 1) and luminance samples (255 = gain 1) of one pixel.
void PtmFactor(const Eigen::MatrixXd& v, Eigen::Vector3d* rgb, Eigen::VectorXd* lum) {
  const Eigen::VectorXd mean = v.rowwise().mean();
  const double mm = mean.squaredNorm();
  Eigen::Vector3d chroma =
      mm > 0 ? Eigen::Vector3d(v.transpose() * mean / mm) : Eigen::Vector3d::Zero();
  const double top = chroma.maxCoeff();
  if (top > 0) chroma = (chroma / top * 255.0).array().round().max(0.0).min(255.0) / 255.0;
  const double qq = top > 0 ? chroma.squaredNorm() : 0.0;
  *rgb = qq > 0 ? chroma : Eigen::Vector3d::Zero();
  *lum = qq > 0 ? Eigen::VectorXd(255.0 * v * chroma / qq) : Eigen::VectorXd::Zero(v.rows());
}

}  // namespace

bool RtiRefitOptions::Check(std::string* why) const {
  if (fit_dirs < 32 || fit_dirs > 100000) return *why = "fit_dirs must be in [32, 100000]", false;
  if (test_dirs < 1 || test_dirs > 100000) return *why = "test_dirs must be in [1, 100000]", false;
  if (!(max_zenith_rad > 0.1 && max_zenith_rad <= M_PI / 2)) {
    return *why = "max_zenith_rad must be in (0.1, pi/2]", false;
  }
  if (!std::isfinite(exposure_ev) || std::fabs(exposure_ev) > 30) {
    return *why = "exposure_ev must be within +-30 EV", false;
  }
  const Eigen::Matrix3d& r = rti_from_light;
  if (!r.allFinite() || (r.transpose() * r - Eigen::Matrix3d::Identity()).norm() > kRotationTol ||
      std::fabs(r.determinant() - 1.0) > kRotationTol) {
    return *why = "rti_from_light must be a rotation", false;
  }
  if (threads < 1) return *why = "threads must be >= 1", false;
  return true;
}

Eigen::Matrix3d RtiFromLightFrame(PifLightFrame frame) {
  if (frame == PifLightFrame::kCamera) return Eigen::Vector3d(1, -1, -1).asDiagonal();
  return Eigen::Matrix3d::Identity();
}

std::vector<Eigen::Vector3d> RtiCapDirections(int count, double max_zenith_rad, double phase_rad) {
  std::vector<Eigen::Vector3d> dirs(std::max(count, 0));
  const double span = 1.0 - std::cos(max_zenith_rad);
  for (int i = 0; i < count; ++i) {
    const double z = 1.0 - (i + 0.5) / count * span;
    const double r = std::sqrt(std::max(0.0, 1.0 - z * z));
    const double phi = phase_rad + i * kGoldenAngle;
    dirs[i] = Eigen::Vector3d(r * std::cos(phi), r * std::sin(phi), z);
  }
  return dirs;
}

std::vector<Eigen::Vector3d> RtiFitDirections(const RtiRefitOptions& options) {
  return RtiCapDirections(options.fit_dirs, options.max_zenith_rad, 0.0);
}

std::vector<Eigen::Vector3d> RtiTestDirections(const RtiRefitOptions& options) {
  return RtiCapDirections(options.test_dirs, options.max_zenith_rad, kTestPhaseRad);
}

PixelCodeSampler ShCodeSampler(const ShMaps& maps, PifColourSpace space,
                               const std::vector<Eigen::Vector3d>& dirs_rti,
                               const Eigen::Matrix3d& rti_from_light, double exposure_ev) {
  std::vector<Eigen::Vector3d> dirs_light;
  for (const Eigen::Vector3d& d : dirs_rti) dirs_light.push_back(rti_from_light.transpose() * d);
  const MatrixPtr y = std::make_shared<const Eigen::MatrixXd>(ShBasisMatrix(maps.lmax, dirs_light) *
                                                              ShFromBasis(maps.basis, maps.lmax));
  const bool srgb = IsSrgbColourSpace(space);
  const double gain = std::exp2(exposure_ev);
  const ShMaps* m = &maps;
  return [m, y, srgb, gain](int64_t pixel, Eigen::MatrixXd* values) {
    const int k = m->coeff_count();
    Eigen::MatrixXd coeffs(k, 3);
    for (int c = 0; c < 3; ++c) {
      for (int j = 0; j < k; ++j) coeffs(j, c) = m->map(m->channels == 1 ? 0 : c, j)[pixel];
    }
    *values = (*y) * coeffs;
    for (double& v : values->reshaped()) v = ToCode(v, srgb, gain);
  };
}

PixelCodeSampler HshCodeSampler(const RtiHshImage& image,
                                const std::vector<Eigen::Vector3d>& dirs_rti) {
  const MatrixPtr b = std::make_shared<const Eigen::MatrixXd>(HshMatrix(image.terms, dirs_rti));
  const RtiHshImage* im = &image;
  return [im, b](int64_t pixel, Eigen::MatrixXd* values) {
    Eigen::MatrixXd coeffs(im->terms, 3);
    for (int c = 0; c < 3; ++c) {
      for (int k = 0; k < im->terms; ++k) coeffs(k, c) = im->coeffs.plane(c * im->terms + k)[pixel];
    }
    *values = ((*b) * coeffs).array().max(0.0).min(1.0);
  };
}

PixelCodeSampler PtmCodeSampler(const PtmLrgbImage& image,
                                const std::vector<Eigen::Vector3d>& dirs_rti) {
  const MatrixPtr b = std::make_shared<const Eigen::MatrixXd>(PtmMatrix(dirs_rti));
  const PtmLrgbImage* im = &image;
  return [im, b](int64_t pixel, Eigen::MatrixXd* values) {
    Eigen::VectorXd a(kPtmTerms);
    for (int i = 0; i < kPtmTerms; ++i) a[i] = im->coeffs.plane(i)[pixel];
    Eigen::RowVector3d rgb;
    for (int c = 0; c < 3; ++c) rgb[c] = im->rgb.plane(c)[pixel];
    *values = ((*b) * a / 255.0 * rgb).array().max(0.0).min(1.0);
  };
}

double CodePsnrDb(const PixelCodeSampler& reference, const PixelCodeSampler& test, int64_t pixels,
                  int threads) {
  const int chunks = static_cast<int>((pixels + kPsnrChunk - 1) / kPsnrChunk);
  std::vector<double> sse(chunks, 0.0);
  std::vector<int64_t> count(chunks, 0);
  ParallelFor(chunks, threads, [&](int chunk) {
    Eigen::MatrixXd a, b;
    const int64_t end = std::min(pixels, (chunk + 1) * kPsnrChunk);
    for (int64_t p = chunk * kPsnrChunk; p < end; ++p) {
      reference(p, &a);
      test(p, &b);
      sse[chunk] += (a - b).squaredNorm();
      count[chunk] += a.size();
    }
  });
  double total = 0.0;
  int64_t n = 0;
  for (int i = 0; i < chunks; ++i) total += sse[i], n += count[i];
  const double mse = n > 0 ? total / n : 0.0;
  return 10.0 * std::log10(1.0 / std::max(mse, kMinMse));
}

Status RefitHsh(const ShMaps& maps, PifColourSpace space, int terms, const RtiRefitOptions& options,
                RtiHshImage* out) {
  Status s = CheckInputs(maps, options);
  if (!s.ok()) return s;
  if (!IsHshTermCount(terms)) return Status::InvalidInput("refit: HSH terms must be 4, 9 or 16");
  const std::vector<Eigen::Vector3d> dirs = RtiFitDirections(options);
  const Eigen::MatrixXd solve =
      HshMatrix(terms, dirs).completeOrthogonalDecomposition().pseudoInverse();
  const PixelCodeSampler sample =
      ShCodeSampler(maps, space, dirs, options.rti_from_light, options.exposure_ev);
  const int w = maps.width();
  out->terms = terms;
  out->coeffs = PlanarImage(w, maps.height(), 3 * terms);
  out->comments = {RtiExportComment(space, options)};
  ParallelFor(maps.height(), options.threads, [&](int y) {
    Eigen::MatrixXd v, c;
    for (int x = 0; x < w; ++x) {
      sample(static_cast<int64_t>(y) * w + x, &v);
      c = solve * v;
      for (int ch = 0; ch < 3; ++ch) {
        for (int k = 0; k < terms; ++k)
          out->coeffs.at(x, y, ch * terms + k) = static_cast<float>(c(k, ch));
      }
    }
  });
  return Status::Ok();
}

Status RefitPtm(const ShMaps& maps, PifColourSpace space, const RtiRefitOptions& options,
                PtmLrgbImage* out) {
  Status s = CheckInputs(maps, options);
  if (!s.ok()) return s;
  const std::vector<Eigen::Vector3d> dirs = RtiFitDirections(options);
  const Eigen::MatrixXd solve = PtmMatrix(dirs).completeOrthogonalDecomposition().pseudoInverse();
  const PixelCodeSampler sample =
      ShCodeSampler(maps, space, dirs, options.rti_from_light, options.exposure_ev);
  const int w = maps.width();
  out->coeffs = PlanarImage(w, maps.height(), kPtmTerms);
  out->rgb = PlanarImage(w, maps.height(), 3);
  ParallelFor(maps.height(), options.threads, [&](int y) {
    Eigen::MatrixXd v;
    Eigen::Vector3d rgb;
    Eigen::VectorXd lum;
    for (int x = 0; x < w; ++x) {
      sample(static_cast<int64_t>(y) * w + x, &v);
      PtmFactor(v, &rgb, &lum);
      const Eigen::VectorXd a = solve * lum;
      for (int i = 0; i < kPtmTerms; ++i) out->coeffs.at(x, y, i) = static_cast<float>(a[i]);
      for (int c = 0; c < 3; ++c) out->rgb.at(x, y, c) = static_cast<float>(rgb[c]);
    }
  });
  return Status::Ok();
}

double HshRefitPsnrDb(const ShMaps& maps, PifColourSpace space, const RtiHshImage& image,
                      const RtiRefitOptions& options) {
  std::string bytes;
  RtiHshImage stored;
  if (!SerializeRti(image, &bytes).ok() || !ParseRti(bytes, "refit", &stored).ok()) return NAN;
  const std::vector<Eigen::Vector3d> dirs = RtiTestDirections(options);
  return CodePsnrDb(ShCodeSampler(maps, space, dirs, options.rti_from_light, options.exposure_ev),
                    HshCodeSampler(stored, dirs), static_cast<int64_t>(maps.coeffs.plane_size()),
                    options.threads);
}

double PtmRefitPsnrDb(const ShMaps& maps, PifColourSpace space, const PtmLrgbImage& image,
                      const RtiRefitOptions& options) {
  std::string bytes;
  PtmLrgbImage stored;
  if (!SerializePtm(image, &bytes).ok() || !ParsePtm(bytes, "refit", &stored).ok()) return NAN;
  const std::vector<Eigen::Vector3d> dirs = RtiTestDirections(options);
  return CodePsnrDb(ShCodeSampler(maps, space, dirs, options.rti_from_light, options.exposure_ev),
                    PtmCodeSampler(stored, dirs), static_cast<int64_t>(maps.coeffs.plane_size()),
                    options.threads);
}

std::string RtiExportComment(PifColourSpace space, const RtiRefitOptions& options) {
  char buf[200];
  std::snprintf(buf, sizeof(buf),
                "pif-export values=srgb_code exposure_ev=%.3f dataset_colour_space=%s "
                "max_zenith_deg=%.2f",
                options.exposure_ev, PifColourSpaceName(space),
                options.max_zenith_rad * 180.0 / M_PI);
  return buf;
}

}  // namespace pif
