#include "dataset/rti_build.h"

#include <chrono>
#include <nlohmann/json.hpp>

#include "pif/sh.h"
#include "pif/sh_order.h"

namespace pif {
namespace {

double Seconds(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace

std::vector<uint8_t> ChooseRtiBlockOrders(const RtiCapture& capture, const RtiBuildOptions& options,
                                          const std::vector<const PlanarImage*>& images) {
  const int n = static_cast<int>(capture.light_dirs.size());
  int cap = options.lmax;
  while (cap > 0 && ShCount(cap) >= n) --cap;  // GCV needs N > K
  bool upper = true;
  for (const Eigen::Vector3d& d : capture.light_dirs) upper = upper && d.z() >= 0.0;
  const ShBasisKind basis =
      options.hemisphere_basis && upper ? ShBasisKind::kHemisphereSh : ShBasisKind::kSh;
  const NestedShFit fit(capture.light_dirs, cap, basis, true);
  const NestedProjection projection = ProjectImages(fit, images, options.threads);
  OrderChoiceOptions choice;
  choice.lmax = std::min(cap, fit.supported_lmax());
  choice.gcv_tolerance = options.gcv_tolerance;
  // The codec's step at this quality (peak 1, CodecOptions::quality).
  const double step = QualityStep(options.quality, 1.0);
  choice.band_floor = options.rate_weight * QuantiserBandFloor(step);
  return ChooseBlockOrders(projection.stats, choice);
}

bool RtiBuildOptions::Check(std::string* why) const {
  if (lmax < 0 || lmax > 15) return *why = "--lmax must be 0..15 (the .pif limit)", false;
  if (!(lambda >= 0.0)) return *why = "--lambda must be >= 0", false;
  if (!(quality >= 1.0 && quality <= 100.0)) return *why = "--quality must be 1..100", false;
  if (!(target_psnr_db >= 0.0)) return *why = "--target-psnr must be > 0 dB", false;
  if (threads < 1) return *why = "--threads must be >= 1", false;
  if (!(gcv_tolerance >= 0.0)) return *why = "--gcv-tolerance must be >= 0", false;
  if (!(rate_weight >= 0.0)) return *why = "--rate-weight must be >= 0", false;
  return true;
}

ShFitOptions RtiFitOptions(const RtiBuildOptions& options, const RtiCapture& capture) {
  ShFitOptions fit;
  fit.lmax = options.lmax;
  // Hemisphere-orthonormal coefficients: bounded, so one common quantiser step is MSE-optimal.
  fit.basis = options.hemisphere_basis ? ShFitBasis::kHemisphereSh : ShFitBasis::kSh;
  fit.lambda = options.lambda;
  // With a Tikhonov term the system stays well posed when the lights span fewer coefficients
  // (lmax 6 from 48 lights); the summary still reports the rank.
  fit.allow_rank_deficient = options.lambda > 0.0;
  fit.threads = options.threads;
  if (options.mask_saturated) {
    fit.saturation_level = SaturationLevel(capture.fit_space, capture.bit_depth);
  }
  if (options.mask_black) fit.black_level = BlackLevel(capture.fit_space, capture.bit_depth);
  return fit;
}

PifColourSpace PifColourSpaceFor(ColorEncoding fit_space, int channels) {
  if (fit_space == ColorEncoding::kSrgb) {
    return channels == 1 ? PifColourSpace::kSrgbGrey : PifColourSpace::kSrgbRec709;
  }
  return channels == 1 ? PifColourSpace::kLinearGrey : PifColourSpace::kLinearRec709;
}

Status BuildRtiDataset(const RtiCapture& capture, const RtiBuildOptions& options,
                       const std::string& provenance_json, RtiBuildResult* out) {
  std::string why;
  if (!options.Check(&why)) return Status::InvalidInput(why);
  RtiBuildResult& r = *out;
  r = RtiBuildResult{};
  std::vector<const PlanarImage*> images;
  for (const PlanarImage& im : capture.images) images.push_back(&im);
  auto t0 = std::chrono::steady_clock::now();
  ShFitOptions fit_options = RtiFitOptions(options, capture);
  if (options.auto_lambda) {
    constexpr int kLambdaStride = 4;  // 1 pixel in 16 scores each λ: the choice, not the fit
    if (Status s = ChooseLambdaByGcv(capture.light_dirs, images, fit_options, kRtiLambdaLadder,
                                     kLambdaStride, &r.lambda_choice);
        !s.ok())
      return s;
    fit_options.lambda = r.lambda_choice.lambda;
    fit_options.allow_rank_deficient = fit_options.lambda > 0.0;
  }
  if (options.adaptive_order) {
    r.block_lmax = ChooseRtiBlockOrders(capture, options, images);
    if (Status s = FitShMapsPerBlockOrder(capture.light_dirs, images, fit_options, r.block_lmax,
                                          &r.maps, &r.fit);
        !s.ok())
      return s;
  } else if (Status s = FitShMaps(capture.light_dirs, images, fit_options, &r.maps, &r.fit);
             !s.ok()) {
    return s;
  }
  r.fit_s = Seconds(t0);

  t0 = std::chrono::steady_clock::now();
  CodecOptions codec;
  codec.quality = options.quality;
  codec.target_psnr_db = options.target_psnr_db;
  codec.threads = options.threads;
  codec.peak = 1.0;  // code values / linear light in [0, 1]
  codec.block_lmax = r.block_lmax;
  // The codec measures PSNR at the capture's lights, in the maps' basis: B = Y T.
  const Eigen::MatrixXd test_basis =
      ShBasisMatrix(r.maps.lmax, capture.light_dirs) * ShFromBasis(r.maps.basis, r.maps.lmax);
  PifHeader header;
  header.light_frame = PifLightFrame::kRtiImage;  // LightDirFromLp is the identity on axes
  header.colour_space = PifColourSpaceFor(capture.fit_space, capture.channels);
  header.units = PifUnits::kRelative;
  r.dataset = MakePifDataset(r.maps, header, codec, &test_basis, nullptr, &r.codec);
  r.encode_s = Seconds(t0);

  nlohmann::ordered_json meta = nlohmann::ordered_json::object();
  if (!provenance_json.empty()) meta = nlohmann::ordered_json::parse(provenance_json);
  nlohmann::ordered_json fit;
  fit["lmax"] = r.maps.lmax;
  fit["order"] = options.adaptive_order ? "auto" : "fixed";
  if (options.adaptive_order) {
    std::vector<int> histogram(r.maps.lmax + 1, 0);
    for (uint8_t l : r.block_lmax) ++histogram[l];
    fit["blocks_per_order"] = histogram;
    fit["mean_coeffs"] = MeanCoeffs(r.block_lmax);
    fit["order_rule"] = {{"gcv_tolerance", options.gcv_tolerance},
                         {"rate_weight", options.rate_weight}};
  }
  fit["basis"] = r.maps.basis == ShBasisKind::kHemisphereSh ? "hemisphere_sh" : "sh";
  fit["lambda"] = r.fit.lambda;
  fit["lambda_rule"] = options.auto_lambda ? "gcv" : "given";
  if (options.auto_lambda)
    fit["lambda_gcv"] = {{"ladder", r.lambda_choice.ladder},
                         {"score", r.lambda_choice.gcv},
                         {"dof", r.lambda_choice.dof},
                         {"pixels", r.lambda_choice.pixels}};
  fit["fit_space"] = ColorEncodingName(capture.fit_space);
  fit["source_encoding"] = ColorEncodingName(capture.source_encoding);
  fit["bit_depth"] = capture.bit_depth;
  fit["mask_saturated"] = options.mask_saturated;
  fit["mask_black"] = options.mask_black;
  fit["lights"] = static_cast<int>(capture.light_dirs.size());
  fit["summary"] = r.fit.BriefReport();
  meta["fit"] = fit;
  r.dataset.metadata_json = meta.dump();
  return Status::Ok();
}

}  // namespace pif
