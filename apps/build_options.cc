#include "apps/build_options.h"

namespace pif {

void AddBuildOptions(OptionSet* app, RtiBuildOptions* build, std::string* order) {
  app->add_option("--quality", build->quality, "codec quality 1..100")->capture_default_str();
  app->add_option("--target-psnr", build->target_psnr_db,
                  "rate control to this relit PSNR at the capture's lights (dB)");
  app->add_flag("--mask-black,!--no-mask-black", build->mask_black,
                "leave out black-clipped samples per pixel");
  app->add_flag("--mask-saturated,!--no-mask-saturated", build->mask_saturated,
                "leave out saturated samples per pixel");
  app->add_option("--threads", build->threads, "worker threads")->capture_default_str();
  app->add_flag("--plain-sh{false}", build->hemisphere_basis,
                "store the paper's SH instead of the hemisphere-orthonormal basis");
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

Status ParseFitSpace(const std::string& name, ColorEncoding* space) {
  if (name != "srgb" && name != "linear")
    return Status::InvalidInput("--fit-space must be srgb or linear, not '" + name + "'");
  *space = name == "srgb" ? ColorEncoding::kSrgb : ColorEncoding::kLinear;
  return Status::Ok();
}

}  // namespace pif
