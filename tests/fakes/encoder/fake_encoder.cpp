#include "fakes/encoder/fake_encoder.hpp"

#include <modbus/modbus.h>

#include <chrono>
#include <cmath>

#include "fakes/fake_clock.hpp"

namespace pickcell::fakes {
FakeEncoder::FakeEncoder(int count_register)
    : register_(count_register), server_(modbus_mapping_new(0, 0, count_register + 2, 0)) {
  last_s_ = now_s();
  server_.start([this](const LoopbackModbusServer::Reply& reply) {
    if (stalled_) return;
    std::lock_guard lock(mutex_);
    step();
    reply();
  });
}

FakeEncoder::~FakeEncoder() = default;

void FakeEncoder::set_count(std::uint32_t count) {
  std::lock_guard lock(mutex_);
  step();
  count_ = count;
}

void FakeEncoder::set_pulses_per_s(double rate) {
  std::lock_guard lock(mutex_);
  step();
  rate_ = rate;
}

std::uint32_t FakeEncoder::count() const {
  std::lock_guard lock(mutex_);
  return static_cast<std::uint32_t>(std::fmod(std::floor(count_), 4294967296.0));
}

void FakeEncoder::step() {
  const double t = now_s();
  count_ = std::fmod(count_ + rate_ * (t - last_s_), 4294967296.0);
  last_s_ = t;
  const auto c = static_cast<std::uint32_t>(std::floor(count_));
  server_.map()->tab_registers[register_] = static_cast<std::uint16_t>(c >> 16);
  server_.map()->tab_registers[register_ + 1] = static_cast<std::uint16_t>(c & 0xFFFF);
}

}  // namespace pickcell::fakes
