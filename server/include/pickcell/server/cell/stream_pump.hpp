#pragma once
// Moves what the cell produced onto the stream, on a timer of the I/O context
// (every 20 ms: a tick's oldest sample waits at most that long, which leaves
// 10 ms of the 30 ms sample-to-frame target for the fan-out to 100 clients):
// all vacuum samples since the last tick become one frame per
// tick, at the full sample rate (a PCB cell's chamber samples likewise); events become one frame
// each. It also lets the runtime settle Holding into Held.

#include <atomic>
#include <boost/asio/io_context.hpp>
#include <boost/asio/steady_timer.hpp>
#include <chrono>
#include <nlohmann/json.hpp>
#include <vector>

#include "pickcell/server/cell/cell_runtime.hpp"
#include "pickcell/server/http/stream_hub.hpp"

namespace pickcell::server {

/// The vacuum frame of a tick's samples: per cup, the first sample's cell time,
/// the sample period and the levels in kPa.
nlohmann::json vacuum_frame(std::uint64_t trial, const std::vector<VacuumSample>& samples);
/// The chambers frame of a tick's smart-cup samples: their cell times and the
/// four chambers' vacuum (Pa) at each.
nlohmann::json chambers_frame(std::uint64_t trial, const std::vector<pcb::ChamberSample>& samples);

class StreamPump {
 public:
  StreamPump(boost::asio::io_context& io, CellRuntime& runtime, StreamHub& hub,
             std::chrono::milliseconds period = std::chrono::milliseconds(20));
  void start();
  void stop();

 private:
  void tick();
  void publish(const nlohmann::json& frame, const std::string& topic);
  boost::asio::steady_timer timer_;
  CellRuntime& runtime_;
  StreamHub& hub_;
  std::chrono::milliseconds period_;
  std::atomic<bool> stopped_{false};
};

}  // namespace pickcell::server
