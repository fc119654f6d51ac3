#pragma once
// What the processor can run, asked once for the whole simulator. Each AVX2 path (the texture's
// gathers, the world's flat ground, the exposure) has a scalar twin that gives the same bits, taken
// where has_avx2() is false or the compiler is not GCC/Clang on x86-64.

#if defined(__x86_64__) && defined(__GNUC__)
#include <immintrin.h>
#define SLEIPNIR_SIM_X86 1
/// A small helper compiled for AVX2 and folded into its AVX2 caller.
#define SLEIPNIR_AVX2 [[gnu::target("avx2"), gnu::always_inline]] inline
#else
#define SLEIPNIR_SIM_X86 0
#endif

namespace sleipnir::sim::detail {

inline bool has_avx2() {
#if SLEIPNIR_SIM_X86
  static const bool yes = __builtin_cpu_supports("avx2");
  return yes;
#else
  return false;
#endif
}

}  // namespace sleipnir::sim::detail
