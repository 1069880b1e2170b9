// Google Benchmark micro-benchmarks of the SH core: basis evaluation per direction (fast path
// against the reference), the 25-coefficient least-squares fit of one pixel from 300 samples
// (shared factorisation, per-pixel masked solve, per-pixel SVD reference), and relighting.
#include <benchmark/benchmark.h>

#include <Eigen/SVD>
#include <cmath>
#include <vector>

#include "pif/relight.h"
#include "pif/sh.h"
#include "pif/sh_fit.h"
#include "pif/util/random.h"

namespace pif {
namespace {

constexpr double kPi = 3.14159265358979323846;

std::vector<Eigen::Vector3d> Directions(int n, double theta_max) {
  Rng rng(7);
  std::vector<Eigen::Vector3d> d;
  for (int i = 0; i < n; ++i) {
    const double z = rng.Uniform(std::cos(theta_max), 1.0), phi = rng.Uniform(0, 2 * kPi);
    d.emplace_back(std::sqrt(1 - z * z) * std::cos(phi), std::sqrt(1 - z * z) * std::sin(phi), z);
  }
  return d;
}

void BM_EvalShFast(benchmark::State& state) {
  const int lmax = static_cast<int>(state.range(0));
  const std::vector<Eigen::Vector3d> d = Directions(1024, kPi);
  std::vector<double> out(ShCount(lmax));
  size_t i = 0;
  for (auto _ : state) {
    EvalSh(lmax, d[i++ & 1023], out.data());
    benchmark::DoNotOptimize(out.data());
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_EvalShFast)->Arg(2)->Arg(4)->Arg(8)->Arg(16);

void BM_EvalShFloat(benchmark::State& state) {
  const int lmax = static_cast<int>(state.range(0));
  std::vector<Eigen::Vector3f> d;
  for (const Eigen::Vector3d& v : Directions(1024, kPi)) d.push_back(v.cast<float>());
  std::vector<float> out(ShCount(lmax));
  size_t i = 0;
  for (auto _ : state) {
    EvalSh(lmax, d[i++ & 1023], out.data());
    benchmark::DoNotOptimize(out.data());
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_EvalShFloat)->Arg(4)->Arg(8);

void BM_EvalShReference(benchmark::State& state) {
  const int lmax = static_cast<int>(state.range(0));
  const std::vector<Eigen::Vector3d> d = Directions(1024, kPi);
  std::vector<double> out(ShCount(lmax));
  size_t i = 0;
  for (auto _ : state) {
    EvalShReference(lmax, d[i++ & 1023], out.data());
    benchmark::DoNotOptimize(out.data());
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_EvalShReference)->Arg(2)->Arg(4)->Arg(8)->Arg(16);

// One pixel, 300 samples, 25 coefficients: u = S f with S factored once for the shared lights.
void BM_FitPixel300Shared(benchmark::State& state) {
  const std::vector<Eigen::Vector3d> d = Directions(300, 80 * kPi / 180);
  const ShFitter fit(d, ShFitOptions());
  Rng rng(8);
  Eigen::MatrixXd f(300, 1), c;
  for (int i = 0; i < 300; ++i) f(i, 0) = rng.Uniform();
  for (auto _ : state) {
    fit.FitPixel(f, &c);
    benchmark::DoNotOptimize(c.data());
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_FitPixel300Shared);

// The same pixel with one saturated sample: its own complete-orthogonal-decomposition solve.
void BM_FitPixel300Masked(benchmark::State& state) {
  const std::vector<Eigen::Vector3d> d = Directions(300, 80 * kPi / 180);
  ShFitOptions o;
  o.saturation_level = 1.0;
  const ShFitter fit(d, o);
  Rng rng(9);
  Eigen::MatrixXd f(300, 1), c;
  for (int i = 0; i < 300; ++i) f(i, 0) = rng.Uniform(0, 0.9);
  f(17, 0) = 1.0;
  for (auto _ : state) {
    fit.FitPixel(f, &c);
    benchmark::DoNotOptimize(c.data());
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_FitPixel300Masked);

// Reference: a fresh SVD least-squares solve per pixel (what a naive fitter does).
void BM_FitPixel300SvdReference(benchmark::State& state) {
  const std::vector<Eigen::Vector3d> d = Directions(300, 80 * kPi / 180);
  const Eigen::MatrixXd a = ShBasisMatrix(4, d);
  Rng rng(10);
  Eigen::VectorXd f(300);
  for (int i = 0; i < 300; ++i) f[i] = rng.Uniform();
  for (auto _ : state) {
    const Eigen::VectorXd c =
        Eigen::JacobiSVD<Eigen::MatrixXd>(a, Eigen::ComputeThinU | Eigen::ComputeThinV).solve(f);
    benchmark::DoNotOptimize(c.data());
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_FitPixel300SvdReference);

// 1024 x 256 RGB, 25 coefficients, 8 folded lights; argument = threads.
void BM_RelightDirectional(benchmark::State& state) {
  ShMaps maps(1024, 256, 3, 4);
  Rng rng(11);
  for (float& v : maps.coeffs.data()) v = static_cast<float>(rng.Normal(0, 0.2));
  std::vector<DirectionalLight> lights(8);
  for (DirectionalLight& l : lights)
    l.dir_in_light = ShDirection(rng.Uniform(0, 1.4), rng.Uniform(0, 6));
  const Eigen::MatrixXf y = FoldLights(lights, 4, 3, ShBasisKind::kSh);
  RelightOptions o;
  o.threads = static_cast<int>(state.range(0));
  PlanarImage out;
  for (auto _ : state) {
    Relight(maps, y, o, &out);
    benchmark::DoNotOptimize(out.data().data());
  }
  state.SetBytesProcessed(state.iterations() * maps.coeffs.data().size() * sizeof(float));
}
BENCHMARK(BM_RelightDirectional)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond);

void BM_StreamMaps(benchmark::State& state) {
  ShMaps maps(1024, 256, 3, 4);
  for (float& v : maps.coeffs.data()) v = 1.0f;
  for (auto _ : state) benchmark::DoNotOptimize(StreamMaps(maps, static_cast<int>(state.range(0))));
  state.SetBytesProcessed(state.iterations() * maps.coeffs.data().size() * sizeof(float));
}
BENCHMARK(BM_StreamMaps)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace pif
