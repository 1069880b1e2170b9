#pragma once
// Relighting a dataset whose maps were fitted to sRGB code values or to linear light: lights always
// add up in linear light. For sRGB maps each light is relit on its own (the model of a single
// photograph), decoded to linear and summed with its colour; linear maps fold all lights at once.

#include <memory>
#include <string>
#include <vector>

#include "pif/image.h"
#include "pif/io/pif_file.h"
#include "pif/relight.h"
#include "pif/relight_local.h"
#include "pif/util/status.h"

namespace pif {

// Parses "dir:x,y,z" or "dir:x,y,z:r,g,b" (direction in the .lp frame, converted with
// LightDirFromLp; colour defaults to 1,1,1). kInvalidInput with one line naming the rule.
Status ParseLightSpec(const std::string& spec, DirectionalLight* light);

// One light of `pif relight --light`, any kind (docs/relight.md). Positions are metres and axes
// directions in the dataset's light frame (the table frame of a rig build: z up off the table);
// `dir:` directions are in the .lp convention (LightDirFromLp).
//   dir:x,y,z[:r,g,b]                                   a distant light
//   point:x,y,z[:r,g,b]                                 an isotropic point light
//   spot:x,y,z:ax,ay,az:angle_deg[:falloff_deg][:r,g,b]  zero beyond angle_deg from the axis, a
//                                                       smooth edge falloff_deg wide (default 5)
//   projector:x,y,z:ax,ay,az:fov_deg:SLIDE.png          a slide (sRGB image) through a pinhole
//   env:MAP.exr                                         an equirectangular sky (FoldEnvironment)
struct LightSpec {
  enum class Kind { kDirectional, kLocal, kEnvironment };
  Kind kind = Kind::kDirectional;
  DirectionalLight directional;              // kDirectional
  LocalLight local;                          // kLocal (its slide points into `slide`)
  std::shared_ptr<PlanarImage> slide;        // projector slide, linear RGB
  std::shared_ptr<PlanarImage> environment;  // kEnvironment: linear RGB equirect map
};

// Spot edge width when the spec gives none (PBRT-v4's default cone delta).
constexpr double kDefaultSpotFalloffDeg = 5.0;

// Parses any light spec above, reading a projector's slide or an environment map. kInvalidInput
// (or kNotFound for a missing file) with one line naming the rule.
Status ParseAnyLightSpec(const std::string& spec, LightSpec* light);

// Relit image in linear light (planes = maps.channels), clamped at 0.
PlanarImage RelightLinear(const ShMaps& maps, PifColourSpace space,
                          const std::vector<DirectionalLight>& lights, int threads);

}  // namespace pif
