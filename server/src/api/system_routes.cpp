// GET /health, /openapi.json and /metrics.

#include <cmath>
#include <sstream>

#include "pickcell/server/api/api.hpp"
#include "pickcell/server/api/health_report.hpp"
#include "pickcell/server/http/problem.hpp"

namespace pickcell::server {

using json = nlohmann::json;

namespace {

std::string prometheus_text(ApiServices& s) {
  std::ostringstream out;
  out << "# HELP pickcell_http_requests_total HTTP requests by method and status.\n"
         "# TYPE pickcell_http_requests_total counter\n";
  double seconds = 0.0;
  long count = 0;
  for (const auto& [key, value] : s.metrics.snapshot()) {
    out << "pickcell_http_requests_total{method=\"" << key.first << "\",status=\"" << key.second
        << "\"} " << value.first << "\n";
    count += value.first;
    seconds += value.second;
  }
  out << "# HELP pickcell_http_request_seconds Time spent handling requests.\n"
         "# TYPE pickcell_http_request_seconds summary\n"
      << "pickcell_http_request_seconds_sum " << seconds << "\n"
      << "pickcell_http_request_seconds_count " << count << "\n";
  const CellCounters c = s.cell.counters();
  out << "# HELP pickcell_trials_total Trials logged since the server started, by outcome.\n"
         "# TYPE pickcell_trials_total counter\n";
  for (const char* outcome : {"S", "FL", "FM", "FML", "aborted"}) {
    const auto it = c.trials_by_outcome.find(outcome);
    out << "pickcell_trials_total{outcome=\"" << outcome << "\"} "
        << (it == c.trials_by_outcome.end() ? 0 : it->second) << "\n";
  }
  out << "# HELP pickcell_cycle_time_seconds Trial duration in cell time.\n"
         "# TYPE pickcell_cycle_time_seconds summary\n"
      << "pickcell_cycle_time_seconds_sum " << c.trial_seconds_sum << "\n"
      << "pickcell_cycle_time_seconds_count " << c.trials << "\n";
  write_prometheus_summary(out, "pickcell_plan_seconds",
                           "Grasp planning time per trial, wall clock; quantiles over the last "
                           "1024 plans.",
                           s.cell.plan_latency());
  out << "# HELP pickcell_queue_depth Items waiting in the cell's outgoing queues.\n"
         "# TYPE pickcell_queue_depth gauge\n"
      << "pickcell_queue_depth{queue=\"live_samples\"} " << s.cell.live_samples().size() << "\n"
      << "pickcell_queue_depth{queue=\"events\"} " << s.cell.events().size() << "\n";
  out << "# HELP pickcell_dropped_total Items dropped because a consumer fell behind.\n"
         "# TYPE pickcell_dropped_total counter\n"
      << "pickcell_dropped_total{queue=\"live_samples\"} " << s.cell.live_samples().dropped()
      << "\n"
      << "pickcell_dropped_total{queue=\"events\"} " << s.cell.events().dropped() << "\n"
      << "pickcell_dropped_total{queue=\"db_samples\"} " << c.writer_samples_dropped << "\n"
      << "pickcell_dropped_total{queue=\"stream_frames\"} " << s.hub.frames_dropped() << "\n";
  out << "# HELP pickcell_stream_clients Connected WebSocket clients.\n"
         "# TYPE pickcell_stream_clients gauge\n"
      << "pickcell_stream_clients " << s.hub.clients() << "\n";
  out << "# HELP pickcell_db_write_errors_total Failed trial database writes.\n"
         "# TYPE pickcell_db_write_errors_total counter\n"
      << "pickcell_db_write_errors_total " << c.writer_errors << "\n";
  return out.str();
}

}  // namespace

HealthReport health_report(const CellHealth& h) {
  json reasons = json::array();
  bool failing = false;
  auto reason = [&](const char* code, std::string message, bool fails) {
    reasons.push_back({{"code", code}, {"message", std::move(message)}});
    failing = failing || fails;
  };
  if (h.trial_write_failed) {
    reason("db_write_failing",
           "the latest trial could not be written to the trial database: trials are not being "
           "stored",
           true);
  }
  if (h.since_poll_s && *h.since_poll_s > kSupervisionStaleS) {
    reason("cell_unsupervised",
           "the cell runtime has not checked the cell for " +
               std::to_string(std::lround(*h.since_poll_s)) + " s",
           true);
  }
  // One reason however many alarms: a monitor counts conditions, and each
  // stream pump tick that sees new failures raises another alarm.
  const Alarm* first_db_alarm = nullptr;
  long db_alarms = 0;
  for (const Alarm& alarm : h.alarms) {
    if (alarm.code != "db_write") continue;
    if (!first_db_alarm) first_db_alarm = &alarm;
    ++db_alarms;
  }
  if (first_db_alarm) {
    reason("db_write_alarm",
           "a write to the trial database failed at " + first_db_alarm->since_utc + " (" +
               std::to_string(db_alarms) + (db_alarms == 1 ? " alarm" : " alarms") +
               " not yet reset; a reset of the cell acknowledges them)",
           false);
  }
  for (const std::string& device : h.devices_in_error)
    reason("device_error", "the " + device + " is in Error", false);
  const char* status = failing ? "failing" : reasons.empty() ? "ok" : "degraded";
  return {failing ? http::status::service_unavailable : http::status::ok,
          {{"status", status},
           {"cell", std::string(to_string(h.state))},
           {"reasons", std::move(reasons)}}};
}

void add_system_routes(Router& router, ApiServices& s) {
  const std::string base = kApiBase;
  router.add({http::verb::get, base + "/health", Right::kPublic, [&s](RequestContext& c) {
                const HealthReport report = health_report(s.cell.health());
                return json_response(report.status, report.body, c.request);
              }});
  router.add({http::verb::get, base + "/openapi.json", Right::kPublic, [](RequestContext& c) {
                return json_response(http::status::ok, openapi_document(), c.request);
              }});
  router.add({http::verb::get, base + "/metrics", Right::kRead, [&s](RequestContext& c) {
                return text_response(c.request, prometheus_text(s),
                                     "text/plain; version=0.0.4; charset=utf-8");
              }});
}

}  // namespace pickcell::server
