#pragma once
// From an RTI capture (photographs + `.lp`) to a `.pif` dataset: the SH fit of every pixel (pif
// core), the DCT codec with rate control, and the provenance metadata. Used by `pif build --images`
// and by the leave-one-out benchmark `pif bench rti`.

#include <string>

#include "dataset/rti_capture.h"
#include "pif/codec.h"
#include "pif/io/pif_file.h"
#include "pif/sh_fit.h"
#include "pif/sh_order.h"

namespace pif {

// Defaults chosen by leave-one-out on rti-dome-synthetic (`pif bench rti`, see the issue note).
// The fit space is the capture's (RtiLoadOptions::fit_space): the samples are converted as loaded.
struct RtiBuildOptions {
  int lmax = 4;          // highest SH band
  double lambda = 3e-4;  // Tikhonov weight on l(l+1) (sample weights sum to the covered sr)
  // Store coefficients in the hemisphere-orthonormal SH basis (else the paper's SH).
  bool hemisphere_basis = true;
  // Leave out, per pixel, samples at/above the second-highest code (saturated).
  bool mask_saturated = true;
  // Leave out, per pixel, samples at code 0 in any channel (black-clipped).
  bool mask_black = false;
  double quality = 40.0;        // codec quality 1..100 (pif/codec.h); 40 codes the dome in 477 kB
  double target_psnr_db = 0.0;  // > 0: rate control to this relit PSNR instead (dB)
  int threads = 2;              // worker threads of fit and codec
  // Per-block SH order (pif/sh_order.h), lmax being the highest a block may take (capped at the
  // largest order the lights leave degrees of freedom for); false = lmax everywhere.
  bool adaptive_order = false;
  double gcv_tolerance = 0.05;  // the order rule's tolerance (OrderChoiceOptions)
  double rate_weight = 1.0;     // the order rule's rate term, in QuantiserBandFloor units
  // λ chosen from the data (ChooseLambdaByGcv over kRtiLambdaLadder) instead of `lambda`.
  bool auto_lambda = false;

  // False with the violated rule in *why.
  bool Check(std::string* why) const;
};

// What a build produced and measured.
struct RtiBuildResult {
  ShMaps maps;                      // the fitted (unquantised) maps
  PifDataset dataset;               // the encoded dataset (metadata filled)
  ShFitSummary fit;                 // the fitter's summary
  CodecReport codec;                // the encoder's report
  double fit_s = 0.0;               // fitting time (s)
  double encode_s = 0.0;            // codec time (s)
  std::vector<uint8_t> block_lmax;  // per-block orders (adaptive_order), else empty
  LambdaChoice lambda_choice;       // auto_lambda: the ladder and its scores
};

// The λ ladder of auto_lambda (a factor of about 3 per step).
inline const std::vector<double> kRtiLambdaLadder = {1e-6, 3e-6, 1e-5, 3e-5, 1e-4,
                                                     3e-4, 1e-3, 3e-3, 1e-2};

// The fitter's options for a capture under `options` (levels from the capture's bit depth).
ShFitOptions RtiFitOptions(const RtiBuildOptions& options, const RtiCapture& capture);

// Fits and encodes a loaded capture into *result; `provenance` (a JSON object, may be "") goes into
// the dataset metadata together with the fit settings. InvalidInput (one line) for bad options or
// lights that cannot support the fit.
Status BuildRtiDataset(const RtiCapture& capture, const RtiBuildOptions& options,
                       const std::string& provenance_json, RtiBuildResult* result);

// Per-block orders for a capture (RtiBuildOptions::adaptive_order): the nested projections of its
// images up to options.lmax, then ChooseBlockOrders with the codec's step at options.quality.
std::vector<uint8_t> ChooseRtiBlockOrders(const RtiCapture& capture, const RtiBuildOptions& options,
                                          const std::vector<const PlanarImage*>& images);

// The colour space the header records for a fit space.
PifColourSpace PifColourSpaceFor(ColorEncoding fit_space, int channels);

}  // namespace pif
