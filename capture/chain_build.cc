#include "capture/chain_build.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <future>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <sstream>

#include "capture/dataset_geometry.h"
#include "geometry/camera.h"
#include "pif/sh.h"
#include "pif/sh_order.h"
#include "pif/util/angle.h"

namespace pif {
namespace {

double Seconds(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

// One line naming the radiometry the frames went through.
std::string RadiometryLine(const Response& r) {
  std::ostringstream s;
  s << ResponseKindName(r.kind) << " response";
  if (!r.black_level.empty()) {
    double mean = 0;
    for (double b : r.black_level) mean += b / r.black_level.size();
    s << ", black level " << mean << " (normalised code)";
  } else {
    s << ", black level 0 (the rig has no dark frames)";
  }
  return s.str();
}

// Table points seen at the image's four corners (camera frame, metres); fewer when a corner's ray
// misses the table.
std::vector<Eigen::Vector3d> CornerTablePoints(const Rig& rig) {
  std::vector<Eigen::Vector3d> points;
  const double w = rig.camera.width_px, h = rig.camera.height_px;
  if (!(w > 0 && h > 0)) return points;  // no image size: no footprint to measure
  for (const Eigen::Vector2d& px : {Eigen::Vector2d(0, 0), Eigen::Vector2d(w, 0),
                                    Eigen::Vector2d(0, h), Eigen::Vector2d(w, h)}) {
    const ViewRay ray = PixelToRay(rig.camera, px);
    const double along = ray.dir_in_cam.dot(rig.table->plane.normal_in_cam);
    if (std::abs(along) < 1e-9) continue;
    const double t =
        -(rig.table->plane.distance + ray.origin_in_cam.dot(rig.table->plane.normal_in_cam)) /
        along;
    if (t > 0) points.push_back(ray.origin_in_cam + t * ray.dir_in_cam);
  }
  return points;
}

// The light's parallax across the scene (degrees): the largest angle between its directions from
// the table points at the image corners.
double ParallaxDeg(const std::vector<Eigen::Vector3d>& corners, const Eigen::Vector3d& light) {
  double worst = 0;
  for (size_t i = 0; i < corners.size(); ++i)
    for (size_t j = i + 1; j < corners.size(); ++j)
      worst = std::max(
          worst, AngleDeg((light - corners[i]).normalized(), (light - corners[j]).normalized()));
  return worst;
}

double MedianOf(std::vector<double> v) {
  if (v.empty()) return -1;
  std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
  return v[v.size() / 2];
}

// The chosen model and why. A near model when most frames have a position (the rest are left out,
// counted: a live session's few frames tracked on one sphere must not turn the whole dataset
// directional) and the light's parallax across the scene exceeds the tracker's own direction
// uncertainty (medians over the frames): a light so far that every pixel sees it from within σ
// of one direction is modelled as directional, which needs no position.
BuildLightModel ChooseModel(const Rig& rig, const LightLog& log, const ChainBuildOptions& o,
                            std::string* reason) {
  if (!o.auto_model) {
    *reason = "chosen by the options";
    return o.fit.model;
  }
  const bool most_positions = log.accepted() > 0 && 4 * log.with_position() >= 3 * log.accepted();
  if (!most_positions) {
    *reason = std::to_string(log.with_position()) + " of " + std::to_string(log.accepted()) +
              " accepted frames have a light position (fewer than 3/4)";
    return BuildLightModel::kDirectional;
  }
  const std::vector<Eigen::Vector3d> corners = CornerTablePoints(rig);
  std::vector<double> parallax, sigma;
  for (const LightLogEntry& e : log.frames) {
    if (!e.accepted || !e.position_in_cam) continue;
    if (corners.size() >= 2) parallax.push_back(ParallaxDeg(corners, *e.position_in_cam));
    if (e.dir_std_deg >= 0) sigma.push_back(e.dir_std_deg);
  }
  const double p = MedianOf(parallax), s = MedianOf(sigma);
  if (p < 0) {
    *reason = "the table's footprint in the image is unknown: a near model from the positions";
    return o.fit.model == BuildLightModel::kDirectional ? BuildLightModel::kSpot : o.fit.model;
  }
  char buf[160];
  std::snprintf(buf, sizeof(buf),
                "median parallax across the scene %.2f deg %s the tracker's "
                "median direction sigma %.2f deg",
                p, p > s ? "exceeds" : "is within", s);
  *reason = buf;
  if (p >= 0 && s >= 0 && p <= s) return BuildLightModel::kDirectional;
  if (s < 0) *reason = "no direction sigma in the light log: a near model from the positions";
  return o.fit.model == BuildLightModel::kDirectional ? BuildLightModel::kSpot : o.fit.model;
}

// The frame's light for the build.
BuildFrameLight FrameLight(const LightLogEntry& e) {
  BuildFrameLight l;
  l.dir_in_cam = e.dir_in_cam;
  if (e.position_in_cam) l.position_in_cam = *e.position_in_cam;
  l.aim_in_cam = e.aim_in_cam;
  return l;
}

// The rig's matte white sphere, or -1.
int MatteSphere(const Rig& rig) {
  for (size_t i = 0; i < rig.spheres.size(); ++i)
    if (rig.spheres[i].kind == SphereKind::kMatteWhite) return static_cast<int>(i);
  return -1;
}

// The matte sphere's reading of each light's power (matte_intensity over the cone factor towards
// the sphere; 0 where not measured), and their median.
std::vector<double> MattePowers(const Rig& rig, const NearLightShAccumulator& acc,
                                const std::vector<const LightLogEntry*>& used, double* median) {
  constexpr double kMinCone = 0.05;  // a sphere at the cone's edge reads too little to trust
  std::vector<double> power(used.size(), 0.0), valid;
  const int matte = MatteSphere(rig);
  for (size_t i = 0; i < used.size() && matte >= 0; ++i) {
    const double cone = acc.ConeFactor(static_cast<int>(i), rig.spheres[matte].center_in_cam);
    if (used[i]->matte_intensity > 0 && cone >= kMinCone)
      valid.push_back(power[i] = used[i]->matte_intensity / cone);
  }
  *median = 0;
  if (!valid.empty()) {
    std::nth_element(valid.begin(), valid.begin() + valid.size() / 2, valid.end());
    *median = valid[valid.size() / 2];
  }
  return power;
}

}  // namespace

bool ChainBuildOptions::Check(std::string* why) const {
  if (!(quality >= 1 && quality <= 100)) return *why = "--quality must be 1..100", false;
  if (!(max_power_disagreement > 0)) return *why = "max_power_disagreement must be > 0", false;
  if (!(max_position_std_rel > 0)) return *why = "max_position_std_rel must be > 0", false;
  return fit.Check(why);
}

Status BuildChainDataset(const Rig& rig, const LightLog& log, const FrameLoader& load,
                         const std::vector<Frame>& ambient, const ChainBuildOptions& o,
                         ChainBuildResult* r) {
  const auto t0 = std::chrono::steady_clock::now();
  *r = ChainBuildResult{};
  std::string why;
  if (!o.Check(&why)) return Status::InvalidInput(why);
  if (!rig.table)
    return Status::InvalidInput(
        "the rig has no table plane, which the build's light frame and per-pixel light need; "
        "calibrate spheres with 3+ spheres resting on the table, or a board lying on it");
  NearLightShOptions fit = o.fit;
  fit.model = ChooseModel(rig, log, o, &r->model_reason);
  // The order rule's rate term: the codec's quantiser at this quality (peak 1, as coded below).
  fit.band_floor = o.rate_weight * QuantiserBandFloor(QualityStep(o.quality, 1.0));
  if (o.cone_from_log && log.spot_cone_deg)
    fit.cone_inner_deg = log.spot_cone_deg->x(), fit.cone_outer_deg = log.spot_cone_deg->y();
  // Never lit above the noise: 3 sigma of the dark frames' temporal noise when the rig has them.
  for (double sd : rig.response.black_level_std)
    fit.min_mean_signal = std::max(fit.min_mean_signal, 3 * sd);
  const bool near = fit.model != BuildLightModel::kDirectional;
  std::vector<const LightLogEntry*> used;
  const Eigen::Vector3d scene = SpheresCentroid(rig);
  for (const LightLogEntry& e : log.frames) {
    if (!e.accepted) continue;
    if (near && !PositionTrusted(e, scene, o.max_position_std_rel)) {
      if (!e.position_in_cam) {
        ++r->frames_left_out;
        continue;
      }
      ++r->frames_uncertain;
      r->left_out.push_back(
          e.frame + " (its position σ is " +
          std::to_string(static_cast<int>(
              std::lround(100 * 1e-3 * e.position_std_mm / (*e.position_in_cam - scene).norm()))) +
          "% of its distance)");
      continue;
    }
    used.push_back(&e);
  }
  if (used.empty())
    return Status::InvalidInput("the light log has no accepted frame" +
                                std::string(near ? " with a trusted light position" : "") +
                                "; track the frames first (pif track)");
  std::vector<BuildFrameLight> lights;
  for (const LightLogEntry* e : used) lights.push_back(FrameLight(*e));
  Frame frame;
  if (Status s = load(*used[0], &frame); !s.ok()) return s;
  if (Status s = CheckImageSize(rig, frame.width, frame.height); !s.ok())
    return Status(s.code(), used[0]->frame + ": " + s.message());
  FrameLinearizer linearizer;
  if (Status s = FrameLinearizer::Make(rig.response, frame.bit_depth, frame.channels, &linearizer);
      !s.ok())
    return s;
  const double reference_exposure_s =
      used[0]->exposure_s > 0 ? used[0]->exposure_s : frame.exposure_s;
  PlanarImage ambient_mean;
  if (!ambient.empty()) {
    if (Status s = MeanLinearFrame(ambient, linearizer, &ambient_mean, reference_exposure_s);
        !s.ok())
      return Status(s.code(), "ambient frames: " + s.message());
    if (ambient_mean.width() != frame.width || ambient_mean.height() != frame.height)
      return Status::InvalidInput("the ambient frames differ in size from the capture's frames");
  }
  try {
    NearLightShAccumulator acc(rig.camera, rig.table->plane, rig.table->cam_from_table, rig.spheres,
                               frame.channels, lights, fit);
    LinearFrame lin;
    std::vector<bool> skip(used.size(), false);
    if (near) {
      double median = 0;
      const std::vector<double> power = MattePowers(rig, acc, used, &median);
      for (size_t i = 0; i < used.size() && median > 0; ++i) {
        if (!(power[i] > 0)) continue;
        const double p = power[i] / median;
        if (std::abs(std::log(p)) > std::log(1 + o.max_power_disagreement)) {
          skip[i] = true;
          acc.LeaveOut(static_cast<int>(i));
          r->left_out.push_back(used[i]->frame + " (its light position reads " +
                                std::to_string(static_cast<int>(std::lround(100 * (p - 1)))) +
                                "% off in power on the matte sphere)");
          continue;
        }
        if (o.matte_power) acc.SetRelativePower(static_cast<int>(i), p);
        r->matte_power_min = r->matte_power_frames ? std::min(r->matte_power_min, p) : p;
        r->matte_power_max = r->matte_power_frames ? std::max(r->matte_power_max, p) : p;
        ++r->matte_power_frames;
      }
    }
    std::vector<size_t> order;
    for (size_t i = 0; i < used.size(); ++i)
      if (!skip[i]) order.push_back(i);
    if (order.empty())
      return Status::InvalidInput("every frame's light position was refuted by the matte sphere");
    if (order[0] != 0)
      if (Status s = load(*used[order[0]], &frame); !s.ok()) return s;
    // The next frame is read (decoded) on its own thread while this one is accumulated.
    Frame next;
    std::future<Status> pending;
    for (size_t k = 0; k < order.size(); ++k) {
      const size_t i = order[k];
      if (k > 0) {
        if (Status s = pending.get(); !s.ok()) return s;
        std::swap(frame, next);
      }
      if (k + 1 < order.size())
        pending =
            std::async(std::launch::async, [&, j = order[k + 1]] { return load(*used[j], &next); });
      if (used[i]->exposure_s > 0) frame.exposure_s = used[i]->exposure_s;
      if ((frame.exposure_s > 0) != (reference_exposure_s > 0))
        return Status::InvalidInput(used[i]->frame +
                                    ": its exposure is known and the first frame's is not (or "
                                    "the reverse); give every frame's exposure or none");
      if (frame.width != rig.camera.width_px || frame.height != rig.camera.height_px)
        return Status::InvalidInput(used[i]->frame + " is " + std::to_string(frame.width) + "x" +
                                    std::to_string(frame.height) + ", the rig's camera " +
                                    std::to_string(rig.camera.width_px) + "x" +
                                    std::to_string(rig.camera.height_px));
      if (Status s = linearizer.Apply(frame, reference_exposure_s, &lin); !s.ok())
        return Status(s.code(), used[i]->frame + ": " + s.message());
      const auto ta = std::chrono::steady_clock::now();
      acc.Add(static_cast<int>(i), lin, ambient.empty() ? nullptr : &ambient_mean);
      r->accumulate_s += Seconds(ta);
    }
    r->read_s = Seconds(t0) - r->accumulate_s;  // what reading added to the accumulation
    auto ts = std::chrono::steady_clock::now();
    r->maps = acc.Solve(&r->mask, &r->fit);
    r->solve_s = Seconds(ts);
    ts = std::chrono::steady_clock::now();
    r->model = fit.model;
    r->frames_used = static_cast<int>(order.size());
    r->radiometry = RadiometryLine(rig.response);
    CodecOptions codec;
    codec.quality = o.quality;
    codec.threads = fit.threads;
    codec.peak = 1.0;
    codec.block_lmax = r->fit.block_lmax;  // empty unless fit.adaptive_order
    const Eigen::MatrixXd test_basis = ShBasisMatrix(r->maps.lmax, acc.reference_dirs()) *
                                       ShFromBasis(r->maps.basis, r->maps.lmax);
    PifHeader header;
    header.light_frame = PifLightFrame::kTable;
    header.colour_space =
        frame.channels == 1 ? PifColourSpace::kLinearGrey : PifColourSpace::kLinearRec709;
    header.units = PifUnits::kRelative;
    r->dataset = MakePifDataset(r->maps, header, codec, &test_basis, &r->mask, &r->codec);
    r->encode_s = Seconds(ts);
  } catch (const std::invalid_argument& e) {  // the accumulator's checks of the frames and rig
    return Status::InvalidInput(e.what());
  }
  nlohmann::ordered_json meta;
  meta["source"] = "chain";
  meta["light_model"] = BuildLightModelName(fit.model);
  meta["light_model_reason"] = r->model_reason;
  if (fit.model == BuildLightModel::kSpot)
    meta["spot_cone_deg"] = {fit.cone_inner_deg, fit.cone_outer_deg};
  meta["tile_px"] = fit.tile_px;
  meta["order"] = r->fit.block_lmax.empty() ? "fixed" : "auto";
  if (!r->fit.block_lmax.empty()) {
    meta["mean_coeffs"] = MeanCoeffs(r->fit.block_lmax);
    meta["order_rule"] = {{"gcv_tolerance", fit.gcv_tolerance}, {"band_floor", fit.band_floor}};
  }
  meta["resampling"] = ShResamplingName(fit.resampling);
  if (fit.resampling == ShResampling::kGrid) {
    meta["grid_cell_deg"] = fit.grid_cell_deg;
    meta["grid_kernel_deg"] = fit.grid_kernel_deg;
    meta["grid_empty_fraction"] = r->fit.grid_empty_fraction;
  }
  meta["radiometry"] = r->radiometry;
  meta["ambient_frames"] = static_cast<int>(ambient.size());
  meta["unit"] = near ? "linear code at the reference exposure, as if lit from "
                        "reference_distance_m with the frames' light, per unit cosine"
                      : "linear code at the reference exposure";
  meta["reference_distance_m"] = r->fit.reference_distance_m;
  meta["frames_used"] = r->frames_used;
  meta["frames_left_out"] = r->frames_left_out;
  meta["frames_power_outliers"] = static_cast<int>(r->left_out.size()) - r->frames_uncertain;
  meta["frames_position_uncertain"] = r->frames_uncertain;
  meta["matte_power_frames"] = r->matte_power_frames;
  if (r->matte_power_frames) meta["matte_power_range"] = {r->matte_power_min, r->matte_power_max};
  meta["pixels_masked"] = r->fit.pixels_masked;
  meta["lmax"] = fit.lmax;
  meta["lambda"] = r->fit.lambda;
  std::vector<double> sigmas;
  for (const LightLogEntry* e : used)
    if (e->dir_std_deg >= 0) sigmas.push_back(e->dir_std_deg);
  if (!sigmas.empty()) {
    std::sort(sigmas.begin(), sigmas.end());
    meta["tracker_dir_std_deg_median"] = sigmas[sigmas.size() / 2];
  }
  // What later steps need: the rig places each pixel in 3-D for local lights (relight, export),
  // and the light directions used (table frame) are the dataset's coverage record (pif view).
  meta["rig"] = RigMetadata(rig);
  nlohmann::ordered_json dirs = nlohmann::ordered_json::array();
  const Eigen::Matrix3d table_from_cam = rig.table->cam_from_table.linear().transpose();
  for (const LightLogEntry* e : used) {
    const Eigen::Vector3d d = (table_from_cam * e->dir_in_cam).normalized();
    dirs.push_back({std::round(d.x() * 1e4) / 1e4, std::round(d.y() * 1e4) / 1e4,
                    std::round(d.z() * 1e4) / 1e4});
  }
  meta["light_dirs"] = dirs;
  r->dataset.metadata_json = meta.dump();
  r->seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return Status::Ok();
}

}  // namespace pif
