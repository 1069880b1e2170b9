#pragma once
// Where each pixel of a dataset is in 3-D, for lights at a finite distance (pif/relight_local.h).
// The build stores the rig it used in the dataset's metadata (key "rig", the rig.json object of
// calibration/rig.h); from it each pixel's view ray meets the depth map (DPTH chunk, camera z)
// when the dataset has one, else the surface the build fitted on (the rig's spheres, else the
// calibrated table plane: RigSurfacePoint). Points are in the dataset's light
// frame: the table frame (z up off the table) for kTable datasets, the camera frame for kCamera.

#include <string>

#include <nlohmann/json.hpp>

#include "calibration/rig.h"
#include "pif/image.h"
#include "pif/io/pif_file.h"
#include "pif/relight_local.h"
#include "pif/util/status.h"

namespace pif {

// The metadata value that records a rig in a dataset (its rig.json object).
nlohmann::ordered_json RigMetadata(const Rig& rig);

// The rig a dataset was built with. kNotFound when its metadata records none (an imported RTI
// capture); kInvalidInput when the record is malformed.
Status DatasetRig(const PifDataset& dataset, Rig* rig);

// Which 3-D model the pixel points come from.
enum class PixelPointSource {
  kAuto,         // the depth map when the dataset has one, else the rig's surface
  kDepthMap,     // the DPTH chunk (camera z)
  kRigSurface,   // the rig's spheres, else the table plane (what the build fitted on)
  kHeightField,  // the table plane raised by a height field integrated from the dataset's own
                 // normals (pif/height_field.h): objects that no calibration knows
};
const char* PixelPointSourceName(PixelPointSource s);
// "auto", "depth", "rig", "heightfield" -> the source; false for another name.
bool ParsePixelPointSource(const std::string& name, PixelPointSource* s);

// Each pixel's 3-D point in the dataset's light frame (metres). kInvalidInput, with one line saying
// what to do, when the dataset has no rig, a rig without a table plane (and no depth map), a
// camera of another size, or a light frame other than table or camera. Pixels outside the
// dataset's mask, behind the camera or whose ray misses the plane are marked invalid.
// `want` picks the model (kAuto as above; kHeightField needs `maps`, the decoded maps); `used`
// receives the one used.
Status DatasetPixelPoints(const PifDataset& dataset, PixelPoints* points,
                          PixelPointSource* used = nullptr,
                          PixelPointSource want = PixelPointSource::kAuto,
                          const ShMaps* maps = nullptr);

}  // namespace pif
