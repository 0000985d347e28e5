#pragma once
// The fake peers' clock: steady seconds, for the times they stamp their replies with.

#include <chrono>

namespace pickcell::fakes {

inline double now_s() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

}  // namespace pickcell::fakes
