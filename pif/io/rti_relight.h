#pragma once
// Relighting a dataset whose maps were fitted to sRGB code values or to linear light: lights always
// add up in linear light. For sRGB maps each light is relit on its own (the model of a single
// photograph), decoded to linear and summed with its colour; linear maps fold all lights at once.

#include <string>
#include <vector>

#include "pif/image.h"
#include "pif/io/pif_file.h"
#include "pif/relight.h"
#include "pif/util/status.h"

namespace pif {

// Parses "dir:x,y,z" or "dir:x,y,z:r,g,b" (direction in the .lp frame, converted with
// LightDirFromLp; colour defaults to 1,1,1). kInvalidInput with one line naming the rule.
Status ParseLightSpec(const std::string& spec, DirectionalLight* light);

// Whether a header colour space holds sRGB-encoded maps.
bool IsSrgbColourSpace(PifColourSpace space);

// Relit image in linear light (planes = maps.channels), clamped at 0.
PlanarImage RelightLinear(const ShMaps& maps, PifColourSpace space,
                          const std::vector<DirectionalLight>& lights, int threads);

}  // namespace pif
