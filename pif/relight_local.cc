#include "pif/relight_local.h"

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>
#include <thread>

#include "pif/sh.h"
#include "pif/util/dispatch.h"

namespace pif {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kDegToRad = kPi / 180.0;
constexpr int kTilePx = 1024;  // pixels per tile: 25 basis planes of 4 KB stay in L2
constexpr double kProjectorVerticalCos = 0.99;  // axis this close to vertical: up_hint = +y

double SmoothStep01(double t) {
  t = std::clamp(t, 0.0, 1.0);
  return t * t * (3.0 - 2.0 * t);
}

// The recurrence constants of the SoA basis evaluation (see EvalTile).
struct ShRecurrence {
  int lmax = 0;
  std::vector<float> start;  // per m: sqrt(2)^(m>0) * Q_mm (the constant of band l = m)
  std::vector<float> a, b;   // per (l, m) at ShIndex(l, m): Q_lm = a z Q_l-1,m - b Q_l-2,m
};

ShRecurrence MakeRecurrence(int lmax) {
  ShRecurrence r;
  r.lmax = lmax;
  r.start.resize(lmax + 1);
  r.a.assign(ShCount(lmax), 0.0f);
  r.b.assign(ShCount(lmax), 0.0f);
  double q = 1.0 / std::sqrt(4.0 * kPi);
  for (int m = 0; m <= lmax; ++m) {
    if (m > 0) q *= -std::sqrt((2.0 * m + 1.0) / (2.0 * m));
    r.start[m] = static_cast<float>(m > 0 ? std::sqrt(2.0) * q : q);
    for (int l = m + 1; l <= lmax; ++l) {
      const double l2 = static_cast<double>(l) * l, m2 = static_cast<double>(m) * m;
      r.a[ShIndex(l, m)] = static_cast<float>(std::sqrt((4.0 * l2 - 1.0) / (l2 - m2)));
      const double lm1 = (l - 1.0) * (l - 1.0) - m2;
      r.b[ShIndex(l, m)] = static_cast<float>(
          lm1 <= 0.0 ? 0.0 : std::sqrt(lm1 * (2.0 * l + 1.0) / ((2.0 * l - 3.0) * (l2 - m2))));
    }
  }
  return r;
}

// Scratch of one tile.
struct Tile {
  explicit Tile(int k) : basis(static_cast<size_t>(k) * kTilePx) {}
  std::vector<float> basis;                  // basis[k * kTilePx + i] = Y_k(d_i)
  float x[kTilePx], y[kTilePx], z[kTilePx];  // unit directions to the light
  float f[3][kTilePx];                       // per channel: emission * (r0 / r)^2, 0 = dark
  float cm[kTilePx], sm[kTilePx], p1[kTilePx], p2[kTilePx];
};

// Y_k(d_i) for i < n into tile->basis: for each m, (C_m, S_m) = Re/Im (x + i y)^m and the
// normalised Legendre recurrence in z, every step a loop over the tile's pixels.
PIF_KERNEL_CLONES void EvalTile(const ShRecurrence& r, int n, Tile* t) {
  const float* __restrict x = t->x;
  const float* __restrict y = t->y;
  const float* __restrict z = t->z;
  float* __restrict cm = t->cm;
  float* __restrict sm = t->sm;
  float* __restrict p1 = t->p1;
  float* __restrict p2 = t->p2;
  float* __restrict basis = t->basis.data();
  for (int i = 0; i < n; ++i) cm[i] = 1.0f, sm[i] = 0.0f;
  for (int m = 0; m <= r.lmax; ++m) {
    if (m > 0) {
      for (int i = 0; i < n; ++i) {
        const float c = cm[i], s = sm[i];
        cm[i] = x[i] * c - y[i] * s;
        sm[i] = x[i] * s + y[i] * c;
      }
    }
    const float q0 = r.start[m];
    float* __restrict pos = basis + static_cast<size_t>(ShIndex(m, m)) * kTilePx;
    float* __restrict neg = basis + static_cast<size_t>(ShIndex(m, -m)) * kTilePx;
    for (int i = 0; i < n; ++i) {
      p1[i] = q0, p2[i] = 0.0f;
      pos[i] = q0 * cm[i];
      if (m > 0) neg[i] = q0 * sm[i];
    }
    for (int l = m + 1; l <= r.lmax; ++l) {
      const float a = r.a[ShIndex(l, m)], b = r.b[ShIndex(l, m)];
      pos = basis + static_cast<size_t>(ShIndex(l, m)) * kTilePx;
      neg = basis + static_cast<size_t>(ShIndex(l, -m)) * kTilePx;
      if (m == 0) {
        for (int i = 0; i < n; ++i) {
          const float v = a * z[i] * p1[i] - b * p2[i];
          p2[i] = p1[i], p1[i] = v, pos[i] = v;
        }
      } else {
        for (int i = 0; i < n; ++i) {
          const float v = a * z[i] * p1[i] - b * p2[i];
          p2[i] = p1[i], p1[i] = v, pos[i] = v * cm[i], neg[i] = v * sm[i];
        }
      }
    }
  }
}

// dst[i] += f[i] * Σ_k basis_k[i] m_k[i] over the tile, four planes per pass (as DotPlanes).
PIF_KERNEL_CLONES void ShadeChannel(const Tile& t, const float* const* planes, int k, size_t p0,
                                    int n, const float* __restrict f, float* __restrict dst) {
  float dot[kTilePx];
  const float* basis = t.basis.data();
  for (int i = 0; i < n; ++i) dot[i] = basis[i] * planes[0][p0 + i];
  int kk = 1;
  for (; kk + 4 <= k; kk += 4) {
    const float* __restrict y0 = basis + static_cast<size_t>(kk) * kTilePx;
    const float* __restrict y1 = y0 + kTilePx;
    const float* __restrict y2 = y1 + kTilePx;
    const float* __restrict y3 = y2 + kTilePx;
    const float* __restrict m0 = planes[kk] + p0;
    const float* __restrict m1 = planes[kk + 1] + p0;
    const float* __restrict m2 = planes[kk + 2] + p0;
    const float* __restrict m3 = planes[kk + 3] + p0;
    for (int i = 0; i < n; ++i)
      dot[i] += y0[i] * m0[i] + y1[i] * m1[i] + y2[i] * m2[i] + y3[i] * m3[i];
  }
  for (; kk < k; ++kk) {
    const float* __restrict y = basis + static_cast<size_t>(kk) * kTilePx;
    const float* __restrict m = planes[kk] + p0;
    for (int i = 0; i < n; ++i) dot[i] += y[i] * m[i];
  }
  for (int i = 0; i < n; ++i) dst[i] += f[i] * dot[i];
}

// Bilinear sample of a slide at continuous pixel coordinates; 0 outside.
Eigen::Vector3d SampleSlide(const PlanarImage& slide, double col, double row) {
  if (!(col >= -0.5 && row >= -0.5 && col <= slide.width() - 0.5 && row <= slide.height() - 0.5))
    return Eigen::Vector3d::Zero();
  const double cx = std::clamp(col, 0.0, slide.width() - 1.0);
  const double cy = std::clamp(row, 0.0, slide.height() - 1.0);
  const int x0 = static_cast<int>(cx), y0 = static_cast<int>(cy);
  const int x1 = std::min(x0 + 1, slide.width() - 1), y1 = std::min(y0 + 1, slide.height() - 1);
  const double fx = cx - x0, fy = cy - y0;
  Eigen::Vector3d v;
  for (int c = 0; c < 3; ++c) {
    v[c] = (1 - fy) * ((1 - fx) * slide.at(x0, y0, c) + fx * slide.at(x1, y0, c)) +
           fy * ((1 - fx) * slide.at(x0, y1, c) + fx * slide.at(x1, y1, c));
  }
  return v;
}

// A light's emission with its constants computed once (LocalEmission per pixel would redo them).
struct Emission {
  explicit Emission(const LocalLight& l) : light(l), axis(l.axis.normalized()) {
    cos_inner = std::cos(l.cone_inner_deg * kDegToRad);
    cos_outer = std::cos(l.cone_outer_deg * kDegToRad);
    const Eigen::Vector3d hint = std::fabs(axis.z()) > kProjectorVerticalCos
                                     ? Eigen::Vector3d::UnitY()
                                     : Eigen::Vector3d::UnitZ();
    right = axis.cross(hint).normalized();
    up = right.cross(axis);
    tan_x = std::tan(0.5 * l.fov_x_deg * kDegToRad);
    if (l.slide && l.slide->width() > 0) tan_y = tan_x * l.slide->height() / l.slide->width();
  }
  // Emission towards unit direction `v` from the light.
  Eigen::Vector3d operator()(const Eigen::Vector3d& v) const {
    if (light.kind == LocalLightKind::kPoint) return light.rgb;
    const double c = v.dot(axis);
    if (light.kind == LocalLightKind::kSpot)
      return light.rgb * SmoothStep01((c - cos_outer) / (cos_inner - cos_outer));
    if (c <= 0.0) return Eigen::Vector3d::Zero();
    const PlanarImage& s = *light.slide;
    const double u = v.dot(right) / c / tan_x, w = v.dot(up) / c / tan_y;
    return light.rgb.cwiseProduct(
        SampleSlide(s, 0.5 * (u + 1.0) * s.width() - 0.5, 0.5 * (1.0 - w) * s.height() - 0.5));
  }
  const LocalLight& light;
  Eigen::Vector3d axis, right, up;
  double cos_inner = 1, cos_outer = 0, tan_x = 1, tan_y = 1;
};

// Unit directions to a light at `pos` and (r0 / r)^2 (0 for an unknown point) into t->f[0].
PIF_KERNEL_CLONES void LightDirections(const Eigen::Vector3f& pos, float r02,
                                       const PixelPoints& pts, size_t begin, int n, Tile* t) {
  const float* __restrict px = pts.x_m.data() + begin;
  const float* __restrict py = pts.y_m.data() + begin;
  const float* __restrict pz = pts.z_m.data() + begin;
  const uint8_t* __restrict valid = pts.valid.data() + begin;
  float* __restrict x = t->x;
  float* __restrict y = t->y;
  float* __restrict z = t->z;
  float* __restrict f = t->f[0];
  const float lx = pos.x(), ly = pos.y(), lz = pos.z();
  for (int i = 0; i < n; ++i) {
    const float wx = lx - px[i], wy = ly - py[i], wz = lz - pz[i];
    const float r2 = wx * wx + wy * wy + wz * wz + 1e-30f;  // never 0: no branch, no NaN
    const float inv = 1.0f / std::sqrt(r2);
    const float ok = static_cast<float>(valid[i]);  // 0 or 1
    x[i] = wx * inv * ok, y[i] = wy * inv * ok, z[i] = wz * inv * ok + (1.0f - ok);
    f[i] = ok * r02 / r2;
  }
}

// Direction factors of one light for the tile's pixels [begin, begin + n): unit directions to
// the light, and per channel emission * (r0 / r)^2 (0 for an unknown point).
void LightTile(const LocalLight& light, const PixelPoints& pts, double r0, int channels,
               size_t begin, int n, Tile* t) {
  LightDirections(light.position_m.cast<float>(), static_cast<float>(r0 * r0), pts, begin, n, t);
  const Eigen::Vector3f rgb = light.rgb.cast<float>();
  if (light.kind == LocalLightKind::kProjector) {
    const Emission emit(light);
    for (int i = 0; i < n; ++i) {
      const float g = t->f[0][i];
      const Eigen::Vector3d e =
          g > 0.0f ? emit(-Eigen::Vector3d(t->x[i], t->y[i], t->z[i])) : Eigen::Vector3d::Zero();
      for (int c = 0; c < channels; ++c)
        t->f[c][i] = g * static_cast<float>(channels == 1 ? e.mean() : e[c]);
    }
    return;
  }
  if (light.kind == LocalLightKind::kSpot) {  // the cone, in float over the tile
    const Emission emit(light);
    const Eigen::Vector3f a = emit.axis.cast<float>();
    const float co = static_cast<float>(emit.cos_outer);
    const float inv_w = static_cast<float>(1.0 / (emit.cos_inner - emit.cos_outer));
    for (int i = 0; i < n; ++i) {
      const float c = -(t->x[i] * a.x() + t->y[i] * a.y() + t->z[i] * a.z());
      const float s = std::fmin(std::fmax((c - co) * inv_w, 0.0f), 1.0f);
      t->f[0][i] *= s * s * (3.0f - 2.0f * s);
    }
  }
  for (int c = channels - 1; c >= 0; --c) {
    const float k = channels == 1 ? rgb.mean() : rgb[c];
    for (int i = 0; i < n; ++i) t->f[c][i] = t->f[0][i] * k;
  }
}

template <typename Body>
void ParallelTiles(size_t n, int threads, const Body& body) {
  const size_t tiles = (n + kTilePx - 1) / kTilePx;
  threads = std::max(1, std::min<int>(threads, static_cast<int>(tiles)));
  std::vector<std::thread> pool;
  for (int th = 1; th < threads; ++th)
    pool.emplace_back(
        [&body, th, tiles, threads] { body(tiles * th / threads, tiles * (th + 1) / threads); });
  body(size_t{0}, tiles / threads);
  for (std::thread& th : pool) th.join();
}

void CheckLights(const std::vector<LocalLight>& lights) {
  std::string why;
  for (size_t i = 0; i < lights.size(); ++i)
    if (!lights[i].Check(&why))
      throw std::invalid_argument("local light " + std::to_string(i) + ": " + why);
}

void CheckPoints(const ShMaps& maps, const PixelPoints& points) {
  const size_t n = maps.coeffs.plane_size();
  if (points.width != maps.width() || points.height != maps.height() || points.x_m.size() != n ||
      points.y_m.size() != n || points.z_m.size() != n || points.valid.size() != n)
    throw std::invalid_argument("RelightLocal: pixel points are " + std::to_string(points.width) +
                                "x" + std::to_string(points.height) + ", the maps " +
                                std::to_string(maps.width()) + "x" + std::to_string(maps.height()));
}

}  // namespace

