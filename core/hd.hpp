#pragma once
// One marker for functions that run per photon on both back ends (design principle 7):
// the CUDA kernels and their CPU twins compile the very same bodies.
#if defined(__CUDACC__)
#define GISIM_HD __host__ __device__
#else
#define GISIM_HD
#endif

// For the few per-step bodies whose call overhead would dominate (the traversal loop's step).
#if defined(__CUDACC__)
#define GISIM_FORCEINLINE __forceinline__
#elif defined(__GNUC__)
#define GISIM_FORCEINLINE inline __attribute__((always_inline))
#else
#define GISIM_FORCEINLINE inline
#endif

#include <cfloat>
#include <cmath>

namespace gisim {
// True for a finite float; same result in host and device code (NaN and inf compare false).
GISIM_HD inline bool is_finite(float x) { return fabsf(x) <= FLT_MAX; }
}  // namespace gisim
