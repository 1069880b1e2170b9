# Benchmarks (Google Benchmark); each issue adds its own.
pif_add_benchmark(sh SRCS sh_bench.cc DEPS pif_core)
pif_add_benchmark(codec SRCS codec_bench.cc ${PROJECT_SOURCE_DIR}/apps/codec_bench_scene.cc
  DEPS pif_io pif_core)
