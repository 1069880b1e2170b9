#include "dataset/rti_capture.h"

#include <cmath>
#include <filesystem>
#include <limits>

#include "pif/io/lp_file.h"
#include "pif/srgb.h"
#include "pif/util/progress.h"

namespace pif {

bool RtiLoadOptions::Check(std::string* why) const {
  if (images_dir.empty()) return *why = "--images: name the folder of photographs", false;
  if (lp_path.empty()) return *why = "--lp: name the .lp light file", false;
  if (skip_light < -1) return *why = "skip_light must be -1 (none) or a light index", false;
  return true;
}

double SaturationLevel(ColorEncoding space, int bit_depth) {
  if (bit_depth > 16) return std::numeric_limits<double>::infinity();  // float EXR: no clipping
  const double max = bit_depth == 16 ? 65535.0 : 255.0;
  const double code = (max - 1.0) / max;  // the second-highest code counts as clipped
  const double v = space == ColorEncoding::kLinear ? SrgbToLinear(static_cast<float>(code)) : code;
  return v - 1e-6;  // below the float value of that code
}

double BlackLevel(ColorEncoding space, int bit_depth) {
  if (bit_depth > 16) return -std::numeric_limits<double>::infinity();
  return 0.0;  // code 0 (the same in both spaces)
}

Status LoadRtiCapture(const RtiLoadOptions& options, RtiCapture* capture) {
  std::string why;
  if (!options.Check(&why)) return Status::InvalidInput(why);
  std::vector<LpLight> lights;
  Status s = ReadLp(options.lp_path, &lights);
  if (!s.ok()) return s;
  if (options.skip_light >= static_cast<int>(lights.size())) {
    return Status::InvalidInput("skip_light " + std::to_string(options.skip_light) +
                                " is beyond the " + std::to_string(lights.size()) + " lights");
  }
  *capture = RtiCapture();
  capture->fit_space = options.fit_space;
  const bool to_linear = options.fit_space == ColorEncoding::kLinear;
  ProgressReporter progress("load", static_cast<int64_t>(lights.size()), options.quiet);
  for (int i = 0; i < static_cast<int>(lights.size()); ++i) {
    progress.Update();
    if (i == options.skip_light) continue;
    const LpLight& light = lights[i];
    std::string path;
    s = ResolveLpImage(options.images_dir, light, options.lp_path, &path);
    if (!s.ok()) return s;
    LoadedImage image;
    s = ReadImage(path, &image, to_linear);
    const std::string where = options.lp_path + ":" + std::to_string(light.line) + ": ";
    if (!s.ok()) return Status::InvalidInput(where + s.message());
    const int w = image.pixels.width(), h = image.pixels.height(), c = image.pixels.planes();
    if (capture->images.empty()) {
      capture->width = w, capture->height = h, capture->channels = c;
      capture->bit_depth = image.bit_depth;
      capture->source_encoding =
          image.bit_depth > 16 || std::filesystem::path(path).extension() == ".exr"
              ? ColorEncoding::kLinear
              : ColorEncoding::kSrgb;
    } else if (w != capture->width || h != capture->height || c != capture->channels) {
      return Status::InvalidInput(where + "image '" + path + "' is " + std::to_string(w) + "x" +
                                  std::to_string(h) + "x" + std::to_string(c) +
                                  " but the first is " + std::to_string(capture->width) + "x" +
                                  std::to_string(capture->height) + "x" +
                                  std::to_string(capture->channels) + " (all photos must match)");
    }
    // An EXR holds linear light: encode it when fitting in sRGB.
    if (image.encoding == ColorEncoding::kLinear && !to_linear) LinearToSrgb(&image.pixels);
    capture->images.push_back(std::move(image.pixels));
    capture->files.push_back(path);
    capture->light_dirs.push_back(LightDirFromLp(light.dir_lp));
  }
  if (capture->images.empty()) return Status::InvalidInput("no images left to fit");
  return Status::Ok();
}

}  // namespace pif
