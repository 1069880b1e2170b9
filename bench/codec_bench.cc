// Google Benchmark of the codec's decoder on the dataset of `pif bench codec` (1024x256, lmax 4,
// RGB, whitened and KLT-rotated): the .pif reader's entropy decoding, DecodeShMaps against its
// reference, the two together, the fused ParseAndDecodePif (the bench's decode_s) and one pass
// over the decoded maps.
#include <benchmark/benchmark.h>

#include <cmath>
#include <map>
#include <string>

#include "apps/codec_bench_scene.h"
#include "pif/codec.h"
#include "pif/io/pif_file.h"
#include "pif/sh.h"

namespace pif {
namespace {

constexpr int kThreads = 2;         // as `pif bench codec` by default
constexpr int kDomainLights = 400;  // the bench's encoder test lights (whole upper hemisphere)

// The scene's maps, fitted once.
const ShMaps& SceneMaps() {
  static const ShMaps maps = MakeCodecScene(CodecSceneOptions{}).maps;
  return maps;
}

// The serialised .pif of the scene at `quality`, encoded once per quality.
const std::string& SceneFile(int quality) {
  static std::map<int, std::string> files;
  auto it = files.find(quality);
  if (it != files.end()) return it->second;
  const ShMaps& maps = SceneMaps();
  const Eigen::MatrixXd domain =
      ShBasisMatrix(maps.lmax, FibonacciCap(kDomainLights, 0.5 * 3.14159265358979323846));
  CodecOptions opt;
  opt.quality = quality, opt.threads = kThreads;
  CodecReport rep;
  const PifDataset ds = MakePifDataset(maps, PifHeader{}, opt, &domain, nullptr, &rep);
  return files[quality] = SerializePif(ds);
}

PifDataset Parsed(int quality) {
  PifDataset ds;
  if (!ParsePif(SceneFile(quality), "bench.pif", &ds, nullptr, kThreads).ok()) std::abort();
  return ds;
}

void BM_ParsePif(benchmark::State& state) {
  const std::string& bytes = SceneFile(static_cast<int>(state.range(0)));
  for (auto _ : state) {
    PifDataset ds;
    benchmark::DoNotOptimize(ParsePif(bytes, "bench.pif", &ds, nullptr, kThreads).ok());
  }
}

void BM_DecodeShMaps(benchmark::State& state) {
  const PifDataset ds = Parsed(static_cast<int>(state.range(0)));
  for (auto _ : state) benchmark::DoNotOptimize(DecodeShMaps(ds.maps, nullptr, kThreads));
}

void BM_DecodeShMapsReference(benchmark::State& state) {
  const PifDataset ds = Parsed(static_cast<int>(state.range(0)));
  for (auto _ : state) benchmark::DoNotOptimize(DecodeShMapsReference(ds.maps, nullptr, kThreads));
}

// ParsePif + DecodePifMaps: what `pif bench codec` reports as decode_s.
void BM_ParseAndDecode(benchmark::State& state) {
  const std::string& bytes = SceneFile(static_cast<int>(state.range(0)));
  for (auto _ : state) {
    PifDataset ds;
    if (!ParsePif(bytes, "bench.pif", &ds, nullptr, kThreads).ok()) std::abort();
    benchmark::DoNotOptimize(DecodePifMaps(ds, kThreads));
  }
}

// ParseAndDecodePif: the same, entropy-decoded straight into the float maps (the bench's path).
void BM_ParseAndDecodePif(benchmark::State& state) {
  const std::string& bytes = SceneFile(static_cast<int>(state.range(0)));
  for (auto _ : state) {
    PifDataset head;
    ShMaps maps;
    if (!ParseAndDecodePif(bytes, "bench.pif", &head, &maps, kThreads).ok()) std::abort();
    benchmark::DoNotOptimize(maps.coeffs.data().data());
  }
}

// One pass over the decoded maps (a float sum): the floor any decoder's output costs to read.
void BM_PassOverMaps(benchmark::State& state) {
  const ShMaps maps = DecodePifMaps(Parsed(static_cast<int>(state.range(0))), kThreads);
  for (auto _ : state) benchmark::DoNotOptimize(SumOfMaps(maps, kThreads));
}

#define PIF_DECODE_BENCH(fn) \
  BENCHMARK(fn)->Arg(30)->Arg(50)->Arg(70)->UseRealTime()->Unit(benchmark::kMillisecond)
PIF_DECODE_BENCH(BM_ParsePif);
PIF_DECODE_BENCH(BM_DecodeShMaps);
PIF_DECODE_BENCH(BM_DecodeShMapsReference);
PIF_DECODE_BENCH(BM_ParseAndDecode);
PIF_DECODE_BENCH(BM_ParseAndDecodePif);
PIF_DECODE_BENCH(BM_PassOverMaps);

}  // namespace
}  // namespace pif