bool LocalLight::Check(std::string* why) const {
  auto fail = [why](const char* s) { return (why ? *why = s : std::string()), false; };
  if (!position_m.allFinite()) return fail("position must be finite");
  if (!rgb.allFinite() || rgb.minCoeff() < 0) return fail("colour must be finite and >= 0");
  if (kind == LocalLightKind::kPoint) return true;
  if (!axis.allFinite() || axis.norm() < 1e-9) return fail("axis must be a non-zero vector");
  if (kind == LocalLightKind::kSpot) {
    if (!(cone_inner_deg >= 0 && cone_inner_deg < cone_outer_deg && cone_outer_deg < 180))
      return fail("spot cone needs 0 <= inner < outer < 180 degrees");
    return true;
  }
  if (!(fov_x_deg > 0 && fov_x_deg < 170)) return fail("projector fov must be in (0, 170) deg");
  if (!slide || slide->planes() != 3 || slide->empty())
    return fail("projector needs a 3-plane slide");
  return true;
}

Eigen::Vector3d LocalEmission(const LocalLight& light, const Eigen::Vector3d& dir_from_light) {
  return Emission(light)(dir_from_light);
}

ShMaps ToShBasis(const ShMaps& maps, int threads) {
  if (maps.basis == ShBasisKind::kSh) return maps;
  const int k = maps.coeff_count();
  const Eigen::MatrixXf t_transposed = ShFromBasis(maps.basis, maps.lmax).transpose().cast<float>();
  ShMaps out(maps.width(), maps.height(), maps.channels, maps.lmax);
  out.basis = ShBasisKind::kSh;
  const size_t n = maps.coeffs.plane_size();
  using Planes = Eigen::Map<const Eigen::MatrixXf, 0, Eigen::OuterStride<>>;
  using OutPlanes = Eigen::Map<Eigen::MatrixXf, 0, Eigen::OuterStride<>>;
  // A channel's k planes are the columns of an n x k matrix (stride n): c_sh = u T^T per block.
  ParallelTiles(n, threads, [&](size_t tb, size_t te) {
    for (size_t tile = tb; tile < te; ++tile) {
      const size_t p0 = tile * kTilePx;
      const Eigen::Index rows = static_cast<Eigen::Index>(std::min<size_t>(kTilePx, n - p0));
      for (int c = 0; c < maps.channels; ++c) {
        const Planes u(maps.map(c, 0) + p0, rows, k, Eigen::OuterStride<>(n));
        OutPlanes(out.map(c, 0) + p0, rows, k, Eigen::OuterStride<>(n)).noalias() =
            u * t_transposed;
      }
    }
  });
  return out;
}

