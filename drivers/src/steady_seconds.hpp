#pragma once
// A steady-clock span in seconds, as the drivers keep timeouts and sample
// ages. Private to drivers/.

#include <chrono>

namespace pickcell::drivers {

inline double seconds(std::chrono::steady_clock::duration d) {
  return std::chrono::duration<double>(d).count();
}

}  // namespace pickcell::drivers
