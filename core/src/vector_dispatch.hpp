#pragma once
// Building a per-point loop twice (see pickcell/core/vector_code.hpp).
//
// The loop is written once, as `NAME_body`, with `#pragma omp simd` reductions
// over plain scalars (compiled with -fopenmp-simd: vector code, no OpenMP
// runtime or threads) and marked PICKCELL_VECTOR_BODY so that it is inlined
// into both copies. PICKCELL_VECTOR_DISPATCH then defines NAME_avx2 (compiled
// for AVX2), NAME_baseline, and NAME, which calls the active one. Measured on
// the cell's 2-core EPYC: the contact loop's baseline copy is about 2.3x slower
// than its AVX2 copy, as SSE2 has no blend instruction and no cheap loads of
// interleaved xyz triples.

#include "pickcell/core/vector_code.hpp"

#define PICKCELL_VECTOR_BODY [[gnu::always_inline]] inline

#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
#define PICKCELL_VECTOR_DISPATCH(RET, NAME, PARAMS, ARGS)                                       \
  __attribute__((target("avx2"))) RET NAME##_avx2 PARAMS { return NAME##_body ARGS; }           \
  RET NAME##_baseline PARAMS { return NAME##_body ARGS; }                                       \
  RET NAME PARAMS {                                                                             \
    return active_vector_code() == VectorCode::kAvx2 ? NAME##_avx2 ARGS : NAME##_baseline ARGS; \
  }
#else
#define PICKCELL_VECTOR_DISPATCH(RET, NAME, PARAMS, ARGS) \
  RET NAME PARAMS { return NAME##_body ARGS; }
#endif