void RelightLocal(const ShMaps& maps, const PixelPoints& points,
                  const std::vector<LocalLight>& lights, const LocalRelightOptions& options,
                  PlanarImage* out) {
  if (maps.basis != ShBasisKind::kSh)
    throw std::invalid_argument("RelightLocal: maps must be in the SH basis (ToShBasis)");
  if (maps.channels < 1 || maps.channels > 3)
    throw std::invalid_argument("RelightLocal: maps need 1..3 channels");
  if (options.threads < 1 || !(options.unit_distance_m > 0))
    throw std::invalid_argument("RelightLocal: threads >= 1 and unit distance > 0");
  CheckPoints(maps, points);
  CheckLights(lights);
  if (out->width() != maps.width() || out->height() != maps.height() ||
      out->planes() != maps.channels)
    *out = PlanarImage(maps.width(), maps.height(), maps.channels);
  const ShRecurrence rec = MakeRecurrence(maps.lmax);
  const int k = maps.coeff_count(), channels = maps.channels;
  const size_t n = maps.coeffs.plane_size();
  std::vector<std::vector<const float*>> planes(channels);
  for (int c = 0; c < channels; ++c)
    for (int kk = 0; kk < k; ++kk) planes[c].push_back(maps.map(c, kk));
  ParallelTiles(n, options.threads, [&](size_t tb, size_t te) {
    Tile t(k);
    for (size_t tile = tb; tile < te; ++tile) {
      const size_t p0 = tile * kTilePx;
      const int len = static_cast<int>(std::min<size_t>(kTilePx, n - p0));
      for (const LocalLight& light : lights) {
        LightTile(light, points, options.unit_distance_m, channels, p0, len, &t);
        EvalTile(rec, len, &t);
        for (int c = 0; c < channels; ++c)
          ShadeChannel(t, planes[c].data(), k, p0, len, t.f[c], out->plane(c) + p0);
      }
    }
  });
}

