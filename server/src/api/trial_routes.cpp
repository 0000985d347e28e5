// The trial record: GET /trials (filters, keyset pages), /trials/{id},
// /trials.csv and /stats.

#include <cmath>
#include <regex>

#include "../json_numbers.hpp"
#include "pickcell/core/errors.hpp"
#include "pickcell/server/api/api.hpp"
#include "pickcell/server/display_units.hpp"
#include "pickcell/server/http/problem.hpp"

namespace pickcell::server {

using json = nlohmann::json;

namespace {

constexpr int kDefaultPage = 100;

/// The cell kinds a trial or a stats row can be of.
const std::vector<std::string>& kinds() {
  static const std::vector<std::string> values = {"meat", "pcb", "food"};
  return values;
}

std::string checked(const RequestContext& c, const std::string& name,
                    const std::vector<std::string>& allowed) {
  const std::string value = c.query_or(name, "");
  if (value.empty() || std::find(allowed.begin(), allowed.end(), value) != allowed.end())
    return value;
  std::string list;
  for (const auto& a : allowed) list += (list.empty() ? "" : ", ") + a;
  // The accepted values first: the echo of a hostile value may be cut (long
  // text, a NUL) and must not take them with it.
  throw ApiError(http::status::bad_request,
                 name + " must be one of " + list + ", not \"" + value + "\"", "/" + name);
}

std::string utc_filter(const RequestContext& c, const std::string& name) {
  static const std::regex iso(
      R"(\d{4}(-\d{2}(-\d{2}(T\d{2}(:\d{2}(:\d{2}(\.\d{1,3})?)?)?Z?)?)?)?)");
  const std::string value = c.query_or(name, "");
  if (!value.empty() && !std::regex_match(value, iso)) {
    throw ApiError(http::status::bad_request,
                   name + " \"" + value + "\" must be an ISO-8601 UTC time or its prefix",
                   "/" + name);
  }
  return value;
}

json summary_json(const db::TrialSummary& t) {
  return {{"id", t.id},
          {"cycle_id", t.cycle_id},
          {"index", t.trial_index},
          {"recipe", t.recipe},
          {"strategy", t.strategy},
          {"product", t.product},
          {"started_utc", t.started_utc},
          {"ended_utc", t.ended_utc.empty() ? json() : json(t.ended_utc)},
          {"state", t.state},
          {"outcome", t.outcome.empty() ? json() : json(t.outcome)},
          {"reason", t.reason},
          {"duration_s", t.duration_s},
          {"attempts", t.attempts},
          {"kind", t.kind}};
}

/// A listing's row: a pcb trial also shows its jumps (null while it runs).
json list_row_json(const db::TrialSummary& t) {
  json row = summary_json(t);
  if (t.kind == "pcb") row["jumps"] = t.jumps ? json(*t.jumps) : json();
  return row;
}

/// JSON has no NaN or infinity: a reading that is not a number shows as null.
template <typename Array>
json numbers(const Array& values) {
  json out = json::array();
  for (const auto v : values) out.push_back(number(static_cast<double>(v)));
  return out;
}

/// The smart-cup part of a trial, as the contract (CONTRACT_KINDS.md) shows
/// it: SI units, base frame, chambers in order 1-4 (left out without
/// `with_chambers`).
json smart_cup_json(const db::StoredSmartCup& stored, bool with_chambers) {
  const pcb::SmartCupTrial& t = stored.trial;
  json outline = json::array();
  for (const Vec2& p : t.board_outline_m) outline.push_back(xy(p));
  json attempts = json::array();
  for (const pcb::SmartCupAttempt& a : t.attempts) {
    attempts.push_back({{"attempt", a.attempt},
                        {"t_s", number(a.t_s)},
                        {"cup_xy_m", xy(a.cup_xy_m)},
                        {"cup_xy_at_capture_m", xy(a.cup_xy_at_capture_m)},
                        {"grasp_pa", numbers(a.grasp_pa)},
                        {"lifted_pa", numbers(a.lifted_pa)},
                        {"direction", xy(a.direction)},
                        {"held", a.held}});
  }
  json out = {{"jumps", t.jumps},
              {"first_attempt_success", t.first_attempt_success},
              {"hold_vacuum_pa", stored.hold_vacuum_pa ? number(*stored.hold_vacuum_pa) : json()},
              {"noise_threshold_pa",
               stored.noise_threshold_pa ? number(*stored.noise_threshold_pa) : json()},
              {"station", stored.station.empty() ? json() : json(stored.station)},
              {"board_outline_m", outline},
              {"first_grasp_xy_m", xy(t.first_grasp_xy_m)},
              {"attempts", attempts}};
  if (with_chambers) {
    json times = json::array();
    json vacuum = json::array();
    for (const pcb::ChamberSample& c : t.chambers) {
      times.push_back(number(c.t_s));
      vacuum.push_back(numbers(c.vacuum_pa));
    }
    out["chambers"] = {{"t_s", times}, {"vacuum_pa", vacuum}};
  }
  return out;
}

json food_vector_json(const FoodVector& v) {
  return {{"origin_m", xy(v.origin_m)}, {"angle_rad", number(v.angle_rad)}};
}

/// The food part of a trial: SI units, the belt plane (the vectors at the
/// capture, the executed grasp at the pick).
json food_json(const FoodTrialRecord& f) {
  json fingers = json::array();
  for (const FoodFingerRecord& k : f.fingers) {
    fingers.push_back({{"reach_m", number(k.reach_m)},
                       {"d_r_m", number(k.d_r_m)},
                       {"dtheta_c_rad", number(k.dtheta_c_rad)}});
  }
  json thresholds;
  if (f.threshold_lower && f.threshold_upper)
    thresholds = json::array({*f.threshold_lower, *f.threshold_upper});
  return {{"product", f.product},
          {"product_index", f.product_index},
          {"capture_t_s", number(f.capture_t_s)},
          {"pick_t_s", number(f.pick_t_s)},
          {"size_deviation", number(f.size_deviation)},
          {"inertia", food_vector_json(f.inertia)},
          {"grasp_planned", food_vector_json(f.grasp_planned)},
          {"grasp_executed", food_vector_json(f.grasp_executed)},
          {"force_n", xy(f.force_n)},
          {"moment_nm", number(f.moment_nm)},
          {"risk_index", number(f.risk_index)},
          {"presence", f.presence},
          {"end", f.transition_end},
          {"reason", f.reason},
          {"fingers", fingers},
          {"thresholds", thresholds}};
}

json events_json(const std::vector<PhaseMarker>& markers) {
  json events = json::array();
  for (const PhaseMarker& m : markers) {
    events.push_back({{"phase", std::string(to_string(m.phase))},
                      {"start_s", m.start_s},
                      {"end_s", m.end_s},
                      {"attempt", m.attempt}});
  }
  return events;
}

json traces_json(const std::vector<db::StoredTrace>& stored) {
  json traces = json::array();
  for (const db::StoredTrace& t : stored) {
    json kpa = json::array();
    for (float v : t.vacuum_pa) kpa.push_back(kpa_for_display(v));
    traces.push_back({{"cup", t.cup},
                      {"sample_rate_hz", t.sample_rate_hz},
                      {"start_s", t.start_s},
                      {"vacuum_kpa", kpa}});
  }
  return traces;
}

json parse_or_null(const std::string& text) {
  if (text.empty() || text == "null") return nullptr;  // a pcb or food trial's plan and analytics
  return json::parse(text, nullptr, /*allow_exceptions=*/false);
}

}  // namespace

json trial_detail_json(const db::TrialDetail& detail, bool with_traces) {
  // Without traces: what a plant keeps per trial (the traces stay in the
  // cell's own store); they are not made at all, being most of a record.
  const json events = events_json(detail.events);
  // The attempts given up before the final one, oldest first;
  // the trial's own plan, events and traces are the final's.
  json released = json::array();
  for (const db::StoredAttempt& a : detail.released_attempts) {
    json cups = json::array();
    for (const int cup : a.failed_cups) cups.push_back(cup);
    json levels = json::array();
    for (const double pa : a.attach_vacuum_pa) levels.push_back(kpa_for_display(pa));
    released.push_back({{"attempt", a.attempt},
                        {"strategy", a.strategy},
                        {"start_s", a.start_s},
                        {"end_s", a.end_s},
                        {"failed_cups", cups},
                        {"attach_vacuum_kpa", levels},
                        {"reason", a.reason},
                        {"next_change", a.next_change},
                        {"plan", parse_or_null(a.plan_json)},
                        {"events", events_json(a.events)}});
    if (with_traces) released.back()["traces"] = traces_json(a.traces);
  }
  json out = summary_json(detail.summary);
  out["plan"] = parse_or_null(detail.plan_json);
  out["analytics"] = parse_or_null(detail.analytics_json);
  out["events"] = events;
  json preview = json::array();
  for (const auto& p : detail.cloud_preview)
    preview.push_back({std::round(p.x() * 1e4) / 1e4, std::round(p.y() * 1e4) / 1e4,
                       std::round(p.z() * 1e4) / 1e4});
  out["cloud_preview_m"] = preview;
  if (with_traces) out["traces"] = traces_json(detail.traces);
  out["released_attempts"] = released;
  if (detail.smart_cup) out["smart_cup"] = smart_cup_json(*detail.smart_cup, with_traces);
  if (detail.food) out["food"] = food_json(*detail.food);
  return out;
}

void add_trial_routes(Router& router, ApiServices& s) {
  const std::string base = kApiBase;
  router.add(
      {http::verb::get, base + "/trials", Right::kRead,
       [&s](RequestContext& c) {
         db::TrialFilter filter;
         filter.from_utc = utc_filter(c, "from");
         filter.to_utc = utc_filter(c, "to");
         filter.recipe = c.query_or("recipe", "");
         filter.strategy = checked(
             c, "strategy", {"flat", "rolling", "haptic", "random", "adaptive", "belt-tracking"});
         filter.outcome = checked(c, "outcome", {"S", "FL", "FM", "FML", "aborted"});
         filter.kind = checked(c, "kind", kinds());
         std::optional<std::int64_t> before;
         if (c.query.count("before")) before = id_param(c.query.at("before"), "before");
         int limit = kDefaultPage;
         if (c.query.count("limit")) {
           const std::int64_t l = id_param(c.query.at("limit"), "limit");
           if (l > 1000)
             throw ApiError(http::status::bad_request, "limit must be 1 to 1000", "/limit");
           limit = static_cast<int>(l);
         }
         const db::TrialPage page = s.store.with(
             [&](db::TrialStore& st) { return st.list_trials(filter, before, limit); });
         json trials = json::array();
         for (const auto& t : page.trials) trials.push_back(list_row_json(t));
         json next;
         if (page.next_before_id) {
           std::string query = "?before=" + std::to_string(*page.next_before_id) +
                               "&limit=" + std::to_string(limit);
           for (const char* key : {"from", "to", "recipe", "strategy", "outcome", "kind"})
             if (c.query.count(key)) query += std::string("&") + key + "=" + c.query.at(key);
           next = std::string(kApiBase) + "/trials" + query;
         }
         return json_response(http::status::ok, {{"trials", trials}, {"next", next}}, c.request);
       },
       /*slow=*/true});
  router.add({http::verb::get, base + "/trials/{id}", Right::kRead,
              [&s](RequestContext& c) {
                const std::int64_t id = id_param(c.param("id"), "a trial id");
                const auto detail = s.store.with([&](db::TrialStore& st) { return st.trial(id); });
                if (!detail) throw NotFound("no trial " + std::to_string(id));
                return json_response(http::status::ok, trial_detail_json(*detail, true), c.request);
              },
              /*slow=*/true});
  router.add({http::verb::get, base + "/trials.csv", Right::kRead,
              [&s](RequestContext& c) {
                Response response = text_response(
                    c.request, s.store.with([](db::TrialStore& st) { return st.export_csv(); }),
                    "text/csv; charset=utf-8");
                response.set(http::field::content_disposition,
                             "attachment; filename=\"trials.csv\"");
                return response;
              },
              /*slow=*/true});
  router.add(
      {http::verb::get, base + "/stats", Right::kRead,
       [&s](RequestContext& c) {
         const std::string group_by = c.query_or("group_by", "strategy");
         db::StatsGroup group;
         try {
           group = db::stats_group_from_string(group_by);
         } catch (const InvalidInput& e) {
           throw ApiError(http::status::bad_request, e.what(), "/group_by");
         }
         static const std::regex day(R"(\d{4}-\d{2}-\d{2})");
         const std::string from = c.query_or("from", ""), to = c.query_or("to", "");
         for (const auto& [name, value] : {std::pair{"from", from}, {"to", to}}) {
           if (!value.empty() && !std::regex_match(value, day)) {
             throw ApiError(http::status::bad_request,
                            std::string(name) + " \"" + value + "\" must be a day, YYYY-MM-DD",
                            std::string("/") + name);
           }
         }
         const std::string kind = checked(c, "kind", kinds());
         const auto rows =
             s.store.with([&](db::TrialStore& st) { return st.stats(group, from, to, kind); });
         return json_response(http::status::ok, stats_json(rows, group_by), c.request);
       },
       /*slow=*/true});
}

}  // namespace pickcell::server
