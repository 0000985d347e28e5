#include "fakes/iolink/fake_iolink_master.hpp"

#include <modbus/modbus.h>

#include <chrono>
#include <cmath>

#include "../../../drivers/src/iolink_modbus/scpsi_process_data.hpp"
#include "fakes/fake_clock.hpp"

namespace pickcell::fakes {
namespace {

namespace io = pickcell::drivers::iolink;

constexpr double kEvacuationTauS = 0.03;  // a compact ejector on a small cup
constexpr double kReleaseTauS = 0.05;
constexpr double kH2Pa = 55000.0;  // SCPSi defaults: H2 550 mbar, H1 750 mbar
constexpr double kH1Pa = 75000.0;

}  // namespace

FakeIolinkMaster::FakeIolinkMaster(std::vector<int> ports)
    : ports_(std::move(ports)),
      server_(modbus_mapping_new_start_address(0, 0, 0, 0, 1000, 8000 + 200, 0, 0)) {
  for (int p : ports_) ejectors_[p] = Ejector{};
  last_step_s_ = now_s();
  {
    std::lock_guard lock(mutex_);
    step_model();
  }
  server_.start([this](const LoopbackModbusServer::Reply& reply) {
    ++requests_;
    std::lock_guard lock(mutex_);
    step_model();  // what the ejectors read now
    reply();
    step_model();  // what a write just commanded
  });
}

FakeIolinkMaster::~FakeIolinkMaster() = default;

void FakeIolinkMaster::set_seal_pa(int port, double vacuum_pa) {
  std::lock_guard lock(mutex_);
  ejectors_.at(port).seal_pa = vacuum_pa;
}

void FakeIolinkMaster::set_red(int port, bool red) {
  std::lock_guard lock(mutex_);
  ejectors_.at(port).red = red;
}

bool FakeIolinkMaster::vacuum_on(int port) const {
  std::lock_guard lock(mutex_);
  return ejectors_.at(port).on;
}
bool FakeIolinkMaster::blow_off(int port) const {
  std::lock_guard lock(mutex_);
  return ejectors_.at(port).blow;
}
double FakeIolinkMaster::vacuum_pa(int port) const {
  std::lock_guard lock(mutex_);
  return ejectors_.at(port).vacuum_pa;
}
int FakeIolinkMaster::blow_offs(int port) const {
  std::lock_guard lock(mutex_);
  return ejectors_.at(port).blow_offs;
}

void FakeIolinkMaster::step_model() {
  const double t = now_s();
  const double dt = t - last_step_s_;
  last_step_s_ = t;
  for (auto& [port, e] : ejectors_) {
    const io::ScpsiOutput out =
        io::decode_output(server_.map()->tab_registers[io::output_register(port) - 1000]);
    if (out.blow_off && !e.blow) ++e.blow_offs;
    e.on = out.vacuum_on;
    e.blow = out.blow_off;
    if (e.blow) {
      e.vacuum_pa = 0.0;
    } else if (e.on) {
      e.vacuum_pa += (e.seal_pa - e.vacuum_pa) * (1.0 - std::exp(-dt / kEvacuationTauS));
    } else {
      e.vacuum_pa *= std::exp(-dt / kReleaseTauS);
    }
    io::ScpsiInput in;
    in.vacuum_pa = e.vacuum_pa;
    in.part_present = e.vacuum_pa > kH2Pa;
    in.sealed = e.vacuum_pa > kH1Pa;
    in.light = e.red ? io::EjectorLight::kRed : io::EjectorLight::kGreen;
    const auto regs = io::encode_input(in);
    for (int i = 0; i < io::kInputRegisters; ++i)
      server_.map()->tab_registers[io::input_register(port) - 1000 + i] = regs[i];
  }
}

}  // namespace pickcell::fakes
