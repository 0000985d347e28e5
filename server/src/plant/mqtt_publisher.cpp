#include "pickcell/server/plant/mqtt_publisher.hpp"

#include <pthread.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <chrono>
#include <ctime>
#include <deque>
#include <unordered_map>

#include "mosquitto_connection.hpp"
#include "pickcell/core/errors.hpp"
#include "pickcell/core/utc_time.hpp"
#include "pickcell/db/trial_store.hpp"
#include "pickcell/server/api/api.hpp"
#include "pickcell/server/plant/oee_report.hpp"

namespace pickcell::server {

using json = nlohmann::json;
using Clock = std::chrono::steady_clock;

namespace {

constexpr auto kAckTimeout = std::chrono::seconds(5);
constexpr auto kConnectTimeout = std::chrono::seconds(5);
/// Trials published and not yet acknowledged at most: the broker's PUBACKs
/// come back while the next ones go out (one round trip per window, not per
/// batch).
constexpr std::size_t kWindow = 512;
/// Outbox rows read in one query.
constexpr int kReadBatch = 128;
/// Acknowledged rows marked sent in one transaction at most, and the longest
/// an acknowledged row waits for its mark (a lost mark only sends it again;
/// each mark waits for the store's write lock, which the cell's trial writer
/// holds through its fsyncs, so they are few).
constexpr std::size_t kMarkBatch = 256;
constexpr auto kMarkDelay = std::chrono::milliseconds(250);
constexpr auto kIdleMarkDelay = std::chrono::milliseconds(20);  ///< all sent: mark soon
/// The unsent rows are counted (for the status) this often, and at most 1%
/// of the time: the count reads every unsent row, 8 to 11 ms at 100 000
/// after a long outage.
constexpr auto kPendingCountPeriod = std::chrono::milliseconds(200);
constexpr int kPendingCountShare = 100;
/// The wait when nothing is in flight.
constexpr auto kIdleLoopPeriod = std::chrono::milliseconds(50);
/// The wait for PUBACKs while trials are in flight: a PUBACK ends it at once
/// (the socket is readable); it bounds only how soon new outbox rows are read
/// meanwhile. At 2 ms, 50 publishers waiting on a slow broker spent a quarter
/// of their CPU turning the loop.
constexpr auto kInFlightLoopPeriod = std::chrono::milliseconds(20);
constexpr double kTagsPeriodS = 1.0;
constexpr double kTagsRefreshS = 60.0;
constexpr double kOeePeriodS = 60.0;
/// A trial no subscriber took is offered again after this.
constexpr double kNoSubscriberRetryS = 0.2;
/// MQTT 5 PUBACK reason code: the broker took the message and gave it to nobody.
constexpr int kNoMatchingSubscribers = 0x10;

/// A PUBACK that promises delivery: success, not "no matching subscribers"
/// nor a refusal (>= 0x80, e.g. not authorized).
bool delivered(int reason_code) {
  return reason_code < 0x80 && reason_code != kNoMatchingSubscribers;
}

/// This thread's CPU time: what a step costs, whatever the other threads do.
double thread_cpu_s() {
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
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
    pthread_setname_np(pthread_self(), "pickcell-mqtt");  // for `top -H`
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
  const std::string will = json{{"state", "offline"}}.dump();

  double backoff_s = 0.5;
  std::string last_logged;
  std::optional<PackmlState> published_state;
  std::string published_tags;
  Clock::time_point tags_at{}, tags_sent_at{}, oee_at{};

  auto stopping = [&] {
    std::lock_guard lock(mutex_);
    return stopping_;
  };
  Clock::duration pending_count_took{};
  auto count_pending = [&] {
    const auto t0 = Clock::now();
    const long pending = store.outbox_pending_count();
    pending_count_took = Clock::now() - t0;
    std::lock_guard lock(mutex_);
    status_.pending = pending;
  };

  while (!stopping()) {
    // A new connection each time: nothing of a lost one is sent again
    // behind the outbox's back.
    MosquittoConnection conn(config_, password_, prefix + "state", will);
    auto publish = [&](const std::string& topic, const std::string& payload, bool retained) {
      const int mid = conn.publish(prefix + topic, payload, retained);
      if (mid < 0) throw IoError("the connection was lost");
      return mid;
    };
    {
      std::string library_text;
      const std::string why = conn.connect(kConnectTimeout, library_text);
      if (!why.empty()) {
        {
          std::lock_guard lock(mutex_);
          status_.connected = false;
          ++status_.connection_failures;
          status_.last_error = why;
        }
        count_pending();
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

    // The outbox's window: rows published in order, settled in order. A row
    // is marked sent only once it and every row before it were acknowledged
    // with a PUBACK that promises delivery.
    struct InFlight {
      std::int64_t outbox_id = 0;
      int reason_code = -1;  ///< -1 until its PUBACK
      Clock::time_point sent;
    };
    std::deque<InFlight> window;
    std::unordered_map<int, InFlight*> by_mid;  // deque elements stay put at the ends
    std::int64_t queued_after = 0;              // the last row in the window
    // The store's data version when the outbox last read empty: until the
    // writer commits again there is nothing new to read (-1: read anyway).
    std::int64_t read_empty_at = -1;
    std::vector<std::int64_t> acked;
    Clock::time_point first_acked{}, pending_counted{};
    std::optional<Clock::time_point> drain_until;
    const auto mark_acked = [&] {
      if (acked.empty()) return;
      const auto t0 = Clock::now();
      store.mark_outbox_sent(acked);  // one transaction
      {
        std::lock_guard lock(mutex_);
        status_.trials_sent += static_cast<std::int64_t>(acked.size());
        status_.mark_s += std::chrono::duration<double>(Clock::now() - t0).count();  // wall: fsync
        ++status_.marks;
      }
      acked.clear();
    };
    try {
      for (;;) {
        const bool stop_now = stopping();
        if (stop_now && !drain_until)
          drain_until = Clock::now() + std::chrono::duration_cast<Clock::duration>(
                                           std::chrono::duration<double>(drain_s_));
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
          const plant::UtcMs utc = utc_now_ms();
          const plant::UtcMs from = plant::day_start(utc);
          const auto grouping =
              shifts_.empty() ? plant::OeeGrouping::kDay : plant::OeeGrouping::kShift;
          json doc = oee_json(oee_report(store, shifts_, from, utc, grouping, utc),
                              shifts_.empty() ? "day" : "shift", from, utc, shifts_);
          doc["cell"] = cell;
          publish("oee", doc.dump(), true);
          oee_at = now;
        }
        // Fill the window from the outbox, in order. The version is read
        // before the rows, so a commit between the two is read next turn.
        const std::int64_t version = store.data_version();
        bool outbox_empty = version == read_empty_at;
        while (!outbox_empty && window.size() < kWindow) {
          const int want =
              static_cast<int>(std::min<std::size_t>(kReadBatch, kWindow - window.size()));
          // The rows and their trials from one snapshot, locked once.
          db::TrialStore::ReadTransaction reading(store);
          const auto rows = store.outbox_pending(want, queued_after);
          for (const db::OutboxEntry& row : rows) {
            const double t0 = thread_cpu_s();
            const auto detail = store.trial(row.trial_id, db::TrialTraces::kSkip);
            json doc = detail ? trial_detail_json(*detail, false) : json{{"id", row.trial_id}};
            doc["cell"] = cell;
            doc["trial_id"] = row.trial_id;
            const std::string payload = doc.dump();
            const double t1 = thread_cpu_s();
            const int mid = publish("trial/" + std::to_string(row.trial_id), payload, false);
            {
              std::lock_guard lock(mutex_);
              status_.read_s += t1 - t0;
              status_.send_s += thread_cpu_s() - t1;
            }
            window.push_back({row.id, -1, Clock::now()});
            by_mid[mid] = &window.back();
            queued_after = row.id;
          }
          if (static_cast<int>(rows.size()) < want) {
            outbox_empty = true;
            read_empty_at = version;
            break;
          }
        }
        // Send and read the PUBACKs; wait a little only when there is nothing to do.
        const bool idle = window.empty();
        if (!conn.loop(idle ? kIdleLoopPeriod : kInFlightLoopPeriod))
          throw IoError("the connection was lost");
        for (const PublishAck& ack : conn.take_acks()) {
          const auto it = by_mid.find(ack.mid);
          if (it == by_mid.end()) continue;  // a state, tags or oee message
          it->second->reason_code = ack.reason_code;
          by_mid.erase(it);
        }
        bool unsubscribed = false;
        while (!window.empty() && window.front().reason_code >= 0) {
          if (!delivered(window.front().reason_code)) {
            unsubscribed = true;
            break;
          }
          if (acked.empty()) first_acked = Clock::now();
          acked.push_back(window.front().outbox_id);
          window.pop_front();
        }
        if (!window.empty() && !unsubscribed && Clock::now() - window.front().sent > kAckTimeout)
          throw IoError("no PUBACK within " + std::to_string(kAckTimeout.count()) + " s");
        if (acked.size() >= kMarkBatch ||
            (!acked.empty() && Clock::now() - first_acked >=
                                   (window.empty() && outbox_empty ? kIdleMarkDelay : kMarkDelay)))
          mark_acked();
        if (unsubscribed) {
          // "No matching subscribers" (or a refusal): the broker took the
          // trial and gave it to nobody (no sink subscribed yet, or the
          // subscriptions lost in a restart). Not sent: it and every row
          // after it go again, in order (a copy of one that did arrive
          // meanwhile is a duplicate, which the sink skips).
          const int code = window.front().reason_code;
          window.clear();
          by_mid.clear();
          queued_after = 0;
          read_empty_at = -1;  // the rows given to nobody are read again
          mark_acked();
          count_pending();
          {
            std::lock_guard lock(mutex_);
            status_.last_error =
                code == kNoMatchingSubscribers
                    ? "no subscriber takes the trials (is a plant sink subscribed?); they wait in "
                      "the outbox"
                    : "the broker refused a trial (MQTT reason code " + std::to_string(code) +
                          "); it waits in the outbox";
          }
          if (last_logged != "unsubscribed") {
            spdlog::warn(
                "mqtt: {} has no subscriber for the trials (PUBACK reason code {}); "
                "they wait in the outbox",
                config_.uri, code);
            last_logged = "unsubscribed";
          }
          // Stopping: what is left stays in the outbox for the next start.
          if (stop_now) break;
          pause(kNoSubscriberRetryS);
          continue;
        }
        if (last_logged == "unsubscribed" && !acked.empty()) last_logged.clear();
        const auto count_period =
            std::max<Clock::duration>(kPendingCountPeriod, kPendingCountShare * pending_count_took);
        if (Clock::now() - pending_counted >= count_period || (idle && outbox_empty)) {
          count_pending();
          pending_counted = Clock::now();
        }
        if (drain_until && ((window.empty() && outbox_empty) || Clock::now() >= *drain_until))
          break;
      }
      // Stopping: what was acknowledged is marked, the rest stays in the
      // outbox; then offline (retained: kept whether or not anyone listens).
      mark_acked();
      count_pending();
      try {
        publish("state", json{{"state", "offline"}, {"at_utc", utc_now()}}.dump(), true);
      } catch (const IoError&) {
      }
      conn.disconnect(std::chrono::seconds(2));
      std::lock_guard lock(mutex_);
      status_.connected = false;
      return;
    } catch (const std::exception& e) {
      try {
        mark_acked();  // the acknowledged prefix, also when a later PUBACK does not come
      } catch (const std::exception& mark_error) {
        spdlog::warn("mqtt: {}", mark_error.what());
      }
      spdlog::warn("mqtt: lost the connection to {} ({}); the outbox keeps the unsent trials",
                   config_.uri, e.what());
      std::lock_guard lock(mutex_);
      status_.connected = false;
      status_.last_error = "the connection was lost";
    }
    if (!pause(backoff_s)) break;
  }
}

}  // namespace pickcell::server
