#include "capture/dataset_geometry.h"

#include "capture/near_light_sh.h"
#include "pif/height_field.h"
#include "pif/relight_local.h"
#include "pif/util/median.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace pif {
namespace {

constexpr double kMinRayZ = 1e-9;  // a ray this parallel to the image plane has no depth
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr float kMinNormalZ = 0.2f;    // steeper normals (silhouettes) constrain nothing
constexpr double kMaxSlope = 2.75;     // tan(70 deg): the steepest slope integrated
constexpr float kFlatNormalZ = 0.99f;  // within 8 deg of up: a pixel of the table
constexpr double kTableSnapM = 0.01;   // a flat pixel this close to the table is on it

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

// The view ray of pixel (x, y) in the table frame, and its point at height z_m over the table.
struct TableRay {
  Eigen::Vector3d o, d;
  bool At(double z_m, Eigen::Vector3d* p) const {
    if (std::fabs(d.z()) < kMinRayZ || (z_m - o.z()) / d.z() <= 0) return false;
    *p = o + d * ((z_m - o.z()) / d.z());
    return true;
  }
};

// Points on the table plane raised by the height field of the dataset's own normals: the normals'
// slopes (table frame) turned into differences between neighbouring pixels through each pixel's
// table point, integrated (IntegrateGradients), and each ray cut at its height.
Status HeightFieldPoints(const PifDataset& ds, const Rig& rig, const ShMaps& maps,
                         const Eigen::Isometry3d& light_from_cam, PixelPoints* points) {
  if (ds.header.light_frame != PifLightFrame::kTable)
    return Status::InvalidInput("a height field needs a dataset in the table frame");
  const int w = maps.width(), h = maps.height();
  const size_t n = static_cast<size_t>(w) * h;
  const Eigen::Isometry3d table_from_cam = rig.table->cam_from_table.inverse();
  std::vector<TableRay> rays(n);
  std::vector<Eigen::Vector3d> base(n, Eigen::Vector3d::Constant(kNaN));
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const ViewRay r = PixelToRay(rig.camera, Eigen::Vector2d(x, y));
      const size_t i = static_cast<size_t>(y) * w + x;
      rays[i] = {table_from_cam * r.origin_in_cam, table_from_cam.linear() * r.dir_in_cam};
      rays[i].At(0.0, &base[i]);
    }
  ShMaps converted;  // only when the caller's maps are not plain SH already
  if (maps.basis != ShBasisKind::kSh) converted = ToShBasis(maps);
  const std::vector<Eigen::Vector3f> normals =
      NormalsFromShMaps(maps.basis == ShBasisKind::kSh ? maps : converted, ds.mask);
  std::vector<double> gx(n, 0.0), gy(n, 0.0), weight(n, 0.0);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const size_t i = static_cast<size_t>(y) * w + x;
      const Eigen::Vector3f& nn = normals[i];
      if (!(nn.z() > kMinNormalZ) || !base[i].allFinite()) continue;
      const double sx = std::clamp(double{-nn.x() / nn.z()}, -kMaxSlope, kMaxSlope);
      const double sy = std::clamp(double{-nn.y() / nn.z()}, -kMaxSlope, kMaxSlope);
      weight[i] = nn.z() * nn.z();
      if (x + 1 < w && base[i + 1].allFinite())
        gx[i] = sx * (base[i + 1].x() - base[i].x()) + sy * (base[i + 1].y() - base[i].y());
      if (y + 1 < h && base[i + w].allFinite())
        gy[i] = sx * (base[i + w].x() - base[i].x()) + sy * (base[i + w].y() - base[i].y());
    }
  std::vector<double> height = IntegrateGradients(w, h, gx, gy, weight);
  // The table is the level most flat pixels share: shift the median of those to 0.
  std::vector<double> flat;
  for (size_t i = 0; i < n; ++i)
    if (normals[i].z() > kFlatNormalZ) flat.push_back(height[i]);
  const double table_level = Median(flat);
  points->Resize(w, h);
  for (size_t i = 0; i < n; ++i) {
    if (!ds.mask.empty() && !ds.mask[i]) continue;
    // A flat pixel the field leaves within kTableSnapM of the table is the table: the integral
    // drifts there by what shadows and texture put into the normals.
    double z = std::max(0.0, height[i] - table_level);
    if (normals[i].z() > kFlatNormalZ && z < kTableSnapM) z = 0.0;
    Eigen::Vector3d p_in_table;
    if (!rays[i].At(z, &p_in_table)) continue;
    points->Set(i, light_from_cam * (rig.table->cam_from_table * p_in_table));
  }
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
  switch (s) {
    case PixelPointSource::kAuto:
      return "auto";
    case PixelPointSource::kDepthMap:
      return "depth map";
    case PixelPointSource::kRigSurface:
      return "rig's spheres and table plane";
    case PixelPointSource::kHeightField:
      return "table plane raised by the normals' height field";
  }
  return "unknown";
}

bool ParsePixelPointSource(const std::string& name, PixelPointSource* s) {
  if (name == "auto") return *s = PixelPointSource::kAuto, true;
  if (name == "depth") return *s = PixelPointSource::kDepthMap, true;
  if (name == "rig") return *s = PixelPointSource::kRigSurface, true;
  if (name == "heightfield") return *s = PixelPointSource::kHeightField, true;
  return false;
}

Status DatasetPixelPoints(const PifDataset& ds, PixelPoints* points, PixelPointSource* used,
                          PixelPointSource want, const ShMaps* maps) {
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
  const bool has_depth = ds.depth_m.size() == static_cast<size_t>(w) * h;
  if (want == PixelPointSource::kAuto)
    want = has_depth ? PixelPointSource::kDepthMap : PixelPointSource::kRigSurface;
  if (want == PixelPointSource::kDepthMap && !has_depth)
    return Status::InvalidInput("the dataset has no depth map (--points depth)");
  if (want != PixelPointSource::kDepthMap && !rig.table)
    return Status::InvalidInput("the dataset's rig has no table plane for its pixels' points");
  if (used) *used = want;
  if (want == PixelPointSource::kHeightField) {
    if (!maps) return Status::InvalidInput("a height field needs the dataset's maps");
    return HeightFieldPoints(ds, rig, *maps, light_from_cam, points);
  }
  points->Resize(w, h);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const size_t i = static_cast<size_t>(y) * w + x;
      if (!ds.mask.empty() && !ds.mask[i]) continue;
      const ViewRay ray = PixelToRay(rig.camera, Eigen::Vector2d(x, y));
      Eigen::Vector3d x_in_cam;
      if (want == PixelPointSource::kDepthMap) {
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
  return Status::Ok();
}

}  // namespace pif
