#pragma once
// The SH fit of a near-light capture, streamed over frames (the direct route of the chain's build):
// every pixel's sample in a frame is at its own light direction (from the pixel's 3-D point on the
// table plane or a rig sphere to the tracked light position), divided by the light's 1/r^2, the
// spot's cone and the frame's relative power, and fitted by regularised weighted least squares
//   min sum_j w_j (b(d_pj)^T u_p - y_pj)^2 + lambda u^T P u,   b = T^T y_sh (hemisphere basis).
// Pixels of a small tile (tile_px) share their tile centre's direction (on the demo rig a pixel
// is 0.8 mm of table: 8 px tiles span under 0.7 deg for a light 0.4 m away; the bench measures
// 4 and 8 px alike to 0.01 dB), so each tile holds one normal matrix in double and each pixel only
// its right-hand side; a pixel with clipped samples keeps the sum of their outer products to
// subtract. Memory depends on the image size, never on the frame count. Light frame: the table's (z
// up).
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "calibration/rig.h"
#include "capture/frame_radiometry.h"
#include "geometry/camera.h"
#include "pif/image.h"

namespace pif {

// How the build models each frame's light.
enum class BuildLightModel {
  kDirectional,  // one direction per frame for every pixel, no falloff (a far light, a dome)
  kPoint,        // a point light: per-pixel direction and 1/r^2
  kSpot,         // a point light with a cone: per-pixel direction, 1/r^2 and the cone factor
};
const char* BuildLightModelName(BuildLightModel m);

// How a pixel's irregular samples become SH coefficients.
enum class ShResampling {
  kDirect,  // regularised least squares of the samples (density-weighted) at their directions
  kGrid,    // the paper's route: a kernel average onto a spherical grid of cells (cells with no
            // sample near enough are left empty, not filled), then the grid's quadrature
};
const char* ShResamplingName(ShResampling r);
// "direct" / "grid"; false for another name.
bool ParseShResampling(const std::string& name, ShResampling* r);

// Options of the accumulation.
struct NearLightShOptions {
  int lmax = 4;          // highest SH band
  double lambda = 3e-4;  // Tikhonov weight on l(l+1) (weights sum to the covered sr)
  BuildLightModel model = BuildLightModel::kSpot;
  double cone_inner_deg = 25;     // kSpot: full intensity within this angle of the aim
  double cone_outer_deg = 45;     // kSpot: zero beyond
  int tile_px = 8;                // pixels of a tile share its centre's light direction
  double min_cone_factor = 0.05;  // kSpot: a tile lit less than this by the cone is not used
  // A pixel with fewer kept samples is masked out (0: the 9 coefficients of lmax 2); one with
  // fewer than the coefficient count is fitted with fallback_lambda added (as ShFitter does).
  int min_samples = 0;
  double fallback_lambda = 1e-4;
  // A pixel whose kept samples average less than this (linear, before 1/r^2 is divided out) never
  // rose above the noise (a ray past the table's edge): masked out, not amplified into a guess.
  double min_mean_signal = 1e-3;
  ShResampling resampling = ShResampling::kDirect;
  // kGrid: cells of about this size on the hemisphere (rings of equal height, equal-angle
  // cells), a Gaussian kernel of σ = grid_kernel_deg cut at 3σ; a cell is empty unless a sample
  // lies within 1.5σ. The SH fit of the cells weighs each by its solid angle (the quadrature) and
  // takes lambda's penalty, so it is the plain quadrature projection when every cell is filled.
  double grid_cell_deg = 10;
  double grid_kernel_deg = 8;
  // kDirect: the SH order per 8x8 block (pif/sh_order.h: cross-validated, plus a rate term), up to
  // lmax; the report holds the orders. The grid route keeps lmax everywhere.
  bool adaptive_order = false;
  double gcv_tolerance = 0.05;  // OrderChoiceOptions::gcv_tolerance
  double band_floor = 0.0;      // OrderChoiceOptions::band_floor (the codec's QuantiserBandFloor)
  int threads = 2;
  // False with the violated rule in *why.
  bool Check(std::string* why) const;
};

// The nearest surface point (camera frame) a pixel's view ray meets: a sphere of the rig, else the
// table plane; NaN when it meets neither. The build's surface, which relighting reuses.
Eigen::Vector3f RigSurfacePoint(const Camera& camera, const Plane& table,
                                const std::vector<RigSphere>& spheres, double x, double y);

// One frame's light for the build (camera frame).
struct BuildFrameLight {
  Eigen::Vector3d dir_in_cam = -Eigen::Vector3d::UnitZ();     // kDirectional: unit, to the light
  Eigen::Vector3d position_in_cam = Eigen::Vector3d::Zero();  // kPoint, kSpot: metres
  std::optional<Eigen::Vector3d> aim_in_cam;  // kSpot: unit axis; none: at the image centre's
                                              // table point (where a person aims)
  double relative_power = 1;                  // the light's power relative to the others'
};

// What the accumulation measured.
struct NearLightShReport {
  int frames_added = 0;
  int64_t samples_kept = 0;
  int64_t samples_clipped = 0;      // left out: a channel clipped
  int64_t pixels_masked = 0;        // too few kept samples or no signal: masked out
  int64_t pixels_dark = 0;          // of those, no signal above min_mean_signal
  int64_t pixels_fallback = 0;      // fewer samples than coefficients: fallback λ added
  int64_t pixels_with_clipped = 0;  // pixels that needed their own solve
  double lambda = 0;                // the λ used (the fitter's conditioning may raise it)
  double coverage_sr = 0;           // solid angle of the capture's directions
  double reference_distance_m = 0;  // samples read as lit from this distance (image centre)
  double bytes = 0;                 // memory of the accumulators
  int grid_cells = 0;               // kGrid: cells on the hemisphere
  double grid_empty_fraction = 0;   // kGrid: of the tiles' cells, the share left empty
  std::vector<uint8_t> block_lmax;  // adaptive_order: the SH order of each 8x8 block
};

// The streaming accumulator.
class NearLightShAccumulator {
 public:
  // `table` and `cam_from_table` give the surface and the light frame; `spheres` (may be empty)
  // give their own surface points. Throws std::invalid_argument for bad options, no lights,
  // or an image centre that does not see the table.
  NearLightShAccumulator(const Camera& camera, const Plane& table,
                         const Eigen::Isometry3d& cam_from_table,
                         const std::vector<RigSphere>& spheres, int channels,
                         const std::vector<BuildFrameLight>& lights,
                         const NearLightShOptions& options);
  // Light i as given (and as SetRelativePower left it).
  const BuildFrameLight& light(int i) const { return lights_.at(i); }
  // Sets a light's relative power (e.g. from the matte sphere) before its frame is added.
  void SetRelativePower(int light, double power) { lights_.at(light).relative_power = power; }
  // The spot's cone factor of light `light` towards a point (1 for the other models).
  double ConeFactor(int light, const Eigen::Vector3d& point_in_cam) const;
  // Leaves light `light` out of the fit (a frame whose light the matte sphere refutes): it gets
  // no density weight and fills no grid cell. Only before the first Add.
  void LeaveOut(int light);
  // Adds frame `light` (index into the lights): linear values, minus `ambient` when given.
  // Throws std::invalid_argument for a frame of another size or channel count.
  void Add(int light, const LinearFrame& frame, const PlanarImage* ambient);
  // The fitted maps (hemisphere-orthonormal basis, table light frame) and the mask (1 = fitted).
  ShMaps Solve(std::vector<uint8_t>* mask, NearLightShReport* report) const;
  // The reference direction of each light in the table frame (from the image centre's point).
  const std::vector<Eigen::Vector3d>& reference_dirs() const { return ref_dirs_; }

