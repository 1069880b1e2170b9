#pragma once
// From an `.rti` (HSH) or `.ptm` (LRGB) file back to SH maps: the file's model, as a viewer shows
// it (code values clamped to [0, 1]), is sampled at directions on the upper hemisphere of the RTI
// frame and fitted per pixel by the shared least-squares system of pif/sh_fit.h, in the SH basis
// orthonormal on the upper hemisphere. The maps hold sRGB code values in the `.lp` light frame:
// header kRtiImage, kSrgbRec709 (ImportedPifHeader).

#include <string>

#include "pif/image.h"
#include "pif/io/pif_file.h"
#include "pif/io/ptm_file.h"
#include "pif/io/rti_file.h"
#include "pif/io/rti_refit.h"
#include "pif/sh_fit.h"
#include "pif/util/status.h"

namespace pif {

// Options of the import fit.
struct RtiImportOptions {
  int lmax = 4;         // highest SH band of the maps (a PTM's quadratic is exact from lmax 2)
  int fit_dirs = 300;   // fit directions (Fibonacci spiral over the cap)
  int test_dirs = 101;  // held-out directions of the PSNR
  double max_zenith_rad = kRtiViewerMaxZenithRad;  // cap of the directions (rad)
  int threads = 2;                                 // worker threads over rows (>= 1)

  // False with the violated rule in *why.
  bool Check(std::string* why) const;
};

// What an import produced.
struct RtiImportResult {
  ShMaps maps;           // 3 channels, kHemisphereSh, sRGB code values, RTI light frame
  ShFitSummary fit;      // the shared system's summary
  double psnr_db = 0.0;  // maps against the file's model at the held-out directions (peak 1)
};

// Imports an HSH image / an LRGB PTM. Fails (kInvalidInput) for bad options or an empty image.
Status ImportHsh(const RtiHshImage& image, const RtiImportOptions& options,
                 RtiImportResult* result);
Status ImportPtm(const PtmLrgbImage& image, const RtiImportOptions& options,
                 RtiImportResult* result);

// The header of a dataset made from imported maps (kRtiImage, kSrgbRec709, kHemisphereSh).
PifHeader ImportedPifHeader(const ShMaps& maps);

}  // namespace pif