PlanarImage RelightLocalReference(const ShMaps& maps, const PixelPoints& points,
                                  const std::vector<LocalLight>& lights,
                                  const LocalRelightOptions& options) {
  CheckPoints(maps, points);
  CheckLights(lights);
  const int k = maps.coeff_count();
  const Eigen::MatrixXd t = ShFromBasis(maps.basis, maps.lmax);
  PlanarImage out(maps.width(), maps.height(), maps.channels);
  Eigen::VectorXd y_sh(k);
  for (size_t p = 0; p < maps.coeffs.plane_size(); ++p) {
    if (!points.valid[p]) continue;
    const Eigen::Vector3d x = points.Point(p);
    for (const LocalLight& light : lights) {
      const Eigen::Vector3d w = light.position_m - x;
      const double r = w.norm();
      if (r <= 0) continue;
      EvalShReference(maps.lmax, w / r, y_sh.data());
      const Eigen::VectorXd y_u = t.transpose() * y_sh;
      const Eigen::Vector3d e = LocalEmission(light, -w / r) *
                                (options.unit_distance_m * options.unit_distance_m / (r * r));
      for (int c = 0; c < maps.channels; ++c) {
        double v = 0;
        for (int kk = 0; kk < k; ++kk) v += y_u[kk] * maps.map(c, kk)[p];
        out.plane(c)[p] += static_cast<float>(v * (maps.channels == 1 ? e.mean() : e[c]));
      }
    }
  }
  return out;
}

