#pragma once
// Test helper: wait for something another thread or process makes true.

#include <chrono>
#include <thread>

namespace pickcell::test {

/// Polls `done` every `step` for up to `timeout` (the machine is shared:
/// generous); the last look decides.
template <typename Pred>
bool eventually(Pred done, std::chrono::milliseconds timeout = std::chrono::seconds(3),
                std::chrono::milliseconds step = std::chrono::milliseconds(1)) {
  const auto end = std::chrono::steady_clock::now() + timeout;
  while (std::chrono::steady_clock::now() < end) {
    if (done()) return true;
    std::this_thread::sleep_for(step);
  }
  return done();
}

}  // namespace pickcell::test
