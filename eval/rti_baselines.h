#pragma once
// The RTI tools' fixed bases on an RTI capture, fitted the usual way and scored by leave-one-out:
// the baselines of `pif bench rti` (and so of `pif bench all`'s dome section).

#include <nlohmann/json.hpp>

#include "dataset/rti_capture.h"

namespace pif {

// PTM-6, HSH-9 and HSH-16 (the bases of RTIBuilder/RTIViewer and Relight), each fitted by
// unweighted least squares per pixel and channel to the photographs as stored (8-bit sRGB codes),
// leaving one light out at a time and predicting it. `capture` must be in sRGB fit space. Per
// basis: loo_psnr_db (mean over the lights of the whole image's PSNR on 8-bit codes), loo_min_db,
// per_light_db and bytes (8-bit coefficient planes, as .ptm/.rti store them, uncompressed).
nlohmann::ordered_json MeasureRtiBaselines(const RtiCapture& capture, int threads, bool quiet);

}  // namespace pif
