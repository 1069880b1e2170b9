#include "capture/dataset_relight.h"

#include <nlohmann/json.hpp>

#include "capture/dataset_geometry.h"
#include "pif/relight.h"
#include "pif/relight_local.h"

namespace pif {

double DatasetUnitDistance(const PifDataset& dataset) {
  const nlohmann::json meta = nlohmann::json::parse(dataset.metadata_json, nullptr, false);
  if (meta.is_object() && meta.contains("reference_distance_m") &&
      meta["reference_distance_m"].is_number()) {
    const double r0 = meta["reference_distance_m"].get<double>();
    if (r0 > 0 && std::isfinite(r0)) return r0;
  }
  return 1.0;
}

Status RelightDataset(const PifDataset& dataset, const ShMaps& maps,
                      const std::vector<LightSpec>& lights, int threads, PlanarImage* linear,
                      DatasetRelightReport* report, PixelPointSource points_from) {
  DatasetRelightReport r;
  std::vector<DirectionalLight> dirs;
  std::vector<LocalLight> locals;
  Eigen::MatrixXf env_vectors = Eigen::MatrixXf::Zero(maps.channels, maps.coeff_count());
  for (const LightSpec& l : lights) {
    if (l.kind == LightSpec::Kind::kDirectional) dirs.push_back(l.directional), ++r.directional;
    if (l.kind == LightSpec::Kind::kLocal) locals.push_back(l.local), ++r.local;
    if (l.kind == LightSpec::Kind::kEnvironment) {
      env_vectors += FoldEnvironment(*l.environment, maps.lmax, maps.channels, maps.basis);
      ++r.environment;
    }
  }
  const bool srgb = IsSrgbColourSpace(dataset.header.colour_space);
  if (srgb && (r.local || r.environment))
    return Status::InvalidInput(
        "the dataset models sRGB code values (an imported photo set), whose lights do not add up "
        "across a pixel's own directions; point, spot, projector and env lights need a linear "
        "dataset built from a rig (pif build)");
  if (srgb) {
    *linear = RelightLinear(maps, dataset.header.colour_space, dirs, threads);
  } else {
    RelightOptions o;
    o.threads = threads;
    o.clamp_negative = false;
    Eigen::MatrixXf y = env_vectors;
    if (!dirs.empty()) y += FoldLights(dirs, maps.lmax, maps.channels, maps.basis);
    Relight(maps, y, o, linear);
  }
  if (!locals.empty()) {
    // Local lights read plain SH: convert once (the height field reads the same maps).
    ShMaps converted;
    const ShMaps* sh = &maps;
    if (maps.basis != ShBasisKind::kSh) converted = ToShBasis(maps, threads), sh = &converted;
    PixelPoints points;
    PixelPointSource source;
    if (Status s = DatasetPixelPoints(dataset, &points, &source, points_from, sh); !s.ok())
      return s;
    r.points_source = PixelPointSourceName(source);
    LocalRelightOptions o;
    o.threads = threads;
    o.unit_distance_m = r.unit_distance_m = DatasetUnitDistance(dataset);
    RelightLocal(*sh, points, locals, o, linear);
  }
  ClampNegative(linear);
  if (report) *report = r;
  return Status::Ok();
}

}  // namespace pif
