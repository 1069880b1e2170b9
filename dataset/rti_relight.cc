#include "dataset/rti_relight.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "pif/io/image_file.h"
#include "pif/io/lp_file.h"
#include "pif/srgb.h"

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

// Splits "a:b:c" at colons into at most `max_fields`; the last keeps any further colons (a path).
std::vector<std::string> SplitFields(const std::string& s, size_t max_fields) {
  std::vector<std::string> out;
  size_t begin = 0;
  while (out.size() + 1 < max_fields) {
    const size_t colon = s.find(':', begin);
    if (colon == std::string::npos) break;
    out.push_back(s.substr(begin, colon - begin));
    begin = colon + 1;
  }
  out.push_back(s.substr(begin));
  return out;
}

bool ParseNumber(const std::string& s, double* v) {
  std::istringstream in(s);
  std::string rest;
  return (in >> *v) && !(in >> rest) && std::isfinite(*v);
}

// Reads an image as linear RGB (grey replicated): a slide or an environment map.
Status ReadLinearRgb(const std::string& path, const std::string& bad,
                     std::shared_ptr<PlanarImage>* out) {
  LoadedImage img;
  Status s = ReadImage(path, &img, /*to_linear=*/true);
  if (!s.ok()) return Status(s.code(), bad + s.message());
  auto rgb = std::make_shared<PlanarImage>(img.pixels.width(), img.pixels.height(), 3);
  for (int c = 0; c < 3; ++c)
    std::copy_n(img.pixels.plane(std::min(c, img.pixels.planes() - 1)), rgb->plane_size(),
                rgb->plane(c));
  for (float v : rgb->data())
    if (!std::isfinite(v) || v < 0)
      return Status::InvalidInput(bad + path + " has negative or non-finite values");
  *out = std::move(rgb);
  return Status::Ok();
}

Status ParsePointOrSpot(const std::string& spec, bool spot, LightSpec* light) {
  const std::string bad = "--light '" + spec + "': ";
  const std::vector<std::string> f = SplitFields(spec.substr(spot ? 5 : 6), 6);
  LocalLight& l = light->local;
  l.kind = spot ? LocalLightKind::kSpot : LocalLightKind::kPoint;
  if (!ParseTriple(f[0], &l.position_m))
    return Status::InvalidInput(bad + "the position must be three numbers x,y,z (metres)");
  size_t next = 1;
  if (spot) {
    double angle = 0, falloff = kDefaultSpotFalloffDeg;
    if (f.size() < 3 || !ParseTriple(f[1], &l.axis) || !ParseNumber(f[2], &angle))
      return Status::InvalidInput(bad + "expected spot:x,y,z:ax,ay,az:angle_deg[:falloff][:r,g,b]");
    next = 3;
    if (f.size() > next && f[next].find(',') == std::string::npos) {
      if (!ParseNumber(f[next], &falloff) || falloff < 0)
        return Status::InvalidInput(bad + "the falloff must be a number of degrees >= 0");
      ++next;
    }
    if (!(angle > 0 && angle < 180))
      return Status::InvalidInput(bad + "the cone angle must be in (0, 180) degrees");
    l.cone_outer_deg = angle;
    l.cone_inner_deg = std::max(0.0, angle - std::max(falloff, 1e-3));
  }
  if (f.size() > next && !ParseTriple(f[next], &l.rgb))
    return Status::InvalidInput(bad + "the colour must be three numbers r,g,b");
  if (f.size() > next + 1) return Status::InvalidInput(bad + "too many fields");
  light->kind = LightSpec::Kind::kLocal;
  std::string why;
  if (!l.Check(&why)) return Status::InvalidInput(bad + why);
  return Status::Ok();
}

Status ParseProjector(const std::string& spec, LightSpec* light) {
  const std::string bad = "--light '" + spec + "': ";
  const std::vector<std::string> f = SplitFields(spec.substr(10), 4);
  LocalLight& l = light->local;
  l.kind = LocalLightKind::kProjector;
  if (f.size() != 4 || !ParseTriple(f[0], &l.position_m) || !ParseTriple(f[1], &l.axis) ||
      !ParseNumber(f[2], &l.fov_x_deg) || f[3].empty())
    return Status::InvalidInput(bad + "expected projector:x,y,z:ax,ay,az:fov_deg:SLIDE.png");
  if (Status s = ReadLinearRgb(f[3], bad, &light->slide); !s.ok()) return s;
  l.slide = light->slide.get();
  light->kind = LightSpec::Kind::kLocal;
  std::string why;
  if (!l.Check(&why)) return Status::InvalidInput(bad + why);
  return Status::Ok();
}

}  // namespace

Status ParseAnyLightSpec(const std::string& spec, LightSpec* light) {
  *light = LightSpec{};
  if (spec.rfind("dir:", 0) == 0) return ParseLightSpec(spec, &light->directional);
  if (spec.rfind("point:", 0) == 0) return ParsePointOrSpot(spec, false, light);
  if (spec.rfind("spot:", 0) == 0) return ParsePointOrSpot(spec, true, light);
  if (spec.rfind("projector:", 0) == 0) return ParseProjector(spec, light);
  if (spec.rfind("env:", 0) == 0) {
    if (spec.size() == 4) return Status::InvalidInput("--light 'env:': name the map, env:MAP.exr");
    light->kind = LightSpec::Kind::kEnvironment;
    return ReadLinearRgb(spec.substr(4), "--light '" + spec + "': ", &light->environment);
  }
  return Status::InvalidInput("--light '" + spec +
                              "': expected dir:, point:, spot:, projector: or env: (see pif "
                              "relight --help)");
}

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
