#pragma once
// `pickcell plant-sink`: trial records from the cells' MQTT broker into the
// plant PostgreSQL. Three threads: the broker connection (paho's, plus a
// supervisor that connects and reconnects with backoff), the writer (batches,
// one transaction each, reconnecting to the database with backoff) and
// /metrics. Between the first two a durable spool (spool.hpp), bounded by
// `queue` records: when the database is slow or down the spool fills, paho's
// delivery waits, and the broker holds the rest in this sink's session.
//
// Acknowledgement: paho (C 1.3.12 under C++ 1.2) sends a QoS 1 PUBACK only
// after the message callback returns, and the callback returns only once the
// record is committed to the spool. The writer deletes a spooled record only
// after its batch is committed to PostgreSQL. So a sink killed at any point
// (SIGKILL included) loses nothing: an unspooled record was never
// acknowledged and the broker delivers it again; a spooled one is stored by
// the next start (a record in both is a duplicate, skipped by ON CONFLICT).
// db/PLANT.md cites the sources and names the residual cases.

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <functional>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "pickcell/server/cell/latency_summary.hpp"
#include "pickcell/server/plant_sink/postgres_writer.hpp"
#include "pickcell/server/plant_sink/sink_options.hpp"
#include "pickcell/server/plant_sink/spool.hpp"

namespace mqtt {
class async_client;
}

namespace pickcell::plant {

class MetricsListener;

/// The sink's counters, as /metrics shows them.
struct SinkStats {
  long received = 0;    ///< messages taken from the broker
  long inserted = 0;    ///< trial rows committed new
  long duplicates = 0;  ///< trial rows that were already there
  long documents = 0;   ///< oee / state documents stored
  long bad = 0;         ///< messages dropped (dead letters), by the sink or the database
  long batches = 0;     ///< committed transactions
  long db_errors = 0;   ///< failed connects and lost connections
  long broker_errors = 0;
  long queued = 0;        ///< received, not yet committed: the spool's records
  long spool_errors = 0;  ///< failed spool writes and reads (disk full, I/O)
  bool broker_connected = false;
  bool database_connected = false;
  double last_commit_s = 0.0;  ///< the last batch's transaction time
  std::string broker_error;    ///< why the last connection to the broker failed, in words
};

/// Called on the writer thread after each commit with the trials it held
/// (new or already stored). For tests and benchmarks: must be quick.
using CommitHook = std::function<void(const std::vector<const TrialRow*>&)>;

class PlantSink {
 public:
  /// Starts the sink with validated options; returns at once (the broker and
  /// the database are connected in the background and retried until they
  /// answer; each failure is logged with its reason). What the spool holds
  /// from before is stored first. Throws IoError when the spool cannot be
  /// opened or /metrics cannot be bound.
  explicit PlantSink(SinkOptions options, CommitHook on_commit = {});
  ~PlantSink();
  PlantSink(const PlantSink&) = delete;
  PlantSink& operator=(const PlantSink&) = delete;

  /// Disconnects from the broker, commits what was received, stops. Waits at
  /// most `grace` for an unreachable database; what is not committed by then
  /// stays in the spool for the next start. Idempotent.
  void stop(std::chrono::milliseconds grace = std::chrono::seconds(5));

  SinkStats stats() const;
  std::string metrics_text() const;
  /// The bound /metrics port (0 without /metrics).
  unsigned short metrics_port() const;

 private:
  void on_message(const std::string& topic, const std::string& payload);
  void broker_loop();
  bool connect_broker();
  void writer_loop();
  /// The next batch from the spool, once it is full or its oldest record
  /// has waited `linger`; empty when the writer must end.
  std::vector<SpooledMessage> next_batch();
  /// Tells waiters that the spool changed (under mutex_, so none misses it).
  void spool_changed();
  /// Waits `backoff` before a database retry; false when the writer must end
  /// (stopping, and nothing left to store or past the grace).
  bool writer_wait(std::chrono::milliseconds backoff, bool have_batch);

  SinkOptions options_;
  CommitHook on_commit_;
  std::unique_ptr<Spool> spool_;  // before client_: paho's callback writes to it
  std::unique_ptr<mqtt::async_client> client_;

  mutable std::mutex mutex_;  // guards the flags below; the spool's changes are signalled under it
  std::condition_variable queue_changed_, wake_;
  bool stopping_ = false;      ///< no more broker connects
  bool input_closed_ = false;  ///< the broker is disconnected: drain and end
  bool broker_lost_ = false;
  std::string last_broker_error_;  ///< the broker thread's own
  std::string broker_error_;       ///< the same for stats(), under mutex_
  std::mutex tls_mutex_;           ///< paho's thread sets tls_error_ during a connect
  std::string tls_error_;
  std::chrono::steady_clock::time_point writer_deadline_{};  ///< for an unreachable db at stop

  std::atomic<long> received_{0}, inserted_{0}, duplicates_{0}, documents_{0}, bad_{0}, batches_{0},
      db_errors_{0}, broker_errors_{0}, spool_errors_{0};
  std::atomic<bool> broker_connected_{false}, database_connected_{false};
  std::atomic<double> last_commit_s_{0.0};
  server::LatencySummary commit_latency_;
  server::LatencySummary record_latency_;  ///< received to committed

  std::thread broker_thread_, writer_thread_;
  std::unique_ptr<MetricsListener> metrics_;
  bool stopped_ = false;
};

}  // namespace pickcell::plant
