// Lanes for loops written once on GCC/Clang vector extensions and compiled twice: with the
// x86-64 baseline (4 lanes, SSE2) and in a function with the AVX2 target attribute (8 lanes),
// picked at run time by CpuHasAvx2(). Neither enables fused multiply-adds, so both can give a
// plain loop's results bit for bit.
#pragma once

#include <cstdint>

#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
#define RSSLAM_AVX2_TARGET 1
#else
#define RSSLAM_AVX2_TARGET 0
#endif

namespace rsslam::simd {

typedef float F4 __attribute__((vector_size(16)));
typedef int32_t I4 __attribute__((vector_size(16)));
typedef float F8 __attribute__((vector_size(32)));
typedef int32_t I8 __attribute__((vector_size(32)));

// Whether this CPU runs the AVX2 clones (checked once).
inline bool CpuHasAvx2() {
#if RSSLAM_AVX2_TARGET
  static const bool available = __builtin_cpu_supports("avx2");
  return available;
#else
  return false;
#endif
}

}  // namespace rsslam::simd
