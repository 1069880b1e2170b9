#include "capture/dataset_geometry.h"

#include "capture/near_light_sh.h"

#include <cmath>

namespace pif {
namespace {

constexpr double kMinRayZ = 1e-9;  // a ray this parallel to the image plane has no depth

// The light frame's transform from camera coordinates.
Status LightFromCam(const PifDataset& ds, const Rig& rig, Eigen::Isometry3d* light_from_cam) {
  if (ds.header.light_frame == PifLightFrame::kCamera) {
    light_from_cam->setIdentity();
    return Status::Ok();
  }
  if (ds.header.light_frame != PifLightFrame::kTable)
    return Status::InvalidInput(std::string("the dataset's light frame is ") +
                                PifLightFrameName(ds.header.light_frame) +
                                "; point, spot and projector lights need a table or camera frame "
                                "(build the dataset from a rig)");
  if (!rig.table)
    return Status::InvalidInput(
        "the dataset's rig has no table plane, which places its pixels in 3-D for point, spot "
        "and projector lights; calibrate the table (pif calibrate spheres) and build again");
  *light_from_cam = rig.table->cam_from_table.inverse();
  return Status::Ok();
}

}  // namespace

nlohmann::ordered_json RigMetadata(const Rig& rig) {
  return nlohmann::ordered_json::parse(RigToJson(rig));
}

Status DatasetRig(const PifDataset& dataset, Rig* rig) {
  if (dataset.metadata_json.empty())
    return Status::NotFound("the dataset records no rig (no metadata)");
  const nlohmann::json meta = nlohmann::json::parse(dataset.metadata_json, nullptr, false);
  if (meta.is_discarded() || !meta.is_object())
    return Status::InvalidInput("the dataset's metadata is not a JSON object");
  if (!meta.contains("rig")) return Status::NotFound("the dataset records no rig");
  Status s = ParseRigJson(meta["rig"].dump(), rig);
  if (!s.ok()) return Status::InvalidInput("the dataset's rig record: " + s.message());
  return Status::Ok();
}

const char* PixelPointSourceName(PixelPointSource s) {
  return s == PixelPointSource::kDepthMap ? "depth map" : "rig's spheres and table plane";
}

Status DatasetPixelPoints(const PifDataset& ds, PixelPoints* points, PixelPointSource* source) {
  Rig rig;
  Status s = DatasetRig(ds, &rig);
  if (s.code() == StatusCode::kNotFound)
    return Status::InvalidInput(
        "the dataset records no camera or table (" + s.message() +
        "), so its pixels have no 3-D position for point, spot and projector lights; use dir: or "
        "env: lights, or build the dataset from a calibrated rig");
  if (!s.ok()) return s;
  const int w = ds.header.width, h = ds.header.height;
  if (rig.camera.width_px != w || rig.camera.height_px != h)
    return Status::InvalidInput("the dataset's camera is " + std::to_string(rig.camera.width_px) +
                                "x" + std::to_string(rig.camera.height_px) + ", its maps " +
                                std::to_string(w) + "x" + std::to_string(h));
  Eigen::Isometry3d light_from_cam;
  s = LightFromCam(ds, rig, &light_from_cam);
  if (!s.ok()) return s;
  const bool depth = ds.depth_m.size() == static_cast<size_t>(w) * h;
  if (!depth && !rig.table)
    return Status::InvalidInput("the dataset has neither a depth map nor a table plane");
  points->Resize(w, h);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const size_t i = static_cast<size_t>(y) * w + x;
      if (!ds.mask.empty() && !ds.mask[i]) continue;
      const ViewRay ray = PixelToRay(rig.camera, Eigen::Vector2d(x, y));
      Eigen::Vector3d x_in_cam;
      if (depth) {
        const double z = ds.depth_m[i];
        if (!(z > 0) || std::fabs(ray.dir_in_cam.z()) < kMinRayZ) continue;
        x_in_cam =
            ray.origin_in_cam + ray.dir_in_cam * ((z - ray.origin_in_cam.z()) / ray.dir_in_cam.z());
      } else {  // the build's own surface: the rig's spheres, else the table plane
        const Eigen::Vector3f p = RigSurfacePoint(rig.camera, rig.table->plane, rig.spheres, x, y);
        if (!p.allFinite()) continue;
        x_in_cam = p.cast<double>();
      }
      points->Set(i, light_from_cam * x_in_cam);
    }
  if (source) *source = depth ? PixelPointSource::kDepthMap : PixelPointSource::kRigSurface;
  return Status::Ok();
}

}  // namespace pif
