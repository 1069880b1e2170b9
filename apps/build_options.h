#pragma once
// The per-scene model choices on the command line, in one place: `--order` for every command that
// builds a dataset, and the order rule and λ options that `pif build --images --lp` and
// `pif bench rti` share.

#include <string>

#include "apps/options.h"
#include "dataset/rti_build.h"
#include "pif/util/status.h"

namespace pif {

// --order fixed|auto (bound to *order), --gcv-tolerance, --rate-weight and --auto-lambda (bound
// to *build).
void AddModelChoiceOptions(OptionSet* app, RtiBuildOptions* build, std::string* order);

// --order's value: "fixed" or "auto" into *adaptive; otherwise one InvalidInput line.
Status ParseOrderOption(const std::string& order, bool* adaptive);

}  // namespace pif
