#include "pif/io/rti_relight.h"

#include <cmath>
#include <sstream>

#include "pif/io/image_file.h"
#include "pif/io/lp_file.h"

namespace pif {
namespace {

// Parses "a,b,c" into three finite numbers.
bool ParseTriple(const std::string& s, Eigen::Vector3d* v) {
  std::istringstream in(s);
  char c1 = 0, c2 = 0;
  double a, b, c;
  if (!(in >> a >> c1 >> b >> c2 >> c) || c1 != ',' || c2 != ',') return false;
  std::string rest;
  if (in >> rest) return false;
  *v = Eigen::Vector3d(a, b, c);
  return v->allFinite();
}

}  // namespace

Status ParseLightSpec(const std::string& spec, DirectionalLight* light) {
  const std::string bad = "--light '" + spec + "': ";
  if (spec.rfind("dir:", 0) != 0) {
    return Status::InvalidInput(bad + "expected dir:x,y,z[:r,g,b] (only directional lights)");
  }
  const std::string body = spec.substr(4);
  const size_t colon = body.find(':');
  Eigen::Vector3d dir, rgb = Eigen::Vector3d::Ones();
  if (!ParseTriple(body.substr(0, colon), &dir)) {
    return Status::InvalidInput(bad + "the direction must be three numbers x,y,z");
  }
  if (colon != std::string::npos && !ParseTriple(body.substr(colon + 1), &rgb)) {
    return Status::InvalidInput(bad + "the colour must be three numbers r,g,b");
  }
  if (dir.stableNorm() < kLpMinNorm) {
    return Status::InvalidInput(bad + "zero-length direction");
  }
  if (rgb.minCoeff() < 0) return Status::InvalidInput(bad + "colour components must be >= 0");
  light->dir_in_light = LightDirFromLp(dir);
  light->rgb = rgb;
  return Status::Ok();
}

bool IsSrgbColourSpace(PifColourSpace space) {
  return space == PifColourSpace::kSrgbGrey || space == PifColourSpace::kSrgbRec709;
}

PlanarImage RelightLinear(const ShMaps& maps, PifColourSpace space,
                          const std::vector<DirectionalLight>& lights, int threads) {
  RelightOptions options;
  options.threads = threads;
  if (!IsSrgbColourSpace(space)) return RelightDirectional(maps, lights, options);
  PlanarImage sum(maps.width(), maps.height(), maps.channels);
  for (const DirectionalLight& light : lights) {
    DirectionalLight white = light;
    white.rgb = Eigen::Vector3d::Ones();
    PlanarImage one = RelightDirectional(maps, {white}, options);
    for (int c = 0; c < maps.channels; ++c) {
      const float gain = static_cast<float>(maps.channels == 3 ? light.rgb[c] : light.rgb.mean());
      const float* src = one.plane(c);
      float* dst = sum.plane(c);
      for (size_t i = 0; i < one.plane_size(); ++i) {
        dst[i] += gain * SrgbToLinear(std::min(src[i], 1.0f));
      }
    }
  }
  return sum;
}

}  // namespace pif
