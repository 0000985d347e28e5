#include "pickcell/server/plant/mqtt_publisher.hpp"

#include <mqtt/async_client.h>
#include <spdlog/spdlog.h>

#include <chrono>
#include <deque>

#include "pickcell/core/utc_time.hpp"
#include "pickcell/db/trial_store.hpp"
#include "pickcell/server/api/api.hpp"
#include "pickcell/server/plant/oee_report.hpp"

namespace pickcell::server {

using json = nlohmann::json;
using Clock = std::chrono::steady_clock;

namespace {

constexpr int kQos = 1;
constexpr auto kAckTimeout = std::chrono::seconds(5);
constexpr auto kConnectTimeout = std::chrono::seconds(5);
constexpr int kOutboxBatch = 64;  ///< rows in flight at once
constexpr double kLoopPeriodS = 0.05;
constexpr double kTagsPeriodS = 1.0;
constexpr double kTagsRefreshS = 60.0;
constexpr double kOeePeriodS = 60.0;
/// A trial no subscriber took is offered again after this.
constexpr double kNoSubscriberRetryS = 0.2;

/// The broker's refusal in words: MQTT 3.1.1 CONNACK codes (paho passes
/// them as the return code) and MQTT 5 reason codes; else paho's failure.
std::string connect_failure(const mqtt::exception& e) {
  for (const int code : {e.get_reason_code(), e.get_return_code()}) {
    switch (code) {
      case 1:
      case 132:
        return "the broker refused the protocol version";
      case 2:
      case 133:
        return "the broker refused the client id";
      case 3:
      case 136:
        return "the broker is unavailable";
      case 4:
      case 134:
        return "the broker refused the user name or password";
      case 5:
      case 135:
        return "the broker refused the connection: not authorized (check the user name and "
               "password)";
      default:
        break;
    }
  }
  if (e.get_return_code() == MQTTASYNC_FAILURE)
    return "no connection (the broker is unreachable, or the TLS handshake failed)";
  // The code, not paho's text: the status is shown to clients.
  return "the connection failed (paho code " + std::to_string(e.get_return_code()) + ")";
}

/// What a TLS failure means, in words (the library's own text goes to the
/// log only): paho reports OpenSSL's error queue through the handler.
std::string tls_failure(const std::string& library_text) {
  if (library_text.find("certificate verify failed") != std::string::npos ||
      library_text.find("unable to get") != std::string::npos) {
    return "the TLS handshake failed: the broker's certificate is not trusted (it is not signed "
           "by the CA in ca_file, or not issued for this host)";
  }
  if (library_text.find("wrong version number") != std::string::npos ||
      library_text.find("packet length too long") != std::string::npos)
    return "the TLS handshake failed: the broker does not speak TLS on that port";
  return "the TLS handshake failed";
}

json state_json(PackmlState state) {
  return {{"state", std::string(to_string(state))},
          {"Status.StateCurrent", plant::packml_state_number(state)},
          {"at_utc", utc_now()}};
}

}  // namespace

MqttPublisher::MqttPublisher(MqttConfig config, std::string password, std::filesystem::path db,
                             std::vector<plant::Shift> shifts,
                             std::function<plant::PackTags()> tags)
    : config_(std::move(config)),
      password_(std::move(password)),
      db_(std::move(db)),
      shifts_(std::move(shifts)),
      tags_(std::move(tags)) {}

MqttPublisher::~MqttPublisher() { stop(0.0); }

void MqttPublisher::start() {
  if (thread_.joinable()) return;
  thread_ = std::thread([this] {
    try {
      run();
    } catch (const std::exception& e) {
      // Last resort: the cell goes on without its broker.
      spdlog::error("mqtt: the publisher stopped: {}", e.what());
    }
  });
}

void MqttPublisher::stop(double drain_s) {
  {
    std::lock_guard lock(mutex_);
    if (stopping_ && !thread_.joinable()) return;
    stopping_ = true;
    drain_s_ = drain_s;
  }
  wake_.notify_all();
  if (thread_.joinable()) thread_.join();
}

MqttPublisherStatus MqttPublisher::status() const {
  std::lock_guard lock(mutex_);
  return status_;
}

bool MqttPublisher::pause(double s) {
  std::unique_lock lock(mutex_);
  wake_.wait_for(lock, std::chrono::duration<double>(s), [&] { return stopping_; });
  return !stopping_;
}

void MqttPublisher::run() {
  // Its own connection: the store is one per thread.
  db::TrialStore store(db_);
  const std::string prefix = config_.topic_prefix();
  const std::string cell =
      config_.site + "/" + config_.area + "/" + config_.line + "/" + config_.cell;
  // MQTT 5: its PUBACK says when no subscriber took a message (below).
  mqtt::async_client client(config_.uri, config_.client_id, mqtt::create_options(MQTTVERSION_5));

  mqtt::connect_options options;
  options.set_mqtt_version(MQTTVERSION_5);
  options.set_clean_start(true);  // the outbox, not the broker's session, keeps what is unsent
  options.set_keep_alive_interval(std::chrono::seconds(10));
  options.set_connect_timeout(kConnectTimeout);
  options.set_will(mqtt::will_options(prefix + "state", json{{"state", "offline"}}.dump(), kQos,
                                      /*retained=*/true));
  if (!config_.username.empty()) {
    options.set_user_name(config_.username);
    options.set_password(password_);
  }
  // Set by paho's thread during a connection attempt, read after it.
  std::mutex tls_mutex;
  std::string tls_error;
  if (config_.tls()) {
    mqtt::ssl_options ssl;
    if (!config_.ca_file.empty()) ssl.set_trust_store(config_.ca_file.string());
    ssl.set_enable_server_cert_auth(true);
    ssl.set_verify(true);
    ssl.set_error_handler([&tls_error, &tls_mutex](const std::string& text) {
      std::lock_guard lock(tls_mutex);
      if (tls_error.empty()) tls_error = text;
    });
    options.set_ssl(std::move(ssl));
  }

  double backoff_s = 0.5;
  std::string last_logged;
  std::optional<PackmlState> published_state;
  std::string published_tags;
  Clock::time_point tags_at{}, tags_sent_at{}, oee_at{};

  auto stopping = [&] {
    std::lock_guard lock(mutex_);
    return stopping_;
  };
  auto publish = [&](const std::string& topic, const std::string& payload, bool retained) {
    return client.publish(prefix + topic, payload.data(), payload.size(), kQos, retained);
  };
  auto publish_oee = [&] {
    const plant::UtcMs now = utc_now_ms();
    const plant::UtcMs from = plant::day_start(now);
    const auto grouping = shifts_.empty() ? plant::OeeGrouping::kDay : plant::OeeGrouping::kShift;
    const auto rows = oee_report(store, shifts_, from, now, grouping, now);
    json doc = oee_json(rows, shifts_.empty() ? "day" : "shift", from, now, shifts_);
    doc["cell"] = cell;
    publish("oee", doc.dump(), true);
  };

  while (!stopping()) {
    // Connect, backing off while the broker is away.
    try {
      {
        std::lock_guard lock(tls_mutex);
        tls_error.clear();
      }
      client.connect(options)->wait_for(kConnectTimeout + std::chrono::seconds(1));
      if (!client.is_connected()) throw mqtt::exception(MQTTASYNC_FAILURE);
    } catch (const mqtt::exception& e) {
      std::string why = connect_failure(e);
      std::string library_text;
      {
        std::lock_guard lock(tls_mutex);
        library_text = tls_error;
      }
      if (!library_text.empty()) why = tls_failure(library_text);
      {
        std::lock_guard lock(mutex_);
        status_.connected = false;
        ++status_.connection_failures;
        status_.last_error = why;
        status_.pending = store.outbox_pending_count();
      }
      if (why != last_logged) {
        spdlog::warn("mqtt: cannot connect to {}: {}{}; retrying (up to every {} s)", config_.uri,
                     why, library_text.empty() ? "" : " (" + library_text + ")",
                     config_.reconnect_max_s);
        last_logged = why;
      }
      if (!pause(backoff_s)) break;
      backoff_s = std::min(backoff_s * 2.0, config_.reconnect_max_s);
      continue;
    }
    spdlog::info("mqtt: connected to {} as {}, publishing under {}", config_.uri, config_.client_id,
                 prefix);
    last_logged.clear();
    backoff_s = 0.5;
    {
      std::lock_guard lock(mutex_);
      status_.connected = true;
    }
    published_state.reset();
    published_tags.clear();
    oee_at = {};
    try {
      for (;;) {
        const bool stop_now = stopping();
        const plant::PackTags tags = tags_();
        if (published_state != tags.state) {
          publish("state", state_json(tags.state).dump(), true);
          published_state = tags.state;
        }
        const auto now = Clock::now();
        if (now - tags_at >= std::chrono::duration<double>(kTagsPeriodS)) {
          json doc = plant::pack_tags_json(tags);
          doc["cell"] = cell;
          // The state times grow by themselves; the tags changed when
          // anything else did (and once a minute the times are refreshed).
          json counted = doc;
          counted.erase("Admin.StateTimeSeconds");
          std::string text = counted.dump();
          if (text != published_tags ||
              now - tags_sent_at >= std::chrono::duration<double>(kTagsRefreshS)) {
            publish("tags", doc.dump(), true);
            published_tags = std::move(text);
            tags_sent_at = now;
          }
          tags_at = now;
        }
        if (oee_at == Clock::time_point{} ||
            now - oee_at >= std::chrono::duration<double>(kOeePeriodS)) {
          publish_oee();
          oee_at = now;
        }
        // The outbox, in order: a batch in flight, each row marked on its PUBACK.
        const auto rows = store.outbox_pending(kOutboxBatch);
        std::deque<std::pair<std::int64_t, mqtt::delivery_token_ptr>> in_flight;
        for (const db::OutboxEntry& row : rows) {
          const auto detail = store.trial(row.trial_id);
          json doc = detail ? trial_detail_json(*detail, false) : json{{"id", row.trial_id}};
          doc["cell"] = cell;
          doc["trial_id"] = row.trial_id;
          in_flight.emplace_back(
              row.id, publish("trial/" + std::to_string(row.trial_id), doc.dump(), false));
        }
        // The acknowledged prefix is marked in one transaction (one fsync
        // for the batch), also when a later PUBACK does not come.
        std::vector<std::int64_t> acked;
        const auto mark_acked = [&] {
          store.mark_outbox_sent(acked);
          std::lock_guard lock(mutex_);
          status_.trials_sent += static_cast<std::int64_t>(acked.size());
        };
        bool unsubscribed = false;
        try {
          try {
            for (auto& [id, token] : in_flight) {
              if (!token->wait_for(kAckTimeout)) throw mqtt::exception(MQTTASYNC_FAILURE);
              acked.push_back(id);
            }
          } catch (const mqtt::exception& e) {
            // "No matching subscribers": the broker took the trial and gave
            // it to nobody (no sink subscribed yet, or its subscriptions lost
            // in a restart). Not sent: it stays in the outbox and is tried
            // again, with the rows after it (a copy of one that did arrive
            // meanwhile is a duplicate, which the sink skips).
            if (e.get_reason_code() != mqtt::ReasonCode::NO_MATCHING_SUBSCRIBERS) throw;
            unsubscribed = true;
          }
        } catch (...) {
          mark_acked();
          throw;
        }
        mark_acked();
        if (unsubscribed && !stop_now) {
          {
            std::lock_guard lock(mutex_);
            status_.last_error =
                "no subscriber takes the trials (is a plant sink subscribed?); they wait in the "
                "outbox";
          }
          if (last_logged != "unsubscribed") {
            spdlog::warn("mqtt: {} has no subscriber for the trials; they wait in the outbox",
                         config_.uri);
            last_logged = "unsubscribed";
          }
          pause(kNoSubscriberRetryS);  // the next pass sees a stop
          continue;
        }
        if (last_logged == "unsubscribed") last_logged.clear();
        {
          std::lock_guard lock(mutex_);
          status_.pending = store.outbox_pending_count();
        }
        if (stop_now) {
          // Stopping: drain what is left for a while, then say offline.
          // A refusal (no subscriber, a lost connection) ends the drain: the
          // rest stays in the outbox for the next start.
          const auto deadline = Clock::now() + std::chrono::duration<double>(drain_s_);
          try {
            while (Clock::now() < deadline) {
              const auto rest = store.outbox_pending(kOutboxBatch);
              if (rest.empty()) break;
              for (const db::OutboxEntry& row : rest) {
                const auto detail = store.trial(row.trial_id);
                json doc = detail ? trial_detail_json(*detail, false) : json{{"id", row.trial_id}};
                doc["cell"] = cell;
                doc["trial_id"] = row.trial_id;
                if (publish("trial/" + std::to_string(row.trial_id), doc.dump(), false)
                        ->wait_for(kAckTimeout))
                  store.mark_outbox_sent({row.id});
              }
            }
          } catch (const mqtt::exception&) {
          }
          try {
            // Retained: kept by the broker whether or not anyone listens now.
            publish("state", json{{"state", "offline"}, {"at_utc", utc_now()}}.dump(), true)
                ->wait_for(kAckTimeout);
          } catch (const mqtt::exception&) {
          }
          client.disconnect()->wait_for(kAckTimeout);
          std::lock_guard lock(mutex_);
          status_.connected = false;
          return;
        }
        if (!client.is_connected()) throw mqtt::exception(MQTTASYNC_DISCONNECTED);
        if (rows.empty() && !pause(kLoopPeriodS)) continue;  // the next pass sees stopping
      }
    } catch (const std::exception& e) {
      spdlog::warn("mqtt: lost the connection to {} ({}); the outbox keeps the unsent trials",
                   config_.uri, e.what());
      std::lock_guard lock(mutex_);
      status_.connected = false;
      status_.last_error = "the connection was lost";
    }
    try {
      if (client.is_connected()) client.disconnect()->wait_for(std::chrono::seconds(1));
    } catch (const mqtt::exception&) {
    }
    if (!pause(backoff_s)) break;
  }
}

}  // namespace pickcell::server
