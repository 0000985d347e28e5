#pragma once
// The meat cell's trials: the pick cycle (CycleRunner over a PickCycle) on the
// devices the config names (DeviceFactory): the simulated box, robot and
// piston cups of the recipe's product by default, real drivers where named.

#include <atomic>
#include <memory>
#include <optional>

#include "pickcell/core/cycle/bounded_queue.hpp"
#include "pickcell/core/meat/edge_model.hpp"
#include "pickcell/server/cell/device_factory.hpp"
#include "pickcell/server/cell/trial_source.hpp"

namespace pickcell::server {

class MeatTrialSource final : public TrialSource {
 public:
  /// `live` receives every vacuum sample as the sensors take it.
  MeatTrialSource(std::unique_ptr<DeviceFactory> devices, BoundedQueue<VacuumSample>& live);

  void warm_up() override;
  void prepare(const Recipe& recipe) override;
  void arm() override;
  CycleSummary run(const Recipe& recipe, int trials, std::uint64_t first_index,
                   CycleObserver& observer) override;
  void hold() override { runner_->hold(); }
  void resume() override { runner_->resume(); }
  void stop() override { runner_->stop(); }
  void abort() override { runner_->abort(); }
  bool held() const override { return runner_ && runner_->held(); }
  nlohmann::json drivers() const override;
  void renew() override { renew_ = true; }
  std::vector<CellDevice> devices() const override { return devices_->devices(); }
  bool simulated() const override { return devices_->simulated(); }
  void on_idle(std::function<void()> hook) override { devices_->on_idle(std::move(hook)); }

 private:
  std::unique_ptr<DeviceFactory> devices_;
  RasterEdgeModel edge_model_;
  std::atomic<bool> renew_{false};
  std::optional<PickCycle> cycle_;
  std::optional<CycleRunner> runner_;
};

}  // namespace pickcell::server
