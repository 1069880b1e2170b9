#pragma once
// A dataset relit under any mix of lights (dataset/rti_relight.h LightSpec): distant lights and an
// environment fold into one light vector per channel (one pass over the maps); point, spot and
// projector lights are evaluated per pixel at the pixel's 3-D point (capture/dataset_geometry.h)
// with their 1/r^2, scaled so that a light of colour 1 at the dataset's reference distance
// (metadata "reference_distance_m", 1 m when absent) lights like a unit directional light.

#include <string>
#include <vector>

#include "capture/dataset_geometry.h"
#include "dataset/rti_relight.h"
#include "pif/image.h"
#include "pif/io/pif_file.h"
#include "pif/util/status.h"

namespace pif {

// What a relight did (for the command's report line).
struct DatasetRelightReport {
  int directional = 0, local = 0, environment = 0;  // lights of each kind
  std::string points_source;                        // "depth map" / "table plane" / ""
  double unit_distance_m = 1.0;                     // r0 used for local lights
};

// The relit image in linear light (planes = maps.channels), clamped at 0. `maps` are the decoded
// maps of `dataset`. kInvalidInput with one line when a local light or an environment meets an
// sRGB-encoded dataset, or a local light a dataset without a rig (DatasetPixelPoints).
// `points` picks where local lights see each pixel (capture/dataset_geometry.h).
Status RelightDataset(const PifDataset& dataset, const ShMaps& maps,
                      const std::vector<LightSpec>& lights, int threads, PlanarImage* linear,
                      DatasetRelightReport* report = nullptr,
                      PixelPointSource points = PixelPointSource::kAuto);

// The dataset's reference distance for local lights (metres; 1 when it records none).
double DatasetUnitDistance(const PifDataset& dataset);

}  // namespace pif
