#pragma once
// Brings the cell's devices up and keeps them up, between cycles, on the
// cycle thread: a device not yet active is configured and activated; one in
// Error is recovered (recover, configure, activate) with exponential backoff,
// from `first_retry_s` doubling to `max_retry_s`, reset by a success. A device
// that throws goes to Error with the reason: our own errors' words, else
// "see the server log" (a library's text stays in the log).

#include <chrono>
#include <map>
#include <string>
#include <vector>

#include "pickcell/server/cell/cell_device.hpp"

namespace pickcell::server {

class DeviceSupervisor {
 public:
  using Clock = std::chrono::steady_clock;

  explicit DeviceSupervisor(double first_retry_s = 0.5, double max_retry_s = 30.0)
      : first_retry_s_(first_retry_s), max_retry_s_(max_retry_s) {}

  /// One pass over `devices` at time `now`. Returns whether a device's
  /// lifecycle state changed.
  bool tick(const std::vector<CellDevice>& devices, Clock::time_point now);

 private:
  struct Retry {
    double delay_s = 0.0;
    Clock::time_point next;
  };
  /// Configures and activates the device from where it is; false if it failed.
  static bool bring_up(const CellDevice& device);

  double first_retry_s_;
  double max_retry_s_;
  std::map<std::string, Retry> retry_;  ///< by role, for the devices in Error
};

}  // namespace pickcell::server
