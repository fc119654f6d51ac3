#pragma once
// SLEIPNIR_SIMD_CLONES before a function compiles it twice: for x86-64-v3 (AVX2 and FMA) and for the
// baseline, and the loader picks the clone the processor can run. Helpers the function calls must be
// forced inline to be compiled for the clone that calls them. Only with GCC on x86-64, and not under
// ThreadSanitizer: the clones' ifunc resolver runs while the dynamic loader relocates, before the
// TSan runtime is up, and its instrumented code crashes the program there. Note that the AVX2 clone
// contracts a * b + c to fused multiply-adds, so its last bits can differ from the baseline's.

#if defined(__GNUC__) && !defined(__clang__) && defined(__x86_64__) && !defined(__SANITIZE_THREAD__)
#define SLEIPNIR_SIMD_CLONES __attribute__((target_clones("arch=x86-64-v3", "default")))
#else
#define SLEIPNIR_SIMD_CLONES
#endif
