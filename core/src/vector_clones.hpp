#pragma once
// Hot loops over every point of a cloud are written as `#pragma omp simd`
// reductions (compiled with -fopenmp-simd: vector code, no OpenMP runtime or
// threads). On x86-64 GCC and Clang also build an AVX2 copy of such a function
// beside the baseline one and pick it when the process loads (ifunc), so one
// binary runs on any x86-64 machine and uses AVX2 where it exists. Measured on
// the 2-core EPYC this cell's planner targets: the baseline SSE2 code of the
// contact pass is about 3x slower than its AVX2 copy, because SSE2 has neither
// blend instructions nor cheap loads of the interleaved xyz triples.
//
// The clones differ only in vector width, not in arithmetic: no FMA is enabled,
// so each operation rounds as in the baseline. Minima, maxima and counts are
// exact; only the order of additions in sums differs between the copies.

#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
#define PICKCELL_VECTOR_CLONES __attribute__((target_clones("avx2", "default")))
#else
#define PICKCELL_VECTOR_CLONES
#endif
