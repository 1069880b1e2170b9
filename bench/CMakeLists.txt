# Benchmarks (Google Benchmark); each issue adds its own.
pif_add_benchmark(sh SRCS sh_bench.cc DEPS pif_core)
