#pragma once
// The REST API under /api/v1: what the handlers need, and the functions that
// put each resource's routes into the table.

#include <functional>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "pickcell/core/plant/oee.hpp"
#include "pickcell/db/access_store.hpp"
#include "pickcell/server/api/locked_store.hpp"
#include "pickcell/server/auth/authenticator.hpp"
#include "pickcell/server/cell/cell_runtime.hpp"
#include "pickcell/server/http/request_metrics.hpp"
#include "pickcell/server/http/router.hpp"
#include "pickcell/server/http/stream_hub.hpp"

namespace pickcell::server {

inline constexpr const char* kApiBase = "/api/v1";

/// Everything the handlers use. Owned by the server; handlers hold references.
struct ApiServices {
  CellRuntime& cell;
  LockedStore& store;
  db::AccessStore& access;
  Authenticator& auth;
  RequestMetrics& metrics;
  StreamHub& hub;
  double session_ttl_s = 8 * 3600.0;
  bool secure_cookies = false;       ///< TLS is on: the session cookie is Secure
  std::vector<plant::Shift> shifts;  ///< what OEE is planned over (the config's shifts)
};

void add_system_routes(Router& router, ApiServices& services);   // health, openapi, metrics
void add_session_routes(Router& router, ApiServices& services);  // login, logout, session
void add_cell_routes(Router& router, ApiServices& services);     // cell, cycles, commands
void add_recipe_routes(Router& router, ApiServices& services);
void add_trial_routes(Router& router, ApiServices& services);  // trials, csv, stats
void add_admin_routes(Router& router, ApiServices& services);  // users, tokens, audit
void add_food_routes(Router& router, ApiServices& services);   // the food cell's live view, stats
void add_oee_routes(Router& router, ApiServices& services);    // oee, packtags (issue 14)

/// The whole table.
Router api_router(ApiServices& services);

/// The OpenAPI 3 document (server/openapi.json, compiled in).
const nlohmann::json& openapi_document();

// Helpers for handlers.
/// The body as a JSON object; throws ApiError 400 naming the problem.
nlohmann::json json_body(const RequestContext& context);
/// A required string or integer field of a body; throws ApiError 400 with its pointer.
std::string string_field(const nlohmann::json& body, const std::string& name);
long long integer_field(const nlohmann::json& body, const std::string& name, long long low,
                        long long high);
/// A path or query parameter that must be a positive integer id.
std::int64_t id_param(const std::string& text, const std::string& what);
/// The failure-rate table as JSON (shared with `pickcell stats --json`).
nlohmann::json stats_json(const std::vector<db::StatsRow>& rows, const std::string& group_by);
/// GET /trials/{id}'s document; without traces (the cup, attempt and chamber
/// traces) it is what the MQTT `trial/<id>` topic carries.
nlohmann::json trial_detail_json(const db::TrialDetail& detail, bool with_traces);
/// 201/202 answers carry Location.
Response created(http::status status, const nlohmann::json& body, const Request& request,
                 const std::string& location);

}  // namespace pickcell::server
