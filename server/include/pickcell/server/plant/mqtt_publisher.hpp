#pragma once
// Publishes the cell to the plant's MQTT broker (issue 14), on a thread of
// its own, so that the cycle never waits on the broker. Topics under
// pickcell/<site>/<area>/<line>/<cell>/:
//   state      retained, on every change; the last will sets it to offline
//   tags       retained, the PackTags each second when they changed (their
//              state times alone: once a minute)
//   trial/<id> QoS 1, each stored trial (GET /trials/{id} without traces,
//              with "cell" and "trial_id" for consumers to drop duplicates)
//   oee        retained, today's OEE by shift (by day without shifts), each minute
// The trials come from the store's outbox, which the trial writer fills in
// the trial's own transaction: a row is marked sent only on the broker's
// PUBACK, so a broker outage leaves it queued on disk, and it is sent, in
// order, once the broker is back (at least once: a PUBACK lost with the
// connection sends the row again).

#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "pickcell/core/plant/pack_tags.hpp"
#include "pickcell/server/plant/plant_config.hpp"

namespace pickcell::server {

/// What the publisher has done, for logs and tests.
struct MqttPublisherStatus {
  bool connected = false;
  std::int64_t trials_sent = 0;  ///< outbox rows acknowledged
  long pending = 0;              ///< outbox rows not yet acknowledged
  int connection_failures = 0;
  std::string last_error;  ///< the latest connection failure, in words
  /// Where the publisher's thread spent its time, for the benchmarks: CPU
  /// reading the trials' records from the store and making their JSON, CPU
  /// handing them to the connection, and the wall time of marking rows sent
  /// (the transactions, with their fsync).
  double read_s = 0.0, send_s = 0.0, mark_s = 0.0;
  std::int64_t marks = 0;  ///< mark transactions
};

class MqttPublisher {
 public:
  /// `tags` reads the cell's PackTags (CellRuntime::pack_tags); called on the
  /// publisher's thread.
  MqttPublisher(MqttConfig config, std::string password, std::filesystem::path db,
                std::vector<plant::Shift> shifts, std::function<plant::PackTags()> tags);
  ~MqttPublisher();
  MqttPublisher(const MqttPublisher&) = delete;
  MqttPublisher& operator=(const MqttPublisher&) = delete;

  void start();
  /// Sends what the outbox holds for up to `drain_s` if connected, publishes
  /// `offline` and disconnects.
  void stop(double drain_s = 2.0);
  MqttPublisherStatus status() const;

 private:
  void run();
  /// Sleeps up to `s`, or less when stopping; false once stopping.
  bool pause(double s);

  MqttConfig config_;
  std::string password_;
  std::filesystem::path db_;
  std::vector<plant::Shift> shifts_;
  std::function<plant::PackTags()> tags_;

  mutable std::mutex mutex_;
  std::condition_variable wake_;
  bool stopping_ = false;
  double drain_s_ = 0.0;
  MqttPublisherStatus status_;
  std::thread thread_;
};

}  // namespace pickcell::server
