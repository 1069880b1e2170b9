#include "capture/near_light_sh.h"

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "pif/sh.h"
#include "pif/sh_fit.h"
#include "pif/util/parallel_for.h"
#include "pif/util/status.h"

namespace pif {
namespace {

constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();

// Adds w b b^T to a packed upper triangle.
template <typename T>
void AddOuter(const double* b, double w, int k, T* packed) {
  for (int i = 0, at = 0; i < k; ++i) {
    const double wb = w * b[i];
    for (int j = i; j < k; ++j) packed[at++] += static_cast<T>(wb * b[j]);
  }
}

// The full symmetric matrix of a packed upper triangle.
template <typename T>
Eigen::MatrixXd Unpack(const T* packed, int k) {
  Eigen::MatrixXd m(k, k);
  for (int i = 0, at = 0; i < k; ++i)
    for (int j = i; j < k; ++j) m(i, j) = m(j, i) = packed[at++];
  return m;
}

}  // namespace

Eigen::Vector3f RigSurfacePoint(const Camera& camera, const Plane& table,
                                const std::vector<RigSphere>& spheres, double x, double y) {
  const ViewRay r = PixelToRay(camera, {x, y});
  double best = std::numeric_limits<double>::infinity();
  for (const RigSphere& s : spheres) {
    const Eigen::Vector3d oc = r.origin_in_cam - s.center_in_cam;
    const double b = oc.dot(r.dir_in_cam), c = oc.squaredNorm() - s.radius * s.radius;
    const double disc = b * b - c;
    if (disc < 0) continue;
    const double t = -b - std::sqrt(disc);
    if (t > 0) best = std::min(best, t);
  }
  const double nd = table.normal_in_cam.dot(r.dir_in_cam);
  if (std::abs(nd) > 1e-12) {
    const double t = (-table.distance - table.normal_in_cam.dot(r.origin_in_cam)) / nd;
    if (t > 0) best = std::min(best, t);
  }
  if (!std::isfinite(best)) return Eigen::Vector3f::Constant(kNaN);
  return (r.origin_in_cam + best * r.dir_in_cam).cast<float>();
}

namespace {

// The spot's cone as SpotCone::Factor has it (smoothstep between the cosines of the outer and the
// inner angle), its cosines computed once per frame.
class Cone {
 public:
  Cone(const BuildFrameLight& l, const Eigen::Vector3d& centre, const NearLightShOptions& o)
      : axis_(l.aim_in_cam ? l.aim_in_cam->normalized()
                           : Eigen::Vector3d(centre - l.position_in_cam).normalized()),
        cos_inner_(std::cos(o.cone_inner_deg * M_PI / 180)),
        cos_outer_(std::cos(o.cone_outer_deg * M_PI / 180)) {}
  // The factor towards `from_light_unit` (unit, from the light).
  double operator()(const Eigen::Vector3d& from_light_unit) const {
    const double x =
        std::clamp((from_light_unit.dot(axis_) - cos_outer_) / (cos_inner_ - cos_outer_), 0.0, 1.0);
    return x * x * (3 - 2 * x);
  }