 private:
  void AddTileRow(int ty, int light, const LinearFrame& frame, const PlanarImage* ambient,
                  int64_t* kept, int64_t* clipped);
  // Solve with a per-block order (near_light_sh_orders.cc).
  ShMaps SolveOrdered(std::vector<uint8_t>* mask, NearLightShReport* report) const;
  // A tile's normal matrix with λ's penalty.
  Eigen::MatrixXd TileNormal(size_t tile) const;
  // Pixel p's own normal matrix (clipped samples left out, fallback λ for too few samples) in
  // *own; false when it shares the tile's.
  bool OwnNormal(size_t p, int ty, const Eigen::MatrixXd& tile_normal, Eigen::MatrixXd* own) const;
  // The report of a solve: the accumulation's, plus the per-row pixel counts summed and the
  // accumulators' memory.
  NearLightShReport FinishReport(const std::vector<int64_t>& masked,
                                 const std::vector<int64_t>& own, const std::vector<int64_t>& dark,
                                 const std::vector<int64_t>& fallback) const;
  // A pixel with fewer kept samples is masked out.
  int MinSamples() const;
  // At the first Add: the density weights of the lights kept, and the grid.
  void Prepare();
  // kGrid: the cells, each tile's kernel sums over every light, and its normal matrix.
  void MakeGrid();
  // A light's direction from tile point `pt` (table frame, unit) and its cone factor there;
  // false when the cone leaves the tile out.
  bool TileSample(const BuildFrameLight& l, const Eigen::Vector3d& pt, Eigen::Vector3d* dir,
                  double* cone) const;

  Camera camera_;
  NearLightShOptions options_;
  Eigen::Matrix3d table_from_cam_;
  std::vector<BuildFrameLight> lights_;
  std::vector<Eigen::Vector3d> ref_dirs_;  // table frame
  std::vector<double> weights_;            // per light (density, sr; 0: left out)
  std::vector<bool> left_out_;             // per light: LeaveOut
  bool prepared_ = false;                  // Prepare ran (at the first Add)
  Eigen::Vector3d centre_point_;           // the image centre's table point, camera frame
  double ref_d2_ = 1;
  int width_ = 0, height_ = 0, channels_ = 0, K_ = 0, tiles_x_ = 0, tiles_y_ = 0;
  Eigen::MatrixXd basis_from_sh_;  // T^T: b = T^T y_sh
  Eigen::MatrixXd penalty_;        // P = T^T diag(l(l+1)) T
  double lambda_ = 0, coverage_sr_ = 0;
  std::vector<Eigen::Vector3f> points_;          // per pixel, camera frame (NaN: no surface)
  std::vector<Eigen::Vector3d> tile_points_;     // per tile
  std::vector<double> normal_;                   // per tile, packed upper K(K+1)/2
  std::vector<float> rhs_;                       // per pixel, K * channels
  std::vector<int32_t> kept_;                    // per pixel
  std::vector<float> signal_;                    // per pixel: sum of kept samples (channel mean)
  std::vector<double> energy_;                   // adaptive_order: per pixel, channel: sum w y^2
  std::vector<int32_t> clip_index_;              // per pixel: offset into clip_blocks_[tile row]
  std::vector<std::vector<float>> clip_blocks_;  // per tile row: packed K(K+1)/2 blocks
  NearLightShReport report_;
  std::vector<Eigen::Vector3d> cell_dirs_;  // kGrid: table frame
  std::vector<double> cell_sr_;             // kGrid: solid angle per cell
  Eigen::MatrixXd cell_basis_;              // kGrid: K x cells, b(d_c)
  std::vector<float> cell_weight_;          // kGrid: per tile x cell, the kernel sum (0: empty)
};

}  // namespace pif
