#pragma once
// The dataset build's options on the command line, in one place: the one binding of RtiBuildOptions
// that `pif build --images --lp` and `pif bench rti` share, and the words of `--order` (every
// command that builds a dataset) and `--fit-space`.

#include <string>

#include "apps/options.h"
#include "dataset/rti_build.h"
#include "pif/io/image_file.h"
#include "pif/util/status.h"

namespace pif {

// Binds the fields of *build that both commands take as one value: --quality, --target-psnr,
// --mask-black and --mask-saturated (each with its --no- form), --threads, --plain-sh,
// --gcv-tolerance, --rate-weight, --auto-lambda, and --order (the word, into *order; see
// ParseOrderOption). --lmax, --lambda and --fit-space are each command's own: `pif bench rti`
// takes lists of them to sweep.
void AddBuildOptions(OptionSet* app, RtiBuildOptions* build, std::string* order);

// --order's value: "fixed" or "auto" into *adaptive; otherwise one InvalidInput line.
Status ParseOrderOption(const std::string& order, bool* adaptive);

// --fit-space's value: "srgb" or "linear" into *space (the colour space the capture is loaded and
// fitted in, RtiLoadOptions::fit_space); otherwise one InvalidInput line.
Status ParseFitSpace(const std::string& name, ColorEncoding* space);

}  // namespace pif
