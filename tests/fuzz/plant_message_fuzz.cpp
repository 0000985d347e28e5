// The plant sink's message parser: what any client allowed to publish under
// pickcell/ can hand the sink. The input's first line is the topic, the rest
// the payload. parse_plant_message never throws; a trial it accepts has a
// start whose month the sink partitions by.

#include <cstdint>
#include <cstdlib>
#include <string>
#include <variant>

#include "pickcell/server/plant_sink/plant_message.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string input(reinterpret_cast<const char*>(data), size);
  const std::size_t newline = input.find('\n');
  const std::string topic = input.substr(0, newline);
  const std::string payload = newline == std::string::npos ? "" : input.substr(newline + 1);
  const pickcell::plant::PlantMessage message =
      pickcell::plant::parse_plant_message(topic, payload);
  if (const auto* row = std::get_if<pickcell::plant::TrialRow>(&message)) {
    // The partition name is built from it: "YYYY-MM", nothing else.
    const std::string month = pickcell::plant::start_month(row->started_utc);
    if (month.size() != 7 || month[4] != '-') std::abort();
    if (row->trial_id <= 0 || row->cell.cell.empty()) std::abort();
  }
  return 0;
}