 private:
  Eigen::Vector3d axis_;
  double cos_inner_, cos_outer_;
};

}  // namespace

double NearLightShAccumulator::ConeFactor(int light, const Eigen::Vector3d& point) const {
  if (options_.model != BuildLightModel::kSpot) return 1;
  const BuildFrameLight& l = lights_.at(light);
  return Cone(l, centre_point_, options_)((point - l.position_in_cam).normalized());
}

const char* BuildLightModelName(BuildLightModel m) {
  switch (m) {
    case BuildLightModel::kDirectional:
      return "directional";
    case BuildLightModel::kPoint:
      return "point";
    case BuildLightModel::kSpot:
      return "spot";
  }
  return "?";
}

const char* ShResamplingName(ShResampling r) {
  return r == ShResampling::kGrid ? "grid" : "direct";
}

bool ParseShResampling(const std::string& name, ShResampling* r) {
  if (name == "direct") return *r = ShResampling::kDirect, true;
  if (name == "grid") return *r = ShResampling::kGrid, true;
  return false;
}

bool NearLightShOptions::Check(std::string* why) const {
  if (lmax < 0 || lmax > 15) return *why = "lmax must be 0..15 (the .pif limit)", false;
  if (!(lambda >= 0)) return *why = "lambda must be >= 0", false;
  if (!(cone_inner_deg >= 0 && cone_inner_deg < cone_outer_deg && cone_outer_deg <= 180))
    return *why = "cone angles must satisfy 0 <= inner < outer <= 180 degrees", false;
  if (tile_px < 1 || tile_px > 64) return *why = "tile_px must be 1..64", false;
  if (!(min_cone_factor >= 0 && min_cone_factor < 1))
    return *why = "min_cone_factor must be in [0, 1)", false;
  if (min_samples < 0) return *why = "min_samples must be >= 0", false;
  if (!(fallback_lambda >= 0)) return *why = "fallback_lambda must be >= 0", false;
  if (!(min_mean_signal >= 0)) return *why = "min_mean_signal must be >= 0", false;
  if (threads < 1) return *why = "threads must be >= 1", false;
  if (!(grid_cell_deg >= 1 && grid_cell_deg <= 30 && grid_kernel_deg > 0 && grid_kernel_deg <= 30))
    return *why = "the grid's cells must be 1..30 deg and its kernel 0..30 deg", false;
  if (!(gcv_tolerance >= 0) || !(band_floor >= 0))
    return *why = "the order rule's tolerance and rate term must be >= 0", false;
  return true;
}

NearLightShAccumulator::NearLightShAccumulator(const Camera& camera, const Plane& table,
                                               const Eigen::Isometry3d& cam_from_table,
                                               const std::vector<RigSphere>& spheres, int channels,
                                               const std::vector<BuildFrameLight>& lights,
                                               const NearLightShOptions& options)
    : camera_(camera), options_(options), lights_(lights) {
  std::string why;
  if (!options.Check(&why)) throw std::invalid_argument(why);
  if (lights.empty()) throw std::invalid_argument("no accepted frames to build from");
  if (channels < 1 || channels > 4) throw std::invalid_argument("1..4 channels");
  width_ = camera.width_px, height_ = camera.height_px, channels_ = channels;
  K_ = ShCount(options.lmax);
  table_from_cam_ = cam_from_table.linear().transpose();
  const Eigen::Vector3f c =
      RigSurfacePoint(camera, table, {}, 0.5 * (width_ - 1), 0.5 * (height_ - 1));
  if (!c.allFinite()) throw std::invalid_argument("the image centre does not see the table plane");
  centre_point_ = c.cast<double>();
  ref_d2_ = centre_point_.squaredNorm();
  for (const BuildFrameLight& l : lights) {
    const Eigen::Vector3d d = options.model == BuildLightModel::kDirectional
                                  ? l.dir_in_cam
                                  : l.position_in_cam - centre_point_;
    if (!(d.norm() > 0) || !d.allFinite())
      throw std::invalid_argument("a light at the scene's centre or not finite");
    ref_dirs_.push_back((table_from_cam_ * d).normalized());
  }
  left_out_.assign(lights.size(), false);
  const Eigen::MatrixXd t = ShFromBasis(ShBasisKind::kHemisphereSh, options.lmax);
  basis_from_sh_ = t.transpose();
  Eigen::VectorXd band(K_);
  for (int k = 0; k < K_; ++k) band[k] = ShBand(k) * (ShBand(k) + 1.0);
  penalty_ = t.transpose() * band.asDiagonal() * t;
  // Surface points per pixel and per tile.
  const int s = options.tile_px;
  tiles_x_ = (width_ + s - 1) / s, tiles_y_ = (height_ + s - 1) / s;
  points_.resize(static_cast<size_t>(width_) * height_);
  ParallelFor(height_, options.threads, [&](int y) {
    for (int x = 0; x < width_; ++x)
      points_[static_cast<size_t>(y) * width_ + x] = RigSurfacePoint(camera, table, spheres, x, y);
  });
  tile_points_.assign(static_cast<size_t>(tiles_x_) * tiles_y_,
                      Eigen::Vector3d::Constant(std::nan("")));
  for (int ty = 0; ty < tiles_y_; ++ty)
    for (int tx = 0; tx < tiles_x_; ++tx) {
      Eigen::Vector3d sum = Eigen::Vector3d::Zero();
      int n = 0;
      for (int y = ty * s; y < std::min(height_, ty * s + s); ++y)
        for (int x = tx * s; x < std::min(width_, tx * s + s); ++x) {
          const Eigen::Vector3f& p = points_[static_cast<size_t>(y) * width_ + x];
          if (p.allFinite()) sum += p.cast<double>(), ++n;
        }
      if (n > 0) tile_points_[static_cast<size_t>(ty) * tiles_x_ + tx] = sum / n;
    }
  const int packed = K_ * (K_ + 1) / 2;
  normal_.assign(tile_points_.size() * packed, 0.0);
  rhs_.assign(points_.size() * K_ * channels_, 0.0f);
  kept_.assign(points_.size(), 0);
  signal_.assign(points_.size(), 0.0f);
  if (options_.adaptive_order && options_.resampling == ShResampling::kDirect)
    energy_.assign(points_.size() * channels_, 0.0);
  clip_index_.assign(points_.size(), -1);
  clip_blocks_.resize(tiles_y_);
  report_.reference_distance_m = std::sqrt(ref_d2_);
}

void NearLightShAccumulator::LeaveOut(int light) {
  if (prepared_) throw std::logic_error("LeaveOut after the first Add");
  left_out_.at(light) = true;
}

void NearLightShAccumulator::Prepare() {
  prepared_ = true;
  // The fitter of the kept reference directions gives the density weights and the conditioning
  // λ; a light left out weighs nothing (and fills no grid cell).
  std::vector<Eigen::Vector3d> kept;
  for (size_t i = 0; i < ref_dirs_.size(); ++i)
    if (!left_out_[i]) kept.push_back(ref_dirs_[i]);
  if (kept.empty()) throw std::invalid_argument("every frame was left out");
  ShFitOptions fit;
  fit.lmax = options_.lmax;
  fit.basis = ShFitBasis::kHemisphereSh;
  fit.lambda = options_.lambda;
  fit.allow_rank_deficient = options_.lambda > 0;
  const ShFitter fitter(kept, fit);
  lambda_ = fitter.summary().lambda;
  coverage_sr_ = fitter.summary().coverage_sr;
  weights_.assign(ref_dirs_.size(), 0.0);
  for (size_t i = 0, k = 0; i < ref_dirs_.size(); ++i)
    if (!left_out_[i]) weights_[i] = fitter.weights()[k++];
  report_.lambda = lambda_;
  report_.coverage_sr = coverage_sr_;
  if (options_.resampling == ShResampling::kGrid) MakeGrid();
}

bool NearLightShAccumulator::TileSample(const BuildFrameLight& l, const Eigen::Vector3d& pt,
                                        Eigen::Vector3d* dir, double* cone) const {
  const bool near = options_.model != BuildLightModel::kDirectional;
  const Eigen::Vector3d to_light = near ? Eigen::Vector3d(l.position_in_cam - pt) : l.dir_in_cam;
  *dir = (table_from_cam_ * to_light).normalized();
  *cone = 1;
  if (options_.model != BuildLightModel::kSpot) return true;
  *cone = Cone(l, centre_point_, options_)(-to_light.normalized());
  return *cone > 0 && *cone >= options_.min_cone_factor;
}

void NearLightShAccumulator::MakeGrid() {
  // Rings of equal height on the hemisphere (table frame, z up), cells of equal azimuth in each.
  const int rings = std::max(1, static_cast<int>(std::lround(90 / options_.grid_cell_deg)));
  for (int i = 0; i < rings; ++i) {
    const double lo = M_PI / 2 * i / rings, hi = M_PI / 2 * (i + 1) / rings, el = 0.5 * (lo + hi);
    const int n =
        std::max(1, static_cast<int>(std::lround(360 * std::cos(el) / options_.grid_cell_deg)));
    for (int j = 0; j < n; ++j) {
      const double az = 2 * M_PI * (j + 0.5) / n;
      cell_dirs_.emplace_back(std::cos(el) * std::cos(az), std::cos(el) * std::sin(az),
                              std::sin(el));
      cell_sr_.push_back((std::sin(hi) - std::sin(lo)) * 2 * M_PI / n);
    }
  }
  const int C = static_cast<int>(cell_dirs_.size());
  cell_basis_.resize(K_, C);
  std::vector<double> y_sh(K_);
  for (int c = 0; c < C; ++c) {
    EvalSh(options_.lmax, cell_dirs_[c], y_sh.data());
    cell_basis_.col(c) = basis_from_sh_ * Eigen::Map<const Eigen::VectorXd>(y_sh.data(), K_);
  }
  // Each tile's kernel sums over every light; cells under 1.5σ's kernel value stay empty.
  const double sigma = options_.grid_kernel_deg * M_PI / 180, cos_cut = std::cos(3 * sigma);
  const double min_weight = std::exp(-0.5 * 1.5 * 1.5);
  cell_weight_.assign(tile_points_.size() * C, 0.0f);
  const int packed = K_ * (K_ + 1) / 2;
  std::vector<int64_t> empty(tiles_y_, 0);
  ParallelFor(tiles_y_, options_.threads, [&](int ty) {
    for (int tx = 0; tx < tiles_x_; ++tx) {
      const size_t tile = static_cast<size_t>(ty) * tiles_x_ + tx;
      if (!tile_points_[tile].allFinite()) continue;
      float* w = &cell_weight_[tile * C];
      for (int j = 0; j < static_cast<int>(lights_.size()); ++j) {
        if (left_out_[j]) continue;
        Eigen::Vector3d d;
        double cone;
        if (!TileSample(lights_[j], tile_points_[tile], &d, &cone)) continue;
        for (int c = 0; c < C; ++c) {
          const double cos_a = d.dot(cell_dirs_[c]);
          if (cos_a < cos_cut) continue;
          const double a = std::acos(std::min(1.0, cos_a)) / sigma;
          w[c] += static_cast<float>(cone * std::exp(-0.5 * a * a));  // as the direct route
        }
      }
      for (int c = 0; c < C; ++c) {
        if (w[c] < min_weight) {
          w[c] = 0, ++empty[ty];
          continue;
        }
        AddOuter(cell_basis_.col(c).data(), cell_sr_[c], K_, &normal_[tile * packed]);
      }
    }
  });
  int64_t tiles = 0, cells_empty = 0;
  for (const Eigen::Vector3d& p : tile_points_) tiles += p.allFinite();
  for (int64_t e : empty) cells_empty += e;
  report_.grid_cells = C;
  report_.grid_empty_fraction = tiles > 0 ? static_cast<double>(cells_empty) / (tiles * C) : 0;
}

void NearLightShAccumulator::Add(int light, const LinearFrame& frame, const PlanarImage* ambient) {
  if (light < 0 || light >= static_cast<int>(lights_.size()) || left_out_[light])
    throw std::invalid_argument("light index out of range or left out");
  if (!prepared_) Prepare();
  if (frame.radiance.width() != width_ || frame.radiance.height() != height_ ||
      frame.radiance.planes() != channels_)
    throw std::invalid_argument("a frame of another size or channel count than the rig's");
  if (ambient && (ambient->width() != width_ || ambient->height() != height_ ||
                  ambient->planes() != channels_))
    throw std::invalid_argument("the ambient frame differs in size from the frames");
  std::vector<int64_t> kept(tiles_y_, 0), clipped(tiles_y_, 0);
  ParallelFor(tiles_y_, options_.threads,
              [&](int ty) { AddTileRow(ty, light, frame, ambient, &kept[ty], &clipped[ty]); });
  for (int ty = 0; ty < tiles_y_; ++ty)
    report_.samples_kept += kept[ty], report_.samples_clipped += clipped[ty];
  ++report_.frames_added;
}

void NearLightShAccumulator::AddTileRow(int ty, int light, const LinearFrame& frame,
                                        const PlanarImage* ambient, int64_t* kept,
                                        int64_t* clipped) {
  const BuildFrameLight& l = lights_[light];
  const int s = options_.tile_px, packed = K_ * (K_ + 1) / 2;
  const bool near = options_.model != BuildLightModel::kDirectional;
  const bool spot = options_.model == BuildLightModel::kSpot;
  const Cone cone(l, centre_point_, options_);
  const bool grid = options_.resampling == ShResampling::kGrid;
  const int C = static_cast<int>(cell_dirs_.size());
  const double sigma = options_.grid_kernel_deg * M_PI / 180, cos_cut = std::cos(3 * sigma);
  std::vector<double> y_sh(K_);
  Eigen::VectorXd b(K_);
  std::vector<float> bf(K_);
  const float* planes[4] = {nullptr, nullptr, nullptr, nullptr};
  const float* ambient_planes[4] = {nullptr, nullptr, nullptr, nullptr};
  for (int c = 0; c < channels_; ++c) {
    planes[c] = frame.radiance.plane(c);
    if (ambient) ambient_planes[c] = ambient->plane(c);
  }
  for (int tx = 0; tx < tiles_x_; ++tx) {
    const size_t tile = static_cast<size_t>(ty) * tiles_x_ + tx;
    const Eigen::Vector3d& pt = tile_points_[tile];
    if (!pt.allFinite()) continue;
    Eigen::Vector3d dir;
    double cone_factor;
    if (!TileSample(l, pt, &dir, &cone_factor)) continue;
    const double w = grid ? 1.0 : weights_[light] * cone_factor;
    if (!(w > 0)) continue;
    if (grid) {
      // The sample's share of each filled cell's average, through the cells' quadrature:
      // h = sum_c sr_c cone k(d_c, d) / W_c b(d_c), W_c = sum over the lights of cone k.
      b.setZero();
      const float* wc = &cell_weight_[tile * C];
      for (int c = 0; c < C; ++c) {
        const double cos_a = dir.dot(cell_dirs_[c]);
        if (wc[c] <= 0 || cos_a < cos_cut) continue;
        const double a = std::acos(std::min(1.0, cos_a)) / sigma;
        b += (cell_sr_[c] * cone_factor * std::exp(-0.5 * a * a) / wc[c]) * cell_basis_.col(c);
      }
      if (b.isZero()) continue;
    } else {
      EvalSh(options_.lmax, dir, y_sh.data());
      b = basis_from_sh_ * Eigen::Map<const Eigen::VectorXd>(y_sh.data(), K_);
      AddOuter(b.data(), w, K_, &normal_[tile * packed]);
    }
    for (int k = 0; k < K_; ++k) bf[k] = static_cast<float>(b[k]);
    for (int y = ty * s; y < std::min(height_, ty * s + s); ++y)
      for (int x = tx * s; x < std::min(width_, tx * s + s); ++x) {
        const size_t p = static_cast<size_t>(y) * width_ + x;
        const Eigen::Vector3f& pp = points_[p];
        if (!pp.allFinite()) continue;  // no surface: never fitted
        double factor = 1;  // irradiance over the light's, times ref_d2 (directional: 1)
        if (near) {
          const Eigen::Vector3d v = l.position_in_cam - pp.cast<double>();
          const double d2 = v.squaredNorm();
          factor = l.relative_power * ref_d2_ / d2;
          if (spot) factor *= cone(-v / std::sqrt(d2));
        }
        bool bad = frame.clipped[p] || !(factor > 1e-6);
        float v[4] = {0, 0, 0, 0};
        for (int c = 0; c < channels_ && !bad; ++c) {
          v[c] = planes[c][p] - (ambient ? ambient_planes[c][p] : 0.0f);
          bad = !std::isfinite(v[c]);
        }
        if (!bad) {
          float* r = &rhs_[p * K_ * channels_];
          const float scale = static_cast<float>(w / factor);
          for (int c = 0; c < channels_; ++c) {
            const float wy = scale * v[c];
            float* rc = r + c * K_;
            for (int k = 0; k < K_; ++k) rc[k] += wy * bf[k];
          }
          ++kept_[p], ++*kept;
          signal_[p] += (v[0] + v[1] + v[2] + v[3]) / channels_;
          if (!energy_.empty())  // sum of w y^2, y = v / factor: the residual of every order
            for (int c = 0; c < channels_; ++c)
              energy_[p * channels_ + c] += double(scale) * v[c] * v[c] / factor;
          continue;
        }
        ++*clipped;
        // The grid's cells are shared by the tile: a clipped sample is only left out of the sum
        // (the direct route's exact correction has no counterpart there).
        if (grid) continue;
        // Left out: keep the outer product, to subtract from the tile's normal matrix.
        if (clip_index_[p] < 0) {
          clip_index_[p] = static_cast<int32_t>(clip_blocks_[ty].size());
          clip_blocks_[ty].resize(clip_blocks_[ty].size() + packed, 0.0f);
        }
        AddOuter(b.data(), w, K_, &clip_blocks_[ty][clip_index_[p]]);
      }
  }
}

NearLightShReport NearLightShAccumulator::FinishReport(const std::vector<int64_t>& masked,
                                                       const std::vector<int64_t>& own,
                                                       const std::vector<int64_t>& dark,
                                                       const std::vector<int64_t>& fallback) const {
  NearLightShReport report = report_;
  for (size_t i = 0; i < masked.size(); ++i)
    report.pixels_masked += masked[i], report.pixels_with_clipped += own[i],
        report.pixels_dark += dark[i], report.pixels_fallback += fallback[i];
  double bytes = normal_.size() * sizeof(double) + rhs_.size() * sizeof(float) +
                 energy_.size() * sizeof(double) + cell_weight_.size() * sizeof(float) +
                 points_.size() * (sizeof(Eigen::Vector3f) + 2 * sizeof(int32_t));
  for (const auto& b : clip_blocks_) bytes += b.size() * sizeof(float);
  report.bytes = bytes;
  return report;
}

Eigen::MatrixXd NearLightShAccumulator::TileNormal(size_t tile) const {
  return Unpack(&normal_[tile * (K_ * (K_ + 1) / 2)], K_) + lambda_ * penalty_;
}

bool NearLightShAccumulator::OwnNormal(size_t p, int ty, const Eigen::MatrixXd& tile_normal,
                                       Eigen::MatrixXd* own) const {
  if (clip_index_[p] < 0 && kept_[p] >= K_) return false;
  *own = tile_normal;
  if (clip_index_[p] >= 0) *own -= Unpack(&clip_blocks_[ty][clip_index_[p]], K_);
  if (kept_[p] < K_) *own += options_.fallback_lambda * penalty_;
  return true;
}

int NearLightShAccumulator::MinSamples() const {
  return options_.min_samples > 0 ? options_.min_samples : ShCount(std::min(2, options_.lmax));
}

ShMaps NearLightShAccumulator::Solve(std::vector<uint8_t>* mask, NearLightShReport* report) const {
  if (options_.adaptive_order && options_.resampling == ShResampling::kDirect)
    return SolveOrdered(mask, report);
  ShMaps maps(width_, height_, channels_, options_.lmax);
  maps.basis = ShBasisKind::kHemisphereSh;
  mask->assign(points_.size(), 0);
  const int s = options_.tile_px;
  const int min_samples = MinSamples();
  std::vector<int64_t> masked(tiles_y_, 0), own(tiles_y_, 0), dark(tiles_y_, 0),
      fallback(tiles_y_, 0);
  ParallelFor(tiles_y_, options_.threads, [&](int ty) {
    Eigen::MatrixXd rhs(K_, channels_);
    for (int tx = 0; tx < tiles_x_; ++tx) {
      const size_t tile = static_cast<size_t>(ty) * tiles_x_ + tx;
      const Eigen::MatrixXd n = TileNormal(tile);
      const Eigen::LDLT<Eigen::MatrixXd> shared(n);
      for (int y = ty * s; y < std::min(height_, ty * s + s); ++y)
        for (int x = tx * s; x < std::min(width_, tx * s + s); ++x) {
          const size_t p = static_cast<size_t>(y) * width_ + x;
          if (kept_[p] < min_samples || !(signal_[p] >= options_.min_mean_signal * kept_[p])) {
            ++masked[ty];
            dark[ty] += kept_[p] >= min_samples;
            continue;
          }
          for (int c = 0; c < channels_; ++c)
            for (int k = 0; k < K_; ++k) rhs(k, c) = rhs_[(p * channels_ + c) * K_ + k];
          Eigen::MatrixXd u, own_n;
          if (!OwnNormal(p, ty, n, &own_n)) {
            u = shared.solve(rhs);
          } else {
            ++own[ty];
            fallback[ty] += kept_[p] < K_;
            u = Eigen::LDLT<Eigen::MatrixXd>(own_n).solve(rhs);
          }
          if (!u.allFinite()) {
            ++masked[ty];
            continue;
          }
          (*mask)[p] = 1;
          for (int c = 0; c < channels_; ++c)
            for (int k = 0; k < K_; ++k) maps.map(c, k)[p] = static_cast<float>(u(k, c));
        }
    }
  });
  *report = FinishReport(masked, own, dark, fallback);
  return maps;
}

}  // namespace pif
