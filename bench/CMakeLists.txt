# Benchmarks (Google Benchmark); each issue adds its own.
