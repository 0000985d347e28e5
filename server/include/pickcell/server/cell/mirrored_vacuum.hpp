#pragma once
// A real vacuum in a cell whose robot or camera is simulated: every valve and
// blow-off command goes to the real ejectors and to the sim's, so that the
// simulated world lifts the piece the cycle meant to pick (and the sim camera
// then sees it gone). The samples are the real sensors' only: the sim's are
// drained and dropped.

#include "pickcell/core/ports/vacuum_system.hpp"

namespace pickcell::server {

class MirroredVacuum final : public VacuumSystem {
 public:
  /// Both must outlive this.
  MirroredVacuum(VacuumSystem& real, VacuumSystem& sim);

  std::size_t cup_count() const override { return real_.cup_count(); }
  PortStatus set_valve(std::size_t cup, bool on) override;
  PortStatus blow_off(std::size_t cup) override;
  PortStatus drain_samples(std::vector<VacuumSample>& out) override;
  double sample_rate_hz() const override { return real_.sample_rate_hz(); }
  void set_live_tap(BoundedQueue<VacuumSample>* tap) override { real_.set_live_tap(tap); }

 private:
  VacuumSystem& real_;
  VacuumSystem& sim_;
  std::vector<VacuumSample> dropped_;
};

}  // namespace pickcell::server
