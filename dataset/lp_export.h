#pragma once
// Export of a dataset as an ordinary RTI capture: the dataset relit under a set of directional
// lights, one sRGB PNG per light (000.png, 001.png, ...), and the `.lp` light file naming them
// (lights.lp, directions in the RTI frame). Any RTI builder (RTIBuilder, Relight, hshfitter) can
// fit that folder again.

#include <string>
#include <vector>

#include <Eigen/Core>

#include "pif/image.h"
#include "pif/io/lp_file.h"
#include "pif/io/pif_file.h"
#include "pif/util/status.h"

namespace pif {

// Options of the `.lp` folder export.
struct LpExportOptions {
  int lights = 49;               // relit images (Fibonacci spiral over the cap), 1..1000
  double max_zenith_deg = 75.0;  // cap of the light directions (deg from the camera axis)
  double exposure_ev = 0.0;      // gain 2^EV in linear light before the sRGB encoding
  // Rotation from the dataset's light frame to the RTI frame (RtiFromLightFrame, rti_refit.h).
  Eigen::Matrix3d rti_from_light = Eigen::Matrix3d::Identity();
  bool png16 = false;  // 16-bit PNGs instead of 8-bit
  int threads = 2;     // worker threads of the relighter (>= 1)

  // False with the violated rule in *why.
  bool Check(std::string* why) const;
};

// The lights of the export, named 000.png, 001.png, ... (directions in the RTI frame).
std::vector<LpLight> LpExportLights(const LpExportOptions& options);

// Writes the folder `dir` (which must not exist or be empty) atomically: lights.lp and one PNG
// per light. Fails with kInvalidInput for bad options or empty maps.
Status WriteLpFolder(const std::string& dir, const ShMaps& maps, PifColourSpace space,
                     const LpExportOptions& options);

}  // namespace pif
