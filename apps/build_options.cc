#include "apps/build_options.h"

namespace pif {

void AddModelChoiceOptions(OptionSet* app, RtiBuildOptions* build, std::string* order) {
  app->add_option("--order", *order, "fixed (lmax everywhere) or auto (per 8x8 block, up to lmax)")
      ->capture_default_str();
  app->add_option("--gcv-tolerance", build->gcv_tolerance,
                  "--order auto: within (1+tol) of the best")
      ->capture_default_str();
  app->add_option("--rate-weight", build->rate_weight, "--order auto: weight of the rate term")
      ->capture_default_str();
  app->add_flag("--auto-lambda", build->auto_lambda,
                "choose the Tikhonov weight by generalised cross-validation (over 1e-6..1e-2)");
}

Status ParseOrderOption(const std::string& order, bool* adaptive) {
  if (order != "fixed" && order != "auto")
    return Status::InvalidInput("--order must be fixed or auto, not '" + order + "'");
  *adaptive = order == "auto";
  return Status::Ok();
}

}  // namespace pif