void ClampNegative(PlanarImage* image) {
  for (float& v : image->data()) v = std::max(v, 0.0f);
}

Eigen::MatrixXf FoldEnvironment(const PlanarImage& equirect, int lmax, int channels,
                                ShBasisKind basis, ShWindow window) {
  if (equirect.empty() || equirect.planes() != 3)
    throw std::invalid_argument("FoldEnvironment: the map must be a non-empty RGB image");
  if (channels < 1) throw std::invalid_argument("FoldEnvironment: channels must be >= 1");
  const int k = ShCount(lmax), w = equirect.width(), h = equirect.height();
  Eigen::MatrixXd y = Eigen::MatrixXd::Zero(channels, k);
  Eigen::VectorXd basis_values(k);
  const double d_theta = kPi / h, d_phi = 2.0 * kPi / w;
  for (int row = 0; row < h; ++row) {
    const double theta = (row + 0.5) * d_theta;
    if (theta >= 0.5 * kPi) break;  // upper hemisphere only
    const double d_omega = std::sin(theta) * d_theta * d_phi;
    for (int col = 0; col < w; ++col) {
      const double phi = (col + 0.5) * d_phi;
      EvalSh(lmax, ShDirection(theta, phi), basis_values.data());
      for (int c = 0; c < channels; ++c) {
        const double l =
            channels == 1
                ? (equirect.at(col, row, 0) + equirect.at(col, row, 1) + equirect.at(col, row, 2)) /
                      3.0
                : equirect.at(col, row, std::min(c, 2));
        y.row(c) += (l * d_omega) * basis_values.transpose();
      }
    }
  }
  if (!y.allFinite()) throw std::invalid_argument("FoldEnvironment: the map has non-finite values");
  const std::vector<double> sigma = ShWindowFactors(window, lmax);
  for (int kk = 0; kk < k; ++kk) y.col(kk) *= sigma[ShBand(kk)];
  if (basis != ShBasisKind::kSh) y = y * ShFromBasis(basis, lmax);
  return y.cast<float>();
}

}  // namespace pif
