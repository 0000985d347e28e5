#include "pickcell/core/json_input.hpp"
#include "pickcell/server/api/api.hpp"
#include "pickcell/server/http/problem.hpp"

namespace pickcell::server {

using json = nlohmann::json;

Router api_router(ApiServices& services) {
  Router router;
  add_system_routes(router, services);
  add_session_routes(router, services);
  add_cell_routes(router, services);
  add_recipe_routes(router, services);
  add_trial_routes(router, services);
  add_food_routes(router, services);
  add_admin_routes(router, services);
  add_oee_routes(router, services);
  return router;
}

json json_body(const RequestContext& context) {
  if (context.request.body().empty())
    throw ApiError(http::status::bad_request, "the request needs a JSON body");
  // Depth and size are limited while parsing; InvalidInput is a 400.
  const json body = parse_json_input(context.request.body(), "the JSON body");
  if (!body.is_object())
    throw ApiError(http::status::bad_request, "the body must be a JSON object", "");
  return body;
}

std::string string_field(const json& body, const std::string& name) {
  const auto it = body.find(name);
  if (it == body.end() || !it->is_string() || it->get<std::string>().empty())
    throw ApiError(http::status::bad_request, "\"" + name + "\" must be a non-empty string",
                   "/" + name);
  return it->get<std::string>();
}

long long integer_field(const json& body, const std::string& name, long long low, long long high) {
  const auto it = body.find(name);
  if (it == body.end() || !it->is_number_integer() || it->get<long long>() < low ||
      it->get<long long>() > high) {
    throw ApiError(http::status::bad_request,
                   "\"" + name + "\" must be an integer from " + std::to_string(low) + " to " +
                       std::to_string(high) + (it == body.end() ? "" : ", not " + it->dump()),
                   "/" + name);
  }
  return it->get<long long>();
}

std::int64_t id_param(const std::string& text, const std::string& what) {
  std::size_t used = 0;
  long long value = 0;
  try {
    value = std::stoll(text, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used != text.size() || value <= 0)
    throw ApiError(http::status::bad_request,
                   what + " must be a positive integer, not \"" + text + "\"");
  return value;
}

json stats_json(const std::vector<db::StatsRow>& rows, const std::string& group_by) {
  json out = json::array();
  for (const auto& r : rows) {
    auto cls = [&](long n, const db::RateInterval& i) {
      return json{{"count", n}, {"rate", i.rate}, {"ci95", {i.low, i.high}}};
    };
    out.push_back({{"group", r.group},
                   {"kind", r.kind},
                   {"trials", r.trials},
                   {"S", {{"count", r.s}, {"rate", r.trials ? double(r.s) / r.trials : 0.0}}},
                   {"FL", cls(r.fl, r.fl_rate)},
                   {"FM", cls(r.fm, r.fm_rate)},
                   {"FML", cls(r.fml, r.fml_rate)},
                   {"failure", cls(r.fl + r.fm + r.fml, r.failure)}});
    // Attempts per trial and the success-versus-attempts curve: the share of
    // the group's trials that succeeded within 1, 2, 3 ... attempts.
    json attempts = json::object();
    json success_within = json::array();
    const int most = r.attempts.empty() ? 1 : r.attempts.rbegin()->first;
    for (int k = 1; k <= most; ++k) {
      const auto n = r.attempts.find(k);
      attempts[std::to_string(k)] = n == r.attempts.end() ? 0L : n->second;
      const db::RateInterval within = r.success_within(k);
      long s_within = 0;
      for (const auto& [j, count] : r.succeeded_after)
        if (j <= k) s_within += count;
      success_within.push_back({{"attempts", k},
                                {"count", s_within},
                                {"rate", within.rate},
                                {"ci95", {within.low, within.high}}});
    }
    out.back()["attempts"] = attempts;
    out.back()["mean_attempts"] = r.mean_attempts();
    out.back()["success_within"] = success_within;
  }
  return {{"group_by", group_by}, {"groups", out}};
}

Response created(http::status status, const json& body, const Request& request,
                 const std::string& location) {
  Response response = json_response(status, body, request);
  response.set(http::field::location, location);
  return response;
}

}  // namespace pickcell::server
