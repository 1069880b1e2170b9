#pragma once
// Runtime CPU dispatch for hot kernels: PIF_KERNEL_CLONES before a function compiles it twice, for
// x86-64-v3 (AVX2 + FMA) and the SSE2 baseline the build targets, and the dynamic loader picks the
// clone the machine runs (GCC function multi-versioning, an ifunc resolved once at load). Off under
// clang, the sanitizers and other architectures, where the baseline is the only version.

#if defined(__GNUC__) && !defined(__clang__) && defined(__x86_64__) && \
    !defined(__SANITIZE_ADDRESS__)
#define PIF_KERNEL_CLONES __attribute__((target_clones("arch=x86-64-v3", "default")))
#else
#define PIF_KERNEL_CLONES
#endif
