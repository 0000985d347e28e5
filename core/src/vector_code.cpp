#include "pickcell/core/vector_code.hpp"

#include <atomic>

namespace pickcell {
namespace {

std::atomic<bool> baseline_forced{false};

bool cpu_has_avx2() {
#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
  static const bool has = __builtin_cpu_supports("avx2");
  return has;
#else
  return false;
#endif
}

}  // namespace

std::string_view to_string(VectorCode code) {
  return code == VectorCode::kAvx2 ? "avx2" : "baseline";
}

VectorCode active_vector_code() {
  return cpu_has_avx2() && !baseline_forced.load(std::memory_order_relaxed) ? VectorCode::kAvx2
                                                                            : VectorCode::kBaseline;
}

void force_baseline_vector_code(bool force) { baseline_forced.store(force); }

}  // namespace pickcell
