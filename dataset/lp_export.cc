#include "dataset/lp_export.h"

#include <cmath>
#include <cstdio>

#include "dataset/rti_relight.h"
#include "pif/io/atomic_file.h"
#include "pif/io/image_file.h"
#include "pif/io/rti_refit.h"
#include "pif/io/staged_folder.h"
#include "pif/srgb.h"

namespace pif {

bool LpExportOptions::Check(std::string* why) const {
  if (lights < 1 || lights > 1000) return *why = "lights must be in [1, 1000]", false;
  if (!(max_zenith_deg > 0 && max_zenith_deg <= 90)) {
    return *why = "max_zenith_deg must be in (0, 90]", false;
  }
  RtiRefitOptions rotation;  // reuse the refit's rules for the exposure and the rotation
  rotation.exposure_ev = exposure_ev, rotation.rti_from_light = rti_from_light;
  rotation.threads = threads;
  return rotation.Check(why);
}

std::vector<LpLight> LpExportLights(const LpExportOptions& options) {
  const std::vector<Eigen::Vector3d> dirs =
      RtiCapDirections(options.lights, options.max_zenith_deg * M_PI / 180.0, 0.0);
  std::vector<LpLight> lights(dirs.size());
  for (size_t i = 0; i < dirs.size(); ++i) {
    char name[16];
    std::snprintf(name, sizeof(name), "%03d.png", static_cast<int>(i));
    lights[i].name = name;
    lights[i].dir_lp = dirs[i];
    lights[i].line = static_cast<int>(i) + 2;
  }
  return lights;
}

Status WriteLpFolder(const std::string& dir, const ShMaps& maps, PifColourSpace space,
                     const LpExportOptions& options) {
  std::string why;
  if (!options.Check(&why)) return Status::InvalidInput("lp export: " + why);
  if (maps.coeffs.empty() || (maps.channels != 1 && maps.channels != 3)) {
    return Status::InvalidInput("lp export: needs non-empty maps of 1 or 3 channels");
  }
  StagedFolder folder;
  Status s = folder.Open(dir);
  if (!s.ok()) return s;
  const std::vector<LpLight> lights = LpExportLights(options);
  if (!(s = WriteFileAtomically(folder.PathOf("lights.lp"), FormatLp(lights))).ok()) return s;
  const float gain = static_cast<float>(std::exp2(options.exposure_ev));
  for (const LpLight& l : lights) {
    DirectionalLight light;
    light.dir_in_light = options.rti_from_light.transpose() * LightDirFromLp(l.dir_lp);
    PlanarImage image = RelightLinear(maps, space, {light}, options.threads);
    for (float& v : image.data()) v *= gain;
    LinearToSrgb(&image);
    if (!(s = WriteImage(folder.PathOf(l.name), image, options.png16)).ok()) return s;
  }
  return folder.Commit();
}

}  // namespace pif
