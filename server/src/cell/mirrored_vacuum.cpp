#include "pickcell/server/cell/mirrored_vacuum.hpp"

namespace pickcell::server {

MirroredVacuum::MirroredVacuum(VacuumSystem& real, VacuumSystem& sim)
    : VacuumSystem(real.name()), real_(real), sim_(sim) {
  // A pass-through lifecycle, as MirroredRobot's.
  configure();
  activate();
  sim_.set_live_tap(nullptr);
}

PortStatus MirroredVacuum::set_valve(std::size_t cup, bool on) {
  const PortStatus real = real_.set_valve(cup, on);
  if (cup < sim_.cup_count()) sim_.set_valve(cup, on);
  return real;
}

PortStatus MirroredVacuum::blow_off(std::size_t cup) {
  const PortStatus real = real_.blow_off(cup);
  if (cup < sim_.cup_count()) sim_.blow_off(cup);
  return real;
}

PortStatus MirroredVacuum::drain_samples(std::vector<VacuumSample>& out) {
  dropped_.clear();
  sim_.drain_samples(dropped_);
  return real_.drain_samples(out);
}

}  // namespace pickcell::server
