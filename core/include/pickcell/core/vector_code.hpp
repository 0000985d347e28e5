#pragma once
// Which copy of the planners' per-point loops runs. Each such loop (the PCA
// moments, the contact pass) is built twice on x86-64: for the baseline
// instruction set (SSE2) and for AVX2. The AVX2 copy runs where the CPU has it.
// Neither copy uses FMA, so every operation rounds alike; minima, maxima and
// counts are exact, and only the order of additions in sums differs.

#include <string_view>

namespace pickcell {

/// A copy of the per-point loops.
enum class VectorCode { kBaseline, kAvx2 };
std::string_view to_string(VectorCode code);

/// The copy the loops use now.
VectorCode active_vector_code();

/// Runs the baseline copy even where the CPU has AVX2, for the tests and
/// benchmarks that compare the two; false goes back to the best copy.
void force_baseline_vector_code(bool force);

}  // namespace pickcell
