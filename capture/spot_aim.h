#pragma once
// The spotlight's aim in every frame (and, optionally, its cone) from the table's brightness. A
// person aims the spot by hand, so its axis wanders by degrees from frame to frame; with a cone
// whose edge crosses the table, a wrong axis puts the pool of light in the wrong place and the
// build reads the difference as the scene's reflectance. Model, per frame f and table block b:
//   Y_fb = P_f rho_b max(0, n.u_fb) / r_fb^2 cone(aim_f . -u_fb),
// u the unit vector from the block's table point to the tracked light position, rho_b the block's
// (unknown) albedo, P_f the frame's power. Alternates rho (closed form over frames) with each
// frame's aim and power (a small Ceres problem, Cauchy loss: objects standing on the table, the
// hand's shadow and the table's sheen break the model locally), then, optionally, the cone's two
// angles over every frame. Works on thumbnails (block means) gathered while tracking, so the
// frames are read once; memory is frames x thumbnail blocks floats (about 25 KB a frame).
#include <Eigen/Core>
#include <string>
#include <vector>

#include "calibration/rig.h"
#include "capture/frame_radiometry.h"
#include "capture/light_log.h"
#include "pif/image.h"
#include "pif/util/status.h"

namespace pif {

// Options of the aim estimate.
struct SpotAimOptions {
  int thumb_max_px = 64;       // the thumbnail's longer side (blocks of ceil(size / this) px)
  double cone_inner_deg = 25;  // the cone model: full intensity within this angle of the axis
  double cone_outer_deg = 45;  // zero beyond
  bool fit_cone = true;        // refine the two angles over all frames
  int rounds = 3;              // alternations of albedo and aims
  double prior_deg = 15;       // σ of a weak prior on each aim around its start (where the
                               // cone's edge misses the table the aim is not observable)
  double loss_scale = 0.05;    // Cauchy scale, in the thumbnails' median lit value
  int threads = 2;
  bool Check(std::string* why) const;  // false with the violated rule in *why
};

// What the estimate found.
struct SpotAimReport {
  int frames = 0;  // frames whose aim was estimated
  int blocks = 0;  // thumbnail blocks on the table (spheres left out)
  double cone_inner_deg = 0, cone_outer_deg = 0;  // the cone used (fitted when fit_cone)
  double aim_change_median_deg = 0;               // median angle between the start and the estimate
  double residual_rel_median = 0;                 // median |model - data| / median lit value
  double seconds = 0;
};

// Gathers the thumbnails while frames are tracked, then estimates the aims.
class SpotAimEstimator {
 public:
  // Throws std::invalid_argument for bad options or a rig without the table plane. A view
  // whose centre misses the table gathers nothing; Estimate then says so.
  SpotAimEstimator(const Rig& rig, const SpotAimOptions& options);
  // Adds frame `log_index` (an index into the light log the estimate will fill) lit from
  // `light_in_cam` (metres): its linear values minus `ambient` (may be null), block means of the
  // channels' mean; a block with a clipped pixel is left out.
  void Add(int log_index, const Eigen::Vector3d& light_in_cam, const LinearFrame& frame,
           const PlanarImage* ambient);
  // Sets aim_in_cam of every added frame and log->spot_cone_deg. InvalidInput when no frame was
  // added or no block is lit.
  Status Estimate(LightLog* log, SpotAimReport* report);
  int frames() const { return static_cast<int>(lights_.size()); }

 private:
  struct Block {
    int x0, y0;             // top-left pixel
    Eigen::Vector3d point;  // table point of the block's centre ray, camera frame
  };
  SpotAimOptions options_;
  int block_px_ = 1;
  Eigen::Vector3d normal_;  // the table's normal, towards the camera
  Eigen::Vector3d centre_;  // the image centre's table point (the start of every aim)
  std::vector<Block> blocks_;
  std::vector<int> log_index_;
  std::vector<Eigen::Vector3d> lights_;
  std::vector<float> values_;  // frames x blocks, NaN: clipped
  std::string unusable_;       // why the rig's view gives no aims (empty: usable)
};

}  // namespace pif
