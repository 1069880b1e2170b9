#pragma once
// The web format Relight (cnr-isti-vclab/relight, RtiBuilder::saveJSON) writes and OpenLIME's
// LayerRTI / ShaderRTI read, for HSH in the "rgb" colour space (docs/formats.md):
//   info.json     {"width", "height", "format": "jpg", "type": "hsh", "colorspace": "rgb",
//                  "nplanes": 27, "quality", "materials": [{"scale": [27], "bias": [27]}]}
//   plane_j.jpg   j = 0..8; its R, G, B hold HSH coefficient j of R, G, B (row 0 = image top)
// Plane p = 3 j + c is decoded as (byte / 255 - bias[p]) * scale[p] (ShaderRTI.js, RGB.render),
// in the unit of the displayed value in [0, 1]; the viewer sums it against HSH.lightWeights.

#include <string>
#include <vector>

#include "pif/io/rti_file.h"
#include "pif/util/status.h"

namespace pif {

// Coefficient planes of the HSH "rgb" web format: 9 terms x 3 colours.
constexpr int kRelightHshPlanes = 27;

// Options of the writer.
struct RelightFolderOptions {
  int jpeg_quality = 95;  // JPEG quality 1..100 (Relight's default)

  // False with the violated rule in *why.
  bool Check(std::string* why) const;
};

// Quantisation of one plane: value = (byte / 255 - bias) * scale.
struct RelightPlaneQuant {
  float scale = 1.0f;  // max - min of the plane (1 if constant)
  float bias = 0.0f;   // -min / scale
};

// The writer's per-plane quantisation of a 9-term image (index 3 j + c).
std::vector<RelightPlaneQuant> RelightQuantisation(const RtiHshImage& image);

// The info.json text for `image` with that quantisation.
std::string RelightInfoJson(const RtiHshImage& image, const std::vector<RelightPlaneQuant>& quant,
                            const RelightFolderOptions& options);

// Writes the folder `dir` (which must not exist or be empty) atomically. Fails (kInvalidInput)
// unless the image holds 9 terms.
Status WriteRelightFolder(const std::string& dir, const RtiHshImage& image,
                          const RelightFolderOptions& options = {});

// Reads a folder of this layout (HSH, "rgb", 27 planes) back into a 9-term image.
Status ReadRelightFolder(const std::string& dir, RtiHshImage* image);

}  // namespace pif
