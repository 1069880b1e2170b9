#include "apps/codec_bench_scene.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>

#include "pif/sh.h"
#include "pif/util/parallel_for.h"
#include "pif/util/random.h"

namespace pif {
namespace {

constexpr double kPi = 3.14159265358979323846;

// Per-pixel surface: normal, albedo, specular weight, and the pixel's position on the table.
struct Surface {
  Eigen::Vector3f normal;
  Eigen::Vector3f albedo;
  float specular;
};

// Height of the relief (px units) at (x, y): bumps and ripples.
double Relief(double x, double y) {
  double h = 6.0 * std::sin(x * 0.021) * std::cos(y * 0.037) + 3.0 * std::sin(x * 0.11 + y * 0.05);
  const double dx = x - 260, dy = y - 128;
  h += 40.0 * std::exp(-(dx * dx + dy * dy) / (2 * 45.0 * 45.0));  // a dome
  return h;
}

Surface SurfaceAt(int x, int y, const std::vector<Eigen::Vector3f>& palette) {
  constexpr double kE = 0.5;  // finite-difference step, px
  const double gx = (Relief(x + kE, y) - Relief(x - kE, y)) / (2 * kE);
  const double gy = (Relief(x, y + kE) - Relief(x, y - kE)) / (2 * kE);
  Surface s;
  s.normal = Eigen::Vector3f(-gx, -gy, 1.0f).normalized();
  // Albedo: tiles of a palette, a soft stripe pattern, and fine texture.
  const int tile = ((x / 64) * 7 + (y / 64) * 3) % static_cast<int>(palette.size());
  const float stripe = 0.75f + 0.25f * static_cast<float>(std::sin(x * 0.2) * std::sin(y * 0.13));
  s.albedo = palette[tile] * stripe;
  s.specular = (x > 780 || (x / 64 + y / 64) % 5 == 0) ? 0.6f : 0.0f;  // glossy regions
  return s;
}

// Whether the box (footprint [x0,x1]x[y0,y1] px, height h px) blocks the light from (x, y).
bool Shadowed(double x, double y, const Eigen::Vector3d& l) {
  constexpr double x0 = 600, x1 = 680, y0 = 90, y1 = 170, kHeight = 60;
  if (x >= x0 && x <= x1 && y >= y0 && y <= y1) return false;  // the box top is lit
  const double horiz = std::hypot(l.x(), l.y());
  if (horiz < 1e-9) return false;
  // Ray (x, y) + t (lx, ly)/horiz in the plane; height at distance t is t * l.z / horiz.
  double t_near = 0, t_far = 1e9;
  const double d[2] = {l.x() / horiz, l.y() / horiz}, o[2] = {x, y};
  const double lo[2] = {x0, y0}, hi[2] = {x1, y1};
  for (int a = 0; a < 2; ++a) {
    if (std::abs(d[a]) < 1e-12) {
      if (o[a] < lo[a] || o[a] > hi[a]) return false;
      continue;
    }
    double t0 = (lo[a] - o[a]) / d[a], t1 = (hi[a] - o[a]) / d[a];
    if (t0 > t1) std::swap(t0, t1);
    t_near = std::max(t_near, t0), t_far = std::min(t_far, t1);
  }
  return t_near <= t_far && t_near * l.z() / horiz < kHeight;
}

// Radiance of one pixel under light l (view straight down +z), per channel.
Eigen::Vector3f Shade(const Surface& s, const Eigen::Vector3f& l, bool shadow) {
  const float ndl = s.normal.dot(l);
  if (ndl <= 0 || shadow) return Eigen::Vector3f::Zero();
  Eigen::Vector3f rgb = s.albedo * ndl;
  if (s.specular > 0) {
    const Eigen::Vector3f h = (l + Eigen::Vector3f::UnitZ()).normalized();
    float p = std::max(0.0f, s.normal.dot(h));
    for (int i = 0; i < 5; ++i) p *= p;  // (n.h)^32
    rgb += Eigen::Vector3f::Constant(s.specular * p);
  }
  return rgb;
}

}  // namespace

std::vector<Eigen::Vector3d> FibonacciCap(int count, double max_theta) {
  std::vector<Eigen::Vector3d> dirs;
  const double golden = kPi * (3.0 - std::sqrt(5.0));
  const double z_min = std::cos(max_theta);
  for (int i = 0; i < count; ++i) {
    const double z = 1.0 - (1.0 - z_min) * (i + 0.5) / count;  // equal areas in z
    const double r = std::sqrt(std::max(0.0, 1 - z * z));
    dirs.emplace_back(r * std::cos(golden * i), r * std::sin(golden * i), z);
  }
  return dirs;
}

CodecScene MakeCodecSceneLights(const CodecSceneOptions& o) {
  CodecScene scene;
  const double max_theta = o.max_theta_deg * kPi / 180.0;
  scene.capture_dirs = FibonacciCap(o.lights, max_theta);
  Rng rng(o.seed);
  for (int i = 0; i < o.test_lights; ++i) {
    const double z = 1.0 - (1.0 - std::cos(max_theta)) * rng.Uniform();
    const double phi = 2 * kPi * rng.Uniform(), r = std::sqrt(1 - z * z);
    scene.test_dirs.emplace_back(r * std::cos(phi), r * std::sin(phi), z);
  }
  for (int i = 0; i < 11; ++i)
    scene.palette.emplace_back(rng.Uniform(0.2, 0.9), rng.Uniform(0.2, 0.9), rng.Uniform(0.2, 0.9));
  return scene;
}

void RenderCodecSceneRow(const CodecSceneOptions& o, const CodecScene& scene, int y,
                         const std::vector<Eigen::Vector3d>& lights, Eigen::MatrixXf* f) {
  f->resize(static_cast<Eigen::Index>(lights.size()), 3 * o.width);
  for (int x = 0; x < o.width; ++x) {
    Surface s = SurfaceAt(x, y, scene.palette);
    if (!o.glossy) s.specular = 0.0f;
    for (size_t i = 0; i < lights.size(); ++i)
      f->block<1, 3>(static_cast<Eigen::Index>(i), 3 * x) =
          Shade(s, lights[i].cast<float>(), Shadowed(x, y, lights[i])).transpose();
  }
}

CodecScene MakeCodecScene(const CodecSceneOptions& o) {
  CodecScene scene = MakeCodecSceneLights(o);
  // Least-squares fit matrix P = pinv(A), A = SH at the capture lights (QR, not normal equations).
  const Eigen::MatrixXd a = ShBasisMatrix(o.lmax, scene.capture_dirs);
  const Eigen::MatrixXf pinv =
      a.colPivHouseholderQr().solve(Eigen::MatrixXd::Identity(a.rows(), a.rows())).cast<float>();
  const Eigen::MatrixXf af = a.cast<float>();
  scene.maps = ShMaps(o.width, o.height, 3, o.lmax);
  const int k_count = ShCount(o.lmax);
  std::vector<double> row_sq(o.height, 0.0);
  ParallelFor(o.height, o.threads, [&](int y) {
    Eigen::MatrixXf f;  // samples, columns = (pixel, channel)
    RenderCodecSceneRow(o, scene, y, scene.capture_dirs, &f);
    const Eigen::MatrixXf c = pinv * f;  // k_count x (3 width)
    row_sq[y] = (af * c - f).squaredNorm();
    for (int x = 0; x < o.width; ++x)
      for (int ch = 0; ch < 3; ++ch)
        for (int k = 0; k < k_count; ++k)
          scene.maps.map(ch, k)[static_cast<size_t>(y) * o.width + x] = c(k, 3 * x + ch);
  });
  double sq = 0;
  for (double v : row_sq) sq += v;
  scene.fit_rms = std::sqrt(sq / (double(o.lights) * o.width * o.height * 3));
  return scene;
}

double SumOfMaps(const ShMaps& maps, int threads) {
  constexpr size_t kChunk = 1 << 16;  // floats per job
  constexpr int kLanes = 8;           // independent sums, so the adds pipeline
  const std::vector<float>& v = maps.coeffs.data();
  const int jobs = static_cast<int>((v.size() + kChunk - 1) / kChunk);
  std::vector<double> sums(jobs, 0.0);
  ParallelFor(jobs, threads, [&](int j) {
    const size_t end = std::min(v.size(), (j + 1) * kChunk);
    float lane[kLanes] = {};
    size_t i = j * kChunk;
    for (; i + kLanes <= end; i += kLanes)
      for (int l = 0; l < kLanes; ++l) lane[l] += v[i + l];
    double s = 0.0;
    for (; i < end; ++i) s += v[i];
    for (float x : lane) s += x;
    sums[j] = s;
  });
  double total = 0.0;
  for (double s : sums) total += s;
  return total;
}

}  // namespace pif
