#include "pickcell/drivers/sim/sim_pacer.hpp"

#include <thread>

namespace pickcell::sim {

void SimPacer::set_speed(double speed) {
  speed_ = speed;
  anchored_ = false;
}

void SimPacer::pace(double cell_time_s) {
  if (speed_ <= 0.0) return;
  const auto now = Clock::now();
  if (!anchored_) {
    anchored_ = true;
    wall_anchor_ = now;
    cell_anchor_s_ = cell_time_s;
    return;
  }
  const auto due =
      wall_anchor_ + std::chrono::duration_cast<Clock::duration>(
                         std::chrono::duration<double>((cell_time_s - cell_anchor_s_) / speed_));
  // Sleep only when a millisecond or more ahead: the OS cannot do finer.
  if (due - now > std::chrono::milliseconds(1)) std::this_thread::sleep_until(due);
}

void SimPacer::idle(double cell_s) {
  if (speed_ > 0.0) return;  // pace() already keeps to the speed
  std::this_thread::sleep_for(std::chrono::duration<double>(cell_s));
}

}  // namespace pickcell::sim
