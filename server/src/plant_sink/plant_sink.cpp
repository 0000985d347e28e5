// The sink's threads: the broker supervisor, the writer, /metrics.

#include "pickcell/server/plant_sink/plant_sink.hpp"

#include <mqtt/async_client.h>
#include <pthread.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <sstream>

#include "pickcell/core/errors.hpp"
#include "pickcell/core/text_input.hpp"
#include "pickcell/server/plant/broker_address.hpp"
#include "pickcell/server/plant/tls_failure.hpp"
#include "pickcell/server/plant_sink/metrics_listener.hpp"

namespace pickcell::plant {

namespace {

using Clock = std::chrono::steady_clock;

constexpr auto kBrokerTimeout = std::chrono::seconds(2);

std::int64_t unix_ms_now() {
  return std::chrono::duration_cast<std::chrono::milliseconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

std::string seconds_text(std::chrono::milliseconds d) {
  std::ostringstream out;
  out.precision(2);
  out << std::fixed << d.count() / 1000.0 << " s";
  return out.str();
}

// paho's codes in words an operator can act on; `tls_text` is OpenSSL's
// (for the log only).
std::string broker_failure(const mqtt::exception& e, const std::string& tls_text,
                           const std::string& uri, bool connected) {
  if (!tls_text.empty()) {
    switch (server::classify_tls_failure(tls_text)) {
      case server::TlsFailure::kUntrusted:
        return "failed the TLS handshake: its certificate is not trusted (not signed by the CA "
               "of --mqtt-ca, or not issued for this host)";
      case server::TlsFailure::kNotTls:
        return "failed the TLS handshake: the broker does not speak TLS on that port";
      case server::TlsFailure::kClosedInHandshake:
        return "failed the TLS handshake: the port closed the connection in it " +
               std::string(server::kPlainListenerHint);
      case server::TlsFailure::kOther:
        break;
    }
    return "failed the TLS handshake";
  }
  const int reason = e.get_reason_code();
  if (reason == mqtt::ReasonCode::BAD_USER_NAME_OR_PASSWORD ||
      reason == mqtt::ReasonCode::NOT_AUTHORIZED || e.get_return_code() == 4 ||
      e.get_return_code() == 5)
    return "the broker refused our credentials";
  if (reason == mqtt::ReasonCode::SHARED_SUBSCRIPTIONS_NOT_SUPPORTED)
    return "the broker does not support shared subscriptions (MQTT 5 $share)";
  if (e.get_return_code() == MQTTASYNC_FAILURE || e.get_return_code() == -1) {
    // The connect went through; what came after it did not (the subscriptions).
    if (connected) return "connected, but " + printable(e.get_message(), 160);
    // No answer, and OpenSSL said nothing (a plain listener closes on a TLS
    // hello without a TLS alert): whether anything listens tells the two apart.
    return server::silent_connect_failure(server::broker_address(uri), kBrokerTimeout / 2);
  }
  return "refused the connection (" +
         printable(e.get_message().empty() ? e.what() : e.get_message(), 120) + ")";
}

}  // namespace

PlantSink::PlantSink(SinkOptions options, CommitHook on_commit)
    : options_(std::move(options)), on_commit_(std::move(on_commit)) {
  spool_ = std::make_unique<Spool>(options_.spool, options_.spool_sync);
  // What SQLite has in force, read back: the durability the operator asked for.
  spdlog::info("plant-sink: spool {}, synchronous={}", printable(options_.spool.string(), 256),
               spool_->synchronous());
  if (const long held = spool_->size(); held > 0)
    spdlog::info("plant-sink: spool {} holds {} record(s) received before; storing them first",
                 printable(options_.spool.string(), 256), held);
  if (options_.metrics_port >= 0)
    metrics_ = std::make_unique<MetricsListener>(options_.metrics_host,
                                                 static_cast<unsigned short>(options_.metrics_port),
                                                 [this] { return metrics_text(); });
  client_ = std::make_unique<mqtt::async_client>(options_.mqtt_uri, options_.client_id,
                                                 mqtt::create_options(MQTTVERSION_5));
  client_->set_message_callback(
      [this](mqtt::const_message_ptr m) { on_message(m->get_topic(), m->get_payload_str()); });
  auto lost = [this] {
    {
      std::lock_guard lock(mutex_);
      broker_lost_ = true;
      broker_connected_ = false;
    }
    wake_.notify_all();
  };
  client_->set_connection_lost_handler([lost](const std::string&) { lost(); });
  client_->set_disconnected_handler([lost](const mqtt::properties&, mqtt::ReasonCode) { lost(); });
  writer_thread_ = std::thread([this] { writer_loop(); });
  broker_thread_ = std::thread([this] { broker_loop(); });
}

PlantSink::~PlantSink() { stop(); }

unsigned short PlantSink::metrics_port() const { return metrics_ ? metrics_->port() : 0; }

void PlantSink::stop(std::chrono::milliseconds grace) {
  if (stopped_) return;
  stopped_ = true;
  spdlog::debug("plant-sink {}: stopping", options_.client_id);
  {
    std::lock_guard lock(mutex_);
    stopping_ = true;
  }
  wake_.notify_all();
  broker_thread_.join();
  // Stop the flow first, then commit what came. The writer keeps draining
  // meanwhile, so a delivery waiting on a full spool is let through.
  try {
    if (client_->is_connected())
      client_->disconnect(std::chrono::seconds(1))->wait_for(kBrokerTimeout);
  } catch (const mqtt::exception&) {
  }
  broker_connected_ = false;
  {
    std::lock_guard lock(mutex_);
    input_closed_ = true;
    writer_deadline_ = Clock::now() + grace;
  }
  queue_changed_.notify_all();
  wake_.notify_all();
  writer_thread_.join();
  if (const long left = spool_->size(); left > 0)
    spdlog::warn(
        "plant-sink: {} received record(s) not stored yet stay in the spool {}; the next "
        "start stores them",
        left, printable(options_.spool.string(), 256));
  metrics_.reset();
  spdlog::debug("plant-sink {}: stopped", options_.client_id);
}

void PlantSink::spool_changed() {
  { std::lock_guard lock(mutex_); }
  queue_changed_.notify_all();
}

void PlantSink::on_message(const std::string& topic, const std::string& payload) {
  // paho's receive thread: paho sends this message's PUBACK when this
  // returns, so it returns with the record committed to the spool. A full
  // spool holds the thread: the broker keeps the rest.
  {
    std::unique_lock lock(mutex_);
    queue_changed_.wait(lock, [&] { return spool_->size() < options_.queue || input_closed_; });
  }
  const std::int64_t at = unix_ms_now();
  auto backoff = options_.backoff_min;
  while (true) {
    try {
      spool_->append(topic, payload, at);
      break;
    } catch (const IoError& e) {
      ++spool_errors_;
      std::unique_lock lock(mutex_);
      if (input_closed_) {
        // Stopping, disconnected: the PUBACK most likely has no socket left
        // to go out on, and then the broker delivers the record again.
        spdlog::error("plant-sink: {}; stopping with one received record not kept", e.what());
        return;
      }
      spdlog::warn("plant-sink: {}; the broker waits meanwhile, retrying in {}", e.what(),
                   seconds_text(backoff));
      wake_.wait_for(lock, backoff, [&] { return input_closed_; });
      backoff = std::min(backoff * 2, options_.backoff_max);
    }
  }
  ++received_;
  spool_changed();
}

bool PlantSink::connect_broker() {
  const std::string shared = "$share/" + options_.group + "/pickcell/+/+/+/+/trial/#";
  try {
    auto builder =
        mqtt::connect_options_builder()
            .mqtt_version(MQTTVERSION_5)
            .clean_start(false)
            .properties({mqtt::property(mqtt::property::SESSION_EXPIRY_INTERVAL,
                                        static_cast<int32_t>(std::min<long long>(
                                            options_.session_expiry.count(), 0x7fffffff)))})
            .keep_alive_interval(std::chrono::seconds(10))
            .connect_timeout(kBrokerTimeout)
            .automatic_reconnect(false);
    {
      std::lock_guard lock(tls_mutex_);
      tls_error_.clear();
    }
    if (options_.mqtt_uri.rfind("ssl://", 0) == 0) {
      mqtt::ssl_options ssl;
      if (!options_.mqtt_ca_file.empty()) ssl.set_trust_store(options_.mqtt_ca_file.string());
      ssl.set_enable_server_cert_auth(true);
      ssl.set_verify(true);
      ssl.set_error_handler([this](const std::string& text) {
        std::lock_guard lock(tls_mutex_);
        if (tls_error_.empty()) tls_error_ = text;
      });
      builder.ssl(std::move(ssl));
    }
    auto token = client_->connect(builder.finalize());
    if (!token->wait_for(kBrokerTimeout + std::chrono::seconds(1)))
      throw mqtt::exception(MQTTASYNC_FAILURE, "no answer");
    const bool session_present = token->get_connect_response().is_session_present();
    // The session keeps the subscriptions, but subscribing again is harmless
    // and covers a session the broker dropped.
    for (const std::string& filter :
         {shared, std::string("pickcell/+/+/+/+/oee"), std::string("pickcell/+/+/+/+/state")}) {
      auto sub = client_->subscribe(filter, 1);
      if (!sub->wait_for(kBrokerTimeout)) throw mqtt::exception(MQTTASYNC_FAILURE, "no SUBACK");
      const mqtt::subscribe_response response = sub->get_subscribe_response();
      for (const auto rc : response.get_reason_codes())
        if (rc >= mqtt::ReasonCode::UNSPECIFIED_ERROR)
          throw mqtt::exception(MQTTASYNC_FAILURE, rc, "subscription refused: " + filter);
    }
    {
      std::lock_guard lock(mutex_);
      broker_lost_ = false;
      broker_connected_ = true;
      broker_error_.clear();
    }
    spdlog::info("plant-sink: connected to {} as {} ({}), subscribed to {}", options_.mqtt_uri,
                 options_.client_id, session_present ? "session resumed" : "new session", shared);
    return true;
  } catch (const mqtt::exception& e) {
    const bool connected = client_->is_connected();
    try {
      if (connected) client_->disconnect()->wait_for(kBrokerTimeout);
    } catch (const mqtt::exception&) {
    }
    std::string tls_text;
    {
      std::lock_guard lock(tls_mutex_);
      tls_text = tls_error_;
    }
    last_broker_error_ = broker_failure(e, tls_text, options_.mqtt_uri, connected);
    if (!tls_text.empty()) spdlog::debug("plant-sink: TLS: {}", printable(tls_text, 300));
    {
      std::lock_guard lock(mutex_);
      broker_error_ = last_broker_error_;
    }
    ++broker_errors_;  // after its reason, so that a reader of the count finds the reason
    return false;
  }
}

void PlantSink::broker_loop() {
  pthread_setname_np(pthread_self(), "sink-broker");  // for `top -H`
  auto backoff = options_.backoff_min;
  std::unique_lock lock(mutex_);
  while (!stopping_) {
    if (!broker_connected_) {
      lock.unlock();
      const bool ok = connect_broker();
      lock.lock();
      if (ok) {
        backoff = options_.backoff_min;
        continue;
      }
      if (stopping_) break;
      spdlog::warn("plant-sink: broker {} {}; retrying in {}", options_.mqtt_uri,
                   last_broker_error_, seconds_text(backoff));
      wake_.wait_for(lock, backoff, [&] { return stopping_; });
      backoff = std::min(backoff * 2, options_.backoff_max);
    } else {
      wake_.wait(lock, [&] { return stopping_ || broker_lost_; });
      if (broker_lost_ && !stopping_) {
        broker_lost_ = false;
        spdlog::warn("plant-sink: connection to the broker {} lost; reconnecting",
                     options_.mqtt_uri);
      }
    }
  }
}

std::vector<SpooledMessage> PlantSink::next_batch() {
  {
    std::unique_lock lock(mutex_);
    queue_changed_.wait(lock, [&] { return spool_->size() > 0 || input_closed_; });
    if (spool_->size() == 0) return {};
  }
  // The oldest record waits `linger` at most from its arrival (a record
  // spooled before a restart is overdue at once). Wall clock, bounded by
  // `linger`, so a clock step cannot hold a batch.
  const std::int64_t oldest = spool_->oldest_received_unix_ms();
  const auto wait = std::chrono::milliseconds(std::clamp<std::int64_t>(
      oldest + options_.linger.count() - unix_ms_now(), 0, options_.linger.count()));
  {
    std::unique_lock lock(mutex_);
    queue_changed_.wait_for(lock, wait,
                            [&] { return spool_->size() >= options_.batch || input_closed_; });
  }
  return spool_->front(options_.batch);
}

bool PlantSink::writer_wait(std::chrono::milliseconds backoff, bool have_batch) {
  std::unique_lock lock(mutex_);
  if (input_closed_) {
    if (!have_batch && spool_->size() == 0) return false;
    const auto now = Clock::now();
    if (now >= writer_deadline_) return false;
    wake_.wait_for(lock, std::min<Clock::duration>(backoff, writer_deadline_ - now));
    return true;
  }
  wake_.wait_for(lock, backoff, [&] { return input_closed_; });
  return true;
}

void PlantSink::writer_loop() {
  pthread_setname_np(pthread_self(), "sink-writer");
  PostgresWriter db(options_.postgres);
  auto backoff = options_.backoff_min;
  auto fail = [&](const IoError& e) {
    ++db_errors_;
    const bool was = database_connected_.exchange(false);
    if (was || db_errors_ == 1 || backoff >= options_.backoff_max)
      spdlog::warn("plant-sink: {}; retrying in {}", e.what(), seconds_text(backoff));
  };
  Clock::time_point last_bad_log{};
  long bad_unlogged = 0;
  while (true) {
    if (!db.connected()) {
      try {
        db.connect();
        database_connected_ = true;
        backoff = options_.backoff_min;
        spdlog::info("plant-sink: connected to the database");
      } catch (const IoError& e) {
        fail(e);
        if (!writer_wait(backoff, false)) break;
        backoff = std::min(backoff * 2, options_.backoff_max);
        continue;
      }
    }
    std::vector<SpooledMessage> spooled;
    try {
      spooled = next_batch();
    } catch (const IoError& e) {
      ++spool_errors_;
      spdlog::warn("plant-sink: {}; retrying in {}", e.what(), seconds_text(backoff));
      if (!writer_wait(backoff, true)) break;
      backoff = std::min(backoff * 2, options_.backoff_max);
      continue;
    }
    if (spooled.empty()) break;
    std::vector<ReceivedMessage> batch;
    batch.reserve(spooled.size());
    const auto steady_now = Clock::now();
    const std::int64_t unix_now = unix_ms_now();
    for (SpooledMessage& m : spooled) {
      PlantMessage parsed = parse_plant_message(m.topic, m.payload);
      if (const auto* b = std::get_if<BadMessage>(&parsed)) {
        // One line a second at most: a flood of bad messages must not
        // become a flood of log lines.
        ++bad_unlogged;
        if (Clock::now() - last_bad_log > std::chrono::seconds(1)) {
          spdlog::warn("plant-sink: dropped {} bad message(s); the last on \"{}\": {}",
                       bad_unlogged, printable(m.topic, 160), printable(b->detail, 200));
          bad_unlogged = 0;
          last_bad_log = Clock::now();
        }
      }
      const auto received = steady_now - std::chrono::milliseconds(std::max<std::int64_t>(
                                             0, unix_now - m.received_unix_ms));
      batch.push_back({std::move(m.topic), std::move(m.payload), std::move(parsed), received});
    }
    const std::int64_t last_id = spooled.back().id;
    spooled.clear();
    bool committed = false;
    while (!committed) {
      try {
        const auto t0 = Clock::now();
        const BatchResult r = db.write(batch);
        const auto t1 = Clock::now();
        committed = true;
        database_connected_ = true;
        backoff = options_.backoff_min;
        const double seconds = std::chrono::duration<double>(t1 - t0).count();
        inserted_ += r.inserted;
        duplicates_ += r.duplicates;
        documents_ += r.documents;
        bad_ += r.dead_letters;
        ++batches_;
        last_commit_s_ = seconds;
        commit_latency_.record(seconds);
        for (const auto& m : batch)
          record_latency_.record(std::chrono::duration<double>(t1 - m.received).count());
        if (on_commit_) on_commit_(r.committed_trials);
      } catch (const IoError& e) {
        fail(e);
        if (!writer_wait(backoff, true)) return;  // stop() names what stays in the spool
        backoff = std::min(backoff * 2, options_.backoff_max);
      }
    }
    // Committed: out of the spool. Should that fail, the batch is written
    // again later, which ON CONFLICT makes harmless.
    while (true) {
      try {
        spool_->remove_through(last_id);
        break;
      } catch (const IoError& e) {
        ++spool_errors_;
        spdlog::warn("plant-sink: {}; retrying in {}", e.what(), seconds_text(backoff));
        if (!writer_wait(backoff, true)) return;
        backoff = std::min(backoff * 2, options_.backoff_max);
      }
    }
    spool_changed();
  }
}

SinkStats PlantSink::stats() const {
  SinkStats s;
  s.received = received_;
  s.inserted = inserted_;
  s.duplicates = duplicates_;
  s.documents = documents_;
  s.bad = bad_;
  s.batches = batches_;
  s.db_errors = db_errors_;
  s.broker_errors = broker_errors_;
  s.queued = spool_->size();
  s.spool_errors = spool_errors_;
  {
    std::lock_guard lock(mutex_);
    s.broker_error = broker_error_;
  }
  s.broker_connected = broker_connected_;
  s.database_connected = database_connected_;
  s.last_commit_s = last_commit_s_;
  return s;
}

std::string PlantSink::metrics_text() const {
  const SinkStats s = stats();
  std::ostringstream out;
  auto counter = [&](const char* name, const char* help, long value) {
    out << "# HELP " << name << " " << help << "\n# TYPE " << name << " counter\n"
        << name << " " << value << "\n";
  };
  counter("pickcell_sink_messages_received_total", "Messages taken from the broker.", s.received);
  counter("pickcell_sink_rows_inserted_total", "Trial rows committed new.", s.inserted);
  counter("pickcell_sink_duplicates_total", "Trial records already stored (replays).",
          s.duplicates);
  counter("pickcell_sink_documents_total", "oee and state documents stored.", s.documents);
  counter("pickcell_sink_bad_payloads_total",
          "Messages dropped into plant_dead_letters (bad topic, JSON or fields).", s.bad);
  counter("pickcell_sink_batches_total", "Committed transactions.", s.batches);
  out << "# HELP pickcell_sink_connection_errors_total Failed connects and lost connections.\n"
         "# TYPE pickcell_sink_connection_errors_total counter\n"
      << "pickcell_sink_connection_errors_total{side=\"broker\"} " << s.broker_errors << "\n"
      << "pickcell_sink_connection_errors_total{side=\"database\"} " << s.db_errors << "\n";
  out << "# HELP pickcell_sink_connected 1 while the side is connected.\n"
         "# TYPE pickcell_sink_connected gauge\n"
      << "pickcell_sink_connected{side=\"broker\"} " << (s.broker_connected ? 1 : 0) << "\n"
      << "pickcell_sink_connected{side=\"database\"} " << (s.database_connected ? 1 : 0) << "\n";
  counter("pickcell_sink_spool_errors_total",
          "Failed spool writes and reads (disk full, I/O); a failed write is retried.",
          s.spool_errors);
  out << "# HELP pickcell_sink_queue_depth Received records not yet committed (in the spool).\n"
         "# TYPE pickcell_sink_queue_depth gauge\n"
      << "pickcell_sink_queue_depth " << s.queued << "\n";
  out << "# HELP pickcell_sink_last_commit_seconds The last batch's transaction time.\n"
         "# TYPE pickcell_sink_last_commit_seconds gauge\n"
      << "pickcell_sink_last_commit_seconds " << s.last_commit_s << "\n";
  server::write_prometheus_summary(out, "pickcell_sink_commit_seconds",
                                   "Batch transaction time; quantiles over the last 1024.",
                                   commit_latency_.snapshot());
  server::write_prometheus_summary(
      out, "pickcell_sink_record_seconds",
      "From a record's arrival to its batch's commit; quantiles over the last 1024.",
      record_latency_.snapshot());
  return out.str();
}

}  // namespace pickcell::plant
